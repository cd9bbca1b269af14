/*
 * wbk_proto.h - the bench's line protocol, version 1: CRC-8, line assembly,
 * frame parsing and formatting.
 *
 * The specification is the docstring of workbook/lab/protocol.py. A frame is
 * an ASCII line "<body>*<CC>\n": the body is fields separated by one space,
 * the first a single upper-case letter (the frame type); CC is the CRC-8/SMBUS
 * of the body's bytes as two upper-case hexadecimal digits; a line is at most
 * WBK_MAX_LINE bytes including the '\n'.
 *
 * Portable C99, no allocation, no stdio: integers are formatted and parsed by
 * hand. Nothing here keeps global state; every object is owned by the caller.
 */
#ifndef WBK_PROTO_H
#define WBK_PROTO_H

#include <stddef.h>
#include <stdint.h>

/** Protocol version implemented here. */
#define WBK_VERSION 1
/** Longest line in bytes, the '\n' included. */
#define WBK_MAX_LINE 64
/** Most fields after the frame type in one frame (a Y frame of two encoders has 5). */
#define WBK_MAX_ARGS 7

/** Results of wbk_line_push. */
enum {
    WBK_LINE_NONE = 0,     /**< byte stored (or skipped), no line yet */
    WBK_LINE_READY = 1,    /**< a complete line is in the assembler's buffer */
    WBK_LINE_OVERLONG = 2  /**< the line just exceeded WBK_MAX_LINE: it is dropped up to its '\n' */
};

/** Results of wbk_parse_line. */
enum {
    WBK_PARSE_OK = 0,
    WBK_PARSE_CRC = 1,       /**< well-formed trailer, wrong checksum */
    WBK_PARSE_MALFORMED = 2  /**< no "*CC" trailer, empty body, bad spacing, bad type, too many fields */
};

/**
 * CRC-8/SMBUS (polynomial 0x07, initial value 0, no reflection, no final XOR).
 *
 * @param data bytes (may be NULL when n is 0)
 * @param n    number of bytes
 * @return the CRC; the check value of "123456789" is 0xF4
 */
uint8_t wbk_crc8(const uint8_t *data, size_t n);

/** Line assembler: bytes in, complete lines out. */
typedef struct {
    char buf[WBK_MAX_LINE];  /**< the line without its '\n', NUL-terminated when ready */
    uint8_t len;             /**< bytes of the line so far */
    uint8_t ready;           /**< the buffer holds a complete line (cleared by the next push) */
    uint8_t discarding;      /**< dropping an over-long line up to its '\n' */
    uint32_t overlong;       /**< over-long lines dropped so far */
} wbk_line_t;

/**
 * Empty the assembler and zero its counter.
 *
 * @param l the assembler
 */
void wbk_line_init(wbk_line_t *l);

/**
 * Feed one received byte.
 *
 * @param l    the assembler
 * @param byte the byte
 * @return WBK_LINE_READY when byte was the '\n' of a line of at most
 *         WBK_MAX_LINE bytes (then l->buf holds the line without '\n' and
 *         l->len its length, until the next call); WBK_LINE_OVERLONG once per
 *         line that grows beyond WBK_MAX_LINE (counted in l->overlong; its
 *         remaining bytes up to '\n' are skipped); WBK_LINE_NONE otherwise
 */
int wbk_line_push(wbk_line_t *l, uint8_t byte);

/** One field of a frame: a slice of the line (not NUL-terminated). */
typedef struct {
    const char *p;
    uint8_t n;
} wbk_field_t;

/** A parsed frame: its type letter and its fields (slices of the line). */
typedef struct {
    char type;
    uint8_t nargs;
    wbk_field_t arg[WBK_MAX_ARGS];
} wbk_frame_t;

/**
 * Check and split one line (without its '\n').
 *
 * @param line the line's bytes
 * @param len  its length
 * @param f    the frame filled on success (its fields point into line)
 * @return WBK_PARSE_OK, WBK_PARSE_CRC or WBK_PARSE_MALFORMED
 */
int wbk_parse_line(const char *line, size_t len, wbk_frame_t *f);

/**
 * A field as a decimal integer: an optional '-' then 1 to 18 digits.
 *
 * @param f   the field
 * @param out the value on success
 * @return 1 on success, 0 if the field is not such an integer
 */
int wbk_field_int(const wbk_field_t *f, int64_t *out);

/**
 * Whether a field equals a NUL-terminated string.
 *
 * @param f the field
 * @param s the string
 * @return 1 if equal, else 0
 */
int wbk_field_is(const wbk_field_t *f, const char *s);

/** Frame writer over a caller's buffer of at least WBK_MAX_LINE bytes. */
typedef struct {
    char *buf;
    uint8_t len;
    uint8_t overflow;  /**< a field did not fit: wbk_w_end returns 0 */
} wbk_writer_t;

/**
 * Start a frame of the given type.
 *
 * @param w    the writer
 * @param buf  output buffer, at least WBK_MAX_LINE bytes
 * @param type the frame type (an upper-case letter)
 */
void wbk_w_begin(wbk_writer_t *w, char *buf, char type);

/** Append " <v>" in decimal. */
void wbk_w_u32(wbk_writer_t *w, uint32_t v);

/** Append " <v>" in decimal, with '-' when negative. */
void wbk_w_i32(wbk_writer_t *w, int32_t v);

/** Append " <v>" in upper-case hexadecimal without leading zeros ("0" for 0). */
void wbk_w_hex(wbk_writer_t *w, uint32_t v);

/** Append " <s>" (s NUL-terminated, copied as is). */
void wbk_w_str(wbk_writer_t *w, const char *s);

/**
 * Close the frame with "*CC\n".
 *
 * @param w the writer
 * @return the frame's length in bytes ('\n' included), 0 if it did not fit
 *         in WBK_MAX_LINE bytes (nothing must then be sent)
 */
size_t wbk_w_end(wbk_writer_t *w);

/**
 * Format v in decimal into out (no NUL), the building block of the writer.
 *
 * @param out at least 10 bytes
 * @param v   the value
 * @return the number of characters written (1 to 10)
 */
size_t wbk_fmt_u32(char *out, uint32_t v);

#endif /* WBK_PROTO_H */
