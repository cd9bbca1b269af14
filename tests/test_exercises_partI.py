"""The checkers of Part I's notebooks 01-05 and 12 (``workbook.teaching.exercises.partI_basics``, ``partI_apps``).

* every model solution, executed, is graded *correct*; ``None`` is *not attempted*;
  junk answers (a string, NaN, a list) are graded and never raise;
* a wrong answer's hint names a notebook, gives no number beyond the exercise's own and no code;
* the design exercises accept a second, different good design and reject a bad one.
"""
from __future__ import annotations

import math
import re

import pytest

from workbook.teaching.exercises import partI_apps, partI_basics   # importing the package registers the checkers
from workbook.teaching.exercises.grading import EXERCISES, Verdict

IDS = [i for i, e in EXERCISES.items() if e.checker.__module__ in (partI_basics.__name__, partI_apps.__name__)]
_NOTEBOOKS = {"1": "01", "2": "02", "3": "03", "4": "04", "5": "05", "12": "12"}


def test_all_registered_with_their_notebook():
    assert len(IDS) == 24
    for eid in IDS:
        ex = EXERCISES[eid]
        assert ex.notebook.startswith(_NOTEBOOKS[eid.split(".")[0]] + "_"), (eid, ex.notebook)
        assert ex.variable == "answer_" + eid.replace(".", "_")


@pytest.mark.parametrize("eid", IDS)
def test_model_solution_is_correct(eid):
    ex = EXERCISES[eid]
    ns = {}
    exec(ex.solution, ns)
    v = ex.checker(ns[ex.variable])
    assert isinstance(v, Verdict) and v.status == "correct", (eid, str(v))


@pytest.mark.parametrize("eid", IDS)
def test_none_junk_and_hints(eid):
    ex = EXERCISES[eid]
    assert ex.checker(None).status == "not attempted"
    for junk in ("no", math.nan, [1.0, 2.0], object()):
        v = ex.checker(junk)
        assert v.status == "wrong", (eid, junk, str(v))
    # a wrong answer of the right type
    ns = {}
    exec(ex.solution, ns)
    right = ns[ex.variable]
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
