"""Part I studies (notebooks 06, 07): pulses, sampling, noise, FRF identification, robust baselines; their checkers."""
from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from workbook.core import ParameterError, ParameterTypeError, simulate_sampled
from workbook.partI import DampedMass, ImpulseLaw, SampledImpulseController, load_linear_axis
from workbook.partI import baselines as B
from workbook.partI import comparison as C
from workbook.partI import detection as Dt
from workbook.partI import frf as F
from workbook.partI import noise as N
from workbook.partI import pulses as P
from workbook.partI import sampling as S
from workbook.partI.study_settings import load_study_settings
from workbook.teaching.exercises import check
from workbook.teaching.exercises.grading import VERDICT_STATUSES

MODULES = ["pulses", "sampling", "noise", "detection", "frf", "baselines", "comparison", "baseline_study",
           "study_settings"]


# -- FRF identification ----------------------------------------------------------------------

def test_frf_fit_recovers_d_and_b_on_clean_nominal_data():
    """Clean data of x'' + d x' = b u (exact ZOH), 64 s records, 4 s Welch segments, three seeds:
    the ZOH fit recovers d within 0.5 % and b within 0.1 % (the leakage of the transient across
    segment boundaries is the only error; the notebook's 8 s records give about 2 %)."""
    p = load_linear_axis()
    dt = p.dt
    for seed in range(3):
        u = F.random_binary_signal(int(64 / dt), dt, 0.3, 4e-3, seed)
        y = F.record(F.NominalModel(p.D, p.gain), u, dt)
        f, H, coh = F.estimate_frf(u, y, dt, int(4 / dt), discard=500)
        fit = F.fit_first_order(f, H, (0.5, 50.0), coh, dt)
        assert fit.sampled
        assert abs(fit.d / p.D - 1) < 5e-3
        assert abs(fit.b / p.gain - 1) < 1e-3
        assert np.median(coh[(f > 0.5) & (f < 50)]) > 0.99


def test_frf_experiment_on_the_nominal_model_with_the_notebook_settings():
    p = load_linear_axis()
    e = F.frf_experiment(F.NominalModel(p.D, p.gain), 0.3, dt=p.dt)
    assert abs(e["fit"].d / p.D - 1) < 0.03 and abs(e["fit"].b / p.gain - 1) < 0.005


def test_frf_fit_is_exact_on_a_model_frf():
    f = np.linspace(0.5, 50, 100)
    for dt in (None, 5e-4):
        fit = F.fit_first_order(f, F.model_frf(f, 30.0, 1.5e4, dt), (0.5, 50), dt=dt)
        assert fit.d == pytest.approx(30.0, rel=1e-6) and fit.b == pytest.approx(1.5e4, rel=1e-6)


def test_h1_estimate_of_a_known_filter():
    """H1 of a first-order discrete filter driven by white noise matches its transfer function."""
    rng = np.random.default_rng(3)
    u = rng.standard_normal(2 ** 15)
    a, dt = 0.9, 1e-3
    y = np.zeros_like(u)
    for k in range(1, len(u)):
        y[k] = a * y[k - 1] + u[k - 1]
    f, H, coh = F.estimate_frf(u, y, dt, 1024)
    z = np.exp(2j * np.pi * f * dt)
    sel = (f > 1) & (f < 400)
    assert np.max(np.abs(H[sel] / (1 / (z[sel] - a)) - 1)) < 0.1
    assert np.min(coh[sel]) > 0.95


# -- pulses -----------------------------------------------------------------------------------

@pytest.mark.parametrize("shape", ["saturate", "uniform"])
def test_pulse_area_is_conserved(shape):
    rng = np.random.default_rng(7)
    for area in rng.uniform(-20, 20, 25):
        h = P.pulse_heights(area, 1e-4, 2e4, shape)
        assert h.sum() * 1e-4 == pytest.approx(area, rel=1e-12)
        assert np.all(np.abs(h) <= 2e4 * (1 + 1e-12))
        assert len(h) == max(1, math.ceil(abs(area) / 2.0 - 1e-9))


def test_modulator_issues_the_area_of_the_impulses():
    law = ImpulseLaw(0.6, 20.0, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    mod = P.PulseModulator(SampledImpulseController(law, 1e-4), u_max=5e3, holdoff=1e-3)
    res = simulate_sampled(DampedMass(27.5), mod, [-0.3, 20.0], 0.5, 1e-4)
    area = sum(u for _, u in mod.pulses) * 1e-4
    assert area == pytest.approx(sum(e.weight for e in res.events), rel=1e-9)
    assert np.max(np.abs(res.u)) <= 5e3


@pytest.mark.parametrize("D", [20.0, 35.0, 100.0])
@pytest.mark.parametrize("n", [1, 10, 60])
def test_first_order_pulse_correction_against_simulation(D, n):
    """Simulated crossing = exact closed forms; first order within O((D w)^2); orbit ratio independent of w."""
    alpha, dt = 0.6, 1e-4
    r = S.crossing_experiment(alpha, D, dt, 10.0, 0.5, 2 * alpha * 10.0 / (n * dt), "uniform")
    w = r["n_samples"] * dt
    assert r["n_samples"] == n
    assert r["velocity_ratio"] == pytest.approx(P.velocity_ratio_pulse(alpha, D, w), abs=1e-10)
    assert abs(r["velocity_ratio"] - P.velocity_ratio_pulse(alpha, D, w, "first")) <= (D * w) ** 2
    assert r["advance"] == pytest.approx(P.position_advance(alpha, D, w, r["v_start"]), rel=1e-9)
    v_change = P.pulse_velocity_change(1.0, w, D)
    assert abs(v_change - P.pulse_velocity_change(1.0, w, D, "first")) <= (D * w) ** 2 / 6 + 1e-15
    assert r["orbit_ratio"] == pytest.approx(P.orbit_ratio(alpha, D, 0.5 * dt), abs=1e-10)
    # the pulse moves the state along v + D x = const: velocity ratio + D advance / v_start = 1 - 2 alpha
    assert r["velocity_ratio"] + D * r["advance"] / r["v_start"] == pytest.approx(1 - 2 * alpha, abs=1e-10)


def test_max_sample_time_is_where_the_orbit_ratio_changes_sign():
    dt = P.max_sample_time(0.6, 35.0)
    assert P.orbit_ratio(0.6, 35.0, 0.999 * dt) < 0 < P.orbit_ratio(0.6, 35.0, 1.001 * dt)


def test_sampling_sweep_matches_the_chain_prediction_at_high_rates():
    for row in S.sampling_sweep([5000.0, 10000.0]):
        assert abs(row["control (i)"] - row["predicted (i)"]) <= 1
        assert row["settling time (s)"] == pytest.approx(row["predicted settling (s)"], abs=2e-4)
        assert row["int |u| dt (m/s)"] == pytest.approx(row["predicted int |u| dt (m/s)"], rel=0.05)


# -- noise ------------------------------------------------------------------------------------

def test_flip_rate_limits():
    assert Dt.flip_rate(0.5, 0.5, 1) == pytest.approx(0.5)
    assert Dt.flip_rate(0.3, 0.3, 1) == pytest.approx(0.3)
    assert Dt.flip_rate(0.4, 0.0, 3) == 0.0


def _chain_flip_rate_exact(qh, ql, m):
    """The latch as a Markov chain over (latch, run class, run length), solved in exact rational arithmetic.

    An independent reference for :func:`flip_rate`: the chain is built from the
    detector's rules, its stationary distribution solves ``pi (P - I) = 0``,
    ``sum(pi) = 1`` by Gaussian elimination on fractions (no rounding at all).
    """
    from fractions import Fraction
    qh, ql = Fraction(qh), Fraction(ql)
    probs = {1: qh, -1: ql, 0: 1 - qh - ql}
    states = [(latch, c, r) for latch in (1, -1) for c in (1, -1, 0) for r in range(1, m + 1)]
    index = {s: i for i, s in enumerate(states)}
    n = len(states)
    P = [[Fraction(0)] * n for _ in range(n)]
    F = [Fraction(0)] * n
    for (latch, c, r), i in index.items():
        for c2, q in probs.items():
            r2 = min(r + 1, m) if c2 == c else 1
            counted = c2 != 0 and r2 >= m
            P[i][index[(c2 if counted else latch, c2, r2)]] += q
            F[i] += q if counted and c2 != latch else 0
    # rows j of the system: sum_i pi_i (P_ij - delta_ij) = 0, the last one replaced by sum_i pi_i = 1
    A = [[P[i][j] - (i == j) for i in range(n)] + [Fraction(0)] for j in range(n)]
    A[-1] = [Fraction(1)] * n + [Fraction(1)]
    for col in range(n):
        piv = next(r for r in range(col, n) if A[r][col] != 0)
        A[col], A[piv] = A[piv], A[col]
        for r in range(n):
            if r != col and A[r][col] != 0:
                f = A[r][col] / A[col][col]
                A[r] = [a - f * b for a, b in zip(A[r], A[col])]
    pi = [A[i][n] / A[i][i] for i in range(n)]
    return float(sum(p * f for p, f in zip(pi, F)))


@pytest.mark.parametrize("qh, ql, m", [(0.3, 0.1, 1), (0.3, 0.1, 3), (0.45, 0.45, 2), (0.02, 0.6, 4),
                                       (1e-3, 1e-3, 3), (1e-9, 1e-9, 2), (1e-12, 0.4, 3), (0.5, 0.5, 5)])
def test_flip_rate_against_the_exact_markov_chain(qh, ql, m):
    """The renewal closed form equals the chain's stationary rate, also where the chain is nearly reducible
    (tiny q: the eigenvector of eigenvalue 1 is ill-determined there, the closed form is not)."""
    assert Dt.flip_rate(qh, ql, m) == pytest.approx(_chain_flip_rate_exact(qh, ql, m), rel=1e-12)


@pytest.mark.parametrize("kw", [{}, {"hysteresis": 1e-5}, {"debounce": 3}, {"tau_filter": 5e-4}])
def test_detector_rate_matches_seeded_simulation(kw):
    law = ImpulseLaw(0.6, 20.0, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    n, s_x, s_v = 40000, 1e-5, 1e-3
    sim = sum(Dt.detector_test(law, 1e-4, n, s_x, s_v, seed=s, **kw)["(i)"] for s in range(2))
    pred = 2 * n * Dt.predicted_detector_rate(s_x, s_v, 1e-3, 1e-4, **kw)
    assert abs(sim - pred) <= 5 * math.sqrt(pred) + 5


def test_noise_threshold_inverts_the_rate():
    s = Dt.noise_threshold(1.0, 1e-3, 1e-4, hysteresis=2e-5)
    assert Dt.predicted_detector_rate(s, math.sqrt(2) * s / 1e-4, 1e-3, 1e-4, hysteresis=2e-5) / 1e-4 \
        == pytest.approx(1.0, rel=1e-6)


def test_filtered_noise_std_against_simulation():
    rng = np.random.default_rng(11)
    a = math.exp(-1e-4 / 5e-4)
    v, out = 0.0, []
    for n in rng.standard_normal(200000):
        v = a * v + (1 - a) * n
        out.append(v)
    assert np.std(out[1000:]) == pytest.approx(Dt.filtered_noise_std(1.0, 5e-4, 1e-4), rel=0.03)


def test_noise_runs_are_reproducible_with_the_same_seed():
    from workbook.partI import numerical_example
    ex = numerical_example()
    rem = {"none": {"velocity": "difference"}}
    a = N.noise_sweep(ex, 0.6, [1e-6], rem, seeds=(4,), t_final=0.1)
    b = N.noise_sweep(ex, 0.6, [1e-6], rem, seeds=(4,), t_final=0.1)
    c = N.noise_sweep(ex, 0.6, [1e-6], rem, seeds=(5,), t_final=0.1)
    assert a == b
    assert a != c
    u1 = F.random_binary_signal(1000, 1e-3, 1.0, 4e-3, seed=2)
    assert np.array_equal(u1, F.random_binary_signal(1000, 1e-3, 1.0, 4e-3, seed=2))
    assert not np.array_equal(u1, F.random_binary_signal(1000, 1e-3, 1.0, 4e-3, seed=3))


# -- baselines and metrics ------------------------------------------------------------------

def test_metrics_of_a_known_square_wave():
    dt, A, period, T = 1e-3, 2.0, 0.1, 1.0
    n = int(round(T / dt))
    t = dt * np.arange(n)
    u = A * np.where((t % period) < period / 2, 1.0, -1.0)
    m = C.control_metrics(np.zeros(n + 1), u, dt, 0.1)
    assert m.abs_integral == pytest.approx(A * T)
    assert m.square_integral == pytest.approx(A ** 2 * T)
    assert m.sign_changes == 2 * int(T / period) - 1
    assert m.total_variation == pytest.approx(2 * A * (2 * int(T / period) - 1))
    assert m.settling_time_s == 0.0 and m.final_error == 0.0
    x = np.r_[np.ones(10), np.zeros(n + 1 - 10)]
    assert C.control_metrics(x, u, dt, 0.5).settling_time_s == pytest.approx(10 * dt)
    assert math.isnan(C.control_metrics(np.ones(n + 1), u, dt, 0.5).settling_time_s)
    assert list(m.table_row()) == ["settling time (s)", "final |x|", "int |u| dt", "int u^2 dt", "sign changes",
                                   "total variation"]


def test_worst_case_rows_and_their_disagreements():
    """Worst case field by field (a nan settling time wins); rows compared by ControlMetrics field."""
    a = C.ControlMetrics(0.01, 1e-3, 2.0, 4.0, 3, 5.0)
    b = C.ControlMetrics(math.nan, 2e-3, 1.0, 8.0, 1, 6.0)
    w = C.worst_case([a, b])
    assert math.isnan(w.settling_time_s) and (w.final_error, w.abs_integral, w.sign_changes) == (2e-3, 2.0, 3)
    assert C.worst_case([a]) == a
    rows, other = [C.ComparisonRow("PD", a)], [C.ComparisonRow("PD", b)]
    assert rows[0].table_row() == {"controller": "PD", **a.table_row()}
    assert C.disagreements(rows, rows) == []
    bad = C.disagreements(rows, other, rel=0.01, keys=("abs_integral", "sign_changes"),
                          abs_tols={"sign_changes": 2})
    assert bad == ["PD: int |u| dt 2 vs 1"]
    with pytest.raises(ParameterError, match="abs_tols must name fields of ControlMetrics"):
        C.disagreements(rows, other, abs_tols={"settling time (s)": 1e-3})
    with pytest.raises(ParameterError, match="rows differ in order"):
        C.disagreements(rows, [C.ComparisonRow("PID", a)])


def test_pole_placement_gains_match_the_closed_forms():
    kp, kd = B.pd_gains(100.0, 27.5)
    assert (kp, kd) == pytest.approx((1e4, 2 * 100 - 27.5))
    kp, ki, kd = B.pid_gains(100.0, 27.5)
    assert (kp, ki, kd) == pytest.approx((3e4, 1e6, 3 * 100 - 27.5))
    m = B.linear_margins(*B.pd_gains(100.0, 27.5), 27.5)
    assert np.allclose(m["poles"], -100.0, atol=1e-3)


def test_switching_curve_reaches_the_origin():
    """Braking at U from the curve (exact damped motion) stops at x = 0."""
    U, D = 2e4, 27.5
    for v0 in (5.0, 20.0):
        x0 = float(B.switching_position(v0, U, D))
        t_stop = math.log1p(D * v0 / U) / D       # v(t) = (v0 + U/D) e^{-Dt} - U/D = 0
        x, v = DampedMass.exact_step(x0, v0, -U, D, t_stop)
        assert abs(x) < 1e-9 and abs(v) < 1e-9


def test_sliding_mode_on_the_surface_decays_like_its_slope():
    ctrl = B.SlidingModeController(50.0, 40.0, 1e5)       # layer gain (u_max / phi) dt = 0.25: stable
    res = simulate_sampled(DampedMass(27.5), ctrl, [-0.1, 5.0], 0.2, 1e-4)
    k = np.searchsorted(res.t, 0.1)
    ratio = res.x[0, k + 100] / res.x[0, k]
    assert ratio == pytest.approx(math.exp(-50.0 * 0.01), rel=0.02)


def test_tuning_is_reproducible_and_respects_the_budget():
    fams = C.baseline_families(2e4, 1e-4, 27.5)
    sm = fams[3]
    plants = [DampedMass(20.0)]
    a = C.tune(sm, plants, [-0.3, 20.0], 0.1, 1e-4, 3e-3, budget=4, seed=1)
    b = C.tune(sm, plants, [-0.3, 20.0], 0.1, 1e-4, 3e-3, budget=4, seed=1)
    assert a.evaluated == 4 and a.params == b.params and a.table == b.table


# -- bad inputs -------------------------------------------------------------------------------

@pytest.mark.parametrize("call, exc, name", [
    (lambda: P.pulse_heights(1.0, -1e-4), ParameterError, "dt"),
    (lambda: P.pulse_heights(1.0, 1e-4, u_max=0.0), ParameterError, "u_max"),
    (lambda: P.pulse_heights(1.0, 1e-4, shape="round"), ParameterError, "shape"),
    (lambda: P.velocity_ratio_pulse(1.2, 20.0, 1e-3), ParameterError, "alpha"),
    (lambda: P.orbit_ratio(0.6, 20.0, -1.0), ParameterError, "delay"),
    (lambda: P.PulseModulator("law"), ParameterTypeError, "inner"),
    (lambda: S.crossing_experiment(0.6, 20.0, 1e-4, phase=1.5), ParameterError, "phase"),
    (lambda: N.MeasuredController(SampledImpulseController(ImpulseLaw(0.6, 20.0), 1e-4), sigma_x=-1.0),
     ParameterError, "sigma_x"),
    (lambda: N.MeasuredController(SampledImpulseController(ImpulseLaw(0.6, 20.0), 1e-4), seed=1.5),
     ParameterTypeError, "seed"),
    (lambda: N.MeasuredController(SampledImpulseController(ImpulseLaw(0.6, 20.0), 1e-4), debounce=0),
     ParameterError, "debounce"),
    (lambda: Dt.flip_rate(0.7, 0.7), ParameterError, r"q_high \+ q_low"),
    (lambda: F.random_binary_signal(10, 1e-3, 1.0, 1e-4), ParameterError, "bit_time"),
    (lambda: F.random_binary_signal(10.5, 1e-3, 1.0, 1e-3), ParameterTypeError, "n"),
    (lambda: F.estimate_frf(np.ones(100), np.ones(99), 1e-3, 16), ParameterError, "u and y"),
    (lambda: F.fit_first_order([1.0, 2.0, 3.0], [1, 1, 1], (5.0, 1.0)), ParameterError, "band"),
    (lambda: F.NominalModel(-1.0, 1.0), ParameterError, "d"),
    (lambda: B.PDController(-1.0, 1.0, 1.0), ParameterError, "kp"),
    (lambda: B.PDController("a", 1.0, 1.0), ParameterTypeError, "kp"),
    (lambda: B.SlidingModeController(1.0, 0.0, 1.0), ParameterError, "phi"),
    (lambda: C.control_metrics(np.zeros(5), np.zeros(5), 1e-3, 0.1), ParameterError, "x"),
    (lambda: C.worst_case([]), ParameterError, "runs"),
    (lambda: C.tune(C.baseline_families(1.0, 1e-3, 1.0)[0], [], [0, 0], 1.0, 1e-3, 0.1, budget=0),
     ParameterError, "budget"),
])
def test_bad_inputs_name_the_parameter(call, exc, name):
    with pytest.raises(exc, match=name):
        call()


# -- checkers of notebooks 06, 07 (workbook.teaching.exercises.partI_studies) -----------------

def test_checkers_grade_reference_close_wrong_and_unattempted():
    ref = P.velocity_ratio_pulse(0.6, 35.0, 2e-3)
    assert check("6.1", None, show=False).status == "not attempted"
    assert check("6.1", ref, show=False).status == "correct"
    first_order = check("6.1", P.velocity_ratio_pulse(0.6, 35.0, 2e-3, "first"), show=False)
    assert first_order.status == "wrong" and "first-order form" in first_order.message    # a ruled-out method
    assert check("6.1", 1.01 * ref, show=False).status == "close"
    assert check("6.1", "no idea", show=False).status == "wrong"
    ref2 = S.sampling_sweep([700.0], alphas=[0.9])[0]["control (i)"]
    assert check("6.2", ref2, show=False).status == "correct"
    assert check("6.2", ref2 + 1, show=False).status == "close"
    assert check("6.3", 2e-5, show=False).status == "correct"
    assert check("6.3", 1e-3, show=False).status == "wrong"
    assert check("7.1", 2.077e4 / (22.15 * math.sqrt(2)), show=False).status == "correct"
    assert check("7.1", 2.077e4 / 22.15, show=False).status == "wrong"
    assert check("7.3", 150.0, show=False).status == "correct"
    assert check("7.3", 400.0, show=False).status == "wrong"
    for ex in ("6.2", "6.3", "7.1", "7.2", "7.3"):
        assert check(ex, None, show=False).status in VERDICT_STATUSES
    with pytest.raises(ParameterError, match="exercise"):
        check("9.9", 1.0)


def test_study_settings_load_with_units_and_provenance():
    s = load_study_settings()
    assert s.unit("u_max_mass") == "m/s^2"
    assert all(s.provenance(k) for k in s.quantities)


# -- package rules on these modules ------------------------------------------------------------

def test_docstrings_of_the_new_modules():
    spec = importlib.util.spec_from_file_location("_docs", Path(__file__).resolve().parents[2] / "meta" / "test_docstrings.py")
    docs = importlib.util.module_from_spec(spec)
    sys.modules["_docs"] = docs          # its dataclasses look their module up
    spec.loader.exec_module(docs)
    mods = [(f"workbook.partI.{m}", importlib.import_module(f"workbook.partI.{m}"), None) for m in MODULES]
    mods.append(("workbook.viz.figures.figs_partI_studies", importlib.import_module("workbook.viz.figures.figs_partI_studies"),
                 None))
    found = docs.offenders(mods)
    assert not found, "\n".join(found)
