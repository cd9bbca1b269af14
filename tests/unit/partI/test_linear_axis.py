"""Virtual linear axis (Part I case study): rigid limit, friction fit, pulse modulation, runs, scene."""
import dataclasses
import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from workbook import partI as la
from workbook.partI import DampedMass


@pytest.fixture(scope="module")
def p():
    return la.load_linear_axis()


def test_rigid_limit_is_the_nominal_model(p):
    stiff = dataclasses.replace(p, backlash=1e-9, f2=1500.0)
    axis = la.LinearAxis(stiff, coulomb=0.0, n_sub=40)
    rigid = DampedMass(p.D)
    x, y = axis.start_state(-0.6, 50.0), np.array([-0.6, 50.0])
    for k, u in enumerate(np.r_[np.full(20, 0.3), np.zeros(60), np.full(10, -0.5), np.zeros(50)]):
        x = axis.step(k * p.dt, x, u, p.dt)
        y = rigid.step(k * p.dt, y, p.gain * u, p.dt)
        assert abs(x[0] - y[0]) < 2e-3 and abs(x[2] - y[0]) < 2e-3


def test_crossing_velocity_matches_ode_and_inverts_identification(p):
    a = la.identify_coulomb(p.D, -0.6, p.v0, 15.0)
    assert la.crossing_velocity(p.D, a, -0.6, p.v0) == pytest.approx(15.0, abs=1e-8)
    ev = lambda t, s: s[0]
    ev.terminal = True
    for a, x0 in ((0.0, -0.6), (135.0, -0.2), (a, -0.6)):
        sol = solve_ivp(lambda t, s: [s[1], -p.D * s[1] - a], (0, 1), [x0, p.v0], events=ev,
                        rtol=1e-11, atol=1e-12)
        assert sol.y_events[0][0][1] == pytest.approx(la.crossing_velocity(p.D, a, x0, p.v0), abs=1e-6)
    assert la.crossing_velocity(p.D, 0.0, -0.6, p.v0) == pytest.approx(50 - 22.15 * 0.6)   # eq. (14)
    with pytest.raises(ValueError, match="viscous damping alone"):
        la.identify_coulomb(p.D, -0.6, p.v0, 40.0)


def test_free_motion_with_backlash_keeps_the_gap(p):
    run = la.draw_runs(p, 1, seed=3)[0]
    res = la.free_motion(p, run, -0.6)
    gap = res.x[0] - res.x[2]
    assert np.all(np.abs(gap) < p.backlash)            # the contact deflection is far below the gap
    assert abs(res.x[1, -1]) < 1e-2 and res.x[0, -1] > 0   # comes to rest beyond 0


def test_pulses_conserve_impulse_area_and_respect_u_max(p):
    run = la.draw_runs(p, 1, seed=1)[0]
    res, ctrl = la.controlled_run(p, run, -0.6)
    assert np.all(np.abs(res.u) <= p.u_max + 1e-12)
    area = res.u.sum() * p.dt * p.gain
    assert area == pytest.approx(sum(e.weight for e in res.events), rel=1e-9)
    first = res.events[0]
    assert first.control == "i" and first.weight == pytest.approx(-2 * p.alpha * first.v_before)   # eq. (6)
    n_full = int(abs(first.weight) / p.gain / (p.u_max * p.dt))
    assert np.all(res.u[int(round(first.t / p.dt)):][:n_full] == -p.u_max)                   # full-torque samples


def test_quantised_zero_does_not_hide_a_crossing():
    from workbook.partI import ImpulseLaw, SampledImpulseController
    c = SampledImpulseController(ImpulseLaw(alpha=0.7, beta=20.0, v_stop=1e-3), 1e-3)
    assert c(0.0, (-1e-3, 1.0)) == 0.0
    assert c(1e-3, (0.0, 1.0)) == 0.0          # exactly on zero: not yet a crossing
    assert c(2e-3, (1e-3, 1.0)) != 0.0         # now it is: fires (the old rule missed it)
    assert c.events[0].control == "i"


def test_runs_settle_in_the_backlash_band_and_rank(p):
    runs = la.case_runs(p, -0.2, n=4, seed=5)
    for _, res, _ in runs:
        assert abs(res.x[0, -1]) <= p.backlash
    rk = la.rank_runs(runs)
    ts = [rk[w][1].settling_time(p.backlash) for w in ("best", "middle", "worst")]
    assert ts == sorted(ts)


def test_bad_parameters(tmp_path, p):
    from importlib.resources import files
    d = json.loads(files("workbook").joinpath("data", "linear_axis.json").read_text())
    del d["gain"]
    f = tmp_path / "axis.json"
    f.write_text(json.dumps(d))
    with pytest.raises(ValueError, match="lacks parameter.*gain"):
        la.load_linear_axis(f)
    with pytest.raises(ValueError, match="motor_share"):
        dataclasses.replace(p, motor_share=1.2)
    with pytest.raises(ValueError, match="coulomb"):
        la.LinearAxis(p, coulomb=-1.0)
    with pytest.raises(ValueError, match="n must be"):
        la.draw_runs(p, 0)


def test_scene_checks_its_input(p):
    from workbook.viz import linear_axis_scene
    run = la.draw_runs(p, 1)[0]
    res, _ = la.controlled_run(p, run, -0.2, t_final=0.05)
    clip = linear_axis_scene([res], ["one"])
    assert "Linear axis" in clip.title and clip.duration > 0
    with pytest.raises(ValueError, match="LinearAxis"):
        linear_axis_scene(["not a result"])
    with pytest.raises(ValueError, match="gap_magnification"):
        linear_axis_scene([res], gap_magnification=0.5)


def test_exercise_5_1_checker(p, capsys):
    from workbook.teaching.exercises import check
    best_run, best_res, _ = la.rank_runs(la.case_runs(p, -0.6, n=10, seed=0))["best"]
    res, _ = la.controlled_run(dataclasses.replace(p, holdoff=0.0), best_run, -0.6)
    assert res.n_events > best_res.n_events          # the rattle in the backlash fires extra impulses
    assert check("5.1", res.n_events) and not check("5.1", res.n_events + 1) and not check("5.1", None)
