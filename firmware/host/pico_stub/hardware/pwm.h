/* Stub of hardware/pwm.h. */
#ifndef WBK_STUB_HARDWARE_PWM_H
#define WBK_STUB_HARDWARE_PWM_H

#include "pico.h"

typedef struct {
    uint32_t csr;
    uint32_t div;
    uint32_t top;
} pwm_config;

uint pwm_gpio_to_slice_num(uint gpio);
uint pwm_gpio_to_channel(uint gpio);
pwm_config pwm_get_default_config(void);
void pwm_config_set_wrap(pwm_config *c, uint16_t wrap);
void pwm_init(uint slice_num, pwm_config *c, bool start);
void pwm_set_wrap(uint slice_num, uint16_t wrap);
void pwm_set_chan_level(uint slice_num, uint chan, uint16_t level);
void pwm_set_gpio_level(uint gpio, uint16_t level);
void pwm_set_enabled(uint slice_num, bool enabled);

#endif
