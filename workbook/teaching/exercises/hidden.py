"""The hidden test of a graded exercise: what ``nbgrader autograde`` runs after the student's answer cell.

A hidden test does not use anything from the student's namespace but the
answer itself: it takes the checker from the registry (not the notebook's
``check``, which the student could have replaced), asks it without showing
the verdict, and, for an exercise whose answer is a function, also compares
that function with the model solution on argument tuples that the visible
check never tries (``hidden_cases`` in ``course/solutions.toml``). The model
solution and those tuples are written into the hidden region of the nbgrader
source notebook by :mod:`workbook.teaching.course`; the student's release
never holds them.
"""
from __future__ import annotations

import math

from ...core.errors import ParameterError
from .grading import EXERCISES, parse_number

__all__ = ["HiddenTestFailure", "hidden_test"]


class HiddenTestFailure(AssertionError):
    """A graded answer failed its hidden test (nbgrader counts the failing cell as 0 points)."""


def _model_function(exercise_id: str, model: str):
    ex = EXERCISES[exercise_id]
    namespace: dict = {}
    exec(compile(model, f"<model solution of {exercise_id}>", "exec"), namespace)   # the course kit's code
    fn = namespace.get(ex.variable)
    if not callable(fn):
        raise ParameterError(f"the model solution of exercise {exercise_id} must define {ex.variable} as a function")
    return fn


def hidden_test(exercise_id: str, answer, model: str | None = None, cases=(), rel: float = 1e-6) -> None:
    """Grade ``answer`` to ``exercise_id`` as the autograder does; raise :class:`HiddenTestFailure` unless correct.

    Parameters
    ----------
    exercise_id : str
        A registered exercise id, e.g. ``"2.2"``.
    answer : object
        The student's answer (the notebook's answer variable).
    model : str, optional
        Code of the model solution (from ``course/solutions.toml``); needed with ``cases``.
    cases : sequence of tuple
        Argument tuples on which a function answer must agree with the model solution's function,
        to relative tolerance ``rel`` (inputs the visible check does not use).
    rel : float
        Relative tolerance of the comparison on ``cases``, > 0.

    Raises
    ------
    ParameterError
        For an unknown exercise id, or ``cases`` without ``model``.
    HiddenTestFailure
        If the checker does not say *correct*, or the function differs from the model on a case.
    """
    if exercise_id not in EXERCISES:
        raise ParameterError(f"exercise_id must be a registered exercise, got {exercise_id!r}")
    if cases and model is None:
        raise ParameterError("model must be given with cases (the model solution to compare with)")
    try:
        verdict = EXERCISES[exercise_id].checker(answer)
    except Exception as exc:                       # the checker must not fail; if it does, no points
        raise HiddenTestFailure(f"exercise {exercise_id}: the checker could not grade the answer "
                                f"({type(exc).__name__})") from None
    if verdict.status != "correct":
        raise HiddenTestFailure(f"exercise {exercise_id} is not correct ({verdict.status})")
    if not cases:
        return
    reference = _model_function(exercise_id, model)
    for args in cases:
        try:
            got = parse_number(answer(*args))
        except Exception:                          # a student's function may raise anything
            got = None
        want = float(reference(*args))
        if got is None or not math.isclose(got, want, rel_tol=rel, abs_tol=1e-12):
            raise HiddenTestFailure(f"exercise {exercise_id}: the function differs from the model solution "
                                    f"on a hidden case")
