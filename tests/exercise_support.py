"""The exercises' model answers, computed at most once per test process, for every exercise test file.

Executing a model solution (the course kit's ``course/solutions.toml``) is what makes the exercise
tests slow (exercise 5.1 simulates the linear axis for seconds), so every test
that needs a model answer asks :func:`model_answer`: the first call executes the
solution, later calls (from any test file, in the same process) reuse the
result. Under pytest-xdist each worker is a process of its own and has its own
cache. Each call returns a deep copy, so a test that changes the answer it got
(an array, a list, a dict) cannot change what the next test sees. The solution
runs in a fresh namespace of its own: what it builds and changes (the
``PartIIExplorer`` of the 13.x solutions, its sliders) is discarded with that
namespace, only the answer is kept.
"""
from __future__ import annotations

import ast
import builtins
import copy
import symtable
from functools import lru_cache
from pathlib import Path

import nbformat
import pytest

from workbook.teaching.course import load_solutions
from workbook.teaching.exercises import load_checkers

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
#: Every registered exercise, ``{id: Exercise}`` (importing the package registered them).
REGISTRY = load_checkers()
#: Their ids in notebook order.
IDS = sorted(REGISTRY, key=lambda i: tuple(int(x) for x in i.split(".")))
#: The course kit's model solutions, ``{id: Solution}`` (one per registered exercise).
SOLUTIONS = load_solutions()


@lru_cache(maxsize=None)
def notebook_imports(stem: str) -> tuple[str, ...]:
    """The import statements of a notebook's code cells (magics dropped)."""
    nb = nbformat.read(NOTEBOOKS / f"{stem}.ipynb", as_version=4)
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        src = "\n".join(l for l in cell.source.splitlines() if not l.lstrip().startswith(("%", "!")))
        try:
            tree = ast.parse(src)
        except SyntaxError:
            continue
        out += [ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    return tuple(out)


@lru_cache(maxsize=None)
def _executed_model_answer(exercise_id: str):
    """The model solution's answer, its code executed after its notebook's imports (once per process)."""
    ex = REGISTRY[exercise_id]
    ns: dict = {}
    exec("\n".join(notebook_imports(ex.notebook)), ns)
    try:
        exec(SOLUTIONS[exercise_id].code, ns)
    except NameError as exc:            # not cached: every test that asks fails with this message
        pytest.fail(f"the model solution of {exercise_id} uses {exc.name!r}, which notebook {ex.notebook} does "
                    f"not import: make the solution self-contained")
    return ns[ex.variable]


def model_answer(exercise_id: str):
    """The answer of exercise ``exercise_id``'s model solution (a copy of the one computed per process)."""
    return copy.deepcopy(_executed_model_answer(exercise_id))


def free_names(code: str) -> set[str]:
    """Names ``code`` reads but neither imports, assigns nor gets from the builtins (without running it)."""
    top = symtable.symtable(code, "<solution>", "exec")
    bound = {s.get_name() for s in top.get_symbols() if s.is_assigned() or s.is_imported()}
    out, todo = set(), [top]
    while todo:
        table = todo.pop()
        out |= {s.get_name() for s in table.get_symbols()
                if s.is_referenced() and (table is top or s.is_global())}
        todo += table.get_children()
    return out - bound - set(dir(builtins))
