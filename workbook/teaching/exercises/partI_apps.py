"""The graders of notebooks 04, 05 and 12 (exercises ``"4.1"`` ... ``"12.4"``).

Same contract as :mod:`workbook.teaching.exercises.partI_basics`:
a :class:`~workbook.teaching.exercises.grading.Verdict` for every answer, the reference computed from
the package when called, hints that point to a notebook and an equation or cell.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from ...partI import DampedMass, ImpulseLaw, simulate_ideal
from .grading import Verdict, exercise, grade_bool, grade_int, grade_number
from .partI_basics import _NB, _X0, _ideal_rho

__all__: list[str] = []


@exercise("4.1", _NB[4], "predict", variable="answer_4_1")
def _ex_4_1(answer) -> Verdict:
    """Velocity (m/s) of the first zero crossing in the numerical example (before any impulse)."""
    from ...partI import numerical_example
    ex = numerical_example()
    r = simulate_ideal(ex.plant, ex.law(ex.alphas[0], "ideal"), ex.x0, ex.t_final)
    ref = next(e.v_before for e in r.events if e.kind == "i")
    return grade_number("4.1", answer, ref, "m/s", "notebook 04: read the first impulse of control (i) in "
                        "the results; the free-motion line of eq. (14) at the two damping bounds brackets it")


@exercise("4.2", _NB[4], "predict", variable="answer_4_2", points=2)
def _ex_4_2(answer) -> Verdict:
    """Kicks of control (ii) from rest at -0.3 m, D = 27.5 1/s, beta = 10 1/s, until |x| <= 1 mm."""
    law = ImpulseLaw(0.75, 10.0, v_stop=1e-6, x_deadband=1e-3)
    ref = simulate_ideal(DampedMass(27.5), law, [-0.3, 0.0], 5.0).count("ii")
    return grade_int("4.2", answer, ref, "notebook 03, the creeping regime: what fraction of the distance "
                     "is left after one kick, and after n? The dead band counts as arrived", close=1)


def _alpha_for_rho(rho: float, beta: float, D: float) -> float:
    """alpha at which the simulated stop ratio at constant D equals rho (bisection on the simulation)."""
    from scipy.optimize import brentq
    return brentq(lambda a: _ideal_rho(a, beta, D) - rho, 0.5 + 1e-6, 1.0 - 1e-6, xtol=1e-12)


@exercise("4.3", _NB[4], "design", variable="answer_4_3", points=2)
def _ex_4_3(answer) -> Verdict:
    """Largest alpha for beta = 20 1/s such that every cycle shrinks |x*| at least by half, D in [20, 35] 1/s."""
    return grade_number("4.3", answer, _alpha_for_rho(0.5, 20.0, 20.0), "-", "notebook 03, the convergence "
                        "proof for time-varying damping: the worst cycle has the ratio at one damping bound; "
                        "set it to one half and solve for alpha", rel_correct=1e-4, rel_close=2e-2)


# ---------------------------------------------------------------- notebook 05: linear axis
@functools.lru_cache(maxsize=1)     # the references below are computed once per kernel: a
def _best_run():                     # student's second check (and every test) answers at once
    from ...partI import case_runs, load_linear_axis, rank_runs
    p = load_linear_axis()
    return p, rank_runs(case_runs(p, -0.6, n=10, seed=0))["best"][0]


@functools.lru_cache(maxsize=1)
def _ref_5_1() -> int:
    """Impulses of the best run from -0.6 mm without the hold-off (reference of 5.1)."""
    from ...partI import controlled_run
    p, run = _best_run()
    return controlled_run(dataclasses.replace(p, holdoff=0.0), run, -0.6)[0].n_events


@functools.lru_cache(maxsize=1)
def _ref_5_4() -> int:
    """Samples of the first pulse train of the best run from -0.6 mm (reference of 5.4)."""
    from ...partI import controlled_run
    p, run = _best_run()
    _, ctrl = controlled_run(p, run, -0.6)
    t = [ti for ti, _ in ctrl.pulses]
    return next((k for k in range(1, len(t)) if t[k] - t[k - 1] > 1.5 * p.dt), len(t))


@exercise("5.1", _NB[5], "predict", variable="answer_5_1", points=2)
def _ex_5_1(answer) -> Verdict:
    """Impulses of the best run from -0.6 mm (notebook 05, seed 0) without the detector hold-off."""
    return grade_int("5.1", answer, _ref_5_1(), "notebook 05, section 3: the ranked runs from the first start "
                     "position hold the best run; simulate it again with only the hold-off changed and count "
                     "the impulses as the cell after section 3 does")


@exercise("5.2", _NB[5], "derive", variable="answer_5_2")
def _ex_5_2(answer) -> Verdict:
    """Crossing velocity (mm/s) of the nominal model (no friction) from -0.6 mm at 50 mm/s."""
    from ...partI import crossing_velocity, load_linear_axis
    p = load_linear_axis()
    return grade_number("5.2", answer, crossing_velocity(p.D, 0.0, -0.6, p.v0), "mm/s", "notebook 05, "
                        "section 2: with friction switched off the closed form there is the free-motion "
                        "line of eq. (14) of notebook 01", rel_correct=1e-4)


@exercise("5.3", _NB[5], "compute", variable="answer_5_3")
def _ex_5_3(answer) -> Verdict:
    """Velocity change (mm/s) of one 500 us sample at full torque, damping neglected over the sample."""
    from ...partI import load_linear_axis
    p = load_linear_axis()
    y = DampedMass(p.D).step(0.0, np.array([0.0, 0.0]), p.gain * p.u_max, p.dt)   # exact ZOH step
    return grade_number("5.3", answer, float(y[1]), "mm/s", "notebook 05, section 3: the nominal model's "
                        "gain times the torque limit times the sample time", rel_correct=1e-2,
                        rel_close=5e-2)


@exercise("5.4", _NB[5], "predict", variable="answer_5_4", points=2)
def _ex_5_4(answer) -> Verdict:
    """Samples of the first pulse train (control (i) at the first crossing), best run from -0.6 mm."""
    return grade_int("5.4", answer, _ref_5_4(), "notebook 05, section 3: the first impulse's area is given by eq. "
                     "(12) with the crossing velocity; divide it by the velocity change of one full sample "
                     "and round up")


# ---------------------------------------------------------------- notebook 12: the explorer
@exercise("12.1", _NB[12], "compute", variable="answer_12_1")
def _ex_12_1(answer) -> Verdict:
    """Upper edge of beta (1/s), read from the explorer's slider to its step, for alpha = 0.9, D in [20, 35]."""
    from scipy.optimize import brentq
    ref = brentq(lambda b: _ideal_rho(0.9, b, 20.0) - 1.0, 10.5, 80.0, xtol=1e-10)
    return grade_number("12.1", answer, ref, "1/s", "notebook 12: move the beta slider until the design dot "
                        "changes colour, and compare with the upper bound of the design region of notebook 03", abs_tol=0.5, rel_close=0.1)


def _settles(beta: float, kind: str) -> bool:
    from ...partI import example_run
    r = example_run(0.9, beta, 20.0, 35.0, _X0, 0.05, 1e-4, kind)
    return not math.isnan(r.settling_time(0.01 * abs(_X0[0])))


@exercise("12.2", _NB[12], "predict", variable="answer_12_2")
def _ex_12_2(answer) -> Verdict:
    """True/False: the explorer's exact simulation settles with alpha = 0.9, beta = 40 1/s, D in [20, 35]."""
    return grade_bool("12.2", answer, _settles(40.0, "exact"), "notebook 03, the cycle map: evaluate the "
                      "cycle ratio at both damping bounds for this design; then look at the explorer")


@exercise("12.3", _NB[12], "predict", variable="answer_12_3")
def _ex_12_3(answer) -> Verdict:
    """True/False: the same design settles with the explorer's sampled law at 10 kHz."""
    return grade_bool("12.3", answer, _settles(40.0, "sampled"), "notebook 03, the side-by-side cell of "
                      "the ideal and the sampled law: what does the sampled stop detector see right after a "
                      "reversal?")


@exercise("12.4", _NB[12], "compute", variable="answer_12_4")
def _ex_12_4(answer) -> Verdict:
    """Number of impulses of the explorer's exact simulation with alpha = 0.6 (other sliders at start)."""
    from ...partI import example_run
    ref = example_run(0.6, 20.0, 20.0, 35.0, _X0, 0.05, 1e-4, "exact").n_events
    return grade_int("12.4", answer, ref, "notebook 12: set the alpha slider and read the impulse count "
                     "in the info line")
