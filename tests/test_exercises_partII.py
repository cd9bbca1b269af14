"""The Part II exercises (notebooks 08-11, 13): registered, model solutions graded correct, hints honest.

For every exercise: ``None`` is *not attempted* (and fast: nothing is computed);
the registered model-solution code, executed on its own, produces an answer
the checker grades *correct*; a wrong answer is graded *wrong* (or *close*) and
its hint names a notebook without giving numbers beyond equation, cell and
notebook references, or code.
"""
from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest

from workbook.teaching.exercises import partII_lp as ex2
from workbook.teaching.exercises.grading import EXERCISES, Verdict

NOTEBOOKS = {"8": "08_two_mass_friction_model", "9": "09_lp_constraint_buildup", "10": "10_minimum_time_bisection",
             "11": "11_robust_sensitivity_states", "13": "13_explorer_partII"}
#: Wrong answers of the right type.
IDS = [i for i, e in EXERCISES.items() if e.checker.__module__ == ex2.__name__]
WRONG = {"vector": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "int": 9999, "bool": None, "number": -12345.0}


def _kind(eid):
    what = ex2._ANSWER[eid]
    return what if what in ("vector", "int", "bool") else "number"


@pytest.fixture(scope="module")
def explorer():
    pytest.importorskip("ipywidgets")
    from workbook.viz import PartIIExplorer
    return PartIIExplorer()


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
def test_not_attempted_is_fast(eid):
    t0 = time.perf_counter()
    v = EXERCISES[eid].checker(None)
    assert isinstance(v, Verdict) and v.status == "not attempted"
    assert time.perf_counter() - t0 < 0.05


@pytest.mark.parametrize("eid", IDS)
def test_model_solution_is_correct(eid, explorer):
    import workbook.partII as P
    ns = {"np": np, "math": math, "explorer2": explorer}
    ns.update({n: getattr(P, n) for n in P.__all__})
    if eid.startswith("13."):
        explorer.controls["design"].value, explorer.controls["f_err"].value = "nominal", 0
        explorer.controls["k_err"].value = 0
    exec(EXERCISES[eid].solution, ns)
    answer = ns[EXERCISES[eid].variable]
    v = EXERCISES[eid].checker(answer)
    assert v.status == "correct", (eid, answer, str(v))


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


def test_checkers_never_raise_on_junk():
    for eid in IDS:
        for junk in ("abc", [1, 2], {"x": 1}, float("nan")):
            assert isinstance(EXERCISES[eid].checker(junk), Verdict)


def test_known_slips_get_their_hint():
    p = ex2._params()
    printed = [-1 / p.J2, -1 / p.J2, p.k / p.J1 + p.k / p.J2]          # eq. (16) as printed
    assert "as printed" in EXERCISES["11.1"].checker(printed).message
    lin = ex2._miss_fc(0.01, "slip+")                                  # the linear model's miss
    v = EXERCISES["11.3"].checker(lin)
    assert v.status == "wrong" and "linear" in v.message
