/* Stub of pico/time.h: timeouts and repeating timers. */
#ifndef WBK_STUB_PICO_TIME_H
#define WBK_STUB_PICO_TIME_H

#include "pico.h"
#include "hardware/timer.h"

typedef int32_t alarm_id_t;
typedef struct alarm_pool alarm_pool_t;
typedef struct repeating_timer repeating_timer_t;
typedef bool (*repeating_timer_callback_t)(repeating_timer_t *rt);

struct repeating_timer {
    int64_t delay_us;
    alarm_pool_t *pool;
    alarm_id_t alarm_id;
    repeating_timer_callback_t callback;
    void *user_data;
};

absolute_time_t get_absolute_time(void);
absolute_time_t make_timeout_time_us(uint64_t us);
bool add_repeating_timer_us(int64_t delay_us, repeating_timer_callback_t callback, void *user_data,
                            repeating_timer_t *out);
bool cancel_repeating_timer(repeating_timer_t *timer);

#endif
