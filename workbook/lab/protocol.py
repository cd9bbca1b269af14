"""The bench's line protocol, version 1 (the one specification: firmware, emulator and host follow it).

Frames are ASCII lines ``<body>*<CC>\\n``: ``body`` is fields separated by one
space, the first a single upper-case letter (the frame type); ``CC`` is the
CRC-8 of the body's bytes (polynomial 0x07, initial value 0, no reflection,
no final XOR: CRC-8/SMBUS) as two upper-case hexadecimal digits. A line is at
most :data:`MAX_LINE` bytes including ``\\n``. A receiver reads up to ``\\n``;
a line that is too long, malformed or fails its CRC is dropped (never acted
on) and counted. A dropped byte therefore spoils at most the frame it was in
(or merges two frames into one bad line), and a lost frame shows as a gap in
the sample index ``k``.

Host to device
--------------
``H <version>``
    Handshake. The device answers ``H <version> <name> <n_enc> <max_rate_hz> <watchdog_ms>``
    (``name`` without spaces) or ``E V`` if it does not speak ``version``.
``S <period_us>``
    Start sampling every ``period_us`` microseconds (the device's own clock); the
    output starts at zero and the watchdog is re-armed. ``E P`` if the period is
    below ``1e6 / max_rate_hz``.
``U <k> <duty>``
    The output for sample ``k`` (the answer to ``Y k``): ``duty`` an integer in
    ``[-32767, 32767]`` (full scale = the bench's ``u_max``), applied on receipt and
    held. ``E D`` if out of range (the output is then unchanged).
``X``
    Stop: output zero, stop sampling. The device answers ``X <k_last>``.

Device to host
--------------
``Y <k> <t_us> <c_1> ... <c_n> <flags>``
    Sample ``k`` (0, 1, ... since ``S``), taken at device time ``t_us`` (microseconds
    since ``S``), encoder counts ``c_i`` (signed 32 bit), ``flags`` a hexadecimal bit
    field (:data:`FLAGS`): bit 0 the watchdog has tripped, bit 1 no ``U`` for
    sample ``k - 1`` arrived before sample ``k`` was taken (the previous output was
    held), bit 2 a bad line was received since the last sample, bit 3 a limit switch
    is closed.
``E <code>``
    A refused command (``V`` version, ``P`` period, ``D`` duty, ``C`` unknown command,
    ``S`` not sampling).

Watchdog
--------
If no valid ``U`` arrives for ``watchdog_ms`` while sampling, the device sets the
output to zero and latches bit 0 in every later sample; only ``X`` and a new ``S``
clear it. The host stops a run on the first sample with the bit set.

Rates
-----
A ``Y`` frame of two encoders is at most 53 bytes and a ``U`` frame 23 (version 1
serves at most two encoders within :data:`MAX_LINE`): at 1 kHz that is 53 kB/s up
and 23 kB/s down, which a USB CDC serial port (the Raspberry
Pi Pico of ``firmware/``) carries easily; a 115200-baud UART (11.5 kB/s) carries about 200 Hz.

Lock-step (emulator only)
-------------------------
``S <period_us> L`` makes the emulator (:mod:`workbook.lab.emulator`) take sample
``k + 1`` only when ``U k`` (or a bad line in its place) has arrived, so a test
runs as fast as possible and gives the same samples on any machine; a board
answers ``E P``.

Fields
------
Integers are written in decimal (an optional leading ``-``, digits only): ``k``
and ``t_us`` are unsigned 32 bit (``t_us`` wraps around after 71.6 minutes),
the counts signed 32 bit, the duty in ``[-32767, 32767]``; the flags field is
hexadecimal; ``k_last`` of ``X`` is -1 if no sample was taken. A frame whose
fields do not fit its type is malformed.

In Python
---------
:func:`encode` and :func:`decode` make and check lines; one builder and one
parser per frame type (``hello``/``parse_hello_request``, ``hello_reply``/
``parse_hello``, ``start_frame``/``parse_start``, ``output_frame``/``parse_output``,
``stop_frame``/``parse_stop``, ``stopped_frame``/``parse_stopped``,
``sample_frame``/``parse_sample``, ``error_frame``/``parse_error``); a
:class:`LineReader` cuts a byte stream into lines. Every refusal of a received
line is a :class:`FrameError`.
"""
from __future__ import annotations

import re
from typing import NamedTuple

from ..core.errors import ParameterError, ParameterTypeError
from ..core.validate import check_int
from .device import FULL_SCALE, DeviceError

__all__ = ["VERSION", "MAX_LINE", "FLAGS", "ERRORS", "crc8", "FrameError", "encode", "decode", "flag_bits",
           "flag_names", "Hello", "hello", "parse_hello_request", "hello_reply", "parse_hello", "start_frame",
           "parse_start", "output_frame", "parse_output", "stop_frame", "parse_stop", "stopped_frame",
           "parse_stopped", "sample_frame", "parse_sample", "error_frame", "parse_error", "LineReader"]

#: Protocol version of this module.
VERSION = 1

#: Longest line, ``\n`` included (bytes).
MAX_LINE = 64

#: Flag names by bit of a ``Y`` frame's flags field.
FLAGS = {0: "watchdog", 1: "late", 2: "bad_frame", 3: "limit"}

#: Meaning of the code of an ``E`` frame.
ERRORS = {"V": "protocol version not spoken", "P": "period refused", "D": "duty out of range",
          "C": "unknown command", "S": "not sampling"}

_U32 = 2 ** 32 - 1
_I32 = (-2 ** 31, 2 ** 31 - 1)
_INT = re.compile(r"-?[0-9]+\Z")
_HEX = re.compile(r"[0-9A-Fa-f]{1,8}\Z")
_HEX2 = b"0123456789ABCDEF"


def crc8(data: bytes) -> int:
    """CRC-8/SMBUS of ``data`` (polynomial 0x07, init 0, no reflection, no final XOR).

    The check value of ``b"123456789"`` is 0xF4.

    Parameters
    ----------
    data : bytes
        The bytes (a frame's body).

    Returns
    -------
    int
        The CRC, 0 ... 255.
    """
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


class FrameError(DeviceError):
    """A received line that is not a valid frame (too long, malformed, bad CRC); it is dropped.

    Parameters
    ----------
    kind : str
        ``"too long"``, ``"malformed"`` or ``"crc"``.
    message : str
        What is wrong with the line; the error's message is ``"<kind>: <message>"``.

    Attributes
    ----------
    kind : str
        ``"too long"``, ``"malformed"`` or ``"crc"``.
    """

    def __init__(self, kind: str, message: str):
        super().__init__(f"{kind}: {message}")
        self.kind = kind


# -- lines
def _field(value) -> bytes:
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise ParameterTypeError(f"a frame field must be an int or a str, got {type(value).__name__}")
    text = str(value)
    if not text or not all(0x21 <= ord(c) <= 0x7E for c in text):
        raise ParameterError(f"a frame field must be non-empty printable ASCII without spaces, got {text!r}")
    return text.encode("ascii")


def encode(*fields) -> bytes:
    """The line ``<fields joined by one space>*<CC>\\n`` of a frame.

    Parameters
    ----------
    *fields : int or str
        The frame type (one upper-case letter) and its fields.

    Returns
    -------
    bytes
        The line, at most :data:`MAX_LINE` bytes.

    Raises
    ------
    ParameterError
        For no field, a type that is not one upper-case letter, an empty field or one
        with a space or a non-printable character, or a line over :data:`MAX_LINE` bytes.
    ParameterTypeError
        For a field that is neither an int nor a str.
    """
    if not fields:
        raise ParameterError("a frame needs at least its type letter")
    body = b" ".join(_field(f) for f in fields)
    if not (isinstance(fields[0], str) and len(fields[0]) == 1 and "A" <= fields[0] <= "Z"):
        raise ParameterError(f"the frame type must be one upper-case letter, got {fields[0]!r}")
    if len(body) + 4 > MAX_LINE:
        raise ParameterError(f"a frame body must be at most {MAX_LINE - 4} bytes (lines <= MAX_LINE = {MAX_LINE}), "
                             f"got {len(body)}: {body[:20]!r}...")
    return body + b"*%02X\n" % crc8(body)


def decode(line: bytes) -> tuple[str, ...]:
    """The fields of a received line (its type letter first).

    Parameters
    ----------
    line : bytes
        One line, ``\\n`` included.

    Returns
    -------
    tuple of str
        The fields.

    Raises
    ------
    FrameError
        ``kind = "too long"`` over :data:`MAX_LINE` bytes; ``"malformed"`` for no
        ``\\n`` at the end, no ``*CC`` before it (two upper-case hexadecimal digits),
        a byte outside printable ASCII, an empty field (two spaces, a leading or
        trailing space), a type that is not one upper-case letter; ``"crc"`` if
        ``CC`` is not the body's CRC-8.
    """
    if len(line) > MAX_LINE:
        raise FrameError("too long", f"{len(line)} bytes > MAX_LINE = {MAX_LINE}")
    if len(line) < 5 or line[-1:] != b"\n" or line[-4:-3] != b"*":
        raise FrameError("malformed", f"not <body>*<CC>\\n: {line[:20]!r}")
    body, cc = line[:-4], line[-3:-1]
    if any(c not in _HEX2 for c in cc):
        raise FrameError("malformed", f"the CRC {cc!r} is not two upper-case hexadecimal digits")
    if any(not 0x20 <= c <= 0x7E for c in body):
        raise FrameError("malformed", f"a byte outside printable ASCII in {body[:20]!r}")
    fields = body.decode("ascii").split(" ")
    if not all(fields):
        raise FrameError("malformed", f"an empty field (fields are separated by one space) in {body[:20]!r}")
    if not (len(fields[0]) == 1 and "A" <= fields[0] <= "Z"):
        raise FrameError("malformed", f"the type {fields[0][:8]!r} is not one upper-case letter")
    if int(cc, 16) != crc8(body):
        raise FrameError("crc", f"{cc.decode()} is not the CRC-8 {crc8(body):02X} of {body[:20]!r}")
    return tuple(fields)


# -- fields
def _check_fields(fields, kind: str, n: int | tuple) -> None:
    counts = (n,) if isinstance(n, int) else n
    if not fields or fields[0] != kind or len(fields) not in counts:
        raise FrameError("malformed", f"expected a {kind} frame of {' or '.join(map(str, counts))} fields, "
                                      f"got {' '.join(fields)[:40]!r}")


def _int(text: str, what: str, lo: int, hi: int) -> int:
    if not _INT.match(text):
        raise FrameError("malformed", f"{what} must be a decimal integer, got {text[:12]!r}")
    value = int(text)
    if not lo <= value <= hi:
        raise FrameError("malformed", f"{what} must be in [{lo}, {hi}], got {value}")
    return value


def _arg(value, name: str, lo: int, hi: int) -> int:
    return check_int(value, name, lo, hi)


def flag_bits(flags) -> int:
    """The flags field of a set of flag names (:data:`FLAGS`), or an int checked against them.

    Parameters
    ----------
    flags : int or iterable of str
        A flags field (bit ``i`` is ``FLAGS[i]``) or flag names (``"watchdog"``, ``"late"``,
        ``"bad_frame"``, ``"limit"``).

    Returns
    -------
    int
        The flags field, ``0 ... 2 ** len(FLAGS) - 1``.

    Raises
    ------
    ParameterError
        For an unknown name or bit.
    """
    if isinstance(flags, int) and not isinstance(flags, bool):
        if not 0 <= flags < 2 ** len(FLAGS):
            raise ParameterError(f"flags must be in [0, {2 ** len(FLAGS) - 1}] (bits {FLAGS}), got {flags}")
        return flags
    bits = {name: bit for bit, name in FLAGS.items()}
    unknown = set(flags) - set(bits)
    if unknown:
        raise ParameterError(f"unknown flags {sorted(unknown)}; known: {sorted(bits)}")
    return sum(1 << bits[name] for name in set(flags))


def flag_names(bits: int) -> frozenset:
    """The flag names (:data:`FLAGS`) of a flags field (bits beyond them are ignored).

    Parameters
    ----------
    bits : int
        The flags field (bit ``i`` is ``FLAGS[i]``).

    Returns
    -------
    frozenset of str
        The names of the bits that are set.
    """
    return frozenset(name for bit, name in FLAGS.items() if bits >> bit & 1)


# -- frames: host to device
def hello(version: int = VERSION) -> bytes:
    """``H <version>``: the host's handshake.

    Parameters
    ----------
    version : int
        Protocol version the host speaks (default :data:`VERSION`), unsigned 32 bit, >= 1.

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        If ``version`` is out of range.
    """
    return encode("H", _arg(version, "version", 1, _U32))


def parse_hello_request(fields) -> int:
    """The version of a host's ``H <version>``.

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    int
        The version the host asks for.

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type, field count or a version out of range.
    """
    _check_fields(fields, "H", 2)
    return _int(fields[1], "version", 1, _U32)


def start_frame(period_us: int, lockstep: bool = False) -> bytes:
    """``S <period_us>`` (``S <period_us> L`` in lock-step, emulator only).

    Parameters
    ----------
    period_us : int
        Sample period (µs), unsigned 32 bit, >= 1.
    lockstep : bool
        Ask for lock-step (emulator only; a board answers ``E P``).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        If ``period_us`` is out of range.
    """
    period_us = _arg(period_us, "period_us", 1, _U32)
    return encode("S", period_us, "L") if lockstep else encode("S", period_us)


def parse_start(fields) -> tuple[int, bool]:
    """``(period_us, lockstep)`` of an ``S`` frame.

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    period_us : int
        Sample period (µs).
    lockstep : bool
        True for ``S <period_us> L``.

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or field count, a period out of range, a third field other than ``L``.
    """
    _check_fields(fields, "S", (2, 3))
    if len(fields) == 3 and fields[2] != "L":
        raise FrameError("malformed", f"the third field of S must be L (lock-step), got {fields[2][:8]!r}")
    return _int(fields[1], "period_us", 1, _U32), len(fields) == 3


def output_frame(k: int, duty: int) -> bytes:
    """``U <k> <duty>``: the output for sample ``k``.

    Parameters
    ----------
    k : int
        Index of the sample answered, unsigned 32 bit.
    duty : int
        The output, ``|duty| <= FULL_SCALE`` (full scale = the bench's ``u_max``).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        If ``k`` is not an unsigned 32-bit integer or ``|duty| > FULL_SCALE``.
    """
    return encode("U", _arg(k, "k", 0, _U32), _arg(duty, "duty", -FULL_SCALE, FULL_SCALE))


def parse_output(fields) -> tuple[int, int]:
    """``(k, duty)`` of a ``U`` frame; the duty is *not* range-checked (a device answers ``E D``).

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    k : int
        Index of the sample answered.
    duty : int
        The duty, any signed 32-bit integer (the caller checks ``|duty| <= FULL_SCALE``).

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or field count, ``k`` not unsigned 32 bit, ``duty`` not signed 32 bit.
    """
    _check_fields(fields, "U", 3)
    return _int(fields[1], "k", 0, _U32), _int(fields[2], "duty", *_I32)


def stop_frame() -> bytes:
    """``X``: stop.

    Returns
    -------
    bytes
        The line (:func:`encode`).
    """
    return encode("X")


def parse_stop(fields) -> None:
    """Check a host's ``X`` (no field).

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or any field after ``X``.
    """
    _check_fields(fields, "X", 1)


# -- frames: device to host
class Hello(NamedTuple):
    """A device's answer to the handshake."""

    version: int
    name: str
    n_enc: int
    max_rate_hz: int
    watchdog_ms: int


def hello_reply(name: str, n_enc: int, max_rate_hz: int, watchdog_ms: int, version: int = VERSION) -> bytes:
    """``H <version> <name> <n_enc> <max_rate_hz> <watchdog_ms>``: the device's answer to ``H``.

    Parameters
    ----------
    name : str
        Device name, printable ASCII without spaces.
    n_enc : int
        Number of encoders, 1 ... 16 (version 1 serves at most two within :data:`MAX_LINE`).
    max_rate_hz : int
        Highest sample rate the device serves (Hz), >= 1.
    watchdog_ms : int
        Watchdog time (ms), >= 1.
    version : int
        Protocol version (default :data:`VERSION`).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        For a value out of its range, a name with a space, or a line over :data:`MAX_LINE`.
    ParameterTypeError
        For a numeric field that is not an integer.
    """
    return encode("H", _arg(version, "version", 1, _U32), name, _arg(n_enc, "n_enc", 1, 16),
                  _arg(max_rate_hz, "max_rate_hz", 1, _U32), _arg(watchdog_ms, "watchdog_ms", 1, _U32))


def parse_hello(fields) -> Hello:
    """The :class:`Hello` of a device's ``H`` answer.

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    Hello
        Version, name, number of encoders, highest rate (Hz), watchdog time (ms).

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or field count, or an integer field out of range.
    """
    _check_fields(fields, "H", 6)
    return Hello(_int(fields[1], "version", 1, _U32), fields[2], _int(fields[3], "n_enc", 1, 16),
                 _int(fields[4], "max_rate_hz", 1, _U32), _int(fields[5], "watchdog_ms", 1, _U32))


def stopped_frame(k_last: int) -> bytes:
    """``X <k_last>``: the device's answer to ``X`` (-1 if no sample was taken).

    Parameters
    ----------
    k_last : int
        Index of the last sample taken, -1 ... 2 ** 32 - 1 (-1: none).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        If ``k_last`` is out of range.
    """
    return encode("X", _arg(k_last, "k_last", -1, _U32))


def parse_stopped(fields) -> int:
    """``k_last`` of a device's ``X <k_last>``.

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    int
        Index of the last sample taken (-1: none).

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or field count, or ``k_last`` out of range.
    """
    _check_fields(fields, "X", 2)
    return _int(fields[1], "k_last", -1, _U32)


def sample_frame(k: int, t_us: int, counts, flags=0) -> bytes:
    """``Y <k> <t_us> <c_1> ... <c_n> <flags>``.

    Parameters
    ----------
    k, t_us : int
        Sample index and device time (µs), unsigned 32 bit.
    counts : sequence of int
        Encoder counts, signed 32 bit (one or two in version 1).
    flags : int or iterable of str
        The flags field or flag names (:data:`FLAGS`).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        For a value out of its range or a frame over :data:`MAX_LINE`.
    """
    cs = [_arg(c, "a count", *_I32) for c in counts]
    if not cs:
        raise ParameterError("a sample needs at least one count")
    return encode("Y", _arg(k, "k", 0, _U32), _arg(t_us, "t_us", 0, _U32), *cs, f"{flag_bits(flags):X}")


def parse_sample(fields, n_enc: int) -> tuple[int, int, tuple, frozenset]:
    """``(k, t_us, counts, flag names)`` of a ``Y`` frame of ``n_enc`` encoders.

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.
    n_enc : int
        Number of encoders the device has (from the handshake).

    Returns
    -------
    k : int
        Sample index since ``S``.
    t_us : int
        Device time of the sample (µs since ``S``, unsigned 32 bit: it wraps).
    counts : tuple of int
        Encoder counts, ``n_enc`` of them.
    flags : frozenset of str
        The flag names (:data:`FLAGS`).

    Raises
    ------
    FrameError
        For another frame type or field count, a value out of range, unknown flag bits.
    """
    _check_fields(fields, "Y", 4 + n_enc)
    if not _HEX.match(fields[-1]) or int(fields[-1], 16) >= 2 ** len(FLAGS):
        raise FrameError("malformed", f"flags must be hexadecimal bits of {FLAGS}, got {fields[-1][:12]!r}")
    counts = tuple(_int(c, "a count", *_I32) for c in fields[3:-1])
    return (_int(fields[1], "k", 0, _U32), _int(fields[2], "t_us", 0, _U32), counts,
            flag_names(int(fields[-1], 16)))


def error_frame(code: str) -> bytes:
    """``E <code>`` (:data:`ERRORS`).

    Parameters
    ----------
    code : str
        One of the keys of :data:`ERRORS` (``"V"``, ``"P"``, ``"D"``, ``"C"``, ``"S"``).

    Returns
    -------
    bytes
        The line (:func:`encode`).

    Raises
    ------
    ParameterError
        For an unknown code.
    """
    if code not in ERRORS:
        raise ParameterError(f"code must be one of {sorted(ERRORS)}, got {code!r}")
    return encode("E", code)


def parse_error(fields) -> str:
    """The code of an ``E`` frame (one upper-case letter; :data:`ERRORS` says what the known ones mean).

    Parameters
    ----------
    fields : tuple of str
        The fields of a received line (:func:`decode`), its type letter first.

    Returns
    -------
    str
        The code, one upper-case letter (possibly not in :data:`ERRORS`).

    Raises
    ------
    FrameError
        ``kind = "malformed"`` for another type or field count, or a code that is not one upper-case letter.
    """
    _check_fields(fields, "E", 2)
    if not (len(fields[1]) == 1 and "A" <= fields[1] <= "Z"):
        raise FrameError("malformed", f"an error code is one upper-case letter, got {fields[1][:8]!r}")
    return fields[1]


# -- stream
class LineReader:
    """Cuts a byte stream into lines, dropping (and counting) those over :data:`MAX_LINE` bytes.

    Attributes
    ----------
    dropped : int
        Over-long lines dropped so far (each counted once, however many chunks it spans).
    """

    def __init__(self):
        self._buf = bytearray()
        self._discard = False            # inside an over-long line: skip to its end
        self.dropped = 0

    def feed(self, data: bytes) -> list[bytes]:
        """Add received bytes; return the complete lines they end (``\\n`` included), oldest first.

        Parameters
        ----------
        data : bytes
            The bytes received.

        Returns
        -------
        list of bytes
            Complete lines of at most :data:`MAX_LINE` bytes.
        """
        lines = []
        start = 0
        while True:
            end = data.find(b"\n", start)
            piece = data[start:] if end < 0 else data[start:end + 1]
            if not self._discard:
                self._buf += piece
                if len(self._buf) > MAX_LINE or (end < 0 and len(self._buf) >= MAX_LINE):
                    self._discard, self.dropped = True, self.dropped + 1
                    self._buf.clear()
            if end < 0:
                return lines
            if not self._discard:
                lines.append(bytes(self._buf))
            self._buf.clear()
            self._discard = False
            start = end + 1

    def reset(self) -> None:
        """Forget a partial line (after a flush of the port)."""
        self._buf.clear()
        self._discard = False
