"""The graders of notebooks 08-11 and 13 (exercises ``"8.1"`` ... ``"13.4"``).

Each checker registers with :func:`~workbook.teaching.exercises.grading.exercise`, computes
its reference from the package when the answer is given (never from a stored
number; a ``None`` answer is *not attempted* at once) and returns a
:class:`~workbook.teaching.exercises.grading.Verdict`. Hints name the notebook and the
equation or cell, never the answer. :func:`workbook.teaching.exercises.check` is the front end.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ...core.roots import bracketed_root
from ...partII import (FAST_SOLVERS, decimate, design_model, discretize, fc_sensitivity, lifted_lp, load_two_mass,
                       min_time, papwc_pulse, perturbed_plant, predict_states, rigid_body_min_time,
                       rigid_pulse_displacement, sensitivity_matrices_paper, simulate_stickslip, stiffness_sweep,
                       verify_profile)
from ...partII.experiments.creep_margin import SURVIVE_FACTOR, eps_cap, exact_misses, linear_miss
from .grading import Verdict, describe, exercise, find_slip, grade_bool, grade_int, grade_number, parse_number

__all__: list[str] = []

_SMALL = dict(x_f=0.05, T=0.005)          # the small problem of notebook 09
_NB = {"8": "08_two_mass_friction_model", "9": "09_lp_constraint_buildup", "10": "10_minimum_time_bisection",
       "11": "11_robust_sensitivity_states", "13": "13_explorer_partII"}
#: What each answer is: a unit (a number), or "int", "bool", "vector".
_ANSWER = {"8.1": "rad/s", "8.2": "rad", "8.3": "s", "8.4": "N m", "9.1": "vector", "9.2": "int", "9.3": "int",
           "9.4": "N m", "10.1": "int", "10.2": "rad/s", "10.3": "N m/s", "10.4": "N m", "10.5": "bool",
           "11.1": "vector", "11.2": "rad/(N m)", "11.3": "rad", "11.4": "bool", "11.5": "rad/s",
           "13.1": "mrad", "13.2": "-", "13.3": "mrad", "13.4": "int"}


def _unattempted(eid):
    """The *not attempted* message of ``eid``, worded for its kind of answer (:data:`_ANSWER`)."""
    what = _ANSWER[eid]
    if what == "vector":
        return "set the answer (a list or array) and run the cell again"
    grade = {"int": grade_int, "bool": grade_bool}.get(what, lambda *a: grade_number(*a[:3], what, ""))
    return grade(eid, None, 0, "").message


#: Exercise id -> its message for a ``None`` answer (given without computing the reference).
_NONE = {eid: _unattempted(eid) for eid in _ANSWER}
#: Entries kept by each cache of parameters and designs (least recently used dropped): the designs
#: the references need (about 30: exercise 10.4's bisection, 13.x's explorer runs) and a few answers.
CACHE_SIZE = 64


@lru_cache(maxsize=CACHE_SIZE)
def _params(**changes):
    p = load_two_mass()
    return p.replace(**changes) if changes else p


@lru_cache(maxsize=CACHE_SIZE)
def _design(design="nominal", T=None, eps=None, **changes):
    return min_time(_params(**changes), design=design, T=T, eps_velocity=eps, solvers=FAST_SOLVERS)


def _vector(eid, answer, ref, hint, wrong_refs=()):
    """Grade an array answer against ``ref``; ``wrong_refs`` are ``(array, hint)`` of known slips."""
    a = parse_number(answer, size=None)
    if a is None or a.shape != ref.shape:
        got = describe(answer) if a is None else f"{a.size} numbers"
        return Verdict(eid, "wrong", f"answer with a list or 1-D array of {ref.size} numbers, got {got}")
    scale = np.abs(ref).max()
    if np.allclose(a, ref, rtol=1e-6, atol=1e-9 * scale):
        return Verdict(eid, "correct", np.array2string(a, precision=4))
    for other, why in wrong_refs:
        if np.allclose(a, other, rtol=1e-6, atol=1e-9 * scale):
            return Verdict(eid, "wrong", why)
    slip = find_slip(a, ref)
    return Verdict(eid, "wrong", hint if slip is None else f"{slip}. {hint}")


# -- notebook 08 ---------------------------------------------------------------------------------

@exercise("8.1", _NB["8"], "compute", unattempted=_NONE["8.1"])
def _ex_8_1(answer):
    """Natural frequency of the slipping two-mass system (rad/s)."""
    return grade_number("8.1", answer, _params().plant().omega_n, "rad/s",
                        "notebook 08, section 1: eq. (1) without friction; the relative coordinate "
                        "theta1 - theta2 oscillates with the reduced inertia")


@exercise("8.2", _NB["8"], "predict", unattempted=_NONE["8.2"])
def _ex_8_2(answer):
    """PWC displacement (rad) of the lumped rigid body for the demo's first pulse (Umax, 60 ms)."""
    p = _params()
    return grade_number("8.2", answer, rigid_pulse_displacement(0.06, p.Umax, p.J1 + p.J2, p.fc), "rad",
                        "notebook 08, section 4: accelerate at (Umax - fc)/J during the pulse, then "
                        "coast on friction alone; J is the sum of both inertias")


@exercise("8.3", _NB["8"], "derive", unattempted=_NONE["8.3"])
def _ex_8_3(answer):
    """Rigid-body bound of the LP's model (s) for a half-radian manoeuvre."""
    p = _params()
    return grade_number("8.3", answer, rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, 0.5).t_min, "s",
                        "notebook 08, eq. (R1): full torque, then coast on +fc; the distance is the sum "
                        "of the two triangle areas under the velocity")


@exercise("8.4", _NB["8"], "design", unattempted=_NONE["8.4"])
def _ex_8_4(answer):
    """PAPWC: amplitude (N m) of the whole-sample pulse (5 ms samples) that moves the rigid body 0.1 rad."""
    p = _params()
    return grade_number("8.4", answer, papwc_pulse(0.1, p.Umax, p.J1 + p.J2, p.fc, 0.005)[1], "N m",
                        "notebook 08, section 4: round the PWC width up to whole samples, then solve the "
                        "displacement formula for the amplitude (a quadratic)")


# -- notebook 09 ---------------------------------------------------------------------------------

@exercise("9.1", _NB["9"], "derive", unattempted=_NONE["9.1"])
def _ex_9_1(answer):
    """The last row (row N = 6) of V in eq. (7), corrected, for the small problem of notebook 09."""
    m = design_model(_params(**_SMALL))
    cab = [(np.linalg.matrix_power(m.Ad, j) @ m.Bd)[2] for j in range(5)]   # C A^j B, j = 0..4
    ref = -np.array(cab[::-1] + [0.0])
    printed = -np.array([cab[4]] + cab[::-1][:4] + [0.0])                          # C A^(N-2) B twice
    return _vector("9.1", answer, ref, "notebook 09, eqs. (5) and (7): write omega1 at sample N by stepping "
                   "the recursion; each earlier input is propagated one more power of A",
                   [(printed, "that is the row as printed; notebook 09 states the erratum of eq. (7)")])


@exercise("9.2", _NB["9"], "compute", unattempted=_NONE["9.2"])
def _ex_9_2(answer):
    """Number of nonzero entries of V in eq. (7) for N = 100."""
    ref = int(np.count_nonzero(lifted_lp(design_model(_params(**_SMALL)), 100).V))
    return grade_int("9.2", answer, ref, "notebook 09, eq. (7): count the entries of the first row, then "
                     "those of each lower-triangular row, and add", close=2)


@exercise("9.3", _NB["9"], "predict", unattempted=_NONE["9.3"])
def _ex_9_3(answer):
    """Smallest N the rigid-body bound allows for the small problem (0.05 rad, T = 5 ms)."""
    p = _params(**_SMALL)
    ref = math.ceil(rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f).t_min / p.T - 1e-12)
    return grade_int("9.3", answer, ref, "notebook 08, eq. (R1) for the small target, then the whole number "
                     "of samples that covers it", close=1)


@exercise("9.4", _NB["9"], "design", unattempted=_NONE["9.4"])
def _ex_9_4(answer):
    """Umax (N m) for which the small manoeuvre's rigid-body bound is 0.2 s."""

    p = _params()
    ref = bracketed_root(lambda U: rigid_body_min_time(p.J1 + p.J2, U, p.fc, 0.05).t_min - 0.2, 1.01 * p.fc,
                         100 * p.Umax, what="Umax of a 0.2 s rigid-body bound")
    return grade_number("9.4", answer, ref, "N m", "notebook 08, eq. (R1): solve the bound for the "
                        "acceleration, then for the torque", rel_correct=2e-3)


# -- notebook 10 ---------------------------------------------------------------------------------

@exercise("10.1", _NB["10"], "compute", unattempted=_NONE["10.1"])
def _ex_10_1(answer):
    """LPs of the paper's plain bisection from the bracket of notebook 10."""
    r = _design()
    lo, hi, ref = int(r.lower_bound / r.T), int(1.3 * r.N), 0
    while hi - lo > 1:                       # feasible iff N >= r.N: the LPs' answers are known
        mid, ref = (lo + hi) // 2, ref + 1
        lo, hi = (lo, mid) if mid >= r.N else (mid, hi)
    return grade_int("10.1", answer, ref, "notebook 10, the cross-check cell: each LP halves the bracket; "
                     "count halvings until it is one sample wide", close=1)


@exercise("10.2", _NB["10"], "compute", unattempted=_NONE["10.2"])
def _ex_10_2(answer):
    """Lowest interior local minimum of omega1 (rad/s), exact plant, nominal profile (FAST_SOLVERS)."""
    r = _design()
    ref = verify_profile(_params(), r.u, r.T, t_after=0.0).min_omega1_interior[0]
    return grade_number("10.2", answer, ref, "rad/s", "notebook 10, verification section: not the zero at "
                        "the start or at t_f (the target) but the lowest local minimum strictly inside",
                        rel_correct=1e-2, rel_close=0.2)


@exercise("10.3", _NB["10"], "predict", unattempted=_NONE["10.3"])
def _ex_10_3(answer):
    """Slope du/dt (N m/s) of the spring-compensation ramp, predicted from omega2; graded on the LP's ramp."""
    r, p = _design(), _params()
    sel = np.nonzero((r.x[2, :-1] < 0.02) & (np.arange(r.N) > 10) & (r.u > 1.2 * p.fc))[0]
    ref = float(np.polyfit(sel * r.T, r.u[sel], 1)[0])
    return grade_number("10.3", answer, ref, "N m/s", "notebook 10, spring-compensation section: "
                        "differentiate the compensation law in time with mass 1 almost at rest",
                        rel_correct=0.05, rel_close=0.25)


def _umax_for(t_target, T):
    """Smallest Umax (N m) whose LP at sample time T finishes by t_target (bisection, 1e-3 relative)."""
    p = _params()
    lo, hi = p.Umax, 3 * p.Umax
    while hi / lo - 1 > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _design(T=T, Umax=mid).t_min <= t_target + 1e-12 else (mid, hi)
    return hi


@exercise("10.4", _NB["10"], "design", unattempted=_NONE["10.4"])
def _ex_10_4(answer):
    """Smallest Umax (N m) with which the LP at T = 5 ms reaches 1 rad in at most 0.72 s."""
    U = parse_number(answer)
    if U is None:
        return grade_number("10.4", answer, 1.0, "N m", "")
    ref = _umax_for(0.72, 0.005)
    if U < _params().fc * 1.01 or _design(T=0.005, Umax=U).t_min > 0.72 + 1e-12:
        return Verdict("10.4", "wrong", "with this Umax the LP at 5 ms cannot finish in time; notebook 10, "
                       "first cells: raise Umax and search again")
    if U <= 1.01 * ref:
        return Verdict("10.4", "correct", f"Umax = {U:.4g} N m finishes in time and is (within 1 %) the least")
    return Verdict("10.4", "close" if U <= 1.2 * ref else "wrong",
                   "it finishes in time but a smaller Umax does too: bisect on Umax (notebook 10, the "
                   "cross-check cell bisects on N the same way)")


@exercise("10.5", _NB["10"], "predict", unattempted=_NONE["10.5"])
def _ex_10_5(answer):
    """True/False: the 5 ms export of the 1 ms profile brings mass 1 within 1 mrad of x_f at t_f."""
    r = _design()
    v = verify_profile(_params(), decimate(r.u, 5), 5 * r.T, t_after=0.0)
    return grade_bool("10.5", answer, bool(abs(v.final_error[0]) < 1e-3),
                      "notebook 10, export section: the plant receives every fifth sample held five times "
                      "as long; the LP's equality (6) was met for the original input only")


# -- notebook 11 ---------------------------------------------------------------------------------

@exercise("11.1", _NB["11"], "derive", unattempted=_NONE["11.1"])
def _ex_11_1(answer):
    """Third row of the stiffness matrix of eq. (16), corrected (coefficients of theta1, theta2, theta_2s)."""
    plant = _params().plant()
    ref = np.asarray(sensitivity_matrices_paper(plant, corrected=True)[1][2], dtype=float)
    printed = np.asarray(sensitivity_matrices_paper(plant, corrected=False)[1][2], dtype=float)
    return _vector("11.1", answer, ref, "notebook 11, eq. (15): move every term to the left-hand side",
                   [(printed, "that is the row as printed; derive it from eq. (15) (notebook 11)")])


@exercise("11.2", _NB["11"], "predict", unattempted=_NONE["11.2"])
def _ex_11_2(answer):
    """d theta1(t_f)/d fc of the linear model (rad per N m), nominal N, for a constant input."""
    p, N = _params(), _design().N
    Ad, Bd = discretize(p.plant().A, p.plant().B, p.T)
    return grade_number("11.2", answer, fc_sensitivity(Ad, Bd, N)[0], "rad/(N m)",
                        "notebook 11, friction section: differentiate eq. (5) in fc; the input drops out",
                        rel_correct=1e-3)


def _miss_fc(rel, model):
    p, r = _params(), _design()
    fc = p.fc * (1 + rel)
    plant = p.plant(fc=fc, fs=max(p.fs, fc))
    if model == "exact":
        x = simulate_stickslip(plant, r.u, r.T).final_state
    else:
        Ad, Bd = discretize(plant.A, plant.B, r.T)
        x = predict_states(Ad, Bd, r.u, plant.fc, np.zeros(4))[:, -1]
    return abs(float(x[0]) - p.x_f)


@exercise("11.3", _NB["11"], "predict", unattempted=_NONE["11.3"])
def _ex_11_3(answer):
    """|theta1(t_f) - x_f| (rad) of the nominal profile on the exact plant with 1 % more Coulomb friction."""
    ref, lin = _miss_fc(0.01, "exact"), _miss_fc(0.01, "slip+")
    v = parse_number(answer)
    if v is not None and math.isclose(abs(v), lin, rel_tol=0.02):
        return Verdict("11.3", "wrong", "that is the linear model's prediction; notebook 11, friction "
                       "section: simulate the profile on the exact stick-slip plant")
    return grade_number("11.3", answer if v is None else abs(v), ref, "rad",
                        "notebook 11, friction section: the exact stick-slip simulation of the nominal "
                        "profile with the higher Coulomb level", rel_correct=1e-2)


@exercise("11.4", _NB["11"], "predict", unattempted=_NONE["11.4"])
def _ex_11_4(answer):
    """True/False: on the exact plant the robust residual falls at least quadratically from 1 % to 0.1 %."""
    r = _design("robust")
    res = stiffness_sweep(_params(), {"r": r.u}, r.T, [-1e-3, 1e-3, -1e-2, 1e-2]).residual["r"]
    ratio = res[:2].max() / res[2:].max()
    return grade_bool("11.4", answer, bool(ratio < 0.02), "notebook 11, stiffness section: compare the "
                      "linear-model curve and the exact one near zero error; what do stick events do?")


@exercise("11.5", _NB["11"], "design", unattempted=_NONE["11.5"])
def _ex_11_5(answer):
    """eps (rad/s) of eq. (7) such that the robust profile survives +0.1 % Coulomb friction on the exact plant."""
    eps, p = parse_number(answer), _params()
    if eps is None or not 0 < eps < eps_cap(p):
        return Verdict("11.5", "wrong", "eps must be positive and below what the first and last samples can "
                       "start and stop (notebook 16, rule C2)")
    r = _design("robust", eps=eps)
    miss = exact_misses(p, r.u, r.T, rel_fc=1e-3)[1]
    lin = abs(linear_miss(p, r.N, 1e-3, r.T))
    if miss <= SURVIVE_FACTOR * lin:
        return Verdict("11.5", "correct", f"t_min = {r.t_min:.3f} s; exact miss {miss:.2e} rad, linear "
                       f"{lin:.2e} rad: mass 1 no longer sticks in the ramp")
    return Verdict("11.5", "wrong", "mass 1 still sticks where the design creeps: compare eps with the "
                   "velocity deficit the friction error causes (eq. (5); notebook 16, rule C1)")


# -- notebook 13 ---------------------------------------------------------------------------------

def _explorer_run(design, k_err=0.0, f_err=0.0):
    """What the explorer shows at T = 5 ms: :func:`verify_profile` on the plant with the errors (in %)."""
    p, r = _params(), _design(design, T=0.005)
    plant = perturbed_plant(p, k_err=k_err / 100, f_err=f_err / 100)     # the explorer's own scenario
    return verify_profile(p, r.u, r.T, t_after=0.5, plant=plant)


@exercise("13.1", _NB["13"], "compute", unattempted=_NONE["13.1"])
def _ex_13_1(answer):
    """Residual vibration after t_f (mrad), explorer at 5 ms, nominal design, stiffness +20 %."""
    return grade_number("13.1", answer, _explorer_run("nominal", k_err=20).residual_after * 1e3, "mrad",
                        "notebook 13: read the info line of the explorer with the settings of the exercise",
                        rel_correct=5e-3)


@exercise("13.2", _NB["13"], "compute", unattempted=_NONE["13.2"])
def _ex_13_2(answer):
    """Ratio nominal / robust of the residual vibration after t_f at stiffness +20 % (explorer, 5 ms)."""
    ref = _explorer_run("nominal", k_err=20).residual_after / _explorer_run("robust", k_err=20).residual_after
    return grade_number("13.2", answer, ref, "-", "the explorer of this notebook: read the residual of both "
                        "designs and divide", rel_correct=1e-2)


@exercise("13.3", _NB["13"], "predict", unattempted=_NONE["13.3"])
def _ex_13_3(answer):
    """Final error of theta1 (mrad, signed) in the explorer: 5 ms, nominal, friction +1 %."""
    return grade_number("13.3", answer, _explorer_run("nominal", f_err=1).final_error[0] * 1e3, "mrad",
                        "notebook 13: predict it with the linear sensitivity of notebook 11 first, then set "
                        "the friction slider and read the signed final error of the info line",
                        rel_correct=5e-3)


@exercise("13.4", _NB["13"], "design", unattempted=_NONE["13.4"])
def _ex_13_4(answer):
    """Largest stiffness decrease (whole %) down to which the robust 5 ms design keeps the residual below 1 mrad."""
    ref = 0
    for n in range(1, 31):
        if _explorer_run("robust", k_err=-n).residual_after >= 1e-3:
            break
        ref = n
    return grade_int("13.4", answer, ref, "notebook 13: robust design, lower the stiffness slider one step at "
                     "a time from zero and read the residual of the info line at every step")
