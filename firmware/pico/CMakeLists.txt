# The bench's reference firmware for a Raspberry Pi Pico (RP2040), pico-sdk >= 2.0.
#
#   export PICO_SDK_PATH=/path/to/pico-sdk
#   cmake -S firmware/pico -B build-pico && cmake --build build-pico
#   -> build-pico/wbk_bench.uf2 (copy it to the RPI-RP2 drive, BOOTSEL held at plug-in)
cmake_minimum_required(VERSION 3.13)

if (NOT DEFINED PICO_SDK_PATH AND DEFINED ENV{PICO_SDK_PATH})
    set(PICO_SDK_PATH $ENV{PICO_SDK_PATH})
endif ()
if (NOT PICO_SDK_PATH)
    message(FATAL_ERROR "Set PICO_SDK_PATH (environment or -DPICO_SDK_PATH=...) to a pico-sdk >= 2.0 checkout")
endif ()
set(PICO_BOARD pico CACHE STRING "Board type")
set(PICO_PLATFORM rp2040 CACHE STRING "Platform")

# must come before project(): it sets up the ARM toolchain
include(${PICO_SDK_PATH}/pico_sdk_init.cmake)

project(wbk_bench C CXX ASM)
set(CMAKE_C_STANDARD 11)
pico_sdk_init()

set(WBK_CORE ${CMAKE_CURRENT_LIST_DIR}/../core)
set(WBK_SOURCES main.c ${WBK_CORE}/wbk_core.c ${WBK_CORE}/wbk_proto.c)

add_executable(wbk_bench ${WBK_SOURCES})
target_include_directories(wbk_bench PRIVATE ${WBK_CORE})
target_link_libraries(wbk_bench pico_stdlib hardware_pwm hardware_watchdog hardware_clocks hardware_sync
                      hardware_timer)
target_compile_definitions(wbk_bench PRIVATE
    PICO_STDIO_DEFAULT_CRLF=0                # frames end in "\n" only
    PICO_STDIO_USB_STDOUT_TIMEOUT_US=20000   # a host that stops reading blocks a write 20 ms at most
                                             # (below the 250 ms hardware watchdog), then output is dropped
)
# warnings as errors for our sources only (not the SDK's, compiled into the same target)
set_source_files_properties(${WBK_SOURCES} PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Werror")

pico_enable_stdio_usb(wbk_bench 1)
pico_enable_stdio_uart(wbk_bench 0)
pico_add_extra_outputs(wbk_bench)   # .uf2, .hex, .bin, .map
