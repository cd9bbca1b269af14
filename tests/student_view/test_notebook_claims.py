"""The notebooks' QA guards, moved here: each test recomputes what a notebook computes and asserts it.

A notebook keeps only the checks that teach (``check: … — ours … vs …`` lines
of :mod:`workbook.core.claims`: our number beside an independent one). What
only guards the package — invariants of a result, regression pins of a
study, statements a cell prints about its own numbers — is asserted here,
with the notebook's own calls and parameters, one test per notebook (or per
cell of a long one), named after the notebook and the cell it guards.
Notebooks that run long studies share them between their tests through
module-scoped fixtures; those tests are marked ``slow``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest


# -- the printed checks themselves ---------------------------------------------------------------

def test_claims_print_one_line_and_fail_loudly(capsys):
    from workbook.core import ClaimError, WorkbookError, claim, claim_within
    claim("rest position", 0.2714285714, 0.2714285714 + 3e-12, "solve_ivp", atol=1e-8, unit="m")
    claim_within("ratios", [0.3, 0.4], 0.2, 0.5, "the interval")
    claim_within("(R1)", 0.72, 0.572, None, "the paper's", unit="s")
    out = capsys.readouterr().out.splitlines()
    assert out[0] == ("check: rest position — ours 0.271429 m vs solve_ivp 0.271429 m "
                      "(agree: |Δ| = 3e-12 ≤ 1e-08)")
    assert out[1].endswith("vs the interval [0.2, 0.5] (all 2 inside)")
    assert out[2].endswith("vs the paper's 0.572 s (ours ≥ it)")
    with pytest.raises(ClaimError, match=r"check failed: count — ours \[1, 2\] vs formula \[1, 3\]"):
        claim("count", [1, 2], [1, 3], "formula")
    with pytest.raises(AssertionError, match="below the bound"):
        claim_within("t", 0.5, 0.572, None, "paper")
    with pytest.raises(WorkbookError, match="not finite|nan"):
        claim("nan", float("nan"), 1.0, "q", atol=1.0)
    assert capsys.readouterr().out == ""                    # a failing check prints nothing: it raises


# -- Part I, notebooks 02-05 ---------------------------------------------------------------------

def test_02_simulated_jump_is_the_jump_map():
    """Cell 'The ratio does not depend on D': the exact hybrid simulation applies (12) itself."""
    from workbook.partI import DampedMass, ImpulseLaw, simulate_ideal, velocity_ratio
    for alpha in (0.6, 0.75, 0.9):
        sim = []
        for D in (5.0, 20.0, 35.0, 60.0):
            law = ImpulseLaw(alpha, 20.0, v_stop=0.05, x_deadband=10.0, max_impulses=1)
            p = simulate_ideal(DampedMass(D), law, [-0.3, 20.0], 1.0).events[0]
            sim.append(p.v_after / p.v_before)
        assert np.allclose(sim, velocity_ratio(alpha), atol=1e-9)


def test_03_second_kick_fires_where_free_motion_stops():
    """Cell 'The beta boundary by simulation': the simulator's second kick at the numerical stop."""
    from scipy.integrate import solve_ivp
    from workbook.partI import DampedMass, ImpulseLaw, simulate_ideal
    D, x_star = 30.0, -0.3
    for beta in (0.9 * D / 2, 0.99 * D / 2):
        res = simulate_ideal(DampedMass(D), ImpulseLaw(0.75, beta, v_stop=1e-6, x_deadband=1e-3, max_impulses=2),
                             [x_star, 0.0], 1.0)
        sol = solve_ivp(lambda t, s: [s[1], -D * s[1]], (0.0, 2.0), [x_star, 2 * beta * abs(x_star)],
                        method="DOP853", rtol=1e-11, atol=1e-13)
        assert res.count("i") == 0
        assert abs(res.events[1].x - sol.y[0, -1]) < 1e-6   # v_stop = 1e-6 m/s: within 1e-7 m


def test_03_random_damping_runs_settle():
    """Cells 'The two regimes' and 'Convergence for time-varying D': every seeded run settles."""
    from workbook.partI import ImpulseLaw, cycle_ratio, random_damping, simulate_ideal
    D_lo, D_hi, v_eps = 20.0, 35.0, 1e-6
    assert cycle_ratio(0.75, 20.0, D_hi) < cycle_ratio(0.75, 20.0, D_lo)       # rho decreases in D
    for seed in range(20):
        creep = simulate_ideal(random_damping(seed, D_lo, D_hi, t_end=20.0),
                               ImpulseLaw(0.75, 8.0, v_stop=v_eps, x_deadband=1e-3), [-0.3, 0.0], 20.0)
        assert creep.count("i") == 0 and creep.termination == "settled"     # never crosses, yet converges
        cross = simulate_ideal(random_damping(seed, D_lo, D_hi, t_end=20.0),
                               ImpulseLaw(0.75, 20.0, v_stop=v_eps, x_deadband=1e-4), [-0.3, 0.0], 20.0)
        assert cross.termination == "settled"


def test_03_ideal_law_diverges_sampled_law_settles_at_high_rates():
    """Cells 'Too large a beta' and the sampling-rate table (alpha = 0.9, beta = 20, D = 10)."""
    from workbook.core import simulate_sampled
    from workbook.partI import DampedMass, ImpulseLaw, SampledImpulseController, cycle_ratio, simulate_ideal, stop_ratios
    alpha, beta, D, dt = 0.9, 20.0, 10.0, 1e-4
    ideal = simulate_ideal(DampedMass(D), ImpulseLaw(alpha, beta, v_stop=1e-6, x_deadband=1e-4, max_impulses=12),
                           [-0.3, 0.0], 20.0)
    assert np.allclose(stop_ratios(ideal), cycle_ratio(alpha, beta, D), rtol=1e-6)   # grows by rho per cycle
    law_s = ImpulseLaw(alpha, beta, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    sampled = simulate_sampled(DampedMass(D), SampledImpulseController(law_s, dt), [-0.3, 0.0], 1.0, dt)
    assert abs(sampled.x[0, -1]) <= 1e-4                                              # converges
    settled = {}
    for rate in (10000.0, 100.0):
        h = 1.0 / rate
        r = simulate_sampled(DampedMass(D), SampledImpulseController(law_s, h), [-0.3, 0.0], 3.0, h)
        settled[rate] = r.settling_time(1e-3)
    assert not math.isnan(settled[10000.0]) and math.isnan(settled[100.0])


def test_04_fewer_impulses_at_lower_alpha_and_zeno_without_dead_bands():
    """Cells 'the table of both laws' and 'Zeno behaviour' of the numerical example."""
    from workbook.partI import numerical_example, run_numerical_example, summary_table
    ex = numerical_example()
    results = run_numerical_example(ex)
    n = {(r["alpha"], r["law"]): r["impulses"] for r in summary_table(results, ex.settle_band)}
    assert n[(0.6, "sampled")] < n[(0.9, "sampled")] and n[(0.6, "ideal")] < n[(0.9, "ideal")]
    no_db = run_numerical_example(ex, x_deadband=0.0, v_deadband=0.0, max_impulses=100_000)
    for a in ex.alphas:
        assert no_db[(a, "sampled")].n_events > 10 * results[(a, "sampled")].n_events


@pytest.mark.slow
def test_05_ranked_runs_end_in_the_band_and_conserve_the_area():
    """Cells 'The impulse law on the virtual axis' and 'Two assumptions that decide everything'."""
    import dataclasses
    from workbook import partI as la
    p = la.load_linear_axis()
    for x0 in p.x0_list:
        for which, (run, res, ctrl) in la.rank_runs(la.case_runs(p, x0, n=10, seed=0)).items():
            assert abs(res.x[0, -1]) <= p.backlash                       # the motor side ends in the band
            area = sum(u for _, u in ctrl.pulses) * p.dt * p.gain        # modulation conserves the area
            assert abs(area - sum(e.weight for e in res.events)) < 1e-9 * max(1.0, abs(area))
    a_hi = la.identify_coulomb(p.D, -0.6, p.v0, 15.0)
    base = la.AxisRun(coulomb=p.coulomb, ripple=0.0, ripple_phase=0.0, f2=p.f2, v0=p.v0)
    as_is = la.controlled_run(p, base, -0.6)[0]
    stalls = la.controlled_run(p, dataclasses.replace(base, coulomb=a_hi), -0.6)[0]
    light = la.controlled_run(dataclasses.replace(p, motor_share=0.3), base, -0.6)[0]
    assert abs(stalls.x[0, -1]) > p.backlash                            # the higher friction level stalls
    assert light.n_events > 3 * as_is.n_events                           # a light motor side multiplies them


# -- Part II, notebooks 08-11 --------------------------------------------------------------------

@pytest.fixture(scope="module")
def two_mass():
    from workbook.partII import load_two_mass
    return load_two_mass()


@pytest.fixture(scope="module")
def nominal(two_mass):
    """``min_time(params, solvers=FAST_SOLVERS)``, as notebooks 10 and 11 compute it."""
    from workbook.partII import FAST_SOLVERS, min_time
    return min_time(two_mass, solvers=FAST_SOLVERS, progress=False)


@pytest.fixture(scope="module")
def nominal_ipm(two_mass):
    """``min_time(params, solvers=('HIGHS-ipm',))`` of notebooks 10 and 11."""
    from workbook.partII import min_time
    return min_time(two_mass, solvers=("HIGHS-ipm",))


def test_08_parameters_print_every_provenance_in_full(two_mass):
    keys = ['J1', 'J2', 'k', 'fc', 'fs', 'Umax', 'x_f', 'T']
    flat = " ".join(two_mass.parameters.describe(keys).split())
    assert all(" ".join(two_mass.parameters[k].provenance.split()) in flat for k in keys)


def test_08_slipping_frequency_closed_form_and_eigenvalues(two_mass):
    plant = two_mass.plant()
    J1, J2, k = two_mass.J1, two_mass.J2, two_mass.k
    w_eig = np.abs(np.linalg.eigvals(plant.A).imag).max()
    assert np.isclose(plant.omega_n, np.sqrt(k * (1 / J1 + 1 / J2)), rtol=1e-12)
    assert np.isclose(plant.omega_n, w_eig, rtol=1e-9)


def test_08_exact_plant_does_not_follow_the_rigid_pulse_law(two_mass):
    from workbook.partII import rigid_pulse_displacement, simulate_stickslip
    J, U = two_mass.J1 + two_mass.J2, two_mass.Umax
    d_pwc = rigid_pulse_displacement(0.06, U, J, two_mass.fc)
    x_rest = simulate_stickslip(two_mass.plant(), np.r_[np.full(60, U), np.zeros(940)], 1e-3, t_final=3.0).final_state
    assert abs((two_mass.J1 * x_rest[0] + two_mass.J2 * x_rest[1]) / J - d_pwc) > 1e-3


def test_09_small_lp_profile_bounds_forms_and_rigid_bound(two_mass):
    """Cells 'One solve', 'What Umax buys' and 'Lifted vs sparse' of the 0.05 rad manoeuvre."""
    from workbook.partII import FAST_SOLVERS, min_time, rigid_body_min_time, solve_profile
    small = two_mass.replace(x_f=0.05, T=0.005)
    N = min_time(small, solvers=FAST_SOLVERS).N
    r = solve_profile(small, N, form='lifted', solvers=FAST_SOLVERS)
    assert r.feasible and np.all(r.u >= -1e-9) and np.all(r.u <= small.Umax + 1e-9) and r.u[0] >= small.fs - 1e-9
    J = small.J1 + small.J2
    a, d = (small.Umax - small.fc) / J, small.fc / J
    v = np.sqrt(2 * small.x_f * a * d / (a + d))
    assert v / a + v / d <= N * small.T
    Us = np.geomspace(1.05 * small.fc, 50 * small.Umax, 60)
    tb = np.array([rigid_body_min_time(J, U, small.fc, small.x_f).t_min for U in Us])
    assert np.all(np.diff(tb) < 0) and np.all(tb > np.sqrt(2 * small.x_f * J / small.fc))
    for n in (N - 1, N, N + 5):
        a_ = solve_profile(small, n, form='lifted', solvers=FAST_SOLVERS)
        for block in (1, 10):
            b_ = solve_profile(small, n, form='sparse', solvers=FAST_SOLVERS, block=block)
            assert a_.feasible == b_.feasible                    # the forms decide alike
            assert not a_.feasible or np.allclose(a_.x[:, -1], b_.x[:, -1], atol=1e-7)   # the same final state


def test_10_search_history_bracket_and_decisions(nominal):
    res = nominal
    assert res.stopped_by is None and not res.undecided           # every LP decided, no budget hit
    infeasible = {r.N: r.miss for r in res.history if r.feasible is False}
    assert min(r.N for r in res.history if r.feasible) == res.N and res.N - 1 in infeasible   # one sample wide
    assert all(m > 1e-7 for m in infeasible.values())             # each infeasible LP misses by more than the threshold


def test_10_vertex_ramp_and_interior_minimum(two_mass, nominal, nominal_ipm):
    from workbook.partII import solve_profile, verify_profile
    res, params = nominal, two_mass
    assert solve_profile(params, res.N, solvers=('HIGHS',)).feasible
    x = res.x
    sel = (x[2, :-1] < 0.02) & (np.arange(res.N) > 10) & (res.u > 1.2 * params.fc)
    assert np.all(np.diff(np.nonzero(sel)[0]) == 1)                # one contiguous ramp
    ver = verify_profile(params, res.u, res.T, t_after=1.0)
    w_int, t_int = ver.min_omega1_interior
    w_dense = ver.sim.evaluate(np.linspace(t_int - 5e-3, t_int + 5e-3, 20001))[2]
    assert 0 < w_int <= w_dense.min() + 1e-12 and w_dense.min() - w_int < 1e-9   # exact minimum, confirmed densely
    assert 0 < t_int < ver.t_f and abs(ver.min_omega1_model[1] - ver.t_f) < 2 * res.T
    ver_ipm = verify_profile(params, nominal_ipm.u, nominal_ipm.T, t_after=0.0)
    assert nominal_ipm.N == res.N                                   # same boundary, different point
    assert ver_ipm.min_omega1_interior[0] < ver.min_omega1_interior[0]


def test_10_export_misses_and_the_5ms_lp_lands(two_mass, nominal):
    from workbook.partII import decimate, min_time, verify_profile
    ver5 = verify_profile(two_mass, decimate(nominal.u, 5), 5 * nominal.T, t_after=1.0)
    assert abs(ver5.final_error[0]) > 1e-2                          # the export misses the target
    res5 = min_time(two_mass, T=5 * nominal.T)
    assert np.abs(verify_profile(two_mass, res5.u, res5.T, t_after=0.0).final_error[:2]).max() < 1e-6


def test_11_printed_erratum_row(two_mass):
    from workbook.partII import sensitivity_matrices_paper
    J1, J2, k = two_mass.J1, two_mass.J2, two_mass.k
    _, Kp, _ = sensitivity_matrices_paper(two_mass.plant(), corrected=False)
    assert np.allclose(Kp[2], [-1 / J2, -1 / J2, k / J1 + k / J2], rtol=1e-12)


@pytest.fixture(scope="module")
def robust(two_mass):
    from workbook.partII import FAST_SOLVERS, min_time
    return min_time(two_mass, design='robust', solvers=FAST_SOLVERS)


@pytest.mark.slow
def test_11_robust_design_longer_and_exact_plant_far_from_linear(two_mass, nominal, robust):
    from workbook.partII import stiffness_sweep
    assert robust.t_min >= nominal.t_min                            # extra constraints cannot shorten it
    e = np.unique(np.r_[np.linspace(-0.3, 0.3, 13), [-0.01, -0.003, -0.001, 0.001, 0.003, 0.01]])
    sw = {m: stiffness_sweep(two_mass, {'nominal': nominal.u, 'robust': robust.u}, 1e-3, e, model=m)
          for m in ('exact', 'slip+')}

    def res_at(model, name, rel):
        return float(sw[model].residual[name][np.argmin(np.abs(sw[model].rel_errors - rel))])

    for rel in (-0.01, 0.01):
        assert res_at('exact', 'nominal', rel) > 5 * res_at('slip+', 'nominal', rel)   # exact >> linear


def test_11_friction_miss_exact_against_linear(two_mass, nominal, nominal_ipm):
    from workbook.partII import discretize, fc_sensitivity, verify_profile
    from workbook.partII.experiments.creep_margin import velocity_deficit
    params = two_mass
    lin_sens = abs(fc_sensitivity(*discretize(params.plant().A, params.plant().B, 1e-3), nominal.N)[0])
    for d in (nominal, nominal_ipm):
        w_min, t_star = verify_profile(params, d.u, d.T, t_after=0.0).min_omega1_interior
        d_star = velocity_deficit(params, d.N)[int(round(t_star / d.T))]
        for rel in (1e-4, 1e-2):
            fc = params.fc * (1 + rel)
            v = verify_profile(params, d.u, d.T, t_after=0.0, plant=params.plant(fc=fc, fs=max(params.fs, fc)))
            sticks = any(2 * d.T < a < v.t_f - 2 * d.T for a, b in v.stuck_intervals)
            lin, ex_miss = rel * params.fc * lin_sens, abs(v.final_error[0])
            assert sticks == (rel * params.fc * d_star > w_min)
            assert (ex_miss > 5 * lin) if sticks else np.isclose(ex_miss, lin, rtol=0.05)


@pytest.mark.slow
def test_11_table_I_readings_and_friction_levels(two_mass, nominal):
    from workbook.partII import FAST_SOLVERS, min_time, table_I_sweep
    rows = table_I_sweep(two_mass)
    for row in rows:
        assert row.t_min is not None and row.t_min >= row.rigid_bound
    assert all(abs(row.t_min - 0.572) > 0.01 for row in rows)       # no reading gives the paper's time
    fcs = (4.32e-4, 6e-4, 8e-4, 1.0e-3, 1.58e-3)
    t_fc = {}
    for fc in fcs:
        p = two_mass.replace(fc=fc, fs=max(two_mass.fs, fc))
        t_fc[fc] = min_time(p, solvers=FAST_SOLVERS).t_min
        J = p.J1 + p.J2                                            # (R1) derived again, as the notebook does
        a, d = (p.Umax - p.fc) / J, p.fc / J
        v = np.sqrt(2 * p.x_f * a * d / (a + d))
        assert t_fc[fc] >= v / a + v / d
    times = [t_fc[fc] for fc in fcs]
    assert all(a > b for a, b in zip(times, times[1:]))            # decreasing in fc
    assert times[-1] < 0.572 < times[0]                            # a level in between would match
    assert abs(t_fc[4.32e-4] - nominal.t_min) < 1e-12              # the first row is our reading


# -- Part II, notebooks 14-16 --------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper_profiles_(two_mass):
    """``paper_profiles(params)``: the nominal and robust 1 ms LPs, every 5th sample (notebooks 14, 15)."""
    from workbook.partII.experiments.testbed_study import paper_profiles
    return paper_profiles(two_mass)


def test_14_seeded_draw_encoder_and_jitter():
    from workbook.partII.experiments.testbed import ENCODER_RESOLUTION, Variation, draw_run
    var = Variation()
    d, d2 = draw_run(var, 0, 3), draw_run(var, 0, 3)
    assert d2.friction_scale == d.friction_scale and np.array_equal(d2.jitter, d.jitter)   # seeded: same draw
    assert np.isclose(ENCODER_RESOLUTION, 2 * np.pi / 8192)
    assert abs(np.std(d.jitter[:300]) - var.jitter_sigma) < 0.2 * var.jitter_sigma        # close to the assumed 2 %


@pytest.mark.slow
def test_14_export_testbed_and_scatter(two_mass, paper_profiles_):
    from workbook.partII import discretize, min_time, predict_states, verify_profile
    from workbook.partII.experiments.testbed import Variation, virtual_experiments
    from workbook.partII.experiments.testbed_study import compare_export, reference_run
    params, prof = two_mass, paper_profiles_
    nom = prof['results']['nominal']
    direct5 = min_time(params, T=0.005)
    cmp = compare_export(params, nom.u, nom.T, direct5.u, 0.005)
    pl = params.plant()
    Ad, Bd = discretize(pl.A, pl.B, 0.005)
    model_dec = predict_states(Ad, Bd, prof['nominal'][0], params.fc, np.zeros(4))[:, -1] - params.x_target
    assert abs(model_dec[0]) > 1e-3                                   # (6) fails for the decimated input
    assert abs(cmp.decimated.final_error[0]) > 1e-3
    assert np.isclose(cmp.t_f_decimated, 0.005 * np.ceil(nom.N / 5))  # every 5th sample, each held 5 ms
    ex = virtual_experiments(params, {'nominal': prof['nominal'], 'robust': prof['robust']}, n_runs=25, seed=0)
    for d in ('nominal', 'robust'):                                   # an independent integrator agrees
        e = ex.final_errors(d)
        for which, i in ex.ranking(d).items():
            x_ref = reference_run(params, ex.runs[d][i], 0.005)
            assert abs(x_ref[0, -1] - params.x_f - e[i]) < 1e-3, (d, which)
    rest_rob = verify_profile(params, *prof['robust'], t_after=1.0).rest_theta1 - params.x_f
    assert ex.final_errors('robust').min() < rest_rob < ex.final_errors('robust').max()
    for d in ('nominal', 'robust'):                                   # the peak is the model's, to 15 %
        xm = predict_states(Ad, Bd, prof[d][0], params.fc, np.zeros(4))
        assert abs(ex.spring_torque(d)[1].max() / (params.k * np.abs(xm[0] - xm[1])).max() - 1) < 0.15
    robust5 = min_time(params, design='robust', T=0.005)
    assert abs(verify_profile(params, robust5.u, 0.005, t_after=0.0).final_error[0]) < 1e-6   # lands (eq. (6))
    one = {'friction level': Variation(0.05, 0, 0, 0), 'warpage': Variation(0, 0.10, 0, 0),
           'stiffness': Variation(0, 0, 0.05, 0), 'jitter': Variation(0, 0, 0, 0.02)}
    std = {}
    for name, v in one.items():
        e1 = virtual_experiments(params, {'nominal': prof['nominal'], 'robust': prof['robust']}, n_runs=10,
                                 seed=1, variation=v)
        std[name] = {d: e1.final_errors(d).std() for d in ('nominal', 'robust')}
    assert std['stiffness']['robust'] == std['stiffness']['nominal'] == 0.0   # one spring per testbed: no scatter
    assert min(std, key=lambda n: std[n]['nominal']) == 'stiffness'    # what it targets matters least
    # the k-robust design moving less with the spring: tests/unit/partII/test_testbed_statistics.py


def test_15_rigid_pulse_is_papwc(two_mass):
    from workbook.partII import papwc_pulse
    from workbook.partII.experiments.pulse_sizing import plan_pulse
    n, U, _ = plan_pulse(0.02, 0.0, two_mass, 0.005, sizing='rigid')
    w_ref, U_ref = papwc_pulse(0.02, two_mass.Umax, two_mass.J1, two_mass.fc, 0.005)
    assert np.isclose(n * 0.005, w_ref) and np.isclose(U, U_ref)


def test_15_spring_sizing_beats_rigid_sizing(two_mass):
    from workbook.partII import simulate_stickslip
    from workbook.partII.experiments.pulse_sizing import plan_pulse
    pl = two_mass.plant()
    for d, delta in ((0.02, 0.0), (0.05, 0.0), (0.05, 0.05), (0.03, -0.05), (0.08, 0.08)):
        err = {}
        for sizing in ('rigid', 'spring'):
            n, U, _ = plan_pulse(d, two_mass.k * delta, two_mass, 0.005, sizing=sizing)
            sim = simulate_stickslip(pl, [U] * n, 0.005, x0=[0.0, delta, 0.0, 0.0], t_final=0.3)
            err[sizing] = next(e.x[0] for e in sim.events if e.kind == 'stick') - d
        assert abs(err['spring']) < abs(err['rigid'])                  # the spring torque matters


@pytest.mark.slow
def test_15_feedback_correction_limits_band_and_failures(two_mass, paper_profiles_):
    from workbook.partII.experiments.feedback import PulseFeedback
    from workbook.partII.experiments.feedback_runs import corrected_run, feedback_experiments
    from workbook.partII.experiments.pulse_sizing import resolution
    from workbook.partII.experiments.testbed import ENCODER_RESOLUTION, Variation, draw_run
    params, prof, fb = two_mass, paper_profiles_, PulseFeedback()
    known = corrected_run(params, *prof['nominal'], draw_run(Variation.none(), 0, 0), fb)
    assert np.abs(known.u).max() <= params.Umax                        # actuator limit
    assert abs(known.final_error) <= fb.band + ENCODER_RESOLUTION       # in band, up to the encoder reading
    studies = {d: feedback_experiments(params, *prof[d], n_runs=25, seed=0, feedback=fb) for d in ('nominal', 'robust')}
    for st in studies.values():
        assert st.summary()['spread_ratio'] <= 0.5                      # at least halve the spread
        assert max(np.abs(r.u).max() for r in st.runs) <= params.Umax
        assert all(abs(r.final_error) <= fb.band + ENCODER_RESOLUTION for r in st.runs if r.status == 'in band')
    fine = feedback_experiments(params, *prof['nominal'], n_runs=25, seed=0, feedback=PulseFeedback(band=1e-3))
    naive = feedback_experiments(params, *prof['nominal'], n_runs=25, seed=0,
                                 feedback=PulseFeedback(shaped=False, sizing='rigid', settle=1.0))
    res_max = 2 * resolution(params, 0.005) + ENCODER_RESOLUTION      # gives up below kappa * resolution - band
    assert all(abs(r.final_error) < res_max for r in fine.runs if r.status == 'below resolution')
    assert naive.summary()['closed_spread'] > studies['nominal'].summary()['closed_spread']


@pytest.mark.slow
def test_15_milp_times_above_the_analytic_optimum():
    from workbook.partII.lp.mip import analytic_min_time, mip_min_time
    t_star = analytic_min_time()[0]
    assert np.isclose(t_star, (1 + 2 * np.sqrt(7)) / 3)
    for N in (20, 40):
        s = mip_min_time(N)
        assert s.t_f >= t_star - 1e-6                                  # never below the analytic lower bound
        assert s.t_f - t_star < 2 * s.h                                # within two steps (reversal on a sample)


def test_16_rigid_bounds_closed_forms(two_mass):
    from workbook.partII import rigid_body_min_time
    p, J = two_mass, two_mass.J1 + two_mass.J2
    a = (p.Umax - p.fc) / J
    for braking, d in ((False, p.fc / J), (True, (p.Umax + p.fc) / J)):
        rb = rigid_body_min_time(J, p.Umax, p.fc, p.x_f, braking=braking)
        assert np.isclose(rb.t_min, np.sqrt(2 * p.x_f * (a + d) / (a * d)), rtol=1e-12)   # (R1), (R2)
        assert np.isclose(0.5 * rb.v_peak ** 2 * (1 / a + 1 / d), p.x_f)                   # the distance is covered


@pytest.fixture(scope="module")
def braking_designs(two_mass):
    from workbook.partII import min_time
    return {'res0': min_time(two_mass), 'resb': min_time(two_mass, braking=True),
            'resv': min_time(two_mass, braking=True, solvers=('HIGHS',))}


def test_16_braking_profiles(two_mass, braking_designs):
    from workbook.partII import rigid_body_min_time, verify_profile
    p, J = two_mass, two_mass.J1 + two_mass.J2
    res0, resb, resv = braking_designs['res0'], braking_designs['resb'], braking_designs['resv']
    rb0 = rigid_body_min_time(J, p.Umax, p.fc, p.x_f)
    rbb = rigid_body_min_time(J, p.Umax, p.fc, p.x_f, braking=True)
    assert rbb.t_min <= resb.t_min <= res0.t_min and rb0.t_min <= res0.t_min
    vb = verify_profile(p, resb.u, resb.T)
    assert vb.slip_neg_time == 0.0
    assert resb.u.min() < 0 <= res0.u.min()
    vv = verify_profile(p, resv.u, resv.T)
    assert vv.min_omega1_model[0] < 0 and vv.min_omega1_sim[0] < 0     # predicted by the model, seen on the plant
    assert abs(vv.final_error[0]) > 100 * abs(vb.final_error[0])


def test_16_fragility_and_deficit_bounds(two_mass, braking_designs):
    from workbook.partII import design_model, fc_sensitivity
    from workbook.partII.experiments.creep_margin import SURVIVE_FACTOR, deficit_bound, exact_misses, velocity_deficit
    p, res0 = two_mass, braking_designs['res0']
    m = design_model(p)
    for rel in (1e-3, 1e-2, 3e-2):
        rest_miss = exact_misses(p, res0.u, res0.T, rel_fc=rel)[1]
        lin = abs(rel * p.fc * fc_sensitivity(m.Ad, m.Bd, res0.N)[0])
        assert rest_miss > SURVIVE_FACTOR * lin                        # mass 1 stuck: worse than the linear model
    d = velocity_deficit(p, res0.N)
    t = p.T * np.arange(res0.N + 1)
    assert np.all(d <= deficit_bound(p, t) + 1e-9) and np.all(d <= deficit_bound(p, t, spring=False) + 1e-9)


@pytest.mark.slow
def test_16_margin_sweep_and_the_rule(two_mass, braking_designs):
    from workbook.partII.experiments.creep_margin import eps_cap, eps_rule, linear_miss, margin_row, margin_sweep
    p = two_mass
    grid = [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 2e-1]
    studies = {'interior point': margin_sweep(p, grid), 'vertex (dual simplex)': margin_sweep(p, grid, ('HIGHS',)),
               'interior point, braking': margin_sweep(p, grid, braking=True)}
    for rows in studies.values():
        cap = eps_cap(p, braking=rows[0].braking)
        assert [r.eps for r in rows] == [e for e in grid if e < cap]     # every eps below the cap (C2) solved
        assert all(r1.t_min >= r0.t_min for r0, r1 in zip(rows, rows[1:]))   # a larger eps only removes profiles
        assert all(r.nominal_miss < 1e-6 or r.solver == 'HIGHS' for r in rows)
    vx, ip = studies['vertex (dual simplex)'][0], studies['interior point'][0]
    assert abs(vx.min_omega1_samples - 1e-4) < 1e-7 and ip.min_omega1_samples > 3e-4   # vertex on the bound
    for braking, base in ((False, braking_designs['res0']), (True, braking_designs['resb'])):
        for rel in (1e-3, 3e-3, 1e-2, 3e-2):
            eps = eps_rule(p, rel * p.fc, base.N)
            if eps >= eps_cap(p, braking=braking):
                assert not braking and rel >= 1e-2
                continue
            good = margin_row(p, eps, braking=braking, fc_errors=(rel,), k_errors=())
            assert good.survives(rel)                                  # the rule holds on the exact plant
            assert np.isclose(good.fc_linear[rel], abs(linear_miss(p, good.N, rel)))
    assert ip.eps == p.eps_velocity and not ip.survives(1e-3)


# -- Part I studies, notebooks 06 and 07 ---------------------------------------------------------

@pytest.fixture(scope="module")
def study_settings():
    from workbook.partI.study_settings import load_study_settings
    return load_study_settings()


def test_06_pulse_heights_keep_the_area_under_the_limit():
    from workbook.partI import numerical_example, pulses
    dt = numerical_example().dt
    A = -2 * 0.6 * 11.6
    for u_max in (None, 2e4, 5e3):
        for shape in ('saturate', 'uniform'):
            h = pulses.pulse_heights(A, dt, u_max, shape)
            assert abs(h.sum() * dt - A) < 1e-12 * abs(A)
            assert u_max is None or (np.all(np.abs(h) <= u_max * (1 + 1e-12))
                                     and len(h) == math.ceil(abs(A) / (u_max * dt) - 1e-12))


def test_06_pulse_advance_and_the_reversal_limit(study_settings):
    from workbook.partI import numerical_example, pulses, sampling
    ex, st, alpha = numerical_example(), study_settings, 0.6
    for r in sampling.pulse_width_table(alpha, st.value('pulse_dampings'), st.value('pulse_widths'), ex.dt):
        Dw = r['D'] * r['width (s)']
        assert abs(r['advance sim (m)'] - r['advance exact (m)']) < 1e-9 * abs(r['advance exact (m)'])
        assert abs(r['advance sim (m)'] - r['advance first (m)']) <= 10.0 * r['width (s)'] * Dw   # second order
    for a in ex.alphas:                                  # control (i) stops reversing beyond ln(2 alpha) / D_max
        dt_max = pulses.max_sample_time(a, ex.plant.D_max)
        below = sampling.crossing_experiment(a, ex.plant.D_max, 0.98 * dt_max, phase=0.999)['orbit_ratio']
        above = sampling.crossing_experiment(a, ex.plant.D_max, 1.02 * dt_max, phase=0.999)['orbit_ratio']
        assert below < 0 < above


def test_06_sampling_and_amplitude_sweeps_follow_the_chain(study_settings):
    from workbook.partI import numerical_example, pulses, sampling
    ex = numerical_example()
    for r in sampling.sampling_sweep(study_settings.value('sampling_rates')):
        if r['prediction valid']:
            assert abs(r['control (i)'] - r['predicted (i)']) <= 1
            assert abs(r['settling time (s)'] - r['predicted settling (s)']) <= 2 / r['rate (Hz)']
        else:
            assert r['settling time (s)'] >= r['predicted settling (s)'] - 1 / r['rate (Hz)']
    for a in ex.alphas:
        t_c, v_c, D_c = sampling.first_crossing(ex, a)
        v_k = abs(v_c) * math.exp(-D_c * (math.ceil(t_c / ex.dt) * ex.dt - t_c))   # velocity at the detecting sample
        for r in sampling.amplitude_sweep([None, 1e5, 2e4, 5e3, 1e3], a):
            assert r['max |u| (m/s^2)'] <= r['u_max (m/s^2)'] * (1 + 1e-12)
            u_max = None if math.isinf(r['u_max (m/s^2)']) else r['u_max (m/s^2)']
            n_first = len(pulses.pulse_heights(2 * a * v_k, ex.dt, u_max))
            assert n_first <= r['first pulse train (samples)'] <= n_first + 3          # the pulse, then kicks (ii)
            assert r['settling time (s)'] >= sampling.predicted_settling_time(ex, a, ex.dt) - 1e-12
            assert r['final |x| (m)'] <= ex.x_deadband


def _remedies(rem, ex):
    """The remedies of notebook 06's closed-loop noise section."""
    D_nom = 0.5 * (ex.plant.D_min + ex.plant.D_max)
    return {'none': {'velocity': 'difference'},
            'hysteresis': {'velocity': 'difference', 'hysteresis': rem['hysteresis']},
            'debounce': {'velocity': 'difference', 'debounce': int(rem['debounce'])},
            'hold-off': {'velocity': 'difference', 'holdoff': rem['holdoff']},
            'filter': {'velocity': 'difference', 'tau_filter': rem['tau_filter']},
            'filter + input': {'velocity': 'difference', 'tau_filter': rem['tau_filter'], 'feedforward': True,
                               'D_ff': D_nom}}


@pytest.mark.slow
def test_06_noise_thresholds_remedy_costs_and_the_noise_sweep(study_settings):
    from scipy.special import ndtr
    from workbook.partI import detection, noise, numerical_example, sampling, simulate_ideal
    ex, st, alpha = numerical_example(), study_settings, 0.6
    dt, law, rem = ex.dt, ex.law(alpha, 'sampled'), st.value('remedies')
    settings = {'none': {}, 'hysteresis': {'hysteresis': rem['hysteresis']},
                'debounce': {'debounce': int(rem['debounce'])}, 'filter': {'tau_filter': rem['tau_filter']}}
    for kw in settings.values():                         # seeded runs at half and twice the 1/s threshold
        s_thr = detection.noise_threshold(1.0, ex.v_deadband, dt, **kw)
        low = detection.detector_test(law, dt, 20000, 0.5 * s_thr, math.sqrt(2) * 0.5 * s_thr / dt, seed=2, **kw)['(i)']
        high = detection.detector_test(law, dt, 20000, 2 * s_thr, math.sqrt(2) * 2 * s_thr / dt, seed=2, **kw)['(i)']
        assert low <= 3 and high >= 10
    remedies = _remedies(rem, ex)
    _, _, D_c1 = sampling.first_crossing(ex, alpha)
    for r in noise.remedy_costs(ex, alpha, remedies):    # on the orbit: v+ / v- = 1 - 2 alpha g e^(-D delta)
        pred = 1 - 2 * alpha * r['predicted weight factor'] * math.exp(-D_c1 * r['predicted delay (samples)'] * dt)
        assert abs(r['jump ratio'] - pred) < 1e-6
    nrows = noise.noise_sweep(ex, alpha, st.value('noise_sigmas'), remedies,
                              seeds=tuple(int(s) for s in st.value('noise_seeds')))
    clean = {r['remedy']: r for r in nrows if r['sigma_x (m)'] == 0}
    assert all(r['false (i)'] == 0 and r['false (ii)'] == 0 for r in clean.values())
    srows = sampling.sampling_sweep(st.value('sampling_rates'))
    ref = next(r for r in srows if r['alpha'] == alpha and r['rate (Hz)'] == 1 / dt)   # no measurement chain
    for name in ('none', 'hysteresis', 'debounce'):      # the chain of crossings survives: its predictions hold
        assert abs(clean[name]['settling time (s)'] - ref['predicted settling (s)']) <= 2 * dt
        assert abs(clean[name]['int |u| dt (m/s)'] / ref['predicted int |u| dt (m/s)'] - 1) < 0.05
    assert clean['none']['impulses'] == ref['impulses']
    ideal = simulate_ideal(ex.plant, ex.law(alpha, 'ideal', v_stop=ex.v_stop_sampled), ex.x0, ex.t_final)
    assert abs(clean['hold-off']['int |u| dt (m/s)'] / sum(abs(e.weight) for e in ideal.events) - 1) < 0.02
    assert clean['filter']['int |u| dt (m/s)'] > 2 * ref['predicted int |u| dt (m/s)']   # the plain filter
    assert clean['filter']['settling time (s)'] > 10 * ref['predicted settling (s)']      # breaks the chain
    n_samples = round(ex.t_final / dt)
    for r in nrows:                                      # false crossings bounded by the open-loop rate at x = 0
        kw = remedies[r['remedy']]
        if r['sigma_x (m)'] > 0:
            q_side = float(ndtr(-kw.get('hysteresis', 0.0) / r['sigma_x (m)']))
            bound = n_samples * detection.flip_rate(q_side, q_side, kw.get('debounce', 1))
            assert r['false (i)'] <= bound + 3 and (bound > 0.01 or r['false (i)'] == 0), r
    thresholds = {}
    for name in remedies:
        noisy = [r['sigma_x (m)'] for r in nrows if r['remedy'] == name and r['false (i)'] > 0]
        thresholds[name] = min(noisy) if noisy else float('inf')
    assert thresholds['hysteresis'] >= 10 * thresholds['none']


@pytest.mark.slow
def test_07_frf_fits_friction_and_backlash_biases(study_settings):
    import dataclasses
    from workbook.partI import LinearAxis, frf, load_linear_axis
    st, p = study_settings, load_linear_axis()
    dt = p.dt
    nominal = frf.frf_experiment(frf.NominalModel(p.D, p.gain), 0.3, st, dt)
    fit_c = frf.fit_first_order(nominal['f'], nominal['H'], tuple(st.value('frf_band')), nominal['coherence'], dt=None)
    fz = nominal['fit']
    assert abs(fz.d - p.D) < abs(fit_c.d - p.D) and fz.rms_log_error < fit_c.rms_log_error   # the hold matters
    band, n_sub = tuple(st.value('frf_band')), int(st.value('frf_substeps'))
    variants = {'axis': lambda: LinearAxis(p, p.coulomb, n_sub=n_sub),
                'friction only': lambda: LinearAxis(dataclasses.replace(p, backlash=1e-7), p.coulomb, n_sub=n_sub),
                'backlash only': lambda: LinearAxis(p, 0.0, n_sub=n_sub)}
    amps = st.value('frf_amplitudes')
    runs = [(v, a) for a in amps for v in ('axis', 'friction only')] + [('backlash only', amps[0])]
    skip = int(round(st.value('frf_discard') / dt))
    rows = []
    for variant, amp in runs:
        e = frf.frf_experiment(variants[variant](), amp, st, dt)
        sv = float(np.sqrt(np.mean(e['y'][skip:] ** 2)))
        sv_lin = float(np.sqrt(np.mean(frf.record(frf.NominalModel(p.D, p.gain), e['u'], dt)[skip:] ** 2)))
        assert sv < sv_lin * 1.02                        # friction and backlash never add velocity (same input)
        if variant != 'backlash only' and amp == max(amps):
            assert abs(sv / sv_lin - 1) < 0.05           # large signal: the linear model predicts the RMS velocity
        sel = (e['f'] >= band[0]) & (e['f'] <= band[1])
        rows.append((variant, e['fit'].d, e['fit'].b, float(np.median(e['coherence'][sel]))))
    for variant, d, b, _ in rows:
        if variant == 'friction only':
            assert abs(b / p.gain - 1) < 0.1
        else:
            assert b > 0.98 * p.gain                     # backlash never lowers the gain
        if variant == 'backlash only':
            assert b < p.gain / p.motor_share            # at most the motor-only gain
    d_by_amp = [d for v, d, b, c in rows if v == 'axis']
    assert all(a > b for a, b in zip(d_by_amp, d_by_amp[1:]))          # less excitation, more apparent damping
    coh_by_amp = [c for v, d, b, c in rows if v == 'axis']
    assert all(a < b for a, b in zip(coh_by_amp, coh_by_amp[1:])) and coh_by_amp[-1] > 0.99


def test_07_loop_gain_at_crossover_gives_the_margin():
    from workbook.partI import baselines
    D_nom = 27.5
    for w in (50.0, 200.0):
        kp, kd = baselines.pd_gains(w, D_nom)
        kp3, ki3, kd3 = baselines.pid_gains(w, D_nom)
        for D in (20.0, 35.0):
            m_pd, m_pid = baselines.linear_margins(kp, kd, D), baselines.linear_margins(kp3, kd3, D, ki3)
            for m, L in ((m_pd, lambda s_: (kd * s_ + kp) / (s_ * (s_ + D))),
                         (m_pid, lambda s_: (kd3 * s_ ** 2 + kp3 * s_ + ki3) / (s_ ** 2 * (s_ + D)))):
                Lc = L(1j * m['crossover (rad/s)'])
                assert abs(abs(Lc) - 1) < 1e-6 and abs(180 + np.degrees(np.angle(Lc)) - m['phase margin (deg)']) < 1e-4


@pytest.fixture(scope="module")
def baseline_studies(study_settings):
    """The two studies of notebook 07: the damped mass (tuning budget of the data set) and the axis (budget 6)."""
    from workbook.partI import baseline_study
    st = study_settings
    mass = baseline_study.run_study(baseline_study.mass_setup(st), budget=int(st.value('tuning_budget')),
                                    seed=int(st.value('tuning_seed')))
    axis = baseline_study.run_study(baseline_study.axis_setup(st), budget=6, seed=int(st.value('tuning_seed')))
    return mass, axis


@pytest.mark.slow
def test_07_damped_mass_study_second_method_and_tuning(study_settings, baseline_studies):
    import control as ct
    from workbook.partI import baseline_study, baselines, comparison
    st, (mass, _) = study_settings, baseline_studies
    su = mass.setup
    fine = comparison.compare(mass.factories(), [baseline_study.FineStepPlant(pl, 1) for pl in su.plants],
                              su.x0, su.t_final, su.dt, su.band)
    bad = comparison.disagreements(mass.rows, fine, rel=0.02,
                                   abs_tols={'settling_time_s': 2e-4, 'final_error': 1e-5, 'sign_changes': 1})
    assert all(b.startswith('bang-bang') for b in bad)        # a chattering law: its switch pattern is sensitive
    bb, bb_fine = (next(r for r in rows_ if r.controller.startswith('bang-bang')) for rows_ in (mass.rows, fine))
    assert abs(bb.metrics.abs_integral / bb_fine.metrics.abs_integral - 1) < 0.01
    assert max(bb.metrics.final_error, bb_fine.metrics.final_error) < 1e-3
    by_name = {r.controller: r for r in mass.rows}
    for name, tr in mass.tuned.items():                      # tuning plants = all plants here
        key = f'{name} (fastest = norm-matched)' if f'{name} (fastest = norm-matched)' in by_name else f'{name} (fastest)'
        assert abs(by_name[key].metrics.settling_time_s - tr.worst_settling) < 1e-12
    assert mass.norm_budget == min(by_name[k].metrics.abs_integral for k in su.impulse)
    kp, kd = baselines.pd_gains(mass.matched['PD']['omega'], 27.5)
    T = np.arange(0, su.t_final, 1e-5)
    for pl in su.plants[:2]:                                 # the norm-matched PD never saturates there
        sys_cl = ct.ss([[0, 1], [-kp, -(pl.D_min + kd)]], [[0], [0]], [[1, 0], [-kp, -kd]], [[0], [0]])
        u_c = ct.initial_response(sys_cl, T, su.x0(pl)).outputs[1]
        assert np.max(np.abs(u_c)) < st.value('u_max_mass')


@pytest.mark.slow
def test_07_axis_study_second_method_spread_budget_and_front(study_settings, baseline_studies):
    from workbook.partI import baseline_study, comparison, load_linear_axis
    st, (mass, axis), p = study_settings, baseline_studies, load_linear_axis()
    su_ax = axis.setup
    fine_ax = comparison.compare(axis.factories(), baseline_study.axis_setup(st, substeps=10).plants,
                                 su_ax.x0, su_ax.t_final, su_ax.dt, su_ax.band)
    bad = comparison.disagreements(axis.rows, fine_ax, rel=0.15,
                                   abs_tols={'settling_time_s': 2e-3, 'final_error': 2e-3, 'sign_changes': 3})
    assert all(b.startswith('bang-bang') for b in bad), bad
    bb, bb_fine = (next(r for r in rows_ if r.controller == 'bang-bang (fastest)') for rows_ in (axis.rows, fine_ax))
    assert abs(bb.metrics.abs_integral / bb_fine.metrics.abs_integral - 1) < 0.02   # only its norm is robust
    assert axis.rows[0].metrics.sign_changes == min(r.metrics.sign_changes for r in axis.rows)
    for pl in su_ax.plants:                                  # the seeded runs stay in the stated spread
        assert abs(pl.coulomb / p.coulomb - 1) <= p.spread['coulomb'] and abs(pl.f2 / p.f2 - 1) <= p.spread['f2']
    for name, chosen in axis.matched.items():                # norm-matched sets respect the budget on the tuning runs
        if chosen is not None:
            assert next(r for r in axis.tuned[name].table if r[0] == chosen)[2] <= axis.norm_budget
    for study in (mass, axis):                               # the impulse law: on the front of the mass only
        imp = study.rows[0] if study is axis else study.rows[1]
        dominating = [row for tr in study.tuned.values() for row in tr.table
                      if row[2] <= imp.metrics.abs_integral and row[1] <= imp.metrics.settling_time_s]
        assert (len(dominating) == 0) == (study is mass)
