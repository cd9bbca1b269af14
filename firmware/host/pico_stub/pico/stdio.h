/* Stub of pico/stdio.h (pico-sdk >= 2.0: stdio_put_string is public). */
#ifndef WBK_STUB_PICO_STDIO_H
#define WBK_STUB_PICO_STDIO_H

#include "pico.h"

#define PICO_ERROR_TIMEOUT (-1)

bool stdio_init_all(void);
int stdio_get_until(char *buf, int len, absolute_time_t until);
int stdio_put_string(const char *s, int len, bool newline, bool cr_translation);
int stdio_getchar_timeout_us(uint32_t timeout_us);
int stdio_putchar_raw(int c);

#endif
