"""One loader for every parameter set: values with units and provenance, read as package data.

The parameter sets live in the package (``workbook/data/*.json``), so that an
installed wheel carries them; they are read with :mod:`importlib.resources`.
Each file holds, besides an optional ``"description"`` and free-form notes
(entries that are not objects with a ``"value"``), one entry per parameter::

    "J1": {"value": 1.35e-05, "unit": "kg m^2", "provenance": "Table I, first value; ..."}

A value is a number, a list of numbers, or an object of numbers (a group of
parameters that share a provenance; one unit for all, or one per entry as a list
or a comma-separated string).

Units are part of the value: every value is converted from the unit the file
states to the package's unit of that parameter through the one unit table,
:mod:`workbook.core.units` (``"T": {"value": 1, "unit": "ms"}`` is read as
``0.001`` s); a unit not in the table or of another quantity is refused. Duplicate
keys, non-finite values, huge integers, deep nesting, wrong shapes and values
outside a parameter's declared range are :class:`ParameterError` naming the
file and the parameter.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from .errors import ParameterError, ParameterTypeError

__all__ = ["Quantity", "ParameterSet", "DATASETS", "load_parameters"]

#: The parameter sets shipped with the package (file stems in ``workbook/data``).
DATASETS = ("partI_numerical_example", "linear_axis", "partI_studies", "two_mass")


@dataclass(frozen=True)
class Quantity:
    """One parameter: its value, its unit and where it comes from.

    Attributes
    ----------
    value : float, tuple of float or mapping of str to float
        The value (a group of parameters is a mapping).
    unit : str or tuple of str
        Its unit (``"-"`` for dimensionless; one per entry for a vector of
        mixed units).
    provenance : str
        Paper, section and equation, or "our assumption" with the reason.
    file_unit : str or tuple of str or None
        The unit the file stated (the value was converted from it to ``unit``).
    """

    value: object
    unit: str
    provenance: str
    file_unit: object = None


@dataclass(frozen=True)
class ParameterSet:
    """A validated parameter file: every entry as a :class:`Quantity`.

    Attributes
    ----------
    name : str
        Data-set name (file stem).
    description : str
        What the set describes.
    quantities : mapping of str to Quantity
        The parameters, in file order.
    notes : mapping of str to object
        Entries that are not parameters (e.g. the reading of Table I).
    """

    name: str
    description: str
    quantities: Mapping[str, Quantity]
    notes: Mapping[str, object] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Quantity:
        try:
            return self.quantities[key]
        except KeyError:
            raise ParameterError(f"parameter set {self.name!r} has no parameter {key!r}; "
                                 f"it has {list(self.quantities)}") from None

    def __contains__(self, key) -> bool:
        return key in self.quantities

    def value(self, key: str):
        """The value of parameter ``key`` (in its unit, see :meth:`unit`).

        Parameters
        ----------
        key : str
            Parameter name.

        Returns
        -------
        float, tuple of float or mapping of str to float

        Raises
        ------
        ParameterError
            If the set has no parameter ``key`` (the message lists those it has).
        """
        return self[key].value

    def unit(self, key: str) -> str:
        """The unit of parameter ``key``.

        Parameters
        ----------
        key : str
            Parameter name.

        Returns
        -------
        str or tuple of str
            ``"-"`` for dimensionless; one unit per entry for a vector of mixed units.
        """
        return self[key].unit

    def provenance(self, key: str) -> str:
        """Where parameter ``key`` comes from.

        Parameters
        ----------
        key : str
            Parameter name.

        Returns
        -------
        str
            Paper, section and equation, or "our assumption" with the reason.
        """
        return self[key].provenance

    def describe(self, keys=None, width: int = 100) -> str:
        """A plain-text table: name, value, unit, and the provenance wrapped at word boundaries.

        Parameters
        ----------
        keys : sequence of str, optional
            Parameters to list (default: all, in file order).
        width : int
            Line width in characters, >= 40.

        Returns
        -------
        str
            One line ``name = value unit`` per parameter, followed by its
            provenance indented by four spaces.
        """
        import textwrap
        if isinstance(width, bool) or not isinstance(width, int) or width < 40:
            raise ParameterError(f"width must be an integer >= 40, got {width!r}")
        keys = list(self.quantities) if keys is None else list(keys)
        lines = []
        for k in keys:
            q = self[k]
            unit = ", ".join(q.unit) if isinstance(q.unit, tuple) else q.unit
            val = dict(q.value) if isinstance(q.value, Mapping) else q.value
            head = f"{k} = {val} {unit}"
            lines.append(head)
            lines += textwrap.wrap(q.provenance, width=width, initial_indent="    ", subsequent_indent="    ")
        return "\n".join(lines)

    def rows(self) -> list[tuple[str, object, str, str]]:
        """``(name, value, unit, provenance)`` per parameter, for tables in the notebooks.

        Returns
        -------
        list of tuple
            One ``(name, value, unit, provenance)`` per parameter, in file order.
        """
        return [(k, q.value, q.unit, q.provenance) for k, q in self.quantities.items()]


#: Largest parameter file read (bytes); the shipped ones are a few kB.
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of JSON objects and lists accepted in a parameter file.
MAX_DEPTH = 8
#: Largest integer accepted (beyond it a float cannot hold it exactly).
MAX_INT = 2 ** 53


class _Huge:
    """A JSON integer too large to be a parameter (kept to name its key in the error)."""

    def __init__(self, text: str):
        self.digits = len(text.lstrip("-"))

    def __repr__(self):
        return f"an integer of {self.digits} digits"


class _Obj(dict):
    """A JSON object that remembers the keys it held more than once."""

    duplicates: tuple = ()


def _object(pairs):
    obj, dup = _Obj(), []
    for k, v in pairs:
        if k in obj:
            dup.append(k)
        obj[k] = v
    obj.duplicates = tuple(dup)
    return obj


def _int(text: str):
    return _Huge(text) if len(text.lstrip("-")) > 16 or abs(int(text)) > MAX_INT else int(text)


def _walk(node, where: str, depth: int = 0) -> None:
    """Refuse duplicate keys and too deep nesting anywhere in the file (naming where)."""
    if depth > MAX_DEPTH:
        raise ParameterError(f"{where}: nested deeper than {MAX_DEPTH} levels")
    if isinstance(node, _Obj):
        if node.duplicates:
            raise ParameterError(f"{where}: key {node.duplicates[0]!r} appears more than once "
                                 "(JSON would keep only the last one silently; remove the others)")
        for k, v in node.items():
            _walk(v, f"{where}.{k}" if depth else f"{where}: {k!r}", depth + 1)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _walk(v, f"{where}[{i}]", depth + 1)


def _read(source) -> tuple[str, str]:
    """``(name, text)`` of a data-set name or a JSON file path."""
    if isinstance(source, str) and source in DATASETS:
        res = resources.files("workbook").joinpath("data", f"{source}.json")
        return source, res.read_text(encoding="utf-8")
    if not isinstance(source, (str, Path)):
        raise ParameterTypeError(f"source must be a data-set name {DATASETS} or a path, "
                                 f"got {type(source).__name__}")
    p = Path(source)
    if not p.is_file():
        raise ParameterError(f"parameter file {str(source)!r} not found (the shipped data sets "
                             f"are {list(DATASETS)})")
    try:
        if p.stat().st_size > MAX_FILE_BYTES:
            raise ParameterError(f"parameter file {p.name} is larger than {MAX_FILE_BYTES} bytes "
                                 "(not a parameter file?)")
        return p.stem, p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"cannot read parameter file {p.name}: {exc}") from None


def _units_of(unit, n: int | None, where: str) -> list[str]:
    """The unit of each of ``n`` entries (``n = None``: a scalar) from a unit or a list of units."""
    if isinstance(unit, str) and "," in unit:
        unit = [u.strip() for u in unit.split(",")]
    if isinstance(unit, list):
        if not unit or not all(isinstance(u, str) and u.strip() for u in unit):
            raise ParameterError(f"{where} lacks a non-empty 'unit'")
        if n is None or len(unit) != n:
            raise ParameterError(f"{where} has {'one value' if n is None else f'{n} entries'} but "
                                 f"{len(unit)} units {unit}")
        return [u.strip() for u in unit]
    if not isinstance(unit, str) or not unit.strip():
        raise ParameterError(f"{where} lacks a non-empty 'unit'")
    return [unit.strip()] * (1 if n is None else n)


def _number(v, where: str):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(f"{where} must be a finite number, got {v!r}")
    return v


_CHECKS = {
    "any": (lambda v: True, "finite"),
    ">0": (lambda v: v > 0, "> 0"),
    ">=0": (lambda v: v >= 0, ">= 0"),
    "[0,1]": (lambda v: 0 <= v <= 1, "in [0, 1]"),
    "int>=0": (lambda v: v >= 0 and float(v).is_integer(), "an integer >= 0"),
    "int>=1": (lambda v: v >= 1 and float(v).is_integer(), "an integer >= 1"),
}


_SHAPE_TEXT = {"scalar": "a number", "vector": "a list of numbers", "vector2": "a list of two numbers",
               "group": "an object of named numbers"}


def _entries(raw, shape: str | None, where: str) -> tuple[list, str]:
    """``([(name or index or None, value), ...], kind)`` of a value, its shape checked against ``shape``."""
    if isinstance(raw, list):
        items, kind = list(enumerate(raw)), "vector"
    elif isinstance(raw, dict):
        items, kind = list(raw.items()), "group"
    else:
        items, kind = [(None, raw)], "scalar"
    if shape is not None and not (kind == shape or (shape == "vector2" and kind == "vector")):
        got = {"vector": "list", "group": "object"}.get(kind, type(raw).__name__)
        shown = str(dict(raw) if isinstance(raw, dict) else raw)[:60]
        raise ParameterError(f"{where} must be {_SHAPE_TEXT[shape]}, got {got} {shown}")
    if kind != "scalar" and not items:
        raise ParameterError(f"{where} must hold at least one number, got {raw!r}")
    if shape == "vector2" and len(items) != 2:
        raise ParameterError(f"{where} must be a list of two numbers, got {len(items)}")
    return items, kind



def _article(word: str) -> str:
    """``word`` with its indefinite article ("an angle", "a time")."""
    return ("an " if word[:1].lower() in "aeiou" else "a ") + word

def _one(v, unit: str, want: str | None, system: str, check: str, at: str):
    """One number in the package unit: ``(value, package unit)``, its unit and range checked."""
    from . import units as U
    if isinstance(v, (list, dict)):
        raise ParameterError(f"{at} must be a number, got a nested {'list' if isinstance(v, list) else 'object'} "
                             "(wrong shape)")
    _number(v, at)
    dim = U.dimension_of(unit)
    if dim is None:
        ok = ", ".join(U.accepted_units(want))
        raise ParameterError(f"{at}: unknown unit {unit!r}; accepted " +
                             (f"for {_article(want)}: {ok}" if want else f"units: {ok}"))
    if want is not None and dim != want:
        raise ParameterError(f"{at} is {_article(want)}, but its unit {unit!r} is {_article(dim)}; accepted: "
                             f"{', '.join(U.accepted_units(want))}")
    pu = U.package_unit(dim, system)
    f = U.conversion_factor(unit, pu)
    val = v if f == 1.0 else float(v) * f
    test, text = _CHECKS[check]
    if not math.isfinite(val):
        raise ParameterError(f"{at} = {v!r} {unit} is out of range in {pu}")
    if not test(val):
        raise ParameterError(f"{at} must be {text} ({pu}), got {val!r}" + ("" if f == 1.0 else f" (= {v!r} {unit})"))
    return (int(val) if check.startswith("int") else val), pu


def _convert(key: str, entry: dict, spec, system: str, where: str) -> Quantity:
    """One entry as a :class:`Quantity` in the package unit (the unit table: :mod:`workbook.core.units`)."""
    items, kind = _entries(entry["value"], spec.shape if spec is not None else None, where)
    file_units = _units_of(entry.get("unit"), None if kind == "scalar" else len(items), where)
    dims = spec.dimension if spec is not None else None
    if isinstance(dims, tuple) and len(dims) != len(items):
        raise ParameterError(f"{where} must have {len(dims)} entries, got {len(items)}")
    check = spec.check if spec is not None else "any"
    converted = []
    for j, ((name, v), fu) in enumerate(zip(items, file_units)):
        at = where if name is None else (f"{where}[{name}]" if kind == "vector" else f"{where}.{name}")
        converted.append(_one(v, fu, dims[j] if isinstance(dims, tuple) else dims, system, check, at))
    vals, units = [c[0] for c in converted], [c[1] for c in converted]
    if kind == "scalar":
        return Quantity(vals[0], units[0], entry["provenance"], file_units[0])
    value = tuple(vals) if kind == "vector" else MappingProxyType({n: x for (n, _), x in zip(items, vals)})
    unit = units[0] if len(set(units)) == 1 else tuple(units)
    given = file_units[0] if len(set(file_units)) == 1 else tuple(file_units)
    return Quantity(value, unit, entry["provenance"], given)


def _schema(name: str, required, schema):
    """``(unit system, {key: Spec})`` of a set: by name, else the shipped schema that best matches ``required``."""
    from .units import SCHEMAS
    if schema is not None:
        if schema not in SCHEMAS:
            raise ParameterError(f"schema must be one of {sorted(SCHEMAS)}, got {schema!r}")
        return SCHEMAS[schema]
    if name in SCHEMAS:
        return SCHEMAS[name]
    req = set(required)
    scores = sorted(((len(req & set(specs)), s) for s, (_, specs) in SCHEMAS.items()), reverse=True)
    if req and scores[0][0] > 0 and (len(scores) == 1 or scores[0][0] > scores[1][0]):
        return SCHEMAS[scores[0][1]]
    return "SI", {}


def load_parameters(source, required=(), schema: str | None = None) -> ParameterSet:
    """Load and validate a parameter set, every value converted to the package's unit.

    Parameters
    ----------
    source : str or Path
        A shipped data-set name (one of :data:`DATASETS`) or the path of a
        JSON file in the same schema.
    required : sequence of str
        Parameters that must be present.
    schema : str, optional
        The shipped set whose declarations (quantity, shape, range of each
        parameter, :data:`workbook.core.units.SCHEMAS`) the file must follow.
        Default: the set of that name, or for a file the shipped set that
        declares most of ``required``; a file that matches none is read in SI
        units with finite values as the only check.

    Returns
    -------
    ParameterSet
        Values in the package's units (:mod:`workbook.core.units`): ``1 ms``
        is read as ``0.001 s``; ``Quantity.file_unit`` keeps the unit the
        file stated.

    Raises
    ------
    ParameterError
        If the file is missing, larger than :data:`MAX_FILE_BYTES`, not JSON,
        holds a key twice or is nested deeper than :data:`MAX_DEPTH`; if a
        required parameter is missing; if an entry lacks a value, a unit or a
        provenance, has a unit not in the table or of another quantity, the
        wrong shape, or a value that is non-finite, a huge integer or outside
        its range (the message names the file, the parameter and the units
        accepted).
    """
    name, text = _read(source)
    label = name if isinstance(source, str) and source in DATASETS else Path(source).name
    try:
        d = json.loads(text, object_pairs_hook=_object, parse_int=_int)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"parameter file {label} is not valid JSON: {exc}") from None
    except RecursionError:
        raise ParameterError(f"parameter file {label} is nested too deeply to be a parameter file") from None
    except ValueError as exc:
        raise ParameterError(f"parameter file {label} holds an unreadable number: {exc}") from None
    if not isinstance(d, dict):
        raise ParameterError(f"parameter file {label} must contain a JSON object")
    _walk(d, f"parameter file {label}")
    system, specs = _schema(name, required, schema)
    quantities, notes = {}, {}
    for key, entry in d.items():
        if key == "description":
            continue
        if not isinstance(entry, dict) or "value" not in entry:
            notes[key] = entry
            continue
        where = f"{label}: parameter {key!r}"
        prov = entry.get("provenance")
        if not isinstance(prov, str) or not prov.strip():
            raise ParameterError(f"{where} lacks a non-empty 'provenance'")
        quantities[key] = _convert(key, entry, specs.get(key), system, where)
    missing = [k for k in required if k not in quantities]
    if missing:
        raise ParameterError(f"parameter file {label} lacks parameter(s) {missing}")
    return ParameterSet(name, str(d.get("description", "")), MappingProxyType(quantities),
                        MappingProxyType(notes))
