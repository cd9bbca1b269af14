"""The nbgrader course kit: source versions of the notebooks with exercises.

:func:`build_sources` (``python -m workbook course --build``) writes, for every
notebook that poses a registered exercise, an nbgrader *source* notebook
``course/source/<assignment>/<notebook>.ipynb``:

* the exercise's answer cell (the code cell that sets ``<variable> = None``)
  becomes an autograded-answer cell (``solution``): the model solution of the
  course kit (``course/solutions.toml``, :func:`load_solutions`; it is not part
  of the installed package) sits between
  ``### BEGIN SOLUTION`` and ``### END SOLUTION`` right after the
  ``<variable> = None`` line, so the student release keeps that line and gets
  the stub of ``course/nbgrader_config.py`` (``# YOUR CODE HERE``, no
  ``raise``): the release runs top to bottom and every check says *not attempted*;
* an autograded test cell after it runs the hidden test
  (:func:`workbook.teaching.exercises.hidden.hidden_test`, its module
  reloaded from its file: the registered checker in a fresh Python process
  on the installed package's files, verified against the digest of the
  package this build ran with, not the notebook's ``check`` or anything
  else of the kernel; for a function answer also the ``hidden_cases``
  against the model solution), with the exercise's points,
  inside ``### BEGIN HIDDEN TESTS`` / ``### END HIDDEN TESTS``: the release
  shows only a comment (a failing test would stop "Run All"), ``nbgrader
  autograde`` puts the test back from the gradebook;
* a cell tagged ``reveal`` (a cell after an exercise's check that shows its
  answer) is hidden: a markdown reveal cell is left out, a code reveal cell
  still runs (later cells may use what it computes) under ``%%capture``, so it
  shows nothing: the graded release shows no answer at all;
* a locked cell ``set_graded_mode(True)`` after the import of ``check``: in
  the graded release a check says that an answer is *close*, not how close;
* with per-student variants on (``variants = true`` in ``course/course.toml``,
  :func:`load_course_settings`), a locked cell ``variant = use_variant()``
  after the import of ``check`` in every notebook with a varied exercise
  (:mod:`workbook.teaching.exercises.variants`): each student gets and sees
  their own numbers, and the autograder, running in the student's submission
  folder, grades with the same ones;
* every other cell is left as it is (not graded, not locked).

The sources are generated, not committed (``course/.gitignore``): they are a
function of the notebooks and the registry, and ``tests/deploy/test_nbgrader.py``
builds them afresh.
"""
from __future__ import annotations

import copy
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import ParameterError
from ..core.files import atomic_write, check_output_dir
from .book import NOTEBOOK_DIR

__all__ = ["COURSE_DIR", "REVEAL_TAG", "Solution", "load_solutions", "load_course_settings", "assignment_name",
           "answer_cell_index", "source_notebook", "build_sources"]

#: The course folder of the repository (``nbgrader_config.py``, ``solutions.toml``, ``source/``).
COURSE_DIR = NOTEBOOK_DIR.parent / "course"
_SCHEMA = 3
#: The tag of a reveal cell (it shows an exercise's answer, after the exercise): left out of the course kit.
REVEAL_TAG = "reveal"


@dataclass(frozen=True)
class Solution:
    """The course kit's model solution of one exercise.

    Attributes
    ----------
    code : str
        Python code that assigns the exercise's answer variable, computed from the package.
    hidden_cases : tuple of tuple
        For a function answer: argument tuples the hidden test compares with the model (may be empty).
    """

    code: str
    hidden_cases: tuple = ()


def load_solutions(path=None) -> dict:
    """The model solutions ``{exercise id: Solution}`` of ``course/solutions.toml``, one per registered exercise.

    Parameters
    ----------
    path : path-like, optional
        The TOML file (default ``COURSE_DIR / "solutions.toml"``).

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        If the file is missing or malformed, or its exercises are not exactly the registered ones.
    """
    from .exercises import load_checkers
    path = Path(path) if path is not None else COURSE_DIR / "solutions.toml"
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"the model solutions {path} cannot be read: {exc}") from None
    registered = set(load_checkers())
    if set(table) != registered:
        raise ParameterError(f"{path}: solutions without an exercise {sorted(set(table) - registered)}, "
                             f"exercises without a solution {sorted(registered - set(table))}")
    out = {}
    for eid, entry in table.items():
        code = entry.get("solution") if isinstance(entry, dict) else None
        cases = entry.get("hidden_cases", []) if isinstance(entry, dict) else None
        if not isinstance(code, str) or not isinstance(cases, list) or \
                not all(isinstance(c, list) for c in cases):
            raise ParameterError(f"{path}: [{eid!r}] needs solution = '''code''' and optionally "
                                 f"hidden_cases = a list of argument lists")
        out[eid] = Solution(code.strip("\n") + "\n", tuple(tuple(c) for c in cases))
    return out


def load_course_settings(path=None) -> dict:
    """The course's settings, ``course/course.toml``: ``{"variants": bool}`` (per-student variants, default off).

    Parameters
    ----------
    path : path-like, optional
        The TOML file (default ``COURSE_DIR / "course.toml"``; a missing file means the defaults).

    Returns
    -------
    dict
    """
    path = Path(path) if path is not None else COURSE_DIR / "course.toml"
    if not path.exists():
        return {"variants": False}
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"the course settings {path} cannot be read: {exc}") from None
    unknown = sorted(set(table) - {"variants"})
    if unknown:
        raise ParameterError(f"{path}: unknown settings {unknown}; the one setting is variants = true or false")
    variants = table.get("variants", False)
    if not isinstance(variants, bool):
        raise ParameterError(f"{path}: variants must be true or false, got {variants!r}")
    return {"variants": variants}


def _hidden_reveal(cell):
    """A code cell tagged reveal, run with its output captured (shown nowhere); any other cell unchanged."""
    if cell.cell_type == "code" and REVEAL_TAG in cell.get("metadata", {}).get("tags", []):
        cell.source = ("%%capture\n# (a reveal cell: it runs, but the graded version shows nothing of it)\n"
                       + cell.source)
    return cell


def _graded_cell(nbformat):
    cell = nbformat.v4.new_code_cell("# Graded version: a check says whether an answer is close, not how close.\n"
                                     "from workbook.teaching.exercises import set_graded_mode\n"
                                     "set_graded_mode(True)")
    cell.id = "graded-mode"
    cell.metadata["nbgrader"] = _meta("graded_mode", False, False)
    cell.metadata["nbgrader"]["locked"] = True
    return cell


def _variant_cell(nbformat):
    cell = nbformat.v4.new_code_cell("# Your variant: the numbers of the varied exercises below are your own.\n"
                                     "from workbook.teaching.exercises.variants import use_variant\n"
                                     "variant = use_variant()\n"
                                     "variant")
    cell.id = "variant"
    cell.metadata["nbgrader"] = _meta("variant", False, False)
    cell.metadata["nbgrader"]["locked"] = True
    cell.metadata["tags"] = ["variant"]
    return cell


def assignment_name(notebook: str) -> str:
    """The nbgrader assignment of a notebook: ``"06_sampling_pulses_noise"`` -> ``"nb06"``.

    Parameters
    ----------
    notebook : str
        The notebook's file stem (starts with its two-digit number).

    Returns
    -------
    str
    """
    m = re.match(r"(\d\d)_", notebook)
    if not m:
        raise ParameterError(f"notebook stem must start with its two-digit number, got {notebook!r}")
    return "nb" + m.group(1)


def answer_cell_index(nb, variable: str) -> int:
    """Index of the code cell that sets ``variable = None`` (the exercise's answer cell).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    variable : str
        The answer variable.

    Returns
    -------
    int
    """
    pattern = re.compile(rf"^{re.escape(variable)}\s*=\s*None\b", re.M)
    hits = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and pattern.search(c.source)]
    if len(hits) != 1:
        raise ParameterError(f"exactly one code cell must set {variable} = None, found {len(hits)}")
    return hits[0]


def _meta(grade_id: str, solution: bool, grade: bool, points: int = 0) -> dict:
    meta = {"grade": grade, "grade_id": grade_id, "locked": grade, "schema_version": _SCHEMA,
            "solution": solution, "task": False}
    if grade:
        meta["points"] = points
    return meta


def _solution_cell(cell, ex, solution: Solution) -> None:
    pattern = re.compile(rf"^{re.escape(ex.variable)}\s*=\s*None\b.*$", re.M)
    line = pattern.search(cell.source)
    region = "\n### BEGIN SOLUTION\n" + solution.code.rstrip("\n") + "\n### END SOLUTION"
    cell.source = cell.source[:line.end()] + region + cell.source[line.end():]
    cell.metadata["nbgrader"] = _meta(f"answer_{ex.id.replace('.', '_')}", True, False)
    cell.outputs, cell.execution_count = [], None


def _test_cell(nbformat, ex, solution: Solution, digest: str | None = None, varied: bool = False):
    call = f"hidden_test({ex.id!r}, {ex.variable}"
    if solution.hidden_cases:
        call += f", model={solution.code!r}, cases={list(solution.hidden_cases)!r}"
    if digest is not None:
        call += f", digest={digest!r}"
    if varied:
        call += ", variants=True"
    src = (f"# Autograded test of exercise {ex.id} ({ex.points} point{'s' if ex.points > 1 else ''}), "
           f"run by the autograder.\n"
           f"### BEGIN HIDDEN TESTS\n"
           f"import importlib, workbook.teaching.exercises.hidden as grader   # reloaded from its file\n"
           f"importlib.reload(grader).{call})\n"
           f"### END HIDDEN TESTS")
    cell = nbformat.v4.new_code_cell(src)
    cell.id = f"test-{ex.id.replace('.', '-')}"
    cell.metadata["nbgrader"] = _meta(f"test_{ex.id.replace('.', '_')}", False, True, ex.points)
    return cell


def source_notebook(nb, exercises, solutions: dict, variants: bool = False, digest: str | None = None):
    """The nbgrader source version of ``nb`` (a copy; ``nb`` is not changed).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook as committed.
    exercises : sequence of Exercise
        Its registered exercises.
    solutions : dict
        ``{id: Solution}`` (:func:`load_solutions`), one for each of ``exercises``.
    variants : bool
        Insert the per-student variant cell (if the notebook has a varied exercise).
    digest : str, optional
        :func:`~workbook.teaching.exercises.hidden.package_digest` of the package to grade with: every
        hidden test refuses another installation (default: not checked).

    Returns
    -------
    nbformat.NotebookNode
    """
    import nbformat
    out = copy.deepcopy(nb)
    out.cells = [_hidden_reveal(c) for c in out.cells
                 if not (c.cell_type == "markdown" and REVEAL_TAG in c.get("metadata", {}).get("tags", []))]
    if out.nbformat_minor < 5:                    # cell ids (the test cells have one) need 4.5
        out.nbformat_minor = 5
        for k, cell in enumerate(out.cells):
            cell.setdefault("id", f"cell-{k}")
    from .exercises.variants import VARIED
    order = sorted(exercises, key=lambda e: answer_cell_index(out, e.variable), reverse=True)
    for ex in order:                              # from the back: earlier indices stay valid
        i = answer_cell_index(out, ex.variable)
        _solution_cell(out.cells[i], ex, solutions[ex.id])
        out.cells.insert(i + 1, _test_cell(nbformat, ex, solutions[ex.id], digest, variants and ex.id in VARIED))
        if "from workbook.teaching.exercises import check" not in "".join(c.source for c in out.cells[:i]):
            raise ParameterError(f"the notebook must import check from workbook.teaching.exercises before "
                                 f"exercise {ex.id}")
    at = next((i for i, c in enumerate(out.cells)
               if c.cell_type == "code" and "from workbook.teaching.exercises import check" in c.source), None)
    if at is not None:
        if variants and any(ex.id in VARIED for ex in exercises):
            out.cells.insert(at + 1, _variant_cell(nbformat))
        out.cells.insert(at + 1, _graded_cell(nbformat))
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return out


def build_sources(course_dir=None, notebooks=None, notebook_dir=None, solutions=None, variants=None) -> dict:
    """Write the nbgrader source notebooks ``<course_dir>/source/<assignment>/<notebook>.ipynb``.

    Parameters
    ----------
    course_dir : path-like, optional
        The nbgrader course root (default :data:`COURSE_DIR`).
    notebooks : sequence of str, optional
        Notebook stems to build (default: every notebook with a registered exercise).
    notebook_dir : path-like, optional
        Where the notebooks are (default: the repository's ``notebooks/``).
    solutions : path-like, optional
        The model solutions (default the course kit's ``course/solutions.toml``, :func:`load_solutions`).
    variants : bool, optional
        Per-student variants (default the setting of ``course/course.toml``, :func:`load_course_settings`).

    Returns
    -------
    dict
        ``{"written": {path: [exercise ids]}, "problems": {notebook: message}}``: a notebook whose
        answer cells do not match its registered exercises is skipped and named in ``problems``.

    Notes
    -----
    Every notebook is written atomically (:func:`workbook.core.files.atomic_write`): a full disk or a
    kill leaves the previous source notebook intact, a new file gets the umask's permissions, and a
    target that is a symbolic link (or an assignment folder that leads out of ``course_dir``) is refused.
    """
    import nbformat

    from .exercises import load_checkers
    from .exercises.hidden import package_digest
    digest = package_digest()
    course = Path(course_dir) if course_dir is not None else COURSE_DIR
    src_dir = Path(notebook_dir) if notebook_dir is not None else NOTEBOOK_DIR
    solutions = load_solutions(solutions)
    if variants is None:
        variants = load_course_settings()["variants"]
    if not isinstance(variants, bool):
        raise ParameterError(f"variants must be True or False, got {variants!r}")
    by_nb: dict[str, list] = {}
    for ex in load_checkers().values():
        by_nb.setdefault(ex.notebook, []).append(ex)
    wanted = sorted(by_nb) if notebooks is None else list(notebooks)
    unknown = [n for n in wanted if n not in by_nb]
    if unknown:
        raise ParameterError(f"no registered exercise in {unknown}; notebooks with exercises: {sorted(by_nb)}")
    written, problems = {}, {}
    for stem in wanted:
        nb = nbformat.read(src_dir / f"{stem}.ipynb", as_version=4)
        try:
            out = source_notebook(nb, by_nb[stem], solutions, variants, digest)
        except ParameterError as exc:
            problems[stem] = str(exc)
            continue
        path = course / "source" / assignment_name(stem) / f"{stem}.ipynb"
        check_output_dir(path.parent)
        if not path.parent.resolve().is_relative_to(course.resolve()):
            raise ParameterError(f"{path.parent} leads out of the course folder {course} (a symbolic link?); "
                                 "the course kit is written only inside it")
        text = nbformat.writes(out)
        atomic_write(path, text if text.endswith("\n") else text + "\n")     # as nbformat.write, but atomic
        written[path] = sorted(e.id for e in by_nb[stem])
    return {"written": written, "problems": problems}
