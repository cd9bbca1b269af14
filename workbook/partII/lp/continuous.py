"""The continuous minimum time: the sample time at fixed N, and its limit as T -> 0 (Part II, Sec. II-A refined).

The search on ``N`` (:func:`~workbook.partII.lp.search.min_time`) answers
in whole samples: ``t_min = N T`` with ``N - 1`` infeasible, so the true
boundary lies somewhere in ``((N - 1) T, N T]``. This module takes the last
step. With ``N`` fixed, the sample time is the unknown: the smallest
``T*`` at which the LP with ``N`` samples is feasible gives

.. math::

    t^*(N) = N\\,T^*(N),

the minimum time of a profile that holds its input over ``N`` equal
intervals of free length (time scaling at fixed ``N``). It is found like
``N`` is: every LP reports its minimal final-state miss ``m*(T)``
(:func:`~workbook.partII.lp.solvers.solve_lp`), the next ``T`` is where the
line through the two infeasible misses nearest the boundary reaches zero
(bisection while fewer than two are known, and whenever a step does not
halve the bracket); it stops when the bracket ``(T_lo, T_hi]`` is shorter than
``tol / N`` (``tol`` in ``t_f``, s), with ``T_lo`` proved infeasible and
``T_hi`` feasible.

``t*(N)`` is a minimum over piecewise-constant inputs on ``N`` intervals,
so it falls towards the continuous-time optimum as ``N`` grows.
:func:`continuous_convergence` measures ``t*(N)`` for the ``N`` of several
sample times, the observed order ``p`` of ``t*(N) - t_inf ~ c T*^p`` and
the Richardson estimate of ``t_inf``.

Assumption (checked at the end, not proved): at fixed ``N`` feasibility is
monotone in ``T`` near the boundary (a longer interval never hurts).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

from ...core.errors import ParameterError, SolverError
from ...core.validate import check_int, check_positive
from ..params import TwoMassParameters, load_two_mass
from .search import MinTimeResult, min_time, secant_root
from .solvers import LPResult, LPSpec, solve_lp

__all__ = ["T_RESOLUTION", "TStep", "ContinuousMinTime", "ConvergenceStudy", "continuous_min_time",
           "continuous_convergence", "richardson"]

_STALLS = 2          # secant steps in a row that did not halve the bracket before bisecting
_NUDGE = 0.5         # a secant step within this fraction of tol of the infeasible end is moved to lo + this * tol
#: A secant step aims this fraction of tol above the root: the LP there is clearly feasible, and the check
#: half a tol below it clearly infeasible, not in the band of undecided misses just below the root (where the
#: fallback solvers are tried, about 0.2 s an LP at T = 1 ms).
_AIM = 0.25


@dataclass(frozen=True)
class TStep:
    """One LP of the search on ``T`` at fixed ``N``.

    Attributes
    ----------
    T : float
        Sample time (s).
    t_f : float
        ``N T`` (s).
    status : str
        LP status (:data:`~workbook.partII.lp.solvers.LP_STATUSES`).
    feasible : bool or None
        ``None`` when undecided (counted as not feasible).
    miss : float or None
        Minimal scaled final-state miss.
    solver : str
        Solver that decided.
    step : str
        ``"start"`` (``t_f = (N - 1) T``), ``"extend"`` (no infeasible
        ``T`` yet: a step down, twice as far each time), ``"secant"``,
        ``"nudge"`` (a secant root just above the infeasible end, moved
        to ``lo + tol / (2 N)`` to close the bracket), ``"check"`` (just
        below a feasible secant step, ``T - tol / (2 N)``) or ``"bisect"``.
    """

    T: float
    t_f: float
    status: str
    feasible: bool | None
    miss: float | None
    solver: str
    step: str


@dataclass(frozen=True)
class ContinuousMinTime:
    """Minimum time at fixed ``N`` with a free sample time.

    Attributes
    ----------
    t_min : float
        ``N T*`` (s): the shortest feasible final time found with ``N`` samples.
    t_lo : float
        ``N T_lo`` (s): the largest final time found infeasible with ``N``
        samples (an undecided LP counts as infeasible: see ``undecided``).
    N : int
        Number of samples (from the search on ``N``, or given).
    T_star : float
        The smallest feasible sample time found (s).
    T_search : float
        The sample time of the search on ``N`` (s); ``N T_search`` is its answer.
    t_grid : float
        ``N T_search`` (s), the search's answer (``nan`` if ``N`` was given without a search).
    tol : float
        Requested width of the bracket in ``t_f`` (s).
    status : str
        ``"converged"`` (``t_min - t_lo <= tol``), or ``"lp_budget"`` /
        ``"time_budget"`` (stopped by a limit: ``t_min`` is still feasible,
        the bracket is wider than ``tol``).
    history : tuple of TStep
        The LPs on ``T``, in the order solved.
    undecided : tuple of float
        Sample times whose LP was not decided (counted as infeasible).
    lp : LPResult
        The feasible LP at ``(N, T*)``.
    wall_time : float
        Wall time (s), the search on ``N`` included.
    """

    t_min: float
    t_lo: float
    N: int
    T_star: float
    T_search: float
    t_grid: float
    tol: float
    status: str
    history: tuple
    undecided: tuple
    lp: LPResult
    wall_time: float

    @property
    def width(self) -> float:
        """Bracket width reached in ``t_f``, ``t_min - t_lo`` (s)."""
        return self.t_min - self.t_lo

    @property
    def n_solves(self) -> int:
        """LPs solved on ``T`` (the search on ``N`` not counted)."""
        return len(self.history)


def continuous_min_time(params: TwoMassParameters | None = None, design: str = "nominal", T: float | None = None,
                        N: int | None = None, search: MinTimeResult | None = None, tol: float = 1e-5,
                        max_lps: int = 30, time_budget: float = 120.0, coarse_T: float | None = None,
                        **lp_options) -> ContinuousMinTime:
    """The minimum time at the search's ``N`` with the sample time free: ``t* = N T*`` to ``tol``.

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: ``data/two_mass.json``.
    design : {"nominal", "robust"}
    T : float, optional
        Sample time (s) of the search on ``N``, default ``params.T``.
    N : int, optional
        Skip the search and refine at this ``N`` (>= 2); the bracket then
        starts at ``T`` (which must be feasible with ``N`` samples).
    search : MinTimeResult, optional
        A search already done (its ``N`` and ``T`` are used; ``T`` and
        ``N`` must then be ``None``, and ``lp_options`` must be the options
        it was made with).
    tol : float
        Width of the final bracket in ``t_f`` (s), > 0; default 1e-5 s.
    max_lps : int
        Most LPs on ``T`` (>= 2).
    time_budget : float
        Wall time (s), search on ``N`` included, > 0: checked between LPs.
    coarse_T : float, optional
        Passed to the search on ``N`` (:func:`~workbook.partII.lp.search.min_time`).
    **lp_options
        The LP family's other options (``form``, ``block``, ``eps_velocity``,
        ``braking``, ``solvers``, ``time_limit``, ``max_nonzeros``, ``x_f``,
        ...): passed to :class:`~workbook.partII.lp.solvers.LPSpec` and to the search.

    Returns
    -------
    ContinuousMinTime

    Raises
    ------
    ParameterError
        For a bad argument, or if ``T`` is infeasible at the given ``N``.
    SolverError
        From the search on ``N`` (no feasible ``N`` within its limits).
    """
    t0 = time.perf_counter()
    params = load_two_mass() if params is None else params
    tol = check_positive(tol, "tol")
    max_lps = check_int(max_lps, "max_lps", 2)
    time_budget = check_positive(time_budget, "time_budget")
    if search is not None:
        if T is not None or N is not None:
            raise ParameterError("give either search or (T, N), not both")
        if not isinstance(search, MinTimeResult):
            raise ParameterError(f"search must be a MinTimeResult, got {type(search).__name__}")
        design, T = search.design, search.T
    spec = LPSpec(params, design=design, T=T, **lp_options)
    if search is None and N is None:
        search = min_time(params, design=design, T=spec.T, coarse_T=coarse_T, time_budget=time_budget,
                          **lp_options)
    slope = None
    if search is not None:
        N, T_hi, lp_hi, t_grid = search.N, search.T, search.lp, search.N * search.T
        slope = search.boundary[1]
    else:
        N = check_int(N, "N", 2)
        T_hi, t_grid = spec.T, math.nan
        lp_hi = solve_lp(spec, N)
        if not lp_hi.feasible:
            raise ParameterError(f"T = {T_hi} s is not feasible with N = {N} samples (LP {lp_hi.status}, "
                                 f"miss {lp_hi.miss}): give a larger T or N")
    return _refine(spec, N, T_hi, lp_hi, t_grid, tol, max_lps, time_budget, t0, slope)


def _next_T(misses: dict, lo: float, T_hi: float, tol_T: float, stalls: int, slope_T: float | None,
            step: str) -> tuple[float, str]:
    """The next sample time to try in ``(lo, T_hi)`` and how it was chosen.

    After a secant step that was feasible, ``T_hi - tol_T / 2`` (``"check"``:
    the secant root lies just below it, so one LP usually closes the
    bracket); else :data:`_AIM` ``tol_T`` above the secant root of the misses (with one miss, the line of
    the search's miss slope ``slope_T`` per second of ``T``), nudged off ``lo``
    when it falls there (always right after a secant step that landed below
    the root: the steps from below do not shrink the bracket from above);
    bisection when there is no model, the root leaves the bracket or secant
    steps stall.
    """
    if step == "secant-feasible" and T_hi - 0.5 * tol_T > lo:
        return T_hi - 0.5 * tol_T, "check"
    c = secant_root(misses)
    if c is None and slope_T and lo in misses:
        c = lo + misses[lo] / slope_T
    if c is not None and c < lo + _NUDGE * tol_T and (stalls < _STALLS or step == "secant"):
        return min(lo + _NUDGE * tol_T, 0.5 * (lo + T_hi)), "nudge"      # root at lo: try to close the bracket
    if c is None or not lo < c < T_hi or stalls >= _STALLS:
        return 0.5 * (lo + T_hi), "bisect"
    return min(c + _AIM * tol_T, 0.5 * (c + T_hi)), "secant"     # just above the root: clearly feasible


def _refine(spec: LPSpec, N: int, T_hi: float, lp_hi: LPResult, t_grid: float, tol: float, max_lps: int,
            time_budget: float, t0: float, slope: float | None = None) -> ContinuousMinTime:
    """The bracket on ``T`` at fixed ``N`` (checked arguments), from the feasible ``T_hi``.

    ``slope``: the search's miss per second of ``t_f`` near the boundary (its
    :attr:`~workbook.partII.lp.search.MinTimeResult.boundary`), for the first
    step when only one miss is known.
    """
    T_search, tol_T = T_hi, tol / N
    rb = spec.rigid_bound().t_min / N                 # T below: t_f below the rigid-body bound, infeasible
    hist, misses, undecided = [], {}, []
    lo, lo_known = rb, False                          # lo_known: lo was solved and not feasible
    stalls, down = 0, T_hi / N                        # down: the step below a feasible start
    step, T_try, status = "start", max(rb, T_hi - down), "converged"

    def solve(Tx: float, step: str) -> LPResult:
        left = time_budget - (time.perf_counter() - t0)
        lp = solve_lp(spec.at(Tx), N, max(1e-3, min(spec.time_limit, left)))
        hist.append(TStep(T=Tx, t_f=N * Tx, status=lp.status, feasible=lp.feasible, miss=lp.miss,
                          solver=lp.solver, step=step))
        if lp.feasible is None:
            undecided.append(Tx)
        return lp

    while True:
        if len(hist) >= max_lps:
            status = "lp_budget"
            break
        if time.perf_counter() - t0 >= time_budget:
            status = "time_budget"
            break
        width = T_hi - lo
        lp = solve(T_try, step)
        if lp.feasible:
            T_hi, lp_hi = T_try, lp
            if not lo_known and T_hi > rb:            # no infeasible T yet: step down, twice as far each time
                down *= 2
                step, T_try = "extend", max(rb, T_hi - down)
                continue
        else:                                         # infeasible, or undecided (counted as not feasible)
            lo, lo_known = T_try, True
            if lp.miss is not None:                   # an undecided miss (between the thresholds) still measures
                misses[T_try] = lp.miss
        if T_hi - lo <= tol_T:
            break
        stalls = stalls + 1 if step in ("secant", "nudge", "check") and 2 * (T_hi - lo) > width else 0
        landed = "secant-feasible" if (step == "secant" and lp.feasible) else step
        T_try, step = _next_T(misses, lo, T_hi, tol_T, stalls, slope * N if slope else None, landed)
    if status == "converged" and not lo_known:        # feasible down to the rigid-body bound: cannot happen
        status = "lp_budget"
    return ContinuousMinTime(t_min=N * T_hi, t_lo=N * lo, N=N, T_star=T_hi, T_search=T_search, t_grid=t_grid,
                             tol=tol, status=status, history=tuple(hist), undecided=tuple(undecided), lp=lp_hi,
                             wall_time=time.perf_counter() - t0)


def richardson(h, t) -> tuple[float, float]:
    """Limit and observed order from three values ``t(h)`` with ``t = t_inf + c h^p``.

    Parameters
    ----------
    h : sequence of 3 float
        Step sizes, decreasing (s).
    t : sequence of 3 float
        The values at those steps (s).

    Returns
    -------
    (t_inf, p) : (float, float)
        ``nan`` for both if the differences do not keep one sign (no
        asymptotic range) or ``p`` is not in (0.05, 10).
    """
    h1, h2, h3 = (float(x) for x in h)
    t1, t2, t3 = (float(x) for x in t)
    if not h1 > h2 > h3 > 0:
        raise ParameterError(f"h must be three decreasing positive steps, got {h}")
    d12, d23 = t1 - t2, t2 - t3
    if d12 == 0 or d23 == 0 or (d12 > 0) != (d23 > 0):
        return math.nan, math.nan
    ratio = d12 / d23

    def g(p):
        return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - ratio

    from scipy.optimize import brentq
    lo, hi = 0.05, 10.0
    if g(lo) * g(hi) > 0:
        return math.nan, math.nan
    p = brentq(g, lo, hi, xtol=1e-12)
    c = d23 / (h2 ** p - h3 ** p)
    return t3 - c * h3 ** p, p


#: Resolution (s) of the LP's feasibility boundary in ``t_f``: the band of undecided misses
#: (:data:`~workbook.partII.lp.solvers.MISS_FEASIBLE` to ``MISS_INFEASIBLE``) divided by the miss slope
#: (about 0.18 per second at T = 1 ms, natural Table I reading) is about 5e-7 s; differences of ``t*(N)``
#: below this are not read as convergence.
T_RESOLUTION = 1e-6


@dataclass(frozen=True)
class ConvergenceStudy:
    """``t*(N) = N T*`` for the ``N`` of several sample times, and its limit.

    Attributes
    ----------
    results : tuple of ContinuousMinTime
        One per sample time of the search, coarse to fine.
    extrapolations : tuple of (int, float, float, float)
        ``(i, t_inf, p, err)`` per triple ``results[i:i + 3]`` in the
        asymptotic range (both differences of one sign, above
        :data:`T_RESOLUTION`): the Richardson limit (s), the observed order,
        and ``err``, how far its prediction of the next finer ``t*`` is
        from the computed one (s; ``nan`` for the finest triple).
    t_limit : float
        The limit of the triple whose prediction of the next finer value
        was closest (a checked extrapolation), ``nan`` if none was checked.
    order : float
        Its observed order ``p``.
    """

    results: tuple
    extrapolations: tuple
    t_limit: float
    order: float

    @property
    def table(self) -> list[tuple]:
        """``(T_search, N, N T_search, t*(N), T*, bracket width)`` per row (s, -, s, s, s, s)."""
        return [(r.T_search, r.N, r.t_grid, r.t_min, r.T_star, r.width) for r in self.results]


def continuous_convergence(params: TwoMassParameters | None = None, Ts=(8e-3, 4e-3, 2e-3, 1e-3, 5e-4),
                           design: str = "nominal", tol: float = 2e-7, time_budget: float = 300.0,
                           **lp_options) -> ConvergenceStudy:
    """``t*(N)`` as ``T -> 0``: the search on ``N`` and the refinement on ``T`` at each sample time.

    Each search after the first starts from the previous one (``coarse_T``).
    The limit and the order come from the finest three values still in the
    asymptotic range (differences of one sign above :data:`T_RESOLUTION`):
    below it the values scatter at the LP's own resolution.

    Parameters
    ----------
    params : TwoMassParameters, optional
    Ts : sequence of float
        Sample times (s) of the searches, decreasing, at least 3.
    design : {"nominal", "robust"}
    tol : float
        Bracket width in ``t_f`` (s) of each refinement (default 2e-7 s,
        below the differences the order is read from).
    time_budget : float
        Wall time (s) of the whole study.
    **lp_options
        See :func:`continuous_min_time`.

    Returns
    -------
    ConvergenceStudy
    """
    t0 = time.perf_counter()
    Ts = [check_positive(T, "Ts") for T in Ts]
    if len(Ts) < 3 or any(b >= a for a, b in zip(Ts, Ts[1:])):
        raise ParameterError(f"Ts must be at least 3 decreasing sample times, got {Ts}")
    out, prev = [], None
    for T in Ts:
        left = time_budget - (time.perf_counter() - t0)
        if left <= 0:
            raise SolverError(f"time budget of {time_budget:g} s used up before T = {T} s")
        out.append(continuous_min_time(params, design=design, T=T, tol=tol, time_budget=left, coarse_T=prev,
                                       **lp_options))
        prev = T
    t = [r.t_min for r in out]
    h = [r.T_star for r in out]
    ext = []
    for i in range(len(out) - 2):
        d1, d2 = t[i] - t[i + 1], t[i + 1] - t[i + 2]
        if min(abs(d1), abs(d2)) > T_RESOLUTION and (d1 > 0) == (d2 > 0):
            lim, p = richardson(h[i:i + 3], t[i:i + 3])
            if math.isfinite(lim):
                c = (t[i + 1] - t[i + 2]) / (h[i + 1] ** p - h[i + 2] ** p)
                err = abs(lim + c * h[i + 3] ** p - t[i + 3]) if i + 3 < len(out) else math.nan
                ext.append((i, lim, p, err))
    checked = [e for e in ext if math.isfinite(e[3])]
    best = min(checked, key=lambda e: e[3]) if checked else (None, math.nan, math.nan, math.nan)
    return ConvergenceStudy(results=tuple(out), extrapolations=tuple(ext), t_limit=best[1], order=best[2])
