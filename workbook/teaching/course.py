"""The nbgrader course kit: source versions of the notebooks with exercises.

:func:`build_sources` (``python -m workbook course --build``) writes, for every
notebook that poses a registered exercise, an nbgrader *source* notebook
``course/source/<assignment>/<notebook>.ipynb``:

* the exercise's answer cell (the code cell that sets ``<variable> = None``)
  becomes an autograded-answer cell (``solution``): the model solution of the
  registration (:func:`workbook.teaching.exercises.grading.exercise`) sits between
  ``### BEGIN SOLUTION`` and ``### END SOLUTION`` right after the
  ``<variable> = None`` line, so the student release keeps that line and gets
  the stub of ``course/nbgrader_config.py`` (``# YOUR CODE HERE``, no
  ``raise``): the release runs top to bottom and every check says *not attempted*;
* an autograded test cell after it asserts the verdict
  (``assert check("6.1", answer_6_1)``, with the exercise's points) inside
  ``### BEGIN HIDDEN TESTS`` / ``### END HIDDEN TESTS``: the release shows only
  a comment (a failing assert would stop "Run All"), ``nbgrader autograde``
  puts the test back from the gradebook;
* every other cell is left as it is (not graded, not locked).

The sources are generated, not committed (``course/.gitignore``): they are a
function of the notebooks and the registry, and ``tests/test_nbgrader.py``
builds them afresh.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path

from ..core.errors import ParameterError
from .book import NOTEBOOK_DIR

__all__ = ["COURSE_DIR", "assignment_name", "answer_cell_index", "source_notebook", "build_sources"]

#: The course folder of the repository (``nbgrader_config.py``, ``source/``).
COURSE_DIR = NOTEBOOK_DIR.parent / "course"
_SCHEMA = 3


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


def _solution_cell(cell, ex) -> None:
    pattern = re.compile(rf"^{re.escape(ex.variable)}\s*=\s*None\b.*$", re.M)
    line = pattern.search(cell.source)
    region = "\n### BEGIN SOLUTION\n" + ex.solution.rstrip("\n") + "\n### END SOLUTION"
    cell.source = cell.source[:line.end()] + region + cell.source[line.end():]
    cell.metadata["nbgrader"] = _meta(f"answer_{ex.id.replace('.', '_')}", True, False)
    cell.outputs, cell.execution_count = [], None


def _test_cell(nbformat, ex):
    src = (f"# Autograded test of exercise {ex.id} ({ex.points} point{'s' if ex.points > 1 else ''}): "
           f"its check must say \"correct\".\n"
           f"### BEGIN HIDDEN TESTS\n"
           f"assert check({ex.id!r}, {ex.variable}, show=False), 'exercise {ex.id} is not correct'\n"
           f"### END HIDDEN TESTS")
    cell = nbformat.v4.new_code_cell(src)
    cell.id = f"test-{ex.id.replace('.', '-')}"
    cell.metadata["nbgrader"] = _meta(f"test_{ex.id.replace('.', '_')}", False, True, ex.points)
    return cell


def source_notebook(nb, exercises):
    """The nbgrader source version of ``nb`` (a copy; ``nb`` is not changed).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook as committed.
    exercises : sequence of Exercise
        Its registered exercises.

    Returns
    -------
    nbformat.NotebookNode
    """
    import nbformat
    out = copy.deepcopy(nb)
    if out.nbformat_minor < 5:                    # cell ids (the test cells have one) need 4.5
        out.nbformat_minor = 5
        for k, cell in enumerate(out.cells):
            cell.setdefault("id", f"cell-{k}")
    order = sorted(exercises, key=lambda e: answer_cell_index(out, e.variable), reverse=True)
    for ex in order:                              # from the back: earlier indices stay valid
        i = answer_cell_index(out, ex.variable)
        _solution_cell(out.cells[i], ex)
        out.cells.insert(i + 1, _test_cell(nbformat, ex))
        if "from workbook.teaching.exercises import check" not in "".join(c.source for c in out.cells[:i]):
            raise ParameterError(f"the notebook must import check from workbook.teaching.exercises before "
                                 f"exercise {ex.id}")
    for cell in out.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return out


def build_sources(course_dir=None, notebooks=None, notebook_dir=None) -> dict:
    """Write the nbgrader source notebooks ``<course_dir>/source/<assignment>/<notebook>.ipynb``.

    Parameters
    ----------
    course_dir : path-like, optional
        The nbgrader course root (default :data:`COURSE_DIR`).
    notebooks : sequence of str, optional
        Notebook stems to build (default: every notebook with a registered exercise).
    notebook_dir : path-like, optional
        Where the notebooks are (default: the repository's ``notebooks/``).

    Returns
    -------
    dict
        ``{"written": {path: [exercise ids]}, "problems": {notebook: message}}``: a notebook whose
        answer cells do not match its registered exercises is skipped and named in ``problems``.
    """
    import nbformat

    from .exercises import load_checkers
    course = Path(course_dir) if course_dir is not None else COURSE_DIR
    src_dir = Path(notebook_dir) if notebook_dir is not None else NOTEBOOK_DIR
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
            out = source_notebook(nb, by_nb[stem])
        except ParameterError as exc:
            problems[stem] = str(exc)
            continue
        path = course / "source" / assignment_name(stem) / f"{stem}.ipynb"
        path.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(out, path)
        written[path] = sorted(e.id for e in by_nb[stem])
    return {"written": written, "problems": problems}
