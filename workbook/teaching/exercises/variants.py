"""Per-student variants of numeric exercises: each student's own numbers, the autograder's same numbers.

Optional per course: with ``variants = true`` in ``course/course.toml``, ``python -m
workbook course --build`` puts a cell ``variant = use_variant()`` after the import
of ``check`` in every notebook with a varied exercise. That cell derives a seed
from the student's id and shows the variant's numbers; the checkers of the
varied exercises (:data:`VARIED`) then grade against those numbers, and so do
the model solutions, which read them with :func:`parameters`.

The student's id is, in this order: the argument of :func:`use_variant`; the
folder name after ``autograded/`` or ``submitted/`` in the working directory
(where ``nbgrader autograde`` executes a submission, so it regrades with the
student's own seed); ``JUPYTERHUB_USER`` (the hub user who runs the notebook);
the login name. Without a variant (the notebooks as committed, self-study)
every varied exercise has its default numbers, the ones its text states.
"""
from __future__ import annotations

import getpass
import hashlib
import html
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...core.errors import ParameterError

__all__ = ["VARIED", "Variant", "student_id", "use_variant", "clear_variant", "parameters"]

#: The varied exercises: ``{exercise: {parameter: (default, low, high, unit)}}``; a variant draws each
#: parameter uniformly in ``[low, high]`` and rounds it to two significant digits.
VARIED = {
    "1.4": {"x0": (-0.2, -0.4, -0.1, "m"), "v0": (10.0, 5.0, 25.0, "m/s")},
    "3.4": {"alpha": (0.8, 0.7, 0.95, "-"), "beta": (25.0, 20.0, 30.0, "1/s"), "D": (12.0, 8.0, 14.0, "1/s")},
    "16.1": {"distance": (2.0, 1.5, 3.0, "x_f")},
}
_ACTIVE: dict = {}


@dataclass(frozen=True)
class Variant:
    """One student's numbers.

    Attributes
    ----------
    student : str
        The id the seed was made from.
    seed : int
        The seed (from a hash of the course and the id).
    values : dict
        ``{exercise: {parameter: value}}`` for every exercise of :data:`VARIED`.
    """

    student: str
    seed: int
    values: dict

    def _repr_html_(self) -> str:
        rows = "".join(f"<tr><td>{html.escape(eid)}</td><td>{html.escape(_describe(eid, vals))}</td></tr>"
                       for eid, vals in self.values.items())
        return (f"<div><b>Your variant</b> (student {html.escape(self.student)}, seed {self.seed}): "
                f"the varied exercises use these numbers instead of those in their text."
                f"<table>{rows}</table></div>")

    def __repr__(self) -> str:
        lines = [f"{eid}: {_describe(eid, vals)}" for eid, vals in self.values.items()]
        return f"Variant of student {self.student} (seed {self.seed}):\n  " + "\n  ".join(lines)


def _describe(eid: str, vals: dict) -> str:
    return ", ".join(f"{k} = {v:g} {VARIED[eid][k][3]}".rstrip(" -") for k, v in vals.items())


def student_id(cwd=None) -> str:
    """The student's id: the folder after ``autograded/`` or ``submitted/``, else ``JUPYTERHUB_USER``, else the login.

    Parameters
    ----------
    cwd : path-like, optional
        The working directory to read (default the process's).

    Returns
    -------
    str
    """
    parts = Path(cwd if cwd is not None else os.getcwd()).resolve().parts
    for marker in ("autograded", "submitted", "feedback"):
        if marker in parts and parts.index(marker) + 1 < len(parts):
            return parts[parts.index(marker) + 1]
    return os.environ.get("JUPYTERHUB_USER") or getpass.getuser()


def _round2(x: float) -> float:
    return float(f"{x:.2g}")


def _draw(student: str, course: str) -> Variant:
    seed = int(hashlib.sha256(f"{course}:{student}".encode()).hexdigest()[:12], 16)
    rng = np.random.default_rng(seed)
    values = {eid: {name: _round2(rng.uniform(lo, hi)) for name, (_, lo, hi, _unit) in spec.items()}
              for eid, spec in VARIED.items()}
    return Variant(student, seed, values)


def use_variant(student: str | None = None, course: str = "motion-control-friction") -> Variant:
    """Make ``student``'s variant the active one (for the checkers and :func:`parameters`) and return it.

    Parameters
    ----------
    student : str, optional
        The student's id (default :func:`student_id`).
    course : str
        The course id (part of the seed, so two courses give a student different numbers).

    Returns
    -------
    Variant
        Shown as a table in a notebook.
    """
    sid = student_id() if student is None else student
    if not isinstance(sid, str) or not sid.strip():
        raise ParameterError(f"student must be a non-empty string, got {sid!r}")
    if not isinstance(course, str) or not course:
        raise ParameterError(f"course must be a non-empty string, got {course!r}")
    variant = _draw(sid.strip(), course)
    _ACTIVE.clear()
    _ACTIVE["variant"] = variant
    return variant


def clear_variant() -> None:
    """Back to the default numbers (the ones the exercises' texts state)."""
    _ACTIVE.clear()


def parameters(exercise_id: str) -> dict:
    """The numbers of a varied exercise: the active variant's, or the defaults.

    Parameters
    ----------
    exercise_id : str
        One of :data:`VARIED`.

    Returns
    -------
    dict
        ``{parameter: value}`` in the units of :data:`VARIED`.
    """
    if exercise_id not in VARIED:
        raise ParameterError(f"exercise_id must be one of {sorted(VARIED)}, got {exercise_id!r}")
    variant = _ACTIVE.get("variant")
    if variant is None:
        return {name: spec[0] for name, spec in VARIED[exercise_id].items()}
    return dict(variant.values[exercise_id])
