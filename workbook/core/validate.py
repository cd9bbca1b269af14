"""Input validation at the edge: clear errors naming the parameter and the allowed range.

Every public constructor and function validates its arguments once, with the
helpers here; inner functions take validated objects. Wrong types raise
:class:`~workbook.core.errors.ParameterTypeError` (a ``TypeError``), bad values
:class:`~workbook.core.errors.ParameterError` (a ``ValueError``). Nothing is
clipped silently.
"""
from __future__ import annotations

import math
from numbers import Real

import numpy as np

from .errors import ParameterError, ParameterTypeError

__all__ = ["check_positive", "check_range", "check_finite_array", "check_int", "check_names", "check_bool",
           "check_choice", "check_sequence", "check_callback", "check_size", "finite_result"]


def _as_real(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ParameterTypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    return value


def check_positive(value, name: str, allow_zero: bool = False) -> float:
    """Return ``value`` as float if it is finite and > 0 (>= 0 with ``allow_zero``).

    Parameters
    ----------
    value : real number
        The value to check (``bool`` is refused).
    name : str
        Parameter name used in the error message.
    allow_zero : bool
        Accept 0 as well.

    Returns
    -------
    float

    Raises
    ------
    ParameterTypeError
        If ``value`` is not a real number.
    ParameterError
        If it is not finite, negative, or 0 without ``allow_zero``.
    """
    v = _as_real(value, name)
    if v < 0 or (v == 0 and not allow_zero):
        rng = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {rng}, got {v}")
    return v


def check_range(value, name: str, lo: float, hi: float, *, lo_open=True, hi_open=True) -> float:
    """Return ``value`` as float if it lies in the interval between ``lo`` and ``hi``.

    Parameters
    ----------
    value : real number
        The value to check (``bool`` is refused).
    name : str
        Parameter name used in the error message.
    lo, hi : float
        Ends of the interval.
    lo_open, hi_open : bool
        Exclude the end (default: both ends excluded, ``(lo, hi)``).

    Returns
    -------
    float

    Raises
    ------
    ParameterTypeError
        If ``value`` is not a real number.
    ParameterError
        If it is not finite or lies outside the interval (the message shows it).
    """
    v = _as_real(value, name)
    bad = (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi)
    if bad:
        interval = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise ParameterError(f"{name} must lie in {interval}, got {v}")
    return v


def check_int(value, name: str, minimum: int = 1, maximum: int | None = None) -> int:
    """Return ``value`` as int if it is an integer >= ``minimum`` (and <= ``maximum``).

    Parameters
    ----------
    value : int or numpy integer
        The value to check (``bool`` and floats are refused).
    name : str
        Parameter name used in the error message.
    minimum : int
        Smallest allowed value.
    maximum : int, optional
        Largest allowed value (default: none).

    Returns
    -------
    int

    Raises
    ------
    ParameterTypeError
        If ``value`` is not an integer.
    ParameterError
        If it is below ``minimum`` or above ``maximum``.
    """
    rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum:,}]"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterTypeError(f"{name} must be an integer {rng}, got {type(value).__name__} {_short(value)}")
    if value < minimum or (maximum is not None and value > maximum):
        raise ParameterError(f"{name} must be an integer {rng}, got {_short(value)}")
    return int(value)


def _short(value) -> str:
    """``repr`` of ``value``, shortened (a 5000-digit integer is shown by its size)."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and abs(int(value)) >= 10 ** 15:
        digits = int(abs(int(value)).bit_length() * math.log10(2)) + 1
        return f"{float(value):.3e}" if digits < 300 else f"an integer of about {digits} digits"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_finite_array(value, name: str, shape: tuple | None = None) -> np.ndarray:
    """Return ``value`` as a float array; check its shape and that it is finite.

    Parameters
    ----------
    value : array_like
        Numbers (a scalar gives a 0-d array).
    name : str
        Parameter name used in the error message.
    shape : tuple of int, optional
        Required shape (default: any).

    Returns
    -------
    ndarray of float

    Raises
    ------
    ParameterTypeError
        If ``value`` cannot be converted to floats.
    ParameterError
        If the shape differs or an entry is NaN or inf.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{name} must be numeric, got {value!r}") from None
    if shape is not None and arr.shape != tuple(shape):
        raise ParameterError(f"{name} must have shape {tuple(shape)}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite (no NaN or inf), got {arr}")
    return arr


def check_names(values, known, name: str, min_count: int = 0) -> list:
    """Return ``values`` as a list if every entry is in ``known`` (keys such as clip or figure names).

    Parameters
    ----------
    values : sequence of str
        The names to check (a single ``str`` is refused: it is not iterated letter by letter).
    known : collection
        The allowed names (``in`` is used; a dict checks its keys).
    name : str
        Parameter name used in the error message.
    min_count : int
        Fewest names allowed (default 0).

    Returns
    -------
    list
        ``values`` in their order.

    Raises
    ------
    ParameterTypeError
        If ``values`` is a single string or not a sequence, or an entry is not a string.
    ParameterError
        If there are fewer than ``min_count`` names, listing every unknown entry and the allowed names.
    """
    values = check_sequence(values, name, min_count, example=f"[{next(iter(known), 'name')!r}]", what="names")
    wrong = [v for v in values if not isinstance(v, str)]
    if wrong:
        raise ParameterTypeError(f"{name} must be names (str) among {list(known)}, got {_short(wrong)}")
    unknown = [v for v in values if v not in known]
    if unknown:
        raise ParameterError(f"{name} must be one of {list(known)}, got unknown {unknown}")
    return values


def check_bool(value, name: str) -> bool:
    """Return ``value`` as bool if it is ``True`` or ``False`` (a truthy ``"no"`` or ``1`` is refused).

    Parameters
    ----------
    value : bool or numpy bool
        The value to check.
    name : str
        Parameter name used in the error message.

    Returns
    -------
    bool

    Raises
    ------
    ParameterTypeError
        If ``value`` is not a boolean.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterTypeError(f"{name} must be True or False, got {type(value).__name__} {_short(value)}")
    return bool(value)


def check_choice(value, choices, name: str):
    """Return ``value`` if it is one of ``choices`` (a name such as a design or a simulation kind).

    Parameters
    ----------
    value : object
        The value to check.
    choices : sequence
        The allowed values.
    name : str
        Parameter name used in the error message.

    Returns
    -------
    object
        ``value``.

    Raises
    ------
    ParameterTypeError
        If every choice is a string and ``value`` is not.
    ParameterError
        If ``value`` is not among ``choices``.
    """
    choices = tuple(choices)
    if all(isinstance(c, str) for c in choices) and not isinstance(value, str):
        raise ParameterTypeError(f"{name} must be one of {choices}, got {type(value).__name__} {_short(value)}")
    try:
        ok = value in choices
    except TypeError:               # an unhashable value against a dict's keys
        ok = False
    if not ok:
        raise ParameterError(f"{name} must be one of {choices}, got {_short(value)}")
    return value


def check_sequence(values, name: str, min_len: int = 1, example: str = "[...]", what: str = "items") -> list:
    """Return ``values`` as a list if it is a sequence (not a string or a mapping) of at least ``min_len`` items.

    Parameters
    ----------
    values : sequence
        A list, tuple, array or other iterable.
    name : str
        Parameter name used in the error message.
    min_len : int
        Fewest items allowed (default 1: an empty sequence, which would silently do nothing, is refused).
    example : str
        An example of a good value, for the message.
    what : str
        What the items are, for the message (e.g. ``"solver names"``).

    Returns
    -------
    list

    Raises
    ------
    ParameterTypeError
        If ``values`` is a string, bytes, a mapping or not iterable.
    ParameterError
        If it has fewer than ``min_len`` items.
    """
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__") or np.ndim(values) == 0 and \
            isinstance(values, np.ndarray):
        raise ParameterTypeError(f"{name} must be a sequence of {what} such as {example}, got {type(values).__name__} "
                                 f"{_short(values)}")
    out = list(values)
    if len(out) < min_len:
        need = "must not be empty (it would do nothing)" if min_len == 1 else f"must hold at least {min_len} {what}"
        raise ParameterError(f"{name} {need}, got {_short(out)}")
    return out


def check_callback(value, name: str, allow_bool: bool = True):
    """Return ``value`` if it is callable (or a bool with ``allow_bool``), e.g. a progress callback.

    Parameters
    ----------
    value : callable or bool
        The value to check.
    name : str
        Parameter name used in the error message.
    allow_bool : bool
        Also accept ``True`` / ``False``.

    Returns
    -------
    callable or bool

    Raises
    ------
    ParameterTypeError
        If ``value`` is neither callable nor (with ``allow_bool``) a bool.
    """
    if callable(value) or (allow_bool and isinstance(value, (bool, np.bool_))):
        return value
    what = "True, False or a callable" if allow_bool else "a callable"
    raise ParameterTypeError(f"{name} must be {what}, got {type(value).__name__} {_short(value)}")


def check_size(count, name: str, limit: float, *, bytes_each: float = 8.0, what: str = "points") -> int:
    """Refuse a computation of ``count`` items before it allocates them (memory and time budget).

    Parameters
    ----------
    count : int or float
        Number of items the computation would make (it may be huge or inf).
    name : str
        What sets the count (parameters and their values), for the message.
    limit : int or float
        Largest count allowed.
    bytes_each : float
        Memory per item (bytes), for the estimate in the message.
    what : str
        What is counted (e.g. ``"samples"``).

    Returns
    -------
    int
        ``count`` as int.

    Raises
    ------
    ParameterError
        If ``count`` is not finite or exceeds ``limit``; the message gives
        the count, the memory estimate and the limit.
    """
    count = float(count)
    if not count <= limit:
        mib = count * bytes_each / 2 ** 20
        raise ParameterError(f"{name} would need {count:.3g} {what} (about {mib:.3g} MiB), above the limit of "
                             f"{limit:,.0f} {what}: refused before allocating")
    return int(count)


def finite_result(func):
    """Decorator for closed-form formulas: a result that is not finite becomes a clear error.

    Valid inputs at the edge of the float range (e.g. ``5e-324`` or ``1e308``)
    can make a formula divide by zero or overflow; the caller then gets a
    :class:`~workbook.core.errors.ParameterError` naming the function and its
    arguments instead of ``inf``, ``nan`` or a ``ZeroDivisionError``.

    Parameters
    ----------
    func : callable
        Returns a float, a tuple of floats or a dataclass of floats.

    Returns
    -------
    callable
        The wrapped function.
    """
    import dataclasses
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            out = func(*args, **kwargs)
        except (ZeroDivisionError, OverflowError):
            out = math.nan
        values = (dataclasses.astuple(out) if dataclasses.is_dataclass(out) else
                  out if isinstance(out, tuple) else (out,))
        if not all(math.isfinite(float(v)) for v in values):
            shown = ", ".join([repr(a) for a in args] + [f"{k}={v!r}" for k, v in kwargs.items()])
            raise ParameterError(f"{func.__name__}({shown}): the values are outside the range where the "
                                 "result is representable (it would not be finite)")
        return out
    return wrapper
