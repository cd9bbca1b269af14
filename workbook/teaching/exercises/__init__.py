"""The exercises of every notebook: the one front end ``check("6.1", answer)``, the grading and every checker.

Modules, one concept each (every checker lives here, none in the science layers):

- :mod:`workbook.teaching.exercises.grading`             the verdict, the registry, the one registration
  decorator ``exercise``, the one number parser ``parse_number`` and the ``grade_*`` helpers
- :mod:`workbook.teaching.exercises.partI_basics`        the graders of notebooks 01-03
- :mod:`workbook.teaching.exercises.partI_apps`          the graders of notebooks 04, 05 and 12
- :mod:`workbook.teaching.exercises.partI_studies`       the graders of notebooks 06 and 07
- :mod:`workbook.teaching.exercises.partII_lp`           the graders of notebooks 08-11 and 13
- :mod:`workbook.teaching.exercises.partII_experiments`  the graders of notebooks 14 and 15
- :mod:`workbook.teaching.exercises.partII_margin`       the graders of notebook 16
- :mod:`workbook.teaching.exercises.limits`              an answer as plain data, taken under a time and a
  memory limit (a function answer called on its checker's arguments in a child process): what checkers grade
- :mod:`workbook.teaching.exercises.hidden`              the hidden test of the graded release (nbgrader): the
  registered checker in a fresh Python process on the installed package's verified files, plus, for a
  function answer, inputs the visible check never uses
- :mod:`workbook.teaching.exercises.variants`            per-student variants of the numeric exercises of
  notebooks 01, 03 and 16 (a course setting): a seed from the student's id, the same for the autograder

Importing this package imports every checker module (:data:`CHECKER_MODULES`),
so that each checker registers in :data:`~workbook.teaching.exercises.grading.EXERCISES`;
nothing else registers an exercise, and importing :mod:`workbook.partI` or
:mod:`workbook.partII` registers none. :func:`check` looks the exercise up,
runs its checker, shows the :class:`~workbook.teaching.exercises.grading.Verdict`
(as HTML in Jupyter, as text elsewhere) and returns it; a verdict is true only
when the answer is correct, so a cell can ``assert check("6.1", answer_6_1)``
(the autograded tests of the nbgrader version, :mod:`workbook.teaching.course`).

Each checker computes its reference from the package (never from a stored
number) and never raises on a student's answer; :func:`check` first turns the
answer into plain data under a time and a memory limit
(:func:`~workbook.teaching.exercises.limits.freeze`: a function that sleeps,
exits or allocates without end gets a verdict saying so), then turns an
unexpected error of a checker (``SystemExit`` included) into a *wrong* verdict. A hint points
to the equation or the notebook cell to use; it never states the answer, a
number that brackets it, or the code that computes it.
"""
from __future__ import annotations

from ...core.errors import ParameterError, ParameterTypeError
from . import partI_apps, partI_basics, partI_studies, partII_experiments, partII_lp, partII_margin
from .grading import EXERCISES as REGISTRY
from .grading import Verdict, set_graded_mode
from .limits import freeze

__all__ = ["CHECKER_MODULES", "load_checkers", "known_exercises", "check", "set_graded_mode"]

#: The checker modules (imported above: each registered its checkers on import).
CHECKER_MODULES = (partI_basics, partI_apps, partI_studies, partII_lp, partII_experiments, partII_margin)


def load_checkers() -> dict:
    """The registry of every checker (all registered when this package was imported).

    Returns
    -------
    dict
        The registry :data:`workbook.teaching.exercises.grading.EXERCISES`, ``{id: Exercise}``.
    """
    return REGISTRY


def known_exercises() -> list[str]:
    """Every exercise id :func:`check` knows, in notebook order.

    Returns
    -------
    list of str
    """
    return sorted(REGISTRY, key=lambda i: tuple(int(x) if x.isdigit() else x for x in i.split(".")))


class _ShownVerdict(Verdict):
    """A verdict :func:`check` has displayed already: as a cell's value it shows nothing more."""

    def _ipython_display_(self):
        """Nothing: the verdict is on the page once (shown by :func:`check`)."""


def _show(verdict: Verdict) -> Verdict:
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:                          # no IPython: plain text
        print(verdict)
        return verdict
    shell = get_ipython()
    if shell is not None and getattr(shell, "kernel", None) is not None:
        display(verdict)                         # HTML in Jupyter (text/plain too)
        return _ShownVerdict(verdict.exercise, verdict.status, verdict.message)
    print(verdict)
    return verdict


def check(exercise_id: str, answer, show: bool = True) -> Verdict:
    """Check ``answer`` to exercise ``exercise_id``, show the verdict and return it.

    Parameters
    ----------
    exercise_id : str
        E.g. ``"6.1"``; one of :func:`known_exercises`.
    answer : object
        The student's answer; ``None`` means not attempted.
    show : bool
        Display the verdict (HTML in a Jupyter kernel, text otherwise).

    Returns
    -------
    Verdict
        True only if the answer is correct.

    Raises
    ------
    ParameterTypeError
        If ``exercise_id`` is not a string.
    ParameterError
        For an unknown exercise id (the message lists the known ones).
    """
    if not isinstance(exercise_id, str):
        raise ParameterTypeError(f"exercise_id must be a str such as '6.1' (one of {known_exercises()}), "
                                 f"got {type(exercise_id).__name__} {exercise_id!r:.60}")
    if exercise_id not in REGISTRY:
        raise ParameterError(f"exercise must be one of {known_exercises()}, got {exercise_id!r}")
    ex = REGISTRY[exercise_id]
    try:
        verdict = ex.checker(freeze(answer, ex.cases))
    except (Exception, SystemExit) as exc:       # a checker must never fail on an answer
        verdict = Verdict(exercise_id, "wrong", f"the checker could not evaluate this answer "
                                                f"({type(exc).__name__}: {exc}); check its type, shape and unit")
    return _show(verdict) if show else verdict
