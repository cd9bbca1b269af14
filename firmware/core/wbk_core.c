/*
 * wbk_core.c - the device state machine and the quadrature decoder (see wbk_core.h).
 */
#include "wbk_core.h"

#define U32_MAX 0xFFFFFFFFll
#define I32_MIN (-0x7FFFFFFFll - 1)
#define I32_MAX 0x7FFFFFFFll

/* a reached b on a wrapping microsecond clock (valid while |a - b| < 2^31 us) */
static int reached(uint32_t a, uint32_t b)
{
    return (uint32_t)(a - b) < 0x80000000u;
}

static int32_t to_i32(uint32_t u)
{
    return u <= 0x7FFFFFFFu ? (int32_t)u : -(int32_t)(~u) - 1;
}

int wbk_core_init(wbk_core_t *c, const char *name, unsigned n_enc, uint32_t max_rate_hz, uint32_t watchdog_ms)
{
    size_t n = 0;
    if (name == 0 || n_enc < 1 || n_enc > WBK_MAX_ENC || max_rate_hz < 1 || max_rate_hz > 1000000u || watchdog_ms < 1 ||
        watchdog_ms > 1000000u) {
        return 0;
    }
    while (name[n] != '\0') {
        if (n == WBK_NAME_MAX || name[n] <= ' ' || name[n] > '~' || name[n] == '*') {
            return 0;
        }
        c->name[n] = name[n];
        n++;
    }
    if (n == 0) {
        return 0;
    }
    c->name[n] = '\0';
    c->n_enc = (uint8_t)n_enc;
    c->max_rate_hz = max_rate_hz;
    c->watchdog_ms = watchdog_ms;
    wbk_line_init(&c->line);
    c->rx_crc = c->rx_malformed = 0;
    c->bad_since_sample = 0;
    c->sampling = 0;
    c->run = 0;
    c->period_us = c->t0_us = c->next_due_us = c->k_next = 0;
    c->have_last = c->answered = 0;
    c->duty = 0;
    c->last_u_us = 0;
    c->tripped = 0;
    return 1;
}

int32_t wbk_core_output(const wbk_core_t *c)
{
    return (c->sampling && !c->tripped) ? c->duty : 0;
}

uint32_t wbk_core_bad_lines(const wbk_core_t *c)
{
    return c->line.overlong + c->rx_crc + c->rx_malformed;
}

static void check_watchdog(wbk_core_t *c, uint32_t now)
{
    if (c->sampling && !c->tripped && (uint32_t)(now - c->last_u_us) >= c->watchdog_ms * 1000u) {
        c->tripped = 1;
        c->duty = 0;
    }
}

static size_t error_frame(char *out, const char *code)
{
    wbk_writer_t w;
    wbk_w_begin(&w, out, 'E');
    wbk_w_str(&w, code);
    return wbk_w_end(&w);
}

/* A frame that is well-formed but not acted on as a command: dropped and counted. */
static size_t drop_malformed(wbk_core_t *c)
{
    c->rx_malformed++;
    c->bad_since_sample = 1;
    return 0;
}

static size_t cmd_hello(wbk_core_t *c, const wbk_frame_t *f, char *out)
{
    wbk_writer_t w;
    int64_t v;
    if (f->nargs != 1 || !wbk_field_int(&f->arg[0], &v) || v < 1 || v > U32_MAX) {
        return drop_malformed(c);
    }
    if (v != WBK_VERSION) {
        return error_frame(out, "V");
    }
    wbk_w_begin(&w, out, 'H');
    wbk_w_u32(&w, WBK_VERSION);
    wbk_w_str(&w, c->name);
    wbk_w_u32(&w, c->n_enc);
    wbk_w_u32(&w, c->max_rate_hz);
    wbk_w_u32(&w, c->watchdog_ms);
    return wbk_w_end(&w);
}

static size_t cmd_start(wbk_core_t *c, const wbk_frame_t *f, uint32_t now, char *out)
{
    int64_t p;
    if (f->nargs < 1 || f->nargs > 2 || !wbk_field_int(&f->arg[0], &p) || p < 1 || p > U32_MAX ||
        (f->nargs == 2 && !wbk_field_is(&f->arg[1], "L"))) {
        return drop_malformed(c);
    }
    /* p < 1e6 / max_rate_hz  <=>  p * max_rate_hz < 1e6 (exact in integers) */
    if (f->nargs == 2 || p > (int64_t)WBK_PERIOD_MAX_US || p * (int64_t)c->max_rate_hz < 1000000) {
        return error_frame(out, "P");
    }
    c->sampling = 1;
    c->run++;
    c->period_us = (uint32_t)p;
    c->t0_us = c->next_due_us = now;
    c->k_next = 0;
    c->have_last = 0;
    c->answered = 1;
    c->duty = 0;
    c->last_u_us = now;
    c->tripped = 0;            /* the watchdog is re-armed */
    c->bad_since_sample = 0;
    return 0;
}

static size_t cmd_output(wbk_core_t *c, const wbk_frame_t *f, uint32_t now, char *out)
{
    int64_t k, d;
    if (f->nargs != 2 || !wbk_field_int(&f->arg[0], &k) || !wbk_field_int(&f->arg[1], &d) || k < 0 ||
        k > U32_MAX || d < I32_MIN || d > I32_MAX) {
        return drop_malformed(c);
    }
    if (!c->sampling) {
        return error_frame(out, "S");
    }
    if (d < -WBK_DUTY_MAX || d > WBK_DUTY_MAX) {
        return error_frame(out, "D");
    }
    check_watchdog(c, now);    /* a U after the deadline does not rescue the run */
    if (!c->tripped) {
        c->duty = (int32_t)d;
        c->last_u_us = now;
    }
    if (c->have_last && (uint32_t)k == c->k_next - 1u) {
        c->answered = 1;
    }
    return 0;
}

static size_t cmd_stop(wbk_core_t *c, const wbk_frame_t *f, char *out)
{
    wbk_writer_t w;
    if (f->nargs != 0) {
        return drop_malformed(c);
    }
    c->sampling = 0;           /* also when not sampling: the answer says which sample was the last */
    c->duty = 0;
    c->tripped = 0;
    wbk_w_begin(&w, out, 'X');
    if (c->have_last) {
        wbk_w_u32(&w, c->k_next - 1u);
    } else {
        wbk_w_i32(&w, -1);
    }
    return wbk_w_end(&w);
}

static size_t dispatch(wbk_core_t *c, const wbk_frame_t *f, uint32_t now, char *out)
{
    switch (f->type) {
    case 'H':
        return cmd_hello(c, f, out);
    case 'S':
        return cmd_start(c, f, now, out);
    case 'U':
        return cmd_output(c, f, now, out);
    case 'X':
        return cmd_stop(c, f, out);
    default:
        return error_frame(out, "C");
    }
}

size_t wbk_core_rx_byte(wbk_core_t *c, uint8_t byte, uint32_t now_us, char *out)
{
    wbk_frame_t f;
    int r = wbk_line_push(&c->line, byte);
    if (r == WBK_LINE_OVERLONG) {
        c->bad_since_sample = 1;
        return 0;
    }
    if (r != WBK_LINE_READY) {
        return 0;
    }
    r = wbk_parse_line(c->line.buf, c->line.len, &f);
    if (r == WBK_PARSE_CRC) {
        c->rx_crc++;
        c->bad_since_sample = 1;
        return 0;
    }
    if (r != WBK_PARSE_OK) {
        return drop_malformed(c);
    }
    return dispatch(c, &f, now_us, out);
}

size_t wbk_core_tick(wbk_core_t *c, uint32_t now_us, const int32_t *counts, int limit, char *out)
{
    wbk_writer_t w;
    uint32_t flags = 0, behind;
    unsigned i;
    if (!c->sampling) {
        return 0;
    }
    check_watchdog(c, now_us);
    if (!reached(now_us, c->next_due_us)) {
        return 0;
    }
    flags |= c->tripped ? WBK_FLAG_WATCHDOG : 0u;
    flags |= (c->have_last && !c->answered) ? WBK_FLAG_LATE : 0u;
    flags |= c->bad_since_sample ? WBK_FLAG_BAD_FRAME : 0u;
    flags |= limit ? WBK_FLAG_LIMIT : 0u;
    wbk_w_begin(&w, out, 'Y');
    wbk_w_u32(&w, c->k_next);
    wbk_w_u32(&w, now_us - c->t0_us);
    for (i = 0; i < c->n_enc; i++) {
        wbk_w_i32(&w, counts[i]);
    }
    wbk_w_hex(&w, flags);
    c->k_next++;
    c->have_last = 1;
    c->answered = 0;
    c->bad_since_sample = 0;
    c->next_due_us += c->period_us;
    behind = now_us - c->next_due_us;
    if (behind < 0x80000000u) {  /* missed instants: the next one strictly after now */
        c->next_due_us += (behind / c->period_us + 1u) * c->period_us;
    }
    return wbk_w_end(&w);
}

/* ---- quadrature decoder ---------------------------------------------------- */

#define QX 2  /* marks an illegal transition */

/* QUAD[(old << 2) | new], states (A << 1) | B; forward (A leads) is 0 -> 2 -> 3 -> 1 -> 0. */
static const int8_t QUAD[16] = {
    0, -1, +1, QX,   /* from 00 */
    +1, 0, QX, -1,   /* from 01 */
    -1, QX, 0, +1,   /* from 10 */
    QX, +1, -1, 0    /* from 11 */
};

void wbk_quad_init(wbk_quad_t *q, unsigned ab)
{
    q->count = 0;
    q->illegal = 0;
    q->state = (uint8_t)(ab & 3u);
}

void wbk_quad_update(wbk_quad_t *q, unsigned ab)
{
    int8_t step;
    ab &= 3u;
    step = QUAD[(q->state << 2) | ab];
    if (step == QX) {
        q->illegal++;
    } else if (step > 0) {
        q->count++;
    } else if (step < 0) {
        q->count--;            /* modulo 2^32, read back as signed */
    }
    q->state = (uint8_t)ab;
}

int32_t wbk_quad_count(const wbk_quad_t *q)
{
    return to_i32(q->count);
}
