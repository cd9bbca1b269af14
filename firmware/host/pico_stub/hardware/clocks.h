/* Stub of hardware/clocks.h (RP2040 clock numbers). */
#ifndef WBK_STUB_HARDWARE_CLOCKS_H
#define WBK_STUB_HARDWARE_CLOCKS_H

#include "pico.h"

typedef enum clock_num_rp2040 {
    clk_gpout0 = 0,
    clk_gpout1 = 1,
    clk_gpout2 = 2,
    clk_gpout3 = 3,
    clk_ref = 4,
    clk_sys = 5,
    clk_peri = 6,
    clk_usb = 7,
    clk_adc = 8,
    clk_rtc = 9
} clock_num_t;
typedef clock_num_t clock_handle_t;

uint32_t clock_get_hz(clock_handle_t clock);

#endif
