"""The graders of notebooks 14 and 15 (exercises ``"14.1"`` ... ``"15.3"``).

Each checker computes its reference from the package when the answer is given
(a ``None`` answer is *not attempted* at once) and returns a
:class:`~workbook.teaching.exercises.grading.Verdict`; notebooks call them through
:func:`workbook.teaching.exercises.check`. The checkers of 14.x take the 1 ms
nominal LP profile (``u_fine``), those of 15.3 the 5 ms profile (``u_loop``)
and all of them the parameters (``params``) as optional keywords, computed
from the package when left out.
"""
from __future__ import annotations

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.validate import check_finite_array
from ...partII import (MIPProblem, PulseFeedback, analytic_min_time, decimate, feedback_experiments, load_two_mass,
                       min_time, plan_pulse, verify_profile)
from ...partII.experiments.testbed import JITTER_POOL, RunDraw, Variation, draw_run, virtual_run
from .grading import Verdict, answer_dict, describe, exercise, grade_values, parse_number

__all__: list[str] = []

_NB14, _NB15 = "14_virtual_experiments", "15_feedback_and_mip"
_NONE = "replace None by your answer and run the cell again"
_NOM = ("from workbook.partII import load_two_mass, min_time, decimate\n"
        "p = load_two_mass()\nu = min_time(p).u                     # the nominal 1 ms LP profile\n")


def _fine_profile(p, u_fine):
    return min_time(p).u if u_fine is None else check_finite_array(u_fine, "u_fine")


# -- notebook 14 ---------------------------------------------------------------------------------

@exercise("14.1", _NB14, "compute", unattempted=_NONE)
def _ex_14_1(answer, u_fine=None, params=None) -> Verdict:
    """The largest spring torque ``k |theta1 - theta2|`` (N m) of the decimated nominal profile.

    On the nominal plant over ``[0, t_f + 0.5 s]``, at the 5 ms samples; ``u_fine`` is the 1 ms
    nominal LP profile, ``params`` the parameters (defaults: computed, ``load_two_mass()``)."""
    p = load_two_mass() if params is None else params
    u = _fine_profile(p, u_fine)
    r = virtual_run(p, decimate(u, 5), 0.005, draw_run(Variation.none(), 0, 0), 0.5)
    return grade_values("14.1", answer, r.spring_torque(p.k).max(), "N m", "evaluate k |theta1 - theta2| "
                        "(eq. (1), spring row; k in N m/rad, angles in rad) at every logged sample of "
                        "the 5 ms profile, not the 1 ms one, and take the max", 0.01, 0.1)


@exercise("14.2", _NB14, "predict", points=2, unattempted=_NONE)
def _ex_14_2(answer, u_fine=None, params=None) -> Verdict:
    """The steady-state error (rad) of the 1 ms nominal profile on a plant with 3 % more friction.

    Nothing else varied, 0.5 s after the profile; ``u_fine`` and ``params`` as in 14.1."""
    p = load_two_mass() if params is None else params
    u = _fine_profile(p, u_fine)
    d = RunDraw(0, 1.03, 0.0, 0.0, 1.0, np.zeros(JITTER_POOL))
    ref = virtual_run(p, u, p.T, d, 0.5).final_error
    return grade_values("14.2", answer, ref, "rad", "scale fc and fs by 1.03 (eq. (2)), nothing else, "
                        "and read theta1 at rest minus x_f: the sign says short or long", 0.02, 0.2)


@exercise("14.3", _NB14, "design", points=2, unattempted=_NONE)
def _ex_14_3(answer, u_fine=None, params=None) -> Verdict:
    """A 5 ms profile ``u5`` (N m) that misses the target at ``t_f`` by less than half of ``u[::5]``'s miss.

    The miss of theta1 on the nominal plant; ``u_fine`` and ``params`` as in 14.1."""
    p = load_two_mass() if params is None else params
    u = _fine_profile(p, u_fine)
    longest = 4 * len(decimate(u, 5))          # four times the nominal manoeuvre: room for any design
    u5 = parse_number(answer, size=None)
    if u5 is None or not 1 <= len(u5) <= longest:
        got = describe(answer) if u5 is None else f"{len(u5)} samples"
        return Verdict("14.3", "wrong", f"the answer must be a list or 1-D array of 1 to {longest} numbers "
                                        f"(5 ms samples in N m), got {got}")
    try:
        miss = abs(verify_profile(p, u5, 0.005, 0.0).final_error[0])
    except (ParameterError, ParameterTypeError, TypeError, ValueError) as exc:
        return Verdict("14.3", "wrong", f"the answer must be a 1-D array of 5 ms samples in N m ({exc})")
    base = abs(verify_profile(p, decimate(u, 5), 0.005, 0.0).final_error[0])
    found = f"miss of u[::5]: {base:.3g} rad, yours: {miss:.3g} rad"
    if miss < 0.5 * base:
        return Verdict("14.3", "correct", found)
    return Verdict("14.3", "close" if miss < base else "wrong",
                   f"{found}; the final-state equality (6) holds only for the ZOH model the LP was built "
                   f"with (eq. (3), section 2 of notebook 14)")


# -- notebook 15 ---------------------------------------------------------------------------------

@exercise("15.1", _NB15, "compute", unattempted=_NONE)
def _ex_15_1(answer, params=None) -> Verdict:
    """``(width_s, amplitude_Nm)`` of the PAPWC pulse at 5 ms that moves mass 1 by 0.02 rad.

    Mass 1 alone, no spring torque, eq. (F1); ``params`` default ``load_two_mass()``."""
    p = load_two_mass() if params is None else params
    n, U, _ = plan_pulse(0.02, 0.0, p, 0.005, sizing="rigid")
    return grade_values("15.1", answer, (n * 0.005, U), "(s, N m)", "round the PWC width at Umax up "
                        "to whole 5 ms samples, then solve (F1) for U (section 1 of notebook 15); the "
                        "amplitude is positive for a forward move", 1e-3, 0.05)


@exercise("15.2", _NB15, "predict", points=2, unattempted=_NONE)
def _ex_15_2(answer) -> Verdict:
    """The analytic minimum time (s) of Driessen & Sadegh's first example, eq. (M3), with the target at qf = -2.

    Twice as far as the example's (qf = -1), whose minimum time section 5 of notebook 15 derives."""
    return grade_values("15.2", answer, analytic_min_time(MIPProblem(qf=-2.0))[0], "s", "stop at full reverse input, then "
                        "bang-bang over the whole distance back, eq. (M3) (section 5 of notebook 15)",
                        1e-4, 0.02)


@exercise("15.3", _NB15, "design", points=2, unattempted=_NONE)
def _ex_15_3(answer, u_loop=None, params=None) -> Verdict:
    """``{"band": rad, "max_pulses": int}``: 90 % of 10 runs (seed 1) end within 10 mrad, <= 4 pulses on average.

    Runs of the decimated nominal profile; ``u_loop`` is the 5 ms profile (default: the 1 ms nominal
    LP decimated by 5), ``params`` default ``load_two_mass()``."""
    p = load_two_mass() if params is None else params
    form = answer_dict(answer, {"band": "number", "max_pulses": "int"}, "{'band': rad, 'max_pulses': int}")
    if isinstance(form, str):
        return Verdict("15.3", "wrong", form)
    try:
        fb = PulseFeedback(band=form["band"], max_pulses=form["max_pulses"])
    except (TypeError, ValueError, ParameterError, ParameterTypeError) as exc:
        return Verdict("15.3", "wrong", f"answer with {{'band': rad, 'max_pulses': int}} ({exc})")
    u5 = decimate(_fine_profile(p, None), 5) if u_loop is None else check_finite_array(u_loop, "u_loop")
    st = feedback_experiments(p, u5, 0.005, n_runs=10, seed=1, feedback=fb)
    frac = float(np.mean(np.abs(st.final_errors) <= 0.01))
    pulses = st.summary()["pulses_mean"]
    found = f"{frac:.0%} of 10 runs within 10 mrad, {pulses:.1f} pulses on average"
    if frac >= 0.9 and pulses <= 4:
        return Verdict("15.3", "correct", found)
    return Verdict("15.3", "close" if frac >= 0.7 else "wrong",
                   f"{found}; the band must lie above the one-sample resolution (F2) and below the target "
                   f"tolerance (band in rad, not mrad); the two-pulse rule needs pairs of pulses")
