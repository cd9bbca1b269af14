"""Axis limits that snap to round values and settle (the explorers' blitting helper)."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["nice_step", "sticky_limits"]


def nice_step(x: float) -> float:
    """Smallest of 1, 2, 2.5, 5 x 10^k that is >= x (x > 0).

    Parameters
    ----------
    x : float
        A step, > 0 (not checked).

    Returns
    -------
    float
        The round step (up to a relative tolerance of 1e-12).
    """
    k = 10.0 ** math.floor(math.log10(x))
    return next(m * k for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * k >= x * (1 - 1e-12))


def sticky_limits(values, current=None, ticks: int = 6):
    """Axis limits on round values around ``values``; ``current`` kept while it still fits.

    ``current`` stays if it contains every value and the values span at least
    a third of it. Otherwise the new limits also cover ``current`` when that
    keeps the same one-third rule, so moving a slider back and forth settles
    on limits that fit both ends and the axes stop being redrawn.

    Parameters
    ----------
    values : array_like
        The data (non-finite entries are ignored; none left gives ``[-1, 1]``).
    current : tuple of float, optional
        The axes' present limits ``(lo, hi)``.
    ticks : int
        About how many tick intervals the limits span.

    Returns
    -------
    tuple of float
        ``current`` itself, or new limits ``(lo, hi)`` padded by 5 % and
        rounded outwards to a multiple of :func:`nice_step`.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    lo, hi = (float(v.min()), float(v.max())) if v.size else (-1.0, 1.0)
    span = hi - lo if hi > lo else max(abs(hi), 1e-3)
    if current is not None:
        if current[0] <= lo and hi <= current[1] and current[1] - current[0] <= 3 * span:
            return current
        ulo, uhi = min(lo, current[0]), max(hi, current[1])
        if uhi - ulo <= 3 * span:
            lo, hi = ulo, uhi
    pad = 0.05 * (hi - lo if hi > lo else span)
    lo, hi = lo - pad, hi + pad
    step = nice_step((hi - lo) / ticks)
    return (math.floor(lo / step) * step, math.ceil(hi / step) * step)

