"""Positivity between the samples: sub-step matrices, the rows between samples, their size, vertex profiles, eps(t)."""
import numpy as np
import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.partII import design_model, discretize, lifted_lp, min_time, predict_states, simulate_stickslip, \
    solve_profile, verify_profile
from workbook.partII.lp.verify import between_row, dip_bound, model_min_velocity1
from workbook.partII.lp.formulation import (build_problem, positivity_instants, sparse_blocks, state_scales,
                                            substep_times, velocity_floors)
from workbook.partII.lp.lpsize import problem_size
from workbook.partII.lp.model import substep_matrices
from workbook.partII.lp.solvers import LPSpec


@pytest.mark.parametrize("design", ["nominal", "robust"])
def test_substeps_at_T_are_the_zoh(params, design):
    m = design_model(params, 1e-3, design)
    Phi, Gam = m.substeps([m.T])
    Ad, Bd = discretize(m.Ac, m.Bc, m.T)                                  # python-control's ZOH
    assert np.allclose(Phi[0], Ad, rtol=1e-12, atol=1e-13) and np.allclose(Gam[0], Bd, rtol=1e-10, atol=1e-16)
    assert np.allclose(Phi[0], m.Ad, rtol=1e-12, atol=1e-13) and np.allclose(Gam[0], m.Bd, rtol=1e-10, atol=1e-16)


def test_substeps_match_the_ode_at_fractions_of_T(params):
    from scipy.integrate import solve_ivp
    m = design_model(params, 1e-3)
    A, B = m.Ac, m.Bc
    x0, w = np.array([0.1, 0.12, 2.0, 1.5]), 1.7e-3                      # any state, input held at w (N m)
    taus = np.array([0.1, 0.25, 0.5, 0.8, 1.0]) * m.T
    Phi, Gam = substep_matrices(A, B, taus)
    sol = solve_ivp(lambda t, x: A @ x + B * w, (0, m.T), x0, t_eval=taus, rtol=1e-12, atol=1e-14, method="DOP853")
    pred = (Phi @ x0 + Gam * w).T
    assert np.allclose(pred, sol.y, rtol=1e-9, atol=1e-12)
    # the semigroup property: x(tau1 + tau2) from x(tau1)
    P1, G1 = substep_matrices(A, B, [0.3 * m.T])
    P2, G2 = substep_matrices(A, B, [0.7 * m.T])
    assert np.allclose(P2[0] @ P1[0], m.Ad, rtol=1e-12, atol=1e-13)
    assert np.allclose(P2[0] @ G1[0] + G2[0], m.Bd, rtol=1e-10, atol=1e-16)


def test_substep_matrices_check_their_arguments():
    with pytest.raises(ParameterError, match="taus must be >= 0"):
        substep_matrices(np.zeros((2, 2)), np.ones(2), [-1e-3])
    with pytest.raises(ParameterError, match="B must have 2 entries"):
        substep_matrices(np.zeros((2, 2)), np.ones(3), [1e-3])


def test_substep_times_and_instants():
    assert np.allclose(substep_times(1e-3, 3), [2.5e-4, 5e-4, 7.5e-4])
    ts, tb = positivity_instants(1e-3, 3, 1)
    assert np.allclose(ts, [1e-3, 2e-3]) and np.allclose(tb, [5e-4, 1.5e-3, 2.5e-3])


def _rows_at(model, N, u, between, block):
    """omega1 of the sparse rows (eps = 0) at the sample instants and between them, for the input u."""
    p = model.params
    x = predict_states(model.Ad, model.Bd, u, p.fc, model.x0)
    S = state_scales(model, N)
    M = min(block, N)
    D, d, V, w, nb = sparse_blocks(model, N, block, S, 0.0, between)
    z = np.concatenate([np.concatenate([x[:, min(j * M, N)] / S for j in range(nb + 1)]), u / p.Umax])
    assert np.abs(D @ z - d).max() < 1e-12
    r = (V @ z - w) * S[model.i_vel]
    return r[:N - 1], r[N - 1:]


def test_rows_between_samples_are_omega1_of_the_exact_plant(params):
    """An input that keeps mass 1 slipping forwards (the exact plant is then slip+): compare at the instants."""
    m = design_model(params, 1e-3)
    N, b = 30, 3
    u = np.random.default_rng(1).uniform(0.6 * params.Umax, params.Umax, N)
    sim = simulate_stickslip(params.plant(), u, m.T)
    ts, tb = positivity_instants(m.T, N, b)
    assert sim.min_velocity1(1e-4, N * m.T)[0] > 0                       # slip+ throughout
    w_exact_s, w_exact_b = sim.evaluate(ts)[2], sim.evaluate(tb)[2]
    for block in (1, 7, 10, 30):
        ws, wb = _rows_at(m, N, u, b, block)
        assert np.allclose(ws, w_exact_s, rtol=1e-9, atol=1e-12)
        assert np.allclose(wb, w_exact_b, rtol=1e-9, atol=1e-12)
    L = lifted_lp(m, N, eps_velocity=0.0, between=b)
    assert L.V.shape == (N, N) and L.Vb.shape == (N * b, N)              # eq. (7) unchanged, rows added
    assert np.allclose(L.hb - L.Vb @ u, w_exact_b, rtol=1e-9, atol=1e-12)


def test_lifted_and_sparse_lp_agree_with_rows_between(small):
    for braking in (False, True):
        for N in (58, 64):
            a = solve_profile(small, N, form="lifted", between=3, braking=braking, solvers=("CLARABEL",))
            b = solve_profile(small, N, form="sparse", between=3, braking=braking, solvers=("CLARABEL",))
            assert a.feasible == b.feasible and a.decided
            assert b.miss == pytest.approx(a.miss, abs=1e-7)


@pytest.mark.parametrize("form, design, N, block, between", [("sparse", "nominal", 57, 10, 3),
                                                             ("sparse", "robust", 40, 1, 2),
                                                             ("sparse", "nominal", 45, 45, 1),
                                                             ("lifted", "nominal", 50, 1, 3)])
def test_size_counts_the_rows_between(small, form, design, N, block, between):
    import cvxpy as cp
    spec = LPSpec(small, design=design, form=form, block=block, between=between)
    prob, _, _ = build_problem(spec, N)
    A = prob.get_problem_data(cp.CLARABEL)[0]["A"]
    est = spec.size(N)
    assert est == problem_size(len(spec.model.Bd), N, form, block, between)
    assert est.variables == sum(v.size for v in prob.variables())
    assert A.nnz <= est.nonzeros <= 1.25 * A.nnz
    assert abs(est.constraints - A.shape[0]) <= 0.05 * A.shape[0]
    base = problem_size(len(spec.model.Bd), N, form, block, 0)
    assert est.constraints - base.constraints == between * N


def test_between_is_validated_and_scipy_is_a_solver(small):
    with pytest.raises(ParameterError, match="between"):
        LPSpec(small, between=-1)
    r = solve_profile(small, 64, between=3, solvers=("SCIPY",))
    assert r.feasible is True and r.solver == "SCIPY"


@pytest.mark.parametrize("braking", [False, True])
def test_vertex_profile_sticks_without_and_lands_with_rows_between(small, braking):
    """HiGHS dual simplex: a vertex that sits on eps; the rows between samples keep omega1 >= eps - dip there."""
    eps = small.eps_velocity
    without = between_row(small, "HIGHS", braking, 0)
    assert without.min_omega1_model < 0 and without.miss > 1e-4            # reverses between samples, misses
    with_ = between_row(small, "HIGHS", braking, 3)
    assert with_.N == without.N                                            # no cost in t_min here
    assert with_.min_omega1_exact >= eps - with_.dip - 1e-9 and with_.min_omega1_exact > 0
    assert with_.min_omega1_exact == pytest.approx(with_.min_omega1_model, rel=1e-6, abs=1e-9)
    assert with_.miss < 1e-6 and with_.landed and with_.stuck_time < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("braking, N", [(False, 721), (True, 354)])
def test_vertex_profiles_of_the_paper_problem_land_with_rows_between(params, braking, N):
    """Notebooks 10 and 16: HiGHS dual simplex and scipy's linprog stick between samples and miss; with 3 points
    inside each sample they land, at the same N (no cost in t_min), with about twice the LP rows."""
    for solver in ("HIGHS", "SCIPY"):
        old = between_row(params, solver, braking, 0)
        assert old.N == N and not old.landed and old.min_omega1_exact < 0 and old.stuck_time > 0
        assert old.min_omega1_model < 0                                   # predicted by the LP's own model
        row = between_row(params, solver, braking, 3)
        assert row.N == N and row.landed and row.stuck_time < 1e-9
        assert row.dip < params.eps_velocity and row.min_omega1_exact >= params.eps_velocity - row.dip - 1e-9
        assert row.rows - old.rows == 3 * N and 1.5 < row.nonzeros / old.nonzeros < 3.5


@pytest.mark.slow
def test_interior_point_profiles_land_with_and_without_rows_between(params):
    for solver in ("CLARABEL", "HIGHS-ipm"):
        for braking in (False, True):
            old, new = between_row(params, solver, braking, 0), between_row(params, solver, braking, 3)
            assert old.landed and new.landed and old.N == new.N and old.min_omega1_exact > 0


def test_model_minimum_between_samples_matches_the_exact_plant(params):
    """model_min_velocity1 (the design model's sub-steps) against the exact simulation on the same grid."""
    m = design_model(params, 1e-3)
    N, n_sub = 25, 8
    u = np.random.default_rng(2).uniform(0.5 * params.Umax, params.Umax, N)
    sim = simulate_stickslip(params.plant(), u, m.T)
    t = (np.arange(1, N - 1)[:, None] + np.arange(1, n_sub)[None, :] / n_sub).reshape(-1) * m.T
    w = sim.evaluate(t)[2]
    ours = model_min_velocity1(m, u, n_sub=n_sub)
    assert ours[0] == pytest.approx(w.min(), rel=1e-9) and ours[1] == pytest.approx(t[np.argmin(w)], rel=1e-12)


def test_dip_bound_bounds_the_dip(params):
    m = design_model(params, 1e-3)
    u = np.random.default_rng(3).uniform(0.0, params.Umax, 40)
    x = predict_states(m.Ad, m.Bd, u, params.fc, m.x0)
    Phi, Gam = m.substeps(substep_times(m.T, 63))
    for k in range(1, 39):                      # omega1 on a fine grid vs the chord of the sample ends
        w = np.r_[x[2, k], Phi[:, 2] @ x[:, k] + Gam[:, 2] * (u[k] - params.fc), x[2, k + 1]]
        chord = np.linspace(x[2, k], x[2, k + 1], len(w))
        assert (chord - w).max() <= dip_bound(params, x, m.T) + 1e-12


def test_a_number_eps_ramps_in_the_first_and_last_sample_and_keeps_the_cap(params):
    es, eb = velocity_floors(0.02, 1e-3, 5, 3)
    assert np.all(es == 0.02)
    assert np.allclose(eb.reshape(5, 3), [[0.005, 0.01, 0.015]] + [[0.02] * 3] * 3 + [[0.015, 0.01, 0.005]])
    # eps = 0.02 rad/s is below the cap T fc / J1 = 0.032 rad/s (the last sample stops mass 1 on friction alone)
    assert solve_profile(params, 722, eps_velocity=0.02, solvers=("CLARABEL",)).feasible is True
    # with the rows between samples too, thanks to the ramp; a flat floor inside the first sample is not reachable
    assert solve_profile(params, 722, eps_velocity=0.02, between=3, solvers=("CLARABEL",)).feasible is True
    flat = solve_profile(params, 722, eps_velocity=lambda t: np.full(t.shape, 0.02), between=3, solvers=("CLARABEL",))
    assert flat.feasible is False


# -- eps_velocity as a callable ---------------------------------------------------------------

def _floor(t):
    return 1e-4 + 0.05 * ((t > 0.05) & (t < 0.15))     # a per-instant floor that binds (rad/s)


def test_callable_eps_is_called_once_with_all_instants(small):
    calls = []

    def eps(t):
        calls.append(t.copy())
        return _floor(t)
    r = solve_profile(small, 70, eps_velocity=eps, between=2, solvers=("CLARABEL",))
    assert r.feasible is True and len(calls) == 1
    ts, tb = positivity_instants(small.T, 70, 2)
    assert np.array_equal(calls[0], np.sort(np.r_[ts, tb])) and np.all(np.diff(calls[0]) > 0)
    es, eb = velocity_floors(eps, small.T, 70, 2)
    assert np.array_equal(es, _floor(ts)) and np.array_equal(eb, _floor(tb))


@pytest.mark.parametrize("braking, solver", [(False, "HIGHS"), (True, "HIGHS"), (True, "CLARABEL")])
def test_callable_eps_is_honoured_at_every_instant(small, braking, solver):
    r = min_time(small, eps_velocity=_floor, between=3, braking=braking, solvers=(solver,))
    m, N = r.lp.model, r.N
    ts, tb = positivity_instants(m.T, N, 3)
    tol = 1e-2 * small.eps_velocity                                     # the LP solvers' feasibility tolerance
    assert np.all(r.x[2, 1:N] >= _floor(ts) - tol)                      # at the samples, eq. (7)
    Phi, Gam = m.substeps(substep_times(m.T, 3))
    wb = (Phi[:, 2] @ r.x[:, :N] + Gam[:, 2][:, None] * (r.u - small.fc)[None, :]).T.reshape(-1)
    assert np.all(wb >= _floor(tb) - tol)                               # between the samples
    v = verify_profile(small, r.u, r.T, t_after=0.0)                    # and on the exact plant
    assert np.allclose(v.sim.evaluate(tb)[2], wb, rtol=1e-6, atol=1e-9)
    assert r.N > min_time(small, between=3, braking=braking, solvers=(solver,)).N   # the floor costs time


@pytest.mark.parametrize("eps, err, match", [
    (lambda t: -t, ParameterError, r"eps_velocity\(t\) must return values >= 0 rad/s, got -"),
    (lambda t: t[:-1], ParameterError, r"eps_velocity\(t\) must return one lower bound per instant, shape"),
    (lambda t: t * np.nan, ParameterError, r"eps_velocity\(t\) must return finite values"),
    (lambda t: ["a"] * len(t), ParameterError, r"eps_velocity\(t\) must return an array of floats"),
    ("1e-4", ParameterTypeError, r"eps_velocity must be a number >= 0 \(rad/s\) or a callable"),
    (-1e-4, ParameterError, r"eps_velocity must be >= 0"),
])
def test_callable_eps_is_validated(small, eps, err, match):
    with pytest.raises(err, match=match):
        solve_profile(small, 64, eps_velocity=eps, between=1)
