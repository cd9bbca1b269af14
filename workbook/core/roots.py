"""Root finding on a bracket, with errors a reader can act on.

Every root the package looks for on an interval (a threshold, a pulse amplitude,
an event time inside a step) goes through :func:`bracketed_root`. It checks what
both of its methods assume, finite values of opposite sign at the two ends, and
turns every failure into one line of :class:`~workbook.core.errors.ParameterError`
(no root in the interval: the inputs admit none) or
:class:`~workbook.core.errors.NumericalError` (a non-finite value, or no
convergence within the iteration budget), each naming the quantity sought, the
interval and the values found, never a bare scipy traceback.

Two methods: Brent's (``method="brent"``, scipy's, the default: few function
evaluations) and a bisection written here (``method="bisection"``: plain
``+ - *`` on doubles and comparisons, so that a C twin of the same loop, e.g.
the exported pulse feedback of :mod:`workbook.lab.export_c`, gives the same
root bit for bit). Both are deterministic: the same function values give the
same root on every machine, so a root is as machine-independent as the
function it solves.
"""
from __future__ import annotations

import math
from typing import Callable

from .errors import NumericalError, ParameterError
from .validate import check_choice, check_int

__all__ = ["bracketed_root"]

#: The methods of :func:`bracketed_root`.
METHODS = ("brent", "bisection")


def bracketed_root(f: Callable[[float], float], lo: float, hi: float, *, what: str,
                   xtol: float = 2e-12, rtol: float = 8.9e-16, maxiter: int = 200,
                   method: str = "brent") -> float:
    """Root of ``f`` between ``lo`` and ``hi`` by Brent's method or by bisection.

    Both methods first evaluate ``f`` at ``lo`` and ``hi`` (returning that end if
    ``f`` is exactly 0 there) and check that the values are finite and of opposite
    signs.

    ``method="bisection"`` then repeats, on the bracket ``[a, b]`` (first
    ``[lo, hi]``): stop if ``b - a <= xtol``, or if the midpoint
    ``m = a + 0.5 * (b - a)`` is not strictly between ``a`` and ``b`` (two
    adjacent doubles); return ``m`` if ``f(m) == 0``; else keep the half where
    the sign changes (``[m, b]`` if ``f(m)`` has the sign of ``f(a)``, else
    ``[a, m]``). It returns the upper end ``b`` of the last bracket: ``f(b)``
    has the sign of ``f(hi)`` and the root is within ``xtol`` below it. Each
    step evaluates ``f`` once; ``maxiter`` is the number of steps allowed
    (``ceil(log2((hi - lo) / xtol))`` are needed: 40 for ``xtol`` a
    ``1e-12``-th of the bracket).

    Parameters
    ----------
    f : callable
        ``f(x) -> float``; must change sign between ``lo`` and ``hi``.
    lo, hi : float
        The bracket, ``lo < hi`` (and, for the bisection, ``hi - lo`` finite).
    what : str
        What the root is, with the inputs that define it (it starts every error
        message, e.g. ``"noise threshold for rate_per_s = 1.0"``).
    xtol : float
        Absolute tolerance on the root: Brent's (see :func:`scipy.optimize.brentq`),
        or the largest width of the bisection's last bracket.
    rtol : float
        Relative tolerance of Brent's method (see :func:`scipy.optimize.brentq`);
        the bisection does not use it.
    maxiter : int
        Iteration budget (for the bisection, evaluations of ``f`` after the two ends, >= 0).
    method : {"brent", "bisection"}
        Brent's method (scipy's ``brentq``) or the bisection described above.

    Returns
    -------
    float
        The root (``lo`` or ``hi`` if ``f`` is exactly 0 there; for the
        bisection the upper end of its last bracket, or a midpoint where ``f``
        is exactly 0).

    Raises
    ------
    ParameterError
        ``lo < hi`` does not hold, ``f`` has the same sign at both ends (no root
        in the interval), ``method`` is unknown, or (bisection) ``hi - lo`` is
        not finite, ``xtol`` is negative or NaN, or ``maxiter`` is negative.
    ParameterTypeError
        ``method`` is not a string or (bisection) ``maxiter`` not an integer.
    NumericalError
        ``f`` is not finite at an end or during the search, or the method did
        not converge within ``maxiter`` iterations.
    """
    check_choice(method, METHODS, "method")
    lo, hi = float(lo), float(hi)
    if not lo < hi:
        raise ParameterError(f"{what}: the bracket must satisfy lo < hi, got [{lo:.6g}, {hi:.6g}]")

    def checked(x):
        fx = float(f(x))
        if not math.isfinite(fx):
            raise NumericalError(f"{what}: the function is {fx} at x = {x:.6g} (bracket [{lo:.6g}, {hi:.6g}])")
        return fx

    f_lo, f_hi = checked(lo), checked(hi)
    if f_lo == 0.0:
        return lo
    if f_hi == 0.0:
        return hi
    if (f_lo > 0) == (f_hi > 0):
        raise ParameterError(f"{what}: no root in [{lo:.6g}, {hi:.6g}] (the function is {f_lo:.6g} and "
                             f"{f_hi:.6g} at the ends)")
    if method == "bisection":
        return _bisection(checked, lo, hi, f_lo, what, float(xtol), check_int(maxiter, "maxiter", 0))
    from scipy.optimize import brentq
    try:
        return float(brentq(checked, lo, hi, xtol=xtol, rtol=rtol, maxiter=maxiter))
    except RuntimeError as exc:          # no convergence within maxiter
        raise NumericalError(f"{what}: Brent's method did not converge in [{lo:.6g}, {hi:.6g}] "
                             f"within {maxiter} iterations ({exc})") from None


def _bisection(checked, lo: float, hi: float, f_lo: float, what: str, xtol: float, maxiter: int) -> float:
    """The bisection of :func:`bracketed_root` from a checked bracket (``f(lo)``, ``f(hi)`` finite, signs differ)."""
    if not math.isfinite(hi - lo):
        raise ParameterError(f"{what}: the bisection needs a finite bracket width hi - lo, got "
                             f"[{lo:.6g}, {hi:.6g}]")
    if not xtol >= 0:
        raise ParameterError(f"{what}: xtol must be >= 0 for the bisection, got {xtol}")
    a, b, f_a, steps = lo, hi, f_lo, 0
    while b - a > xtol:
        m = a + 0.5 * (b - a)
        if not a < m < b:                # a and b are adjacent doubles: the bracket cannot shrink
            break
        if steps == maxiter:
            raise NumericalError(f"{what}: the bisection did not reach xtol = {xtol:.6g} in [{lo:.6g}, {hi:.6g}] "
                                 f"within maxiter = {maxiter} iterations (bracket [{a:.17g}, {b:.17g}] left)")
        steps += 1
        f_m = checked(m)
        if f_m == 0.0:
            return m
        if (f_m > 0) == (f_a > 0):
            a, f_a = m, f_m
        else:
            b = m
    return b
