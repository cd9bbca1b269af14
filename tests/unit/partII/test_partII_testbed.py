"""Part II on the exact plant: virtual testbed, pulse correction, mixed-integer benchmark."""
from __future__ import annotations

import math

import numpy as np
import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.partII import (decimate, load_two_mass, min_time, papwc_pulse, rigid_pulse_displacement,
                             simulate_stickslip, verify_profile)
from workbook.partII.experiments.feedback import PulseFeedback, PulseLoop
from workbook.partII.experiments.feedback_runs import corrected_run, feedback_experiments
from workbook.partII.lp.mip import MIPProblem, analytic_min_time, mip_feasible, mip_min_time, simulate_coulomb
from workbook.partII.experiments.pulse_sizing import plan_pulse, pulse_displacement, pulse_stop, resolution
from workbook.partII.experiments.testbed import (ENCODER_RESOLUTION, JITTER_POOL, RunDraw, RunPlant, Variation, draw_run,
                                     virtual_experiments, virtual_run)
from workbook.partII.experiments.testbed_study import compare_export, reference_run
from workbook.teaching.exercises import check
from workbook.teaching.exercises.grading import EXERCISES, grade_values


@pytest.fixture(scope="module")
def params():
    return load_two_mass()


@pytest.fixture(scope="module")
def nominal(params):
    """The 1 ms nominal LP profile and its export to the 5 ms loop."""
    res = min_time(params)
    return res.u, decimate(res.u, 5)


def _still(index=0, friction=1.0, warpage=0.0):
    return RunDraw(index, friction, warpage, 0.0, 1.0, np.zeros(JITTER_POOL))


# -- the testbed ---------------------------------------------------------------------------------

def test_draws_are_seeded_and_independent_of_the_series_length():
    v = Variation()
    a, b = draw_run(v, 7, 3), draw_run(v, 7, 3)
    assert a.friction_scale == b.friction_scale and np.array_equal(a.jitter, b.jitter)
    assert draw_run(v, 8, 3).friction_scale != a.friction_scale
    assert 1 - 3 * v.friction_sigma <= a.friction_scale <= 1 + 3 * v.friction_sigma
    assert 0 <= a.warpage <= v.warpage_max and abs(a.stiffness_scale - 1) <= v.stiffness_max


def test_experiments_are_reproducible(params, nominal):
    u5 = nominal[1]
    kw = dict(n_runs=3, seed=5, t_after=0.2)
    e1 = virtual_experiments(params, {"n": (u5, 0.005)}, **kw).final_errors("n")
    e2 = virtual_experiments(params, {"n": (u5, 0.005)}, **kw).final_errors("n")
    assert np.array_equal(e1, e2)
    seen = []
    virtual_experiments(params, {"n": (u5, 0.005)}, progress=lambda *a: seen.append(a[:3]), **kw)
    assert seen == [(1, 3, "n"), (2, 3, "n"), (3, 3, "n")]


def test_zero_variation_reproduces_verify_profile_exactly(params, nominal):
    for u, T in ((nominal[0], params.T), (nominal[1], 0.005)):
        ver = verify_profile(params, u, T, t_after=0.5)
        run = virtual_run(params, u, T, draw_run(Variation.none(), 0, 0), t_after=0.5)
        assert np.array_equal(run.error_tf, ver.final_error)
        assert run.final_error == ver.rest_theta1 - params.x_f


def test_sample_by_sample_path_agrees_with_one_simulation(params, nominal):
    """A warpage too small to change the quantised friction forces the per-sample path."""
    u5 = nominal[1]
    one = virtual_run(params, u5, 0.005, _still(), t_after=0.2)
    steps = virtual_run(params, u5, 0.005, _still(warpage=1e-9), t_after=0.2)
    assert np.allclose(one.x, steps.x, atol=1e-9)


def test_friction_scale_acts_like_a_plant_with_that_friction(params, nominal):
    u5 = nominal[1]
    run = virtual_run(params, u5, 0.005, _still(friction=1.05), t_after=0.3)
    pl = params.plant(fc=1.05 * params.fc, fs=1.05 * params.fs)
    sim = simulate_stickslip(pl, u5, 0.005, t_final=(len(u5) + 60) * 0.005)
    assert math.isclose(run.final_error, sim.final_state[0] - params.x_f, abs_tol=1e-12)


def test_warpage_is_evaluated_at_the_state(params, nominal):
    d = RunDraw(0, 1.0, 0.1, 0.3, 1.0, np.zeros(JITTER_POOL))
    run = virtual_run(params, nominal[1], 0.005, d, t_after=0.1)
    q = Variation().friction_quantum
    expect = np.round([d.friction_factor(th) / q for th in run.x[0, :-1]]) * q
    assert np.allclose(run.friction, expect)


def test_reference_integrator_agrees(params, nominal):
    d = draw_run(Variation(), 0, 1)
    run = virtual_run(params, nominal[1], 0.005, d, t_after=0.3)
    x = reference_run(params, run, 0.005, dt=5e-6)
    assert abs(x[0, -1] - run.x[0, -1]) < 1e-3


def test_jittered_hold_lengths(params):
    d = draw_run(Variation(), 0, 0)
    rp = RunPlant(params, d, 0.005)
    assert np.allclose(rp.lengths / 1e-5, np.round(rp.lengths / 1e-5))
    assert np.all(np.abs(rp.lengths / 0.005 - 1) <= 3 * 0.02 + 1e-3)
    run = virtual_run(params, [1e-3] * 10, 0.005, d, t_after=0.0)
    assert np.allclose(run.t_true, np.r_[0.0, np.cumsum(rp.lengths[:10])]) and run.t_true[-1] != run.t[-1]


def test_direct_5ms_design_lands_decimation_does_not(params, nominal):
    direct = min_time(params, T=0.005)
    cmp = compare_export(params, nominal[0], params.T, direct.u, 0.005, t_after=0.2)
    assert abs(cmp.direct.final_error[0]) < 1e-6
    assert abs(cmp.decimated.final_error[0]) > 1e-3


# -- pulse sizing and the correction ------------------------------------------------------------

def test_pulse_sizing_limits(params):
    n, U, d = plan_pulse(0.02, 0.0, params, 0.005, sizing="rigid")
    w, U_ref = papwc_pulse(0.02, params.Umax, params.J1, params.fc, 0.005)
    assert math.isclose(n * 0.005, w) and math.isclose(U, U_ref) and math.isclose(d, 0.02)
    assert math.isclose(pulse_displacement(3e-3, 4e-3, params.J1, params.fc),
                        rigid_pulse_displacement(4e-3, 3e-3, params.J1, params.fc))
    short = pulse_stop(3e-3, 1e-4, params)
    assert math.isclose(short, pulse_displacement(3e-3, 1e-4, params.J1, params.fc), rel_tol=1e-3)
    assert 0.5 * ENCODER_RESOLUTION < resolution(params, 0.005) < 0.02


def test_spring_sizing_predicts_the_exact_stop(params):
    pl = params.plant()
    for d, delta in ((0.03, 0.0), (0.05, 0.03), (0.03, -0.05)):
        n, U, _ = plan_pulse(d, params.k * delta, params, 0.005)
        assert U <= params.Umax
        sim = simulate_stickslip(pl, [U] * n, 0.005, x0=[0.0, delta, 0.0, 0.0], t_final=0.3)
        stop = next(e.x[0] for e in sim.events if e.kind == "stick")
        assert abs(stop - d) < 0.1 * d


def test_feedback_reduces_the_error_on_the_nominal_plant(params, nominal):
    fb = PulseFeedback()
    run = corrected_run(params, nominal[1], 0.005, draw_run(Variation.none(), 0, 0), fb)
    assert abs(run.open_error) > 10 * fb.band
    assert abs(run.final_error) <= fb.band + ENCODER_RESOLUTION
    assert np.abs(run.u).max() <= params.Umax
    assert run.pulses and run.status == "in band" and run.effort > 0


def test_feedback_never_exceeds_umax_and_cuts_the_spread(params, nominal):
    st = feedback_experiments(params, nominal[1], 0.005, n_runs=8, seed=0)
    assert all(np.abs(r.u).max() <= params.Umax for r in st.runs)
    s = st.summary()
    assert s["closed_spread"] < 0.5 * s["open_spread"]
    assert s["pulses_max"] <= st.feedback.max_pulses


def test_a_band_below_resolution_gives_up(params, nominal):
    run = corrected_run(params, nominal[1], 0.005, draw_run(Variation.none(), 0, 0), PulseFeedback(band=1e-4))
    assert run.status in ("below resolution", "budget used")
    assert np.abs(run.u).max() <= params.Umax


def test_loop_output_is_bounded_and_waits_for_mass_2(params):
    loop = PulseLoop(PulseFeedback(), params, 0.005, params.x_f)
    x = np.array([0.7, 0.75, 0.0, 0.0])
    us = [loop.update(x, 0.005 * i) for i in range(20)]
    assert max(abs(u) for u in us) <= params.Umax and any(u != 0 for u in us)
    swinging = PulseLoop(PulseFeedback(), params, 0.005, params.x_f)
    us = [swinging.update(np.array([0.7, 0.9, 0.0, 0.0]), 0.005 * i) for i in range(20)]
    assert not any(us) and swinging.reason == "not settled"     # k A = 2 mN m > fs / 1.5


# -- mixed-integer benchmark ---------------------------------------------------------------------

def test_analytic_minimum_time():
    t, t1, ts = analytic_min_time()
    assert math.isclose(t, (1 + 2 * math.sqrt(7)) / 3) and math.isclose(t1, 1 / 3)
    x = simulate_coulomb([-2.0], ts)[:, -1]
    end = simulate_coulomb([2.0], t - ts, MIPProblem(q0=x[0], v0=x[1]))[:, -1]
    assert np.allclose(end, [-1.0, 0.0], atol=1e-12)


def test_event_simulation_sticks_and_breaks_away():
    p = MIPProblem(q0=0.0, v0=0.0)
    assert np.allclose(simulate_coulomb([0.5, 0.5], 0.1, p)[:, -1], [0.0, 0.0])    # |u| <= f: stuck
    x = simulate_coulomb([1.5], 1.0, p)[:, -1]                                        # a = 0.5
    assert np.allclose(x, [0.25, 0.5])


def test_mip_solution_is_real_and_not_below_the_bound():
    t_star = analytic_min_time()[0]
    sol = mip_min_time(16, tol=1e-3)
    x = simulate_coulomb(sol.u, sol.h)
    assert np.abs(x[:, -1] - [-1.0, 0.0]).max() < 1e-6
    assert np.allclose(x, np.vstack([sol.q, sol.v]), atol=1e-6)
    assert sol.t_f >= t_star - 1e-6 and sol.t_f - t_star < 2 * sol.h
    assert mip_feasible(t_star - 0.01, 16) is None
    assert sol.converged and sol.t_f - sol.t_lo <= 1e-3


def test_mip_limits_are_deterministic_and_reported(monkeypatch):
    """The MILP's verdict is bounded by a node count handed to HiGHS (the same on any machine);
    a wall-clock budget that runs out is reported, not passed off as the converged time."""
    import cvxpy as cp
    seen = {}
    solve = cp.Problem.solve

    def spy(self, *a, **k):
        seen.update(k)
        return solve(self, *a, **k)
    monkeypatch.setattr(cp.Problem, "solve", spy)
    assert mip_feasible(2.3, 16, node_limit=50) is not None
    assert seen["mip_max_nodes"] == 50
    cut = mip_min_time(16, tol=1e-6, time_budget=1e-9)        # budget gone after the first (feasible) MILP
    assert not cut.converged and cut.n_solves == 1 and cut.t_f - cut.t_lo > 1e-6
    with pytest.raises(ParameterError, match="node_limit"):
        mip_feasible(2.3, 16, node_limit=0)


# -- checkers -------------------------------------------------------------------------------------

def test_checkers_grade_and_never_raise_on_none(params, nominal, capsys):
    """The checkers of notebooks 14 and 15 (``workbook.teaching.exercises.partII_experiments``)."""
    assert check("14.1", None).status == "not attempted"
    assert check("15.3", None).status == "not attempted"
    far = analytic_min_time(MIPProblem(qf=-2.0))[0]                  # 15.2 asks for the target at qf = -2
    assert check("15.2", far).status == "correct"
    assert check("15.2", 1.01 * far).status == "close"
    assert check("15.2", analytic_min_time()[0]).status == "wrong"   # the worked example's time
    assert check("15.2", 5.0).status == "wrong"
    n, U, _ = plan_pulse(0.02, 0.0, params, 0.005, sizing="rigid")
    assert check("15.1", (n * 0.005, U)).status == "correct"
    grade_14_3 = EXERCISES["14.3"].checker                  # the 1 ms profile passed in: not designed again
    assert grade_14_3(min_time(params, T=0.005).u, u_fine=nominal[0]).status == "correct"
    assert grade_14_3(nominal[1], u_fine=nominal[0]).status == "wrong"
    assert grade_14_3("not an array", u_fine=nominal[0]).status == "wrong"
    assert check("15.3", 3).status == "wrong"
    assert "not attempted" in capsys.readouterr().out
    assert grade_values("-", None, 1.0, "u", "h", 0.01, 0.1).status == "not attempted"
    assert grade_values("-", "x", 1.0, "u", "h", 0.01, 0.1).status == "wrong"
    assert grade_values("-", [1.0, 2.0], 1.0, "u", "h", 0.01, 0.1).status == "wrong"


# -- bad inputs -----------------------------------------------------------------------------------

@pytest.mark.parametrize("make, error", [
    (lambda p: Variation(friction_sigma=-0.1), ParameterError),
    (lambda p: Variation(warpage_max=2.0), ParameterError),
    (lambda p: Variation(jitter_quantum=0.0), ParameterError),
    (lambda p: draw_run("none", 0, 0), ParameterTypeError),
    (lambda p: draw_run(Variation(), -1, 0), ParameterError),
    (lambda p: virtual_run(p, [1e-3], 0.005, "draw"), ParameterTypeError),
    (lambda p: virtual_run(p, [], 0.005, draw_run(Variation(), 0, 0)), ParameterError),
    (lambda p: virtual_run(p, [1e-3], -1.0, draw_run(Variation(), 0, 0)), ParameterError),
    (lambda p: virtual_experiments(p, [], n_runs=1), ParameterTypeError),
    (lambda p: virtual_experiments(p, {"a": ([1e-3], 0.005)}, n_runs=0), ParameterError),
    (lambda p: virtual_experiments(p, {"a": ([1e-3], 0.005)}, n_runs=1, progress=3), ParameterTypeError),
    (lambda p: PulseFeedback(band=0.0), ParameterError),
    (lambda p: PulseFeedback(gain=2.0), ParameterError),
    (lambda p: PulseFeedback(margin=0.9), ParameterError),
    (lambda p: PulseFeedback(sizing="exact"), ParameterError),
    (lambda p: PulseFeedback(max_pulses=1.5), ParameterTypeError),
    (lambda p: corrected_run(p, [1e-3], 0.005, draw_run(Variation(), 0, 0), feedback="x"), ParameterTypeError),
    (lambda p: plan_pulse(-0.01, 0.0, p, 0.005), ParameterError),
    (lambda p: plan_pulse(0.01, 0.0, p, 0.005, sizing="x"), ParameterError),
    (lambda p: pulse_displacement(3e-3, 5e-3, p.J1, p.fc, tau=p.fc), ParameterError),
    (lambda p: MIPProblem(f=3.0), ParameterError),
    (lambda p: analytic_min_time(MIPProblem(v0=-1.0)), ParameterError),
    (lambda p: mip_min_time(10, t_bracket=(2.0, 1.0)), ParameterError),
    (lambda p: mip_min_time(10, t_bracket=(0.5, 1.0)), ParameterError),
    (lambda p: mip_feasible(2.0, 1), ParameterError),
    (lambda p: simulate_coulomb([1.0], 0.0), ParameterError),
    (lambda p: check("14.9", None), ParameterError),
])
def test_bad_inputs_raise_package_errors(params, make, error):
    with pytest.raises(error):
        make(params)


# -- figures --------------------------------------------------------------------------------------

def test_figures_say_virtual_testbed(params, nominal):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from workbook.viz.figures import figs_testbed as ft
    from workbook.viz.figures.registry import REGISTRY
    assert {"partII_fig03", "partII_fig04", "partII_fig05", "partII_fig06", "partII_fig07_08"} <= set(REGISTRY)
    ex = virtual_experiments(params, {"nominal": (nominal[1], 0.005)}, n_runs=3, t_after=0.2)
    st = feedback_experiments(params, nominal[1], 0.005, n_runs=2)
    figs = [ft.plot_extreme_runs(ex, "nominal"), ft.plot_boxplots(ex, "nominal"), ft.plot_spring_torque(ex),
            ft.plot_final_errors(ex, paper={"nominal": (-0.1, 0.2)}), ft.plot_corrected_run(st.runs[0], params.x_f),
            ft.plot_feedback_spread(st)]
    for fig in figs:
        assert ft.VT in fig.axes[0].get_title()
        assert all("(" in ax.get_ylabel() or ax.get_ylabel() == "rad" for ax in fig.axes)   # units
        assert any("(" in ax.get_xlabel() or ax.get_xticklabels() for ax in fig.axes)
        plt.close(fig.figure)
