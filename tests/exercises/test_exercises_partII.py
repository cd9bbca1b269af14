"""The Part II exercises (notebooks 08-11, 13): registered with their kinds, hints honest, known slips named.

What every checker shares (model solution *correct*, ``None`` *not attempted* at
once, junk never raises, hints hide the reference) is tested for every exercise
in ``tests/exercises/test_exercises.py``. Here, what is particular to the checkers of
``partII_lp``: each notebook has 3-5 exercises of the four kinds; a wrong answer
of the right type is graded *wrong* (or *close*) and its hint names a notebook
without giving numbers beyond equation, cell and notebook references, or code;
the known slips (eq. (16) as printed, the linear model's miss) get their own hint.
"""
from __future__ import annotations

import re

import pytest

from workbook.teaching.exercises import partII_lp as ex2
from workbook.teaching.exercises.grading import EXERCISES

NOTEBOOKS = {"8": "08_two_mass_friction_model", "9": "09_lp_constraint_buildup", "10": "10_minimum_time_bisection",
             "11": "11_robust_sensitivity_states", "13": "13_explorer_partII"}
IDS = [i for i, e in EXERCISES.items() if e.checker.__module__ == ex2.__name__]
#: Wrong answers of the right type.
WRONG = {"vector": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "int": 9999, "bool": None, "number": -12345.0}


def _kind(eid):
    what = ex2._ANSWER[eid]
    return what if what in ("vector", "int", "bool") else "number"


def test_registered_with_kinds_and_counts():
    assert len(IDS) >= 20 and IDS == list(ex2._ANSWER)
    per_nb = {}
    for eid in IDS:
        e = EXERCISES[eid]
        assert e.notebook == NOTEBOOKS[eid.split(".")[0]] and e.variable == "answer_" + eid.replace(".", "_")
        per_nb.setdefault(e.notebook, set()).add(e.kind)
    assert all(3 <= sum(EXERCISES[i].notebook == nb for i in IDS) <= 5 for nb in per_nb)
    assert set().union(*per_nb.values()) == {"compute", "predict", "design", "derive"}


@pytest.mark.parametrize("eid", IDS)
def test_wrong_answer_hint_points_without_answer(eid):
    kind = _kind(eid)
    if kind == "bool":
        ref = EXERCISES[eid].checker(True)
        v = EXERCISES[eid].checker(ref.status != "correct")
    else:
        v = EXERCISES[eid].checker(WRONG[kind][:3] if eid == "11.1" else WRONG[kind])
    assert v.status in ("wrong", "close"), (eid, str(v))
    hint = v.message
    assert "notebook" in hint.lower(), hint
    allowed = {"08", "09", "10", "11", "13", "16", "1", "2", "3", "4", "5", "6", "7", "8", "13", "15", "16"}
    allowed |= {"C1", "C2"}
    numbers = set(re.findall(r"\d+(?:\.\d+)?", hint))
    assert numbers <= allowed, f"hint {eid} gives numbers {sorted(numbers - allowed)}: {hint}"
    assert not re.search(r"[A-Za-z_]\w*\([^)]*\d[^)]*\)", hint), f"hint {eid} looks like code: {hint}"


def test_known_slips_get_their_hint():
    p = ex2._params()
    printed = [-1 / p.J2, -1 / p.J2, p.k / p.J1 + p.k / p.J2]          # eq. (16) as printed
    assert "as printed" in EXERCISES["11.1"].checker(printed).message
    lin = ex2._miss_fc(0.01, "slip+")                                  # the linear model's miss
    v = EXERCISES["11.3"].checker(lin)
    assert v.status == "wrong" and "linear" in v.message
