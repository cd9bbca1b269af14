"""The line protocol (workbook.lab.protocol): CRC-8, lines, every frame's builder and parser, the line reader."""
import random

import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.lab import protocol as p
from workbook.lab.device import DeviceError


def crc8_by_division(data: bytes) -> int:
    """CRC-8/SMBUS as the remainder of data(x) * x^8 modulo x^8 + x^2 + x + 1 over GF(2) (a second implementation)."""
    m = int.from_bytes(data, "big") << 8
    while m.bit_length() > 8:
        m ^= 0x107 << (m.bit_length() - 9)
    return m


def line(body: bytes, crc: int | None = None) -> bytes:
    """A line with the body's CRC (or the given one)."""
    return body + b"*%02X\n" % (crc8_by_division(body) if crc is None else crc)


# -- CRC
def test_crc_check_value():
    assert p.crc8(b"123456789") == 0xF4           # the catalogued check value of CRC-8/SMBUS
    assert p.crc8(b"") == 0


def test_crc_agrees_with_polynomial_division():
    rng = random.Random(1)
    for n in (1, 2, 3, 7, 60):
        for _ in range(50):
            data = bytes(rng.randrange(256) for _ in range(n))
            assert p.crc8(data) == crc8_by_division(data)


def test_crc_detects_every_single_bit_error_of_a_frame():
    body = b"Y 123 45678 -9 10 0"
    for i in range(len(body)):
        for bit in range(8):
            bad = bytearray(body)
            bad[i] ^= 1 << bit
            assert p.crc8(bytes(bad)) != p.crc8(body)


# -- lines
def test_encode_joins_fields_and_appends_the_crc():
    assert p.encode("H", 1) == line(b"H 1")
    assert p.encode("U", 12, -300) == line(b"U 12 -300")
    assert p.encode("X") == line(b"X")
    assert p.hello() == b"H 1*EE\n"


def test_decode_inverts_encode():
    for fields in (("H", "1"), ("Y", "0", "0", "-5", "7", "F"), ("X",), ("E", "V"), ("H", "1", "a*b", "2")):
        assert p.decode(p.encode(*fields)) == fields


@pytest.mark.parametrize("args, match", [
    ((), "at least"), (("h", 1), "upper-case"), (("HH", 1), "upper-case"), ((1, 2), "upper-case"),
    (("U", ""), "non-empty"), (("U", "a b"), "without spaces"), (("U", "a\tb"), "printable"),
    (("U", "é"), "printable"), (("U", "x" * 59), "at most 60"),
])
def test_encode_refuses(args, match):
    with pytest.raises(ParameterError, match=match):
        p.encode(*args)


@pytest.mark.parametrize("value", [1.5, True, None, b"1"])
def test_encode_refuses_fields_of_other_types(value):
    with pytest.raises(ParameterTypeError):
        p.encode("U", value)


def test_longest_body_fits_max_line():
    body = "x" * (p.MAX_LINE - 6)                  # "U " + body + "*CC\n" = MAX_LINE
    assert len(p.encode("U", body)) == p.MAX_LINE
    assert p.decode(p.encode("U", body)) == ("U", body)


@pytest.mark.parametrize("raw, kind", [
    (line(b"U " + b"1" * 59), "too long"),                 # 65 bytes
    (b"H 1*EE", "malformed"),                               # no newline
    (b"H 1*EE\r\n", "malformed"),                           # CR before the newline
    (b"H 1EE\n", "malformed"),                              # no star
    (b"H 1*E\n", "malformed"),                              # one CRC digit
    (b"*00\n", "malformed"),                                # empty body
    (b"H 1*ee\n", "malformed"),                             # lower-case CRC
    (b"H 1*G0\n", "malformed"),                             # not hexadecimal
    (line(b"H  1"), "malformed"),                           # two spaces
    (line(b" H 1"), "malformed"),                           # leading space
    (line(b"H 1 "), "malformed"),                           # trailing space
    (line(b"h 1"), "malformed"),                            # lower-case type
    (line(b"HI 1"), "malformed"),                           # two-letter type
    (line(b"1 1"), "malformed"),                            # not a letter
    (line(b"H\t1"), "malformed"),                           # control character
    (line(b"H \x001"), "malformed"),                        # NUL
    (line(b"H \xb51"), "malformed"),                        # beyond ASCII
    (line(b"H 1", 0xEF), "crc"),                            # wrong CRC
    (b"H 2*EE\n", "crc"),                                   # body changed
    (b"", "malformed"),
    (b"\n", "malformed"),
])
def test_decode_refuses(raw, kind):
    with pytest.raises(p.FrameError) as info:
        p.decode(raw)
    assert info.value.kind == kind
    assert isinstance(info.value, DeviceError)


# -- frames
def test_frame_sizes_of_the_rates_section():
    worst_y = p.sample_frame(2 ** 32 - 1, 2 ** 32 - 1, [-2 ** 31, -2 ** 31], 0xF)
    worst_u = p.output_frame(2 ** 32 - 1, -32767)
    assert (len(worst_y), len(worst_u)) == (53, 23)
    with pytest.raises(ParameterError, match="at most"):        # three encoders do not fit version 1
        p.sample_frame(2 ** 32 - 1, 2 ** 32 - 1, [-2 ** 31] * 3, 0xF)


def test_hello_round_trips():
    assert p.parse_hello_request(p.decode(p.hello())) == 1
    assert p.parse_hello_request(p.decode(p.hello(7))) == 7
    raw = p.hello_reply("pico-bench", 2, 1000, 50)
    assert raw == line(b"H 1 pico-bench 2 1000 50")
    h = p.parse_hello(p.decode(raw))
    assert h == p.Hello(1, "pico-bench", 2, 1000, 50)
    with pytest.raises(ParameterError):
        p.hello_reply("with space", 2, 1000, 50)


def test_start_output_stop_round_trip():
    assert p.start_frame(5000) == line(b"S 5000")
    assert p.start_frame(1000, lockstep=True) == line(b"S 1000 L")
    assert p.parse_start(p.decode(p.start_frame(5000))) == (5000, False)
    assert p.parse_start(p.decode(p.start_frame(100, True))) == (100, True)
    for k, duty in ((0, 0), (17, -32767), (2 ** 32 - 1, 32767), (5, 1)):
        assert p.parse_output(p.decode(p.output_frame(k, duty))) == (k, duty)
    assert p.parse_stop(p.decode(p.stop_frame())) is None
    for k in (-1, 0, 123456):
        assert p.parse_stopped(p.decode(p.stopped_frame(k))) == k


def test_sample_round_trip_and_flags():
    rng = random.Random(2)
    for _ in range(200):
        n = rng.choice((1, 2))
        k, t = rng.randrange(2 ** 32), rng.randrange(2 ** 32)
        counts = tuple(rng.randrange(-2 ** 31, 2 ** 31) for _ in range(n))
        bits = rng.randrange(16)
        names = frozenset(name for bit, name in p.FLAGS.items() if bits & (1 << bit))
        assert p.parse_sample(p.decode(p.sample_frame(k, t, counts, bits)), n) == (k, t, counts, names)
        assert p.sample_frame(k, t, counts, names) == p.sample_frame(k, t, counts, bits)
    assert p.sample_frame(3, 15000, [10, -2], {"watchdog", "bad_frame"}) == line(b"Y 3 15000 10 -2 5")
    assert p.sample_frame(3, 15000, [10, -2], 10) == line(b"Y 3 15000 10 -2 A")
    assert p.parse_sample(("Y", "3", "15000", "10", "-2", "a"), 2)[3] == {"late", "limit"}


def test_error_round_trip():
    for code in p.ERRORS:
        assert p.parse_error(p.decode(p.error_frame(code))) == code
    with pytest.raises(ParameterError):
        p.error_frame("Q")


@pytest.mark.parametrize("parse, fields", [
    (p.parse_hello_request, ("H",)), (p.parse_hello_request, ("H", "0")), (p.parse_hello_request, ("S", "1")),
    (p.parse_hello, ("H", "1", "x", "2", "1000")), (p.parse_hello, ("H", "1", "x", "0", "1000", "50")),
    (p.parse_start, ("S", "0")), (p.parse_start, ("S", "100", "Q")), (p.parse_start, ("S", "+100")),
    (p.parse_start, ("S", "1e3")), (p.parse_start, ("S", "4294967296")),
    (p.parse_output, ("U", "1")), (p.parse_output, ("U", "-1", "0")), (p.parse_output, ("U", "1", "0x10")),
    (p.parse_output, ("U", "1", "1_000")), (p.parse_output, ("U", "1", "2", "3")),
    (p.parse_stop, ("X", "1")), (p.parse_stopped, ("X",)), (p.parse_stopped, ("X", "-2")),
    (p.parse_error, ("E",)), (p.parse_error, ("E", "VV")),
])
def test_parsers_refuse_malformed_fields(parse, fields):
    with pytest.raises(p.FrameError) as info:
        parse(fields)
    assert info.value.kind == "malformed"


@pytest.mark.parametrize("fields", [
    ("Y", "1", "2", "3", "0"),                        # one count for two encoders
    ("Y", "1", "2", "3", "4", "5", "0"),              # three counts
    ("Y", "1", "2", "3", "4", "10"),                  # unknown flag bit 4
    ("Y", "1", "2", "3", "4", "G"),                   # not hexadecimal
    ("Y", "1", "2", "2147483648", "4", "0"),          # count beyond signed 32 bit
    ("Y", "1", "-2", "3", "4", "0"),                  # negative time
    ("Y", "-1", "2", "3", "4", "0"),                  # negative index
    ("U", "1", "2", "3", "4", "0"),                   # another frame type
])
def test_parse_sample_refuses(fields):
    with pytest.raises(p.FrameError):
        p.parse_sample(fields, 2)


def test_builders_refuse_values_out_of_range():
    for call in (lambda: p.output_frame(1, 32768), lambda: p.output_frame(-1, 0), lambda: p.start_frame(0),
                 lambda: p.sample_frame(0, 0, [2 ** 31]), lambda: p.sample_frame(0, 0, []),
                 lambda: p.sample_frame(0, 0, [1], {"unknown"}), lambda: p.sample_frame(0, 0, [1], 16),
                 lambda: p.stopped_frame(-2)):
        with pytest.raises(ParameterError):
            call()
    with pytest.raises(ParameterTypeError):
        p.output_frame(1, 0.5)


def test_flag_bits_and_names_are_inverse():
    for bits in range(16):
        assert p.flag_bits(p.flag_names(bits)) == bits
    assert p.flag_names(0b0110) == {"late", "bad_frame"}


# -- line reader
def test_line_reader_reassembles_chunks():
    r = p.LineReader()
    frames = [p.hello(), p.output_frame(3, -5), p.stop_frame()]
    stream = b"".join(frames)
    out = []
    for i in range(0, len(stream), 3):              # chunks of 3 bytes, across the line ends
        out += r.feed(stream[i:i + 3])
    assert out == frames and r.dropped == 0
    assert r.feed(stream) == frames                   # several lines in one chunk


def test_line_reader_drops_over_long_lines_once():
    r = p.LineReader()
    exact = b"x" * (p.MAX_LINE - 1) + b"\n"
    assert r.feed(exact) == [exact]                   # MAX_LINE bytes: kept
    assert r.feed(b"y" * p.MAX_LINE + b"\n" + p.hello()) == [p.hello()]
    assert r.dropped == 1
    for _ in range(10):                               # an endless line in pieces counts once
        assert r.feed(b"z" * 30) == []
    assert r.feed(b"z\n" + p.stop_frame()) == [p.stop_frame()]
    assert r.dropped == 2


def test_line_reader_reset_forgets_a_partial_line():
    r = p.LineReader()
    r.feed(b"H 1*")
    r.reset()
    assert r.feed(p.stop_frame()) == [p.stop_frame()]
