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
MILP (HiGHS through cvxpy) per step. Each MILP is limited by a node count
(deterministic: the same verdict on every machine, however loaded) and by a
wall-clock limit that only guards against a hang; the bisection stops when
the bracket is shorter than ``tol`` or a wall-clock budget runs out, and it
reports which (:attr:`MIPSolution.converged`).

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

**Free switching times** (:func:`free_switching_min_time`, a second
method that is not given (M3)): a sequence of arcs, each with a fixed sign
``s_j`` of the velocity (so a fixed friction ``f s_j``) and a fixed
input ``u_j``, and a free duration ``tau_j >= 0``:

.. math::

    v_{j+1} = v_j + \\tau_j (u_j - f s_j),\\quad
    q_{j+1} = q_j + \\tau_j v_j + \\tfrac{\\tau_j^2}{2} (u_j - f s_j),\\quad
    s_j v_j \\ge 0,\\ s_j v_{j+1} \\ge 0,\\quad
    \\min \\sum_j \\tau_j                                             \\qquad (M4)

(the same exact motion as (M1), with a free step per arc). With the arcs
"full reverse input forwards, full reverse input backwards, full forward
input backwards" a small nonlinear programme (SLSQP from neutral starts)
finds the stop and the switch; the durations are then polished by solving
the active constraints (Powell's hybrid method) to rounding. On the grid of the MILP the stop must fall
on a sample (a reversal happens only there) and the switch is replaced by
one held intermediate input, which is why the grid optimum approaches (M4)
from above but not monotonically (:func:`grid_distances`).

**Where the stop falls on the grid** (:func:`stop_grid_excess`). With
``h* = t*/N`` the stop ``t_s`` lies a fraction ``phi`` of a step above the
sample ``k = floor(t_s / h*)``. The grid can either stretch until sample
``k`` reaches ``t_s`` (``h = t_s / k``), or stop at sample ``k + 1``, a
fraction ``1 - phi`` late, and fit the rest of the motion (``t* - t_s``)
into the remaining steps. To first order in ``h*`` the excess, in steps, is

.. math::

    \\frac{t_f(N) - t^*}{h^*} \\approx
    \\min\\Big(\\phi \\frac{t^*}{t_s},\\ (1 - \\phi) \\frac{t^*}{t^* - t_s}\\Big)     \\qquad (M5)

(the switch costs only second order: the step that contains it holds an
intermediate input).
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
           "mip_min_time", "ARCS_REVERSE_THEN_BANG", "ArcSolution", "free_switching_min_time",
           "grid_distances", "stop_grid_excess"]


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
    converged : bool
        The bracket ``t_f - t_lo`` reached the requested ``tol``; False if the
        wall-clock budget stopped the bisection first (then ``t_f`` is only an
        upper bound that depends on the machine's speed).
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
    converged: bool = True

    @property
    def h(self) -> float:
        """Step length (s)."""
        return self.t_f / self.N


NODE_LIMIT = 10_000
"""Branch-and-bound nodes per MILP (HiGHS ``mip_max_nodes``). The example's
MILPs up to N = 100 are decided in at most 7 nodes; a node count, unlike a
time limit, gives the same verdict on a slow or loaded machine."""


def mip_feasible(t_f: float, N: int, prob: MIPProblem | None = None, M: float = 10.0,
                 time_limit: float = 120.0, node_limit: int = NODE_LIMIT):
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
        HiGHS wall-clock limit (s): a guard against a hang, not a budget that
        decides (see ``node_limit``).
    node_limit : int
        HiGHS branch-and-bound node limit (>= 1), default :data:`NODE_LIMIT`.

    Returns
    -------
    tuple or None
        ``(u, b, q, v)`` if feasible, ``None`` if proved infeasible.

    Raises
    ------
    SolverError
        If the solver stops undecided (node or time limit, numerical trouble).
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
        pr.solve(solver=cp.HIGHS, time_limit=check_positive(time_limit, "time_limit"),
                 mip_max_nodes=check_int(node_limit, "node_limit", 1))
    except cp.error.SolverError as exc:
        raise SolverError(f"HiGHS failed on the MILP at t_f = {t_f} s: {exc}") from None
    if pr.status in ("infeasible", "infeasible_inaccurate"):
        return None
    if pr.status not in ("optimal", "optimal_inaccurate") or u.value is None:
        raise SolverError(f"MILP at t_f = {t_f} s undecided: status {pr.status!r} "
                          f"(node limit {node_limit}, time limit {time_limit} s)")
    return u.value.copy(), np.round(b.value), q.value.copy(), v.value.copy()


def mip_min_time(N: int = 40, prob: MIPProblem | None = None, t_bracket=None, tol: float = 1e-4,
                 time_limit: float = 120.0, time_budget: float = 300.0,
                 node_limit: int = NODE_LIMIT) -> MIPSolution:
    """Minimum ``t_f`` with ``N`` steps: bisection on feasibility MILPs.

    Parameters
    ----------
    N : int
        Steps (binaries per problem).
    prob : MIPProblem, optional
        Default: Driessen & Sadegh's first example.
    t_bracket : (float, float), optional
        ``(t_lo, t_hi)`` (s); ``t_hi`` must be feasible. Default: from the
        free-switching optimum ``t*`` (:func:`free_switching_min_time`, a
        lower bound of every grid: (M1)-(M2) is exact), ``(t*, t* (1 + 2 / N))``,
        the upper end moved up by ``2 t* / N`` until feasible (at most 4 times).
    tol : float
        Stop when the bracket is shorter than ``tol`` (s).
    time_limit : float
        Wall-clock guard per MILP (s).
    time_budget : float
        Whole search (s); if it runs out first, the result has
        ``converged = False``.
    node_limit : int
        Branch-and-bound nodes per MILP (deterministic), default :data:`NODE_LIMIT`.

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
    N = check_int(N, "N", 2)
    if t_bracket is None:
        t_star = free_switching_min_time(prob).t_f
        lo, hi, n = t_star, t_star * (1 + 2 / N), 0
        best = None
        while best is None and n < 5:
            best = mip_feasible(hi, N, prob, time_limit=time_limit, node_limit=node_limit)
            n += 1
            if best is None:
                lo, hi = hi, hi + 2 * t_star / N
    else:
        lo, hi = (check_positive(t, "t_bracket") for t in t_bracket)
        if hi <= lo:
            raise ParameterError(f"t_bracket must be (t_lo, t_hi) with t_lo < t_hi, got {t_bracket}")
        best = mip_feasible(hi, N, prob, time_limit=time_limit, node_limit=node_limit)
        n = 1
    if best is None:
        raise ParameterError(f"t_hi = {hi} s is infeasible: widen t_bracket")
    while hi - lo > check_positive(tol, "tol") and time.perf_counter() - t0 < time_budget:
        mid = 0.5 * (lo + hi)
        sol = mip_feasible(mid, N, prob, time_limit=time_limit, node_limit=node_limit)
        n += 1
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    return MIPSolution(hi, lo, N, *best, n_solves=n, wall_time=time.perf_counter() - t0, converged=hi - lo <= tol)


@dataclass(frozen=True)
class ArcSolution:
    """Minimum time of an arc sequence with free durations and inputs, eq. (M4).

    Attributes
    ----------
    t_f : float
        ``sum(durations)`` (s).
    durations : tuple of float
        ``tau_j`` (s), one per arc.
    inputs : tuple of float
        ``u_j`` (N), one per arc.
    signs : tuple of int
        Velocity sign ``s_j`` of each arc (+1 or -1).
    switch_times : tuple of float
        Ends of the arcs but the last (s): for the example, the stop and the switch.
    polished : bool
        True if the active constraints were solved to rounding after the NLP.
    residual : float
        Largest violation of (M4)'s constraints at the result (m, m/s, s).
    n_starts : int
        NLP starts tried.
    """

    t_f: float
    durations: tuple
    inputs: tuple
    signs: tuple
    switch_times: tuple
    polished: bool
    residual: float
    n_starts: int


def _arc_states(tau, u, signs, q0, v0, f):
    """``(q_j, v_j)`` at the arc boundaries of (M4), ``j = 0..m`` (the exact motion of each arc)."""
    q, v = [q0], [v0]
    for tj, uj, sj in zip(tau, u, signs):
        a = uj - f * sj
        q.append(q[-1] + tj * v[-1] + 0.5 * a * tj * tj)
        v.append(v[-1] + a * tj)
    return np.array(q), np.array(v)


def _arc_residual(tau, u, signs, p: MIPProblem) -> float:
    q, v = _arc_states(tau, u, signs, p.q0, p.v0, p.f)
    sv = np.array(signs, dtype=float)
    sign_viol = np.maximum(0.0, -np.r_[sv * v[:-1], sv * v[1:]]).max()
    return float(max(abs(q[-1] - p.qf), abs(v[-1]), sign_viol, np.maximum(0.0, -np.asarray(tau)).max(),
                     np.maximum(0.0, np.abs(u) - p.U).max()))


#: The arc sequence of the example, ``(input as a fraction of U, velocity sign)`` per arc: full reverse
#: input while still moving forward, full reverse input backwards, full forward input backwards.
ARCS_REVERSE_THEN_BANG = ((-1.0, 1), (-1.0, -1), (1.0, -1))


def free_switching_min_time(prob: MIPProblem | None = None, arcs=ARCS_REVERSE_THEN_BANG,
                            n_starts: int = 4, seed: int = 0) -> ArcSolution:
    """Minimum time with the arc sequence fixed and the arc durations free, eq. (M4).

    An NLP (SLSQP) over the durations ``tau_j >= 0`` from ``n_starts``
    starts (the first neutral, equal durations; the others seeded random),
    the best feasible one kept; then the durations of the arcs still in use
    are polished by solving the active constraints (end state, and zero
    velocity where the sign changes) with ``scipy.optimize.root``.

    Parameters
    ----------
    prob : MIPProblem, optional
        Default: Driessen & Sadegh's first example.
    arcs : sequence of (float, int)
        Per arc, its input as a fraction of ``U`` (in ``[-1, 1]``) and the
        sign of the velocity on it (+1 or -1); at least 2 arcs. Default
        :data:`ARCS_REVERSE_THEN_BANG`.
    n_starts : int
        NLP starts, >= 1.
    seed : int
        Seed of the random starts.

    Returns
    -------
    ArcSolution

    Raises
    ------
    ParameterError
        For a bad arc sequence.
    SolverError
        If no start reaches a feasible point (constraint residual above 1e-8).
    """
    p = MIPProblem() if prob is None else prob
    u, signs = _check_arcs(arcs, p.U)
    tau = _nlp_durations(p, u, signs, check_int(n_starts, "n_starts", 1), seed)
    tau, polished = _polish(p, u, signs, tau)
    ends = np.cumsum(tau)
    return ArcSolution(t_f=float(tau.sum()), durations=tuple(float(x) for x in tau),
                       inputs=tuple(float(x) for x in u), signs=signs,
                       switch_times=tuple(float(x) for x in ends[:-1]), polished=polished,
                       residual=_arc_residual(tau, u, signs, p), n_starts=n_starts)


def _check_arcs(arcs, U: float) -> tuple[np.ndarray, tuple]:
    """Inputs (N) and velocity signs of an arc sequence, checked."""
    try:
        arcs = tuple((float(a), int(sg)) for a, sg in arcs)
    except (TypeError, ValueError):
        raise ParameterError(f"arcs must be (input fraction, velocity sign) pairs, got {arcs!r}") from None
    if len(arcs) < 2 or any(sg not in (1, -1) or not -1.0 <= a <= 1.0 for a, sg in arcs):
        raise ParameterError(f"arcs must be at least 2 pairs (input fraction in [-1, 1], velocity sign +1 or -1), "
                             f"got {arcs}")
    return np.array([a * U for a, _ in arcs]), tuple(sg for _, sg in arcs)


def _nlp_durations(p: MIPProblem, u: np.ndarray, signs: tuple, n_starts: int, seed: int) -> np.ndarray:
    """(M4) by SLSQP from ``n_starts`` starts: the shortest feasible durations found (s)."""
    from scipy.optimize import minimize
    m = len(signs)
    sv = np.array(signs, dtype=float)
    scale = abs(p.qf - p.q0) / (p.U - p.f) + abs(p.v0) / (p.U - p.f) + 1.0     # a time scale (s) for the starts

    def ends(tau):
        q, v = _arc_states(tau, u, signs, p.q0, p.v0, p.f)
        return np.array([q[-1] - p.qf, v[-1]])

    def sign_margins(tau):
        v = _arc_states(tau, u, signs, p.q0, p.v0, p.f)[1]
        return np.r_[sv * v[:-1], sv * v[1:]]

    cons = [{"type": "eq", "fun": ends}, {"type": "ineq", "fun": sign_margins}]
    rng = np.random.default_rng(seed)
    best = None
    for k in range(n_starts):
        t0 = np.full(m, scale / m) if k == 0 else rng.uniform(0.2, 2.0, m) * scale / m
        r = minimize(np.sum, t0, jac=lambda t: np.ones(m), method="SLSQP", bounds=[(0.0, None)] * m,
                     constraints=cons, options={"ftol": 1e-12, "maxiter": 500})
        if _arc_residual(r.x, u, signs, p) < 1e-8 and (best is None or r.x.sum() < best.sum()):
            best = r.x.copy()
    if best is None:
        raise SolverError(f"no feasible arc durations found for inputs {tuple(u)} and signs {signs} "
                          f"from {n_starts} starts")
    return np.where(best > 1e-7, best, 0.0)


#: Arcs shorter than this fraction of the NLP's total time may be a local optimum's remnant: the polish
#: also tries the sequence without them (SLSQP can stop with such an arc instead of closing it).
_SHORT_ARC = 0.05


def _polish(p: MIPProblem, u: np.ndarray, signs: tuple, tau: np.ndarray) -> tuple[np.ndarray, bool]:
    """Solve the active constraints of (M4) for the durations in use (end state; v = 0 where the sign changes).

    The arcs in use are those of ``tau``, and also every choice of its short
    arcs (below :data:`_SHORT_ARC` of the total) left out; the shortest exact
    solution that keeps every constraint wins. ``(tau, False)`` if none does.
    """
    from itertools import combinations
    base = [int(j) for j in np.flatnonzero(tau)]
    short = [j for j in base if tau[j] < _SHORT_ARC * tau.sum()][:6]
    best = None
    for r in range(len(short) + 1):
        for dropped in combinations(short, r):
            live = [j for j in base if j not in dropped]
            cand = _solve_active(p, u, signs, tau, live)
            if cand is not None and (best is None or cand.sum() < best.sum()):
                best = cand
    return (tau, False) if best is None else (best, True)


def _solve_active(p: MIPProblem, u: np.ndarray, signs: tuple, tau: np.ndarray, live: list):
    """Durations of the arcs ``live`` (the others 0) meeting the active constraints exactly, or ``None``."""
    from scipy.optimize import root
    m = len(signs)
    stops = [b for a, b in zip(live, live[1:]) if signs[a] != signs[b]]    # v = 0 where the sign changes
    if not live or len(live) != 2 + len(stops):        # not as many active constraints as durations in use
        return None

    def full(x):
        t = np.zeros(m)
        t[live] = x
        return t

    def active(x):
        q, v = _arc_states(full(x), u, signs, p.q0, p.v0, p.f)
        return np.r_[q[-1] - p.qf, v[-1], v[stops]]

    start = tau[live] + (tau.sum() - tau[live].sum()) / len(live)      # the dropped time spread over the rest
    sol = root(active, start, method="hybr", options={"xtol": 1e-15})
    cand = full(sol.x)
    # the residual decides, not sol.success: hybr reports "xtol too small" at a root exact to rounding
    return cand if _arc_residual(cand, u, signs, p) < 1e-12 else None


def grid_distances(instants, t_f: float, N: int) -> np.ndarray:
    """Distance of each instant to the nearest point of the uniform grid ``k t_f / N``, in steps.

    Parameters
    ----------
    instants : array_like
        Times (s), e.g. the stop and the switch of the free-switching optimum.
    t_f : float
        Final time of the grid (s).
    N : int
        Steps.

    Returns
    -------
    ndarray
        In ``[0, 0.5]`` (fractions of a step ``h = t_f / N``).
    """
    x = check_finite_array(instants, "instants") / (check_positive(t_f, "t_f") / check_int(N, "N", 1))
    return np.abs(x - np.round(x))


def stop_grid_excess(N: int, t_star: float, t_stop: float) -> float:
    """First-order excess of the grid optimum over ``t*`` set by where the stop falls, eq. (M5), in steps.

    Parameters
    ----------
    N : int
        Steps, >= 2.
    t_star : float
        Free-switching optimum (s).
    t_stop : float
        Its stop (first velocity reversal), ``0 < t_stop < t_star`` (s).

    Returns
    -------
    float
        ``(t_f(N) - t*) / h*`` predicted, with ``h* = t* / N`` (steps).
    """
    N = check_int(N, "N", 2)
    t_star, t_stop = check_positive(t_star, "t_star"), check_positive(t_stop, "t_stop")
    if t_stop >= t_star:
        raise ParameterError(f"t_stop must be in (0, t_star = {t_star}), got {t_stop}")
    x = t_stop * N / t_star
    phi = x - math.floor(x)
    stretch = phi * t_star / t_stop if math.floor(x) >= 1 else math.inf     # (M5): sample k moved onto the stop
    late = (1 - phi) * t_star / (t_star - t_stop)                          # (M5): stop one sample later
    return min(stretch, late)
