"""The explorers' controls: a value is checked against its widget and refused, never clamped.

An ipywidgets slider clamps a value off its range silently, and a toggle
raises a traitlets error for an unknown option; the explorers check every
value here first and raise a :class:`~workbook.core.errors.ParameterError`
that names the control and its range.
"""
from __future__ import annotations

import math

import numpy as np

from ...core.errors import ParameterError

__all__ = ["check_on_control", "set_controls"]


def check_on_control(name: str, control, value) -> None:
    """Raise unless ``value`` is one the widget ``control`` can show as it is.

    Parameters
    ----------
    name : str
        The control's name, for the message.
    control : ipywidgets widget
        A slider (``min``/``max``, ``base`` for a log slider; a range slider
        takes a pair) or a selection widget (``options``).
    value : object
        The value to check.

    Raises
    ------
    ParameterError
        If ``value`` is not a finite number on the slider's range (both ends
        of a pair), or not one of the selection's options.
    """
    options = getattr(control, "options", None)
    if options is not None:
        allowed = [o[1] if isinstance(o, tuple) else o for o in options]
        if value not in allowed:
            raise ParameterError(f"{name} must be one of {allowed}, got {value!r}")
        return
    base = getattr(control, "base", None)
    lo, hi = (base ** control.min, base ** control.max) if base else (control.min, control.max)
    for v in value if isinstance(value, (tuple, list)) else (value,):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
            raise ParameterError(f"{name} must be a finite number, got {v!r}")
        tol = 1e-9 * max(abs(lo), abs(hi))      # a negative bound (x, v) needs an absolute tolerance
        if not lo - tol <= v <= hi + tol:
            raise ParameterError(f"{name} must lie on its slider, in [{lo:g}, {hi:g}], got {v}")


def set_controls(controls: dict, params: dict, check=check_on_control) -> None:
    """Check every value of ``params`` against its control, then set them all (nothing set on an error).

    Parameters
    ----------
    controls : dict of str to ipywidgets widget
        The explorer's controls by name.
    params : dict
        New values by control name.
    check : callable ``(name, control, value)``
        The check of one value (default :func:`check_on_control`); it raises
        :class:`~workbook.core.errors.ParameterError`.

    Raises
    ------
    ParameterError
        If a name is not a control, or a value fails its check.
    """
    unknown = set(params) - set(controls)
    if unknown:
        raise ParameterError(f"parameters must be among {sorted(controls)}, got {sorted(unknown)}")
    for name, value in params.items():
        check(name, controls[name], value)
    for name, value in params.items():
        controls[name].value = value
