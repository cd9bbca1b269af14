"""The search's lean path (Clarabel on the sparse form without cvxpy) solves the LP that cvxpy builds."""
import subprocess
import sys

import numpy as np
import pytest

from workbook.partII import load_two_mass
from workbook.partII.lp import solvers as S
from workbook.partII.lp.conic import conic_form, solve_conic
from workbook.partII.lp.solvers import LPSpec, solve_lp


@pytest.fixture(scope="module")
def p():
    return load_two_mass()


def _through_cvxpy(spec, N):
    """The same LP through cvxpy's Clarabel interface (the lean path switched off)."""
    saved = S._lean_first
    S._lean_first = lambda spec, N, deadline: None
    try:
        return solve_lp(spec, N)
    finally:
        S._lean_first = saved


@pytest.mark.parametrize("kw, N", [({"T": 5e-3}, 144), ({"T": 5e-3}, 145), ({"T": 5e-3, "design": "robust"}, 155),
                                   ({"T": 5e-3, "braking": True}, 72), ({"T": 5e-3, "between": 3}, 145),
                                   ({"T": 5e-3, "block": 1}, 145), ({"T": 5e-3, "eps_velocity": 0.01}, 146),
                                   ({"T": 5e-3, "eps_velocity": lambda t: 1e-4 + 0.01 * t}, 146)])
def test_same_decision_miss_and_profile_as_cvxpy(p, kw, N):
    spec = LPSpec(p, **kw)
    lean, ref = solve_lp(spec, N), _through_cvxpy(spec, N)
    assert lean.attempts[0][0] == "CLARABEL" and lean.solver == ref.solver == "CLARABEL"
    assert lean.status == ref.status and lean.feasible == ref.feasible
    assert lean.miss == pytest.approx(ref.miss, rel=1e-5, abs=1e-9)
    if lean.feasible:                  # one central path: the same point of the optimal set
        assert np.abs(lean.u - ref.u).max() <= 1e-6 * p.Umax


def test_conic_form_has_cvxpys_size(p):
    """Variables and rows of each cone as cvxpy's own Clarabel data (the epigraph of |.| included)."""
    import cvxpy as cp
    from workbook.partII.lp.formulation import build_problem
    spec = LPSpec(p, T=5e-3, between=2)
    f = conic_form(spec, 150)
    data = build_problem(spec, 150)[0].get_problem_data(cp.CLARABEL)[0]
    assert f["A"].shape == data["A"].shape
    assert (f["n_zero"], f["n_nonneg"]) == (data["dims"].zero, data["dims"].nonneg)


def test_a_time_limit_is_reported(p, monkeypatch):
    import time
    from workbook.partII.lp import conic
    spec = LPSpec(p)
    assert solve_conic(spec, 721, time.perf_counter()) is None                     # used up by the build
    built = conic_form(spec, 721)
    monkeypatch.setattr(conic, "conic_form", lambda spec, N: built)                # no build time left to spend
    status, miss, v, _ = solve_conic(spec, 721, time.perf_counter() + 0.002)       # the solve takes ~50 ms
    assert status == "time_limit" and miss is None and v is None


def test_lifted_form_and_other_solvers_go_through_cvxpy(p):
    for spec in (LPSpec(p, T=5e-3, form="lifted"), LPSpec(p, T=5e-3, solvers=("HIGHS-ipm", "CLARABEL"))):
        assert S._lean_first(spec, 145, 10.0) is None


def test_a_default_search_does_not_import_cvxpy():
    code = ("import sys\nfrom workbook.partII import min_time\nr = min_time(T=0.005)\n"
            "print(r.N, 'cvxpy' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["145", "False"]
