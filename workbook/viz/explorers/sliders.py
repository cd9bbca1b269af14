"""The explorers' controls: a value is checked against its widget and refused, never clamped.

An ipywidgets slider clamps a value off its range silently, and a toggle
raises a traitlets error for an unknown option; the explorers check every
value here first and raise a :class:`~workbook.core.errors.ParameterError`
that names the control and its range. Their widgets are made with
:func:`strict_control`, so a value assigned to a widget directly
(``explorer.sliders["alpha"].value = 5.0``) goes through the same check.
"""
from __future__ import annotations

import math

import numpy as np

from ...core.errors import ParameterError

__all__ = ["check_on_control", "set_controls", "strict_control"]

_STRICT_CLASSES: dict = {}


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
        _check_option(name, options, value)
        return
    base = getattr(control, "base", None)
    lo, hi = (base ** control.min, base ** control.max) if base else (control.min, control.max)
    pair = isinstance(control.value, tuple)        # a range slider takes (low, high)
    if pair != isinstance(value, (tuple, list)) or (pair and len(value) != 2):
        shape = "a pair (low, high)" if pair else "one number"
        raise ParameterError(f"{name} must be {shape} on its slider [{lo:g}, {hi:g}], got {value!r}")
    for v in value if pair else (value,):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
            raise ParameterError(f"{name} must be a finite number, got {v!r}")
        tol = 1e-9 * max(abs(lo), abs(hi))      # a negative bound (x, v) needs an absolute tolerance
        if not lo - tol <= v <= hi + tol:
            raise ParameterError(f"{name} must lie on its slider, in [{lo:g}, {hi:g}], got {v}")
    if pair and value[0] > value[1]:
        raise ParameterError(f"{name} must satisfy low <= high (D_min <= D_max), got {tuple(value)}")


def _check_option(name: str, options, value) -> None:
    """Raise unless ``value`` is one of a selection widget's ``options`` (labels with values, or values)."""
    allowed = [o[1] if isinstance(o, tuple) else o for o in options]
    try:
        known = value in allowed
    except (TypeError, ValueError):          # e.g. an array compared with the options
        known = False
    if not known:
        raise ParameterError(f"{name} must be one of {allowed}, got {value!r}")


def strict_control(cls, name: str, **kwargs):
    """An ipywidgets control of class ``cls`` that refuses a value :func:`check_on_control` refuses.

    Assigning ``control.value`` directly (not only through an explorer's
    ``set``) raises :class:`~workbook.core.errors.ParameterError` instead of
    clamping the value or raising a traitlets error.

    Parameters
    ----------
    cls : type
        An ipywidgets slider, range slider or selection class (e.g. ``FloatSlider``).
    name : str
        The control's name in an error message.
    **kwargs
        The widget's arguments (``value``, ``min``, ``max``, ``options`` ...).

    Returns
    -------
    ipywidgets widget
        An instance of a subclass of ``cls``.

    Raises
    ------
    ParameterError
        If ``kwargs["value"]`` is not one the control can show.
    """
    strict = _STRICT_CLASSES.get(cls)
    if strict is None:
        from traitlets import validate

        def _validate_value(self, proposal):
            check_on_control(self.control_name, self, proposal["value"])
            return cls._validate_value(self, proposal)

        def __init__(self, control_name="value", **kw):
            self.control_name = control_name
            cls.__init__(self, **kw)

        def __setattr__(self, key, value):          # the value as given, before traitlets coerces it
            if key == "value":
                check_on_control(self.control_name, self, value)
            cls.__setattr__(self, key, value)

        strict = _STRICT_CLASSES[cls] = type(cls.__name__, (cls,), {
            "__init__": __init__, "__setattr__": __setattr__,
            "_validate_value": validate("value")(_validate_value),
            "__doc__": f"{cls.__name__} whose value is checked by check_on_control (refused, never clamped)."})
    return strict(control_name=name, **kwargs)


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
