"""Part I: jump map, beta boundary, cycle map, numerical example, exact vs numerical."""
import math

import numpy as np
import pytest

from workbook.partI import numerical_example, run_numerical_example
from workbook.partI import (ImpulseLaw, SampledImpulseController, beta_interval, beta_min,
                              cycle_map_with_threshold, cycle_ratio, jump_control_i,
                              simulate_ideal, velocity_ratio)
from workbook.partI import DampedMass, PiecewiseConstantDamping
from workbook.core import simulate_sampled


@pytest.mark.parametrize("alpha", [0.55, 0.6, 0.75, 0.9, 0.99])
@pytest.mark.parametrize("D", [0.5, 5.0, 20.0, 35.0, 60.0])
def test_jump_ratio_independent_of_D(alpha, D):
    law = ImpulseLaw(alpha, 20.0, v_stop=0.05, x_deadband=10.0, max_impulses=1)
    res = simulate_ideal(DampedMass(D), law, [-0.3, 20.0], 2.0)
    p = res.events[0]
    assert p.control == "i" and p.x == 0.0
    assert abs(p.v_after / p.v_before - (1 - 2 * alpha)) < 1e-9
    # the crossing velocity follows eq. (14): v = v0 - D (0 - x0)
    assert abs(p.v_before - (20.0 - D * 0.3)) < 1e-9
    assert abs(jump_control_i(-3.0, alpha) - (1 - 2 * alpha) * -3.0) < 1e-12
    assert velocity_ratio(alpha) == pytest.approx(1 - 2 * alpha)


@pytest.mark.parametrize("D", [10.0, 30.0, 70.0])
def test_beta_boundary(D):
    x_star = -0.2
    for factor, should_reach in ((0.98, False), (1.02, True)):
        law = ImpulseLaw(0.75, factor * D / 2, v_stop=1e-9, x_deadband=1e-6, max_impulses=2)
        res = simulate_ideal(DampedMass(D), law, [x_star, 0.0], 5.0)
        assert res.events[0].control == "ii"
        reached = len(res.events) > 1 and res.events[1].control == "i"
        assert reached == should_reach
        if not reached:  # stopped (at the detector) at x* + 2 beta |x*| / D
            assert res.events[1].x == pytest.approx(x_star * (1 - factor), rel=1e-6)
    assert beta_min(D) == D / 2


@pytest.mark.parametrize("alpha,beta,D", [(0.6, 20.0, 25.0), (0.75, 20.0, 30.0), (0.9, 12.0, 20.0)])
def test_cycle_map_matches_simulation(alpha, beta, D):
    v_stop = 0.002
    law = ImpulseLaw(alpha, beta, v_stop=v_stop, x_deadband=1e-9)
    res = simulate_ideal(DampedMass(D), law, [-0.3, 0.0], 5.0)
    det = [abs(p.x) for p in res.events if p.control == "ii"][1:]
    pairs = [(a, b) for a, b in zip(det, det[1:]) if (2 * beta - D) * a - v_stop > 0 and b > 0]
    assert len(pairs) >= 2
    for a, b in pairs[:3]:
        pred = cycle_map_with_threshold(a, alpha, beta, D, v_stop)
        if pred > 0:
            assert b == pytest.approx(pred, rel=1e-9)
    # and for a vanishing threshold the ratio is rho
    law = ImpulseLaw(alpha, beta, v_stop=1e-12, x_deadband=1e-9, max_impulses=6)
    det = [abs(p.x) for p in simulate_ideal(DampedMass(D), law, [-0.3, 0.0], 20.0).events
           if p.control == "ii"]
    assert det[2] / det[1] == pytest.approx(cycle_ratio(alpha, beta, D), rel=1e-6)


def test_design_region_bounds_convergence():
    alpha, D = 0.8, 20.0
    lo, hi = beta_interval(alpha, D, D)
    assert lo == D / 2 and hi == pytest.approx(D * alpha / (2 * alpha - 1))
    assert cycle_ratio(alpha, hi, D) == pytest.approx(1.0)
    assert cycle_ratio(alpha, 0.99 * hi, D) < 1 < cycle_ratio(alpha, 1.01 * hi, D)


def test_numerical_example_fewer_impulses_for_lower_alpha():
    """Dead bands of data/partI_numerical_example.json: x_db = 0.1 mm, v_db = 1 mm/s."""
    ex = numerical_example()
    assert (ex.x_deadband, ex.v_deadband) == (1e-4, 1e-3)
    res = run_numerical_example(ex)
    for kind in ("ideal", "sampled"):
        assert res[(0.6, kind)].n_events < res[(0.9, kind)].n_events
        for a in ex.alphas:
            assert abs(res[(a, kind)].final_state[0]) < ex.settle_band
    # sampled: crossings shrink |v| by 2 alpha - 1 until below the dead band
    for a in ex.alphas:
        r = res[(a, "sampled")]
        v1 = abs(next(e.v_before for e in r.events if e.control == "i"))
        n_pred = math.ceil(math.log(v1 / ex.v_deadband) / math.log(1 / (2 * a - 1)))
        assert abs(r.count("i") - n_pred) <= 1


def test_no_dead_band_is_zeno_but_reported():
    ex = numerical_example()
    law = ex.law(0.9, "sampled", x_deadband=0.0, v_deadband=0.0, max_impulses=500)
    ctrl = SampledImpulseController(law, ex.dt)
    r = simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt)
    assert r.n_events == 500 and r.termination == "max_impulses"


def test_exact_step_matches_fine_rk4():
    plant = DampedMass(23.0)
    x = np.array([-0.2, 3.0])
    exact = plant.step(0.0, x, 150.0, 0.01)
    rk4 = super(DampedMass, plant).step(0.0, x, 150.0, 0.01)  # generic RK4 of Plant
    assert np.allclose(exact, rk4, rtol=1e-9, atol=1e-12)


def test_ideal_and_fine_sampled_agree_on_free_motion_and_first_crossing():
    """Exact hybrid vs a 1 MHz sampled run: first crossing time and velocity."""
    plant = DampedMass(27.5)
    law = ImpulseLaw(0.75, 20.0, v_stop=0.05, x_deadband=10.0, max_impulses=1)
    ideal = simulate_ideal(plant, law, [-0.3, 20.0], 0.05)
    dt = 1e-6
    s = simulate_sampled(plant, SampledImpulseController(law, dt), [-0.3, 20.0], 0.05, dt)
    assert abs(s.events[0].t - ideal.events[0].t) <= 2 * dt
    assert s.events[0].v_before == pytest.approx(ideal.events[0].v_before, rel=1e-4)
    k = np.linspace(0, int(ideal.events[0].t * 0.99 / dt), 50).astype(int)
    t = k * dt
    assert np.allclose(ideal.evaluate(t), s.x[:, k], atol=1e-9)


def test_piecewise_damping_exact_across_breakpoints():
    prof = PiecewiseConstantDamping((0.01, 0.02), (10.0, 30.0, 20.0))
    plant = DampedMass(prof)
    law = ImpulseLaw(0.75, 20.0, v_stop=0.05, x_deadband=10.0, max_impulses=1)
    res = simulate_ideal(plant, law, [-1.0, 20.0], 0.03)
    # free motion through both breakpoints, no crossing
    v_end = 20.0 * math.exp(-10 * 0.01 - 30 * 0.01 - 20 * 0.01)
    assert res.final_state[1] == pytest.approx(v_end, rel=1e-12)


def test_beta_for_cycle_ratio_inverts_cycle_ratio():
    from workbook.partI import beta_for_cycle_ratio, cycle_ratio
    alpha = np.linspace(0.55, 0.95, 9)
    for rho in (0.1, 0.5, 1.0):
        b = beta_for_cycle_ratio(rho, alpha, 20.0)
        assert np.allclose(cycle_ratio(alpha, b, 20.0), rho, rtol=1e-12)
    with pytest.raises(ValueError, match="rho"):
        beta_for_cycle_ratio(-0.1, 0.7, 20.0)
