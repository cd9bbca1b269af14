"""LP design of rest-to-rest profiles under friction: eqs. (3)-(8) and (16) of Part II.

* :func:`discretize`: exact zero-order-hold discretisation (matrix exponential).
* :func:`lifted_lp`: the paper's block form (4)-(7), explicit matrices (for
  display on small N), with the erratum of (7) corrected.
* :func:`solve_profile`: one feasibility LP in the lifted or the sparse form
  (states as variables, dynamics as equalities; the states every
  :data:`SPARSE_BLOCK` samples, lifted in between), modelled in cvxpy, solved by
  HiGHS with a time limit and a fallback, scaled, with the solver status.
  Feasibility is decided through the *final-state miss*: the final-state
  equality (6) is relaxed to ``|x(N+1) - x_f| <= m`` (scaled) and ``m`` is
  minimised. Every such LP has a solution, so no solver has to prove
  infeasibility (slow and fragile at the boundary); ``m* = 0`` means
  feasible, ``m* > 0`` (with the optimality certificate) infeasible, and the
  value of ``m*`` tells the search how far the boundary is.
* :func:`min_time`: search on ``N`` at fixed ``T`` (the feasibility boundary
  to one sample), guided by the miss, safeguarded by bisection.
* :func:`verify_profile`: simulation of a profile with the exact stick-slip
  simulator; :func:`decimate`, :func:`write_profile_csv`, :func:`read_profile_csv`.

Both designs share the code: ``design="nominal"`` uses the four plant states,
``design="robust"`` the model augmented with the sensitivity states of
:mod:`workbook.sensitivity` and adds ``x2s(tf) = v2s(tf) = 0``.
"""
from __future__ import annotations

import csv
import io
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.linalg import expm

from ._checks import check_finite_array, check_int, check_positive
from .friction import rigid_body_min_time
from .stickslip import (SLIP_NEG, SLIP_POS, StickSlipResult, TwoMassParameters, load_two_mass,
                        residual_vibration, simulate_stickslip)

__all__ = ["STATUSES", "DESIGNS", "DEFAULT_SOLVERS", "FAST_SOLVERS", "SPARSE_BLOCK", "MISS_FEASIBLE",
           "MISS_INFEASIBLE", "discretize", "DesignModel", "design_model", "predict_states",
           "LiftedLP", "lifted_lp", "LPResult", "solve_profile", "MinTimeResult", "min_time",
           "Verification", "verify_profile", "decimate", "write_profile_csv", "read_profile_csv",
           "pulse_summary", "installed_lp_solvers", "StiffnessSweep", "stiffness_sweep",
           "TableSweepRow", "table_I_readings", "table_I_sweep"]

#: Solver outcomes reported in :attr:`LPResult.status`.
STATUSES = ("optimal", "infeasible", "time_limit", "error", "unknown")
DESIGNS = ("nominal", "robust")
#: Default solver order: HiGHS interior point (no crossover: the central
#: solution, pulse + spring-compensation ramp as in Fig. 2, not a chattering
#: vertex), then Clarabel, then HiGHS dual simplex.
DEFAULT_SOLVERS = ("HIGHS-ipm", "CLARABEL", "HIGHS")
#: Clarabel first: about 3x faster than HiGHS's interior point on the large
#: sparse LPs of T = 0.1 ms (N = 7200), see ``python -m workbook bench``.
FAST_SOLVERS = ("CLARABEL", "HIGHS-ipm")
#: Scaled final-state miss (fraction of each state's range) at or below which
#: an LP counts as feasible, and above which it counts as infeasible; in
#: between the LP is undecided (status ``unknown``).
MISS_FEASIBLE, MISS_INFEASIBLE = 1e-8, 1e-7
#: Samples per block of the sparse form: states are decision variables every
#: ``SPARSE_BLOCK`` samples and lifted (eq. (4)) in between. 1 is the
#: one-sample form; 10 solves about twice as fast with HiGHS and Clarabel
#: (N = 500 to 7200, ``python -m workbook bench``).
SPARSE_BLOCK = 10


def discretize(A, B, T: float):
    """Exact ZOH discretisation ``(Ad, Bd)`` of ``dx/dt = A x + B w`` over ``T`` s.

    ``expm([[A, B], [0, 0]] T) = [[Ad, Bd], [0, 1]]``; this is eq. (3)'s ``A``, ``B``.
    """
    T = check_positive(T, "T")
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1)
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A
    M[:n, n] = B
    E = expm(M * T)
    return E[:n, :n], E[:n, n]


def predict_states(Ad, Bd, u, fc: float, x0) -> np.ndarray:
    """States ``x(1..N+1)`` of the slip+ model (5): ``x(k+1) = A x(k) + B (u(k) - fc)``.

    Returns shape ``(n, N + 1)``; column 0 is ``x0`` (the paper's ``x(1)``).
    """
    u = np.asarray(u, dtype=float)
    x = np.empty((len(Bd), len(u) + 1))
    x[:, 0] = x0
    for i, uk in enumerate(u):
        x[:, i + 1] = Ad @ x[:, i] + Bd * (uk - fc)
    return x


@dataclass(frozen=True)
class DesignModel:
    """Discrete slip+ model of one design, with its target and scaling.

    Attributes
    ----------
    design : str
        ``"nominal"`` or ``"robust"``.
    Ad, Bd : ndarray
        ZOH model of eq. (3)/(5) (``robust``: of eq. (16)).
    T : float
        Sampling time (s).
    x0, x_target : ndarray
        Initial and final state (``x(1)``, ``x_f``).
    i_vel : int
        Index of ``omega1`` (the velocity constrained by eq. (7)).
    state_names, state_units : tuple of str
    params : TwoMassParameters
    """

    design: str
    Ad: np.ndarray
    Bd: np.ndarray
    T: float
    x0: np.ndarray
    x_target: np.ndarray
    i_vel: int
    state_names: tuple
    state_units: tuple
    params: TwoMassParameters


def design_model(params: TwoMassParameters, T: float | None = None, design: str = "nominal",
                 x_f: float | None = None) -> DesignModel:
    """The discrete model, start and target of a design (``"nominal"`` or ``"robust"``)."""
    if design not in DESIGNS:
        raise ValueError(f"design must be one of {DESIGNS}, got {design!r}")
    T = params.T if T is None else check_positive(T, "T")
    x_f = params.x_f if x_f is None else check_positive(x_f, "x_f")
    plant = params.plant()
    if design == "nominal":
        A, B = plant.A, plant.B
        names, units = plant.state_names, plant.state_units
    else:
        from .sensitivity import augmented_model
        aug = augmented_model(plant)
        A, B, names, units = aug.A, aug.B, aug.state_names, aug.state_units
    Ad, Bd = discretize(A, B, T)
    n = len(Bd)
    x_target = np.zeros(n)
    x_target[:2] = x_f                      # both masses at x_f, at rest; sensitivities zero
    return DesignModel(design, Ad, Bd, T, np.zeros(n), x_target, 2, tuple(names), tuple(units), params)


@dataclass(frozen=True)
class LiftedLP:
    """The paper's block form: ``G u = r`` (4)/(6), ``V u <= h`` (7), ``0 <= u <= Umax`` (8).

    Attributes
    ----------
    G : ndarray (n, N)
        ``[A^{N-1} B, A^{N-2} B, ..., B]`` of eq. (4).
    r : ndarray (n,)
        ``x_f - A^N x(1) + sum_k A^{N-k} B fc``, left side of eq. (6).
    V : ndarray (N, N)
        Eq. (7) with the sign moved: row 1 ``-e_1`` (first input above
        stiction), row ``i+1`` ``-[C A^{i-1} B, ..., C B, 0, ...]``. Erratum:
        the paper's last row repeats ``C A^{N-2} B``; it is
        ``C A^{N-2} B, C A^{N-3} B, ..., C B, 0``.
    h : ndarray (N,)
        Right side of eq. (7): ``-fs - eps_u``, then
        ``C A^i x(1) - sum C A^{i-j} B fc - eps``.
    Umax : float
    """

    G: np.ndarray
    r: np.ndarray
    V: np.ndarray
    h: np.ndarray
    Umax: float


def lifted_lp(model: DesignModel, N: int, eps_velocity: float | None = None,
              eps_torque: float = 0.0) -> LiftedLP:
    """Build eqs. (4)-(8) explicitly for ``N`` samples (dense; use small ``N`` to display)."""
    N = check_int(N, "N", 2)
    p = model.params
    eps = p.eps_velocity if eps_velocity is None else check_positive(eps_velocity, "eps_velocity", True)
    Ad, Bd, fc = model.Ad, model.Bd, p.fc
    n = len(Bd)
    # powers A^j B, j = 0..N-1 (columns), and A^j x(1)
    AjB = np.empty((N, n))
    AjB[0] = Bd
    for j in range(1, N):
        AjB[j] = Ad @ AjB[j - 1]
    G = AjB[::-1].T                                              # eq. (4)
    AN = np.linalg.matrix_power(Ad, N)
    r = model.x_target - AN @ model.x0 + fc * AjB.sum(axis=0)    # eq. (6)
    c = model.i_vel
    CAjB = AjB[:, c]                                             # C A^j B
    V = np.zeros((N, N))
    V[0, 0] = -1.0                                               # eq. (7), row 1: u(1) >= fs
    for i in range(1, N):                                        # row i+1: omega1 at sample i+1
        V[i, :i] = -CAjB[:i][::-1]                               # erratum: ..., C A B, C B, 0
    h = np.empty(N)
    h[0] = -p.fs - eps_torque
    xk = model.x0.copy()
    for i in range(1, N):
        xk = Ad @ xk                                             # A^i x(1)
        h[i] = xk[c] - fc * CAjB[:i].sum() - eps                 # C A^i x(1) - sum C A^{i-j} B fc - eps
    return LiftedLP(G=G, r=r, V=V, h=h, Umax=p.Umax)


@dataclass
class LPResult:
    """Outcome of one feasibility LP.

    Attributes
    ----------
    status : str
        One of :data:`STATUSES`: ``optimal`` (a feasible profile was found),
        ``infeasible`` (proved: the minimal final-state miss is above
        :data:`MISS_INFEASIBLE`, or the other constraints alone are
        infeasible), ``time_limit`` (undecided: never read as infeasible),
        ``error`` or ``unknown`` (including a miss between the two thresholds).
    feasible : bool or None
        ``True``/``False`` when decided, ``None`` when not.
    miss : float or None
        Minimal final-state miss: ``max_i |x_i(N+1) - x_f,i| / S_i`` with
        ``S_i`` the range of state ``i`` (dimensionless); 0 when feasible.
        ``None`` when the LP was not solved to optimality.
    u : ndarray or None
        Input samples (N m), length ``N``, when feasible.
    x : ndarray or None
        States ``x(1..N+1)`` predicted by the slip+ model, shape ``(n, N+1)``.
    N, T : int, float
    form : str
        ``"sparse"`` or ``"lifted"``.
    block : int
        Samples per block of the sparse form (1 for the lifted form: unused).
    solver : str
        Solver that decided (e.g. ``"HIGHS"``, ``"HIGHS-ipm"``, ``"CLARABEL"``).
    solve_time : float
        Solver time (s), summed over the attempts.
    wall_time : float
        Model build + solve wall time (s).
    attempts : list of (solver, status, seconds)
    model : DesignModel
    """

    status: str
    feasible: bool | None
    miss: float | None
    u: np.ndarray | None
    x: np.ndarray | None
    N: int
    T: float
    form: str
    block: int
    solver: str
    solve_time: float
    wall_time: float
    attempts: list
    model: DesignModel

    @property
    def decided(self) -> bool:
        """True if the solver proved feasibility or infeasibility."""
        return self.feasible is not None

    @property
    def t(self) -> np.ndarray:
        """Sample start times ``i T`` (s), ``i = 0..N-1``."""
        return self.T * np.arange(self.N)


def installed_lp_solvers() -> list[str]:
    """LP solvers of cvxpy usable here (HIGHS first if present)."""
    import cvxpy as cp
    inst = cp.installed_solvers()
    return [s for s in ("HIGHS", "CLARABEL", "SCS") if s in inst]


def _scales(model: DesignModel, N: int) -> np.ndarray:
    """State ranges used to scale the LP: max |x| of a reference bang-coast input."""
    p = model.params
    rb = rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f)
    n_acc = max(1, int(round(N * rb.t_accel / rb.t_min)))
    u_ref = np.where(np.arange(N) < n_acc, p.Umax, p.fc)
    xs = predict_states(model.Ad, model.Bd, u_ref, p.fc, model.x0)
    s = np.maximum(np.abs(xs).max(axis=1), np.abs(model.x_target))
    return np.where(s > 0, s, 1.0)


def _sparse_blocks(model: DesignModel, N: int, block: int, S: np.ndarray, eps: float):
    """Scaled matrices of the sparse form with states every ``block`` samples.

    Decision vector ``[X, v]``: ``X[:, j]`` is the state after ``j * block``
    inputs, divided by the ranges ``S``; ``u = Umax v``. Within a block of
    length ``L`` the states are lifted as in eq. (4):
    ``x(s0 + q) = A^q X_j + sum_{l<q} A^{q-1-l} B (u(s0+l) - fc)``. Returns
    ``(D, d, V, w, nb)``: the dynamics ``D [X; v] = d`` (eq. (5) over each
    block), the velocity rows ``V [X; v] >= w`` (eq. (7), one per sample
    ``s = 1..N-1``) and the number of blocks. ``block = 1`` is the
    one-sample sparse form; ``block >= N`` is the lifted form plus the two
    end states.
    """
    import scipy.sparse as sp
    p = model.params
    Ad, Bd, c = model.Ad, model.Bd, model.i_vel
    n = len(Bd)
    M = min(block, N)
    Apow = np.empty((M + 1, n, n))
    Apow[0] = np.eye(n)
    for i in range(M):
        Apow[i + 1] = Ad @ Apow[i]
    AB = Apow[:M] @ Bd                                     # A^i B, i = 0..M-1
    cab = AB[:, c]                                         # C A^i B
    starts = np.arange(0, N, M)
    nb = len(starts)
    nX = n * (nb + 1)                                      # columns of X; v follows
    D, V = ([], [], []), ([], [], [])                      # COO triplets (row, col, value)
    d, w = [], []

    def put(triplets, r0, c0, dense):
        rr, cc = np.nonzero(dense)
        triplets[0].append(rr + r0)
        triplets[1].append(cc + c0)
        triplets[2].append(dense[rr, cc])

    row_v = 0
    for j, s0 in enumerate(starts):
        L = min(M, N - s0)
        # x(s0 + L) = A^L x(s0) + sum_i A^{L-1-i} B (u(s0+i) - fc), scaled by S      (eq. (5))
        put(D, j * n, j * n, -Apow[L] * (1 / S)[:, None] * S[None, :])
        put(D, j * n, (j + 1) * n, np.eye(n))
        put(D, j * n, nX + s0, -(AB[:L][::-1] * p.Umax / S).T)
        d.append(-AB[:L].sum(axis=0) * p.fc / S)
        # omega1 after q inputs of the block, q = 1..L, except at s = N             (eq. (7))
        q = np.arange(1, L + 1)
        q = q[s0 + q < N]
        if len(q):
            put(V, row_v, j * n, Apow[q][:, c, :] * S[None, :] / S[c])
            toe = np.zeros((len(q), L))
            for k, qk in enumerate(q):
                toe[k, :qk] = cab[:qk][::-1]                    # C A^{q-1-l} B, l = 0..q-1
            put(V, row_v, nX + s0, toe * p.Umax / S[c])
            w.append(eps / S[c] + np.cumsum(cab)[q - 1] * p.fc / S[c])
            row_v += len(q)
    cat = np.concatenate
    Dm = sp.csr_matrix((cat(D[2]), (cat(D[0]), cat(D[1]))), shape=(n * nb, nX + N))
    Vm = sp.csr_matrix((cat(V[2]), (cat(V[0]), cat(V[1]))), shape=(row_v, nX + N)) if row_v else None
    return Dm, cat(d), Vm, (cat(w) if w else np.zeros(0)), nb


def _build_cvxpy(model: DesignModel, N: int, form: str, eps: float, eps_torque: float, block: int = 1):
    """The scaled LP: minimise the final-state miss ``m`` subject to (5) or (4), (7), (8).

    Returns ``(problem, v, m)`` with ``u = Umax v``.
    """
    import cvxpy as cp
    p = model.params
    Umax = p.Umax
    v = cp.Variable(N, name="u_over_Umax")                       # u = Umax v
    m = cp.Variable(name="final_state_miss")
    cons = [v >= 0, v <= 1]                                      # eq. (8)
    S = _scales(model, N)
    c = model.i_vel
    if form == "lifted":
        L = lifted_lp(model, N, eps, eps_torque)
        cons.append(cp.abs((L.G * Umax / S[:, None]) @ v - L.r / S) <= m)   # eq. (6), relaxed by m
        rs = np.full(N, S[c])
        rs[0] = Umax
        cons.append((L.V * Umax / rs[:, None]) @ v <= L.h / rs)  # eq. (7), rows scaled
    elif form == "sparse":
        D, d, V, w, nb = _sparse_blocks(model, N, block, S, eps)
        n = len(model.Bd)
        X = cp.Variable(n * (nb + 1), name="x_scaled")            # x = S * X at block boundaries
        z = cp.hstack([X, v])
        cons += [D @ z == d,                                      # eq. (5), block by block
                 X[:n] == model.x0 / S,                          # x(1)
                 cp.abs(X[n * nb:] - model.x_target / S) <= m,   # eq. (6), relaxed by m
                 v[0] >= (p.fs + eps_torque) / Umax]             # eq. (7), row 1
        if V is not None:
            cons.append(V @ z >= w)                              # eq. (7), rows 2..N
    else:
        raise ValueError(f"form must be 'sparse' or 'lifted', got {form!r}")
    return cp.Problem(cp.Minimize(m), cons), v, m


_CVX_TO_OURS = {"optimal": "optimal", "optimal_inaccurate": "optimal", "infeasible": "infeasible",
                "infeasible_inaccurate": "infeasible", "user_limit": "time_limit",
                "unbounded": "error", "infeasible_or_unbounded": "infeasible"}


_HIGHS_BANNER_DONE = False


def _silence_highs_banner() -> None:
    """Create one ``highspy.Highs`` with file descriptor 1 sent to /dev/null.

    HiGHS prints its copyright banner from C on the first ``Highs()`` of a
    process, whatever ``output_flag`` says; this keeps it out of the
    command-line tables. Later instances print nothing.
    """
    global _HIGHS_BANNER_DONE
    if _HIGHS_BANNER_DONE:
        return
    _HIGHS_BANNER_DONE = True
    import os
    import sys
    import highspy
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _attempt(prob, name: str, time_limit: float):
    import cvxpy as cp
    if name.startswith("HIGHS"):
        _silence_highs_banner()
        opts = dict(time_limit=float(time_limit), highs_options={"output_flag": False})
        if name == "HIGHS-ipm":
            opts["highs_options"].update(solver="ipm", run_crossover="off")
        solver = cp.HIGHS
    elif name == "CLARABEL":
        opts = dict(time_limit=float(time_limit))
        solver = cp.CLARABEL
    elif name == "SCS":
        opts = dict(time_limit_secs=float(time_limit))
        solver = cp.SCS
    else:
        raise ValueError(f"unknown solver {name!r}; use HIGHS, HIGHS-ipm, CLARABEL or SCS")
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver=solver, **opts)
        st = _CVX_TO_OURS.get(prob.status, "unknown")
        if st == "unknown" and prob.solver_stats is not None and (prob.solver_stats.solve_time or 0) >= time_limit:
            st = "time_limit"
    except Exception as exc:  # a solver failure is reported, not raised
        msg = str(exc)
        if "USER_LIMIT" in msg or "time limit" in msg.lower():
            st = "time_limit"
        elif "status=UNKNOWN" in msg or "unknown" in msg.lower():
            st = "unknown"       # e.g. HiGHS interior point without crossover, imprecise at the boundary
        else:
            st = "error"
    dt = time.perf_counter() - t0
    if st != "time_limit" and dt > time_limit * 1.05 and st not in ("optimal", "infeasible"):
        st = "time_limit"
    return st, dt


def solve_profile(params: TwoMassParameters, N: int, T: float | None = None, design: str = "nominal",
                  form: str = "sparse", solvers=DEFAULT_SOLVERS,
                  time_limit: float = 20.0, eps_velocity: float | None = None,
                  eps_torque: float = 0.0, model: DesignModel | None = None,
                  block: int = SPARSE_BLOCK) -> LPResult:
    """Decide the feasibility LP (5)-(8) (robust: with (16)) for ``N`` samples of ``T`` s.

    The final-state equality (6) is relaxed by a miss ``m`` that is
    minimised (see the module docstring): the LP is feasible if ``m* <=``
    :data:`MISS_FEASIBLE`, infeasible if ``m* >`` :data:`MISS_INFEASIBLE`.

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of input samples, ``t_f = N T``.
    T : float, optional
        Sampling time (s); default ``params.T``.
    design : {"nominal", "robust"}
    form : {"sparse", "lifted"}
        Sparse: states as variables, dynamics (5) as equalities (the states
        every ``block`` samples, lifted in between). Lifted: the paper's
        block form (4)-(7).
    solvers : sequence of str
        Tried in order until one decides: ``"HIGHS-ipm"`` (interior point, no
        crossover), ``"HIGHS"`` (dual simplex: vertex solutions, which
        chatter between 0 and Umax in the stuck region), ``"CLARABEL"``,
        ``"SCS"``. Default :data:`DEFAULT_SOLVERS`.
    time_limit : float
        Time limit (s) of every solver call, ``> 0``.
    eps_velocity : float, optional
        Numerical zero of eq. (7) (rad/s); default ``params.eps_velocity``.
    eps_torque : float
        Margin of the first input above stiction (N m), default 0.
    model : DesignModel, optional
        The discrete model (default: :func:`design_model` of ``params``, ``T``, ``design``).
    block : int
        Samples per block of the sparse form, >= 1 (default :data:`SPARSE_BLOCK`).

    Returns
    -------
    LPResult
    """
    N = check_int(N, "N", 2)
    block = check_int(block, "block", 1)
    time_limit = check_positive(time_limit, "time_limit")
    if not solvers:
        raise ValueError("solvers must name at least one solver")
    model = design_model(params, T, design) if model is None else model
    eps = params.eps_velocity if eps_velocity is None else check_positive(eps_velocity, "eps_velocity", True)
    t0 = time.perf_counter()
    prob, v, m = _build_cvxpy(model, N, form, eps, eps_torque, block)
    attempts = []
    status, name, miss = "unknown", solvers[0], None
    for name in solvers:
        status, dt = _attempt(prob, name, time_limit)
        miss = None
        if status == "optimal":
            miss = max(0.0, float(m.value))
            if miss > MISS_INFEASIBLE:
                status = "infeasible"
            elif miss > MISS_FEASIBLE:
                status = "unknown"       # too close to call: try the next solver
        attempts.append((name, status, dt))
        if status in ("optimal", "infeasible"):
            break
    solve_time = sum(a[2] for a in attempts)
    u = x = None
    feasible = {"optimal": True, "infeasible": False}.get(status)
    if feasible:
        u = np.clip(np.asarray(v.value, dtype=float) * params.Umax, 0.0, params.Umax)
        x = predict_states(model.Ad, model.Bd, u, params.fc, model.x0)
    return LPResult(status=status, feasible=feasible, miss=miss, u=u, x=x, N=N, T=model.T, form=form,
                    block=block if form == "sparse" else 1, solver=name, solve_time=solve_time, wall_time=time.perf_counter() - t0,
                    attempts=attempts, model=model)


@dataclass
class MinTimeResult:
    """Minimum-time profile found by a search on ``N``.

    Attributes
    ----------
    t_min : float
        ``N T`` (s) of the shortest feasible profile found.
    N : int
        Its number of samples; ``N - 1`` was proved infeasible (or is below
        the rigid-body bound), unless listed in ``undecided``.
    T : float
        Sampling time (s).
    design : str
    u : ndarray
        The profile (N m), one value per sample, ``u[i]`` held on ``[i T, (i+1) T)``.
    t : ndarray
        Sample start times ``i T`` (s).
    x : ndarray
        Slip+ model states at the samples, shape ``(n, N + 1)``.
    n_solves : int
        Number of LP solves (each may have several solver attempts),
        including those of a coarse pre-search.
    solve_time : float
        Total solver time (s).
    wall_time : float
        Total wall time of the search (s).
    lower_bound : float
        Rigid-body minimum time (s), a proved lower bound.
    history : list of (N, status, solver, seconds, miss, step)
        One entry per LP at this ``T``; ``step`` is how ``N`` was chosen
        (``"start"``, ``"secant"``, ``"bisect"``, ``"grow"``, ``"check"``).
    undecided : list of int
        ``N`` whose LP timed out or failed: treated as not feasible, so
        ``t_min`` is then only an upper bound on the true boundary.
    lp : LPResult
        The feasible LP at ``N``.
    """

    t_min: float
    N: int
    T: float
    design: str
    u: np.ndarray
    t: np.ndarray
    x: np.ndarray
    n_solves: int
    solve_time: float
    wall_time: float
    lower_bound: float
    history: list
    undecided: list
    lp: LPResult

    @property
    def params(self) -> TwoMassParameters:
        return self.lp.model.params

    def summary(self) -> str:
        """One line: t_min, N, solves, times (not for checked notebook output: it has timings)."""
        s = (f"{self.design}: t_min = {self.t_min:.3f} s (N = {self.N}, T = {self.T * 1e3:g} ms), "
             f"{self.n_solves} LP solves, solver {self.solve_time:.2f} s, wall {self.wall_time:.2f} s")
        if self.undecided:
            s += f"; undecided N: {self.undecided} (t_min is an upper bound)"
        return s


def _secant_root(points: dict) -> float | None:
    """Zero of the line through the two largest infeasible ``N`` with a miss (``None`` if not falling)."""
    pts = sorted((n, mv) for n, mv in points.items() if mv is not None and mv > 0)
    if len(pts) < 2:
        return None
    (a, ma), (b, mb) = pts[-2], pts[-1]
    if ma <= mb:
        return None
    return b + mb * (b - a) / (ma - mb)


def min_time(params: TwoMassParameters | None = None, design: str = "nominal", T: float | None = None,
             form: str = "sparse", N_max: int | None = None,
             time_limit: float = 20.0, solvers=DEFAULT_SOLVERS,
             progress: bool | Callable[[str], None] = False, eps_velocity: float | None = None,
             x_f: float | None = None, coarse_T: float | None = None,
             block: int = SPARSE_BLOCK) -> MinTimeResult:
    """Minimum-time profile: the feasibility boundary on ``N`` at fixed ``T`` (Sec. II-A).

    The paper bisects on ``N``. Here the minimal final-state miss ``m*(N)``
    of every LP (:func:`solve_profile`) also says how far the boundary is:
    the next ``N`` is where the line through the last two infeasible points
    reaches ``m = 0`` (secant step), safeguarded by bisection whenever a
    step does not halve the bracket. The result is the same as bisection's
    (``N`` feasible, ``N - 1`` proved infeasible or below the rigid-body
    bound); it takes fewer LPs (5 instead of 8 at ``T = 1 ms``).

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: ``data/two_mass.json``.
    design : {"nominal", "robust"}
    T : float, optional
        Sampling time (s), default ``params.T``.
    form : {"sparse", "lifted"}
    N_max : int, optional
        Give up above this ``N`` (ValueError: target not reachable); default
        20 x the rigid-body bound.
    time_limit : float
        Per-solve time limit (s).
    solvers : sequence of str
        See :func:`solve_profile`.
    progress : bool or callable
        Print (or pass to the callable) one line per LP solve.
    eps_velocity : float, optional
        Numerical zero of eq. (7) (rad/s).
    x_f : float, optional
        Target position (rad), default ``params.x_f``.
    coarse_T : float, optional
        Search at this coarser sampling time first, and start the fine
        search at its boundary (with the miss slope it measured): usually
        two fine LPs. The fine result is still proved to one sample.
    block : int
        Samples per block of the sparse form (see :func:`solve_profile`).

    Raises
    ------
    ValueError
        For a bad argument, or if no ``N <= N_max`` is feasible (target not reachable).
    """
    params = load_two_mass() if params is None else params
    T = params.T if T is None else check_positive(T, "T")
    model = design_model(params, T, design, x_f=x_f)
    xf = model.x_target[0]
    rb = rigid_body_min_time(params.J1 + params.J2, params.Umax, params.fc, xf)
    say = (print if progress is True else progress) if progress else None
    lo = max(1, int(math.floor(rb.t_min / T)))                 # infeasible: below the rigid-body bound
    N_max = max(lo + 2, int(math.ceil(20 * rb.t_min / T))) if N_max is None else check_int(N_max, "N_max", 2)
    t0 = time.perf_counter()
    history, undecided, cache, misses = [], [], {}, {}

    def solve(N, step):
        r = solve_profile(params, N, T, design, form, solvers, time_limit, eps_velocity, model=model,
                          block=block)
        cache[N] = r
        misses[N] = r.miss if r.feasible is False else None
        history.append((N, r.status, r.solver, r.solve_time, r.miss, step))
        if not r.decided:
            undecided.append(N)
        if say:
            ms = "-" if r.miss is None else f"{r.miss:.1e}"
            say(f"  N = {N:6d} (t_f = {N * T:.4f} s): {r.status:10s} miss {ms:>8s} "
                f"[{step}, {r.solver}, {r.solve_time:.2f} s]")
        return bool(r.feasible)

    coarse, slope, start = None, None, []
    if coarse_T is not None and check_positive(coarse_T, "coarse_T") > T:
        coarse = min_time(params, design, coarse_T, form, time_limit=time_limit, solvers=solvers,
                          progress=progress, eps_velocity=eps_velocity, x_f=x_f, block=block)
        cm = {h[0]: h[4] for h in coarse.history if h[1] == "infeasible"}
        t_est = coarse.t_min
        root = _secant_root(cm)
        if root is not None:
            t_est = min(root * coarse_T, coarse.t_min)
            pts = sorted(n for n, mv in cm.items() if mv)[-2:]
            slope = (cm[pts[0]] - cm[pts[1]]) / ((pts[1] - pts[0]) * coarse_T)   # miss per second
        start = [max(lo + 1, int(math.floor(t_est / T)))]
    else:
        start = [max(lo + 1, int(math.ceil(1.02 * rb.t_min / T))),
                 max(lo + 2, int(math.ceil(1.06 * rb.t_min / T)))]
    hi, stalls = None, 0
    while hi is None or hi - lo > 1:
        if start:
            N, step = start.pop(0), "start"
            if hi is not None and N >= hi:
                continue
        else:
            root = _secant_root(misses)
            if root is None and slope is not None and misses.get(lo):
                root = lo + misses[lo] / (slope * T)              # coarse slope, one fine point
            c = None if root is None else int(math.ceil(root - 1e-9))
            if hi is None:                                        # no feasible N yet
                if c is not None and stalls < 3:
                    N, step = max(lo + 1, c), "secant"
                else:                                             # no model, or 3 secant steps fell short
                    N, step = max(lo + 1, int(math.ceil(lo * 1.3))), "grow"
                if N > N_max:
                    N, step = N_max, "grow"
            elif c is None or c > hi or stalls >= 2:               # no model, overshoot or creeping
                N, step = (lo + hi) // 2, "bisect"
            else:
                N = min(hi - 1, max(lo + 1, c))
                step = "check" if N == hi - 1 else "secant"
        width = None if hi is None else hi - lo
        if solve(N, step):
            hi = N if hi is None else min(hi, N)
        elif hi is None or N < hi:
            lo = max(lo, N)
            if hi is None and N >= N_max:
                raise ValueError(f"target x_f = {xf} rad not reachable within N_max = {N_max} samples "
                                 f"of T = {T} s (t_f = {N_max * T:.3g} s); LP status {cache[N].status}")
        if width is None:                                         # unbounded: count secant steps
            stalls = stalls + 1 if (step == "secant" and hi is None) else 0
        elif step in ("secant", "check"):                         # bracketed: count non-halving steps
            stalls = stalls + 1 if 2 * (hi - lo) > width else 0
        elif step == "bisect":
            stalls = 0
    best = cache[hi]
    extra = coarse.n_solves if coarse is not None else 0
    return MinTimeResult(t_min=hi * T, N=hi, T=T, design=design, u=best.u, t=T * np.arange(hi), x=best.x,
                         n_solves=len(history) + extra,
                         solve_time=sum(h[3] for h in history) + (coarse.solve_time if coarse else 0.0),
                         wall_time=time.perf_counter() - t0, lower_bound=rb.t_min, history=history,
                         undecided=undecided, lp=best)


@dataclass
class Verification:
    """A profile simulated with the exact stick-slip simulator.

    Attributes
    ----------
    sim : StickSlipResult
        Exact simulation over ``[0, t_f + t_after]`` (input 0 after ``t_f``).
    t_f : float
        End of the profile (s).
    x_tf, target : ndarray
        State at ``t_f`` and the target ``(x_f, x_f, 0, 0)``.
    final_error : ndarray
        ``x_tf - target``.
    residual_tf : float
        Residual vibration amplitude at ``t_f`` (rad), energy based
        (:func:`workbook.stickslip.residual_vibration`).
    residual_after : float
        Half the peak-to-peak spring deflection ``theta2 - theta1`` after
        ``t_f`` (rad), from the simulation.
    min_omega1_model : tuple (rad/s, s)
        Minimum of ``omega1`` between samples for the LP's slip+ model (the
        LP only constrains sample instants).
    min_omega1_sim : tuple (rad/s, s)
        Minimum of ``omega1`` in the exact simulation on ``[0, t_f]``.
    stuck_intervals : list of (s, s)
        Where mass 1 sticks on ``[0, t_f]`` (exact simulation).
    slip_neg_time : float
        Time (s) mass 1 moves backwards on ``[0, t_f]``.
    rest_theta1 : float
        Position of mass 1 at the end of the simulation (rad).
    """

    sim: StickSlipResult
    t_f: float
    x_tf: np.ndarray
    target: np.ndarray
    final_error: np.ndarray
    residual_tf: float
    residual_after: float
    min_omega1_model: tuple
    min_omega1_sim: tuple
    stuck_intervals: list
    slip_neg_time: float
    rest_theta1: float


def verify_profile(params: TwoMassParameters, u, T: float, t_after: float = 1.0,
                   plant=None, x_f: float | None = None) -> Verification:
    """Simulate a profile exactly and measure what the LP does not constrain.

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Input samples (N m), each held ``T`` s.
    T : float
        Hold time (s).
    t_after : float
        Simulated time after the profile (s), ``>= 0``.
    plant : TwoMassFriction, optional
        The "true" plant (e.g. with a stiffness error); default the nominal one.
    x_f : float, optional
        Target (rad), default ``params.x_f``.
    """
    T = check_positive(T, "T")
    u = check_finite_array(u, "u")
    t_after = check_positive(t_after, "t_after", allow_zero=True)
    plant = params.plant() if plant is None else plant
    xf = params.x_f if x_f is None else x_f
    t_f = len(u) * T
    sim = simulate_stickslip(plant, u, T, t_final=t_f + t_after if t_after > 0 else None)
    x_tf = sim.x_samples[:, len(u)]
    target = np.array([xf, xf, 0.0, 0.0])
    # LP model (slip+ throughout), exact between samples
    xm = np.zeros(4)
    best = (math.inf, 0.0)
    n_sub = 8
    for i, uk in enumerate(u):
        xs = plant.grid(SLIP_POS, xm, float(uk), T, n_sub)
        j = int(np.argmin(xs[2, 1:])) + 1
        if xs[2, j] < best[0]:
            best = (float(xs[2, j]), (i + j / n_sub) * T)
        xm = xs[:, -1]
    m_sim = sim.min_velocity1(0.0, t_f)
    if t_after > 0:
        tt = np.linspace(t_f, t_f + t_after, 2001)
        xa = sim.evaluate(tt)
        d = xa[1] - xa[0]
        res_after = 0.5 * float(d.max() - d.min())
    else:
        res_after = float("nan")
    stuck = [(a, min(b, t_f)) for a, b in sim.stuck_intervals() if a < t_f]
    neg = sum(min(b, t_f) - a for a, b in sim.intervals(SLIP_NEG) if a < t_f)
    return Verification(sim=sim, t_f=t_f, x_tf=x_tf, target=target, final_error=x_tf - target,
                        residual_tf=residual_vibration(plant, x_tf - np.r_[x_tf[0], x_tf[0], 0, 0]),
                        residual_after=res_after, min_omega1_model=best, min_omega1_sim=m_sim,
                        stuck_intervals=stuck, slip_neg_time=float(neg), rest_theta1=float(sim.x_final[0]))


def decimate(u, M: int) -> np.ndarray:
    """Every ``M``-th sample of a profile (``u[0], u[M], ...``), each to be held ``M T``.

    This is the paper's export to the 5 ms real-time loop (``M = 5`` at
    ``T = 1 ms``). The plant then receives a different input: simulate it.
    """
    u = check_finite_array(u, "u")
    M = check_int(M, "M", 1)
    return u[::M].copy()


def write_profile_csv(path, u, T: float) -> Path | str:
    """Write a profile as CSV with header ``t_s,u_Nm``, one row per held sample.

    ``t_s`` is the start time of the sample (s); each row is held ``T`` s.
    ``path`` may be a file path or ``"-"`` (returns the text instead).
    """
    u = check_finite_array(u, "u")
    T = check_positive(T, "T")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t_s", "u_Nm"])
    for i, uk in enumerate(u):
        w.writerow([repr(round(i * T, 12)), repr(float(uk))])
    text = buf.getvalue()
    if str(path) == "-":
        return text
    p = Path(path)
    p.write_text(text, encoding="utf-8")
    return p


def read_profile_csv(path) -> tuple[np.ndarray, np.ndarray, float]:
    """Read a profile CSV written by :func:`write_profile_csv`: ``(t, u, T)``."""
    p = Path(path)
    if not p.exists():
        raise ValueError(f"profile file {str(path)!r} not found")
    with open(p, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or rows[0] != ["t_s", "u_Nm"]:
        raise ValueError("profile CSV must start with the header 't_s,u_Nm'")
    try:
        data = np.array([[float(a), float(b)] for a, b in rows[1:]])
    except ValueError:
        raise ValueError("profile CSV rows must be two numbers 't_s,u_Nm'") from None
    if len(data) < 1:
        raise ValueError("profile CSV has no rows")
    t, u = data[:, 0], data[:, 1]
    T = float(t[1] - t[0]) if len(t) > 1 else float("nan")
    return t, u, T


def pulse_summary(u, T: float, Umax: float, tol: float = 1e-3) -> dict:
    """Describe how pulse-like a profile is.

    Returns ``{"frac_at_bounds": fraction of samples within tol*Umax of 0 or
    Umax, "n_pulses": number of runs at Umax, "pulse_starts_s", "pulse_widths_s"}``.
    """
    u = np.asarray(u, dtype=float)
    at_max = u >= Umax * (1 - tol)
    at_zero = u <= Umax * tol
    edges = np.diff(np.r_[0, at_max.astype(int), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return {"frac_at_bounds": float(np.mean(at_max | at_zero)), "n_pulses": int(len(starts)),
            "pulse_starts_s": (starts * T).tolist(), "pulse_widths_s": ((ends - starts) * T).tolist()}


@dataclass
class StiffnessSweep:
    """Final error and residual vibration of profiles on plants with a stiffness error.

    Attributes
    ----------
    rel_errors : ndarray
        Relative stiffness errors ``(k_true - k) / k``.
    residual : dict of str -> ndarray
        Residual vibration amplitude at ``t_f`` (rad) per profile name.
    final_error : dict of str -> ndarray
        ``|theta2(t_f) - x_f|`` (rad) per profile name.
    model : str
        ``"exact"`` (stick-slip simulation) or ``"slip+"`` (the LP's linear model).
    """

    rel_errors: np.ndarray
    residual: dict
    final_error: dict
    model: str


def stiffness_sweep(params: TwoMassParameters, profiles: dict, T: float, rel_errors=None,
                    model: str = "exact") -> StiffnessSweep:
    """Simulate each profile ``{name: u}`` on plants with ``k (1 + e)`` for ``e`` in ``rel_errors``."""
    if model not in ("exact", "slip+"):
        raise ValueError(f"model must be 'exact' or 'slip+', got {model!r}")
    e = np.linspace(-0.3, 0.3, 25) if rel_errors is None else check_finite_array(rel_errors, "rel_errors")
    if np.any(e <= -1):
        raise ValueError("rel_errors must be > -1 (positive stiffness)")
    res, fe = {}, {}
    for name, u in profiles.items():
        r, f = [], []
        for ei in e:
            pl = params.plant(k=params.k * (1 + ei))
            if model == "exact":
                x = simulate_stickslip(pl, u, T).x_final
            else:
                Ad, Bd = discretize(pl.A, pl.B, T)
                x = predict_states(Ad, Bd, u, pl.fc, np.zeros(4))[:, -1]
            r.append(residual_vibration(pl, x - np.r_[x[0], x[0], 0, 0]))
            f.append(abs(x[1] - params.x_f))
        res[name], fe[name] = np.array(r), np.array(f)
    return StiffnessSweep(rel_errors=e, residual=res, final_error=fe, model=model)


@dataclass
class TableSweepRow:
    """One reading of Table I: its parameters, rigid-body bound and LP minimum time."""

    label: str
    params: TwoMassParameters
    rigid_bound: float
    t_min: float | None
    note: str


def table_I_readings(params: TwoMassParameters) -> dict:
    """Plausible assignments of Table I's five values (labels lost): ``{label: params}``.

    Values 1.35e-5, 7.13e-5, 1.00e-2, 4.32e-4, 1.58e-3. Inertias must be the
    two small ones, ``k`` the largest, ``fs >= fc``. Readings whose friction
    rows differ from ours take the fourth value as something other than a
    friction level (e.g. a damping coefficient, ignored in the design).
    """
    v = (1.35e-5, 7.13e-5, 1.00e-2, 4.32e-4, 1.58e-3)
    r = {"ours: J1, J2, k, fc, fs": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[3], fs=v[4]),
         "J1 <-> J2": params.replace(J1=v[1], J2=v[0], k=v[2], fc=v[3], fs=v[4]),
         "fc = fs = 4.32e-4": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[3], fs=v[3]),
         "fc = fs = 1.58e-3": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[4], fs=v[4]),
         "J1 <-> J2, fc = fs = 1.58e-3": params.replace(J1=v[1], J2=v[0], k=v[2], fc=v[4], fs=v[4])}
    return r


def table_I_sweep(params: TwoMassParameters, readings: dict | None = None, T: float | None = None,
                  solvers=FAST_SOLVERS, time_limit: float = 10.0) -> list[TableSweepRow]:
    """Rigid-body bound and nominal LP minimum time for each reading of Table I."""
    readings = table_I_readings(params) if readings is None else readings
    rows = []
    for label, p in readings.items():
        rb = rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f).t_min
        try:
            r = min_time(p, T=T, solvers=solvers, time_limit=time_limit)
            rows.append(TableSweepRow(label, p, rb, r.t_min, "undecided LPs" if r.undecided else ""))
        except ValueError as exc:
            rows.append(TableSweepRow(label, p, rb, None, str(exc)))
    return rows
