"""Part II: parameters, friction law (2), plant, exact stick-slip simulator."""
import json

import numpy as np
import pytest

from workbook.partII import FrictionLaw, papwc_pulse, pwc_pulse_width, rigid_body_min_time, rigid_pulse_displacement
from workbook.partII import (STICK, SLIP_POS, TwoMassFriction, load_two_mass, simulate_stickslip,
                                simulate_timestepping)


@pytest.fixture(scope="module")
def params():
    return load_two_mass()


def test_parameters_have_provenance(params):
    for name in ("J1", "J2", "k", "fc", "fs", "Umax", "x_f", "T"):
        assert params.parameters.provenance(name).strip()
        assert params.parameters.unit(name).strip()
    assert params.fs >= params.fc and params.Umax > params.fc


@pytest.mark.parametrize("field,value,msg", [("J1", -1.0, "J1"), ("k", "abc", "k"), ("T", 0.0, "T"),
                                             ("fs", 1e-4, "fs"), ("Umax", 1e-4, "Umax")])
def test_bad_parameter_file(tmp_path, field, value, msg):
    from importlib.resources import files
    d = json.loads(files("workbook").joinpath("data", "two_mass.json").read_text())
    d[field]["value"] = value
    f = tmp_path / "p.json"
    f.write_text(json.dumps(d))
    with pytest.raises(ValueError, match=msg):
        load_two_mass(f)


def test_missing_field(tmp_path):
    from importlib.resources import files
    d = json.loads(files("workbook").joinpath("data", "two_mass.json").read_text())
    del d["J2"]
    f = tmp_path / "p.json"
    f.write_text(json.dumps(d))
    with pytest.raises(ValueError, match="J2"):
        load_two_mass(f)


def test_plant_rejects_bad_values():
    with pytest.raises(ValueError, match="J1"):
        TwoMassFriction(-1, 1, 1, 0.1, 0.2)
    with pytest.raises(ValueError, match="k"):
        TwoMassFriction(1, 1, -1, 0.1, 0.2)
    with pytest.raises(ValueError, match="fs"):
        TwoMassFriction(1, 1, 1, 0.2, 0.1)


def test_friction_law_cases():
    law = FrictionLaw(1.0, 2.0)
    assert law.torque(0.5, 10.0) == 1.0 and law.torque(-0.5, 10.0) == -1.0
    assert law.torque(0.0, 1.5) == 1.5            # stuck: friction balances
    assert law.torque(0.0, -2.5) == -2.0          # breakaway (|u_sum| > fs)


def test_friction_law_decisions_agree_with_its_torque():
    """mode, breakaway, at_stop, drive and sliding_torque are one law with torque (eq. (2))."""
    from workbook.partII import SLIP_NEG, SLIP_POS, STICK
    law = FrictionLaw(1.0, 2.0)
    rng = np.random.default_rng(3)
    for w, s in zip(rng.choice([-0.5, 0.0, 0.5], 200), rng.uniform(-4.0, 4.0, 200)):
        m = law.mode(w, s)
        if m == STICK:
            assert w == 0 and abs(s) <= 2.0 and law.torque(w, s) == s
        elif w != 0:
            assert law.torque(w, s) == law.sliding_torque(m) and m == np.sign(w)
        else:
            assert m == np.sign(s) and abs(s) > 2.0 and law.torque(w, s) == 2.0 * m   # breakaway
        assert law.drive(m, 3.0) == (0.0 if m == STICK else 3.0 - law.sliding_torque(m))
    assert law.at_stop(SLIP_POS, 1.9) == STICK and law.at_stop(SLIP_POS, -2.1) == SLIP_NEG
    assert law.at_stop(SLIP_NEG, 2.1) == SLIP_POS and law.at_stop(SLIP_NEG, -2.1) == SLIP_NEG   # grazing
    modes = np.array([SLIP_POS, STICK, SLIP_NEG])
    np.testing.assert_array_equal(law.drive(modes, np.array([3.0, 3.0, 3.0])), [2.0, 0.0, 4.0])


def test_the_exact_simulator_obeys_the_friction_law_object(params):
    """Changing the law object alone changes what the simulator computes (one source of eq. (2)):
    a law whose forward break-away level is lower breaks away at that level."""
    from workbook.partII import simulate_stickslip

    class LowForwardBreakaway(FrictionLaw):
        @property
        def breakaway_levels(self):
            return -self.fs, 0.5 * (self.fc + self.fs)

    u = np.linspace(0.0, params.Umax, 400)            # slow ramp from rest, 1 ms steps
    for law, level in ((None, params.fs), (LowForwardBreakaway(params.fc, params.fs), 0.5 * (params.fc + params.fs))):
        pl = params.plant()
        if law is not None:
            pl.friction = law
        first = simulate_stickslip(pl, u, 1e-3).events[0]
        step = u[1] - u[0]
        assert first.kind == "breakaway+" and level < first.u_sum <= level + step, (first, level)


def test_pwc_papwc_consistent():
    J, fc, U, T = 1e-4, 4e-4, 4e-3, 1e-3
    w = pwc_pulse_width(0.3, U, J, fc)
    assert rigid_pulse_displacement(w, U, J, fc) == pytest.approx(0.3, rel=1e-12)
    wp, up = papwc_pulse(0.3, U, J, fc, T)
    assert wp >= w and up <= U and abs(wp / T - round(wp / T)) < 1e-9
    assert rigid_pulse_displacement(wp, up, J, fc) == pytest.approx(0.3, rel=1e-12)


def test_rigid_bound_against_bang_coast_simulation(params):
    # simulate the lumped rigid body numerically with the bang-coast input
    rb = rigid_body_min_time(params.J1 + params.J2, params.Umax, params.fc, params.x_f)
    J = params.J1 + params.J2
    dt = 1e-6
    t = np.arange(0, rb.t_min, dt)
    a = np.where(t < rb.t_accel, (params.Umax - params.fc) / J, -params.fc / J)
    v = np.cumsum(a) * dt
    assert abs(v[-1]) < 1e-3 * rb.v_peak
    assert np.sum(v) * dt == pytest.approx(params.x_f, rel=1e-3)


@pytest.fixture(scope="module")
def demo(params):
    pl = params.plant()
    u = np.r_[np.full(60, params.Umax), np.zeros(200), np.full(30, 2e-3), np.zeros(300)]
    return pl, u, simulate_stickslip(pl, u, 1e-3, t_final=1.0)


def test_events_to_machine_precision(demo):
    pl, u, r = demo
    kinds = {e.kind for e in r.events}
    assert {"stick", "breakaway+", "reversal-"} <= kinds
    for e in r.events[1:]:
        # omega1 just before the event (from the previous segment) is zero to rounding
        i = np.searchsorted(r.seg_t1, e.t - 1e-15)
        seg_x = pl.propagate(int(r.seg_mode[i]), r.seg_x0[:, i], float(r.seg_u[i]), e.t - r.seg_t0[i])
        if e.kind in ("stick",) or e.kind.startswith("reversal"):
            assert abs(seg_x[2]) < 1e-12
        else:  # breakaway: |u_sum| = fs
            assert abs(abs(e.u_sum) - pl.fs) < 1e-15


def test_stick_and_breakaway_conditions(demo):
    pl, u, r = demo
    for e in r.events:
        if e.kind == "stick":
            assert abs(e.u_sum) <= pl.fs
    # while stuck omega1 is exactly zero and theta1 constant
    for a, b in r.stuck_intervals(1e-4):
        x = r.evaluate(np.linspace(a, b, 5))
        assert np.all(x[2] == 0) and np.ptp(x[0]) == 0


def test_energy_balance(demo):
    pl, u, r = demo
    assert np.abs(r.energy_balance()).max() < 1e-12 * pl.energy(r.x_samples).max() + 1e-18


def test_against_fine_step_reference(demo):
    pl, u, r = demo
    t, xr = simulate_timestepping(pl, u, 1e-3, 5e-6, t_final=0.3)
    xe = r.evaluate(t)
    scale = np.abs(xe).max(axis=1)
    assert np.all(np.abs(xe - xr).max(axis=1) < 5e-3 * scale)


def test_no_retrigger_at_breakaway(params):
    pl = params.plant()
    # net torque exactly at fs, then slightly above: one breakaway, then slip
    r = simulate_stickslip(pl, [params.fs, params.fs * 1.01], 1e-3)
    assert r.events[0].kind == "breakaway+" and r.events[0].t == pytest.approx(1e-3)
    assert r.seg_mode[-1] == SLIP_POS and len(r.events) == 1


def test_stays_stuck_below_stiction(params):
    pl = params.plant()
    r = simulate_stickslip(pl, [0.99 * params.fs] * 10, 1e-3)
    assert np.all(r.seg_mode == STICK) and np.all(r.x_samples == 0)


def test_simulator_bad_input(params):
    pl = params.plant()
    with pytest.raises(ValueError, match="T"):
        simulate_stickslip(pl, [1e-3], 0.0)
    with pytest.raises(ValueError, match="u"):
        simulate_stickslip(pl, [], 1e-3)


# -- the closed-form (modal) flows against the matrix exponential --------------------------------

def _expm_states(pl, mode, x0, u, taus):
    """Reference: ``expm`` of the augmented 5x5 matrix of the mode, one per ``tau``."""
    from scipy.linalg import expm
    A, b = pl.affine(mode, u)
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = A, b
    out = np.array([(expm(M * t) @ np.r_[x0, 1.0])[:4] for t in taus]).T
    if mode == STICK:
        out[2] = 0.0
    return out


def _plants(params):
    return [params.plant(), params.plant(k=1.02 * params.k),
            params.plant(beta=1e-4, c1=2e-5, c2=1e-5), params.plant(c1=1e-3)]


@pytest.mark.parametrize("which", range(4))
def test_modal_propagation_matches_expm(params, which):
    from workbook.partII import SLIP_NEG
    pl = _plants(params)[which]
    rng = np.random.default_rng(which)
    taus = np.r_[0.0, 1e-9, 1e-6, 1e-3, 5e-3, 0.05, rng.uniform(0, 1.5, 6)]
    for mode in (SLIP_POS, SLIP_NEG, STICK):
        for _ in range(5):
            x0 = rng.normal(size=4) * [1.0, 1.0, 10.0, 10.0]
            if mode == STICK:
                x0[2] = 0.0
            u = float(rng.uniform(-4e-3, 4e-3))
            ref = _expm_states(pl, mode, x0, u, taus)
            scale = np.abs(ref).max(axis=1, keepdims=True)
            assert np.all(np.abs(pl.propagate(mode, x0, u, taus) - ref) <= 2e-12 * scale)
            for j, t in enumerate(taus):        # scalar tau
                assert np.all(np.abs(pl.propagate(mode, x0, u, t) - ref[:, j]) <= 2e-12 * scale[:, 0])
            grid = pl.grid(mode, x0, u, 0.02, 4)
            ref_g = _expm_states(pl, mode, x0, u, np.linspace(0, 0.02, 5))
            assert np.all(np.abs(grid - ref_g) <= 2e-12 * np.abs(ref_g).max(axis=1, keepdims=True))
            Phi, gam = pl.transition(mode, u, 5e-3)
            ref_t = _expm_states(pl, mode, x0, u, [5e-3])[:, 0]
            assert np.all(np.abs(Phi @ x0 + gam - ref_t) <= 2e-12 * np.abs(ref_t).max())


def test_modal_scalar_functional_matches_states(params):
    from workbook.partII.exact.flows import flows
    pl = params.plant(k=0.9 * params.k)
    pf = flows(pl)
    r = np.array([0.3, -0.2, 0.1, 0.5])
    x0 = np.array([0.2, 0.25, 3.0, -1.0])
    for mode in (SLIP_POS, STICK):
        x = x0.copy()
        if mode == STICK:
            x[2] = 0.0
        b = pl.friction.drive(mode, 2e-3)
        f = pf.by_mode[mode].functional(r, 0.7, x, b)
        taus = np.r_[0.0, 1e-7, 3e-3, 0.4, 1.1]
        ref = r @ _expm_states(pl, mode, x, 2e-3, taus) + 0.7
        assert np.allclose([f(float(t)) for t in taus], ref, rtol=0, atol=2e-12 * np.abs(ref).max())


def test_rigid_body_mode_is_exact(params):
    """The double zero eigenvalue of A: the rigid body under a constant net torque moves
    as a parabola; from rest with the spring relaxed it is the only motion only if the
    torque acts on the centre of mass, so check the centre of mass instead."""
    pl = params.plant()
    J = pl.J1 + pl.J2
    u = 3e-3
    t = np.array([0.0, 0.1, 0.7, 2.0])
    x = pl.propagate(SLIP_POS, np.zeros(4), u, t)
    cm = (pl.J1 * x[0] + pl.J2 * x[1]) / J
    assert np.allclose(cm, 0.5 * (u - pl.fc) / J * t ** 2, rtol=1e-13, atol=0)


def test_critically_damped_plant_falls_back_to_expm(params):
    from workbook.partII.exact.flows import flows
    from workbook.partII.exact.modal import ExpmFlow
    c2 = 2 * np.sqrt(params.k * params.J2)          # mass 2 alone critically damped: stick F defective
    pl = params.plant(c2=c2)
    assert isinstance(flows(pl).by_mode[STICK], ExpmFlow)
    x0 = np.array([0.0, 0.01, 0.0, 0.3])
    ref = _expm_states(pl, STICK, x0, 0.0, [0.0, 0.01, 0.3])
    assert np.allclose(pl.propagate(STICK, x0, 0.0, [0.0, 0.01, 0.3]), ref, rtol=1e-12, atol=1e-15)
    u = np.r_[np.full(40, params.Umax), np.zeros(300)]
    r = simulate_stickslip(pl, u, 1e-3, t_final=0.5)
    t, xr = simulate_timestepping(pl, u, 1e-3, 5e-6, t_final=0.5)
    xe = r.evaluate(t[::20])
    assert np.all(np.abs(xe - xr[:, ::20]).max(axis=1) < 5e-3 * np.abs(xe).max(axis=1))


def test_expm_fallback_agrees_with_the_modal_flow(params):
    from workbook.partII.exact.flows import flows
    from workbook.partII.exact.modal import ExpmFlow
    pl = params.plant(beta=1e-4, c1=2e-5, c2=1e-5)
    rng = np.random.default_rng(3)
    for mode, A, B in ((SLIP_POS, pl.A, pl.B), (STICK, pl.A_stick, np.zeros(4))):
        slow, fast = ExpmFlow(A, B, stick=mode == STICK), flows(pl).by_mode[mode]
        X = rng.normal(size=(4, 6)) * [[1], [1], [10], [10]]
        X[2] *= mode != STICK
        b = np.array([pl.friction.drive(mode, v) for v in rng.uniform(-4e-3, 4e-3, 6)])
        tau = rng.uniform(0, 1, 6)
        assert np.allclose(slow.states(X, b, tau), fast.states(X, b, tau), rtol=0, atol=1e-12 * np.abs(X).max())
        f, g = slow.functional([1.0, 2.0, 3.0, 4.0], 0.5, X[:, 0], b[0]), fast.functional(
            [1.0, 2.0, 3.0, 4.0], 0.5, X[:, 0], b[0])
        assert f(0.3) == pytest.approx(g(0.3), abs=1e-12 * np.abs(X).max())


def test_nominal_path_uses_no_matrix_exponential(params, monkeypatch):
    import workbook.partII.exact.modal as modal
    from workbook.partII import verify_profile

    def boom(*a, **k):
        raise AssertionError("expm called on the closed-form path")
    monkeypatch.setattr(modal, "expm", boom)
    u = np.r_[np.full(60, params.Umax), np.zeros(200), np.full(30, 2e-3), np.zeros(300)]
    v = verify_profile(params, u[::5], 5e-3, t_after=0.5, plant=params.plant(k=1.02 * params.k))
    assert len(v.sim.events) > 0


# -- event times against an independent bisection on expm --------------------------------------

def _bisect_event(pl, mode, x0, u, h, g):
    """First sign change of ``g(x(tau))`` on a fine expm grid over ``[0, h]``, then bisection."""
    taus = np.linspace(0.0, h, 401)
    gv = np.array([g(x) for x in _expm_states(pl, mode, x0, u, taus).T])
    j = int(np.flatnonzero(gv[1:] < 0)[0])
    a, b = taus[j], taus[j + 1]
    for _ in range(80):
        m = 0.5 * (a + b)
        if g(_expm_states(pl, mode, x0, u, [m])[:, 0]) < 0:
            b = m
        else:
            a = m
    return 0.5 * (a + b)


def test_event_times_against_bisection(demo):
    pl, u, r = demo
    checked = 0
    for e in r.events[1:]:
        i = int(np.searchsorted(r.seg_t1, e.t - 1e-15))     # the segment that ends at the event
        m, x0, ui, t0 = int(r.seg_mode[i]), r.seg_x0[:, i], float(r.seg_u[i]), r.seg_t0[i]
        if r.seg_t1[i] - t0 < 1e-6:
            continue
        if m == STICK:
            def g(x):
                return pl.fs - abs(pl.u_sum(x, ui))
        else:
            def g(x):
                return m * x[2]
        tb = t0 + _bisect_event(pl, m, x0, ui, r.seg_t1[i] - t0 + 1e-9, g)
        assert abs(tb - e.t) < 1e-12, (e.kind, e.t, tb)
        checked += 1
    assert checked >= 3


def test_min_velocity1_is_the_true_minimum(demo):
    pl, u, r = demo
    vmin, tmin = r.min_velocity1()
    t = np.union1d(np.linspace(0, r.t_final, 200001), r.seg_t0)
    w = r.evaluate(t)[2]
    assert vmin <= w.min() + 1e-12 and vmin >= w.min() - 1e-6 * abs(w.min())
    assert abs(r.evaluate(tmin)[2] - vmin) < 1e-12
    # on a window inside the profile
    v2, t2 = r.min_velocity1(0.05, 0.2)
    sel = (t >= 0.05) & (t <= 0.2)
    assert 0.05 <= t2 <= 0.2 and v2 <= w[sel].min() + 1e-12


def test_verify_model_minimum_matches_stepwise_grid(params):
    from workbook.partII import verify_profile
    u = np.r_[np.full(60, params.Umax), np.zeros(200), np.full(30, 2e-3), np.zeros(300)][::5]
    T = 5e-3
    pl = params.plant()
    v = verify_profile(params, u, T, t_after=0.2)
    xm, best = np.zeros(4), (np.inf, 0.0)
    for i, uk in enumerate(u):                     # the LP's slip+ model, sample by sample
        xs = _expm_states(pl, SLIP_POS, xm, float(uk), np.linspace(0, T, 9))
        j = int(np.argmin(xs[2, 1:])) + 1
        if xs[2, j] < best[0]:
            best = (xs[2, j], (i + j / 8) * T)
        xm = xs[:, -1]
    assert v.min_omega1_model[0] == pytest.approx(best[0], rel=1e-10, abs=1e-12)
    assert v.min_omega1_model[1] == pytest.approx(best[1], abs=1e-12)


@pytest.mark.parametrize("gap", [-1e-9, 1e-9])
@pytest.mark.parametrize("tm", [2.5e-3, 1.7e-3])
def test_grazing_dip_inside_one_bracketing_cell(params, gap, tm):
    """omega1 dips to a minimum between two grid points that are both positive: a dip just
    below zero is an event, one just above is none (the rigid-body velocity shifts omega1
    by a constant, so the depth of the dip is set exactly)."""
    pl = params.plant()
    w = pl.omega_n
    T, R = 5e-3, 0.5                       # one cell of 5 ms; relative motion -R cos(w (t - tm))
    Jt = pl.J1 + pl.J2
    w_rel0, d0 = -R * np.cos(w * tm), R * np.sin(w * tm) / w
    u = pl.fc                               # drive 0 in slip+: no rigid acceleration
    x0 = np.array([d0, 0.0, pl.J2 / Jt * w_rel0, -pl.J1 / Jt * w_rel0])
    taus = np.linspace(0, T, 2001)
    w1 = _expm_states(pl, SLIP_POS, x0, u, taus)[2]
    j = int(np.argmin(w1))
    assert 0 < j < len(taus) - 1 and w1[0] > w1[j] and w1[-1] > w1[j]
    shift = -w1[j] + gap                   # the minimum becomes ~gap (grid minimum within 1e-12)
    x = x0 + shift * np.array([0.0, 0.0, 1.0, 1.0])
    r = simulate_stickslip(pl, [u], T, x0=x)
    if gap < 0:
        assert len(r.events) == 1 and 0 < r.events[0].t < tm
        assert abs(r.events[0].x[2]) == 0.0
        seg_end = pl.propagate(SLIP_POS, x, u, r.events[0].t)
        assert abs(seg_end[2]) < 1e-12
    else:
        assert r.events == [] and list(r.seg_mode) == [SLIP_POS]
        assert r.min_velocity1()[0] == pytest.approx(gap, abs=1e-11)


def test_perturbed_plant_and_rest_target(params):
    """One model-error scenario (k and both friction levels scaled) and one terminal state."""
    from workbook.partII import perturbed_plant, rest_target
    from workbook.core.errors import ParameterError
    pl = perturbed_plant(params, k_err=0.2, f_err=-0.1)
    assert pl.k == pytest.approx(1.2 * params.k, rel=1e-15)
    assert (pl.fc, pl.fs) == (pytest.approx(0.9 * params.fc, rel=1e-15), pytest.approx(0.9 * params.fs, rel=1e-15))
    assert perturbed_plant(params).k == params.k
    with pytest.raises(ParameterError, match="k_err"):
        perturbed_plant(params, k_err=-1.0)
    with pytest.raises(ParameterError, match="f_err"):
        perturbed_plant(params, f_err=float("nan"))
    np.testing.assert_array_equal(rest_target(0.5), [0.5, 0.5, 0.0, 0.0])
    np.testing.assert_array_equal(params.x_target, rest_target(params.x_f))
    from workbook.partII import design_model
    np.testing.assert_array_equal(design_model(params, design="robust").x_target[:4], params.x_target)
