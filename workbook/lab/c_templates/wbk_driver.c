/* wbk_driver.c: replays inputs through an exported controller and prints every output (test and timing driver).
 *
 * Written by `python -m workbook export-c` next to the module it drives; compile with one of
 * -DWBK_DRIVE_PROFILE, -DWBK_DRIVE_IMPULSE, -DWBK_DRIVE_PULSE. Doubles travel as the hexadecimal
 * of their 64 bits, so nothing is lost in printing.
 *
 *   wbk_driver            read commands from stdin, one per line, print one line per output
 *   wbk_driver time REPS  read the step commands, then time REPS passes over them (reset before
 *                         each pass) and print "ns_per_call calls checksum"
 *
 * Commands: profile  "d" (dump N, then "u_bits duty" for k = 0 .. N + 1);
 *           impulse  "v V" (init with v_init = V), "r" (reset), "x X" (step), "c C" (step from counts);
 *           pulse    "r" (reset), "x T1 T2" (step), "c C1 C2" (counts), "i T1 T2 M" (idle),
 *                    "p D TAU UB" (plan_pulse: prints "n U_bits d_bits fault"; resets the state).
 * A step prints "u_bits" and the state counters (see below).
 */
#define _POSIX_C_SOURCE 199309L

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(WBK_DRIVE_PROFILE)
#include "wbk_profile.h"
#elif defined(WBK_DRIVE_IMPULSE)
#include "wbk_impulse.h"
#elif defined(WBK_DRIVE_PULSE)
#include "wbk_pulse.h"
#else
#error "define WBK_DRIVE_PROFILE, WBK_DRIVE_IMPULSE or WBK_DRIVE_PULSE"
#endif

#define MAX_STEPS 1000000

#if !defined(WBK_DRIVE_PROFILE)
static double from_bits(unsigned long long b)
{
    double x;
    uint64_t u = (uint64_t)b;
    memcpy(&x, &u, sizeof x);
    return x;
}
#endif

static unsigned long long to_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long long)u;
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

#if defined(WBK_DRIVE_PROFILE)
static int replay(void)
{
    char line[256];
    uint32_t k;

    while (fgets(line, sizeof line, stdin)) {
        if (line[0] == 'd') {
            printf("%u\n", (unsigned)WBK_PROFILE_N);
            for (k = 0; k < WBK_PROFILE_N + 2u; k++) {
                printf("%016llx %d\n", to_bits(wbk_profile_u(k)), (int)wbk_profile_duty(k));
            }
        }
    }
    return 0;
}

static int timing(long reps)
{
    double t0, t1, sum = 0.0;
    long r;
    uint32_t k;
    volatile double sink;

    t0 = now_ns();
    for (r = 0; r < reps; r++) {
        for (k = 0; k < WBK_PROFILE_N; k++) {
            sum += wbk_profile_u(k) + (double)wbk_profile_duty(k);
        }
    }
    t1 = now_ns();
    sink = sum;
    printf("%.6g %ld %016llx\n", (t1 - t0) / ((double)reps * WBK_PROFILE_N), reps * (long)WBK_PROFILE_N,
           to_bits(sink));
    return 0;
}
#elif defined(WBK_DRIVE_IMPULSE)
static void print_step(const wbk_impulse_state *s, double u)
{
    printf("%016llx %ld %ld %d %d\n", to_bits(u), (long)s->n_events, (long)s->n_pulses, s->max_reached, s->fault);
}

static int replay(void)
{
    char line[256];
    unsigned long long b;
    long c;
    wbk_impulse_state s;

    wbk_impulse_init(&s, 0.0);
    while (fgets(line, sizeof line, stdin)) {
        if (line[0] == 'v' && sscanf(line + 1, "%llx", &b) == 1) {
            wbk_impulse_init(&s, from_bits(b));
        } else if (line[0] == 'r') {
            wbk_impulse_reset(&s);
        } else if (line[0] == 'x' && sscanf(line + 1, "%llx", &b) == 1) {
            print_step(&s, wbk_impulse_step(&s, from_bits(b)));
        } else if (line[0] == 'c' && sscanf(line + 1, "%ld", &c) == 1) {
            print_step(&s, wbk_impulse_step_counts(&s, (int32_t)c));
        } else if (line[0] != '\n') {
            fprintf(stderr, "bad command: %s", line);
            return 2;
        }
    }
    return 0;
}

static int timing(long reps)
{
    static double xs[MAX_STEPS];
    char line[256];
    unsigned long long b;
    double v_init = 0.0, t0, t1, sum = 0.0;
    long n = 0, r, i;
    volatile double sink;
    wbk_impulse_state s;

    while (fgets(line, sizeof line, stdin) && n < MAX_STEPS) {
        if (line[0] == 'v' && sscanf(line + 1, "%llx", &b) == 1) {
            v_init = from_bits(b);
        } else if (line[0] == 'x' && sscanf(line + 1, "%llx", &b) == 1) {
            xs[n++] = from_bits(b);
        }
    }
    if (n == 0) {
        fprintf(stderr, "no steps to time\n");
        return 2;
    }
    t0 = now_ns();
    for (r = 0; r < reps; r++) {
        wbk_impulse_init(&s, v_init);
        for (i = 0; i < n; i++) {
            sum += wbk_impulse_step(&s, xs[i]);
        }
    }
    t1 = now_ns();
    sink = sum;
    printf("%.6g %ld %016llx\n", (t1 - t0) / ((double)reps * (double)n), reps * n, to_bits(sink));
    return 0;
}
#else
static void print_step(const wbk_pulse_state *s, double u)
{
    printf("%016llx %d %d %ld %d\n", to_bits(u), s->status, s->reason, (long)s->n_pulses, s->fault);
}

static int replay(void)
{
    char line[256];
    unsigned long long a, b, c;
    long c1, c2, m;
    int32_t n;
    double U, d;
    wbk_pulse_state s;

    wbk_pulse_reset(&s);
    while (fgets(line, sizeof line, stdin)) {
        if (line[0] == 'r') {
            wbk_pulse_reset(&s);
        } else if (line[0] == 'x' && sscanf(line + 1, "%llx %llx", &a, &b) == 2) {
            print_step(&s, wbk_pulse_step(&s, from_bits(a), from_bits(b)));
        } else if (line[0] == 'c' && sscanf(line + 1, "%ld %ld", &c1, &c2) == 2) {
            print_step(&s, wbk_pulse_step_counts(&s, (int32_t)c1, (int32_t)c2));
        } else if (line[0] == 'i' && sscanf(line + 1, "%llx %llx %ld", &a, &b, &m) == 3) {
            wbk_pulse_idle(&s, from_bits(a), from_bits(b), (int32_t)m);
        } else if (line[0] == 'p' && sscanf(line + 1, "%llx %llx %llx", &a, &b, &c) == 3) {
            wbk_pulse_reset(&s);
            n = wbk_pulse_plan(&s, from_bits(a), from_bits(b), from_bits(c), &U, &d);
            printf("%ld %016llx %016llx %d\n", (long)n, to_bits(U), to_bits(d), s.fault);
            wbk_pulse_reset(&s);
        } else if (line[0] != '\n') {
            fprintf(stderr, "bad command: %s", line);
            return 2;
        }
    }
    return 0;
}

static int timing(long reps)
{
    static double th1[MAX_STEPS], th2[MAX_STEPS];
    char line[256];
    unsigned long long a, b;
    double t0, t1, sum = 0.0;
    long n = 0, r, i;
    volatile double sink;
    wbk_pulse_state s;

    while (fgets(line, sizeof line, stdin) && n < MAX_STEPS) {
        if (line[0] == 'x' && sscanf(line + 1, "%llx %llx", &a, &b) == 2) {
            th1[n] = from_bits(a);
            th2[n++] = from_bits(b);
        }
    }
    if (n == 0) {
        fprintf(stderr, "no steps to time\n");
        return 2;
    }
    t0 = now_ns();
    for (r = 0; r < reps; r++) {
        wbk_pulse_reset(&s);
        for (i = 0; i < n; i++) {
            sum += wbk_pulse_step(&s, th1[i], th2[i]);
        }
    }
    t1 = now_ns();
    sink = sum;
    printf("%.6g %ld %016llx\n", (t1 - t0) / ((double)reps * (double)n), reps * n, to_bits(sink));
    return 0;
}
#endif

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "time") == 0) {
        long reps = strtol(argv[2], NULL, 10);
        if (reps < 1) {
            fprintf(stderr, "REPS must be >= 1\n");
            return 2;
        }
        return timing(reps);
    }
    if (argc != 1) {
        fprintf(stderr, "usage: %s [time REPS] < commands\n", argv[0]);
        return 2;
    }
    return replay();
}
