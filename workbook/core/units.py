"""The unit table: every unit a parameter file may use, and the unit the package computes in.

A parameter file states each value with its unit (``"T": {"value": 1, "unit": "ms"}``).
:func:`~workbook.core.params.load_parameters` converts it, through this table
and nowhere else, to the *package unit* of the parameter, so that ``1 ms`` is
read as ``0.001 s`` and ``57.3 deg`` as ``1.0001 rad``. A unit that is not in the
table, or that measures another quantity than the parameter (a length for a
time), is refused with the parameter's name and the units it accepts.

The table
---------
Each :data:`DIMENSIONS` entry is a physical quantity with its SI unit and the
spellings accepted for it, each with its factor to the SI unit::

    time          s       (ms, us, min)
    frequency     Hz      (kHz, MHz)            a sample rate, a natural frequency
    rate          1/s     (1/ms)                a damping, a gain per second
    angle         rad     (mrad, deg, rev)
    ...

Frequency (``Hz``, cycles per second) and rate (``1/s``) are kept apart on
purpose: a damping given in Hz is refused, not silently taken as ``1/s``.

The package computes in SI units, except the virtual linear axis of Part I,
which works in millimetres (:data:`UNIT_SYSTEMS` ``"axis_mm"``: lengths in mm,
velocities in mm/s, accelerations in mm/s^2).

The schemas
-----------
:data:`SCHEMAS` declares, for every shipped parameter set, the quantity, shape
and allowed range of each parameter. A parameter a file has and its schema does
not declare is converted to the unit system's unit of the quantity its unit
names; a file that matches no schema is read in SI units.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from .errors import ParameterError

__all__ = ["DIMENSIONS", "UNIT_SYSTEMS", "SCHEMAS", "Spec", "dimension_of", "package_unit", "conversion_factor",
           "normalise_unit", "accepted_units"]

_DEG = math.pi / 180.0

#: ``{quantity: (SI unit, {spelling: factor to the SI unit})}``: the one unit table of the package.
DIMENSIONS: dict[str, tuple[str, dict[str, float]]] = {
    "time": ("s", {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0}),
    "frequency": ("Hz", {"Hz": 1.0, "kHz": 1e3, "MHz": 1e6}),
    "rate": ("1/s", {"1/s": 1.0, "1/ms": 1e3}),
    "angle": ("rad", {"rad": 1.0, "mrad": 1e-3, "deg": _DEG, "rev": 2.0 * math.pi}),
    "angular velocity": ("rad/s", {"rad/s": 1.0, "mrad/s": 1e-3, "deg/s": _DEG, "rpm": 2.0 * math.pi / 60.0}),
    "length": ("m", {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6}),
    "velocity": ("m/s", {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3, "um/s": 1e-6}),
    "acceleration": ("m/s^2", {"m/s^2": 1.0, "cm/s^2": 1e-2, "mm/s^2": 1e-3}),
    "inertia": ("kg m^2", {"kg m^2": 1.0, "kg cm^2": 1e-4, "kg mm^2": 1e-6, "g cm^2": 1e-7, "g mm^2": 1e-9}),
    "torque": ("N m", {"N m": 1.0, "N cm": 1e-2, "N mm": 1e-3, "mN m": 1e-3, "uN m": 1e-6}),
    "torsional stiffness": ("N m/rad", {"N m/rad": 1.0, "mN m/rad": 1e-3, "N mm/rad": 1e-3, "N m/deg": 1.0 / _DEG}),
    "acceleration per torque": ("m/s^2 per N m", {"m/s^2 per N m": 1.0, "mm/s^2 per N m": 1e-3}),
    "dimensionless": ("-", {"-": 1.0, "1": 1.0, "%": 1e-2}),
    "samples": ("samples", {"samples": 1.0}),
}

#: The package unit of each quantity, per unit system (quantities not listed: their SI unit).
UNIT_SYSTEMS: dict[str, dict[str, str]] = {
    "SI": {},
    "axis_mm": {"length": "mm", "velocity": "mm/s", "acceleration": "mm/s^2",
                "acceleration per torque": "mm/s^2 per N m"},
}

# other spellings of the same unit (after the typographic normalisation of normalise_unit)
_ALIASES = {
    "sec": "s", "µs": "us", "μs": "us", "hz": "Hz", "khz": "kHz", "s^-1": "1/s", "µm": "um", "μm": "um",
    "degree": "deg", "degrees": "deg", "radian": "rad", "radians": "rad",
    "Nm": "N m", "mNm": "mN m", "Ncm": "N cm", "Nmm": "N mm", "Nm/rad": "N m/rad", "mNm/rad": "mN m/rad",
    "kgm^2": "kg m^2", "gcm^2": "g cm^2", "kg m2": "kg m^2", "g cm2": "g cm^2", "m/s2": "m/s^2",
    "mm/s2": "mm/s^2", "rad s^-1": "rad/s", "sample": "samples",
}

_BY_UNIT = {u: (dim, f) for dim, (_, table) in DIMENSIONS.items() for u, f in table.items()}


def normalise_unit(unit: str) -> str:
    """A unit spelling reduced to the table's form (``"kg·m²"`` -> ``"kg m^2"``, ``"Nm"`` -> ``"N m"``).

    Parameters
    ----------
    unit : str
        A unit as written in a file.

    Returns
    -------
    str
        The table's spelling (unknown units are returned normalised but unchanged otherwise).
    """
    u = unit.strip().replace("·", " ").replace("*", " ").replace("⋅", " ")
    u = u.replace("²", "^2").replace("³", "^3").replace("µ", "u").replace("μ", "u")
    u = re.sub(r"\s+", " ", u)
    u = re.sub(r"\s*/\s*", "/", u)
    return _ALIASES.get(u, u)


def dimension_of(unit: str) -> str | None:
    """The quantity a unit measures (``"ms"`` -> ``"time"``).

    Parameters
    ----------
    unit : str
        A unit spelling, e.g. ``"ms"`` or ``"g cm^2"``.

    Returns
    -------
    str or None
        A :data:`DIMENSIONS` key, or ``None`` for a unit not in the table.
    """
    hit = _BY_UNIT.get(normalise_unit(unit))
    return hit[0] if hit else None


def _known_dimension(dimension: str) -> str:
    """``dimension`` if it is a :data:`DIMENSIONS` key, else a :class:`ParameterError` naming the allowed ones."""
    if dimension not in DIMENSIONS:
        raise ParameterError(f"dimension must be one of {sorted(DIMENSIONS)}, got {dimension!r}")
    return dimension


def package_unit(dimension: str, system: str = "SI") -> str:
    """The unit the package computes a quantity in (``"length"`` -> ``"m"``, or ``"mm"`` for ``"axis_mm"``).

    Parameters
    ----------
    dimension : str
        A :data:`DIMENSIONS` key.
    system : str
        A :data:`UNIT_SYSTEMS` key: ``"SI"`` or the linear axis's ``"axis_mm"``.

    Returns
    -------
    str
        The unit's spelling in the table.
    """
    if system not in UNIT_SYSTEMS:
        raise ParameterError(f"system must be one of {sorted(UNIT_SYSTEMS)}, got {system!r}")
    return UNIT_SYSTEMS[system].get(dimension, DIMENSIONS[_known_dimension(dimension)][0])


def conversion_factor(unit: str, to: str) -> float:
    """Factor from ``unit`` to ``to``: ``value_to = f * value``.

    Parameters
    ----------
    unit, to : str
        Unit spellings of the table, of the same quantity.

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        If a unit is not in the table or the two measure different quantities.
    """
    for name, u in (("unit", unit), ("to", to)):
        if dimension_of(u) is None:
            raise ParameterError(f"{name} {u!r} is not in the unit table; accepted: {', '.join(accepted_units())}")
    a, b = _BY_UNIT[normalise_unit(unit)], _BY_UNIT[normalise_unit(to)]
    if a[0] != b[0]:
        raise ParameterError(f"cannot convert {unit!r} ({a[0]}) to {to!r} ({b[0]})")
    return a[1] / b[1]


def accepted_units(dimension: str | None = None) -> list[str]:
    """The spellings accepted for a quantity.

    Parameters
    ----------
    dimension : str, optional
        A :data:`DIMENSIONS` key; ``None`` for every unit of the table.

    Returns
    -------
    list of str
    """
    if dimension is None:
        return sorted(_BY_UNIT)
    return list(DIMENSIONS[_known_dimension(dimension)][1])


@dataclass(frozen=True)
class Spec:
    """What a parameter of a shipped set must be.

    Attributes
    ----------
    dimension : str or tuple of str
        The quantity (a :data:`DIMENSIONS` key); for a vector or a group of
        mixed quantities, one per entry, in order.
    shape : str
        ``"scalar"``, ``"vector"`` (a list of at least one number), ``"vector2"``
        (exactly two) or ``"group"`` (an object of named numbers).
    check : str
        ``"any"`` (finite), ``">0"``, ``">=0"``, ``"[0,1]"``, ``"int>=0"`` or ``"int>=1"``.
    """

    dimension: str | tuple
    shape: str = "scalar"
    check: str = ">0"


def _s(dim, shape="scalar", check=">0"):
    return Spec(dim, shape, check)


_T, _F, _R, _L, _V, _DL = "time", "frequency", "rate", "length", "velocity", "dimensionless"

#: ``{data set: (unit system, {parameter: Spec})}`` for the shipped parameter sets.
SCHEMAS: dict[str, tuple[str, dict[str, Spec]]] = {
    "two_mass": ("SI", {
        "J1": _s("inertia"), "J2": _s("inertia"), "k": _s("torsional stiffness"),
        "fc": _s("torque"), "fs": _s("torque"), "Umax": _s("torque"), "x_f": _s("angle"),
        "T": _s(_T), "T_realtime": _s(_T), "eps_velocity": _s("angular velocity", check=">=0"),
    }),
    "partI_numerical_example": ("SI", {
        "x0": _s((_L, _V), "vector2", "any"), "alphas": _s(_DL, "vector"), "beta": _s(_R),
        "sample_rate": _s(_F), "t_final": _s(_T), "damping": _s(_R, "group"),
        "v_stop_ideal": _s(_V), "v_stop_sampled": _s(_V), "x_deadband": _s(_L, check=">=0"),
        "v_deadband": _s(_V, check=">=0"), "settle_band": _s(_L),
    }),
    "linear_axis": ("axis_mm", {
        "gain": _s("acceleration per torque"), "D": _s(_R), "dt": _s(_T), "u_max": _s("torque"),
        "resolution": _s(_L, check=">=0"), "backlash": _s(_L, check=">=0"), "alpha": _s(_DL),
        "beta": _s(_R), "v0": _s(_V), "x0_list": _s(_L, "vector", "any"),
        "v_cross_paper": _s(_V, "vector", "any"), "motor_share": _s(_DL, check="[0,1]"), "f2": _s(_F),
        "zeta2": _s(_DL, check=">=0"), "coulomb_from": _s(_DL, check="int>=0"), "v_reg": _s(_V),
        "spread": _s((_DL, _DL, _L, _DL, _DL), "group", ">=0"), "x_deadband": _s(_L, check=">=0"),
        "v_stop": _s(_V, check=">=0"), "t_final": _s(_T), "holdoff": _s(_T, check=">=0"),
    }),
    "partI_studies": ("SI", {
        "u_max_mass": _s("acceleration"), "pulse_dampings": _s(_R, "vector"), "pulse_widths": _s(_T, "vector"),
        "sampling_rates": _s(_F, "vector"), "noise_sigmas": _s(_L, "vector", ">=0"),
        "noise_seeds": _s(_DL, "vector", "int>=0"), "remedies": _s((_L, "samples", _T, _T), "group", ">=0"),
        "comparison_t_final": _s(_T), "tuning_budget": _s(_DL, check="int>=1"),
        "tuning_seed": _s(_DL, check="int>=0"), "tuning_refine": _s(_DL, check="int>=0"), "axis_runs": _s(_DL, check="int>=1"),
        "axis_substeps": _s(_DL, check="int>=1"), "frf_record": _s(_T), "frf_segment": _s(_T),
        "frf_discard": _s(_T, check=">=0"), "frf_band": _s(_F, "vector2"), "frf_bit_time": _s(_T),
        "frf_amplitudes": _s("torque", "vector"), "frf_seed": _s(_DL, check="int>=0"),
        "frf_substeps": _s(_DL, check="int>=1"), "frf_bias_amplitudes": _s("torque", "vector"),
        "wear_reversal_fraction": _s(_DL, check="[0,1]"), "wear_fine_steps": _s(_DL, check="int>=1"),
    }),
}
