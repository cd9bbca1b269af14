"""The graders of notebook 16 (exercises ``"16.1"`` ... ``"16.3"``): braking and the creep margin.

Each checker computes its reference from the package (:mod:`workbook.partII.experiments.creep_margin`,
:func:`~workbook.partII.rigid_body_min_time`) when the answer is given (a
``None`` answer is *not attempted* at once), returns a
:class:`~workbook.teaching.exercises.grading.Verdict` and takes the parameters as the
optional keyword ``params`` (default :func:`~workbook.partII.load_two_mass`).
"""
from __future__ import annotations

import math

from ...core.errors import ParameterError, ParameterTypeError
from ...partII import load_two_mass, min_time
from ...partII import rigid_body_min_time
from ...partII.experiments.creep_margin import exact_misses, margin_row
from .grading import Verdict, answer_dict, exercise, grade_values
from .variants import parameters

__all__: list[str] = []

_NB = "16_creep_margin_and_braking"
_NONE = "replace None by your answer and run the cell again"
_P = ("from workbook.partII import load_two_mass, min_time, rigid_body_min_time\n"
      "from workbook.partII.experiments import creep_margin as margin\np = load_two_mass()\n")


@exercise("16.1", _NB, "compute", unattempted=_NONE)
def _ex_16_1(answer, params=None) -> Verdict:
    """The rigid-body minimum time with braking (s) for a move of 2 x_f (not the notebook's move; a variant's multiple)."""
    p = load_two_mass() if params is None else params
    J = p.J1 + p.J2
    x_move = parameters("16.1")["distance"] * p.x_f
    ref = rigid_body_min_time(J, p.Umax, p.fc, x_move, braking=True).t_min
    ruled_out = {"this is the bound without braking (friction against both phases), which the exercise "
                 "rules out": rigid_body_min_time(J, p.Umax, p.fc, x_move, braking=False).t_min,
                 "this is the frictionless bound: friction slows the start and helps the braking":
                 2.0 * math.sqrt(x_move * J / p.Umax)}          # bang-bang, +Umax then -Umax, fc = 0
    return grade_values("16.1", answer, ref, "s", "accelerate at (Umax - fc)/J, brake at (Umax + fc)/J: "
                        "eq. (R2), section 1 of notebook 16 (friction helps the braking)", 1e-3, 0.05,
                        named=ruled_out)


@exercise("16.2", _NB, "predict", points=2, unattempted=_NONE)
def _ex_16_2(answer, params=None) -> Verdict:
    """The exact-plant miss after settling (rad) of the minimum-time profile with braking, 2 % more fc.

    2 %: the notebook prints the misses at 0.1, 0.3, 1 and 3 %."""
    p = load_two_mass() if params is None else params
    r = min_time(p, braking=True)
    return grade_values("16.2", answer, exact_misses(p, r.u, r.T, rel_fc=0.02)[1], "rad",
                        "the exact plant, not the linear model: the deficit acts on theta1 through "
                        "d theta1(t_f)/d fc (eq. (5)); the spring does not cancel it", 0.01, 0.3)


@exercise("16.3", _NB, "design", points=2, unattempted=_NONE)
def _ex_16_3(answer, params=None) -> Verdict:
    """``{"eps": rad/s, "braking": bool}``: the minimum-time profile survives +1 % Coulomb friction (exact plant).

    Survives: :meth:`~workbook.partII.experiments.creep_margin.MarginRow.survives` (mass 1 never sticks
    inside the profile, and the miss after settling is within twice the linear one)."""
    p = load_two_mass() if params is None else params
    form = answer_dict(answer, {"eps": "number", "braking": "bool"}, "{'eps': rad/s, 'braking': True or False}")
    if isinstance(form, str):
        return Verdict("16.3", "wrong", form)
    try:
        row = margin_row(p, form["eps"], braking=form["braking"], fc_errors=(0.005, 0.01), k_errors=(), bisect=False)
    except (TypeError, ValueError, ParameterError, ParameterTypeError) as exc:
        return Verdict("16.3", "wrong", f"answer with {{'eps': rad/s, 'braking': bool}}, eps below the cap (C2): {exc}")
    found = f"t_min = {row.t_min:.3f} s, miss at +1 % fc {row.fc_rest[0.01]:.4f} rad (linear model: {row.fc_linear[0.01]:.4f})"
    if row.survives(0.01):
        return Verdict("16.3", "correct", found)
    stop = row.fc_checks[0.01].t_stop
    found += f", mass 1 sticks at t = {stop:.3f} s" if stop is not None else ""
    return Verdict("16.3", "close" if row.survives(0.005) else "wrong",
                   f"{found}; mass 1 sticks where the design creeps: compare eps with the deficit (C1)")
