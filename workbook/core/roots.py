"""Root finding on a bracket, with errors a reader can act on.

Every root the package looks for on an interval (a threshold, a pulse amplitude,
an event time inside a step) goes through :func:`bracketed_root`. It checks what
Brent's method assumes, finite values of opposite sign at the two ends, and turns
every failure into one line of :class:`~workbook.core.errors.ParameterError` (no
root in the interval: the inputs admit none) or
:class:`~workbook.core.errors.NumericalError` (a non-finite value, or no
convergence within the iteration budget), each naming the quantity sought, the
interval and the values found, never a bare scipy traceback.

Brent's method is deterministic: the same function values give the same root on
every machine, so a root is as machine-independent as the function it solves.
"""
from __future__ import annotations

import math
from typing import Callable

from .errors import NumericalError, ParameterError

__all__ = ["bracketed_root"]


def bracketed_root(f: Callable[[float], float], lo: float, hi: float, *, what: str,
                   xtol: float = 2e-12, rtol: float = 8.9e-16, maxiter: int = 200) -> float:
    """Root of ``f`` between ``lo`` and ``hi`` by Brent's method.

    Parameters
    ----------
    f : callable
        ``f(x) -> float``; must change sign between ``lo`` and ``hi``.
    lo, hi : float
        The bracket, ``lo < hi``.
    what : str
        What the root is, with the inputs that define it (it starts every error
        message, e.g. ``"noise threshold for rate_per_s = 1.0"``).
    xtol, rtol : float
        Absolute and relative tolerance on the root (see :func:`scipy.optimize.brentq`).
    maxiter : int
        Iteration budget.

    Returns
    -------
    float
        The root (``lo`` or ``hi`` if ``f`` is exactly 0 there).

    Raises
    ------
    ParameterError
        ``f`` has the same sign at both ends: no root in the interval.
    NumericalError
        ``f`` is not finite at an end or during the search, or Brent's method did
        not converge within ``maxiter`` iterations.
    """
    from scipy.optimize import brentq
    lo, hi = float(lo), float(hi)
    if not lo < hi:
        raise ParameterError(f"{what}: the bracket must satisfy lo < hi, got [{lo:.6g}, {hi:.6g}]")
    f_lo, f_hi = float(f(lo)), float(f(hi))
    for x, fx in ((lo, f_lo), (hi, f_hi)):
        if not math.isfinite(fx):
            raise NumericalError(f"{what}: the function is {fx} at x = {x:.6g} (bracket [{lo:.6g}, {hi:.6g}])")
    if f_lo == 0.0:
        return lo
    if f_hi == 0.0:
        return hi
    if (f_lo > 0) == (f_hi > 0):
        raise ParameterError(f"{what}: no root in [{lo:.6g}, {hi:.6g}] (the function is {f_lo:.6g} and "
                             f"{f_hi:.6g} at the ends)")

    def checked(x):
        fx = float(f(x))
        if not math.isfinite(fx):
            raise NumericalError(f"{what}: the function is {fx} at x = {x:.6g} (bracket [{lo:.6g}, {hi:.6g}])")
        return fx

    try:
        return float(brentq(checked, lo, hi, xtol=xtol, rtol=rtol, maxiter=maxiter))
    except RuntimeError as exc:          # no convergence within maxiter
        raise NumericalError(f"{what}: Brent's method did not converge in [{lo:.6g}, {hi:.6g}] "
                             f"within {maxiter} iterations ({exc})") from None
