"""Wear measures, the speed verdict at equal control norm and the FRF friction bias (notebook 07).

Each statement of notebook 07 on these is checked against a second method:
backlash traversals against a hand-built signal and against an event-located
integration (scipy's ``solve_ivp`` with events on the flanks), the first
impact energy against the closed-form free flight, the coarse-to-fine tuning
against a grid twice as fine and against a root search of the norm budget,
the friction-bias formula against the fits and a Monte Carlo average, the
Welch average count against scipy's own segmentation.
"""
import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from workbook.core.sampled import simulate_sampled
from workbook.partI import baseline_study, comparison, frf
from workbook.partI.linear_axis import (LinearAxis, backlash_events, controlled_run, count_traversals, draw_runs,
                                        fine_states, load_linear_axis)
from workbook.partI.study_settings import load_study_settings


@pytest.fixture(scope="module")
def p():
    return load_linear_axis()


@pytest.fixture(scope="module")
def st():
    return load_study_settings()


# -- backlash traversals and impacts -----------------------------------------------------------------

def test_traversals_of_hand_built_signals(p):
    assert count_traversals([1, 1, 0, 0, -1, -1, 0, 1, 0, 1, 0, -1]) == 3
    assert count_traversals([0, 0, 0]) == 0 and count_traversals([1, 0, 1, 0, 1]) == 0   # rattle at one flank
    ax, h = LinearAxis(p, 0.0), p.backlash / 2
    t = np.linspace(0.0, 5.0, 50001)                     # 5 periods of x_m - x_l = 2 h sin(2 pi t)
    side = ax.contact_side(2 * h * np.sin(2 * np.pi * t))
    assert count_traversals(side) == 2 * 5 - 1            # flanks +, -, +, ... : 10 contacts, 9 changes
    assert count_traversals(ax.contact_side(0.9 * h * np.sin(2 * np.pi * t))) == 0   # never leaves the gap
    assert ax.contact_side(1.5 * h) == 1 and ax.contact_side(-1.5 * h) == -1 and ax.contact_side(h) == 0


def test_screw_force_vectorised_equals_scalar(p):
    ax = LinearAxis(p, p.coulomb)
    rng = np.random.default_rng(3)
    X = np.vstack([rng.uniform(-0.03, 0.03, 200), rng.uniform(-50, 50, 200), np.zeros(200), rng.uniform(-50, 50, 200)])
    U = rng.uniform(-1.5, 1.5, 200)
    vec = ax.rhs(0.0, X, U)
    for k in range(200):
        assert np.array_equal(vec[:, k], ax.rhs(0.0, X[:, k], U[k]))


def test_fine_states_close_on_the_samples(p):
    run = draw_runs(p, 1, seed=0)[0]
    res, _ = controlled_run(p, run, -0.6, t_final=0.05)
    xf = fine_states(res.plant, res.x, res.u, p.dt, 8)
    assert np.array_equal(xf[:, ::8], res.x)                 # every 8th column is a recorded sample
    k, j = 40, 3                                             # inside interval k: j steps of dt/8 of Plant.step
    one = dataclasses.replace(p)
    plant = LinearAxis(one, res.plant.coulomb, res.plant.ripple, res.plant.ripple_phase, res.plant.f2, n_sub=j)
    ref = plant.step(k * p.dt, res.x[:, k], res.u[k], j * p.dt / 8)
    assert np.allclose(xf[:, 8 * k + j], ref, rtol=1e-12, atol=1e-12)


def test_first_impact_energy_of_a_free_flight(p):
    """Mid-gap, relative velocity V, no friction, u = 0: both sides decay as e^(-D t), so v_rel = V - D h at the flank."""
    ax, mu, h = LinearAxis(p, 0.0), p.motor_share, p.backlash / 2
    V = 10.0
    x0 = np.array([0.0, (1 - mu) * V, 0.0, -mu * V])
    res = simulate_sampled(ax, lambda t, x: 0.0, x0, 0.01, p.dt)
    ev = backlash_events(ax, res.x, res.u, p.dt, 16)
    t_hit = -math.log(1 - p.D * h / V) / p.D
    assert ev.impact_sides[0] == 1 and abs(ev.impact_times[0] - t_hit) < 1e-6
    assert abs(ev.impact_energies[0] / (0.5 * mu * (1 - mu) * (V - p.D * h) ** 2) - 1) < 1e-6


def _event_count(plant, res):
    """Traversals, impacts and impact energies by event location (solve_ivp, flanks as events), interval by interval."""
    h, mu = plant.params.backlash / 2, plant.params.motor_share

    def plus(t, x, u):
        return x[0] - x[2] - h

    def minus(t, x, u):
        return x[0] - x[2] + h
    plus.direction, minus.direction = 1.0, -1.0            # entering contact at the drive / opposite flank
    last = plant.contact_side(res.x[0, 0] - res.x[2, 0])
    sides, energies = [last] if last else [], []
    for k in range(len(res.u)):
        sol = solve_ivp(plant.rhs, (res.t[k], res.t[k + 1]), res.x[:, k], args=(res.u[k],), method="RK45",
                        rtol=1e-10, atol=1e-12, events=(plus, minus))
        hits = sorted([(t, +1, y) for t, y in zip(sol.t_events[0], sol.y_events[0])]
                      + [(t, -1, y) for t, y in zip(sol.t_events[1], sol.y_events[1])], key=lambda e: e[0])
        for t, side, y in hits:
            if t - res.t[k] < 1e-12 and plant.contact_side(res.x[0, k] - res.x[2, k]) == side:
                continue                                    # already in contact at the sample: no new impact
            sides.append(side)
            energies.append(0.5 * mu * (1 - mu) * (y[1] - y[3]) ** 2)
    sides = np.array(sides)
    return int(np.count_nonzero(sides[1:] != sides[:-1])), len(energies), np.array(energies)


@pytest.mark.slow
def test_traversals_and_impacts_against_event_location(p, st):
    """The impulse law and a norm-matched-like PD on one seeded run: resampled count = event-located count."""
    run = draw_runs(p, 1, seed=0)[0]
    su = baseline_study.axis_setup(st)
    pd = next(f for f in su.families if f.name == "PD")
    plant = run.plant(p)
    plant.rk4_substeps = 4
    runs = [controlled_run(p, run, -0.6)[0],
            simulate_sampled(plant, pd.make(omega=180.0), plant.start_state(-0.6, p.v0), p.t_final, p.dt)]
    for res in runs:
        ev = backlash_events(res.plant, res.x, res.u, p.dt, int(st.value("wear_fine_steps")))
        trav, n_imp, energies = _event_count(res.plant, res)
        assert ev.traversals == trav and ev.impacts == n_imp
        assert np.allclose(ev.impact_energies, energies, rtol=0.02, atol=1e-3)
        ev64 = backlash_events(res.plant, res.x, res.u, p.dt, 64)      # the resampling has converged
        assert (ev64.traversals, ev64.impacts) == (ev.traversals, ev.impacts)


def test_reversals_above_a_threshold():
    u = np.array([1.0, -0.005, 1.0, -1.0, 0.001, -1.0, 1.0, 0.0, 0.5])
    assert comparison.reversals(u, 0.01) == 2
    assert comparison.reversals(u, 0.0) == comparison.control_metrics(np.zeros(len(u) + 1), u, 1.0, 1.0).sign_changes
    with pytest.raises(ValueError, match="threshold"):
        comparison.reversals(u, -1.0)


@pytest.fixture(scope="module")
def axis_study(st):
    return baseline_study.run_study(baseline_study.axis_setup(st), budget=6, seed=int(st.value("tuning_seed")))


@pytest.mark.slow
def test_wear_conclusion_on_the_axis(st, axis_study):
    """The notebook's wear statement: the impulse law traverses the backlash most and hits hardest."""
    su = axis_study.setup
    thr = st.value("wear_reversal_fraction") * su.u_max
    rows = {w.controller: w for w in comparison.wear_table(axis_study.runs, thr, int(st.value("wear_fine_steps")))}
    imp = rows[next(iter(su.impulse))]
    matched = [w for name, w in rows.items() if "norm-matched" in name]
    assert len(matched) == 3
    assert imp.span("backlash_traversals")[0] > 3 * max(w.span("backlash_traversals")[1] for w in matched)
    assert imp.span("impact_energy")[1] > 30 * max(w.span("impact_energy")[1] for w in matched)
    assert imp.span("thermal_load")[1] > 10 * max(w.span("thermal_load")[1] for w in matched)
    assert max(w.span("reversals")[1] for w in matched + [imp]) <= 2          # above 1 % of u_max: all rare
    for name, w in rows.items():                                              # int u^2 dt: the comparison's
        assert w.span("thermal_load")[1] == next(r for r in axis_study.rows if r.controller == name).metrics.square_integral
        for run, res in zip(w.runs, axis_study.runs[name]):
            assert run.thermal_load == pytest.approx(float(np.sum(res.u ** 2) * res.dt), rel=1e-12)
            assert run.backlash_traversals <= run.impacts                     # each traversal ends in an impact
            assert 0 <= run.max_impact_energy <= run.impact_energy
    bb = next(w for n, w in rows.items() if n.startswith("bang-bang"))
    assert bb.span("backlash_traversals")[0] > imp.span("backlash_traversals")[1]


# -- speed at equal control norm on the damped mass --------------------------------------------------

@pytest.fixture(scope="module")
def mass_study(st):
    return baseline_study.run_study(baseline_study.mass_setup(st), budget=int(st.value("tuning_budget")),
                                    seed=int(st.value("tuning_seed")), refine_levels=int(st.value("tuning_refine")))


@pytest.mark.slow
def test_finer_grid_keeps_the_verdict(mass_study):
    chk = baseline_study.refinement_check(mass_study)
    L, L1 = chk["levels"]
    assert chk["same"]
    imp = mass_study.budget_impulse()
    for band in chk["ranking"]:                     # the impulse law is the fastest at equal norm, in both bands
        assert chk["ranking"][band][L][0] == imp == chk["ranking"][band][L1][0]
    for name, (a, b) in chk["families"].items():    # a grid twice as fine moves no settling time by 1 %
        assert b.worst_settling <= a.worst_settling and a.worst_settling - b.worst_settling <= 0.01 * a.worst_settling


@pytest.mark.slow
def test_refined_pd_against_the_norm_boundary(mass_study):
    """Second formulation: the PD pole where the worst int|u|dt equals the budget (root search), its settling time."""
    su = mass_study.setup
    pd = next(f for f in su.families if f.name == "PD")

    def ev(w):
        return comparison._evaluate(pd, {"omega": w}, su.plants, su.x0, su.t_final, su.dt, su.band)
    w_b = brentq(lambda w: ev(w)[1] - mass_study.norm_budget, 140.0, 220.0, xtol=1e-3)
    ts_b = ev(w_b)[0]
    ts = mass_study.refined["PD"].worst_settling
    assert mass_study.matched["PD"]["omega"] <= w_b and 0 <= ts - ts_b <= 0.01 * ts_b
    imp_ts = next(r for r in mass_study.rows if r.controller == mass_study.budget_impulse()).metrics.settling_time_s
    assert ts_b > 1.5 * imp_ts                     # even at the boundary itself the PD is slower


@pytest.mark.slow
def test_same_band_for_every_controller(mass_study):
    su = mass_study.setup
    for band in (su.band, su.deadband):
        rows = mass_study.rows_in_band(band)
        for r in rows:                              # settling into the band, recounted sample by sample
            per_run = []
            for res in mass_study.runs[r.controller]:
                out = [k for k, xk in enumerate(res.x[0]) if abs(xk) > band]
                per_run.append(math.nan if out and out[-1] == len(res.x[0]) - 1
                               else (res.dt * (out[-1] + 1) if out else 0.0))
            ts = math.nan if any(math.isnan(v) for v in per_run) else max(per_run)
            got = r.metrics.settling_time_s
            assert (math.isnan(ts) and math.isnan(got)) or abs(got - ts) < 1e-12
    for r in mass_study.rows:                      # every row settles into the impulse law's dead band by the end
        assert r.metrics.final_error <= su.deadband or r.controller.startswith("bang-bang")


# -- FRF: the friction bias and the Welch averages ---------------------------------------------------

def test_friction_bias_formula_against_monte_carlo():
    rng = np.random.default_rng(0)
    for s in (0.5, 5.0, 50.0):
        v = rng.normal(0.0, s, 400000)
        k = np.mean(135.0 * np.sign(v) * v) / np.mean(v ** 2)
        assert abs((22.15 + k) / frf.friction_bias(22.15, 135.0, s) - 1) < 0.01
    with pytest.raises(ValueError, match="sigma_v"):
        frf.friction_bias(22.15, 135.0, 0.0)


def test_welch_averages_match_scipy_and_the_data_file(st, p):
    from scipy import signal
    n = int(round(st.value("frf_record") / p.dt)) - int(round(st.value("frf_discard") / p.dt))
    nper = int(round(st.value("frf_segment") / p.dt))
    _, t_seg, _ = signal.spectrogram(np.zeros(n), fs=1 / p.dt, nperseg=nper, noverlap=nper // 2)
    assert frf.welch_averages(n, nper) == len(t_seg) == 6
    prov = st.describe(["frf_segment"])
    assert int(re.search(r"averages\s+(\d+)", prov).group(1)) == frf.welch_averages(n, nper)


@pytest.mark.slow
def test_friction_bias_formula_in_its_valid_range(st, p):
    """Friction only: the fit follows d + a_c sqrt(2/pi) / sigma_v while sigma_v > v_reg and leaves it below."""
    n_sub = int(st.value("frf_substeps"))
    rows = frf.friction_bias_sweep(lambda: LinearAxis(dataclasses.replace(p, backlash=1e-7), p.coulomb, n_sub=n_sub),
                                   p.D, p.coulomb, st.value("frf_bias_amplitudes"), st, p.dt)
    valid = [r for r in rows if r["rms v (mm/s)"] > p.v_reg]
    near = [r for r in rows if 0.5 * p.v_reg <= r["rms v (mm/s)"] < p.v_reg]
    low = [r for r in rows if r["rms v (mm/s)"] < 0.4 * p.v_reg]
    assert len(valid) >= 3 and near and low
    assert all(abs(r["fit / d_eq"] - 1) < 0.05 for r in valid)           # the notebook: within 4 %
    assert all(r["fit / d_eq"] - 1 > 0.05 for r in near)                 # the formula 7 to 10 % low
    assert all(1 - r["fit / d_eq"] > 0.15 for r in low)                  # 18 % high, diverging
    assert all(r["kurtosis of v"] < 2 for r in near + low)               # far from the Gaussian 3
    axis = frf.frf_experiment(LinearAxis(p, p.coulomb, n_sub=n_sub), 0.3, st, p.dt)     # the +8.8 % at 0.3 N m
    free = frf.frf_experiment(LinearAxis(p, 0.0, n_sub=n_sub), 0.3, st, p.dt)
    assert abs(axis["fit"].d / frf.friction_bias(p.D, p.coulomb, axis["sigma_v"]) - 1) < 0.02
    assert abs(free["fit"].d / p.D - 1) < 0.01 and axis["fit"].d / p.D - 1 > 0.05
