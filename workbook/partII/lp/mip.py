"""Mixed-integer benchmark: minimum time when the friction sign is unknown (Driessen & Sadegh).

Part II cites Driessen & Sadegh (2001) for the case the LP excludes: when
the velocity may change sign, the sign of the friction force is a decision
and the problem becomes mixed-integer. Their first example is the unit mass

.. math::

    \\ddot q = u - \\mathrm{sign}(\\dot q),\\quad |u| \\le 2,\\quad
    (q, \\dot q)(0) = (0, 1),\\quad (q, \\dot q)(t_f) = (-1, 0),\\quad \\min t_f.

**Discretisation (exact).** ``N`` steps of ``h = t_f / N``, input ``u_k``
held on each step, a binary ``b_k`` per step with friction ``f_k = 2 b_k - 1``:

.. math::

    v_{k+1} = v_k + h (u_k - f_k),\\qquad
    q_{k+1} = q_k + h v_k + \\tfrac{h^2}{2} (u_k - f_k)            \\qquad (M1)

    -M (1 - b_k) \\le v_k,\\, v_{k+1} \\le M b_k                    \\qquad (M2)

(M2) (big-M, ``M`` a velocity bound) makes the velocity keep the sign of
``f_k`` at both ends of the step; the acceleration is constant within a
step, so the velocity is linear and keeps its sign in between: (M1) is then
the exact motion, and every feasible point is an admissible trajectory.
Hence the discretised optimum is never below the continuous one. A
reversal can only happen at a sample (where ``v_k = 0``).

**Minimum time.** Bisection on ``t_f`` with ``N`` fixed: one feasibility
MILP (HiGHS through cvxpy, time-limited) per step.

**Analytic solution** (:func:`analytic_min_time`): decelerate at full
reverse input to rest, keep it to accelerate backwards, switch to full
forward input to stop at the target. With ``a_+ = U + f`` (deceleration
while moving forward), ``a_1 = U - f`` and ``a_2 = U + f`` (acceleration and
deceleration while moving backwards), from ``(0, v_0)`` to ``(-D_0, 0)``:

.. math::

    t_1 = \\frac{v_0}{a_+},\\ q_1 = \\frac{v_0^2}{2 a_+},\\ D = q_1 + D_0,\\
    t_f^* = t_1 + \\sqrt{2 D \\left(\\frac{1}{a_1} + \\frac{1}{a_2}\\right)}   \\qquad (M3)

For the example ``t_f* = (1 + 2 sqrt 7) / 3 = 2.0972 s``. It is a lower
bound: before the first stop the deceleration is at most ``a_+`` (so
``t_1`` and ``q_1`` are at least those of (M3)); from rest the fastest
rest-to-rest motion over ``D`` with accelerations in ``[-a_1, a_2]`` is
bang-bang (the double integrator's minimum time).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, SolverError
from ...core.validate import check_finite_array, check_int, check_positive
from .solvers import silence_highs_banner

__all__ = ["MIPProblem", "analytic_min_time", "simulate_coulomb", "MIPSolution", "mip_feasible",
           "mip_min_time"]


@dataclass(frozen=True)
class MIPProblem:
    """``q'' = u - f sign(q')``, ``|u| <= U``, from ``(q0, v0)`` to ``(qf, 0)``.

    Parameters
    ----------
    U : float
        Input bound (N, unit mass).
    f : float
        Coulomb friction (N), ``< U``.
    q0, v0 : float
        Initial position (m) and velocity (m/s).
    qf : float
        Target position (m), reached at rest.
    """

    U: float = 2.0
    f: float = 1.0
    q0: float = 0.0
    v0: float = 1.0
    qf: float = -1.0

    def __post_init__(self):
        check_positive(self.U, "U")
        check_positive(self.f, "f")
        if self.f >= self.U:
            raise ParameterError(f"f must be < U = {self.U} (else the input cannot move the mass), got {self.f}")
        for name in ("q0", "v0", "qf"):
            check_finite_array(getattr(self, name), name, shape=())


def analytic_min_time(prob: MIPProblem | None = None) -> tuple[float, float, float]:
    """Minimum time of eq. (M3): ``(t_f, t_stop, t_switch)`` (s).

    Parameters
    ----------
    prob : MIPProblem, optional
        Default: Driessen & Sadegh's first example.

    Returns
    -------
    t_f : float
        Minimum time (s).
    t_stop : float
        End of the first deceleration (velocity zero), s.
    t_switch : float
        Switch from full reverse to full forward input, s.

    Raises
    ------
    ParameterError
        Outside the structure of (M3): the mass must move away from a target
        behind it (``v0 >= 0``, ``qf < q0``).
    """
    p = MIPProblem() if prob is None else prob
    if p.v0 < 0 or p.qf >= p.q0:
        raise ParameterError("analytic_min_time covers v0 >= 0 with the target behind (qf < q0): "
                             f"got v0 = {p.v0}, q0 = {p.q0}, qf = {p.qf}")
    a_plus, a1, a2 = p.U + p.f, p.U - p.f, p.U + p.f
    t1 = p.v0 / a_plus
    D = p.v0 ** 2 / (2 * a_plus) + (p.q0 - p.qf)
    t_acc = math.sqrt(2 * D / (a1 * (1 + a1 / a2)))      # accelerate at a1, then decelerate at a2
    return t1 + t_acc * (1 + a1 / a2), t1, t1 + t_acc


def _advance(q, v, u, f, h):
    """Exact motion of ``q'' = u - f sign(q')`` over ``h`` s with ``u`` held (events inside)."""
    t = 0.0
    while t < h:
        if v == 0.0:
            if abs(u) <= f:
                return q, 0.0                          # stuck for the rest of the step
            a = u - math.copysign(f, u)                # breakaway in the direction of u
        else:
            a = u - math.copysign(f, v)
        tau = h - t
        if v != 0.0 and a * v < 0 and -v / a < tau:    # stops inside the step
            tau = -v / a
            q, v, t = q + v * tau + 0.5 * a * tau ** 2, 0.0, t + tau
            continue
        q, v, t = q + v * tau + 0.5 * a * tau ** 2, v + a * tau, h
    return q, v


def simulate_coulomb(u, h: float, prob: MIPProblem | None = None) -> np.ndarray:
    """Event-driven simulation of ``q'' = u - f sign(q')`` for a held input (independent of (M1)-(M2)).

    Parameters
    ----------
    u : array_like
        Input per step (N).
    h : float
        Step length (s).
    prob : MIPProblem, optional
        Mass, friction and initial state.

    Returns
    -------
    ndarray, shape (2, len(u) + 1)
        ``(q, v)`` at the step boundaries (m, m/s).
    """
    p = MIPProblem() if prob is None else prob
    u = check_finite_array(u, "u")
    h = check_positive(h, "h")
    out = np.empty((2, len(u) + 1))
    q, v = float(p.q0), float(p.v0)
    out[:, 0] = q, v
    for k, uk in enumerate(u):
        q, v = _advance(q, v, float(uk), p.f, h)
        out[:, k + 1] = q, v
    return out


@dataclass
class MIPSolution:
    """Minimum time found by bisection on feasibility MILPs.

    Attributes
    ----------
    t_f : float
        Smallest feasible ``t_f`` found (s).
    t_lo : float
        Largest ``t_f`` proved infeasible (s) (or the bracket's start).
    N : int
        Steps.
    u, b : ndarray
        Input (N) and friction-sign binaries of the feasible solution at ``t_f``.
    q, v : ndarray
        States (m, m/s) of the MILP at the samples.
    n_solves : int
        MILPs solved.
    wall_time : float
        Total time (s).
    """

    t_f: float
    t_lo: float
    N: int
    u: np.ndarray
    b: np.ndarray
    q: np.ndarray
    v: np.ndarray
    n_solves: int
    wall_time: float

    @property
    def h(self) -> float:
        """Step length (s)."""
        return self.t_f / self.N


def mip_feasible(t_f: float, N: int, prob: MIPProblem | None = None, M: float = 10.0,
                 time_limit: float = 5.0):
    """Feasibility MILP (M1)-(M2) at ``t_f`` with ``N`` steps.

    Parameters
    ----------
    t_f : float
        Final time (s).
    N : int
        Steps.
    prob : MIPProblem, optional
    M : float
        Big-M velocity bound (m/s), above any velocity of interest.
    time_limit : float
        HiGHS time limit (s).

    Returns
    -------
    tuple or None
        ``(u, b, q, v)`` if feasible, ``None`` if proved infeasible.

    Raises
    ------
    SolverError
        If the solver stops undecided (time limit, numerical trouble).
    """
    import cvxpy as cp
    p = MIPProblem() if prob is None else prob
    h = check_positive(t_f, "t_f") / check_int(N, "N", 2)
    u, b = cp.Variable(N), cp.Variable(N, boolean=True)
    q, v = cp.Variable(N + 1), cp.Variable(N + 1)
    a = u - p.f * (2 * b - 1)
    cons = [q[0] == p.q0, v[0] == p.v0, q[N] == p.qf, v[N] == 0, cp.abs(u) <= p.U,
            v[1:] == v[:-1] + h * a, q[1:] == q[:-1] + h * v[:-1] + 0.5 * h * h * a,   # (M1)
            v[:-1] >= -M * (1 - b), v[:-1] <= M * b, v[1:] >= -M * (1 - b), v[1:] <= M * b]  # (M2)
    pr = cp.Problem(cp.Minimize(0), cons)            # feasibility: any admissible input
    try:
        silence_highs_banner()
        pr.solve(solver=cp.HIGHS, time_limit=check_positive(time_limit, "time_limit"))
    except cp.error.SolverError as exc:
        raise SolverError(f"HiGHS failed on the MILP at t_f = {t_f} s: {exc}") from None
    if pr.status in ("infeasible", "infeasible_inaccurate"):
        return None
    if pr.status not in ("optimal", "optimal_inaccurate") or u.value is None:
        raise SolverError(f"MILP at t_f = {t_f} s undecided: status {pr.status!r} (time limit {time_limit} s?)")
    return u.value.copy(), np.round(b.value), q.value.copy(), v.value.copy()


def mip_min_time(N: int = 40, prob: MIPProblem | None = None, t_bracket=(0.5, 4.0), tol: float = 1e-4,
                 time_limit: float = 5.0, time_budget: float = 30.0) -> MIPSolution:
    """Minimum ``t_f`` with ``N`` steps: bisection on feasibility MILPs.

    Parameters
    ----------
    N : int
        Steps (binaries per problem).
    prob : MIPProblem, optional
        Default: Driessen & Sadegh's first example.
    t_bracket : (float, float)
        ``(t_lo, t_hi)`` (s); ``t_hi`` must be feasible.
    tol : float
        Stop when the bracket is shorter than ``tol`` (s).
    time_limit : float
        Per MILP (s).
    time_budget : float
        Whole search (s).

    Returns
    -------
    MIPSolution

    Raises
    ------
    ParameterError
        If ``t_hi`` is infeasible or the bracket is empty.
    SolverError
        If a MILP is undecided.
    """
    t0 = time.perf_counter()
    lo, hi = (check_positive(t, "t_bracket") for t in t_bracket)
    if hi <= lo:
        raise ParameterError(f"t_bracket must be (t_lo, t_hi) with t_lo < t_hi, got {t_bracket}")
    best = mip_feasible(hi, N, prob, time_limit=time_limit)
    n = 1
    if best is None:
        raise ParameterError(f"t_hi = {hi} s is infeasible: widen t_bracket")
    while hi - lo > check_positive(tol, "tol") and time.perf_counter() - t0 < time_budget:
        mid = 0.5 * (lo + hi)
        sol = mip_feasible(mid, N, prob, time_limit=time_limit)
        n += 1
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    return MIPSolution(hi, lo, N, *best, n_solves=n, wall_time=time.perf_counter() - t0)
