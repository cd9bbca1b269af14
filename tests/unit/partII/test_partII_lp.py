"""Part II: discretisation, lifted and sparse LP, bisection, robust design, CSV, CLI."""
import numpy as np
import pytest

from workbook.partII import (FAST_SOLVERS, decimate, design_model, discretize, lifted_lp, min_time,
                         predict_states, read_profile_csv, solve_profile, verify_profile,
                         write_profile_csv)
from workbook.partII import augmented_model, fc_sensitivity, final_state_k_derivative
from workbook.core.errors import ParameterError, SolverError


@pytest.mark.parametrize("design", ["nominal", "robust"])
@pytest.mark.parametrize("T", [1e-5, 1e-3, 5e-3])
def test_discretisation_matches_python_control(params, design, T):
    """The expm of the augmented matrix is python-control's ZOH (an independent implementation), to rounding."""
    import control as ct
    from workbook.partII.lp.model import continuous_model
    A, B = (np.asarray(m, dtype=float) for m in continuous_model(params, design)[:2])
    n = A.shape[0]
    Ad, Bd = discretize(A, B, T)
    sysd = ct.c2d(ct.ss(A, B.reshape(n, 1), np.eye(n), np.zeros((n, 1))), T, method="zoh")
    assert np.allclose(Ad, sysd.A, rtol=1e-12, atol=1e-14)
    assert np.allclose(Bd, sysd.B.ravel(), rtol=1e-10, atol=1e-14)


def test_search_does_not_import_plotting_or_python_control():
    """The cold path of `python -m workbook lp`: a search imports neither python-control nor matplotlib.

    (scipy.stats still comes in, through cvxpy's own imports.)
    """
    import subprocess
    import sys
    code = ("import sys\nfrom workbook.partII import min_time\nmin_time(T=0.005)\n"
            "print(sorted(m for m in ('control', 'matplotlib', 'scipy.signal') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_lifted_matches_recursion(params):
    m = design_model(params)
    N = 12
    L = lifted_lp(m, N, eps_velocity=0.0)
    u = np.linspace(params.fs, params.Umax, N)
    x = predict_states(m.Ad, m.Bd, u, params.fc, m.x0)
    # eq. (6): G u = x(N+1) - A^N x1 + sum A^{N-k} B fc  with x_f := x(N+1)
    r_at = L.r - m.x_target + x[:, -1]
    assert np.allclose(L.G @ u, r_at, atol=1e-12)
    # eq. (7): -omega1(k) <= -eps rows, here eps = 0: V u - h = -omega1(k) for k = 2..N
    assert np.allclose((L.V @ u - L.h)[1:], -x[2, 1:N], atol=1e-12)
    assert (L.V @ u - L.h)[0] == pytest.approx(-(u[0] - params.fs))


def test_lifted_and_sparse_agree(small):
    for N in (30, 60):
        a = solve_profile(small, N, form="lifted", solvers=FAST_SOLVERS)
        for block in (1, 7, 10, 100):
            b = solve_profile(small, N, form="sparse", solvers=FAST_SOLVERS, block=block)
            assert a.feasible == b.feasible and a.decided
            assert b.miss == pytest.approx(a.miss, abs=1e-7)
            if a.feasible:
                assert np.allclose(a.x[:, -1], b.x[:, -1], atol=1e-6)
                assert np.allclose(b.x[:, -1], design_model(small).x_target, atol=1e-6)


def test_sparse_blocks_hold_the_true_states(params):
    """Plugging the states of any input into the block matrices satisfies them exactly."""
    from workbook.partII.lp.formulation import sparse_blocks as _sparse_blocks, state_scales as _scales
    m = design_model(params, 1e-3)
    N = 53
    u = np.random.default_rng(0).uniform(0, params.Umax, N)
    x = predict_states(m.Ad, m.Bd, u, params.fc, m.x0)
    S = _scales(m, N)
    for M in (1, 5, 10, 53, 100):
        D, d, V, w, nb = _sparse_blocks(m, N, M, S, 0.0)
        z = np.concatenate([np.concatenate([x[:, min(j * M, N)] / S for j in range(nb + 1)]), u / params.Umax])
        assert np.abs(D @ z - d).max() < 1e-12                                  # eq. (5)
        assert np.abs((V @ z - w) - x[2, 1:N] / S[2]).max() < 1e-12            # omega1 rows of eq. (7)


@pytest.fixture(scope="module")
def nominal(small):
    return min_time(small, solvers=FAST_SOLVERS)


def test_bisection_boundary(small, nominal):
    assert nominal.t_min >= nominal.lower_bound
    a = solve_profile(small, nominal.N, solvers=("HIGHS",))
    b = solve_profile(small, nominal.N - 1, solvers=("HIGHS",))
    assert a.feasible is True and b.feasible is False
    assert a.miss <= 1e-8 and b.miss > 1e-7
    assert nominal.n_solves == len(nominal.history)


def _linprog_feasible(model, N):
    """Independent decision: the paper's equality form (4)-(8), unscaled and
    unrelaxed, by scipy's HiGHS simplex (no cvxpy, no final-state miss)."""
    from scipy.optimize import linprog
    L = lifted_lp(model, N)
    S = np.abs(model.x_target).max()
    res = linprog(np.zeros(N), A_ub=L.V / model.params.Umax, b_ub=L.h / model.params.Umax,
                  A_eq=L.G / S, b_eq=L.r / S, bounds=[(0, L.Umax)] * N, method="highs-ds")
    assert res.status in (0, 2), res.message          # decided: feasible or infeasible
    return res.status == 0


def test_boundary_agrees_with_plain_feasibility_lp(small, nominal):
    m = design_model(small)
    assert _linprog_feasible(m, nominal.N) is True
    assert _linprog_feasible(m, nominal.N - 1) is False


def test_search_agrees_with_bisection(small, nominal):
    """The miss-guided search ends where a plain bisection on feasibility ends."""
    lo, hi = int(nominal.lower_bound / small.T), 4 * nominal.N
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if solve_profile(small, mid, solvers=FAST_SOLVERS).feasible else (mid, hi)
    assert hi == nominal.N
    misses = [r.miss for r in sorted(nominal.history, key=lambda r: r.N) if r.status == "infeasible"]
    assert all(m > 0 for m in misses) and misses == sorted(misses, reverse=True)   # falls towards N


def test_history_records(small, nominal):
    """One LPRecord per LP: consistent fields, the bracket closed to one sample."""
    steps = {"start", "secant", "grow", "gallop", "bisect", "check"}
    for r in nominal.history:
        assert r.t_f == pytest.approx(r.N * small.T) and r.step in steps
        assert r.feasible is (r.status == "optimal") and (r.miss == 0.0) is bool(r.feasible) or r.miss < 1e-8
    assert nominal.history[0].step == "start" and nominal.stopped_by is None
    feasible = [r.N for r in nominal.history if r.feasible]
    assert min(feasible) == nominal.N and nominal.N - 1 in [r.N for r in nominal.history if r.feasible is False]
    with pytest.raises(AttributeError):
        nominal.history[0].N = 1                                                  # frozen


def test_coarse_start_gives_the_same_boundary(small):
    fine = min_time(small, T=small.T / 5, solvers=FAST_SOLVERS)
    via = min_time(small, T=small.T / 5, solvers=FAST_SOLVERS, coarse_T=small.T)
    assert via.N == fine.N and not via.undecided


def test_profile_respects_constraints(small, nominal):
    u = nominal.u
    assert np.all(u >= -1e-12) and np.all(u <= small.Umax * (1 + 1e-9))     # eq. (8)
    assert u[0] >= small.fs * (1 - 1e-6)                                      # eq. (7), row 1
    assert np.all(nominal.x[2, 1:-1] >= small.eps_velocity * (1 - 1e-3) - 1e-9)


def test_exact_simulation_reaches_target(small, nominal):
    v = verify_profile(small, nominal.u, nominal.T, t_after=0.2)
    assert np.abs(v.final_error).max() < 1e-3 * small.x_f + 1e-6


def test_robust_sensitivity_zero(small):
    r = min_time(small, design="robust", solvers=FAST_SOLVERS)
    nom = min_time(small, solvers=FAST_SOLVERS)
    assert r.t_min >= nom.t_min
    assert abs(r.x[4, -1]) < 1e-6 * np.abs(r.x[4]).max() + 1e-9
    pl = small.plant()
    # independent check: finite difference of the final state w.r.t. k
    d_rob = final_state_k_derivative(pl, r.u, r.T)
    d_nom = final_state_k_derivative(pl, nom.u, nom.T)
    assert np.abs(d_rob[:2]).max() < 1e-3 * np.abs(d_nom[:2]).max()


def test_sensitivity_states_match_finite_difference(params):
    pl = params.plant()
    aug = augmented_model(pl)
    Ad, Bd = discretize(aug.A, aug.B, 1e-3)
    u = np.r_[np.full(30, params.Umax), np.full(100, params.fc * 1.5)]
    x = predict_states(Ad, Bd, u, params.fc, np.zeros(6))
    fd = final_state_k_derivative(pl, u, 1e-3)
    assert x[4, -1] == pytest.approx(fd[1], rel=1e-5)
    assert -params.J2 / params.J1 * x[4, -1] == pytest.approx(fd[0], rel=1e-5)   # eq. (14)


def test_fc_sensitivity_independent_of_input(params):
    pl = params.plant()
    Ad, Bd = discretize(pl.A, pl.B, 1e-3)
    s = fc_sensitivity(Ad, Bd, 200)
    for u in (np.full(200, params.Umax), np.linspace(0, params.Umax, 200)):
        h = 1e-7
        fd = (predict_states(Ad, Bd, u, params.fc + h, np.zeros(4))[:, -1]
              - predict_states(Ad, Bd, u, params.fc - h, np.zeros(4))[:, -1]) / (2 * h)
        assert np.allclose(fd, s, rtol=1e-5)
    assert np.abs(s[:2]).min() > 0


def test_csv_round_trip(tmp_path, nominal):
    f = tmp_path / "p.csv"
    ud = decimate(nominal.u, 5)
    write_profile_csv(f, ud, 5 * nominal.T)
    assert f.read_text().splitlines()[0] == "t_s,u_Nm"
    t, u, T = read_profile_csv(f)
    assert np.array_equal(u, ud) and T == pytest.approx(5 * nominal.T)
    assert np.allclose(t, 5 * nominal.T * np.arange(len(ud)))


def test_bad_inputs(params, small):
    with pytest.raises(ValueError, match="T"):
        min_time(params, T=-1e-3)
    with pytest.raises(ValueError, match="Umax"):
        params.replace(Umax=params.fc)
    with pytest.raises(ValueError, match="fs"):
        params.replace(fs=params.fc / 2)
    with pytest.raises(ValueError, match="not reachable"):
        min_time(small, solvers=FAST_SOLVERS, N_max=12)
    with pytest.raises(ValueError, match="x_f"):
        min_time(small, x_f=-1.0)


def test_tiny_time_limit_reports_status(params):
    r = solve_profile(params, 3000, T=2.5e-4, solvers=("HIGHS",), time_limit=1e-4)
    assert r.status in ("time_limit", "unknown", "error") and r.feasible is None
    assert r.wall_time < 30


def test_cli_round_trip(tmp_path):
    from workbook.teaching.cli import main
    out = tmp_path / "prof.csv"
    from importlib.resources import files
    import json
    d = json.loads(files("workbook").joinpath("data", "two_mass.json").read_text())
    d["x_f"]["value"] = 0.05
    pf = tmp_path / "p.json"
    pf.write_text(json.dumps(d))
    assert main(["lp", "--design", "nominal", "--params", str(pf), "--T", "0.005", "--fast",
                 "--decimate", "2", "--out", str(out)]) == 0
    t, u, T = read_profile_csv(out)
    assert T == pytest.approx(0.01)
    assert main(["lp", "--params", str(tmp_path / "missing.json"), "--out", str(out)]) == 1
    with pytest.raises(SystemExit) as e:
        main(["lp", "--T", "-1", "--out", str(out)])
    assert e.value.code == 2
    d["k"]["value"] = -1
    pf.write_text(json.dumps(d))
    assert main(["lp", "--params", str(pf), "--out", str(out)]) == 1


def test_cli_rejects_coarse_T_not_above_T(tmp_path, capsys):
    from workbook.teaching.cli import main
    assert main(["lp", "--T", "0.001", "--coarse-T", "0.0005", "--out", str(tmp_path / "p.csv")]) == 1
    assert "--coarse-T" in capsys.readouterr().err


# -- validated once: the LP's arguments are checked at the edge, by its LPSpec ---------------

class _Checks:
    """Calls of the validate functions (check_positive, check_int, check_range), counted by the name checked."""

    def __init__(self, monkeypatch):
        import collections
        import sys
        import workbook.core.validate as V
        self.counts, self.paused = collections.Counter(), 0
        for fname in ("check_positive", "check_int", "check_range"):
            real = getattr(V, fname)

            def counting(value, name, *args, _real=real, **kw):
                if not self.paused:
                    self.counts[name] += 1
                return _real(value, name, *args, **kw)
            for mod in list(sys.modules.values()):     # each module holds its own reference (from ... import)
                if getattr(mod, "__name__", "").startswith("workbook") and getattr(mod, fname, None) is real:
                    monkeypatch.setattr(mod, fname, counting)

    def outside(self, func):
        """``func`` with its own checks not counted (another edge: the parameter file, the CSV)."""
        def run(*args, **kw):
            self.paused += 1
            try:
                return func(*args, **kw)
            finally:
                self.paused -= 1
        return run


def test_lp_run_checks_T_and_fc_at_most_once(tmp_path, monkeypatch):
    """One `lp --design robust --T 0.001` run: T and fc are checked at most once by the LP.

    Before the LPSpec the LP part checked T 3 times (min_time, design_model, discretize) and fc
    twice (the plant, the rigid-body bound). Loading the parameter file and writing the CSV are
    edges of their own (the file's fields; the CSV's held time M T) and are not counted here.
    """
    import workbook.partII as p2
    from workbook.teaching.cli import main
    checks = _Checks(monkeypatch)
    monkeypatch.setattr(p2, "load_two_mass", checks.outside(p2.load_two_mass))
    monkeypatch.setattr(p2, "write_profile_csv", checks.outside(p2.write_profile_csv))
    assert main(["lp", "--design", "robust", "--T", "0.001", "--out", str(tmp_path / "x.csv")]) == 0
    assert checks.counts["T"] == 1 and checks.counts["fc"] <= 1, checks.counts


@pytest.mark.parametrize("call", [
    lambda p: min_time(p, design="robust", T=2.5e-3, solvers=FAST_SOLVERS),
    lambda p: min_time(p, T=1e-3, coarse_T=5e-3, solvers=FAST_SOLVERS, braking=True),
    lambda p: solve_profile(p, 40, T=2.5e-3, form="lifted", solvers=FAST_SOLVERS),
])
def test_public_lp_entry_points_check_T_and_fc_at_most_once(small, monkeypatch, call):
    checks = _Checks(monkeypatch)
    call(small)
    assert checks.counts["T"] == 1 and checks.counts["fc"] <= 1, checks.counts
    assert checks.counts["coarse_T"] <= 1 and checks.counts["N"] <= 1 and checks.counts["eps_velocity"] == 0


def test_solve_lp_checks_nothing(small, monkeypatch):
    """The inner solve takes a spec (checked when made) and re-checks none of its fields."""
    from workbook.partII.lp.solvers import LPSpec, solve_lp
    spec = LPSpec(small, design="robust", solvers=FAST_SOLVERS, eps_velocity=small.eps_velocity)
    checks = _Checks(monkeypatch)
    r = solve_lp(spec, 40)
    assert r.decided and not checks.counts, checks.counts


# -- budgets: nothing hangs ---------------------------------------------------------------

def test_tiny_budget_stops_with_the_named_limit(small):
    with pytest.raises(SolverError, match=r"time budget of 1e-09 s exhausted after 0 LPs, bracket \[\d+, -\]"):
        min_time(small, solvers=FAST_SOLVERS, time_budget=1e-9)


def test_budget_after_a_feasible_N_returns_an_upper_bound(small, nominal, monkeypatch):
    """The budget runs out (a clock that jumps after the first feasible LP): best profile, limit named."""
    import types
    import time as _time
    from workbook.partII.lp import search
    jump = [0.0]
    monkeypatch.setattr(search, "time", types.SimpleNamespace(perf_counter=lambda: _time.perf_counter() + jump[0]))

    def progress(line):
        if "optimal" in line:
            jump[0] = 1e6
    r = min_time(small, solvers=FAST_SOLVERS, time_budget=100.0, progress=progress)
    first = next(i for i, h in enumerate(r.history) if h.feasible)
    assert len(r.history) == first + 1 and r.N >= nominal.N
    assert r.stopped_by.startswith(f"time budget of 100 s exhausted after {first + 1} LPs, bracket [")
    assert r.stopped_by.endswith(f", {r.N}]")


def test_huge_lp_refused_by_the_size_estimate_before_building(params, monkeypatch):
    from workbook.partII.lp import solvers

    def no_build(*a, **k):
        raise AssertionError("the LP was built")
    monkeypatch.setattr(solvers, "build_problem", no_build)
    with pytest.raises(ParameterError, match="max_nonzeros = 2,000,000") as e:
        solve_profile(params, 1_000_000, T=1e-6)
    assert "nonzeros" in str(e.value) and "MiB" in str(e.value) and "N = 1000000" in str(e.value)
    with pytest.raises(ParameterError, match="max_nonzeros"):
        min_time(params, T=1e-6)


def test_size_estimate_matches_the_built_lp(small):
    import cvxpy as cp
    from workbook.partII.lp.formulation import build_problem
    from workbook.partII.lp.lpsize import problem_size
    from workbook.partII.lp.solvers import LPSpec
    for design, form, N, block in (("nominal", "sparse", 57, 10), ("robust", "sparse", 40, 1),
                                   ("nominal", "lifted", 50, 1)):
        spec = LPSpec(small, design=design, form=form, block=block)
        prob, _, _ = build_problem(spec, N)
        A = prob.get_problem_data(cp.CLARABEL)[0]["A"]
        est = spec.size(N)
        assert est == problem_size(len(spec.model.Bd), N, form, block)
        assert est.variables == sum(v.size for v in prob.variables())
        assert A.nnz <= est.nonzeros <= 1.25 * A.nnz                    # dense blocks counted in full
        assert abs(est.constraints - A.shape[0]) <= 0.05 * A.shape[0]


def test_lp_time_limit_covers_build_and_attempts(small):
    r = solve_profile(small, 40, time_limit=1e-9)          # used up by the build: no solver started
    assert r.status == "time_limit" and r.feasible is None and r.attempts == []


def test_time_limit_too_small_is_undecided_not_unreachable(small):
    with pytest.raises(SolverError, match="undecided because of limits") as e:
        min_time(small, solvers=FAST_SOLVERS, time_limit=1e-9)
    assert "not reachable" not in str(e.value) and "raise the time limit" in str(e.value)


def test_cli_tiny_T_ends_with_one_line_error(tmp_path, capsys):
    from workbook.teaching.cli import main
    out = tmp_path / "p.csv"
    assert main(["lp", "--T", "1e-6", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: LP too large") and "max_nonzeros" in err
    assert not out.exists()


def test_cli_time_budget(tmp_path, capsys):
    from workbook.teaching.cli import main
    assert main(["lp", "--time-budget", "1e-9", "--out", str(tmp_path / "p.csv")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "time budget of 1e-09 s exhausted" in err


def test_cli_checks_out_is_writable_before_solving(tmp_path, capsys, monkeypatch):
    import pathlib
    import workbook.partII
    from workbook.teaching.cli import main

    def refuse(self, data):
        raise PermissionError(13, "Permission denied", str(self))

    def no_solve(*a, **k):
        raise AssertionError("solved before checking --out")
    monkeypatch.setattr(pathlib.Path, "write_bytes", refuse)
    monkeypatch.setattr(workbook.partII, "min_time", no_solve)
    assert main(["lp", "--out", str(tmp_path / "p.csv")]) == 1
    assert "not writable: Permission denied" in capsys.readouterr().err


@pytest.mark.parametrize("n_star, miss, steps", [
    (721, lambda n: 2e-5 * (721 - n) ** 1.5, {"start", "secant"}),     # falling miss: secant steps
    (1900, lambda n: 0.5, {"start", "grow", "bisect"}),                 # flat miss: no secant model
    (1200, lambda n: 1e-6 * (1200 - n) ** 3, {"start", "secant", "gallop"}),   # secant steps fall short
])
def test_search_state_machine_on_a_synthetic_boundary(n_star, miss, steps):
    """The state machine alone (no LP): it ends on the boundary, with the expected kinds of step."""
    from workbook.partII.lp.search import LPRecord, _Search
    s = _Search(T=1e-3, lo=665, N_max=20000, start=[679, 706])
    assert s.state == "unbounded"
    while not s.done:
        N, step = s.next_N()
        ok = N >= n_star
        s.record(LPRecord(N, N * 1e-3, "optimal" if ok else "infeasible", "-", 0.0, 0.0 if ok else miss(N), step, ok))
        assert s.lo < n_star <= (s.hi or n_star)
    assert (s.lo, s.hi, s.state) == (n_star - 1, n_star, "bracketed")
    assert steps <= {r.step for r in s.records} and len(s.records) < 20


@pytest.mark.parametrize("start, n_star, most", [(780, 721, 12), (722, 721, 4), (721, 721, 3), (725, 700, 12)])
def test_a_feasible_predicted_start_gallops_down(start, n_star, most):
    """A coarse search predicted a start that is feasible: steps of 1, 2, 4, ... down from it, then the
    secant (with the coarse slope) or bisection; never a bisection down to the rigid-body bound."""
    from workbook.partII.lp.search import LPRecord, _Search
    s = _Search(T=1e-3, lo=665, N_max=20000, start=[start], slope=0.19)
    while not s.done:
        N, step = s.next_N()
        ok = N >= n_star
        s.record(LPRecord(N, N * 1e-3, "optimal" if ok else "infeasible", "-", 0.0,
                          0.0 if ok else 1.9e-4 * (n_star - N), step, ok))
    assert (s.lo, s.hi) == (n_star - 1, n_star) and len(s.records) <= most
    downs = [r.N for r in s.records if r.step == "gallop"]
    assert downs == [start - 2 ** (k + 1) + 1 for k in range(len(downs))]   # 1, 2, 4, ... below the last feasible
    assert min(r.N for r in s.records) >= min(n_star - 1, start - 2 * (start - n_star) - 1)   # not down to lo


def test_auto_coarse_sampling_times():
    """The default cascade: 10 T, at most 10 ms and t_rigid / 50, and only if at least 2 T."""
    from workbook.partII.lp.search import AUTO_COARSE_BELOW, auto_coarse_T
    assert auto_coarse_T(1e-3, 0.666) == pytest.approx(1e-2)
    assert auto_coarse_T(1e-5, 0.666) == pytest.approx(1e-4)
    assert auto_coarse_T(2e-3, 0.666) == pytest.approx(1e-2)              # capped at 10 ms
    assert auto_coarse_T(1e-3, 0.25) == pytest.approx(5e-3)               # t_rigid / 50
    assert auto_coarse_T(1e-3, 0.09) is None                              # 1.8 ms < 2 T: not worth it
    assert auto_coarse_T(AUTO_COARSE_BELOW, 0.666) is None and auto_coarse_T(5e-3, 0.666) is None


def _cascade(T, t_rigid):
    from workbook.partII.lp.search import auto_coarse_T
    levels = [T]
    while auto_coarse_T(levels[-1], t_rigid) is not None:
        levels.append(auto_coarse_T(levels[-1], t_rigid))
    return levels


@pytest.mark.slow
def test_a_fine_T_starts_coarse_by_default_and_finds_the_same_N(params, monkeypatch):
    """Below 2.5 ms the default search starts coarse (0.2 ms: 2 ms, then 10 ms): the same N as the search at T
    alone, with at most 3 LPs at 0.2 ms."""
    from workbook.partII.lp import search
    limits = []
    real = search.solve_lp

    def spy(spec, N, time_limit=None):
        limits.append((spec.T, N, time_limit))
        return real(spec, N, time_limit)
    monkeypatch.setattr(search, "solve_lp", spy)
    auto = min_time(params, T=2e-4)
    levels = _cascade(2e-4, auto.lower_bound)
    assert levels == pytest.approx([2e-4, 2e-3, 1e-2])
    fine = [lim for lim in limits if lim[0] == 2e-4]
    assert {lim[0] for lim in limits} == set(levels) and len(fine) == len(auto.history) <= 3
    limits.clear()
    alone = min_time(params, T=2e-4, coarse_T=2e-4)            # no pre-search
    assert {lim[0] for lim in limits} == {2e-4} and alone.N == auto.N
    assert len(fine) < alone.n_solves                             # fewer LPs at the fine T


def test_per_lp_limit_grows_with_N(params, monkeypatch):
    """Up to LIMIT_SAMPLES samples an LP gets time_limit; beyond, in proportion to N (no LP is solved here)."""
    from workbook.partII.lp import search
    seen = []

    def fake(spec, N, time_limit=None):
        seen.append((N, time_limit))
        raise SolverError("stop here")
    monkeypatch.setattr(search, "solve_lp", fake)
    for T in (1e-3, 2e-5):
        with pytest.raises(SolverError):
            min_time(params, T=T, coarse_T=T, time_limit=20.0)
    (n1, l1), (n2, l2) = seen
    assert l1 == 20.0 and n2 > search.LIMIT_SAMPLES and l2 == pytest.approx(20.0 * n2 / search.LIMIT_SAMPLES)
