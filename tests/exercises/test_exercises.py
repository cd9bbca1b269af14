"""Every registered exercise, through the one front end ``workbook.teaching.exercises.check``.

The properties every checker shares are tested here, and only here (the files
of the Parts test what is particular to their checkers). For each exercise:
its model solution (executed in a namespace holding only its notebook's
imports, once per test process: :func:`exercise_support.model_answer`) is
graded *correct*; ``None`` is *not attempted* (at once, nothing computed, for
the exercises registered with an ``unattempted`` message); junk answers (a
string, an object, NaN, a list, a dict) are *wrong* without raising; a
perturbed answer is rejected and its hint does not hold the reference value.
The checkers of notebooks 06, 07, 14-16 also reject a typical wrong answer each
(wrong sign, forgotten factor, parameter outside its range, wrong unit). The
committed notebooks keep every answer ``None`` in exactly one answer cell.
"""
from __future__ import annotations

import math
import re
import time

import nbformat
import numpy as np
import pytest

from exercise_support import IDS, NOTEBOOKS, REGISTRY, SOLUTIONS, model_answer
from workbook.core.errors import ParameterError
from workbook.teaching.exercises import check, known_exercises
from workbook.teaching.exercises.grading import Verdict

#: Answers of no exercise's type: each checker grades them *wrong* and never raises.
JUNK = ("not a number", object(), math.nan, [1.0, 2.0], {"x": 1})


def _numbers(x):
    """The finite float entries of a reference answer (empty for non-numeric answers)."""
    if isinstance(x, (bool, np.bool_)) or callable(x) or isinstance(x, (str, dict)):
        return []
    try:
        a = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    except (TypeError, ValueError):
        return []
    return [float(v) for v in a[:20] if math.isfinite(v)]


def _perturbed(ref):
    """Typical wrong answers derived from the reference: sign, factor 2, unit (x 1000), negation."""
    if isinstance(ref, (bool, np.bool_)):
        return [not ref]
    nums = _numbers(ref)
    if not nums or isinstance(ref, dict):
        return []
    arr = np.asarray(ref, dtype=float)
    if isinstance(ref, (int, np.integer)):
        return [int(ref) + 5, -int(ref) - 5, 2 * int(ref) + 10]
    return [x if arr.ndim else float(x) for x in (-arr - 1.0, 2 * arr + 1.0, 1000 * arr + 1.0)]


@pytest.mark.parametrize("exercise_id", IDS)
def test_model_solution_is_correct_and_none_is_not_attempted(exercise_id, capsys):
    checker = REGISTRY[exercise_id].checker
    if hasattr(checker, "__wrapped__"):      # registered with ``unattempted``: None is answered, the checker not run
        t0 = time.perf_counter()
        fast = checker(None)
        elapsed = time.perf_counter() - t0
        assert fast.status == "not attempted" and elapsed < 0.05, f"{exercise_id}: None took {elapsed:.3f} s"
    none = check(exercise_id, None)         # (the front end's first display imports IPython: not timed)
    assert isinstance(none, Verdict) and none.status == "not attempted", str(none)
    v = check(exercise_id, model_answer(exercise_id))
    assert isinstance(v, Verdict) and v.status == "correct", str(v)
    assert f"exercise {exercise_id}" in capsys.readouterr().out          # shown as text outside Jupyter


@pytest.mark.parametrize("exercise_id", IDS)
def test_junk_is_wrong_without_raising(exercise_id):
    for answer in JUNK:
        v = REGISTRY[exercise_id].checker(answer)          # not through check(): that would hide an exception
        assert isinstance(v, Verdict) and v.status == "wrong", (exercise_id, answer, str(v))


@pytest.mark.parametrize("exercise_id", IDS)
def test_perturbed_answer_rejected_and_hint_hides_the_reference(exercise_id):
    ref = model_answer(exercise_id)
    candidates = _perturbed(ref)
    if not candidates:
        pytest.skip(f"{exercise_id}: answer of type {type(ref).__name__}; see the typical wrong answers")
    verdicts = []
    for c in candidates:              # up to the first graded wrong: only its hint is read (a check may simulate)
        verdicts.append(check(exercise_id, c, show=False))
        if verdicts[-1].status == "wrong":
            break
    wrong = [v for v in verdicts if v.status == "wrong"]
    assert wrong, f"{exercise_id}: no perturbation of the reference is graded wrong: {verdicts}"
    shown = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", wrong[0].message)]
    for r in _numbers(ref):
        if r != 0 and r != int(r):                  # whole numbers collide with equation and notebook numbers
            near = [s for s in shown if abs(s - r) <= 0.01 * abs(r)]
            assert not near, f"hint of {exercise_id} holds the reference {r:g}: {wrong[0].message}"


def _typical(exercise_id):
    """A typical wrong answer of the exercises of notebooks 06, 07, 14-16 (computed from the reference)."""
    import workbook.partII as p2
    from workbook.partII import rigid_body_min_time as rigid_bound
    ref = model_answer(exercise_id)
    p = p2.load_two_mass()
    return {
        "6.1": lambda: 1 - 2 * 0.6,                         # the ideal jump ratio: the pulse width forgotten
        "6.2": lambda: ref + 20,                            # every impulse counted, not only those of control (i)
        "6.3": lambda: ref * 1e6,                           # h in um instead of m
        "7.1": lambda: 2.077e4 / 22.15,                     # the factor sqrt(2) at the corner frequency forgotten
        "7.2": lambda: 22.15,                               # the paper's nominal damping, not the identified one
        "7.3": lambda: 10.0,                                # omega below D/2: kd < 0
        "14.1": lambda: ref * 1e3,                          # N mm instead of N m
        "14.2": lambda: -ref,                               # wrong sign
        "14.3": lambda: p2.decimate(p2.min_time(p).u, 5),   # the 1 ms profile decimated: exactly what misses
        "15.1": lambda: (ref[0], -ref[1]),                  # wrong sign of the amplitude
        "15.2": lambda: 2 * ref,                            # a factor 2
        "15.3": lambda: {"band": 10.0, "max_pulses": 4},    # band in mrad instead of rad
        "16.1": lambda: rigid_bound(p.J1 + p.J2, p.Umax, p.fc, 2 * p.x_f).t_min,   # the coasting bound (no braking)
        "16.2": lambda: ref * 1e3,                          # mrad instead of rad
        "16.3": lambda: {"eps": 1.0, "braking": False},     # eps above the cap (C2)
    }[exercise_id]()


@pytest.mark.parametrize("exercise_id", ["6.1", "6.2", "6.3", "7.1", "7.2", "7.3", "14.1", "14.2", "14.3", "15.1",
                                         "15.2", "15.3", "16.1", "16.2", "16.3"])
def test_typical_wrong_answer_is_wrong(exercise_id):
    v = check(exercise_id, _typical(exercise_id), show=False)
    assert v.status == "wrong", str(v)
    assert any(k in v.message for k in ("section", "eq.", "(C", "(F", "notebook")), v.message   # points somewhere


def test_unknown_id_lists_the_known_ones():
    with pytest.raises(ParameterError, match=r"exercise must be one of \[.*'6\.1'.*'16\.3'.*got '9\.9'"):
        check("9.9", 1.0)
    assert set(IDS) <= set(known_exercises())


def test_a_checker_error_becomes_a_wrong_verdict(monkeypatch):
    import dataclasses

    def broken(answer):
        raise RuntimeError("boom")
    monkeypatch.setitem(REGISTRY, "6.1", dataclasses.replace(REGISTRY["6.1"], checker=broken))
    v = check("6.1", 0.5, show=False)
    assert v.status == "wrong" and "RuntimeError" in v.message


def test_verdict_shows_as_html_in_a_kernel(monkeypatch):
    shown = []
    import IPython
    import IPython.display

    class Shell:
        kernel = object()
    monkeypatch.setattr(IPython, "get_ipython", lambda: Shell())
    monkeypatch.setattr(IPython.display, "display", shown.append)
    v = check("6.1", None)
    assert len(shown) == 1 and shown[0].status == v.status == "not attempted" and "not attempted" in v._repr_html_()
    assert v._ipython_display_() is None            # as the cell's value it adds nothing: shown once


@pytest.mark.parametrize("exercise_id", IDS)
def test_committed_notebook_has_one_answer_cell_set_to_none(exercise_id):
    ex = REGISTRY[exercise_id]
    nb = nbformat.read(NOTEBOOKS / f"{ex.notebook}.ipynb", as_version=4)
    pat = re.compile(rf"^{re.escape(ex.variable)}\s*=\s*None\b", re.M)
    code_cells = [c for c in nb.cells if c.cell_type == "code"]
    hits = [i for i, c in enumerate(code_cells) if pat.search(c.source)]
    assert len(hits) == 1, f"{ex.notebook}: {len(hits)} code cells set {ex.variable} = None"
    cell = code_cells[hits[0]]
    assert not re.search(rf"^{re.escape(ex.variable)}\s*=(?!\s*None\b)", cell.source, re.M)
    call = re.compile(rf"check\(\s*['\"]{re.escape(exercise_id)}['\"]\s*,\s*{ex.variable}\s*[,)]")
    near = cell.source + "".join(c.source for c in code_cells[hits[0] + 1:hits[0] + 2])
    assert call.search(near), f"{ex.notebook}: no check({exercise_id!r}, {ex.variable}) in or right after its cell"
    code = "".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "from workbook.teaching.exercises import check" in code


def test_the_package_holds_no_model_solution():
    """The registry carries checkers only; the model solutions are the course kit's (course/solutions.toml)."""
    from workbook.teaching.exercises.grading import Exercise
    assert "solution" not in Exercise.__dataclass_fields__
    assert set(SOLUTIONS) == set(REGISTRY)


def test_hidden_test_catches_a_function_that_only_memorised_the_visible_cases():
    """Exercise 2.2: a lookup table of the visible check's cases passes check() but not the hidden cases."""
    from workbook.teaching.exercises import check
    from workbook.teaching.exercises.hidden import HiddenTestFailure, hidden_test
    model_fn = model_answer("2.2")
    table = {(v, a): model_fn(v, a) for v in (20.0, -7.5, 0.3) for a in (0.55, 0.75, 0.95)}
    memorised = lambda v, a: table.get((v, a), 0.0)  # noqa: E731
    assert check("2.2", memorised, show=False)
    sol = SOLUTIONS["2.2"]
    assert sol.hidden_cases and not set(sol.hidden_cases) & set(table)
    hidden_test("2.2", model_fn, model=sol.code, cases=sol.hidden_cases)
    with pytest.raises(HiddenTestFailure, match="hidden case"):
        hidden_test("2.2", memorised, model=sol.code, cases=sol.hidden_cases)
    with pytest.raises(HiddenTestFailure, match="not correct"):
        hidden_test("2.2", lambda v, a: 0.0)


#: Exercises whose answer is one or more non-integer numbers, with one right value (not a design range):
#: every usual slip (grading.SLIPS) must be named in the hint. Kept equal to the registry by the test below.
SLIP_IDS = ["1.1", "1.3", "1.4", "3.4", "4.1", "5.2", "5.3", "6.1", "7.1", "7.2", "8.1", "8.2", "8.3", "10.2", "10.3",
            "11.1", "11.2", "11.3", "12.1", "13.1", "13.2", "13.3", "14.1", "14.2", "15.1", "15.2", "16.1", "16.2"]
#: Answers asked as a magnitude (|...|): the sign is not a slip there.
MAGNITUDES = {"11.3"}


def _slip_candidate(eid) -> bool:
    """Is exercise ``eid`` one of :data:`SLIP_IDS` (numeric, not integer-valued, no zero entry, not a design)?"""
    if REGISTRY[eid].kind == "design":
        return False
    a = model_answer(eid)
    if isinstance(a, (bool, np.bool_, str, dict)) or callable(a):
        return False
    arr = np.asarray(a, dtype=float).reshape(-1)
    return not (np.all(arr == np.round(arr)) or np.any(arr == 0))


def test_slip_ids_are_every_numeric_exercise():
    assert SLIP_IDS == [eid for eid in IDS if _slip_candidate(eid)]


@pytest.mark.parametrize("eid", SLIP_IDS)
def test_every_usual_slip_gets_its_own_hint_without_the_reference(eid):
    """Each factor of SLIPS applied to the model answer is graded wrong with that slip named, never the value."""
    from workbook.teaching.exercises.grading import SLIPS
    arr = np.asarray(model_answer(eid), dtype=float).reshape(-1)
    shown = {f"{x:.{d}g}" for x in arr for d in (3, 4, 6)} | {f"{abs(x):.{d}g}" for x in arr for d in (3, 4, 6)}
    for factor, what in SLIPS:
        if factor == -1.0 and eid in MAGNITUDES:
            continue
        slipped = factor * arr
        v = check(eid, slipped.tolist() if arr.size > 1 else float(slipped[0]), show=False)
        assert v.status == "wrong", (eid, factor, v)
        # with a wide "correct" tolerance (5 %) the factors 60 and 180/pi (4.5 % apart) cannot be told apart
        named = [f for f, w in SLIPS if w in v.message]
        assert named and abs(named[0] / factor - 1) <= 0.05, (eid, factor, v.message)
        leaked = [s for s in shown if len(s.lstrip("-")) > 2 and s in v.message]
        assert not leaked, (eid, factor, leaked, v.message)


def test_a_ruled_out_method_is_named_not_close():
    """6.1's first-order form and 16.1's no-braking and frictionless bounds are wrong answers with a name."""
    from workbook.partI.pulses import velocity_ratio_pulse
    from workbook.partII import load_two_mass, rigid_body_min_time
    first_order = check("6.1", velocity_ratio_pulse(0.6, 35.0, 2e-3, order="first"), show=False)
    assert first_order.status == "wrong" and "first-order form" in first_order.message
    p = load_two_mass()
    J = p.J1 + p.J2
    no_braking = check("16.1", rigid_body_min_time(J, p.Umax, p.fc, 2 * p.x_f, braking=False).t_min, show=False)
    assert no_braking.status == "wrong" and "without braking" in no_braking.message
    frictionless = check("16.1", 2 * math.sqrt(2 * p.x_f * J / p.Umax), show=False)   # bang-bang, fc = 0, 2 x_f
    assert frictionless.status == "wrong" and "frictionless" in frictionless.message


@pytest.mark.parametrize("eid, wrong_arity", [("2.2", lambda v: v), ("3.2", lambda r, s: r),
                                              ("3.3", lambda alpha, beta: 0.5)])
def test_a_function_with_the_wrong_signature_is_told_so(eid, wrong_arity):
    v = check(eid, wrong_arity, show=False)
    assert v.status == "wrong" and "argument" in v.message and "cannot take them" in v.message


#: Design exercises answered with one number: a working design times 1000 is a slip the hint names.
DESIGN_IDS = ["2.4", "4.3", "6.3", "7.3", "8.4", "9.4", "10.4", "11.5", "13.4"]


def test_design_ids_are_every_one_number_design():
    ones = [eid for eid in IDS if REGISTRY[eid].kind == "design"
            and isinstance(model_answer(eid), (int, float)) and not isinstance(model_answer(eid), bool)]
    assert DESIGN_IDS == ones


@pytest.mark.parametrize("eid", DESIGN_IDS)
def test_a_working_design_in_the_wrong_unit_is_named_as_a_slip(eid):
    v = check(eid, 1000 * model_answer(eid), show=False)
    assert v.status == "wrong" and "a factor 1000 too large" in v.message, v


#: Exercises answered with a count (a whole number, not a design).
COUNT_IDS = ["2.3", "4.2", "5.1", "5.4", "6.2", "9.2", "9.3", "10.1", "12.4"]


def test_count_ids_are_every_count_exercise():
    counts = [eid for eid in IDS if REGISTRY[eid].kind != "design" and isinstance(model_answer(eid), int)
              and not isinstance(model_answer(eid), bool)]
    assert COUNT_IDS == counts


@pytest.mark.parametrize("eid", COUNT_IDS)
def test_a_count_off_by_a_factor_2_or_the_sign_is_named(eid):
    ref = model_answer(eid)
    for wrong, what in ((2 * ref, "factor 2 too large"), (-ref, "sign")):
        v = check(eid, wrong, show=False)
        if v.status == "close":          # a small count: twice it is within the close band
            continue
        assert v.status == "wrong" and what in v.message, (eid, wrong, v)
