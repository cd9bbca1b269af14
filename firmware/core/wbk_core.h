/*
 * wbk_core.h - the bench device's state machine (protocol version 1), board-independent.
 *
 * The board feeds every received byte to wbk_core_rx_byte, calls
 * wbk_core_tick from its sampling timer, and applies wbk_core_output after
 * each of these calls. All times are a free-running microsecond counter
 * (uint32, compared wrap-safely). Replies and Y frames are written into a
 * caller's buffer of WBK_MAX_LINE bytes; the board sends them.
 *
 * Behaviour (the specification is the docstring of workbook/lab/protocol.py):
 *  - "H <v>": answered "H 1 <name> <n_enc> <max_rate_hz> <watchdog_ms>", or "E V" if v != 1.
 *  - "S <p>": sampling every p us from now, sample 0 due at once (the board's
 *    next tick), output 0, watchdog re-armed (a latched trip cleared); "E P" if
 *    p < 1e6 / max_rate_hz, if p > WBK_PERIOD_MAX_US (an implementation limit),
 *    or for "S <p> L" (lock-step is the emulator's). An S while sampling restarts
 *    the run at k = 0.
 *  - "U <k> <d>": "E S" if not sampling, "E D" if d is outside [-32767, 32767]
 *    (output unchanged); else d is applied (held), and if k is the last sample
 *    sent, that sample counts as answered (no late flag on the next one).
 *  - "X": output 0, sampling stops, watchdog latch cleared, answered "X <k_last>"
 *    (the last sample sent since the last S, -1 if none; also when not sampling).
 *  - Any other type letter: "E C". A line too long, malformed or failing its
 *    CRC is dropped and counted and sets the bad_frame flag of the next sample.
 *    Malformed includes a wrong number of fields for H, S, U, X and a field out
 *    of its type's range (as workbook.lab.protocol's parsers): a version or a
 *    period outside [1, 2^32 - 1], k outside [0, 2^32 - 1], a duty outside the
 *    signed 32-bit range (inside it but beyond +-32767 is "E D").
 *  - Watchdog: no valid U for watchdog_ms while sampling (since S or the last
 *    valid U) sets the output to 0 and latches flag bit 0; a U is then still
 *    accepted but the output stays 0, until X or a new S.
 */
#ifndef WBK_CORE_H
#define WBK_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "wbk_proto.h"

/** Encoders served by version 1 (a Y frame of two fits in WBK_MAX_LINE). */
#define WBK_MAX_ENC 2
/** Longest device name (the handshake reply must fit in WBK_MAX_LINE). */
#define WBK_NAME_MAX 24
/** Full-scale duty. */
#define WBK_DUTY_MAX 32767
/** Longest sample period accepted (keeps every time difference below 2^31 us). */
#define WBK_PERIOD_MAX_US 1000000000u

/** Y frame flag bits (workbook.lab.protocol.FLAGS). */
#define WBK_FLAG_WATCHDOG 0x1u
#define WBK_FLAG_LATE 0x2u
#define WBK_FLAG_BAD_FRAME 0x4u
#define WBK_FLAG_LIMIT 0x8u

/** Device state; initialise with wbk_core_init, then treat as opaque. */
typedef struct {
    /* configuration */
    char name[WBK_NAME_MAX + 1];
    uint8_t n_enc;
    uint32_t max_rate_hz;
    uint32_t watchdog_ms;
    /* receiver */
    wbk_line_t line;
    uint32_t rx_crc;          /**< lines dropped for their CRC */
    uint32_t rx_malformed;    /**< lines dropped as malformed */
    uint8_t bad_since_sample; /**< a line was dropped since the last sample */
    /* sampling */
    uint8_t sampling;
    uint32_t run;             /**< incremented by each accepted S (lets a board restart its timer) */
    uint32_t period_us;
    uint32_t t0_us;           /**< time of the S */
    uint32_t next_due_us;     /**< absolute time the next sample is due */
    uint32_t k_next;          /**< index of the next sample */
    uint8_t have_last;        /**< a sample was sent since S */
    uint8_t answered;         /**< a U for the last sample sent has arrived */
    int32_t duty;
    /* watchdog */
    uint32_t last_u_us;       /**< time of S or of the last valid U */
    uint8_t tripped;
} wbk_core_t;

/**
 * Initialise a device.
 *
 * @param c           the state
 * @param name        1 to WBK_NAME_MAX printable characters, no space and no '*'
 * @param n_enc       number of encoders, 1 to WBK_MAX_ENC
 * @param max_rate_hz highest sample rate, 1 to 1000000
 * @param watchdog_ms watchdog time, 1 to 1000000
 * @return 1 on success, 0 if a parameter is out of range (c is then unusable)
 */
int wbk_core_init(wbk_core_t *c, const char *name, unsigned n_enc, uint32_t max_rate_hz, uint32_t watchdog_ms);

/**
 * One received byte.
 *
 * @param c      the state
 * @param byte   the byte
 * @param now_us the device clock
 * @param out    buffer of WBK_MAX_LINE bytes for a reply
 * @return the length of the reply written to out (0: none)
 */
size_t wbk_core_rx_byte(wbk_core_t *c, uint8_t byte, uint32_t now_us, char *out);

/**
 * The sampling timer: checks the watchdog and, if a sample is due, writes its Y frame.
 *
 * At most one sample per call; if calls were missed, the schedule skips the
 * missed instants (k stays consecutive, t_us tells the real time).
 *
 * @param c      the state
 * @param now_us the device clock (the instant the counts were read)
 * @param counts the n_enc encoder counts
 * @param limit  nonzero if a limit switch is closed
 * @param out    buffer of WBK_MAX_LINE bytes for the Y frame
 * @return the length of the frame written to out (0: no sample due, or not sampling)
 */
size_t wbk_core_tick(wbk_core_t *c, uint32_t now_us, const int32_t *counts, int limit, char *out);

/**
 * The duty to apply now.
 *
 * @param c the state
 * @return -32767 to 32767; 0 when not sampling or after the watchdog tripped
 */
int32_t wbk_core_output(const wbk_core_t *c);

/**
 * Lines dropped so far (too long, malformed, bad CRC).
 *
 * @param c the state
 * @return the count
 */
uint32_t wbk_core_bad_lines(const wbk_core_t *c);

/** Quadrature decoder (4x: every edge of A or B counts). */
typedef struct {
    uint32_t count;    /**< modulo 2^32; read it with wbk_quad_count */
    uint32_t illegal;  /**< transitions where A and B changed together (count unchanged) */
    uint8_t state;     /**< last (A << 1) | B */
} wbk_quad_t;

/**
 * Start a decoder at count 0.
 *
 * @param q  the decoder
 * @param ab the current inputs, (A << 1) | B
 */
void wbk_quad_init(wbk_quad_t *q, unsigned ab);

/**
 * New input levels: +1 when A leads B (00, 10, 11, 01, 00), -1 the other way,
 * 0 if unchanged; a change of both inputs is counted in q->illegal.
 *
 * @param q  the decoder
 * @param ab the inputs, (A << 1) | B (bits above 1 ignored)
 */
void wbk_quad_update(wbk_quad_t *q, unsigned ab);

/**
 * The count as a signed 32-bit number (wrapping).
 *
 * @param q the decoder
 * @return the count
 */
int32_t wbk_quad_count(const wbk_quad_t *q);

#endif /* WBK_CORE_H */
