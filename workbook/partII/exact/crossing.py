"""Event location and extrema on the closed-form flows of :mod:`workbook.partII.exact.modal`.

Every event of the stick-slip motion is the zero of an affine function of
the state, ``g(x) = r . x + r0`` (Part II, friction law (2)): ``omega1 = 0``
ends a slip, ``|u_sum| = fs`` ends a stick. Along a mode ``g(x(tau))`` is a
closed-form sum of exponentials (:meth:`ModalFlow.functional`), so it is
bracketed on a sub-grid of 1/16 of the oscillation period and located with
Brent's method to machine precision. A start exactly at ``g = 0`` moving
away from zero (the state just after an event) is not an event: no
re-triggering.
"""
from __future__ import annotations

import importlib
import math

import numpy as np

from ...core.errors import SimulationError

__all__ = ["first_crossing", "n_sub", "segment_minimum"]

#: Sub-intervals per period of the free oscillation for bracketing.
PER_PERIOD = 16


def n_sub(h: float, period: float) -> int:
    """Number of bracketing sub-intervals of a step.

    Parameters
    ----------
    h : float
        Length of the step (s).
    period : float
        Period of the free oscillation (s).

    Returns
    -------
    int
        ``ceil(h / (period / 16))``, at least 1.
    """
    return max(1, int(math.ceil(h / (period / PER_PERIOD))))


def _values(fun, xs) -> list:
    """Values (Python floats) of the affine functional ``fun = (r, r0)`` at the columns of ``xs``."""
    (r0, r1, r2, r3), c = fun
    if xs.shape[1] <= 4:        # the usual step: plain floats are faster than numpy
        return [r0 * a + r1 * b + r2 * d + r3 * e + c for a, b, d, e in zip(*xs.tolist())]
    return (r0 * xs[0] + r1 * xs[1] + r2 * xs[2] + r3 * xs[3] + c).tolist()


def import_root_finder() -> None:
    """Import the event locator's root finder now (scipy.optimize, 0.2-1.5 s): it is otherwise
    imported at the first event located, which in a real-time loop is the middle of a run."""
    importlib.import_module("scipy.optimize")


def _brent(f, a: float, b: float, xtol: float, what: str) -> float:
    """Brent's method on a bracket already checked for a sign change (the simulator's inner loop: no re-check);
    a failure to converge is a :class:`SimulationError` naming the step, not a scipy traceback."""
    from scipy.optimize import brentq      # imported at the first event located, not with the plant
    try:
        return brentq(f, a, b, xtol=xtol, rtol=8.9e-16)
    except (RuntimeError, ValueError) as exc:
        raise SimulationError(f"could not locate {what} inside the step [{a:.9g}, {b:.9g}] s: {exc}") from None


def _root(f, a: float, b: float):
    """Root of ``f`` in ``[a, b]``; ``None`` if ``f`` (evaluated exactly) keeps its sign."""
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):
        return None
    return _brent(f, a, b, 1e-18, "an event time")


class _Exact:
    """``g`` and ``dg/dtau`` of one segment as exact functions of ``tau``, built on first use."""

    def __init__(self, flow, x0, b, g, dg):
        self.args = flow, x0, b, g, dg
        self._g = self._dg = None

    def g(self, tau):
        if self._g is None:
            flow, x0, b, g, _ = self.args
            self._g = flow.functional(np.asarray(g[0], dtype=float), g[1], x0, b)
        return self._g(tau)

    def dg(self, tau):
        if self._dg is None:
            flow, x0, b, _, dg = self.args
            self._dg = flow.functional(np.asarray(dg[0], dtype=float), dg[1], x0, b)
        return self._dg(tau)


def _cell(ex, a, b, ga, gb, da):
    """Crossing in one bracketing cell ``[a, b]``; ``(found, tau)`` (see :func:`first_crossing`)."""
    if gb < 0:
        if ga > 0:
            r = _root(ex.g, a, b)
            return True, (b if r is None else r)
        lo = a                       # ga == 0 (start of a segment after an event): bracket the dip
        if da > 0:                   # rises first, then falls: from its maximum
            lo = _root(ex.dg, a, b)
            if lo is None:
                return False, None
        r = _root(ex.g, lo, b) if ex.g(lo) > 0 else None
        return True, (b if r is None else r)
    # both ends >= 0: a dip below zero in between has dg < 0 at a and > 0 at b
    tm = _root(ex.dg, a, b)
    if tm is not None and ex.g(tm) < 0:
        r = _root(ex.g, a, tm) if ga > 0 else None
        return True, (tm if r is None else r)
    return False, None


def first_crossing(flow, x0, b: float, h: float, xs, g, dg):
    """First ``tau`` in ``[0, h]`` where ``g(x(tau))`` becomes negative, else ``None``.

    Parameters
    ----------
    flow : ModalFlow
        Flow of the current mode.
    x0 : ndarray, shape (4,)
        State at ``tau = 0``, with ``g(x0) >= 0``.
    b : float
        Drive of the mode (N m).
    h : float
        Length of the step (s).
    xs : ndarray, shape (4, n + 1)
        States at ``tau = j h / n`` (the bracketing grid).
    g, dg : tuple (4 floats, float)
        ``g`` and its time derivative as affine functionals ``(r, r0)`` of the
        state: ``g(x) = r . x + r0``.

    Returns
    -------
    float or None
        The event time since the start (s). A start exactly at ``g = 0``
        with ``dg > 0`` is not an event (no re-triggering).
    """
    gv, dv = _values(g, xs), _values(dg, xs)
    if gv[0] == 0.0 and dv[0] < 0:
        return 0.0
    cand = [j for j in range(len(gv) - 1) if gv[j + 1] < 0 or dv[j] < 0 < dv[j + 1]]
    if not cand:
        return None
    taus = np.linspace(0.0, h, xs.shape[1])
    ex = _Exact(flow, x0, b, g, dg)
    for j in cand:
        found, tau = _cell(ex, float(taus[j]), float(taus[j + 1]), gv[j], gv[j + 1], dv[j])
        if found:
            return tau
    return None


def _grid_points(lo, hi, period):
    """Sub-grids of ``[lo_i, hi_i]``: ``(segment index, tau)`` of every point."""
    n = np.maximum(2, np.ceil((hi - lo) / (period / PER_PERIOD)).astype(int) + 1)
    seg = np.repeat(np.arange(len(lo)), n)
    start = np.repeat(np.cumsum(n) - n, n)
    j = np.arange(len(seg)) - start
    tau = lo[seg] + (hi - lo)[seg] * (j / (n[seg] - 1))
    return seg, tau


def segment_minimum(pf, x0, b, mode, lo, hi, t_start):
    """Minimum of ``omega1`` over segments, exact between grid points.

    Parameters
    ----------
    pf : PlantFlows
        Flows of the plant.
    x0 : ndarray, shape (4, m)
        Start states of the segments.
    b : ndarray, shape (m,)
        Drives (N m).
    mode : ndarray of int, shape (m,)
        Modes.
    lo, hi : ndarray, shape (m,)
        Time window inside each segment, since its start (s), ``lo <= hi``.
    t_start : ndarray, shape (m,)
        Start times of the segments (s).

    Returns
    -------
    tuple (float, float)
        ``(omega1_min rad/s, time s)``; ``(inf, nan)`` without segments.
    """
    if len(lo) == 0:
        return math.inf, math.nan
    k, tau = _grid_points(lo, hi, pf.period)
    vals = np.zeros(len(tau))
    curv = np.zeros(len(lo))
    slip = mode != 0
    if slip.any():
        flow = pf.by_mode[1]
        ps = slip[k]
        vals[ps] = flow.states(x0[:, k[ps]], b[k[ps]], tau[ps])[2]
        curv[slip] = flow.omega1_curvature(x0[:, slip], b[slip], hi[slip])
    i = int(np.argmin(vals))
    best = (float(vals[i]), float(t_start[k[i]] + tau[i]))
    # cells whose minimum can lie below the grid minimum: |omega1''| h^2 / 8 bound
    same = k[1:] == k[:-1]
    dt = np.diff(tau)
    low = np.minimum(vals[1:], vals[:-1]) - curv[k[1:]] * dt * dt / 8
    for j in np.flatnonzero(same & (low < best[0]) & slip[k[1:]]):
        s = k[j]
        tm = _cell_minimum(pf, x0[:, s], float(b[s]), float(tau[j]), float(tau[j + 1]))
        if tm is not None and tm[0] < best[0]:
            best = (tm[0], float(t_start[s] + tm[1]))
    return best


def _cell_minimum(pf, x0, b, a, c, n=8):
    """Lowest local minimum of ``omega1`` inside ``[a, c]`` (slip), or ``None``.

    ``d omega1/dt`` is sampled on ``n`` sub-cells; each sign change from
    negative to positive (or to exactly zero) is located by Brent's method.
    """
    flow = pf.by_mode[1]
    w = flow.functional(np.array([0.0, 0.0, 1.0, 0.0]), 0.0, x0, b)
    dw = flow.functional(pf.r_domega1, b * pf.inv_J1, x0, b)
    ts = np.linspace(a, c, n + 1)
    d = [dw(float(t)) for t in ts]
    best = None
    for j in range(n):
        if d[j] < 0 <= d[j + 1]:
            tm = float(ts[j + 1]) if d[j + 1] == 0 else _brent(dw, float(ts[j]), float(ts[j + 1]), 1e-16,
                                                                  "a minimum of omega1")
            v = w(tm)
            if best is None or v < best[0]:
                best = (v, tm)
    return best
