/* Stub of the pico-sdk base header: the integer types (declarations only, see README.md). */
#ifndef WBK_STUB_PICO_H
#define WBK_STUB_PICO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef unsigned int uint;
typedef uint64_t absolute_time_t;

#endif
