/* Stub of hardware/timer.h. */
#ifndef WBK_STUB_HARDWARE_TIMER_H
#define WBK_STUB_HARDWARE_TIMER_H

#include "pico.h"

uint32_t time_us_32(void);
uint64_t time_us_64(void);

#endif
