"""Minimum-time search on N (Part II, Sec. II-A: the paper's bisection, guided by the miss).

A small state machine on the bracket ``lo < N* <= hi`` of the feasibility
boundary (``lo`` infeasible or below the rigid-body bound, ``hi`` feasible):

* ``unbounded`` (no feasible ``N`` yet): a secant step on the final-state
  misses of the infeasible LPs (where the line through the last two
  reaches ``m = 0``, or the line of the coarse search's slope through the
  last one); after three secant steps that fell short, the step is
  doubled each time (``"gallop"``); without any model, geometric growth
  ``N = 1.3 lo``; never beyond ``N_max``.
* ``bracketed``: the secant step, safeguarded by bisection when it leaves
  the bracket, has no model, or twice in a row did not halve the bracket.
  When a coarse search predicted the start and that start was already
  feasible, the search steps down from ``hi`` by 1, 2, 4, ... samples
  (``"gallop"``) until an LP is infeasible, instead of bisecting down to
  the rigid-body bound. It stops at ``hi - lo == 1`` (or when the time
  budget is used up).

By default a search at ``T`` below :data:`AUTO_COARSE_BELOW` first searches
at a coarser sampling time (:func:`auto_coarse_T`, a cascade up to
:data:`AUTO_COARSE_T`): its boundary and miss slope predict the fine
boundary, and the fine search usually needs two LPs, ``N*`` and ``N* - 1``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ...core.errors import ParameterError, SolverError
from ...core.validate import check_callback, check_int, check_positive
from .lpsize import BETWEEN, SPARSE_BLOCK
from ..params import TwoMassParameters, load_two_mass
from .solvers import DEFAULT_SOLVERS, MAX_NONZEROS, LPResult, LPSpec, refuse_too_large, solve_lp

__all__ = ["DEFAULT_TIME_BUDGET", "AUTO_COARSE_BELOW", "AUTO_COARSE_FACTOR", "AUTO_COARSE_T",
           "AUTO_COARSE_SAMPLES", "LIMIT_SAMPLES", "LPRecord", "MinTimeResult", "auto_coarse_T", "min_time"]

#: Default wall-time budget (s) of one search, coarse pre-search included.
DEFAULT_TIME_BUDGET = 120.0
_GROW = 1.3               # geometric growth of N while no feasible N is known
_SECANT_TRIES = 3         # unbounded: secant steps that fell short before doubling the step
_STALLS = 2               # bracketed: secant steps that did not halve the bracket before bisecting
_START = (1.02, 1.06)     # first two N, as multiples of the rigid-body bound
#: Below this sampling time (s) a search without ``coarse_T`` first searches at a coarser one
#: (:func:`auto_coarse_T`; that search again, down the cascade): the fine search then needs about two LPs.
AUTO_COARSE_BELOW = 2.5e-3
#: Ratio of the sampling times of two levels of the cascade.
AUTO_COARSE_FACTOR = 10.0
#: The coarsest sampling time (s) of the cascade.
AUTO_COARSE_T = 1e-2
#: A coarse level needs at least this many samples at the rigid-body bound (else no pre-search).
AUTO_COARSE_SAMPLES = 50
#: The per-LP time limit of a search grows with N beyond this many samples (``time_limit`` per this many).
LIMIT_SAMPLES = 10000


@dataclass(frozen=True)
class LPRecord:
    """One LP of the search.

    Attributes
    ----------
    N : int
        Number of samples.
    t_f : float
        Final time ``N T`` (s).
    status : str
        See :data:`~workbook.partII.LP_STATUSES`.
    solver : str
        Solver that decided (or the last one tried).
    solve_time : float
        Solver time (s), summed over the attempts.
    miss : float or None
        Minimal scaled final-state miss (0 when feasible, ``None`` when not solved).
    step : str
        How ``N`` was chosen: ``"start"``, ``"secant"``, ``"grow"``,
        ``"gallop"`` (a doubled step, see the module docstring), ``"bisect"``
        or ``"check"`` (the secant step landed on ``hi - 1``).
    feasible : bool or None
        ``None`` when the LP was not decided.
    wall_time : float
        Build + solve wall time (s).
    """

    N: int
    t_f: float
    status: str
    solver: str
    solve_time: float
    miss: float | None
    step: str
    feasible: bool | None = None
    wall_time: float = 0.0

    @property
    def line(self) -> str:
        """The progress line of this LP (it has timings: not for checked notebook output)."""
        ms = "-" if self.miss is None else f"{self.miss:.1e}"
        return (f"  N = {self.N:6d} (t_f = {self.t_f:.4f} s): {self.status:10s} miss {ms:>8s} "
                f"[{self.step}, {self.solver}, {self.solve_time:.2f} s]")


@dataclass
class MinTimeResult:
    """Minimum-time profile found by a search on ``N``.

    Attributes
    ----------
    t_min : float
        ``N T`` (s) of the shortest feasible profile found.
    N : int
        Its number of samples; ``N - 1`` was proved infeasible (or is below
        the rigid-body bound), unless listed in ``undecided`` or the search
        was stopped early (``stopped_by``).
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
        Total solver time (s), coarse pre-search included.
    wall_time : float
        Total wall time of the search (s).
    lower_bound : float
        Rigid-body minimum time (s), a proved lower bound.
    history : list of LPRecord
        One record per LP at this ``T``, in the order solved.
    undecided : list of int
        ``N`` whose LP timed out or failed: treated as not feasible, so
        ``t_min`` is then only an upper bound on the true boundary.
    lp : LPResult
        The feasible LP at ``N``.
    stopped_by : str or None
        ``None`` if the bracket closed to one sample; else the limit that
        stopped the search (``t_min`` is then an upper bound).
    boundary : tuple
        ``(t_est, slope)``: where the miss curve of the infeasible LPs reaches
        zero (s, in ``((N - 1) T, N T]`` when decided) and its slope (miss per
        second, or ``None``; a coarser level's when this search solved fewer
        than two infeasible LPs): a finer search starts from them.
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
    stopped_by: str | None = None
    boundary: tuple = (math.nan, None)

    @property
    def params(self) -> TwoMassParameters:
        """The parameter set of the design."""
        return self.lp.model.params


def _record(lp: LPResult, step: str) -> LPRecord:
    """The record of a solved LP whose ``N`` was chosen by ``step``."""
    return LPRecord(N=lp.N, t_f=lp.N * lp.T, status=lp.status, solver=lp.solver, solve_time=lp.solve_time,
                    miss=lp.miss, step=step, feasible=lp.feasible, wall_time=lp.wall_time)


def secant_root(points: dict) -> float | None:
    """Zero of the secant through the two largest infeasible points of a miss curve.

    Parameters
    ----------
    points : dict
        ``{x: miss}`` of the infeasible LPs (``x`` is ``N`` on the search
        on ``N``, ``T`` on the continuous search); misses ``None`` or ``<= 0`` are skipped.

    Returns
    -------
    float or None
        Where the line reaches ``miss = 0``; ``None`` with fewer than two
        points or if the miss does not fall between them.
    """
    pts = sorted((n, mv) for n, mv in points.items() if mv is not None and mv > 0)
    if len(pts) < 2:
        return None
    (a, ma), (b, mb) = pts[-2], pts[-1]
    if ma <= mb:
        return None
    return b + mb * (b - a) / (ma - mb)


@dataclass
class _Search:
    """The bracket on ``N`` and the rule for the next ``N`` (see the module docstring)."""

    T: float
    lo: int                                   # infeasible (or below the rigid-body bound)
    N_max: int
    start: list                               # N to try first, in order
    slope: float | None = None                # miss per second measured by a coarse search
    hi: int | None = None                     # smallest feasible N so far
    stalls: int = 0
    gallops: int = 0                          # feasible steps down from a feasible predicted start
    records: list = field(default_factory=list)
    misses: dict = field(default_factory=dict)   # N -> miss of the infeasible LPs

    @property
    def state(self) -> str:
        """``"unbounded"`` (no feasible ``N`` yet) or ``"bracketed"``."""
        return "unbounded" if self.hi is None else "bracketed"

    @property
    def done(self) -> bool:
        """True once the bracket is one sample wide."""
        return self.hi is not None and self.hi - self.lo <= 1

    @property
    def undecided(self) -> list:
        """``N`` of the LPs that were not decided."""
        return [r.N for r in self.records if r.feasible is None]

    def bracket(self) -> str:
        """``[lo, hi]`` as text (``hi`` is ``-`` while unbounded)."""
        return f"[{self.lo}, {'-' if self.hi is None else self.hi}]"

    def next_N(self) -> tuple[int, str]:
        """The next ``N`` to solve and how it was chosen (call only while not :attr:`done`)."""
        while self.start:
            N = self.start.pop(0)
            if self.hi is None or N < self.hi:
                return N, "start"
        c = self._secant_guess()
        return self._unbounded_step(c) if self.state == "unbounded" else self._bracketed_step(c)

    def _secant_guess(self) -> int | None:
        root = secant_root(self.misses)
        if root is None and self.slope is not None and self.misses.get(self.lo):
            root = self.lo + self.misses[self.lo] / (self.slope * self.T)    # coarse slope, one fine point
        return None if root is None else int(math.ceil(root - 1e-9))

    def _unbounded_step(self, c: int | None) -> tuple[int, str]:
        if c is None:                                     # no model: geometric growth
            N, step = max(self.lo + 1, int(math.ceil(self.lo * _GROW))), "grow"
        elif self.stalls < _SECANT_TRIES:
            N, step = max(self.lo + 1, c), "secant"
        else:                                             # the secant steps fell short: double the step
            N, step = self.lo + max(1, c - self.lo) * 2 ** (self.stalls - _SECANT_TRIES + 1), "gallop"
        return (self.N_max, "grow") if N > self.N_max else (N, step)

    def _bracketed_step(self, c: int | None) -> tuple[int, str]:
        if c is None and self.slope is not None and self.lo not in self.misses:
            return max(self.lo + 1, self.hi - 2 ** self.gallops), "gallop"   # predicted start was feasible
        if c is None or c > self.hi or self.stalls >= _STALLS:    # no model, overshoot or creeping
            return (self.lo + self.hi) // 2, "bisect"
        N = min(self.hi - 1, max(self.lo + 1, c))
        return N, ("check" if N == self.hi - 1 else "secant")

    def record(self, rec: LPRecord) -> None:
        """Update the bracket with one LP (an undecided LP counts as not feasible)."""
        self.records.append(rec)
        if rec.feasible is False:
            self.misses[rec.N] = rec.miss
        width = None if self.hi is None else self.hi - self.lo
        if rec.feasible:
            self.hi = rec.N if self.hi is None else min(self.hi, rec.N)
        elif self.hi is None or rec.N < self.hi:
            self.lo = max(self.lo, rec.N)
        self.stalls = self._stalls_after(rec.step, width)
        self.gallops = self.gallops + 1 if (rec.step == "gallop" and rec.feasible) else 0

    def _stalls_after(self, step: str, width: int | None) -> int:
        """Secant steps in a row that fell short (unbounded) or did not halve the bracket (bracketed)."""
        if width is None:                                 # was unbounded: count secant steps
            return self.stalls + 1 if (step in ("secant", "gallop") and self.hi is None) else 0
        if step in ("secant", "check"):                   # bracketed: count non-halving steps
            return self.stalls + 1 if 2 * (self.hi - self.lo) > width else 0
        return 0 if step == "bisect" else self.stalls


def auto_coarse_T(T: float, t_rigid: float) -> float | None:
    """Sampling time of the default pre-search of a search at ``T``, or ``None`` for none.

    ``min(AUTO_COARSE_FACTOR T, AUTO_COARSE_T, t_rigid / AUTO_COARSE_SAMPLES)``
    for ``T`` below :data:`AUTO_COARSE_BELOW`, if that is at least twice
    ``T`` (a pre-search closer to ``T`` would cost nearly as much as the
    search it guides). The pre-search itself follows the same rule, so
    ``T = 0.01 ms`` is preceded by 0.1 ms, 1 ms and 10 ms.

    Parameters
    ----------
    T : float
        Sampling time of the search (s), > 0.
    t_rigid : float
        Rigid-body minimum time of the move (s), > 0.

    Returns
    -------
    float or None
        The coarse sampling time (s).
    """
    if T >= AUTO_COARSE_BELOW:
        return None
    coarse = min(AUTO_COARSE_FACTOR * T, AUTO_COARSE_T, t_rigid / AUTO_COARSE_SAMPLES)
    return coarse if coarse >= 2 * T else None


def _boundary_estimate(misses: dict, T: float, t_min: float, slope: float | None) -> tuple[float, float | None]:
    """Where a search's miss curve reaches 0, and its slope: ``(t_est, miss per second or None)``.

    The slope is the secant's through the two largest infeasible ``N``
    (``slope``, a coarser level's, when fewer were solved); the estimate is
    where the line of that slope through the largest infeasible point reaches
    zero, at most ``t_min`` (the boundary is proved to lie below it).
    """
    pts = sorted(n for n, mv in misses.items() if mv)[-2:]
    if len(pts) == 2 and misses[pts[0]] > misses[pts[1]]:
        slope = (misses[pts[0]] - misses[pts[1]]) / ((pts[1] - pts[0]) * T)
    if not pts or slope is None:
        return t_min, slope
    return min(pts[-1] * T + misses[pts[-1]] / slope, t_min), slope


def _coarse_start(coarse: MinTimeResult, lo: int, T: float) -> tuple[list, float | None]:
    """First fine ``N`` and the miss slope (per second) from a coarse search (:attr:`MinTimeResult.boundary`)."""
    t_est, slope = coarse.boundary
    return [max(lo + 1, int(math.floor(t_est / T)))], slope


def _check_reachable(search: _Search, lp: LPResult, xf: float, time_limit: float) -> None:
    """Raise once ``N_max`` was solved without a feasible ``N``: proved unreachable, or undecided."""
    if search.hi is not None or lp.N < search.N_max:
        return
    at = f"N_max = {search.N_max} samples of T = {search.T} s (t_f = {search.N_max * search.T:.3g} s)"
    if lp.feasible is False:
        raise ParameterError(f"target x_f = {xf} rad not reachable within {at}; LP status {lp.status}")
    remedy = ("raise the time limit" if lp.status == "time_limit" else
              "every solver failed on it: check T, x_f and the parameters (values far from the plant's "
              "range make the LP ill-conditioned)")
    raise SolverError(f"undecided because of limits: no feasible N found up to {at}; the LP at N_max "
                      f"ended {lp.status!r} and LPs at N = {search.undecided} were not decided "
                      f"(time limit {time_limit:g} s per LP); {remedy}")


def _check_scale(spec: LPSpec, t_rigid: float, name: str = "T") -> None:
    """Refuse a ``T`` that gives no sample per move, or an LP too large already at the rigid-body bound."""
    T = spec.T
    if T > t_rigid:
        raise ParameterError(f"{name} must be <= the rigid-body minimum time {t_rigid:.4g} s of x_f = {spec.x_f:g} rad "
                             f"(at least one sample per move), got {T:g} s")
    n = t_rigid / T
    if n > spec.max_nonzeros:           # every sample has at least one nonzero: too large whatever the form
        raise ParameterError(f"{name} = {T:g} s is too small for x_f = {spec.x_f:g} rad: already the rigid-body bound "
                             f"{t_rigid:.4g} s takes {n:.3g} samples, an LP above max_nonzeros = "
                             f"{spec.max_nonzeros:,}. Use a larger T or raise max_nonzeros")


def _drive(search: _Search, solve, t0: float, time_budget: float, n_before: int, say, check):
    """Solve the LPs ``search`` asks for until done or out of budget: ``(best LP or None, stopped_by)``."""
    best = None
    while not search.done:
        left = time_budget - (time.perf_counter() - t0)
        if left <= 0:
            return best, (f"time budget of {time_budget:g} s exhausted after "
                          f"{n_before + len(search.records)} LPs, bracket {search.bracket()}")
        N, step = search.next_N()
        lp = solve(N, left)
        search.record(_record(lp, step))
        if lp.feasible and lp.N == search.hi:
            best = lp
        if say:
            say(search.records[-1].line)
        check(lp)
    return best, None


def min_time(params: TwoMassParameters | None = None, design: str = "nominal", T: float | None = None,
             form: str = "sparse", N_max: int | None = None,
             time_limit: float = 20.0, solvers=DEFAULT_SOLVERS,
             progress: bool | Callable[[str], None] = False, eps_velocity: float | None = None,
             x_f: float | None = None, coarse_T: float | None = None,
             block: int = SPARSE_BLOCK, time_budget: float = DEFAULT_TIME_BUDGET,
             max_nonzeros: int = MAX_NONZEROS, braking: bool = False, between: int = BETWEEN) -> MinTimeResult:
    """Minimum-time profile: the feasibility boundary on ``N`` at fixed ``T`` (Sec. II-A).

    The paper bisects on ``N``. Here the minimal final-state miss ``m*(N)``
    of every LP (:func:`solve_profile`) also says how far the boundary is:
    the next ``N`` is where the line through the last two infeasible points
    reaches ``m = 0`` (secant step), safeguarded by bisection whenever a
    step does not halve the bracket (see the module docstring). The result
    is the same as bisection's (``N`` feasible, ``N - 1`` proved infeasible
    or below the rigid-body bound); it takes fewer LPs (6 instead of 9 at
    ``T = 1 ms`` alone; with the default 10 ms pre-search, 4 small LPs there
    and 2 at 1 ms).

    The arguments that define the LPs make one :class:`~workbook.partII.lp.solvers.LPSpec`,
    checked once (a ``coarse_T`` search uses it at ``coarse_T``,
    :meth:`~workbook.partII.lp.solvers.LPSpec.at`); every LP of the search is
    solved from it (:func:`~workbook.partII.lp.solvers.solve_lp`) with nothing re-checked.

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: ``data/two_mass.json``.
    design : {"nominal", "robust"}
    T : float, optional
        Sampling time (s), default ``params.T``.
    form : {"sparse", "lifted"}
    N_max : int, optional
        Give up above this ``N``; default 20 x the rigid-body bound.
    time_limit : float
        Time limit (s) of each LP (build and solver attempts) up to
        :data:`LIMIT_SAMPLES` samples; a larger LP gets it in proportion to ``N``.
    solvers : sequence of str
        See :func:`solve_profile`.
    progress : bool or callable
        Print (or pass to the callable) one line per LP solve.
    eps_velocity : float or callable, optional
        Numerical zero of eq. (7) (rad/s), or ``eps(t)``, the floor at each
        instant of a velocity row (see :class:`~workbook.partII.lp.solvers.LPSpec`).
    x_f : float, optional
        Target position (rad), default ``params.x_f``.
    coarse_T : float, optional
        Search at this coarser sampling time first, and start the fine
        search at its boundary (with the miss slope it measured): usually
        two fine LPs. The fine result is still proved to one sample.
        Default: for ``T`` below :data:`AUTO_COARSE_BELOW` (2.5 ms) a cascade
        of searches at 10 times coarser sampling times, up to 10 ms
        (:func:`auto_coarse_T`); ``coarse_T = T`` searches at ``T`` alone.
    block : int
        Samples per block of the sparse form (see :func:`solve_profile`).
    time_budget : float
        Wall-time budget (s) of the whole search, coarse pre-search
        included: checked between LPs, and no LP gets more than what is
        left. Default :data:`DEFAULT_TIME_BUDGET`.
    max_nonzeros : int
        Largest LP built (nonzeros of its constraint matrix, estimated
        before building), see :func:`solve_profile`.
    braking : bool
        ``-Umax <= u <= Umax`` instead of eq. (8); the rigid-body bound then brakes too.
    between : int
        Interior points per sample with a row ``omega1 >= eps`` (positivity
        between the samples, see :class:`~workbook.partII.lp.solvers.LPSpec`), >= 0.

    Returns
    -------
    MinTimeResult
        If the budget ran out after a feasible ``N`` was found, the best
        profile so far, with the limit in ``stopped_by``.

    Raises
    ------
    ParameterError
        For a bad argument, an LP above ``max_nonzeros``, or if the LP at
        ``N_max`` is proved infeasible (target not reachable).
    SolverError
        If no feasible ``N`` was found because of limits: the time budget
        ran out, or the LP at ``N_max`` was not decided.
    """
    t0 = time.perf_counter()
    params = load_two_mass() if params is None else params
    progress = check_callback(progress, "progress")
    spec = LPSpec(params, design=design, T=T, form=form, block=block, eps_velocity=eps_velocity, braking=braking,
                  between=between, solvers=solvers, time_limit=time_limit, max_nonzeros=max_nonzeros, x_f=x_f)
    time_budget = check_positive(time_budget, "time_budget")
    N_max = None if N_max is None else check_int(N_max, "N_max", 2)
    coarse = None if coarse_T is None else spec.at(coarse_T, "coarse_T")
    if coarse is not None:
        _check_scale(coarse, coarse.rigid_bound().t_min, "coarse_T")
    say = (print if progress is True else progress) if progress else None
    auto = coarse_T is None
    return _min_time(spec, N_max, time_budget, say, t0, coarse if coarse and coarse.T > spec.T else None, auto)


def _min_time(spec: LPSpec, N_max: int | None, time_budget: float, say, t0: float,
              coarse_spec: LPSpec | None = None, auto: bool = False) -> MinTimeResult:
    """:func:`min_time` on a spec (checked arguments): the coarse pre-search, if any, then the search at ``spec.T``.

    With ``auto`` and no ``coarse_spec``, a ``T`` below :data:`AUTO_COARSE_BELOW`
    is searched at :func:`auto_coarse_T` first (itself by the same rule).
    """
    T = spec.T
    rb = spec.rigid_bound()
    _check_scale(spec, rb.t_min)
    lo = max(1, int(math.floor(rb.t_min / T)))                 # infeasible: below the rigid-body bound
    refuse_too_large(spec, lo + 1)                             # before any coarse search: the fine LPs are larger
    if auto and coarse_spec is None:
        coarse_T = auto_coarse_T(T, rb.t_min)
        coarse_spec = None if coarse_T is None else spec.at(coarse_T, check=False)
    N_max = max(lo + 2, int(math.ceil(20 * rb.t_min / T))) if N_max is None else N_max
    start = [max(lo + 1 + i, int(math.ceil(f * rb.t_min / T))) for i, f in enumerate(_START)]
    coarse, slope = None, None
    if coarse_spec is not None:
        coarse = _min_time(coarse_spec, None, time_budget, say, t0, None, auto)     # one budget for all levels
        start, slope = _coarse_start(coarse, lo, T)
    search = _Search(T, lo, N_max, start, slope)
    n_before = coarse.n_solves if coarse else 0

    def solve(N: int, left: float) -> LPResult:     # the spec is checked: build and solve only
        return solve_lp(spec, N, min(spec.time_limit * max(1.0, N / LIMIT_SAMPLES), left))

    best, stopped_by = _drive(search, solve, t0, time_budget, n_before, say,
                              lambda lp: _check_reachable(search, lp, spec.x_f, spec.time_limit))
    if best is None:
        und = f" (undecided LPs at N = {search.undecided})" if search.undecided else ""
        raise SolverError(f"undecided because of limits: {stopped_by}; no feasible N found{und}")
    hist = search.records
    return MinTimeResult(t_min=best.N * T, N=best.N, T=T, design=spec.design, u=best.u, t=T * np.arange(best.N),
                         x=best.x, n_solves=len(hist) + n_before,
                         solve_time=sum(r.solve_time for r in hist) + (coarse.solve_time if coarse else 0.0),
                         wall_time=time.perf_counter() - t0, lower_bound=rb.t_min, history=hist,
                         undecided=search.undecided, lp=best, stopped_by=stopped_by,
                         boundary=_boundary_estimate(search.misses, T, best.N * T, slope))
