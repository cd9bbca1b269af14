/*
 * wbk_proto.c - CRC-8, line assembly, frame parsing and formatting (see wbk_proto.h).
 */
#include "wbk_proto.h"

/*
 * CRC-8/SMBUS one nibble at a time: NIBBLE[h] is the register after four
 * shift steps starting from h << 4 (polynomial 0x07). Two lookups per byte,
 * a 16-byte table instead of 256.
 */
static const uint8_t NIBBLE[16] = {
    0x00, 0x07, 0x0E, 0x09, 0x1C, 0x1B, 0x12, 0x15,
    0x38, 0x3F, 0x36, 0x31, 0x24, 0x23, 0x2A, 0x2D
};

static const char HEX[16] = {
    '0', '1', '2', '3', '4', '5', '6', '7', '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'
};

uint8_t wbk_crc8(const uint8_t *data, size_t n)
{
    uint8_t crc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        crc ^= data[i];
        crc = (uint8_t)((crc << 4) ^ NIBBLE[crc >> 4]);
        crc = (uint8_t)((crc << 4) ^ NIBBLE[crc >> 4]);
    }
    return crc;
}

/* ---- line assembler ---------------------------------------------------- */

void wbk_line_init(wbk_line_t *l)
{
    l->len = 0;
    l->ready = 0;
    l->discarding = 0;
    l->overlong = 0;
    l->buf[0] = '\0';
}

int wbk_line_push(wbk_line_t *l, uint8_t byte)
{
    if (l->ready) {            /* the previous call delivered a line */
        l->ready = 0;
        l->len = 0;
    }
    if (l->discarding) {       /* skip the rest of an over-long line */
        if (byte == '\n') {
            l->discarding = 0;
            l->len = 0;
        }
        return WBK_LINE_NONE;
    }
    if (byte == '\n') {
        l->buf[l->len] = '\0';
        l->ready = 1;
        return WBK_LINE_READY;
    }
    if (l->len >= WBK_MAX_LINE - 1) {  /* no room left for the '\n' */
        l->discarding = 1;
        l->len = 0;
        l->overlong++;
        return WBK_LINE_OVERLONG;
    }
    l->buf[l->len++] = (char)byte;
    return WBK_LINE_NONE;
}

/* ---- parsing ------------------------------------------------------------- */

static int hex_value(char ch)
{
    if (ch >= '0' && ch <= '9') {
        return ch - '0';
    }
    if (ch >= 'A' && ch <= 'F') {
        return ch - 'A' + 10;
    }
    return -1;                 /* lower case is not allowed: "two upper-case hexadecimal digits" */
}

/* A field character: printable ASCII except the space and the '*'. */
static int field_char(char ch)
{
    return ch > ' ' && ch <= '~' && ch != '*';
}

/* Split body[0..n) at single spaces into f; 0 if malformed. */
static int split_fields(const char *body, size_t n, wbk_frame_t *f)
{
    size_t i = 2, start;
    if (body[0] < 'A' || body[0] > 'Z' || (n > 1 && body[1] != ' ')) {
        return 0;
    }
    f->type = body[0];
    f->nargs = 0;
    if (n == 1) {
        return 1;
    }
    while (i <= n) {           /* one field per pass, starting at i */
        start = i;
        while (i < n && field_char(body[i])) {
            i++;
        }
        if (i == start || (i < n && body[i] != ' ') || f->nargs == WBK_MAX_ARGS) {
            return 0;          /* empty field (double or trailing space), bad byte, too many */
        }
        f->arg[f->nargs].p = body + start;
        f->arg[f->nargs].n = (uint8_t)(i - start);
        f->nargs++;
        i++;                   /* skip the space (or step past the end) */
    }
    return 1;
}

int wbk_parse_line(const char *line, size_t len, wbk_frame_t *f)
{
    int hi, lo;
    size_t body;
    if (len < 4 || len > WBK_MAX_LINE - 1 || line[len - 3] != '*') {
        return WBK_PARSE_MALFORMED;
    }
    hi = hex_value(line[len - 2]);
    lo = hex_value(line[len - 1]);
    if (hi < 0 || lo < 0) {
        return WBK_PARSE_MALFORMED;
    }
    body = len - 3;
    if (wbk_crc8((const uint8_t *)line, body) != (uint8_t)(hi * 16 + lo)) {
        return WBK_PARSE_CRC;
    }
    return split_fields(line, body, f) ? WBK_PARSE_OK : WBK_PARSE_MALFORMED;
}

int wbk_field_int(const wbk_field_t *f, int64_t *out)
{
    size_t i = 0;
    int neg = 0;
    int64_t v = 0;
    if (f->n > 0 && f->p[0] == '-') {
        neg = 1;
        i = 1;
    }
    if (f->n == i || f->n - i > 18) {
        return 0;
    }
    for (; i < f->n; i++) {
        char ch = f->p[i];
        if (ch < '0' || ch > '9') {
            return 0;
        }
        v = v * 10 + (ch - '0');
    }
    *out = neg ? -v : v;
    return 1;
}

int wbk_field_is(const wbk_field_t *f, const char *s)
{
    size_t i;
    for (i = 0; i < f->n; i++) {
        if (s[i] != f->p[i]) {  /* also stops at the NUL of a shorter s */
            return 0;
        }
    }
    return s[f->n] == '\0';
}

/* ---- formatting ---------------------------------------------------------- */

size_t wbk_fmt_u32(char *out, uint32_t v)
{
    char tmp[10];
    size_t n = 0, i;
    do {
        tmp[n++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0);
    for (i = 0; i < n; i++) {
        out[i] = tmp[n - 1 - i];
    }
    return n;
}

void wbk_w_begin(wbk_writer_t *w, char *buf, char type)
{
    w->buf = buf;
    w->buf[0] = type;
    w->len = 1;
    w->overflow = 0;
}

/* Room for a field of n characters, its leading space and the "*CC\n" trailer. */
static int room(wbk_writer_t *w, size_t n)
{
    if (w->overflow || (size_t)w->len + 1 + n + 4 > WBK_MAX_LINE) {
        w->overflow = 1;
        return 0;
    }
    return 1;
}

static void put_chars(wbk_writer_t *w, const char *s, size_t n)
{
    size_t i;
    if (!room(w, n)) {
        return;
    }
    w->buf[w->len++] = ' ';
    for (i = 0; i < n; i++) {
        w->buf[w->len++] = s[i];
    }
}

void wbk_w_u32(wbk_writer_t *w, uint32_t v)
{
    char tmp[10];
    put_chars(w, tmp, wbk_fmt_u32(tmp, v));
}

void wbk_w_i32(wbk_writer_t *w, int32_t v)
{
    char tmp[11];
    size_t n = 0;
    uint32_t mag = (uint32_t)v;
    if (v < 0) {
        tmp[n++] = '-';
        mag = 0u - mag;        /* |v| modulo 2^32: also right for INT32_MIN */
    }
    n += wbk_fmt_u32(tmp + n, mag);
    put_chars(w, tmp, n);
}

void wbk_w_hex(wbk_writer_t *w, uint32_t v)
{
    char tmp[8];
    size_t n = 0;
    int shift;
    for (shift = 28; shift >= 0; shift -= 4) {
        unsigned d = (unsigned)(v >> shift) & 0xFu;
        if (d != 0 || n != 0 || shift == 0) {
            tmp[n++] = HEX[d];
        }
    }
    put_chars(w, tmp, n);
}

void wbk_w_str(wbk_writer_t *w, const char *s)
{
    size_t n = 0;
    while (s[n] != '\0' && n < WBK_MAX_LINE) {
        n++;
    }
    put_chars(w, s, n);
}

size_t wbk_w_end(wbk_writer_t *w)
{
    uint8_t crc;
    if (w->overflow || (size_t)w->len + 4 > WBK_MAX_LINE) {
        return 0;
    }
    crc = wbk_crc8((const uint8_t *)w->buf, w->len);
    w->buf[w->len++] = '*';
    w->buf[w->len++] = HEX[crc >> 4];
    w->buf[w->len++] = HEX[crc & 0xFu];
    w->buf[w->len++] = '\n';
    return w->len;
}
