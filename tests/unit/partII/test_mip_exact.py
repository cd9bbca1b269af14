"""Driessen & Sadegh example 1: the free-switching optimum (M4) against the closed form (M3) and an
independent simulation, and the uniform-grid MILP above it, not monotonically, as (M5) predicts."""
from __future__ import annotations

import math

import numpy as np
import pytest

from workbook.core.errors import ParameterError
from workbook.partII.lp.mip import (MIPProblem, analytic_min_time, free_switching_min_time, grid_distances,
                                    mip_min_time, simulate_coulomb, stop_grid_excess)

T_EXACT = (1 + 2 * math.sqrt(7)) / 3


def test_free_switching_optimum_is_the_closed_form():
    a = free_switching_min_time()
    assert a.polished and a.residual < 1e-12
    assert a.t_f == pytest.approx(T_EXACT, abs=1e-9)
    assert a.switch_times[0] == pytest.approx(1 / 3, abs=1e-9)                      # the stop
    assert a.switch_times[1] == pytest.approx(1 / 3 + math.sqrt(7) / 2, abs=1e-9)   # the switch
    t_an, t_stop, t_sw = analytic_min_time()
    assert (a.t_f, *a.switch_times) == pytest.approx((t_an, t_stop, t_sw), abs=1e-9)


def test_free_switching_with_superfluous_arcs_and_another_target():
    # two extra arcs (a forward push first, a last reverse arc): the NLP gives them zero length
    a = free_switching_min_time(arcs=((1, 1), (-1, 1), (-1, -1), (1, -1), (-1, -1)))
    assert a.t_f == pytest.approx(T_EXACT, abs=1e-9)
    assert a.durations[0] == 0.0 and a.durations[-1] == 0.0
    p = MIPProblem(qf=-2.0)
    assert free_switching_min_time(p).t_f == pytest.approx(analytic_min_time(p)[0], abs=1e-9)


def test_arc_durations_simulated_reach_the_target_at_rest():
    """The event-driven simulation (not (M4)'s formulas) of the arcs ends at (-1, 0)."""
    a = free_switching_min_time()
    q, v = 0.0, 1.0
    for tau, u in zip(a.durations, a.inputs):
        q, v = simulate_coulomb([u], tau, MIPProblem(q0=q, v0=v))[:, -1]
    assert abs(q + 1.0) < 1e-12 and abs(v) < 1e-12
    # 1 % shorter arcs miss the target: the durations are tight
    q, v = 0.0, 1.0
    for tau, u in zip(a.durations, a.inputs):
        q, v = simulate_coulomb([u], 0.99 * tau, MIPProblem(q0=q, v0=v))[:, -1]
    assert max(abs(q + 1.0), abs(v)) > 1e-3


def test_bad_arcs_refused():
    with pytest.raises(ParameterError, match="arcs"):
        free_switching_min_time(arcs=((-1, 1),))
    with pytest.raises(ParameterError, match="arcs"):
        free_switching_min_time(arcs=((-3, 1), (1, -1)))


def test_grid_distances():
    assert grid_distances([0.25, 0.3], 1.0, 10) == pytest.approx([0.5, 0.0], abs=1e-12)


# the briefing's measurements on a uniform grid (2 decimals in steps are enough to test the rule (M5))
@pytest.mark.slow
@pytest.mark.parametrize("N", [19, 20, 25, 40, 100, 120, 160])
def test_grid_milp_above_exact_and_set_by_the_stop(N):
    a = free_switching_min_time()
    s = mip_min_time(N, time_budget=120, time_limit=30)
    assert s.t_f >= a.t_f                                    # (M1)-(M2) is exact: never below (M4)
    excess = (s.t_f - a.t_f) / s.h                           # in steps (first order: h or t*/N alike)
    assert excess == pytest.approx(stop_grid_excess(N, a.t_f, a.switch_times[0]), abs=0.05)
    x = simulate_coulomb(s.u, s.h)
    assert np.abs(x[:, -1] - [-1.0, 0.0]).max() < 1e-6


@pytest.mark.slow
def test_grid_milp_is_not_monotone_in_N():
    """Notebook 15: a finer grid can be slower (N = 19 -> 20, 25 -> 40), as (M5) predicts."""
    t = {N: mip_min_time(N).t_f for N in (19, 20, 25, 40)}
    assert t[20] > t[19] + 0.05 and t[40] > t[25] + 0.02


def test_grid_convergence_is_not_monotone():
    """(M5) alone: the excess in time rises from N = 100 to 120 and 160 (briefing: 2.0999, 2.1062 at 160)."""
    a = free_switching_min_time()
    ex = {N: stop_grid_excess(N, a.t_f, a.switch_times[0]) * a.t_f / N for N in (100, 120, 160)}
    assert ex[100] < ex[120] and ex[100] < ex[160]
    assert a.t_f + ex[100] == pytest.approx(2.0999, abs=3e-4)
    assert a.t_f + ex[160] == pytest.approx(2.1062, abs=3e-4)


@pytest.mark.parametrize("seed", range(6))
def test_free_switching_does_not_depend_on_the_starts(seed):
    """SLSQP may stop with a remnant arc (e.g. 1.5 ms of forward push, t_f 2.1008 s); the polish closes it."""
    a = free_switching_min_time(arcs=((1, 1), (-1, 1), (-1, -1), (1, -1), (-1, -1)), n_starts=2, seed=seed)
    assert a.polished and a.t_f == pytest.approx(T_EXACT, abs=1e-12)
