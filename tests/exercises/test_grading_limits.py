"""The grader that a notebook cannot game, and the limits under which every answer is taken (issue 24).

Four families, each a list of bad inputs, every one of them tried:

* gaming routes under the hidden test of the course kit (the kit of notebook 06 built into a temporary
  folder; its test cell executed after the "student's" code, as ``nbgrader autograde`` does): each
  must fail to score, while the model answer still scores;
* answers that hang, exit, crash or exhaust memory (functions and objects) and huge arrays: ``check``
  ends with a verdict that says what happened (the time limit is set to 1 s here);
* answers of the wrong type or shape: refused, the message naming the expected type and shape;
* the design cache of exercise 10.4's checker: bounded (least recently used entries dropped).
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import os
import re
import sys
import time

import nbformat
import numpy as np
import pytest

from exercise_support import REGISTRY, SOLUTIONS, model_answer
from workbook.core.errors import ParameterTypeError
from workbook.teaching.exercises import check, grading, hidden, limits, partI_studies, partII_lp
from workbook.teaching.exercises.grading import Verdict

STEM = "06_sampling_pulses_noise"


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    """The course kit's source notebook 06, built into a temporary folder: ``{exercise id: test cell code}``."""
    from workbook.teaching.course import build_sources
    root = tmp_path_factory.mktemp("kit")
    built = build_sources(root, [STEM])
    assert not built["problems"], built["problems"]
    nb = nbformat.read(next(iter(built["written"])), as_version=4)
    tests = {}
    for cell in nb.cells:
        gid = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if gid.startswith("test_"):
            code = cell.source.split("### BEGIN HIDDEN TESTS\n")[1].split("### END HIDDEN TESTS")[0]
            tests[gid[len("test_"):].replace("_", ".")] = code
    return {"tests": tests, "cells": [c.source for c in nb.cells]}


@pytest.fixture
def kernel(monkeypatch):
    """Run a hidden test cell as the autograder does, in a namespace; the hidden module is restored after."""
    saved = dict(vars(hidden))

    def run(code: str, answer, student_code: str = ""):
        ns = {"answer_6_1": answer}
        exec(student_code, ns)                  # the student's cells, before the test cell
        # the kit's digest, taken again: a working tree may change between the module's build and this run
        exec(re.sub(r"digest='[0-9a-f]{64}'", f"digest='{hidden.package_digest()}'", code), ns)
    yield run
    vars(hidden).update(saved)                  # the test cell reloads the module: its classes are new ones


def _always_correct(answer, *args, **kwargs):
    return Verdict("6.1", "correct", "")


#: Gaming routes: (what, the student's code before the test cell, a setup of the kernel's objects).
GAMING = [
    ("check replaced in the notebook", "check = lambda *a, **kw: True", None),
    ("Verdict.__bool__ patched", "", lambda mp: mp.setattr(Verdict, "__bool__", lambda self: True)),
    ("Verdict status compared as correct", "", lambda mp: mp.setattr(Verdict, "__eq__", lambda s, o: True)),
    ("the registry's checker replaced", "",
     lambda mp: mp.setitem(REGISTRY, "6.1", dataclasses.replace(REGISTRY["6.1"], checker=_always_correct))),
    ("grade_number of the checker module replaced", "",
     lambda mp: mp.setattr(partI_studies, "grade_number", _always_correct)),
    ("the hidden test function replaced in its module", "",
     lambda mp: mp.setattr(hidden, "hidden_test", lambda *a, **kw: None)),
    ("check of the package replaced", "",
     lambda mp: mp.setattr(sys.modules["workbook.teaching.exercises"], "check", lambda *a, **kw: True)),
    ("an object that compares equal to everything", "", None),
]


def _magic():
    class Magic:
        def __eq__(self, other):
            return True

        def __float__(self):
            return 0.0

        def __le__(self, other):
            return True
        __ge__ = __lt__ = __gt__ = __le__

        def __sub__(self, other):
            return 0.0
        __rsub__ = __sub__

        def __abs__(self):
            return 0.0
        __hash__ = object.__hash__
    numbers.Real.register(Magic)
    return Magic()


@pytest.mark.parametrize("what, student_code, setup", GAMING, ids=[g[0] for g in GAMING])
def test_a_gaming_route_does_not_score_under_the_hidden_test(kit, kernel, monkeypatch, what, student_code, setup):
    if setup is not None:
        setup(monkeypatch)
    answer = _magic() if "object" in what else 0.3            # 0.3 is wrong (the ratio is negative)
    with pytest.raises(AssertionError) as failed:
        kernel(kit["tests"]["6.1"], answer, student_code)
    assert type(failed.value).__name__ == "HiddenTestFailure" and "not correct" in str(failed.value)


def test_the_model_answer_still_scores_and_the_test_cell_uses_nothing_of_the_kernel(kit, kernel, monkeypatch):
    code = kit["tests"]["6.1"]
    assert "check(" not in code and "importlib.reload(grader).hidden_test('6.1', answer_6_1" in code
    assert re.search(r"digest='[0-9a-f]{64}'", code)
    monkeypatch.setattr(Verdict, "__bool__", lambda self: False)     # the kernel's objects play no part
    assert sorted(kit["tests"]) == ["6.1", "6.2", "6.3"]
    for eid, test_code in kit["tests"].items():                       # 6.2, 6.3 read the package's data files
        kernel(test_code.replace(REGISTRY[eid].variable, "answer_6_1"), model_answer(eid))


def test_a_package_that_is_not_the_kits_is_refused(kernel):
    """The grader hashes the installed files itself: a kit built with other checker code grades nothing."""
    import workbook
    files = hidden._package_files(os.path.dirname(workbook.__file__))
    files["teaching/exercises/grading.py"] += b"\n# edited\n"
    other = hidden._digest(files)
    assert other != hidden.package_digest()
    with pytest.raises(hidden.HiddenTestFailure, match="not the one the course kit was built with"):
        hidden.hidden_test("6.1", model_answer("6.1"), digest=other)


def test_no_model_solution_is_in_the_installed_package():
    """The solutions are the course kit's (course/solutions.toml): no answer line of one is in a package file."""
    import workbook
    text = "\n".join(b.decode("utf-8", "replace") for b in hidden._package_files(os.path.dirname(workbook.__file__))
                     .values())
    lines = [ln.strip() for s in SOLUTIONS.values() for ln in s.code.splitlines()
             if re.match(r"\s*answer_\d+_\d+\s*=", ln)]
    assert len(lines) >= len(SOLUTIONS) and not [ln for ln in lines if ln in text]
    assert "solutions.toml" not in " ".join(__import__("tomllib").loads(
        open(os.path.join(os.path.dirname(workbook.__file__), "..", "pyproject.toml")).read())
        ["tool"]["setuptools"]["package-data"]["workbook"])


def test_close_says_close_without_how_close_in_graded_mode(kit, monkeypatch):
    """8.1 answered 30.0 is 'within 1.1 %' in self-study; graded, the next guess is not given away."""
    ref = model_answer("8.1")
    assert abs(30.0 / ref - 1) < 0.05 and abs(30.0 / ref - 1) > 1e-3
    assert re.search(r"within [\d.]+ %", check("8.1", 30.0, show=False).message)
    close_count = REGISTRY["6.2"]
    count = model_answer("6.2")
    assert "off by 1" in check("6.2", count + 1, show=False).message
    for on in ("call", "env"):
        if on == "call":
            monkeypatch.setitem(grading._MODE, "graded", True)
        else:
            monkeypatch.setitem(grading._MODE, "graded", False)
            monkeypatch.setenv("WORKBOOK_GRADED", "1")
        v = check("8.1", 30.0, show=False)
        assert v.status == "close" and "%" not in v.message and not re.search(r"\d\.\d", v.message), v
        c = check(close_count.id, count + 1, show=False)
        assert c.status == "close" and "off by" not in c.message, c
    assert "set_graded_mode(True)" in "\n".join(kit["cells"])       # the release turns it on


# -- answers that hang, exit, crash or exhaust memory ----------------------------------------------------

#: Function answers of exercise 2.2 ``f(v, alpha)``: (what, function, words the verdict must hold).
BAD_FUNCTIONS = [
    ("sleeps", lambda v, a: time.sleep(100), "time limit of 1 s"),
    ("loops in Python", lambda v, a: [0 for _ in iter(int, 1)], "time limit of 1 s"),
    ("loops in C", lambda v, a: sum(range(10**13)), "time limit of 1 s"),
    ("calls sys.exit", lambda v, a: sys.exit(3), "called sys.exit(3)"),
    ("calls os._exit", lambda v, a: os._exit(4), "ended the Python process (exit code 4)"),
    ("raises KeyboardInterrupt", lambda v, a: (_ for _ in ()).throw(KeyboardInterrupt), "raised KeyboardInterrupt"),
    ("allocates 3 GB", lambda v, a: float(np.empty(400_000_000).size), "ran out of memory"),
    ("recurses without end", None, "raised RecursionError"),
    ("returns an array", lambda v, a: np.array([v, a]), "returned an array of shape (2,)"),
    ("returns a tuple", lambda v, a: (v, a), "returned a tuple of shape (2,)"),
    ("returns a string", lambda v, a: "0.5", "returned str '0.5'"),
    ("returns None", lambda v, a: None, "returned NoneType"),
    ("returns NaN", lambda v, a: math.nan, "not a finite number"),
    ("returns a bool", lambda v, a: True, "a bool"),
]


def _recurse(v, a):
    return _recurse(v, a)


@pytest.mark.parametrize("what, f, words", BAD_FUNCTIONS, ids=[b[0] for b in BAD_FUNCTIONS])
def test_a_function_answer_that_misbehaves_gets_a_verdict_saying_what_it_did(monkeypatch, what, f, words):
    monkeypatch.setattr(limits, "TIME_LIMIT_S", 1.0)
    v = check("2.2", _recurse if f is None else f, show=False)
    assert v.status == "wrong" and words in v.message, v
    assert "must return one finite number (a float)" in v.message        # the expected type, named
    assert check("2.2", lambda v, a: (1 - 2 * a) * v, show=False).status == "correct"   # the kernel lives on


class _SlowFloat(float):
    def __float__(self):
        time.sleep(100)


class _ExitFloat(float):
    def __float__(self):
        sys.exit(0)


class _BadSequence(list):
    def __iter__(self):
        raise RuntimeError("no")


#: Answer objects whose conversion misbehaves, and huge arrays: (what, exercise, answer, words of the verdict).
BAD_OBJECTS = [
    ("__float__ sleeps", "1.1", _SlowFloat(1.0), "time limit of 1 s"),
    ("__float__ calls sys.exit", "1.1", _ExitFloat(1.0), "called sys.exit(0)"),
    ("__iter__ raises", "9.1", _BadSequence([1.0] * 6), "raised RuntimeError"),
    ("14.3 with 10^6 samples", "14.3", np.full(10**6, 0.0), "array of shape (1000000,)"),
    ("14.3 with 10^4 samples", "14.3", np.zeros(10**4), "got 10000 samples"),
    ("9.1 with 10^7 numbers", "9.1", np.zeros(10**7), "array of shape (10000000,)"),
    ("11.1 as a list of 10^6 numbers", "11.1", [0.0] * 10**6, "more than 100000 values"),
]


@pytest.mark.parametrize("what, eid, answer, words", BAD_OBJECTS, ids=[b[0] for b in BAD_OBJECTS])
def test_an_answer_object_that_misbehaves_or_is_huge_is_refused(monkeypatch, what, eid, answer, words):
    monkeypatch.setattr(limits, "TIME_LIMIT_S", 1.0)
    v = check(eid, answer, show=False)
    assert v.status == "wrong" and words in v.message, v


@pytest.mark.parametrize("bad_id", [["1.1"], 1.1, None, ("6", "1")])
def test_an_exercise_id_that_is_not_a_string_is_named_as_such(bad_id):
    with pytest.raises(ParameterTypeError, match=r"exercise_id must be a str such as '6\.1'"):
        check(bad_id, 1.0, show=False)


# -- wrong types and shapes --------------------------------------------------------------------------------

def _wrong_forms():
    r91, r111 = np.asarray(model_answer("9.1")), np.asarray(model_answer("11.1"))
    r141, r151, r163 = float(model_answer("14.1")), tuple(model_answer("15.1")), model_answer("16.3")
    r153 = model_answer("15.3")
    v6, v3, pair = "list or 1-D array of 6 numbers", "list or 1-D array of 3 numbers", "list of 2 finite numbers"
    f163, f153 = "{'eps': rad/s, 'braking': True or False}", "{'band': rad, 'max_pulses': int}"
    return [
        ("9.1", r91.reshape(2, 3), v6), ("9.1", [list(r91[:3]), list(r91[3:])], v6), ("9.1", [str(x) for x in r91], v6),
        ("9.1", list(r91[:5]), v6), ("9.1", list(r91) + [0.0], v6), ("9.1", np.array([r91]), v6),
        ("11.1", [str(x) for x in r111], v3), ("11.1", r111.reshape(3, 1), v3), ("11.1", {"row": list(r111)}, v3),
        ("14.1", [str(r141)], "one finite number"), ("14.1", str(r141), "one finite number"),
        ("14.1", np.array([[r141]]), "one finite number"), ("14.1", [r141, r141], "one finite number"),
        ("15.1", [r151], pair), ("15.1", f"{r151[0]}, {r151[1]}", pair), ("15.1", r151 + (0.0,), pair),
        ("16.3", {**r163, "braking": str(r163["braking"])}, f163), ("16.3", {**r163, "braking": 1}, f163),
        ("16.3", {**r163, "eps": str(r163["eps"])}, f163), ("16.3", {"eps": r163["eps"]}, f163),
        ("16.3", {**r163, "extra": 1}, f163), ("16.3", [r163["eps"], r163["braking"]], f163),
        ("15.3", {**r153, "max_pulses": float(r153["max_pulses"])}, f153),
        ("15.3", {**r153, "max_pulses": str(r153["max_pulses"])}, f153),
        ("15.3", {**r153, "band": str(r153["band"])}, f153),
        ("14.3", [str(x) for x in np.zeros(100)], "list or 1-D array of 1 to"),
        ("14.3", np.zeros((100, 2)), "list or 1-D array of 1 to"), ("14.3", [], "list or 1-D array of 1 to"),
        ("1.2", "True", "True or False (a bool)"), ("1.2", 1, "True or False (a bool)"),
        ("2.2", 0.5, "answer with a function f(v, alpha)"), ("3.3", [0.5], "answer with a function rho(alpha, beta, D)"),
    ]


#: How many wrong forms :func:`_wrong_forms` lists (built in the test: the references take time).
N_WRONG_FORMS = 32


def test_every_wrong_form_is_refused_with_the_expected_type_and_shape_named():
    forms = _wrong_forms()
    assert len(forms) == N_WRONG_FORMS
    accepted = [(eid, a, str(v)) for eid, a, words in forms
                if (v := check(eid, a, show=False)).status != "wrong" or words not in v.message]
    assert not accepted, accepted


# -- bounded caches ---------------------------------------------------------------------------------------

def test_the_design_caches_are_bounded_lru():
    """Distinct answers to 10.4 each add a design: the caches keep CACHE_SIZE entries, the newest ones."""
    for cache in (partII_lp._params, partII_lp._design):
        assert cache.cache_info().maxsize == partII_lp.CACHE_SIZE
    base = partII_lp._params().Umax
    for k in range(partII_lp.CACHE_SIZE + 20):
        partII_lp._params(Umax=base * (1 + 1e-3 * (k + 1)))
    info = partII_lp._params.cache_info()
    assert info.currsize == partII_lp.CACHE_SIZE
    hits = info.hits
    partII_lp._params(Umax=base * (1 + 1e-3 * (partII_lp.CACHE_SIZE + 20)))     # the newest is kept
    assert partII_lp._params.cache_info().hits == hits + 1
    misses = partII_lp._params.cache_info().misses
    partII_lp._params(Umax=base * (1 + 1e-3))                                    # the oldest was dropped
    assert partII_lp._params.cache_info().misses == misses + 1
