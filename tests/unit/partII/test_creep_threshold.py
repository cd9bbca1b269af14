"""The creep margin on the exact plant (notebook 16): survivable friction error by bisection, the deficit bounds
(C3), the per-sample margin (C4) and the min-max miss over a box of errors."""
from __future__ import annotations

import numpy as np
import pytest

from workbook.partII import load_two_mass, min_time, predict_states
from workbook.partII.experiments.creep_margin import (
    SAFETY, check_fc_error, deficit_bound, eps_cap, exact_misses, miss_box, per_sample_eps,
    predicted_fc_threshold, survivable_fc_error, velocity_deficit)
from workbook.partII.lp.model import design_model


@pytest.fixture(scope="module")
def p():
    return load_two_mass()


@pytest.fixture(scope="module")
def ip_1e3(p):
    """Interior-point minimum-time profile without braking, eps = 1e-3 rad/s."""
    return min_time(p, eps_velocity=1e-3)


@pytest.fixture(scope="module")
def near_cap(p):
    """Interior-point minimum-time profile without braking, eps = 0.03 rad/s (just below the cap (C2))."""
    return min_time(p, eps_velocity=0.03)


# -- (C3) ------------------------------------------------------------------------------------------

def test_deficit_between_samples_is_the_closed_form_and_below_t_over_J1(p):
    J, w = p.J1 + p.J2, np.sqrt(p.k / p.J1 + p.k / p.J2)
    t = np.r_[np.linspace(0.0, 2.0 / w, 401), np.linspace(0.0, 0.8, 8001)[1:]]
    d = velocity_deficit(p, t=t)
    closed = t / J + p.J2 * np.sin(w * t) / (p.J1 * J * w)            # second method: the modal solution
    assert np.allclose(d, closed, rtol=0, atol=1e-10 * closed.max())
    samples = velocity_deficit(p, 800)                                # the ZOH recursion of eq. (5)
    assert np.allclose(velocity_deficit(p, t=p.T * np.arange(801)), samples, rtol=0, atol=1e-10 * samples.max())
    assert np.all(d <= deficit_bound(p, t, spring=False) + 1e-9 * d.max())     # d(t) <= t/J1 at every t
    assert np.all(d <= deficit_bound(p, t) + 1e-9 * d.max())                   # d(t) <= t/J + J2/(J1 J w) too
    assert d.min() < -0.02 * d.max()                                  # J2 > J1: d dips below zero
    with pytest.raises(Exception):
        velocity_deficit(p, t=[-1e-3])


def test_the_old_chain_fails_below_one_over_w(p):
    """``t/J + J2/(J1 J w) <= t/J1`` holds exactly from ``t = 1/w`` on; below, the first bound is above the second."""
    w = np.sqrt(p.k / p.J1 + p.k / p.J2)
    t = np.array([0.1, 0.5, 0.9]) / w
    assert np.all(deficit_bound(p, t) > deficit_bound(p, t, spring=False))             # the counterexample
    assert np.all(velocity_deficit(p, t=t) <= deficit_bound(p, t, spring=False))        # what holds
    late = np.array([1.0001, 2.0, 20.0]) / w
    assert np.all(deficit_bound(p, late) < deficit_bound(p, late, spring=False))
    assert deficit_bound(p, 1 / w) == pytest.approx(deficit_bound(p, 1 / w, spring=False), rel=1e-12)
    assert 1 / w == pytest.approx(0.0337, abs=2e-4)                                    # "about 34 ms"


# -- the pass criterion and the bisection ---------------------------------------------------------

def test_a_stuck_profile_never_passes(p):
    """Two half moves with a 100 ms stop between: it lands exactly, but mass 1 sticks inside the profile."""
    half = min_time(p, x_f=p.x_f / 2)
    u = np.r_[half.u, np.zeros(100), half.u]
    c = check_fc_error(p, u, half.T, 0.0)
    assert c.miss_rest < 1e-6 and c.miss_rest <= c.miss_bound + 1e-6                  # the miss alone would pass
    assert c.stuck and not c.passes
    assert c.t_stop == pytest.approx(half.t_min, abs=2 * half.T)
    assert survivable_fc_error(p, u, half.T).survivable == 0.0


def test_stuck_near_the_end_fails_though_the_miss_is_linear(p, near_cap):
    """eps = 0.03, +1 % fc: mass 1 stops ~1 ms early with the linear miss; the old criterion passed it."""
    c = check_fc_error(p, near_cap.u, near_cap.T, 0.01)
    assert c.miss_rest <= 2 * c.miss_linear                           # 'miss <= 2 x linear' alone: passes
    assert c.stuck and not c.passes and c.t_stop < near_cap.t_min - near_cap.T
    lax = check_fc_error(p, near_cap.u, near_cap.T, 0.01, t_land=3 * near_cap.T)
    assert lax.passes                                                 # a stop in the last 3 ms: the landing


@pytest.mark.slow
def test_bisection_threshold_against_a_fine_scan(p, ip_1e3):
    u, T = ip_1e3.u, ip_1e3.T
    th = survivable_fc_error(p, u, T, rtol=0.01)
    assert th.converged and th.first_failure is not None
    lo, hi = th.survivable, th.first_failure
    assert 0 < hi - lo <= 0.01 * hi and th.n_evals <= 8
    # a second method: the slip+ model's first stop, min omega1(t) / (fc d(t))
    assert predicted_fc_threshold(p, u, T, n_sub=256) == pytest.approx(0.5 * (lo + hi), rel=0.01)
    nominal = check_fc_error(p, u, T, 0.0)
    below = np.linspace(0.05 * lo, lo, 8)
    assert all(check_fc_error(p, u, T, e, nominal.miss_rest).passes for e in below)
    scan = np.linspace(0.98 * lo, 1.02 * hi, 9)                       # 0.5 % steps across the threshold
    ok = [check_fc_error(p, u, T, e, nominal.miss_rest).passes for e in scan]
    first = ok.index(False)
    assert all(ok[:first]) and not any(ok[first:])                   # monotone: one switch
    assert scan[first - 1] <= hi and scan[first] >= lo                # at the bisection's bracket
    fine = survivable_fc_error(p, u, T, rtol=1e-3)                    # refining does not move the verdict
    assert lo <= fine.survivable < fine.first_failure <= hi


@pytest.mark.slow
def test_rule_limit_versus_plant(p, near_cap):
    """'Without braking the cap limits it to about 0.5 %' is the rule's limit; the plant survives more."""
    res0 = min_time(p)
    limit = eps_cap(p) / (SAFETY * p.fc * velocity_deficit(p, res0.N)[1:res0.N].max())
    assert limit == pytest.approx(0.0048, abs=2e-4)
    strict = survivable_fc_error(p, near_cap.u, near_cap.T)
    lax = survivable_fc_error(p, near_cap.u, near_cap.T, t_land=3 * near_cap.T)
    assert strict.survivable > 1.4 * limit and lax.survivable > 2.5 * limit
    # near the lax threshold the stop moves from the end to the creep at ~0.57 s (a stall)
    stall = [c for c in lax.checks if c.stuck and c.t_stop < 0.6]
    assert stall and min(c.rel_fc for c in stall) == lax.first_failure
    grid = np.linspace(0.1, 1.0, 7) * lax.survivable                  # no hole below the lax threshold
    assert all(check_fc_error(p, near_cap.u, near_cap.T, e, t_land=3 * near_cap.T).passes for e in grid)


# -- the per-sample margin (C4) ------------------------------------------------------------------

def test_per_sample_floor_is_eps0_plus_dfc_abs_deficit(p):
    t = p.T * np.arange(1, 400)
    dfc = 0.03 * p.fc
    d = velocity_deficit(p, t=t)
    assert np.allclose(per_sample_eps(p, dfc)(t), p.eps_velocity + dfc * np.abs(d))
    assert np.allclose(per_sample_eps(p, dfc, uniform=True)(t), p.eps_velocity + dfc * np.abs(d).max())
    assert np.all(per_sample_eps(p, dfc)(t) <= per_sample_eps(p, dfc, uniform=True)(t))


@pytest.mark.slow
@pytest.mark.parametrize("braking, rel, design", [(True, 3e-2, "nominal"), (False, 6e-3, "nominal"),
                                                  (True, 3e-2, "robust")])
def test_per_sample_design_meets_its_floors_and_survives(p, braking, rel, design):
    r = min_time(p, eps_velocity=per_sample_eps(p, rel * p.fc), braking=braking, design=design)
    m = design_model(p)
    for s in (1, -1):          # by linearity: the slip+ model with fc + dfc and fc - dfc
        x = predict_states(m.Ad, m.Bd, r.u, p.fc * (1 + s * rel), m.x0)
        assert x[2, 1:r.N].min() >= p.eps_velocity * (1 - 1e-6) - 1e-9, s
    nominal = check_fc_error(p, r.u, r.T, 0.0)
    assert check_fc_error(p, r.u, r.T, rel, nominal.miss_rest).passes          # the exact plant at fc + dfc
    assert not check_fc_error(p, r.u, r.T, -rel, nominal.miss_rest).stuck      # and at fc - dfc
    uni = min_time(p, eps_velocity=per_sample_eps(p, rel * p.fc, uniform=True), braking=braking, design=design)
    assert r.t_min <= uni.t_min <= r.t_min + 1e-3 + 1e-12            # the uniform floor is above it everywhere


@pytest.mark.slow
def test_robust_per_sample_design_has_the_smaller_worst_miss_over_the_box(p):
    """Notebook 16, section 3: braking, dfc = 3 %, box fc +-3 % x k +-5 % (corners decide; the worst is one)."""
    fc_box, k_box = np.array([-3e-2, 3e-2]), np.array([-5e-2, 5e-2])
    worst = {}
    for design in ("nominal", "robust"):
        r = min_time(p, design=design, braking=True, eps_velocity=per_sample_eps(p, 0.03 * p.fc))
        worst[design] = miss_box(p, r.u, r.T, fc_box, k_box)[1]
    assert worst["robust"][2] < 0.6 * worst["nominal"][2]
    assert abs(worst["robust"][1]) == 5e-2 and abs(worst["robust"][0]) == 3e-2


@pytest.mark.slow
def test_miss_box_worst_corner(p):
    r = min_time(p, eps_velocity=per_sample_eps(p, 0.03 * p.fc), braking=True)
    fc_box, k_box = np.linspace(-3e-2, 3e-2, 3), np.linspace(-5e-2, 5e-2, 3)
    misses, (e_fc, e_k, miss) = miss_box(p, r.u, r.T, fc_box, k_box)
    assert misses.shape == (3, 3) and miss == misses.max()
    assert abs(e_k) == 5e-2 and abs(e_fc) == 3e-2                    # a corner of the box
    assert misses[1, 1] < 1e-6                                       # the nominal plant lands
    assert exact_misses(p, r.u, r.T, rel_fc=e_fc, rel_k=e_k)[1] == pytest.approx(miss, rel=1e-12)
