/* Stub of pico/stdlib.h: stdio, time and gpio, as the SDK's stdlib.h includes them. */
#ifndef WBK_STUB_PICO_STDLIB_H
#define WBK_STUB_PICO_STDLIB_H

#include "pico.h"
#include "pico/stdio.h"
#include "pico/time.h"
#include "hardware/gpio.h"

#endif
