"""The bench firmware's portable core (firmware/core) built with the host's C compiler and driven by a script.

``firmware/host/wbk_driver.c`` runs the core on a scripted clock (every input
byte and every timer tick carries its device time), so each test is exact and
deterministic. The expectations come from the protocol's specification (the
docstring of :mod:`workbook.lab.protocol`), worked out by hand here, and from
the Python side of the protocol (its CRC, its frame builders and parser) as a
second implementation. ``firmware/pico/main.c`` is compiled against a stub of
the pico-sdk declarations: a check of syntax and types, not a firmware build.
"""
from __future__ import annotations

import random
import shutil
import subprocess
from pathlib import Path

import pytest

from workbook.lab import protocol

pytestmark = pytest.mark.slow            # every test runs a compiler or the compiled driver

FIRMWARE = Path(__file__).resolve().parents[3] / "firmware"
CORE = FIRMWARE / "core"
SOURCES = [FIRMWARE / "host" / "wbk_driver.c", CORE / "wbk_core.c", CORE / "wbk_proto.c"]
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
NAME, N_ENC, RATE, WD_MS = "bench-1", 2, 1000, 100


def compiler() -> str:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler (cc or gcc) on the PATH: the firmware core cannot be built on this host")
    return cc


def compile_c(args: list, cwd: Path) -> None:
    """Compile; a warning is a failure (-Werror), and nothing may be printed at all."""
    r = subprocess.run([compiler(), *args], capture_output=True, text=True, timeout=120, cwd=cwd)
    assert r.returncode == 0 and r.stdout == "" and r.stderr == "", r.stderr


@pytest.fixture(scope="module")
def driver(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("firmware") / "wbk_driver"
    compile_c([*CFLAGS, "-I", str(CORE), *map(str, SOURCES), "-o", str(out)], out.parent)
    return out


def frame(body: str) -> bytes:
    """A line built from the specification with the Python CRC."""
    return body.encode() + b"*%02X\n" % protocol.crc8(body.encode())


def parse(line: bytes) -> list[str]:
    """The fields of a device line, checked against the specification (length, trailer, CRC)."""
    assert len(line) <= protocol.MAX_LINE and line.endswith(b"\n"), line
    body, star, cc = line[:-4], line[-4:-3], line[-3:-1]
    assert star == b"*" and all(c in b"0123456789ABCDEF" for c in cc), line
    assert int(cc, 16) == protocol.crc8(body), line
    fields = body.decode("ascii").split(" ")
    assert all(fields) and len(fields[0]) == 1 and fields[0].isupper(), line
    return fields


class Script:
    """The driver's input: timed bytes, ticks, probes (see firmware/host/wbk_driver.c)."""

    def __init__(self):
        self.lines = []

    def send(self, t: int, body: str, crc: int | None = None) -> Script:
        line = frame(body) if crc is None else body.encode() + b"*%02X\n" % crc
        return self.raw(t, line)

    def raw(self, t: int, data: bytes) -> Script:
        self.lines.append(f"w {t % 2 ** 32} {data.hex()}")
        return self

    def tick(self, t: int, counts=(0, 0), limit: int = 0) -> Script:
        self.lines.append(f"t {t % 2 ** 32} {limit} " + " ".join(map(str, counts)))
        return self

    def probe(self, what: str) -> Script:
        self.lines.append(what)
        return self


def run(driver: Path, script: Script, name=NAME, n_enc=N_ENC, rate=RATE, wd_ms=WD_MS, raw=False) -> list:
    """The driver's output lines: device frames as field lists (as bytes if raw), probes as strings."""
    r = subprocess.run([str(driver), name, str(n_enc), str(rate), str(wd_ms)], capture_output=True, timeout=30,
                       input=("\n".join(script.lines) + "\n").encode())
    assert r.returncode == 0 and r.stderr == b"", r.stderr
    lines = r.stdout.splitlines(keepends=True)
    return [(ln if raw else parse(ln)) if ln[:1].isupper() else ln.decode().strip() for ln in lines]


def samples(out: list) -> list:
    """``(k, t_us, counts, flags)`` of the Y frames in ``out``."""
    return [(int(f[1]), int(f[2]), tuple(map(int, f[3:-1])), int(f[-1], 16)) for f in out
            if isinstance(f, list) and f[0] == "Y"]


def answered_run(period=1000, n=5, t0=10_000, counts=(0, 0)) -> Script:
    """S at t0, then n samples each answered with U k 0 at 200 us after its tick."""
    s = Script().send(t0, f"S {period}")
    for k in range(n):
        s.tick(t0 + k * period, counts).send(t0 + k * period + 200, f"U {k} 0")
    return s


# -- CRC
def test_crc_check_value(driver):
    assert run(driver, Script().probe("k " + b"123456789".hex())) == ["k F4"]   # CRC-8/SMBUS's check value
    assert protocol.crc8(b"123456789") == 0xF4


def test_crc_agrees_with_the_python_crc_on_random_bytes(driver):
    rng = random.Random(8)
    data = [bytes(rng.randrange(256) for _ in range(rng.randrange(0, 80))) for _ in range(300)]
    out = run(driver, Script().probe("\n".join("k " + d.hex() for d in data)))
    assert out == [f"k {protocol.crc8(d):02X}" for d in data]


# -- handshake and refusals
def test_handshake_reply(driver):
    out = run(driver, Script().send(0, "H 1"))
    assert out == [["H", "1", NAME, str(N_ENC), str(RATE), str(WD_MS)]]
    r = subprocess.run([str(driver), "pico", "1", "500", "40"], input=b"w 0 " + frame("H 1").hex().encode(),
                       capture_output=True, timeout=30)
    assert r.stdout == frame("H 1 pico 1 500 40")


def test_other_versions_refused(driver):
    out = run(driver, Script().send(0, "H 2").send(0, "H 4294967295").send(0, "H 0").probe("n"))
    assert out == [["E", "V"], ["E", "V"], "n 0 0 1"]   # H 0 is malformed (a version is >= 1): dropped


@pytest.mark.parametrize("rate, refused, accepted", [(1000, 999, 1000), (300, 3333, 3334), (7, 142857, 142858)])
def test_period_below_one_over_max_rate_refused(driver, rate, refused, accepted):
    # refused < 1e6 / rate <= accepted, exactly in integers
    assert refused < 1e6 / rate <= accepted
    out = run(driver, Script().send(0, f"S {refused}").tick(0).send(5, f"S {accepted}").tick(5), rate=rate)
    assert out[0] == ["E", "P"] and samples(out) == [(0, 0, (0, 0), 0)]


def test_lockstep_refused_on_a_board(driver):
    assert run(driver, Script().send(0, "S 1000 L").tick(0)) == [["E", "P"]]


def test_bad_names_and_sizes_refused_at_init(driver):
    for argv in (["has space", "2", "1000", "100"], ["", "2", "1000", "100"], ["x" * 25, "2", "1000", "100"],
                 ["ok", "3", "1000", "100"], ["ok", "0", "1000", "100"], ["ok", "2", "0", "100"],
                 ["ok", "2", "1000", "0"]):
        r = subprocess.run([str(driver), *argv], input=b"", capture_output=True, timeout=30)
        assert r.returncode == 2 and b"refused" in r.stderr, argv


# -- sampling
@pytest.mark.parametrize("t0", [10_000, 2 ** 32 - 2_500])      # the second run wraps the 32-bit clock
def test_samples_at_the_period_with_correct_frames(driver, t0):
    s = Script().send(t0, "S 1000")
    counts = [(5, -7), (-2 ** 31, 2 ** 31 - 1), (0, 123456789), (-1, 1), (42, 0), (7, 7)]
    for i in range(24):                          # a tick every 250 us: a sample on every 4th
        t = t0 + 250 * i
        s.tick(t, counts[i // 4])
        if i % 4 == 0:
            s.send(t + 100, f"U {i // 4} 0")
    got = samples(run(driver, s))
    assert got == [(k, 1000 * k, counts[k], 0) for k in range(6)]


def test_frames_equal_the_python_builders_and_parse_there(driver):
    big = (2 ** 31 - 1, -2 ** 31)
    s = Script().send(0, "H 1").send(0, "S 2000").tick(0, (-3, 99), limit=1).tick(2000, big).send(2001, "U 1 32768")
    out = run(driver, s.send(2002, "X").send(2003, "Q"), raw=True)
    assert out == [protocol.hello_reply(NAME, N_ENC, RATE, WD_MS), protocol.sample_frame(0, 0, (-3, 99), {"limit"}),
                   protocol.sample_frame(1, 2000, big, {"late"}), protocol.error_frame("D"),
                   protocol.stopped_frame(1), protocol.error_frame("C")]
    assert protocol.parse_sample(protocol.decode(out[2]), 2) == (1, 2000, big, frozenset({"late"}))
    assert protocol.parse_hello(protocol.decode(out[0])) == (1, NAME, N_ENC, RATE, WD_MS)


def test_host_frames_of_the_python_builders_are_understood(driver):
    s = Script().raw(0, protocol.hello()).raw(0, protocol.start_frame(1000, lockstep=True))
    s.raw(1, protocol.start_frame(1000)).tick(1).raw(2, protocol.output_frame(0, -32767)).probe("o")
    s.tick(1001).raw(1002, protocol.stop_frame()).probe("o").probe("n")
    out = run(driver, s)
    assert out[:2] == [["H", "1", NAME, "2", "1000", "100"], ["E", "P"]]
    assert samples(out) == [(0, 0, (0, 0), 0), (1, 1000, (0, 0), 0)]
    assert [x for x in out if isinstance(x, str)] == ["o -32767", "o 0", "n 0 0 0"] and ["X", "1"] in out


def test_missed_ticks_skip_instants_and_keep_k_consecutive(driver):
    s = Script().send(0, "S 1000").tick(0).send(100, "U 0 0").tick(3500).send(3600, "U 1 0").tick(3999).tick(4000)
    assert samples(run(driver, s)) == [(0, 0, (0, 0), 0), (1, 3500, (0, 0), 0), (2, 4000, (0, 0), 0)]


def test_limit_flag(driver):
    s = answered_run(n=2).tick(12_000, limit=1)
    assert [f for *_, f in samples(run(driver, s))] == [0, 0, 0b1000]


# -- output
def test_u_applies_and_holds_the_duty(driver):
    s = Script().probe("o").send(0, "S 1000").tick(0).probe("o").send(10, "U 0 1234").probe("o").tick(1000)
    s.probe("o").send(1010, "U 1 -32767").probe("o").send(1020, "U 1 32767").probe("o").send(1030, "X").probe("o")
    out = run(driver, s)
    assert [x for x in out if isinstance(x, str)] == ["o 0", "o 0", "o 1234", "o 1234", "o -32767", "o 32767", "o 0"]
    assert ["X", "1"] in out and all(f[0] in "YX" for f in out if isinstance(f, list))   # U has no answer


def test_out_of_range_duty_refused_and_output_unchanged(driver):
    s = Script().send(0, "S 1000").tick(0).send(5, "U 0 500")
    for d in (32768, -32768, 100000, -2 ** 31):
        s.send(10, f"U 0 {d}").probe("o")
    s.send(20, f"U 0 {2 ** 31}").probe("o").probe("n")        # beyond 32 bits: malformed (dropped, counted)
    out = run(driver, s)
    assert out[1:] == [["E", "D"], "o 500"] * 4 + ["o 500", "n 0 0 1"]


def test_u_while_not_sampling_refused(driver):
    assert run(driver, Script().send(0, "U 0 5").probe("o")) == [["E", "S"], "o 0"]


def test_x_answers_the_last_sample(driver):
    s = Script().send(0, "X").send(10, "S 1000").send(20, "X").send(30, "S 1000")
    s.tick(30).tick(1030).tick(2030).send(2100, "X").tick(3030).send(3100, "X")
    out = run(driver, s)
    assert out[:2] == [["X", "-1"], ["X", "-1"]] and out[5:] == [["X", "2"], ["X", "2"]]
    assert [k for k, *_ in samples(out)] == [0, 1, 2]             # no sample after X


def test_unknown_and_malformed_commands(driver):
    s = Script().send(0, "Q").send(0, "Y 1 2 3 4 0").send(0, "Q with fields")           # E C each
    for body in ("X 5", "U 1", "H", "S", "h 1", "H  1", "H 1 ", "U 1 2 3", "S 1000 Q", "U -1 0", "H x"):
        s.send(0, body)                                                                  # malformed, dropped
    s.raw(0, b"\n").raw(0, b"H 1*" + b"%02x\n" % protocol.crc8(b"H 1"))             # empty; lower-case CRC
    s.raw(0, b"H 1\r" + b"*%02X\n" % protocol.crc8(b"H 1\r"))                       # CR in the body
    assert run(driver, s.probe("n")) == [["E", "C"]] * 3 + ["n 0 0 14"]


# -- dropped lines
def test_bad_crc_dropped_and_flagged(driver):
    good = protocol.crc8(b"U 0 777")
    s = Script().send(0, "S 1000").tick(0).send(100, "U 0 777", crc=good ^ 0x01).probe("o").tick(1000)
    s.send(1100, "U 1 5").tick(2000).probe("o").probe("n")
    out = run(driver, s)
    assert [x for x in out if isinstance(x, str)] == ["o 0", "o 5", "n 0 1 0"]   # never acted on, counted
    assert [f for *_, f in samples(out)] == [0, 0b0110, 0]     # bad_frame (and late: no U 0) on the next only


def test_overlong_lines_dropped_counted_and_the_next_line_read(driver):
    pad = "Q " + "a" * (protocol.MAX_LINE - 6)                 # 64 bytes with "*CC\n": the longest line
    assert len(frame(pad)) == protocol.MAX_LINE and len(frame(pad + "a")) == protocol.MAX_LINE + 1
    s = Script().send(0, pad).send(0, pad + "a").raw(0, b"x" * 500 + b"\n").send(0, "H 1")
    s.send(10, "S 1000").raw(20, b"y" * 100).raw(30, b"\n").tick(1000).probe("n")
    out = run(driver, s)
    assert out[:2] == [["E", "C"], ["H", "1", NAME, "2", "1000", "100"]]
    assert samples(out) == [(0, 990, (0, 0), 0b0100)] and out[-1] == "n 3 0 0"


# -- late and watchdog
def test_late_flag_when_u_for_the_previous_sample_is_missing(driver):
    s = Script().send(0, "S 1000").tick(0).tick(1000).send(1100, "U 1 9").tick(2000)
    s.send(2100, "U 1 9").tick(3000).send(3100, "U 5 9").tick(4000).send(4100, "U 4 0").tick(5000)
    # Y1: no U 0; Y2: answered; Y3: U 1 after Y2 is not an answer to Y2; Y4: U 5 is not U 3; Y5: answered
    assert [f for *_, f in samples(run(driver, s))] == [0, 0b10, 0, 0b10, 0b10, 0]


def test_watchdog_trips_after_watchdog_ms_and_latches_until_x_and_s(driver):
    s = answered_run(t0=0, n=5)                  # the last U at 4200
    for t in range(5000, 108_001, 1000):
        s.tick(t)
        if t == 104_000:                         # after the deadline 104200: accepted, the output stays 0
            s.send(104_500, "U 104 3000").probe("o")
    s.send(108_100, "X").probe("o").send(108_200, "S 1000").tick(108_200).send(108_300, "U 0 11")
    s.probe("o").tick(109_200)
    out = run(driver, s)
    ys = samples(out)
    flags = {t: f for _, t, _, f in ys[:109]}
    assert all(flags[t] & 1 == 0 for t in range(0, 104_001, 1000))          # 104000 - 4200 < 100 ms
    assert all(flags[t] & 1 for t in range(105_000, 108_001, 1000))         # 104200 reached: latched
    assert "o 0" in out and ["X", "108"] in out
    assert ys[-2:] == [(0, 0, (0, 0), 0), (1, 1000, (0, 0), 0)] and out[-2] == "o 11"   # cleared by X and S


@pytest.mark.parametrize("u_at, tripped", [(104_199, False), (104_200, True), (104_201, True)])
def test_watchdog_deadline_is_exact(driver, u_at, tripped):
    s = answered_run(t0=0, n=5).send(u_at, "U 4 100").probe("o").tick(105_000)
    out = run(driver, s)
    assert (out[-2], samples(out)[-1][3] & 1) == (("o 0", 1) if tripped else ("o 100", 0))


def test_s_again_re_arms_a_tripped_watchdog(driver):
    s = Script().send(0, "S 1000").tick(0).tick(100_000).send(100_100, "S 1000").tick(100_100)
    assert [(k, f & 1) for k, _, _, f in samples(run(driver, s))] == [(0, 0), (1, 1), (0, 0)]


# -- robustness
def test_random_input_never_yields_a_bad_frame(tmp_path, driver):
    """Random bytes and frames: the core answers only well-formed frames (under UBSan if available).

    UBSan (with its array bounds checks) rather than ASan: ASan's start-up fails at random on
    kernels with a high mmap randomisation, which would make this test flaky.
    """
    binary = tmp_path / "wbk_driver_san"
    flags = ["-fsanitize=undefined,bounds-strict", "-fno-sanitize-recover=all", "-g"]
    probe = subprocess.run([compiler(), *CFLAGS, *flags, "-I", str(CORE), *map(str, SOURCES), "-o", str(binary)],
                           capture_output=True, text=True, timeout=120)
    binary = binary if probe.returncode == 0 else driver       # no sanitizer runtime: the plain build
    rng = random.Random(3)
    words = ["H 1", "S 1000", "U 0 5", "X", "U 7 -32767", "S 5", "Q", "U 1 99999"]
    s = Script()
    for i in range(400):
        t = i * 300
        if rng.random() < 0.5:
            s.raw(t, bytes(rng.randrange(256) for _ in range(rng.randrange(1, 90))))
        else:
            s.send(t, rng.choice(words))
        s.tick(t, (rng.randrange(-2 ** 31, 2 ** 31), rng.randrange(-2 ** 31, 2 ** 31)), rng.randrange(2))
    out = run(binary, s)                        # run() parses (and so checks) every frame
    assert len(out) > 50 and {f[0] for f in out} <= set("HEXY")


# -- quadrature decoder
PHASE = {0b00: 0, 0b10: 1, 0b11: 2, 0b01: 3}   # Gray code: A leads B forward


def quad_expected(states) -> tuple[int, int]:
    """Count and illegal transitions of a 4x decoder by the phase difference mod 4 (independent of the table)."""
    count = illegal = 0
    for a, b in zip(states, states[1:]):
        d = (PHASE[b] - PHASE[a]) % 4
        count += {0: 0, 1: 1, 3: -1}.get(d, 0)
        illegal += d == 2
    return count, illegal


def test_quadrature_decoding_both_directions_and_illegal_transitions(driver):
    fwd = [0b00, 0b10, 0b11, 0b01] * 25                       # 100 forward edges (+ back to 00)
    rev = [0b00, 0b01, 0b11, 0b10] * 15                       # 60 backward edges
    s = Script()
    for ab in fwd[1:] + [0b00]:
        s.probe(f"q 0 {ab}")
    s.probe("c")
    for ab in rev[1:] + [0b00]:
        s.probe(f"q 0 {ab}")
    s.probe("c")
    for ab in (0b11, 0b00, 0b10, 0b01, 0b01, 0b10):    # 0-3 and 3-0 illegal, 0-2 +1, 2-1 illegal, 1-1, 1-2 illegal
        s.probe(f"q 1 {ab}")
    s.probe("c")
    assert run(driver, s) == ["c 100 0 0 0", "c 40 0 0 0", "c 40 0 1 4"]


def test_quadrature_random_walk_matches_the_phase_count(driver):
    rng = random.Random(5)
    states = [0]
    for _ in range(3000):
        step = rng.choice([1, 1, 1, -1, -1, 2, 0])             # mostly legal, some skipped states
        states.append({v: k for k, v in PHASE.items()}[(PHASE[states[-1]] + step) % 4])
    s = Script()
    for ab in states[1:]:
        s.probe(f"q 1 {ab}")
    count, illegal = quad_expected(states)
    assert illegal > 100 and run(driver, s.probe("c")) == [f"c 0 0 {count} {illegal}"]


# -- the board's code against the pico-sdk stub
def test_pico_main_compiles_against_the_sdk_stub(tmp_path):
    """Syntax, names and types of firmware/pico/main.c (declarations of the stub only: not a build)."""
    compile_c(["-std=c11", "-Wall", "-Wextra", "-Werror", "-O2", "-I", str(FIRMWARE / "host" / "pico_stub"),
               "-I", str(CORE), "-c", str(FIRMWARE / "pico" / "main.c"), "-o", str(tmp_path / "main.o")], tmp_path)
    cmake = (FIRMWARE / "pico" / "CMakeLists.txt").read_text()
    assert "main.c ${WBK_CORE}/wbk_core.c ${WBK_CORE}/wbk_proto.c" in cmake
    assert "pico_enable_stdio_usb(wbk_bench 1)" in cmake and "PICO_STDIO_DEFAULT_CRLF=0" in cmake
