"""The hidden test of a graded exercise: what ``nbgrader autograde`` runs after the student's answer cell.

The notebook's kernel holds the student's code, which can replace any name or
object in it (the notebook's ``check``, :class:`~workbook.teaching.exercises.grading.Verdict`,
the registry, a checker module). So the kernel does only two things: it takes
the answer as plain data under the limits of :mod:`workbook.teaching.exercises.limits`
(a function answer: its values on the checker's argument tuples and on the
``hidden_cases`` of ``course/solutions.toml``), and it hands that data to a
fresh Python process (``python -I``: no user site, no ``PYTHON*`` variables,
not the submission folder on the path). That process reads every file of the
installed ``workbook`` package once, checks their digest against the one the
course kit recorded when it was built (:func:`package_digest`), imports the
package from exactly those bytes (never from a ``.pyc``), asks the registered
checker, compares a function answer with the model solution on the hidden
cases, and prints the outcome, which the kernel turns into a pass or a
:class:`HiddenTestFailure`. With per-student variants the grader finds the
student itself (the submission folder), not from the kernel. The model
solution and the hidden cases are written into the hidden region of the
nbgrader source notebook by :mod:`workbook.teaching.course`; the student's
release never holds them.

This module imports only the standard library at its top: the grader process
runs it from the package's file before the package is imported.
"""
from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["HIDDEN_TIME_LIMIT_S", "HiddenTestFailure", "package_digest", "hidden_test", "grader_main"]

#: Seconds the grader process of one hidden test may take (nbgrader's cell limit is 600 s).
HIDDEN_TIME_LIMIT_S = 540.0
_MARK = "workbook-hidden-test-outcome:"
#: What the grader process runs (``python -I -c``): hidden.py from the installed package's file, then its grader.
_BOOTSTRAP = ("import importlib.util, os, sys\n"
              "root = importlib.util.find_spec('workbook').submodule_search_locations[0]\n"
              "path = os.path.join(root, 'teaching', 'exercises', 'hidden.py')\n"
              "src = open(path, 'rb').read()\n"
              "ns = {'__name__': 'workbook_hidden_grader', '__file__': path}\n"
              "exec(compile(src, path, 'exec'), ns)\n"
              "ns['grader_main'](root, src)\n")


class HiddenTestFailure(AssertionError):
    """A graded answer failed its hidden test (nbgrader counts the failing cell as 0 points)."""


def _package_files(root) -> dict:
    """``{relative path: bytes}`` of the package's code and data (``*.py``, ``data/*.json``), read once."""
    root = Path(root)
    paths = sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)
    paths += sorted((root / "data").glob("*.json"))
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in paths}


def _digest(files: dict) -> str:
    h = hashlib.sha256()
    for rel in sorted(files):
        h.update(rel.encode() + b"\0" + hashlib.sha256(files[rel]).digest())
    return h.hexdigest()


def package_digest(root=None) -> str:
    """SHA-256 over the installed package's code and data files (their paths and contents).

    Parameters
    ----------
    root : path-like, optional
        The package folder (default: the imported ``workbook`` package's).

    Returns
    -------
    str
        Hex digest; the course kit writes it into every hidden test.
    """
    if root is None:
        root = Path(__file__).resolve().parents[2]          # workbook/teaching/exercises/hidden.py
    return _digest(_package_files(root))


class _SnapshotLoader(importlib.machinery.SourceFileLoader):
    """Loads one module from the snapshot's bytes, never from bytecode (its resources: the package folder's)."""

    def __init__(self, name: str, path: str, data: bytes):
        super().__init__(name, path)
        self.data = data

    def path_stats(self, path):
        raise OSError(path)                # no source mtime: no .pyc is read or written

    def get_data(self, path):
        if path == self.path:
            return self.data
        raise OSError(path)


class _SnapshotFinder(importlib.abc.MetaPathFinder):
    """Finds ``workbook`` and its modules in the snapshot (first on ``sys.meta_path``), nothing else."""

    def __init__(self, root: str, files: dict):
        self.root, self.files = root, files

    def find_spec(self, name, path=None, target=None):
        del path, target
        if name != "workbook" and not name.startswith("workbook."):
            return None
        parts = name.split(".")[1:]
        for rel, package in (("/".join(parts + ["__init__.py"]), True), ("/".join(parts) + ".py", False)):
            if rel in self.files:
                full = os.path.join(self.root, *rel.split("/"))
                return importlib.util.spec_from_file_location(
                    name, full, loader=_SnapshotLoader(name, full, self.files[rel]),
                    submodule_search_locations=[os.path.dirname(full)] if package else None)
        return None


def _grade(request: dict) -> dict:
    """The outcome of one hidden test, in the grader process (the package imported from the snapshot)."""
    import math

    from workbook.teaching.exercises import load_checkers
    from workbook.teaching.exercises.grading import set_graded_mode
    from workbook.teaching.exercises.limits import from_json
    from workbook.teaching.exercises.variants import use_variant
    set_graded_mode(True)
    eid, answer = request["exercise"], from_json(request["answer"])
    if request.get("variants"):
        use_variant()                                  # the student of this folder, as the release's cell did
    try:
        verdict = load_checkers()[eid].checker(answer)
    except BaseException as exc:                       # the checker must not fail; if it does, no points
        return {"passed": False, "why": f"the checker could not grade the answer ({type(exc).__name__})"}
    if verdict.status != "correct":
        return {"passed": False, "why": f"exercise {eid} is not correct ({verdict.status})"}
    if request.get("model") is None:
        return {"passed": True}
    namespace: dict = {}
    exec(compile(request["model"], f"<model solution of {eid}>", "exec"), namespace)   # the course kit's code
    reference = namespace.get(load_checkers()[eid].variable)
    if not callable(reference):
        return {"passed": False, "why": f"the model solution of exercise {eid} does not define a function"}
    for args in request["cases"]:
        try:
            got = float(answer(*args))
        except Exception:                              # the function failed there (recorded when it was called)
            got = math.nan
        if not math.isclose(got, float(reference(*args)), rel_tol=request["rel"], abs_tol=1e-12):
            return {"passed": False, "why": f"exercise {eid}: the function differs from the model solution "
                                            f"on a hidden case"}
    return {"passed": True}


def grader_main(root: str, hidden_source: bytes) -> None:
    """The grader process: read the request on stdin, verify and import the package, print the outcome.

    Parameters
    ----------
    root : str
        The installed package's folder (as this process found it, not as the kernel says).
    hidden_source : bytes
        The bytes of this module that the process ran (they must be the snapshot's).
    """
    request = json.loads(sys.stdin.read())
    files = _package_files(root)
    digest = _digest(files)
    if files.get("teaching/exercises/hidden.py") != hidden_source:
        outcome = {"passed": False, "why": "the package's files changed while the hidden test read them"}
    elif request.get("digest") not in (None, digest):
        outcome = {"passed": False, "why": f"the installed workbook package ({root}, digest {digest[:12]}) is not "
                                           f"the one the course kit was built with ({request['digest'][:12]}): "
                                           f"reinstall that version, or rebuild the kit and grade again"}
    else:
        sys.meta_path.insert(0, _SnapshotFinder(root, files))      # import workbook from the hashed bytes
        outcome = _grade(request)
    sys.stdout.write("\n" + _MARK + json.dumps(outcome) + "\n")
    sys.stdout.flush()


def hidden_test(exercise_id: str, answer, model: str | None = None, cases=(), rel: float = 1e-6,
                digest: str | None = None, variants: bool = False, timeout: float | None = None) -> None:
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
    digest : str, optional
        :func:`package_digest` of the package the kit was built with; the grader refuses another.
    variants : bool
        Grade with the student's variant (the grader finds the student from the submission folder).
    timeout : float, optional
        Seconds the grader may take (default :data:`HIDDEN_TIME_LIMIT_S`).

    Raises
    ------
    ParameterError
        For an unknown exercise id, or ``cases`` without ``model``.
    HiddenTestFailure
        If the checker does not say *correct*, the function differs from the model on a case, the
        package is not the kit's, or the grader does not finish in time.
    """
    from ...core.errors import ParameterError
    from .grading import EXERCISES
    from .limits import freeze, to_json
    if not isinstance(exercise_id, str) or exercise_id not in EXERCISES:
        raise ParameterError(f"exercise_id must be a registered exercise, got {exercise_id!r}")
    if cases and model is None:
        raise ParameterError("model must be given with cases (the model solution to compare with)")
    hidden = [tuple(float(a) for a in c) for c in cases]
    frozen = freeze(answer, tuple(EXERCISES[exercise_id].cases) + tuple(hidden))
    request = {"exercise": exercise_id, "answer": to_json(frozen), "model": model, "cases": hidden,
               "rel": float(rel), "digest": digest, "variants": bool(variants)}
    limit = HIDDEN_TIME_LIMIT_S if timeout is None else timeout
    try:
        run = subprocess.run([sys.executable, "-I", "-c", _BOOTSTRAP], input=json.dumps(request), text=True,
                             capture_output=True, timeout=limit, cwd=os.getcwd())
    except subprocess.TimeoutExpired:
        raise HiddenTestFailure(f"exercise {exercise_id}: the grader did not finish within {limit:g} s") from None
    lines = [ln for ln in run.stdout.splitlines() if ln.startswith(_MARK)]
    if not lines:
        raise HiddenTestFailure(f"exercise {exercise_id}: the grader gave no outcome (exit code {run.returncode}): "
                                f"{run.stderr.strip()[-400:]}")
    outcome = json.loads(lines[-1][len(_MARK):])
    if not outcome.get("passed"):
        raise HiddenTestFailure(outcome.get("why", f"exercise {exercise_id} is not correct"))
