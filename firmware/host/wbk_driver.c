/*
 * wbk_driver.c - runs the device core on the host from a script (the tests' harness).
 *
 * Usage:  wbk_driver NAME N_ENC MAX_RATE_HZ WATCHDOG_MS < script
 *         wbk_driver --bench N        (cost per byte and per tick, to stdout)
 *
 * The script is one command per line (the device time is given by each command,
 * there is no real clock, so a run is deterministic):
 *
 *   w T HEX        the bytes HEX (two hex digits each) arrive at time T (us)
 *   t T L [C ...]  the sampling timer fires at T, limit switch L (0/1), counts C
 *   o              print "o <duty>"         (wbk_core_output)
 *   n              print "n <overlong> <crc> <malformed>" (dropped-line counters)
 *   q E AB         encoder E (0 or 1) inputs now AB (0..3, (A << 1) | B)
 *   c              print "c <count0> <illegal0> <count1> <illegal1>"
 *   k HEX          print "k <CC>", the CRC-8 of the bytes HEX
 *   m TEXT         print "m TEXT" (a marker)
 *
 * Every reply and Y frame of the core is written to stdout as its exact bytes;
 * the driver's own lines start with a lower-case letter, frames with an upper-case one.
 * Exit status 0, or 2 for a bad command line or script (message on stderr).
 */
#define _POSIX_C_SOURCE 199309L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "wbk_core.h"

static int hexval(int ch)
{
    if (ch >= '0' && ch <= '9') {
        return ch - '0';
    }
    if (ch >= 'a' && ch <= 'f') {
        return ch - 'a' + 10;
    }
    if (ch >= 'A' && ch <= 'F') {
        return ch - 'A' + 10;
    }
    return -1;
}

/* Decode HEX at s into out (at most cap bytes); the byte count, or -1. */
static long unhex(const char *s, unsigned char *out, size_t cap)
{
    size_t n = 0;
    while (*s == ' ') {
        s++;
    }
    while (hexval(s[0]) >= 0 && hexval(s[1]) >= 0) {
        if (n == cap) {
            return -1;
        }
        out[n++] = (unsigned char)(hexval(s[0]) * 16 + hexval(s[1]));
        s += 2;
    }
    return (*s == '\0' || *s == '\n') ? (long)n : -1;
}

static void emit(const char *buf, size_t n)
{
    if (n > 0) {
        fwrite(buf, 1, n, stdout);
    }
}

static int fail(const char *what, long lineno)
{
    fprintf(stderr, "wbk_driver: %s (script line %ld)\n", what, lineno);
    return 2;
}

static int tick(wbk_core_t *c, const char *args)
{
    char out[WBK_MAX_LINE], *end;
    int32_t counts[WBK_MAX_ENC] = {0, 0};
    unsigned long t = strtoul(args, &end, 10);
    long limit = strtol(end, &end, 10);
    unsigned i;
    for (i = 0; i < c->n_enc; i++) {
        counts[i] = (int32_t)strtol(end, &end, 10);
    }
    emit(out, wbk_core_tick(c, (uint32_t)t, counts, (int)limit, out));
    return 1;
}

static int feed(wbk_core_t *c, const char *args)
{
    static unsigned char bytes[4096];
    char out[WBK_MAX_LINE], *end;
    unsigned long t = strtoul(args, &end, 10);
    long n = unhex(end, bytes, sizeof bytes), i;
    if (n < 0) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        emit(out, wbk_core_rx_byte(c, bytes[i], (uint32_t)t, out));
    }
    return 1;
}

static int crc(const char *args)
{
    static unsigned char bytes[4096];
    long n = unhex(args, bytes, sizeof bytes);
    if (n < 0) {
        return 0;
    }
    printf("k %02X\n", (unsigned)wbk_crc8(bytes, (size_t)n));
    return 1;
}

static int command(wbk_core_t *c, wbk_quad_t *q, const char *line)
{
    const char *args = line[0] != '\0' ? line + 1 : line;
    unsigned e, ab;
    switch (line[0]) {
    case 'w':
        return feed(c, args);
    case 't':
        return tick(c, args);
    case 'o':
        printf("o %ld\n", (long)wbk_core_output(c));
        return 1;
    case 'n':
        printf("n %lu %lu %lu\n", (unsigned long)c->line.overlong, (unsigned long)c->rx_crc,
               (unsigned long)c->rx_malformed);
        return 1;
    case 'q':
        if (sscanf(args, "%u %u", &e, &ab) != 2 || e > 1 || ab > 3) {
            return 0;
        }
        wbk_quad_update(&q[e], ab);
        return 1;
    case 'c':
        printf("c %ld %lu %ld %lu\n", (long)wbk_quad_count(&q[0]), (unsigned long)q[0].illegal,
               (long)wbk_quad_count(&q[1]), (unsigned long)q[1].illegal);
        return 1;
    case 'k':
        return crc(args);
    case 'm':
        printf("m%s", args);
        return 1;
    case '\n':
    case '\0':
        return 1;
    default:
        return 0;
    }
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A frame of type ty with the integer fields v[0..n) (the core's own writer). */
static size_t make_frame(char *out, char ty, const long *v, size_t n)
{
    wbk_writer_t w;
    size_t i;
    wbk_w_begin(&w, out, ty);
    for (i = 0; i < n; i++) {
        wbk_w_i32(&w, (int32_t)v[i]);
    }
    return wbk_w_end(&w);
}

/* Cost of the core on this host: U frames fed byte by byte, and ticks that each send a Y frame. */
static int bench(long n)
{
    static const long s_args[1] = {1000};
    long u_args[2] = {123456, -12345};
    char s_line[WBK_MAX_LINE], u_line[WBK_MAX_LINE], out[WBK_MAX_LINE];
    int32_t counts[2] = {-123456, 7890123};
    wbk_core_t c;
    size_t s_len, u_len, j, sink = 0;
    long i;
    double t0, t_bytes, t_ticks;
    if (n < 1 || !wbk_core_init(&c, "bench", 2, 1000, 100)) {
        return 2;
    }
    s_len = make_frame(s_line, 'S', s_args, 1);
    u_len = make_frame(u_line, 'U', u_args, 2);
    for (j = 0; j < s_len; j++) {
        sink += wbk_core_rx_byte(&c, (uint8_t)s_line[j], 0, out);
    }
    t0 = seconds();
    for (i = 0; i < n; i++) {  /* the device time moves 1 ms per frame */
        for (j = 0; j < u_len; j++) {
            sink += wbk_core_rx_byte(&c, (uint8_t)u_line[j], (uint32_t)i * 1000u, out);
        }
    }
    t_bytes = seconds() - t0;
    t0 = seconds();
    for (i = 0; i < n; i++) {  /* one sample due per tick (the watchdog trips after 100, same cost) */
        sink += wbk_core_tick(&c, (uint32_t)(n + i) * 1000u, counts, (int)(i & 1), out);
    }
    t_ticks = seconds() - t0;
    printf("bench: %ld U frames of %lu bytes: %.1f ns/byte; %ld ticks with a Y frame: %.1f ns/tick "
           "(output %lu bytes)\n", n, (unsigned long)u_len, 1e9 * t_bytes / ((double)n * (double)u_len), n,
           1e9 * t_ticks / (double)n, (unsigned long)sink);
    return c.rx_crc + c.rx_malformed == 0 ? 0 : 2;
}

int main(int argc, char **argv)
{
    static char line[16384];
    wbk_core_t c;
    wbk_quad_t q[2];
    long lineno = 0;
    if (argc == 3 && strcmp(argv[1], "--bench") == 0) {
        return bench(strtol(argv[2], 0, 10));
    }
    if (argc != 5) {
        fprintf(stderr, "usage: wbk_driver NAME N_ENC MAX_RATE_HZ WATCHDOG_MS < script\n");
        return 2;
    }
    if (!wbk_core_init(&c, argv[1], (unsigned)strtoul(argv[2], 0, 10), (uint32_t)strtoul(argv[3], 0, 10),
                       (uint32_t)strtoul(argv[4], 0, 10))) {
        fprintf(stderr, "wbk_driver: wbk_core_init refused the parameters\n");
        return 2;
    }
    wbk_quad_init(&q[0], 0);
    wbk_quad_init(&q[1], 0);
    while (fgets(line, sizeof line, stdin) != 0) {
        lineno++;
        if (!command(&c, q, line)) {
            return fail("bad script command", lineno);
        }
    }
    return fflush(stdout) == 0 ? 0 : 2;
}
