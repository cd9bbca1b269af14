"""The continuous minimum time of the LP: the bracket on T at fixed N, and the limit as T -> 0
against an independent estimate (the search on N at T = 0.1 ms)."""
from __future__ import annotations

import pytest

from workbook.core.errors import ParameterError
from workbook.partII import LPSpec, load_two_mass, min_time, solve_lp
from workbook.partII.lp.continuous import continuous_convergence, continuous_min_time, richardson

CASADI = 0.720344     # external reference (CasADi free-final-time NLP, from the project's briefing), not ours


@pytest.fixture(scope="module")
def params():
    return load_two_mass()


@pytest.fixture(scope="module")
def search(params):
    return min_time(params)


@pytest.fixture(scope="module")
def refined(params, search):
    return continuous_min_time(params, search=search)


def test_bracket_on_T_at_fixed_N(params, search, refined):
    r = refined
    assert r.status == "converged" and r.N == search.N and r.width <= 1e-5
    assert (search.N - 1) * search.T < r.t_min <= search.t_min          # inside the search's last sample
    spec = LPSpec(params)
    assert solve_lp(spec.at(r.T_star), r.N).feasible is True             # feasible at T*
    below = solve_lp(spec.at(r.T_star - 1e-5 / r.N), r.N)                # and not 1e-5 s (in t_f) below
    assert below.feasible is not True and below.miss > 0
    assert r.lp.feasible and r.lp.N == r.N


def test_given_N_and_errors(params, search):
    r = continuous_min_time(params, N=search.N, T=search.T, tol=1e-4)
    assert r.t_min <= search.t_min and r.width <= 1e-4
    with pytest.raises(ParameterError, match="not feasible"):
        continuous_min_time(params, N=search.N, T=0.99 * search.T)
    with pytest.raises(ParameterError, match="either search"):
        continuous_min_time(params, search=search, T=1e-3)
    with pytest.raises(ParameterError, match="tol"):
        continuous_min_time(params, search=search, tol=0.0)


def test_richardson_on_a_power_law():
    h = [4e-3, 2e-3, 1e-3]
    lim, p = richardson(h, [0.7 + 3.0 * x ** 2 for x in h])
    assert lim == pytest.approx(0.7, abs=1e-12) and p == pytest.approx(2.0, abs=1e-9)


@pytest.mark.slow
def test_convergence_limit_against_the_fine_search(params):
    st = continuous_convergence(params, Ts=(8e-3, 4e-3, 2e-3, 1e-3, 5e-4))
    t = [r.t_min for r in st.results]
    for r in st.results:                                   # every t*(N) is inside the search's last sample
        assert r.t_grid - r.T_search < r.t_min <= r.t_grid
    assert t[0] > t[1] > t[2] > t[3]                       # falls while above the LP's resolution
    assert 1.5 < st.order < 2.5                            # about second order
    fine = min_time(params, T=1e-4, coarse_T=1e-3)         # an independent estimate: N T at 0.1 ms
    assert fine.t_min - 1e-4 - 1e-6 < st.t_limit < fine.t_min  # within the fine search's last sample
    assert abs(st.t_limit - t[-1]) < 2e-6                  # the finest t*(N) agrees with the limit
    assert st.t_limit == pytest.approx(CASADI, abs=5e-6)


def test_refinement_needs_few_lps_and_meets_the_external_optimum(refined):
    """With the search's miss slope and a check below each feasible secant step: at most 5 LPs on T at
    1 ms (8 before), and the external free-final-time optimum (6 digits) within one tolerance of the
    bracket. Which side of the gray band of misses (1e-8 to 1e-7) an LP at the boundary falls on depends
    on the BLAS kernel, so the bracket itself moves by up to about 5e-6 s between machines."""
    assert len(refined.history) <= 5, [(h.t_f, h.step) for h in refined.history]
    assert refined.t_lo - refined.tol <= CASADI <= refined.t_min + refined.tol


def test_next_step_rules():
    """The rules of the next T: a check just below a feasible secant step, the slope line with one miss
    (0.2 + 0.4 / 1, aimed a quarter tolerance above its root), a nudge off the infeasible end right after a
    secant step, else bisection."""
    from workbook.partII.lp.continuous import _next_T
    tol = 1e-3
    assert _next_T({}, 0.0, 1.0, tol, 0, None, "secant-feasible") == (1.0 - 0.5 * tol, "check")
    assert _next_T({0.2: 0.4}, 0.2, 1.0, tol, 0, 1.0, "start") == (pytest.approx(0.6 + 0.25 * tol), "secant")
    assert _next_T({0.2: 0.4}, 0.2, 1.0, tol, 0, None, "start") == (0.6, "bisect")               # no slope: halve
    two = {0.1: 0.2, 0.5: 1e-12}                                   # the line reaches 0 at lo = 0.5
    assert _next_T(two, 0.5, 1.0, tol, 5, None, "secant") == (0.5 + 0.5 * tol, "nudge")           # even when stalled
    assert _next_T(two, 0.5, 1.0, tol, 5, None, "nudge") == (0.75, "bisect")                      # stalled nudges
