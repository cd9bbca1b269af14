"""Grading: one verdict type, one registry, one registration decorator and one number parser.

A checker takes a student's answer and returns a :class:`Verdict`: *correct*,
*close* (it says how close), *wrong* (with a hint that points to the equation
or the cell, never to the answer) or *not attempted* (the answer is still
``None``). A checker never raises on a student's answer, so a fresh notebook
runs top to bottom. It computes its reference from the package, never from a
stored number.

Every checker registers with :func:`exercise` (the only way into the registry
:data:`EXERCISES`). The model solutions are not here: they are the course
kit's (``course/solutions.toml``, read by :mod:`workbook.teaching.course`), so
the installed package grades an answer without holding one. Every answer that should
be a number, or several, is read by :func:`parse_number`; :func:`grade_number`,
:func:`grade_int`, :func:`grade_bool` and :func:`grade_values` turn the usual
answers into a verdict. :func:`workbook.teaching.exercises.check` is the front end.
"""
from __future__ import annotations

import functools
import html
import math
import os
from dataclasses import dataclass
from numbers import Real
from typing import Callable

import numpy as np

from ...core.errors import ParameterError

__all__ = ["VERDICT_STATUSES", "SLIPS", "DESIGN_SLIPS", "Verdict", "Exercise", "EXERCISES", "exercise", "parse_number", "find_slip",
           "grade_number", "grade_bool", "grade_int", "grade_values", "set_graded_mode",
           "graded_mode", "describe", "answer_dict"]

#: The four outcomes of a check.
VERDICT_STATUSES = ("correct", "close", "wrong", "not attempted")
_COLORS = {"correct": "#2e7d32", "close": "#b26a00", "wrong": "#c62828", "not attempted": "#616161"}


@dataclass(frozen=True)
class Verdict:
    """The outcome of checking one answer.

    Attributes
    ----------
    exercise : str
        Exercise id, e.g. ``"3.1"``.
    status : str
        One of :data:`VERDICT_STATUSES`.
    message : str
        What was found (for *close*: how close; for *wrong*: a hint).
    """

    exercise: str
    status: str
    message: str

    def __post_init__(self):
        if self.status not in VERDICT_STATUSES:
            raise ParameterError(f"status must be one of {VERDICT_STATUSES}, got {self.status!r}")

    def __bool__(self) -> bool:
        return self.status == "correct"

    def __str__(self) -> str:
        return f"exercise {self.exercise}: {self.status} - {self.message}"

    def _repr_html_(self) -> str:
        c = _COLORS[self.status]
        return (f'<div style="border-left:4px solid {c};padding:4px 10px;margin:4px 0">'
                f'<b style="color:{c}">Exercise {html.escape(self.exercise)}: {self.status}</b>'
                f' &ndash; {html.escape(self.message)}</div>')


@dataclass(frozen=True)
class Exercise:
    """A registered exercise.

    Attributes
    ----------
    id : str
        E.g. ``"3.1"`` (notebook 03, first exercise).
    notebook : str
        The notebook's file stem.
    kind : str
        ``"compute"``, ``"predict"``, ``"design"`` or ``"derive"``.
    checker : callable
        ``checker(answer) -> Verdict``.
    variable : str
        Name of the answer variable in the notebook.
    points : int
        Points in the autograded version.
    cases : tuple of tuple
        For a function answer: the argument tuples its checker calls it with (empty otherwise).
    """

    id: str
    notebook: str
    kind: str
    checker: Callable
    variable: str
    points: int = 1
    cases: tuple = ()


#: Every registered exercise, ``{id: Exercise}``.
EXERCISES: dict[str, Exercise] = {}
_KINDS = ("compute", "predict", "design", "derive")


def exercise(id: str, notebook: str, kind: str, variable: str | None = None, points: int = 1,
             unattempted: str | None = None, cases=()):
    """Decorator: register ``checker(answer) -> Verdict`` as exercise ``id`` (the one way to register).

    Parameters
    ----------
    id : str
        Exercise id, unique.
    notebook : str
        File stem of the notebook that poses it.
    kind : {"compute", "predict", "design", "derive"}
        Its kind (graded difficulty).
    variable : str, optional
        The answer variable's name in the notebook (default ``answer_<id>`` with ``_`` for ``.``).
    points : int
        Points, >= 1.
    unattempted : str, optional
        The message for a ``None`` answer: given, ``None`` is *not attempted* at once, without calling
        the checker (whose reference may take long); otherwise the checker answers ``None`` itself.
    cases : sequence of tuple
        For a function answer: the argument tuples the checker calls it with (the answer is called on
        them, under the limits of :mod:`~workbook.teaching.exercises.limits`, before it is graded).

    Returns
    -------
    callable
        The decorator; it returns the registered checker (with ``unattempted``, the checker behind
        the ``None`` test; extra arguments are passed on).
    """
    if kind not in _KINDS:
        raise ParameterError(f"kind must be one of {_KINDS}, got {kind!r}")

    def deco(checker):
        if id in EXERCISES:
            raise ParameterError(f"exercise {id!r} registered twice")
        graded = _with_design_slips(checker, id) if kind == "design" else checker
        registered = graded if unattempted is None else _unless_none(graded, id, unattempted)
        name = variable if variable is not None else "answer_" + id.replace(".", "_")
        EXERCISES[id] = Exercise(id, notebook, kind, registered, name, int(points),
                                 tuple(tuple(float(a) for a in c) for c in cases))
        return registered
    return deco


def _with_design_slips(checker, exercise_id: str):
    """``checker`` of a design exercise that, for a one-number design that does not work, names the usual slip.

    A design has many right answers, so a slip is not a fixed wrong value: the wrapper asks the checker
    again with the answer divided by each factor of :data:`DESIGN_SLIPS` and, if one of those works,
    says which slip it was (the unit the answer is wanted in is the checker's hint).
    """
    @functools.wraps(checker)
    def graded(answer, *args, **kwargs):
        verdict = checker(answer, *args, **kwargs)
        value = parse_number(answer) if _is_number(answer) else None
        if verdict.status != "wrong" or value is None or verdict.message.startswith("a factor"):
            return verdict
        for factor, what in DESIGN_SLIPS:
            try:
                works = checker(value / factor, *args, **kwargs).status == "correct"
            except Exception:          # the checker of a design may refuse an unphysical value
                works = False
            if works:
                return Verdict(exercise_id, "wrong", f"{what} (without it, your design would work). "
                                                     f"{verdict.message}")
        return verdict
    return graded


def _unless_none(checker, exercise_id: str, message: str):
    """``checker`` behind a test for ``None``: *not attempted* with ``message``, the checker not called."""
    @functools.wraps(checker)
    def answered(answer, *args, **kwargs):
        if answer is None:
            return Verdict(exercise_id, "not attempted", message)
        return checker(answer, *args, **kwargs)
    return answered


_MODE = {"graded": False}


def set_graded_mode(on: bool = True) -> None:
    """Graded mode on or off: a *close* verdict then says "close", not how close (the course release sets it).

    Parameters
    ----------
    on : bool
        On (the nbgrader release's first cells call it) or off (self-study, the default).
    """
    if not isinstance(on, bool):
        raise ParameterError(f"on must be True or False, got {on!r}")
    _MODE["graded"] = on


def graded_mode() -> bool:
    """Whether answers are graded (:func:`set_graded_mode`, or the environment variable ``WORKBOOK_GRADED=1``).

    Returns
    -------
    bool
    """
    return _MODE["graded"] or os.environ.get("WORKBOOK_GRADED", "").strip().lower() in ("1", "true", "yes")


def _close(exercise_id: str, rel: float, hint: str) -> Verdict:
    """*close*: how close (self-study), or only that it is close (graded mode: the next guess is not given)."""
    how = "close to the reference" if graded_mode() else f"within {100 * rel:.2g} % of the reference"
    return Verdict(exercise_id, "close", f"{how}; check rounding or the last step ({hint})")


def describe(answer) -> str:
    """A student's answer in a few words for a message: its type and shape, or a short repr (never raises).

    Parameters
    ----------
    answer : object
        A frozen answer (:func:`~workbook.teaching.exercises.limits.freeze`).

    Returns
    -------
    str
    """
    if isinstance(answer, np.ndarray):
        return f"an array of shape {answer.shape}" + (f" ({answer.dtype})" if answer.dtype.kind not in "iuf" else "")
    if isinstance(answer, (list, tuple)) and any(isinstance(a, (list, tuple, np.ndarray, str)) for a in answer):
        return f"a {type(answer).__name__} of {len(answer)} entries, not all numbers: {answer!r:.50}"
    return f"{answer!r:.100}"


def answer_dict(answer, keys: dict, what: str):
    """``answer`` as ``{key: value}`` with exactly ``keys``, each of its documented type, or the reason why not.

    Parameters
    ----------
    answer : object
        A frozen answer.
    keys : dict
        ``{key: "number" | "bool" | "int"}``: a finite number, ``True``/``False``, a whole number (int).
    what : str
        The answer's form as the notebook shows it, for the message (e.g. ``"{'eps': rad/s, 'braking': bool}"``).

    Returns
    -------
    dict or str
        The values (numbers as floats), or a sentence naming the expected form.
    """
    if not isinstance(answer, dict) or set(answer) != set(keys):
        got = sorted(map(str, answer)) if isinstance(answer, dict) else describe(answer)
        return f"answer with a dict {what} (exactly these keys), got {got}"
    out = {}
    for key, kind in keys.items():
        v = answer[key]
        if kind == "bool":
            ok = isinstance(v, (bool, np.bool_))
        elif kind == "int":
            ok = isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
        else:
            ok = _is_number(v) and math.isfinite(float(v))
        if not ok:
            name = {"bool": "True or False", "int": "a whole number (int)"}.get(kind, "a finite number")
            return f"{key!r} must be {name}, got {describe(v)}; answer with {what}"
        out[key] = bool(v) if kind == "bool" else int(v) if kind == "int" else float(v)
    return out


def _is_number(x) -> bool:
    return isinstance(x, (Real, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def parse_number(answer, size: int | None = 1):
    """A student's answer as finite number(s), or ``None``: the one parser of every checker (never raises).

    A number is a real number of Python or NumPy (``numbers.Real``: also ``Fraction`` or a SymPy
    ``Float``), not a boolean; a flat list, tuple or 1-D array of numbers counts entry by entry.
    Strings, booleans, complex and non-finite values are not numbers, nor are nested lists or arrays
    of two or more dimensions (no exercise asks for a matrix).

    Parameters
    ----------
    answer : object
        The student's answer.
    size : int or None
        How many numbers the answer must hold: 1 (a number, or a one-element list or array),
        ``n > 1`` exactly ``n``, ``None`` any count >= 1.

    Returns
    -------
    float, ndarray or None
        For ``size=1`` a float, otherwise a 1-D float array; ``None`` if the answer is not that many
        finite numbers.
    """
    try:
        if _is_number(answer):
            values = np.array([float(answer)])
        elif answer is None or isinstance(answer, (str, bytes, bool, np.bool_)):
            return None
        else:
            a = np.asarray(answer)
            if a.ndim > 1:
                return None
            if a.dtype.kind in "iuf":
                values = a.astype(float).reshape(-1)
            elif a.dtype == object and all(_is_number(x) for x in a.flat):
                values = np.array([float(x) for x in a.flat])
            else:
                return None
    except (TypeError, ValueError, OverflowError):   # ragged sequences, huge integers
        return None
    if values.size == 0 or (size is not None and values.size != size) or not np.all(np.isfinite(values)):
        return None
    return float(values[0]) if size == 1 else values


#: The usual slips a numeric answer is tested for before it is called wrong: ``(factor, what it says)``.
#: An answer equal to ``factor`` times the reference (within 1 %, or the correct tolerance if wider) is
#: that slip; of several that fit, the closest names it.
SLIPS = (
    (-1.0, "the sign is wrong"),
    (2.0, "a factor 2 too large"),
    (0.5, "a factor 2 too small"),
    (1e3, "a factor 1000 too large: given in a unit 1000 times smaller (mm for m, ms for s, mrad for rad)?"),
    (1e-3, "a factor 1000 too small: given in a unit 1000 times larger (m for mm, s for ms)?"),
    (1e6, "a factor 10^6 too large: given in micro-units (µm for m, µs for s)?"),
    (1e-6, "a factor 10^6 too small: given in m or s where µm or µs are asked?"),
    (2 * math.pi, "a factor 2π too large: rad/s where Hz is asked?"),
    (1 / (2 * math.pi), "a factor 2π too small: Hz where rad/s is asked?"),
    (60.0, "a factor 60 too large: per minute where per second is asked?"),
    (1 / 60.0, "a factor 60 too small: per second where per minute is asked?"),
    (180 / math.pi, "a factor 180/π too large: degrees where radians are asked?"),
    (math.pi / 180, "a factor π/180 too small: radians where degrees are asked?"),
)
#: The slips a design answer (one number) is tested for when it does not work: ``(factor, what it says)``.
DESIGN_SLIPS = tuple((f, w) for f, w in SLIPS if f in (-1.0, 1e3, 1e-3, 1e6, 1e-6, 2 * math.pi, 1 / (2 * math.pi)))


def find_slip(value, reference, rel: float = 0.01, named=None) -> str | None:
    """The usual slip that turns ``reference`` into ``value``, or ``None``.

    Parameters
    ----------
    value, reference : float or array_like
        The student's answer and the reference (same shape); compared entry by entry, relative to the
        largest entry of the slipped reference.
    rel : float
        Relative tolerance of a match, > 0.
    named : dict, optional
        ``{description: value}`` of named wrong answers (e.g. the value of a method the exercise rules
        out), tried first.

    Returns
    -------
    str or None
        What the slip is, in words (never the reference itself).
    """
    a = np.asarray(value, dtype=float).reshape(-1)
    r = np.asarray(reference, dtype=float).reshape(-1)

    def deviation(x, y) -> float:
        """Largest difference relative to the largest entry of ``y`` (inf if the shapes differ)."""
        y = np.asarray(y, dtype=float).reshape(-1)
        scale = float(np.max(np.abs(y))) if y.size else 0.0
        return float(np.max(np.abs(x - y))) / scale if y.shape == x.shape and scale > 0 else math.inf

    def near(x, y) -> bool:
        return deviation(x, y) <= rel
    for what, wrong in (named or {}).items():
        if near(a, wrong):
            return what
    fits = [(deviation(a, factor * r), what) for factor, what in SLIPS]
    best = min(fits, key=lambda f: f[0])
    return best[1] if best[0] <= rel else None


def _slip_verdict(exercise_id: str, value, reference, rel_correct: float, unit: str, hint: str,
                  named) -> Verdict | None:
    slip = find_slip(value, reference, max(0.01, rel_correct))
    for what, wrong in (named or {}).items():        # as exact as a correct answer would be
        if find_slip(value, reference, rel_correct, {what: wrong}) == what:
            slip = what
    if slip is None:
        return None
    return Verdict(exercise_id, "wrong", f"{slip} (the answer is wanted in {unit}). {hint}")


def grade_number(exercise_id: str, answer, reference: float, unit: str, hint: str,
                 rel_correct: float = 1e-3, rel_close: float = 0.05, abs_tol: float = 0.0,
                 named: dict | None = None) -> Verdict:
    """Grade a numeric answer against a reference computed by the checker.

    Parameters
    ----------
    exercise_id : str
        The exercise.
    answer : object
        The student's answer (``None``: not attempted).
    reference : float
        The reference value, in ``unit``.
    unit : str
        Unit the answer must be given in (named in the messages).
    hint : str
        Where to look (an equation or a cell), shown for a wrong answer.
    rel_correct, rel_close : float
        Relative error up to which the answer is correct, resp. close.
    abs_tol : float
        Absolute error always accepted as correct (for references near 0).
    named : dict, optional
        ``{description: value}``: named wrong answers (e.g. the value a ruled-out method gives),
        recognised before the usual slips of :data:`SLIPS` (see :func:`find_slip`).

    Returns
    -------
    Verdict
        A wrong answer that is one of the named ones or a usual slip gets a hint naming it.
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", f"set the answer (a number in {unit}) and run the cell again")
    if isinstance(answer, (list, tuple, np.ndarray)) and np.size(answer) != 1:
        return Verdict(exercise_id, "wrong", f"answer with one number in {unit}, not a sequence of "
                                             f"{np.size(answer)} values")
    v = parse_number(answer)
    if v is None:
        return Verdict(exercise_id, "wrong", f"answer with a finite number in {unit}, got {describe(answer)}")
    err = abs(v - reference)
    rel = err / abs(reference) if reference != 0 else math.inf
    if err <= abs_tol or rel <= rel_correct:
        return Verdict(exercise_id, "correct", f"{v:.6g} {unit}")
    slipped = _slip_verdict(exercise_id, v, reference, rel_correct, unit, hint, named)
    if slipped is not None:
        return slipped
    if rel <= rel_close:
        return _close(exercise_id, rel, hint)
    return Verdict(exercise_id, "wrong", hint)


def grade_values(exercise_id: str, answer, reference, unit: str, hint: str, rel_correct: float,
                 rel_close: float, named: dict | None = None) -> Verdict:
    """Grade a number or a tuple of numbers against a reference, relative to its largest entry.

    Parameters
    ----------
    exercise_id : str
        The exercise.
    answer : number, sequence of numbers or None
        The student's answer (``None``: not attempted; never raises).
    reference : number or sequence of numbers
        Computed by the package.
    unit : str
        Unit(s) of the answer, named in the messages.
    hint : str
        Shown with *close* and *wrong* (points to an equation, not the answer).
    rel_correct, rel_close : float
        Tolerances for *correct* and *close*, relative to the largest reference entry.
    named : dict, optional
        ``{description: values}``: named wrong answers, recognised before the usual slips
        (:func:`find_slip`; a slip applies to every entry at once).

    Returns
    -------
    Verdict
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", f"set the answer (in {unit}) and run the cell again")
    r = np.asarray(reference, dtype=float).reshape(-1)
    a = parse_number(answer, size=None)
    if a is None or a.shape != r.shape:
        what = "one finite number" if r.size == 1 else f"a tuple or list of {r.size} finite numbers"
        return Verdict(exercise_id, "wrong", f"answer with {what} in {unit}, got {describe(answer)}")
    err, scale = float(np.max(np.abs(a - r))), float(np.max(np.abs(r)))
    if err <= rel_correct * scale:
        shown = f"{a[0]:.6g}" if a.size == 1 else np.array2string(a, precision=5)
        return Verdict(exercise_id, "correct", f"{shown} {unit}")
    slipped = _slip_verdict(exercise_id, a, r, rel_correct, unit, hint, named)
    if slipped is not None:
        return slipped
    if err <= rel_close * scale:
        return _close(exercise_id, err / scale, hint)
    return Verdict(exercise_id, "wrong", hint)


def grade_bool(exercise_id: str, answer, reference: bool, hint: str) -> Verdict:
    """Grade a True/False answer.

    Parameters
    ----------
    exercise_id : str
        The exercise.
    answer : object
        ``True``, ``False`` or ``None`` (not attempted).
    reference : bool
        The right answer, computed by the checker.
    hint : str
        Shown for a wrong answer.

    Returns
    -------
    Verdict
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", "set the answer to True or False and run the cell again")
    if not isinstance(answer, (bool, np.bool_)):
        return Verdict(exercise_id, "wrong", f"answer with True or False (a bool), got {describe(answer)}")
    return Verdict(exercise_id, "correct", str(bool(answer))) if bool(answer) == bool(reference) else \
        Verdict(exercise_id, "wrong", hint)


def grade_int(exercise_id: str, answer, reference: int, hint: str, close: int = 0) -> Verdict:
    """Grade a whole-number answer (a count).

    Parameters
    ----------
    exercise_id : str
        The exercise.
    answer : object
        The student's count (``None``: not attempted).
    reference : int
        The right count, computed by the checker.
    hint : str
        Shown for a wrong answer.
    close : int
        Counts within ``close`` of the reference are *close*.

    Returns
    -------
    Verdict
        A count off by the sign or a factor 2 (and not within ``close``) gets a hint naming that slip.
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", "set the answer (a whole number) and run the cell again")
    v = parse_number(answer)
    if v is None or v != int(v):
        return Verdict(exercise_id, "wrong", f"answer with a whole number, got {describe(answer)}")
    d = abs(int(v) - int(reference))
    if d == 0:
        return Verdict(exercise_id, "correct", str(int(v)))
    slips = {-int(reference): "the sign is wrong", 2 * int(reference): "a factor 2 too large (counted twice?)"}
    if int(reference) % 2 == 0:
        slips[int(reference) // 2] = "a factor 2 too small (counted half?)"
    if d > close and int(v) in slips:
        return Verdict(exercise_id, "wrong", f"{slips[int(v)]}. {hint}")
    if d <= close:
        return Verdict(exercise_id, "close", f"{'close' if graded_mode() else f'off by {d}'}; {hint}")
    return Verdict(exercise_id, "wrong", hint)
