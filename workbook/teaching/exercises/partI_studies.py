"""The graders of notebooks 06 and 07 (exercises ``"6.1"`` ... ``"7.3"``).

Every checker takes the student's answer and returns a
:class:`~workbook.teaching.exercises.grading.Verdict`; it computes its reference from the
package when it is called (never a stored number), accepts reasonable
numerical differences, answers *not attempted* for ``None`` and never raises
on an answer. A wrong answer gets a hint that points to the equation or the
notebook cell, not to the answer. Notebooks call them through
:func:`workbook.teaching.exercises.check`; the model solutions are the course
kit's (``course/solutions.toml``), not the package's.
"""
from __future__ import annotations

import math

from ...partI.pulses import velocity_ratio_pulse
from .grading import Verdict, exercise, grade_int, grade_number, parse_number

__all__: list[str] = []

_NB6, _NB7 = "06_sampling_pulses_noise", "07_frf_and_robust_baselines"


@exercise("6.1", _NB6, "compute", variable="answer_6_1")
def _ex_6_1(answer) -> Verdict:
    """Velocity ratio v(w)/v0 across a rectangular pulse of control (i): alpha = 0.6, D = 35 1/s, w = 2 ms."""
    ruled_out = {"this is the first-order form, which the exercise rules out: solve eq. (1) exactly":
                 velocity_ratio_pulse(0.6, 35.0, 2e-3, order="first"),
                 "this is the ideal impulse's ratio of eq. (12): the pulse has a width": 1 - 2 * 0.6}
    return grade_number("6.1", answer, velocity_ratio_pulse(0.6, 35.0, 2e-3), "units of v0",
                        "solve eq. (1) with u = A / w on [0, w] and the area of eqs. (6), (7) (section 1 of "
                        "notebook 06); the sign says that the velocity reverses", rel_correct=1e-3,
                        rel_close=3e-2, named=ruled_out)


@exercise("6.2", _NB6, "predict", variable="answer_6_2", points=2)
def _ex_6_2(answer) -> Verdict:
    """Number of control-(i) impulses of the sampled law at 700 Hz, alpha = 0.9 (numerical example).

    700 Hz is not one of the rates of the notebook's sampling table, which shows the counts it simulates."""
    from ...partI.sampling import sampling_sweep
    ref = sampling_sweep([700.0], alphas=[0.9])[0]["control (i)"]
    return grade_int("6.2", answer, ref, "each crossing multiplies |v| by the ratio of eq. (12) with the "
                     "detection delay (section 2 of notebook 06); count the crossings until |v| falls to the "
                     "velocity dead band, or count the impulses of control (i) only, not all impulses", close=2)


@exercise("6.3", _NB6, "design", variable="answer_6_3", points=2)
def _ex_6_3(answer) -> Verdict:
    """Hysteresis band h (m): false control-(i) detections at rest <= 1 per second, h <= x_deadband.

    sigma_x = 2 um, velocity sensor noise sqrt(2) sigma_x / dt, 10 kHz, the example's dead bands."""
    from ...partI.detection import predicted_detector_rate
    from ...partI.example import numerical_example
    if answer is None:
        return Verdict("6.3", "not attempted", "set h (a number in m) and run the cell again")
    ex = numerical_example()
    h = parse_number(answer)
    hint = ("with x at rest at 0 the latched sign flips with probability Phi(-h / sigma_x) per sample "
            "(section 3 of notebook 06); false detections per second = flip probability times P(|v| > "
            "v_deadband) / dt")
    if h is None or h < 0:
        return Verdict("6.3", "wrong", "answer with a band half-width h >= 0 in m. " + hint)
    s = 2e-6
    rate = predicted_detector_rate(s, math.sqrt(2) * s / ex.dt, ex.v_deadband, ex.dt, hysteresis=h) / ex.dt
    if h > 1.2 * ex.x_deadband:
        return Verdict("6.3", "wrong", "the band must not exceed the position dead band. " + hint)
    if rate <= 1.0 and h <= ex.x_deadband:
        return Verdict("6.3", "correct", f"{rate:.3g} false detections per second")
    if rate <= 10.0:
        return Verdict("6.3", "close", f"{rate:.3g} false detections per second. " + hint)
    return Verdict("6.3", "wrong", f"{rate:.3g} false detections per second. " + hint)


@exercise("7.1", _NB7, "compute", variable="answer_7_1")
def _ex_7_1(answer) -> Verdict:
    """|v/u| of b / (s + d) at the corner frequency f = d / (2 pi), paper's d and b ((mm/s)/(N m))."""
    from ...partI.frf import model_frf
    d, b = 22.15, 2.077e4
    ref = abs(complex(model_frf(d / (2 * math.pi), d, b)))
    return grade_number("7.1", answer, ref, "(mm/s)/(N m)",
                        "evaluate the magnitude of the Sec. IV-A model b / (s + d) at s = j 2 pi f with "
                        "2 pi f = d: the real and imaginary parts of the denominator are equal there "
                        "(section 1 of notebook 07)", rel_correct=1e-3, rel_close=5e-2)


@exercise("7.2", _NB7, "predict", variable="answer_7_2", points=2)
def _ex_7_2(answer) -> Verdict:
    """Identified damping d (1/s) of the virtual axis at 0.02 N m excitation (settings of partI_studies)."""
    from ...partI.linear_axis import LinearAxis, load_linear_axis
    from ...partI.frf import frf_experiment
    from ...partI.study_settings import load_study_settings
    s, p = load_study_settings(), load_linear_axis()
    ref = frf_experiment(LinearAxis(p, p.coulomb, n_sub=int(s.value("frf_substeps"))), 0.02, s, p.dt)["fit"].d
    return grade_number("7.2", answer, ref, "1/s",
                        "Coulomb friction acts against the velocity like extra damping when the input is "
                        "small (d_eq of section 1 of notebook 07): the identified d is not the paper's "
                        "nominal value; run the experiment of section 1 at the exercise's level",
                        rel_correct=0.01, rel_close=0.2)


def _pd_rows(w: float):
    from ...partI.baselines import PDController, pd_gains
    from ...partI.comparison import compare
    from ...partI.baseline_study import mass_setup
    from ...partI.study_settings import load_study_settings
    su, u_max = mass_setup(), load_study_settings().value("u_max_mass")
    return compare({"pd": lambda: PDController(*pd_gains(w, 27.5), u_max)} | su.impulse,
                   su.plants, su.x0, su.t_final, su.dt, su.band)


@exercise("7.3", _NB7, "design", variable="answer_7_3", points=2)
def _ex_7_3(answer) -> Verdict:
    """PD pole omega (1/s): worst-case settling <= 50 ms and worst int|u|dt <= the impulse law's (damped mass)."""
    if answer is None:
        return Verdict("7.3", "not attempted", "set omega (a number in 1/s) and run the cell again")
    w = parse_number(answer)
    hint = ("kp = omega^2, kd = 2 omega - D (pd_gains, section 2 of notebook 07); a larger omega settles "
            "faster but saturates and spends more input: look at the PD points of the Pareto plot")
    if w is None or w <= 0.5 * 27.5:
        return Verdict("7.3", "wrong", "answer with omega > D/2 in 1/s (else kd < 0). " + hint)
    rows = _pd_rows(w)
    budget = min(r.metrics.abs_integral for r in rows[1:])
    ts, norm = rows[0].metrics.settling_time_s, rows[0].metrics.abs_integral
    fast, cheap = ts <= 0.05, norm <= budget
    found = f"settling {ts * 1e3:.3g} ms, int|u|dt {norm:.3g} m/s (budget {budget:.3g} m/s)"
    if fast and cheap:
        return Verdict("7.3", "correct", found)
    if (ts <= 0.055 or fast) and (norm <= 1.1 * budget or cheap):
        return Verdict("7.3", "close", f"{found}. " + hint)
    return Verdict("7.3", "wrong", f"{found}. " + hint)
