"""The controllers exported to C (workbook.lab.export_c), compiled and replayed against the Python controllers.

Every comparison feeds the *same* input sequence to the Python controller and to
the compiled C (open loop, recorded inputs): positions of real closed-loop runs
(Part I's linear axis, Part II's corrected testbed run) and seeded random and
adversarial sequences. Outputs travel as the hexadecimal of their 64 bits, so
"equal" means bit for bit. The expectation is always the Python code itself
(or, for the profile, the arrays and the duty formula computed here).
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import struct
from types import SimpleNamespace

import numpy as np
import pytest

from workbook.core.errors import NumericalError, ParameterError, ParameterTypeError, WorkbookError
from workbook.lab import export_c as ec
from workbook.partI import PulseModulatedController, controlled_run, draw_runs, load_linear_axis
from workbook.partII import load_two_mass, min_time, write_profile_csv
from workbook.partII.experiments.feedback import PulseFeedback, PulseLoop
from workbook.core.roots import bracketed_root
from workbook.partII.experiments import pulse_sizing
from workbook.partII.experiments.testbed import ENCODER_RESOLUTION

STATUS = {"waiting": 0, "correcting": 1, "in band": 2, "budget used": 3, "below resolution": 4}
REASON = {"": 0, "not settled": 1, "mass 2 moving": 2, "no move helps now": 3}
B = ec.double_bits


@pytest.fixture(scope="module")
def cc():
    found = ec.find_compiler()
    if found is None:
        pytest.skip("no C compiler (cc or gcc) on PATH: the exported C cannot be compiled and compared")
    return found


@pytest.fixture(scope="module")
def axis():
    return load_linear_axis()


@pytest.fixture(scope="module")
def two_mass():
    return load_two_mass()


@pytest.fixture(scope="module")
def profile(two_mass):
    return min_time(two_mass, T=0.005)


def _build(what, export, tmp_path_factory, cc):
    d = tmp_path_factory.mktemp(what)
    export(d)
    return ec.build_driver(what, d, cc=cc)


@pytest.fixture(scope="module")
def impulse_exe(axis, tmp_path_factory, cc):
    return _build("impulse", lambda d: ec.export_impulse_law(axis, d), tmp_path_factory, cc)


@pytest.fixture(scope="module")
def pulse_exe(two_mass, tmp_path_factory, cc):
    return _build("pulse", lambda d: ec.export_pulse_feedback(two_mass, d), tmp_path_factory, cc)


# -- the Python side of a replay -------------------------------------------------------------------

def py_impulse(params, v_init, xs):
    """Python's outputs and counters, step by step (the C driver prints the same columns)."""
    ctrl = PulseModulatedController(params, v_init)
    out = []
    for k, x in enumerate(xs):
        u = ctrl(k * params.dt, np.array([x, 0.0, 0.0, 0.0]))
        out.append(f"{B(u)} {len(ctrl.events)} {len(ctrl.pulses)} {int(ctrl.termination == 'max_impulses')} 0")
    return out


def c_impulse(exe, v_init, xs, counts=False):
    cmds = [f"v {B(v_init)}"] + [f"c {int(x)}" if counts else f"x {B(x)}" for x in xs]
    return ec.run_driver(exe, cmds)


def py_pulse(params, fb, program, T=0.005):
    """Run a program of ("x", th1, th2) steps, ("i", th1_last, th2_prev, m) idles and ("r",) resets."""
    loop, out, k = PulseLoop(fb, params, T, params.x_f), [], 0
    for cmd in program:
        if cmd[0] == "r":
            loop = PulseLoop(fb, params, T, params.x_f)
        elif cmd[0] == "i":
            loop.idle(np.array([cmd[1], cmd[2], 0, 0]), np.array([cmd[1], cmd[2], 0, 0]), cmd[3])
        else:
            u = loop.update(np.array([cmd[1], cmd[2], 0.0, 0.0]), k * T)
            k += 1
            out.append(f"{B(u)} {STATUS[loop.status]} {REASON[loop.reason]} {len(loop.pulses)} 0")
    return out


def c_pulse(exe, program):
    cmds = []
    for cmd in program:
        cmds.append("r" if cmd[0] == "r" else f"i {B(cmd[1])} {B(cmd[2])} {cmd[3]}" if cmd[0] == "i"
                    else f"x {B(cmd[1])} {B(cmd[2])}")
    return ec.run_driver(exe, cmds)


def first_difference(a, b):
    assert len(a) == len(b)
    bad = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
    return None if not bad else (bad[0], a[bad[0]], b[bad[0]], len(bad))


def outputs(lines):
    return np.array([ec.bits_double(s.split()[0]) for s in lines])


# -- the profile -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def profile_dump(profile, tmp_path_factory, cc):
    d = tmp_path_factory.mktemp("profile")
    ec.export_profile(profile, d)
    lines = ec.run_driver(ec.build_driver("profile", d, cc=cc), ["d"])
    return d, lines


def test_profile_samples_and_duties_are_exact(profile, two_mass, profile_dump):
    _, lines = profile_dump
    u = np.asarray(profile.u)
    n = int(lines[0])
    assert n == len(u) == profile.N
    rows = [ln.split() for ln in lines[1:]]
    assert [r[0] for r in rows[:n]] == [B(x) for x in u]                        # every double, bit for bit
    assert [int(r[1]) for r in rows[:n]] == [round(x / two_mass.Umax * 32767) for x in u]
    assert rows[n:] == [[B(0.0), "0"], [B(0.0), "0"]]                           # 0 after the end


def test_profile_header_carries_the_metadata(profile, two_mass, profile_dump):
    d, lines = profile_dump
    h = (d / "wbk_profile.h").read_text()

    def hexval(name):
        return float.fromhex(re.search(rf"#define {name}\s+\(([^)]+)\)", h).group(1))
    assert re.search(r"#define WBK_PROFILE_N\s+(\d+)u", h).group(1) == str(len(profile.u))
    assert hexval("WBK_PROFILE_T") == 0.005 and hexval("WBK_PROFILE_U_MAX") == two_mass.Umax
    assert hexval("WBK_PROFILE_X_F") == two_mass.x_f
    assert '#define WBK_PROFILE_DESIGN     "nominal"' in h
    sha = re.search(r'#define WBK_PROFILE_SHA256\s+"([0-9a-f]{64})"', h).group(1)
    dumped = np.array([ec.bits_double(ln.split()[0]) for ln in lines[1:1 + len(profile.u)]])
    assert sha == hashlib.sha256(dumped.astype("<f8").tobytes()).hexdigest()   # of what the C array holds
    assert sha == hashlib.sha256(struct.pack(f"<{len(profile.u)}d", *profile.u)).hexdigest()


def test_profile_from_the_lp_csv(profile, two_mass, tmp_path, cc):
    csv = write_profile_csv(tmp_path / "p.csv", profile.u, profile.T, design="nominal", u_bounds=(0.0, two_mass.Umax))
    out = tmp_path / "c"
    files = ec.export_profile(csv, out)
    assert [f.name for f in files] == ["wbk_profile.h", "wbk_profile.c"]
    assert "p.csv" in (out / "wbk_profile.h").read_text()
    lines = ec.run_driver(ec.build_driver("profile", out, cc=cc), ["d"])
    assert [ln.split()[0] for ln in lines[1:1 + len(profile.u)]] == [B(x) for x in profile.u]
    csv.write_text(csv.read_text().replace(repr(float(profile.u[3])), repr(float(profile.u[3]) * 0.5)))
    with pytest.raises(ParameterError, match="does not match its sidecar"):
        ec.export_profile(csv, tmp_path / "bad")


def test_profile_is_refused_not_clipped(two_mass, tmp_path):
    fake = SimpleNamespace(u=np.array([0.001, two_mass.Umax * 1.01]), T=0.005, design="nominal", params=two_mass)
    with pytest.raises(ParameterError, match="sample 1"):
        ec.export_profile(fake, tmp_path)
    with pytest.raises(ParameterError):
        ec.export_profile(SimpleNamespace(u=np.array([np.nan]), T=0.005, design="x", params=two_mass), tmp_path)
    with pytest.raises(ParameterTypeError):
        ec.export_profile(42, tmp_path)
    assert list(tmp_path.iterdir()) == []                                      # nothing written


def test_export_is_deterministic_and_leaves_no_temporaries(profile, axis, two_mass, tmp_path):
    for d in (tmp_path / "a", tmp_path / "b"):
        ec.export_profile(profile, d)
        ec.export_impulse_law(axis, d)
        ec.export_pulse_feedback(two_mass, d)
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == sorted(f"{m}.{e}" for m in ec.WHATS.values() for e in "ch")
    assert all((tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes() for n in names)


# -- the impulse law (Part I) ----------------------------------------------------------------------

def test_impulse_law_closed_loop_replay_is_bit_for_bit(axis, impulse_exe):
    data = ec.recorded_inputs("impulse", axis)
    py = py_impulse(axis, data["v_init"], data["x_m"])
    assert np.array_equal(outputs(py), data["u"])          # the replay is the closed loop's controller
    assert np.count_nonzero(data["u"]) >= 4                # which did something: pulses of both controls
    assert first_difference(py, c_impulse(impulse_exe, data["v_init"], data["x_m"])) is None


def test_impulse_law_at_1ms_from_the_other_start(axis, tmp_path, cc):
    p = dataclasses.replace(axis, dt=0.001)
    run = draw_runs(p, 2, seed=3)[1]
    res, ctrl = controlled_run(p, run, p.x0_list[1])
    ec.export_impulse_law(p, tmp_path)
    assert "0.001 s" in (tmp_path / "wbk_impulse.h").read_text()
    xs = res.x[0, :-1]
    py = py_impulse(p, run.v0, xs)
    assert np.array_equal(outputs(py), res.u) and ctrl.pulses
    assert first_difference(py, c_impulse(ec.build_driver("impulse", tmp_path, cc=cc), run.v0, xs)) is None


def _axis_sequences(rng, res):
    """Random walks with stops and reversals, crossings, exact zeros, ties of the rounding, wild jumps."""
    seqs = []
    for _ in range(6):
        v = np.repeat(rng.uniform(-80, 80, 60) * (rng.random(60) < 0.8), rng.integers(3, 40, 60))
        seqs.append(rng.uniform(-0.4, 0.4) + np.cumsum(v) * 5e-4)
    seqs.append(rng.uniform(-1, 1, 3000))                                     # adversarial jumps
    ties = (rng.integers(-50, 50, 800) + 0.5) * res                           # x / res at .5 (where exact)
    ties[::7] = 0.0
    seqs.append(ties)
    seqs.append(0.3 * np.exp(-np.arange(4000) / 800) * np.cos(np.arange(4000) / 15))   # ringing about 0
    chatter = rng.integers(1, 6, 6000) * res * (-1.0) ** np.arange(6000)        # crossings every sample:
    seqs.append(chatter)                                                         # up to the 200-impulse limit
    return seqs


def test_impulse_law_random_and_adversarial_sequences(axis, impulse_exe):
    rng = np.random.default_rng(7)
    fired, limited = 0, 0
    for xs in _axis_sequences(rng, axis.resolution):
        v_init = float(rng.uniform(-60, 60))
        py = py_impulse(axis, v_init, xs)
        assert first_difference(py, c_impulse(impulse_exe, v_init, xs)) is None
        fired += np.count_nonzero(outputs(py))
        limited += py[-1].split()[3] == "1"
    assert fired > 100 and limited >= 1                    # pulses compared, and the impulse limit reached


def test_impulse_law_from_encoder_counts(axis, impulse_exe):
    rng = np.random.default_rng(11)
    counts = np.cumsum(np.repeat(rng.integers(-120, 120, 100), rng.integers(2, 30, 100)))
    xs = counts * axis.resolution                       # what the Python controller sees; it rounds back to counts
    assert np.array_equal(np.round(xs / axis.resolution), counts)
    py = py_impulse(axis, 30.0, xs)
    assert first_difference(py, c_impulse(impulse_exe, 30.0, counts, counts=True)) is None
    assert np.count_nonzero(outputs(py)) > 10


def test_impulse_law_latches_a_fault_where_python_raises(axis, impulse_exe):
    with pytest.raises(ValueError):
        py_impulse(axis, 1.0, [0.1, math.nan])
    lines = c_impulse(impulse_exe, 1.0, [0.1, math.nan, 0.2, -0.3])
    assert [ln.split()[4] for ln in lines] == ["0", "1", "1", "1"]            # latched
    assert all(ec.bits_double(ln.split()[0]) == 0.0 for ln in lines[1:])


# -- the pulse feedback (Part II) ------------------------------------------------------------------

def test_pulse_feedback_closed_loop_replay_is_bit_for_bit(two_mass, pulse_exe):
    data = ec.recorded_inputs("pulse", two_mass)
    program = [("x", a, b) for a, b in data["theta"].T]
    py = py_pulse(two_mass, PulseFeedback(), program)
    u = outputs(py)
    idle_from = next(i for i, ln in enumerate(py) if int(ln.split()[1]) in (2, 3, 4))
    assert np.array_equal(u[:idle_from + 1], data["u"][:idle_from + 1])      # the closed loop's, until it idles
    assert np.count_nonzero(u) >= 3 and np.abs(u).max() <= two_mass.Umax
    assert first_difference(py, c_pulse(pulse_exe, program)) is None


def _stuck_sequences(rng, x_f, n_seg=40):
    """Mass 1 stuck for a while then jumping, mass 2 swinging about it; resets and idles in between."""
    program = []
    for _ in range(4):
        program.append(("r",))
        th1 = x_f + rng.uniform(-0.3, 0.3)
        for _ in range(n_seg):
            amp, phase, hold = rng.uniform(0, 0.15), rng.uniform(0, 2 * np.pi), int(rng.integers(1, 60))
            for k in range(hold):
                program.append(("x", th1, th1 + amp * np.exp(-k / 40) * np.cos(2 * np.pi * k / 106 + phase)))
            if rng.random() < 0.1:
                program.append(("i", th1, th1 + amp * 0.1, int(rng.integers(1, 30))))
            th1 += rng.choice([0.0, rng.normal(0, 0.01), rng.normal(0, 0.1)])
    return program


@pytest.mark.parametrize("fb", [PulseFeedback(), PulseFeedback(sizing="rigid", shaped=False, adapt=False),
                                PulseFeedback(band=1e-4, max_pulses=20, gain=1.5),
                                PulseFeedback(max_pulses=2, n_still=1, settle=3.0, margin=1.5)],
                         ids=["default", "rigid-unshaped-fixed", "fine-band", "small-budget"])
def test_pulse_feedback_random_sequences(two_mass, fb, tmp_path, cc, pulse_exe):
    exe = pulse_exe if fb == PulseFeedback() else None
    if exe is None:
        ec.export_pulse_feedback(two_mass, tmp_path, feedback=fb)
        exe = ec.build_driver("pulse", tmp_path, cc=cc)
    program = _stuck_sequences(np.random.default_rng(5), two_mass.x_f)
    py = py_pulse(two_mass, fb, program)
    assert first_difference(py, c_pulse(exe, program)) is None
    assert np.count_nonzero(outputs(py)) > 5                                  # pulses were fired and compared
    assert len({ln.split()[1] for ln in py}) >= 3                             # through several statuses


def test_pulse_feedback_from_encoder_counts(two_mass, pulse_exe):
    program = _stuck_sequences(np.random.default_rng(9), two_mass.x_f, n_seg=15)
    steps = [c for c in program if c[0] == "x"]
    q = ENCODER_RESOLUTION
    counts = [(math.floor(a / q), math.floor(b / q)) for _, a, b in steps]
    py = py_pulse(two_mass, PulseFeedback(), steps)
    c = ec.run_driver(pulse_exe, [f"c {a} {b}" for a, b in counts])
    assert first_difference(py, c) is None and np.count_nonzero(outputs(py)) > 0


def test_pulse_feedback_latches_a_fault_where_python_raises(two_mass, pulse_exe):
    loop = PulseLoop(PulseFeedback(), two_mass, 0.005, two_mass.x_f)
    with pytest.raises((ValueError, OverflowError)):
        loop.update(np.array([math.inf, 0.0, 0, 0]), 0.0)
    lines = c_pulse(pulse_exe, [("x", 0.5, 0.5), ("x", math.inf, 0.0), ("x", 0.5, 0.5)])
    assert [ln.split()[4] for ln in lines] == ["0", "1", "1"]


def _plan_cases(rng, params, n=1500):
    dist = 10.0 ** rng.uniform(-5, -0.5, n)
    tau = rng.uniform(-2e-3, 1.2e-3, n)
    u_break = rng.uniform(0.8, 1.6, n) * params.fs * rng.choice([1.0, 1.1, 1.5, 2.4], n) - tau
    return list(zip(dist, tau, u_break))


@pytest.mark.parametrize("sizing", ["spring", "rigid"])
def test_pulse_sizing_is_plan_pulse(two_mass, sizing, tmp_path, cc, pulse_exe, monkeypatch):
    """n, U and d of plan_pulse (the bisection root of the amplitude included), for random distances and torques."""
    if sizing == "spring":
        exe = pulse_exe
    else:
        ec.export_pulse_feedback(two_mass, tmp_path, feedback=PulseFeedback(sizing="rigid"))
        exe = ec.build_driver("pulse", tmp_path, cc=cc)
    cases = _plan_cases(np.random.default_rng(3), two_mass)
    c = ec.run_driver(exe, [f"p {B(d)} {B(t)} {B(ub)}" for d, t, ub in cases])
    roots = []
    monkeypatch.setattr(pulse_sizing, "bracketed_root",
                        lambda *a, **k: roots.append(k["method"]) or bracketed_root(*a, **k))
    expected = []
    for d, t, ub in cases:
        try:
            n, U, dd = pulse_sizing.plan_pulse(d, t, two_mass, 0.005, ub, sizing)
            expected.append(f"{n} {B(U)} {B(dd)} 0")
        except WorkbookError:
            expected.append(None)
    assert all((e is None) == (got.split()[3] != "0") for e, got in zip(expected, c))   # a fault where Python raises
    assert first_difference([e for e in expected if e], [g for e, g in zip(expected, c) if e]) is None
    assert len(roots) > 200 and set(roots) == {"bisection"}                  # a sixth needs the root


def test_pulse_amplitude_iteration_budget_is_the_same(two_mass, tmp_path, cc, monkeypatch):
    """A budget of 38 halvings (40 are needed at most): the C faults exactly where Python's bisection raises."""
    monkeypatch.setattr(pulse_sizing, "AMPLITUDE_MAXITER", 38)           # read by plan_pulse and the export
    ec.export_pulse_feedback(two_mass, tmp_path)
    assert re.search(r"#define WBK_PULSE_ROOT_MAXITER 38\b", (tmp_path / "wbk_pulse.h").read_text())
    cases = _plan_cases(np.random.default_rng(3), two_mass, n=600)
    c = ec.run_driver(ec.build_driver("pulse", tmp_path, cc=cc), [f"p {B(d)} {B(t)} {B(ub)}" for d, t, ub in cases])
    expected = []
    for d, t, ub in cases:
        try:
            n, U, dd = pulse_sizing.plan_pulse(d, t, two_mass, 0.005, ub)
            expected.append(f"{n} {B(U)} {B(dd)} 0")
        except NumericalError as exc:
            assert "within maxiter = 38 iterations" in str(exc)
            expected.append(None)
    assert 0 < expected.count(None) < len(cases) / 2                        # some exceed the budget, most do not
    assert [g.split()[3] for g in c] == ["0" if e else "2" for e in expected]   # FAULT_ROOT where Python raises
    assert first_difference([e for e in expected if e], [g for e, g in zip(expected, c) if e]) is None


# -- the command line, the errors, the timing ------------------------------------------------------

def test_cli_writes_the_chosen_modules(tmp_path, capsys):
    assert ec.main(["--out", str(tmp_path / "o"), "--what", "impulse"]) == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["wbk_impulse.c", "wbk_impulse.h"]
    assert "wrote" in capsys.readouterr().out
    with pytest.raises(ParameterError, match="--what impulse"):
        ec.main(["--out", str(tmp_path / "o"), "--what", "impulse", "--T", "0.005"])
    with pytest.raises(ParameterError, match="not both"):
        ec.main(["--out", str(tmp_path / "o"), "--what", "profile", "--T", "0.005", "--csv", "x.csv"])
    with pytest.raises(ParameterError, match="--T"):
        ec.main(["--out", str(tmp_path / "o"), "--what", "profile", "--T", "-1"])


def test_cli_exports_a_csv_profile(profile, two_mass, tmp_path):
    csv = write_profile_csv(tmp_path / "p.csv", profile.u, profile.T, design="nominal", u_bounds=(0.0, two_mass.Umax))
    assert ec.main(["--out", str(tmp_path / "o"), "--what", "profile", "--csv", str(csv)]) == 0
    assert f"#define WBK_PROFILE_N          {len(profile.u)}u" in (tmp_path / "o" / "wbk_profile.h").read_text()


def test_bad_arguments_raise_package_errors(tmp_path, cc):
    with pytest.raises(ParameterError, match="export 'pulse'"):
        ec.build_driver("pulse", tmp_path, cc=cc)
    with pytest.raises(ParameterError):
        ec.build_driver("servo", tmp_path, cc=cc)
    with pytest.raises(ParameterTypeError):
        ec.export_impulse_law(load_two_mass(), tmp_path)
    with pytest.raises(ParameterTypeError):
        ec.export_pulse_feedback(load_linear_axis(), tmp_path)
    with pytest.raises(ParameterTypeError):
        ec.export_pulse_feedback(None, tmp_path, feedback="x")


def test_time_per_call_is_measured_in_c(cc, capsys):
    ns = {what: ec.time_per_call(what, calls=200_000, cc=cc) for what in ec.WHATS}
    with capsys.disabled():
        print("\nC time per call (ns):", {k: round(v, 1) for k, v in ns.items()})
    assert all(math.isfinite(v) and v > 0 for v in ns.values())     # a figure was measured (not a bound on it)
