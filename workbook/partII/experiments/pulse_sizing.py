"""Pulse sizing for the correction of :mod:`~workbook.partII.experiments.feedback`: PWC/PAPWC on mass 1.

Mass 1 at rest, its spring torque ``tau`` (measured by the two encoders,
along the motion) taken as constant during the short motion, friction
``fc`` nominal:

.. math::

    d(U, t_p) = \\frac{t_p^2}{2 J_1}\\,\\frac{(U + \\tau - f_c)\\,U}{f_c - \\tau}   \\qquad (F1)

accelerate at ``(U + tau - fc)/J1`` for ``t_p``, coast at ``-(fc - tau)/J1``
to rest; for ``tau = 0`` it is the PWC law ``U (U - fc) t_p^2 / (2 J fc)``
of :func:`~workbook.partII.rigid_pulse_displacement`. (F2)
(:func:`pulse_stop`) keeps the spring as a spring (mass 2 held): exact for
any ``tau``, (F1) in the limit of short motions. The width is the PWC
width at ``Umax`` rounded up to whole 5 ms samples, the amplitude then
solves the model (PAPWC). Breakaway needs ``U + tau > fs`` (eq. (2)), which
sets the smallest correction one sample can make: the resolution.
"""
from __future__ import annotations

import math

from ...core.errors import ParameterError
from ...core.roots import bracketed_root
from ...core.validate import check_positive
from ..params import TwoMassParameters

__all__ = ["AMPLITUDE_MAXITER", "pulse_displacement", "pulse_stop", "plan_pulse", "resolution"]

#: Halvings allowed to the bisection of the amplitude in :func:`plan_pulse`: to ``1e-12 Umax`` it needs
#: 40 from a bracket ``[u_break, Umax]`` of width ``Umax``, 60 from one up to ``1e6 Umax`` wide.
AMPLITUDE_MAXITER = 60


def pulse_displacement(U: float, width: float, J1: float, fc: float, tau: float = 0.0) -> float:
    """Displacement (rad) of mass 1 from rest after a pulse, eq. (F1) of this module.

    Parameters
    ----------
    U : float
        Amplitude (N m) in the direction of motion.
    width : float
        Duration (s).
    J1 : float
        Inertia of mass 1 (kg m^2).
    fc : float
        Coulomb friction (N m).
    tau : float
        Spring torque on mass 1 in the direction of motion (N m), ``< fc``.

    Returns
    -------
    float
        0 if ``U + tau <= fc`` (no net acceleration).
    """
    J1, fc = check_positive(J1, "J1"), check_positive(fc, "fc")
    if tau >= fc:
        raise ParameterError(f"tau must be < fc = {fc} N m (else friction cannot stop mass 1), got {tau}")
    a = U + tau - fc
    return 0.0 if a <= 0 else width ** 2 * a * U / (2 * J1 * (fc - tau))


def pulse_stop(U: float, width: float, params: TwoMassParameters, tau: float = 0.0) -> float:
    """Where mass 1 stops after a pulse from rest, against its spring with mass 2 held, eq. (F2).

    With ``w1 = sqrt(k / J1)`` mass 1 oscillates about ``e1 = (U + tau - fc)/k``
    during the pulse and about ``e2 = (tau - fc)/k`` after it (``x`` along the
    motion, from rest at 0); it stops where that second oscillation turns:

    .. math::

        x_p = e_1 (1 - \\cos w_1 t_p),\\ v_p = e_1 w_1 \\sin w_1 t_p,\\
        d = e_2 + \\sqrt{(x_p - e_2)^2 + (v_p / w_1)^2}        \\qquad (F2)

    For ``w1 t_p -> 0`` it is (F1). Mass 2 is 5 times heavier and moves
    little during the ~50 ms of the motion: the approximation of (F2).

    Parameters
    ----------
    U : float
        Amplitude along the motion (N m).
    width : float
        Duration (s), ``w1 width <= pi`` (else the stop inside the pulse is returned).
    params : TwoMassParameters
        Nominal ``J1``, ``k``, ``fc``.
    tau : float
        Spring torque on mass 1 along the motion at the start (N m).

    Returns
    -------
    float
        Displacement (rad), 0 if ``U + tau <= fc``.
    """
    p = params
    w = math.sqrt(p.k / p.J1)
    e1, e2 = (U + tau - p.fc) / p.k, (tau - p.fc) / p.k
    if e1 <= 0:
        return 0.0
    if w * width >= math.pi:
        return 2 * e1
    xp, vp = e1 * (1 - math.cos(w * width)), e1 * w * math.sin(w * width)
    a, b = xp - e2, vp / w
    return e2 + math.sqrt(a * a + b * b)       # |(a, b)|: moderate values, no overflow


def plan_pulse(distance: float, tau: float, params: TwoMassParameters, T: float,
               u_break: float | None = None, sizing: str = "spring") -> tuple[int, float, float]:
    """PAPWC pulse for ``distance`` (rad) with spring torque ``tau`` (N m, along the motion).

    The width is the shortest whole number of samples that reaches
    ``distance`` at ``Umax``; the amplitude is then lowered to reach it
    exactly (but not below ``u_break``): the root of ``reach(U) = distance``
    by the bisection of :func:`~workbook.core.roots.bracketed_root` to
    ``1e-12 Umax``, the upper end of its last bracket (so the pulse reaches at
    least ``distance``).

    Parameters
    ----------
    distance : float
        Wanted displacement of mass 1 (rad), ``> 0``.
    tau : float
        Spring torque along the motion (N m).
    params : TwoMassParameters
        Nominal ``J1``, ``k``, ``fc``, ``fs``, ``Umax``.
    T : float
        Loop sampling time (s).
    u_break : float, optional
        Smallest amplitude (N m) that breaks away; default ``fs - tau``.
    sizing : {"spring", "rigid"}
        (F2) with the measured ``tau``, or (F1) with ``tau = 0`` (PWC on mass 1).

    Returns
    -------
    n : int
        Width in loop samples.
    U : float
        Amplitude (N m), ``<= Umax``.
    d : float
        Displacement predicted for ``(U, n T)`` (rad): above ``distance``
        when the breakaway amplitude forces a larger pulse.
    """
    d, T = check_positive(distance, "distance"), check_positive(T, "T")
    p = params
    if sizing == "rigid":
        tau = 0.0

        def reach(U, n):
            return pulse_displacement(U, n * T, p.J1, p.fc)
    elif sizing == "spring":
        def reach(U, n):
            return pulse_stop(U, n * T, p, tau)
    else:
        raise ParameterError(f"sizing must be 'spring' or 'rigid', got {sizing!r}")
    ub = min(max(p.fs - tau if u_break is None else u_break, p.fc - tau + 1e-12), p.Umax)
    n_max = max(1, int(math.pi / math.sqrt(p.k / p.J1) / T))
    n = next((m for m in range(1, n_max + 1) if reach(p.Umax, m) >= d), n_max)
    if reach(ub, n) >= d or reach(p.Umax, n) <= d:
        U = ub if reach(ub, n) >= d else p.Umax
    else:
        U = bracketed_root(lambda v: reach(v, n) - d, ub, p.Umax, xtol=1e-12 * p.Umax, maxiter=AMPLITUDE_MAXITER,
                           method="bisection",
                           what=f"pulse amplitude for distance = {d:g} rad in {n} samples of T = {T:g} s "
                                f"(tau = {tau:g} N m, sizing {sizing!r})")
    return n, U, reach(U, n)


def resolution(params: TwoMassParameters, T: float, margin: float = 1.1, tau: float = 0.0) -> float:
    """Smallest correction (rad): one sample at the breakaway amplitude ``margin fs - tau``, (F2).

    Parameters
    ----------
    params : TwoMassParameters
    T : float
        Loop sampling time (s).
    margin : float
        Breakaway margin on ``fs``.
    tau : float
        Spring torque along the motion (N m).

    Returns
    -------
    float
    """
    return pulse_stop(margin * params.fs - tau, check_positive(T, "T"), params, tau)
