"""The graders of notebooks 01-03 (exercises ``"1.1"`` ... ``"3.5"``).

The graders of notebooks 04, 05 and 12 are in :mod:`workbook.teaching.exercises.partI_apps`;
the plants and the stop ratios some of them use (:func:`~workbook.partI.random_damping`,
:func:`~workbook.partI.design_plants`, :func:`~workbook.partI.stop_ratios`) are Part I's.

Every checker takes the student's answer and returns a
:class:`~workbook.teaching.exercises.grading.Verdict`. It computes its reference from the
package when it is called, mostly by simulation (never a stored number),
answers *not attempted* for ``None`` and never raises on an answer. A wrong
answer gets a hint that names the notebook and the equation or cell to use,
never the answer, an interval around it or code. Notebooks call them through
:func:`workbook.teaching.exercises.check`; the model solutions are the course
kit's (``course/solutions.toml``), not the package's.
"""
from __future__ import annotations

import math

from ...core.errors import ParameterError
from ...core.sampled import simulate_sampled
from ...partI import (DampedMass, ImpulseLaw, SampledImpulseController, beta_interval, design_plants,
                      simulate_ideal, stop_ratios)
from .grading import Verdict, exercise, grade_bool, grade_int, grade_number, parse_number
from .limits import AnswerFunction, freeze
from .variants import parameters

__all__: list[str] = []

_NB = {1: "01_free_motion_phase_plane", 2: "02_position_zero_crossing_alpha",
       3: "03_velocity_zero_crossing_beta", 4: "04_numerical_example", 5: "05_linear_axis_case_study",
       12: "12_explorer_partI"}
_X0 = (-0.3, 20.0)


def _not_attempted(eid: str, what: str) -> Verdict:
    return Verdict(eid, "not attempted", f"set the answer ({what}) and run the cell again")


def _as_function(eid: str, answer, cases, what: str, hint: str):
    """``answer`` called on ``cases`` under the limits (an :class:`AnswerFunction`), or the verdict refusing it."""
    if answer is None:
        return _not_attempted(eid, "a function")
    if not callable(answer):
        return Verdict(eid, "wrong", f"answer with a function {what}, written with lambda or def, got "
                                     f"{type(answer).__name__} {answer!r:.40}. " + hint)
    answer = freeze(answer, cases)             # called here in a child process, under a time and memory limit
    if answer.binds is False:
        n = len(cases[0])
        return Verdict(eid, "wrong", f"the exercise calls {what} with {n} argument{'s' if n != 1 else ''}; "
                                     f"{answer.name}{answer.signature} cannot take them")
    failed = [(c, answer.failure(*c)) for c in cases if answer.failure(*c) is not None]
    if failed:
        args, why = failed[0]
        return Verdict(eid, "wrong", f"{what} must return one finite number (a float); on {args} your function "
                                     f"{why} ({len(failed)} of {len(cases)} cases failed). " + hint)
    return answer


def _grade_function(eid: str, answer, cases, reference, hint: str, what: str, rel: float = 1e-6) -> Verdict:
    """Compare a student's function ``what`` (e.g. ``"f(v, alpha)"``) with ``reference`` on every tuple of ``cases``."""
    answer = _as_function(eid, answer, cases, what, hint)
    if not isinstance(answer, AnswerFunction):
        return answer
    bad = [c for c in cases if not math.isclose(answer(*c), reference(*c), rel_tol=rel, abs_tol=1e-12)]
    if not bad:
        return Verdict(eid, "correct", f"agrees with the simulation in all {len(cases)} cases")
    return Verdict(eid, "wrong", f"differs in {len(bad)} of {len(cases)} cases. " + hint)


# ---------------------------------------------------------------- notebook 01: free motion
@exercise("1.1", _NB[1], "compute", variable="answer_1_1")
def _ex_1_1(answer) -> Verdict:
    """D* (1/s) for which free motion from (-0.3 m, 20 m/s) comes to rest at x = 0."""
    from scipy.optimize import brentq
    ref = brentq(lambda D: DampedMass(D).equilibrium_set(_X0)[0], 1.0, 1000.0)
    return grade_number("1.1", answer, ref, "1/s", "notebook 01, first section: free motion with constant D "
                        "comes to rest at a position you can write down; ask for which D it is the origin")


@exercise("1.2", _NB[1], "predict", variable="answer_1_2")
def _ex_1_2(answer) -> Verdict:
    """True/False: from (-0.3 m, 20 m/s), free motion overshoots the origin for every D in [20, 35] 1/s."""
    ref = bool(DampedMass(27.5, 20.0, 35.0).equilibrium_set(_X0)[0] > 0)
    return grade_bool("1.2", answer, ref, "notebook 01: compare the left end of the set E_x with the origin, "
                      "or compare the damping of the previous exercise with the damping range")


@exercise("1.3", _NB[1], "derive", variable="answer_1_3")
def _ex_1_3(answer) -> Verdict:
    """Velocity (m/s) at which free motion with D = 27.5 1/s from (-0.3 m, 20 m/s) crosses x = 0."""
    from scipy.optimize import brentq
    m = DampedMass(27.5)
    t0 = brentq(lambda t: m.free_motion(_X0, [t])[0][0], 0.0, 1.0)
    ref = float(m.free_motion(_X0, [t0])[1][0])
    return grade_number("1.3", answer, ref, "m/s", "notebook 01: integrate eq. (1) with u = 0 once over "
                        "time; the velocity is then linear in the position, the free-motion line of eq. "
                        "(14); evaluate it at x = 0", rel_correct=1e-6)


@exercise("1.4", _NB[1], "compute", variable="answer_1_4")
def _ex_1_4(answer) -> Verdict:
    """Width (m) of the set E_x of rest positions from (-0.2 m, 10 m/s) for D in [20, 35] 1/s.

    Another start than the notebook's worked example (-0.3 m, 20 m/s), whose E_x the notebook prints;
    a per-student variant (:mod:`~workbook.teaching.exercises.variants`) changes the start."""
    q = parameters("1.4")
    lo, hi = DampedMass(27.5, 20.0, 35.0).equilibrium_set([q["x0"], q["v0"]])
    return grade_number("1.4", answer, hi - lo, "m", "notebook 01, the set E_x in the introduction: its ends "
                        "belong to the two damping bounds (where the free-motion line (14) meets the axis); subtract them "
                        "for this start")


# ---------------------------------------------------------------- notebook 02: control (i)
def _first_jump(alpha: float, v0: float) -> float:
    """v+ of control (i) at the first crossing, from the exact hybrid simulation (start 0.1 m before 0)."""
    x0 = -0.1 * math.copysign(1.0, v0)
    D = 0.5 * abs(v0) / 0.1   # reaches x = 0 with half the start velocity
    law = ImpulseLaw(alpha, 1.0, v_stop=1e-12, x_deadband=10.0, max_impulses=1)
    e = simulate_ideal(DampedMass(D), law, [x0, v0], 10.0).events[0]
    return e.v_after / e.v_before * v0


@exercise("2.1", _NB[2], "compute", variable="answer_2_1")
def _ex_2_1(answer) -> Verdict:
    """Velocity (m/s) right after control (i) with alpha = 0.75 at a crossing with 20 m/s."""
    return grade_number("2.1", answer, _first_jump(0.75, 20.0), "m/s", "notebook 02, introduction: the "
                        "jump map of eq. (12) with the weight of eq. (6)")


_CASES_2_2 = tuple((v, a) for v in (20.0, -7.5, 0.3) for a in (0.55, 0.75, 0.95))


@exercise("2.2", _NB[2], "derive", variable="answer_2_2", cases=_CASES_2_2)
def _ex_2_2(answer) -> Verdict:
    """The jump map (12) as a function ``f(v, alpha)`` -> velocity right after control (i)."""
    return _grade_function("2.2", answer, _CASES_2_2, lambda v, a: _first_jump(a, v),
                           "notebook 02, introduction: integrate eq. (7) over the impulse, with the weight "
                           "of eq. (6) and the sign of the velocity", "f(v, alpha)", rel=1e-9)


def _chain(alpha: float):
    law = ImpulseLaw(alpha, 20.0, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    return simulate_sampled(DampedMass(27.5), SampledImpulseController(law, 1e-4), list(_X0), 0.2, 1e-4)


@exercise("2.3", _NB[2], "predict", variable="answer_2_3", points=2)
def _ex_2_3(answer) -> Verdict:
    """Control-(i) impulses of the sampled law at 10 kHz with alpha = 0.95 (setup of the last cell of 02)."""
    return grade_int("2.3", answer, _chain(0.95).count("i"), "notebook 02, the last section: each sampled "
                     "crossing shrinks the velocity by the ratio of eq. (12); count how many crossings "
                     "bring the first crossing velocity down to the dead band", close=1)


@exercise("2.4", _NB[2], "design", variable="answer_2_4", points=2)
def _ex_2_4(answer) -> Verdict:
    """An alpha in [0.6, 0.9] for which the sampled chain of 02's last cell needs at most 8 impulses (i)."""
    if answer is None:
        return _not_attempted("2.4", "a number alpha")
    a = parse_number(answer)
    hint = ("notebook 02, the last section: the count formula there, solved for alpha with the count "
            "set to the limit")
    if a is None or not 0.6 <= a <= 0.9:
        return Verdict("2.4", "wrong", "answer with an alpha within the paper's recommended range. " + hint)
    n = _chain(a).count("i")
    if n <= 8:
        return Verdict("2.4", "correct", f"{n} impulses of control (i)")
    return Verdict("2.4", "close" if n <= 10 else "wrong", f"{n} impulses of control (i). " + hint)


# ---------------------------------------------------------------- notebook 03: control (ii), design
@exercise("3.1", _NB[3], "compute", variable="answer_3_1")
def _ex_3_1(answer) -> Verdict:
    """True/False: alpha = 0.65, beta = 20 1/s lies in the design region for D = 22.15 1/s +- 50 %."""
    lo, hi = beta_interval(0.65, 0.5 * 22.15, 1.5 * 22.15)
    return grade_bool("3.1", answer, lo < 20.0 < hi, "notebook 03, the design region after the cycle map: "
                      "the damping range is the nominal value minus and plus half of it; compare beta with "
                      "both ends of the interval for this alpha")


_CASES_3_2 = ((2.2,), (3.0,), (5.0,), (9.0,))


@exercise("3.2", _NB[3], "derive", variable="answer_3_2", points=2, cases=_CASES_3_2)
def _ex_3_2(answer) -> Verdict:
    """Largest alpha with a non-empty beta interval, as a function f(r) of r = D_max / D_min > 1."""
    hint = ("notebook 03, the design region after the cycle map: write its two bounds with D_max = r D_min "
            "and find the alpha at which they meet")
    answer = _as_function("3.2", answer, _CASES_3_2, "f(r)", hint)
    if not isinstance(answer, AnswerFunction):
        return answer
    for (r,) in _CASES_3_2:
        a_max = answer(r)
        if not 0.5 < a_max < 1:
            return Verdict("3.2", "wrong", hint)
        for a in (a_max - 2e-3, a_max + 2e-3):
            if 0.5 < a < 1:
                lo, hi = beta_interval(a, 1.0, r)
                if (lo < hi) != (a < a_max):
                    return Verdict("3.2", "wrong", hint)
    return Verdict("3.2", "correct", "the region closes where your function says, for every r tried")


def _ideal_rho(alpha: float, beta: float, D: float) -> float:
    """Ratio of the second to the first stop of the exact ideal law at constant D (from rest at -0.3 m)."""
    law = ImpulseLaw(alpha, beta, v_stop=1e-12, max_impulses=4)
    return stop_ratios(simulate_ideal(DampedMass(D), law, [-0.3, 0.0], 50.0))[0]


_CASES_3_3 = tuple((a, b, D) for a in (0.6, 0.9) for b, D in ((20.0, 25.0), (20.0, 10.0), (30.0, 35.0)))


@exercise("3.3", _NB[3], "derive", variable="answer_3_3", points=2, cases=_CASES_3_3)
def _ex_3_3(answer) -> Verdict:
    """The cycle ratio as a function rho(alpha, beta, D), for kicks that cross (beta > D / 2)."""
    return _grade_function("3.3", answer, _CASES_3_3, _ideal_rho, "notebook 03, the cycle map: follow one cycle "
                           "through eq. (14), then eq. (12), then eq. (14) again", "rho(alpha, beta, D)", rel=1e-6)


@exercise("3.4", _NB[3], "predict", variable="answer_3_4")
def _ex_3_4(answer) -> Verdict:
    """Growth of |x*| per cycle of the ideal law with alpha = 0.8, beta = 25 1/s at constant D = 12 1/s.

    Not the side-by-side cell's design (alpha = 0.9, beta = 20 1/s, D = 10 1/s), whose ratio the notebook prints;
    a per-student variant changes the three numbers."""
    q = parameters("3.4")
    return grade_number("3.4", answer, _ideal_rho(q["alpha"], q["beta"], q["D"]), "-", "notebook 03, the cycle map: "
                        "evaluate the cycle ratio for this design and damping", rel_correct=1e-4)


@exercise("3.5", _NB[3], "design", variable="answer_3_5", points=3)
def _ex_3_5(answer) -> Verdict:
    """(alpha, beta) for D in [20, 35] 1/s: the ideal law from rest at -0.3 m settles in 1 mm with <= 6 impulses."""
    if answer is None:
        return _not_attempted("3.5", "a pair alpha, beta")
    hint = ("notebook 03, the cycle map: every cycle costs two impulses and shrinks the stop by at most the "
            "cycle ratio at the lower damping bound; ask how small that ratio must be for three cycles, and "
            "keep the kick crossing for every damping")
    pair = parse_number(answer, size=2)
    try:
        if pair is None:
            raise ParameterError(f"not a pair of numbers: {answer!r}")
        law = ImpulseLaw(float(pair[0]), float(pair[1]), v_stop=1e-6, x_deadband=1e-3, max_impulses=50)
    except Exception:  # not a pair, or outside the ranges of eq. (6)
        return Verdict("3.5", "wrong", "answer with a pair alpha, beta with alpha between one half and one "
                                       "and beta positive. " + hint)
    runs = [simulate_ideal(p, law, [-0.3, 0.0], 3.0) for p in design_plants()]
    n = max(r.n_events if r.termination == "settled" else 10**6 for r in runs)
    if n <= 6:
        return Verdict("3.5", "correct", f"at most {n} impulses on all three plants")
    return Verdict("3.5", "close" if n <= 8 else "wrong",
                   ("up to " + str(n) + " impulses. " if n < 10**6 else "does not settle on every plant. ")
                   + hint)
