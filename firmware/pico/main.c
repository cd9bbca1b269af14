/*
 * main.c - the bench's reference firmware for a Raspberry Pi Pico (RP2040, pico-sdk >= 2.0).
 *
 * Protocol version 1 over USB CDC (the specification is the docstring of
 * workbook/lab/protocol.py; the state machine is firmware/core/wbk_core.c).
 *
 * Pins (see firmware/README.md for the wiring):
 *   GP2, GP3   encoder 1 A, B     (pull-ups on, 3.3 V logic only)
 *   GP4, GP5   encoder 2 A, B
 *   GP6        limit switch input (pull-up on; normally-closed switch to GND:
 *              high = limit reached or wire broken -> flag "limit")
 *   GP16       PWM to the H-bridge (slice 0 channel A, 20 kHz)
 *   GP17       DIR to the H-bridge (high = positive duty)
 *
 * H-bridge: a Cytron MD10C (sign-magnitude PWM + DIR, 3.3 V logic, PWM up to 20 kHz).
 *
 * Contexts: the main loop reads USB bytes and feeds the core with interrupts
 * off; the repeating timer (an IRQ) calls wbk_core_tick and queues Y frames;
 * the GPIO IRQ decodes the encoders. Both IRQs have the default priority, so
 * they never preempt each other. The main loop alone writes to USB.
 *
 * Guards: the core's watchdog (no valid U for WATCHDOG_MS -> output 0), and the
 * RP2040 hardware watchdog (HW_WATCHDOG_MS), fed by the main loop only while
 * the sampling timer is alive, which resets a hung firmware (all outputs off).
 */
#include <stdbool.h>
#include <stdint.h>

#include "pico/stdlib.h"
#include "hardware/clocks.h"
#include "hardware/gpio.h"
#include "hardware/pwm.h"
#include "hardware/sync.h"
#include "hardware/timer.h"
#include "hardware/watchdog.h"

#include "wbk_core.h"

#define PIN_ENC1_A 2u
#define PIN_ENC1_B 3u
#define PIN_ENC2_A 4u
#define PIN_ENC2_B 5u
#define PIN_LIMIT 6u
#define PIN_PWM 16u
#define PIN_DIR 17u

#define DEVICE_NAME "pico-bench"
#define N_ENC 2u
#define MAX_RATE_HZ 1000u
#define WATCHDOG_MS 100u
#define PWM_HZ 20000u
#define HW_WATCHDOG_MS 250u
#define QUEUE_LEN 8u /* Y frames waiting for USB (a full queue drops the newest: a gap in k) */

static wbk_core_t device;
static wbk_quad_t enc[N_ENC];
static repeating_timer_t sample_timer;
static uint16_t pwm_top;

static char y_queue[QUEUE_LEN][WBK_MAX_LINE];
static uint8_t y_queue_len[QUEUE_LEN];
static volatile uint32_t y_head, y_tail; /* head: written by the timer IRQ; tail: by the main loop */
static volatile uint32_t heartbeat;      /* timer IRQ calls so far */

/* GPIO IRQ: an edge on an encoder input. */
static void on_edge(uint gpio, uint32_t events)
{
    uint32_t all = gpio_get_all();
    (void)events;
    if (gpio == PIN_ENC1_A || gpio == PIN_ENC1_B) {
        wbk_quad_update(&enc[0], (unsigned)((((all >> PIN_ENC1_A) & 1u) << 1) | ((all >> PIN_ENC1_B) & 1u)));
    } else if (gpio == PIN_ENC2_A || gpio == PIN_ENC2_B) {
        wbk_quad_update(&enc[1], (unsigned)((((all >> PIN_ENC2_A) & 1u) << 1) | ((all >> PIN_ENC2_B) & 1u)));
    }
}

/* Sign-magnitude output: |duty| / 32767 of the PWM period, DIR the sign. */
static void apply_output(int32_t duty)
{
    uint32_t mag = (uint32_t)(duty < 0 ? -duty : duty);
    uint32_t level = (mag * ((uint32_t)pwm_top + 1u) + WBK_DUTY_MAX / 2) / WBK_DUTY_MAX;
    gpio_put(PIN_DIR, duty >= 0);
    pwm_set_gpio_level(PIN_PWM, (uint16_t)level); /* level = top + 1 is 100 % */
}

/* Timer IRQ: one sample. */
static bool on_sample(repeating_timer_t *rt)
{
    char frame[WBK_MAX_LINE];
    int32_t counts[N_ENC];
    size_t n;
    unsigned i;
    (void)rt;
    for (i = 0; i < N_ENC; i++) {
        counts[i] = wbk_quad_count(&enc[i]); /* the GPIO IRQ cannot preempt this one */
    }
    n = wbk_core_tick(&device, time_us_32(), counts, gpio_get(PIN_LIMIT), frame);
    apply_output(wbk_core_output(&device));
    if (n > 0 && y_head - y_tail < QUEUE_LEN) {
        uint32_t slot = y_head % QUEUE_LEN;
        for (i = 0; i < n; i++) {
            y_queue[slot][i] = frame[i];
        }
        y_queue_len[slot] = (uint8_t)n;
        y_head = y_head + 1u;
    }
    heartbeat = heartbeat + 1u;
    return true;
}

static void usb_send(const char *buf, size_t n)
{
    stdio_put_string(buf, (int)n, false, false); /* no CR/LF translation */
}

/* Send the queued Y frames (each copied out with interrupts off). */
static void drain_queue(void)
{
    char frame[WBK_MAX_LINE];
    size_t n, i;
    while (y_tail != y_head) {
        uint32_t irq = save_and_disable_interrupts();
        uint32_t slot = y_tail % QUEUE_LEN;
        n = y_queue_len[slot];
        for (i = 0; i < n; i++) {
            frame[i] = y_queue[slot][i];
        }
        y_tail = y_tail + 1u;
        restore_interrupts(irq);
        usb_send(frame, n);
    }
}

/* Start, restart or stop the sampling timer after the core's state changed. */
static void follow_core(bool sampling, uint32_t run, uint32_t period_us)
{
    static bool timer_on;
    static uint32_t timer_run;
    if (timer_on && (!sampling || run != timer_run)) {
        cancel_repeating_timer(&sample_timer);
        timer_on = false;
    }
    if (sampling && !timer_on) {
        /* negative delay: a fixed rate, period_us between the starts of the calls */
        timer_on = add_repeating_timer_us(-(int64_t)period_us, on_sample, NULL, &sample_timer);
        timer_run = run;
        if (timer_on) { /* sample 0 now (t_us ~ 0), the timer takes 1, 2, ... at ~ k period_us */
            uint32_t irq = save_and_disable_interrupts();
            on_sample(NULL);
            restore_interrupts(irq);
        }
    }
}

/* Feed the hardware watchdog unless sampling and the sampling timer has stalled. */
static void feed_watchdog(bool sampling, uint32_t period_us)
{
    static uint32_t seen, seen_at;
    uint32_t now = time_us_32(), beats = heartbeat;
    if (!sampling || beats != seen) {
        seen = beats;
        seen_at = now;
    }
    if (now - seen_at < period_us + period_us / 2u + 20000u) {
        watchdog_update();
    }
}

static void setup_pins(void)
{
    static const uint inputs[5] = {PIN_ENC1_A, PIN_ENC1_B, PIN_ENC2_A, PIN_ENC2_B, PIN_LIMIT};
    uint slice = pwm_gpio_to_slice_num(PIN_PWM);
    pwm_config cfg;
    unsigned i;
    for (i = 0; i < 5u; i++) {
        gpio_init(inputs[i]);
        gpio_set_dir(inputs[i], GPIO_IN);
        gpio_pull_up(inputs[i]);
    }
    gpio_init(PIN_DIR);
    gpio_set_dir(PIN_DIR, GPIO_OUT);
    gpio_put(PIN_DIR, true);
    pwm_top = (uint16_t)(clock_get_hz(clk_sys) / PWM_HZ - 1u); /* 6249 at 125 MHz: 20 kHz exactly */
    cfg = pwm_get_default_config();                             /* divider 1, edge-aligned */
    pwm_config_set_wrap(&cfg, pwm_top);
    pwm_init(slice, &cfg, true);                                /* both levels 0 */
    gpio_set_function(PIN_PWM, GPIO_FUNC_PWM);
    wbk_quad_init(&enc[0], (unsigned)((gpio_get(PIN_ENC1_A) << 1) | gpio_get(PIN_ENC1_B)));
    wbk_quad_init(&enc[1], (unsigned)((gpio_get(PIN_ENC2_A) << 1) | gpio_get(PIN_ENC2_B)));
    gpio_set_irq_enabled_with_callback(PIN_ENC1_A, GPIO_IRQ_EDGE_RISE | GPIO_IRQ_EDGE_FALL, true, on_edge);
    for (i = 1; i < 4u; i++) {
        gpio_set_irq_enabled(inputs[i], GPIO_IRQ_EDGE_RISE | GPIO_IRQ_EDGE_FALL, true);
    }
}

int main(void)
{
    char rx[64], reply[WBK_MAX_LINE];
    if (!wbk_core_init(&device, DEVICE_NAME, N_ENC, MAX_RATE_HZ, WATCHDOG_MS)) {
        return 1; /* a build with bad constants never runs */
    }
    setup_pins();
    stdio_init_all();
    watchdog_enable(HW_WATCHDOG_MS, true);
    for (;;) {
        bool sampling;
        uint32_t run, period_us;
        int n = stdio_get_until(rx, (int)sizeof rx, make_timeout_time_us(0));
        int i;
        for (i = 0; i < n; i++) { /* n < 0: nothing received */
            uint32_t irq = save_and_disable_interrupts();
            size_t len = wbk_core_rx_byte(&device, (uint8_t)rx[i], time_us_32(), reply);
            apply_output(wbk_core_output(&device));
            sampling = device.sampling != 0;
            run = device.run;
            period_us = device.period_us;
            restore_interrupts(irq);
            if (len > 0) {
                drain_queue(); /* the Y frames taken before the reply go first */
                usb_send(reply, len);
            }
            follow_core(sampling, run, period_us);
        }
        drain_queue();
        feed_watchdog(device.sampling != 0, device.period_us);
    }
}
