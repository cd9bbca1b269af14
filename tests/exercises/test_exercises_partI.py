"""The checkers of Part I's notebooks 01-05 and 12 (``workbook.teaching.exercises.partI_basics``, ``partI_apps``).

What every checker shares (model solution *correct*, ``None`` *not attempted*,
junk never raises, hints hide the reference) is tested for every exercise in
``tests/exercises/test_exercises.py``. Here, what is particular to Part I's checkers:

* they are registered with their notebook and answer variable;
* their model solutions are self-contained: they need not even the notebook's imports;
* a typical wrong answer's hint names a notebook, gives no number beyond the exercise's own and no code;
* the design exercises accept a second, different good design and reject a bad one.
"""
from __future__ import annotations

import re

import pytest

from exercise_support import SOLUTIONS, free_names, model_answer
from workbook.teaching.exercises import partI_apps, partI_basics   # importing the package registers the checkers
from workbook.teaching.exercises.grading import EXERCISES

IDS = [i for i, e in EXERCISES.items() if e.checker.__module__ in (partI_basics.__name__, partI_apps.__name__)]
_NOTEBOOKS = {"1": "01", "2": "02", "3": "03", "4": "04", "5": "05", "12": "12"}


def test_all_registered_with_their_notebook():
    assert len(IDS) == 24
    for eid in IDS:
        ex = EXERCISES[eid]
        assert ex.notebook.startswith(_NOTEBOOKS[eid.split(".")[0]] + "_"), (eid, ex.notebook)
        assert ex.variable == "answer_" + eid.replace(".", "_")


def test_model_solutions_are_self_contained():
    """Each solution imports what it uses (read from its code, not run: running is the generic test's part)."""
    needs = {eid: sorted(names) for eid in IDS if (names := free_names(SOLUTIONS[eid].code))}
    assert not needs, f"model solutions that use names they do not import: {needs}"


@pytest.mark.parametrize("eid", IDS)
def test_wrong_answer_hint_names_a_notebook_without_numbers_or_code(eid):
    ex = EXERCISES[eid]
    right = model_answer(eid)
    wrong = (not right) if isinstance(right, bool) else (lambda *a: 0.123) if callable(right) else \
        (0.9, 80.0) if isinstance(right, tuple) else 0.8 if eid == "2.4" else -7 * (right or 1) - 3
    v = ex.checker(wrong)
    assert v.status == "wrong", (eid, wrong, str(v))
    assert "notebook" in v.message.lower(), v.message
    hint = v.message[v.message.lower().index("notebook"):]   # before it: what the student's answer gave
    own = set(re.findall(r"\d+(?:\.\d+)?", ex.checker.__doc__ + " " + eid)) | {"01", "02", "03", "04", "05", "12", "14",
                                                                                "6", "7", "1", "2", "3", "4", "5"}
    numbers = set(re.findall(r"\d+(?:\.\d+)?", hint))
    assert numbers <= own, f"hint {eid} gives numbers {sorted(numbers - own)}: {hint}"
    assert not re.search(r"\w\([^)]+\)", hint), f"hint {eid} gives code: {hint}"
    ref_str = f"{right:.3g}" if isinstance(right, float) else None
    assert ref_str is None or ref_str not in hint, (eid, hint)


def test_design_exercises_accept_other_designs_and_reject_bad_ones():
    c = {k: EXERCISES[k].checker for k in ("2.4", "3.5", "4.3")}
    assert c["2.4"](0.64).status == "correct" and c["2.4"](0.85).status == "wrong"
    assert c["3.5"]((0.52, 19.0)).status == "correct"
    assert c["3.5"]((0.9, 20.0)).status in ("wrong", "close")        # rho(20) = 0.8: too slow
    assert c["3.5"]((0.6, 3.0)).status in ("wrong", "close")         # creeps slowly: many kicks
    assert c["4.3"](0.74).status == "close"
