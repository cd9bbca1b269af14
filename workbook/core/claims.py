"""Checks that teach: a number of ours beside an independent one, printed as one ``check:`` line.

A notebook keeps the checks a student learns from (the guards of the package
itself live in ``tests/``): a value we computed next to an independent value
(an analytic formula, a paper's number, a second method), shown as one line::

    check: ends of E_x — ours [0.271429, 0.7] m vs the numerical rest positions [0.271429, 0.7] m (agree: max |Δ| = 1.1e-16 ≤ 1e-08)

and failing loudly when it does not hold: :class:`ClaimError` (an
``AssertionError`` and a :class:`~workbook.core.errors.WorkbookError`, so a
notebook shows its one-line message and Run All stops there).
"""
from __future__ import annotations

import numpy as np

from .errors import WorkbookError

__all__ = ["ClaimError", "claim", "claim_within"]


class ClaimError(WorkbookError, AssertionError):
    """A check that does not hold: the message names both values, the tolerance and the worst element."""


def _values(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, dtype=float))


def _show(x, unit: str) -> str:
    """One value (``-0.3 m``), a short list (``[1, 2, 3] m``) or a summary (``12 values in [a, b] m``)."""
    if isinstance(x, (bool, np.bool_)):
        text = str(bool(x))
    elif np.ndim(x) == 0:
        text = f"{float(x):.6g}" if not isinstance(x, (int, np.integer)) else str(int(x))
    else:
        v = np.asarray(x).ravel()
        if v.dtype == bool:
            text = "[" + ", ".join(str(bool(b)) for b in v) + "]"
        elif v.size <= 4:
            text = "[" + ", ".join(f"{float(a):.6g}" for a in v) + "]"
        else:
            text = f"{v.size} values in [{float(np.min(v)):.4g}, {float(np.max(v)):.4g}]"
    return f"{text} {unit}".rstrip()


def _agreement(a, b, diff, allowed, atol, rtol) -> str:
    """``agree exactly``, ``agree: |Δ| = 3e-12 ≤ 1e-08``, ``agree: relative |Δ| = 0.012 ≤ 0.03`` (or per element)."""
    many = "max " if a.size > 1 else ""
    if float(diff.max()) == 0.0:
        return "agree exactly"
    if not np.any(atol) and np.ptp(np.broadcast_to(rtol, a.shape)) == 0.0:
        rel = float(np.max(np.where(diff > 0, diff / np.where(b != 0, np.abs(b), 1.0), 0.0)))
        return f"agree: {many}relative |Δ| = {rel:.2g} ≤ {float(np.max(rtol)):.2g}"
    if float(np.ptp(allowed)) == 0.0:
        return f"agree: {many}|Δ| = {float(diff.max()):.2g} ≤ {float(allowed.flat[0]):.2g}"
    return f"agree: max |Δ| = {float(diff.max()):.2g}, each within its tolerance"


def claim(what: str, ours, reference, source: str, rtol=0.0, atol=0.0, unit: str = "") -> None:
    """Print ``check: <what> — ours <value> vs <source> <value> (<agreement>)``; raise if they disagree.

    ``ours`` agrees with ``reference`` where ``|ours - reference| <= atol +
    rtol * |reference|`` (element by element, as :func:`numpy.isclose`); with
    both tolerances 0 (the default) they must be equal, so booleans and counts
    compare exactly.

    Parameters
    ----------
    what : str
        The quantity, in words (with what it is computed for).
    ours : float, bool or array_like
        Our value (the package's, or the lesson's formula).
    reference : float, bool or array_like
        The independent value, broadcast against ``ours``.
    source : str
        Where the independent value comes from (a formula, a paper, a second method).
    rtol : float or array_like
        Relative tolerance, >= 0 (may differ per element).
    atol : float or array_like
        Absolute tolerance, >= 0 (may differ per element).
    unit : str
        Unit written after both values (e.g. ``"m/s"``).

    Raises
    ------
    ClaimError
        If some element disagrees (or is not finite); the message names the worst one.
    """
    a, b = np.broadcast_arrays(_values(ours), _values(reference))
    diff = np.abs(a - b)
    allowed = np.broadcast_to(np.asarray(atol, dtype=float) + np.asarray(rtol, dtype=float) * np.abs(b), a.shape)
    ok = np.isfinite(diff) & (diff <= allowed)
    worst = int(np.argmax(np.where(np.isfinite(diff), diff - allowed, np.inf)))
    head = f"{what} — ours {_show(ours, unit)} vs {source} {_show(reference, unit)}"
    if not ok.all():
        where = f" (worst: element {worst}, ours {a.flat[worst]:.6g} vs {b.flat[worst]:.6g})" if a.size > 1 else ""
        raise ClaimError(f"check failed: {head}: |Δ| = {diff.flat[worst]:.2g} > {allowed.flat[worst]:.2g}{where}")
    print(f"check: {head} ({_agreement(a, b, diff, allowed, atol, rtol)})")


def claim_within(what: str, ours, lo, hi, source: str, unit: str = "") -> None:
    """Print ``check: <what> — ours <value> vs <source> <bounds> (inside)``; raise if outside the bounds.

    Parameters
    ----------
    what : str
        The quantity, in words.
    ours : float or array_like
        Our value(s); every element must satisfy ``lo <= ours <= hi``.
    lo : float or array_like, optional
        Lower bound (``None``: none); may differ per element.
    hi : float or array_like, optional
        Upper bound (``None``: none); may differ per element.
    source : str
        Where the bounds come from (a derivation, a paper's number).
    unit : str
        Unit written after the values.

    Raises
    ------
    ClaimError
        If an element lies outside the bounds (or is not finite), or neither bound is given.
    """
    if lo is None and hi is None:
        raise ClaimError(f"check {what!r}: give a lower bound, an upper bound or both")
    v = _values(ours)
    low = np.broadcast_to(-np.inf if lo is None else _values(lo), v.shape)
    high = np.broadcast_to(np.inf if hi is None else _values(hi), v.shape)
    ok = np.isfinite(v) & (v >= low) & (v <= high)
    if lo is not None and hi is not None:
        bounds, relation, failure = f"[{_show(lo, '')}, {_show(hi, unit)}]", "inside", "outside the bounds"
    elif lo is not None:
        bounds, relation, failure = _show(lo, unit), "ours ≥ it", "below the bound"
    else:
        bounds, relation, failure = _show(hi, unit), "ours ≤ it", "above the bound"
    head = f"{what} — ours {_show(ours, unit)} vs {source} {bounds}"
    if not ok.all():
        bad = int(np.argmin(ok))
        where = f" (element {bad}: {v[bad]:.6g})" if v.size > 1 else ""
        raise ClaimError(f"check failed: {head}: {failure}{where}")
    if v.size > 1 and relation == "inside":
        relation = f"all {v.size} inside"
    print(f"check: {head} ({relation})")
