/* Stub of hardware/sync.h. */
#ifndef WBK_STUB_HARDWARE_SYNC_H
#define WBK_STUB_HARDWARE_SYNC_H

#include "pico.h"

uint32_t save_and_disable_interrupts(void);
void restore_interrupts(uint32_t status);

#endif
