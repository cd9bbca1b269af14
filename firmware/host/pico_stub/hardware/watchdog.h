/* Stub of hardware/watchdog.h. */
#ifndef WBK_STUB_HARDWARE_WATCHDOG_H
#define WBK_STUB_HARDWARE_WATCHDOG_H

#include "pico.h"

void watchdog_enable(uint32_t delay_ms, bool pause_on_debug);
void watchdog_update(void);
bool watchdog_caused_reboot(void);

#endif
