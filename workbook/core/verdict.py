"""Exercise checking: one verdict type and one registry for the checkers of every notebook.

A checker takes a student's answer and returns a :class:`Verdict`: *correct*,
*close* (it says how close), *wrong* (with a hint that points to the equation
or the cell, never to the answer) or *not attempted* (the answer is still
``None``). A checker never raises on a student's answer, so a fresh notebook
runs top to bottom. It computes its reference from the package, never from a
stored number.

Checkers live next to the concept they check (Part I, Part II or teaching
modules) and register with :func:`exercise`; :func:`workbook.teaching.exercises.check`
finds them all. Each registration carries the code of a model solution, from
which the nbgrader source notebooks are built.
"""
from __future__ import annotations

import html
import math
from dataclasses import dataclass
from numbers import Real
from typing import Callable

import numpy as np

from .errors import ParameterError

__all__ = ["STATUSES", "Verdict", "Exercise", "EXERCISES", "exercise", "parse_number", "grade_number", "grade_bool",
           "grade_int"]

#: The four outcomes of a check.
STATUSES = ("correct", "close", "wrong", "not attempted")
_COLORS = {"correct": "#2e7d32", "close": "#b26a00", "wrong": "#c62828", "not attempted": "#616161"}


@dataclass(frozen=True)
class Verdict:
    """The outcome of checking one answer.

    Attributes
    ----------
    exercise : str
        Exercise id, e.g. ``"3.1"``.
    status : str
        One of :data:`STATUSES`.
    message : str
        What was found (for *close*: how close; for *wrong*: a hint).
    """

    exercise: str
    status: str
    message: str

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ParameterError(f"status must be one of {STATUSES}, got {self.status!r}")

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
    solution : str
        Python code of a model solution: assigns the answer variable (named in
        ``variable``) from the package; used for the nbgrader source version.
    variable : str
        Name of the answer variable in the notebook.
    points : int
        Points in the autograded version.
    """

    id: str
    notebook: str
    kind: str
    checker: Callable
    solution: str
    variable: str
    points: int = 1


#: Every registered exercise, ``{id: Exercise}``.
EXERCISES: dict[str, Exercise] = {}
_KINDS = ("compute", "predict", "design", "derive")


def exercise(id: str, notebook: str, kind: str, solution: str, variable: str, points: int = 1):
    """Decorator: register ``checker(answer) -> Verdict`` as exercise ``id``.

    Parameters
    ----------
    id : str
        Exercise id, unique.
    notebook : str
        File stem of the notebook that poses it.
    kind : {"compute", "predict", "design", "derive"}
        Its kind (graded difficulty).
    solution : str
        Model-solution code assigning ``variable`` (computed from the package).
    variable : str
        The answer variable's name in the notebook.
    points : int
        Points, >= 1.

    Returns
    -------
    callable
        The decorator; it returns the checker unchanged.
    """
    if kind not in _KINDS:
        raise ParameterError(f"kind must be one of {_KINDS}, got {kind!r}")

    def deco(checker):
        if id in EXERCISES:
            raise ParameterError(f"exercise {id!r} registered twice")
        EXERCISES[id] = Exercise(id, notebook, kind, checker, solution, variable, int(points))
        return checker
    return deco


def parse_number(answer):
    """A student's answer as a finite float, or ``None`` (never raises).

    Parameters
    ----------
    answer : object
        Anything ``float()`` accepts (numbers, numeric strings, one-element
        arrays); booleans are not numbers.

    Returns
    -------
    float or None
        ``None`` for a boolean, a non-numeric, an overflowing or a non-finite answer.
    """
    if isinstance(answer, bool):
        return None
    try:
        v = float(answer)
    except (TypeError, ValueError, OverflowError):
        return None
    return v if math.isfinite(v) else None


def _as_number(answer):
    if isinstance(answer, bool) or not isinstance(answer, (Real, np.floating, np.integer)):
        return None
    v = float(answer)
    return v if math.isfinite(v) else None


def grade_number(exercise_id: str, answer, reference: float, unit: str, hint: str,
                 rel_correct: float = 1e-3, rel_close: float = 0.05, abs_tol: float = 0.0) -> Verdict:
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

    Returns
    -------
    Verdict
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", f"set the answer (a number in {unit}) and run the cell again")
    if isinstance(answer, (list, tuple, np.ndarray)) and np.size(answer) != 1:
        return Verdict(exercise_id, "wrong", f"answer with one number in {unit}, not a sequence of "
                                             f"{np.size(answer)} values")
    if isinstance(answer, np.ndarray):
        answer = answer.reshape(-1)[0]
    v = _as_number(answer)
    if v is None:
        return Verdict(exercise_id, "wrong", f"answer with a finite number in {unit}, got {answer!r}")
    err = abs(v - reference)
    rel = err / abs(reference) if reference != 0 else math.inf
    if err <= abs_tol or rel <= rel_correct:
        return Verdict(exercise_id, "correct", f"{v:.6g} {unit}")
    if rel <= rel_close:
        return Verdict(exercise_id, "close", f"within {100 * rel:.2g} % of the reference; check rounding or "
                                             f"the last step ({hint})")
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
        return Verdict(exercise_id, "wrong", f"answer with True or False, got {answer!r}")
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
    """
    if answer is None:
        return Verdict(exercise_id, "not attempted", "set the answer (a whole number) and run the cell again")
    v = _as_number(answer)
    if v is None or v != int(v):
        return Verdict(exercise_id, "wrong", f"answer with a whole number, got {answer!r}")
    d = abs(int(v) - int(reference))
    if d == 0:
        return Verdict(exercise_id, "correct", str(int(v)))
    if d <= close:
        return Verdict(exercise_id, "close", f"off by {d}; {hint}")
    return Verdict(exercise_id, "wrong", hint)
