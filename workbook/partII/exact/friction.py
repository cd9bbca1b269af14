"""Static + Coulomb friction, eq. (2) of Part II, and the rigid-body background.

Part II (Kased & Singh): friction acts on mass 1 of the two-mass system,

.. math::

    f(\\dot\\theta, u_{sum}) = \\begin{cases}
        f_c\\,\\mathrm{sign}(\\dot\\theta) & \\dot\\theta \\ne 0 \\\\
        f_s\\,\\mathrm{sign}(u_{sum}) & \\dot\\theta = 0,\\ |u_{sum}| > f_s \\\\
        u_{sum} & \\dot\\theta = 0,\\ |u_{sum}| \\le f_s
    \\end{cases}

where ``u_sum`` is the net torque on mass 1 without friction (input plus
spring). The paper writes ``u_sum > f_s`` in the second case; it must be
``|u_sum| > f_s`` (breakaway in either direction).

:class:`FrictionLaw` is the one source of this law: its modes (slip+, slip-,
stick), the drive of each mode, break-away, what happens when mass 1 stops,
and the break-away levels that the stuck mode's events are zeros of. The
exact simulator (:mod:`~workbook.partII.exact.stickslip`), the plant's right-hand
side and modes (:mod:`~workbook.partII.exact.plant`), the flows and the simulation
result all ask it; only the fine-step reference
(:func:`~workbook.partII.exact.timestepping.simulate_timestepping`) codes the law inline,
on purpose, as the independent check. The LP's model is the slip+ mode
throughout (friction ``+fc``: :meth:`FrictionLaw.drive` of ``SLIP_POS``).

The rigid-body functions give the Pulse Width Control (PWC, Yang & Tomizuka)
and Pulse Amplitude Pulse Width Control (PAPWC, van de Wijdeven & Singh)
pulses and the minimum-time lower bound used by the LP bisection.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_bool, check_positive, finite_result

__all__ = ["SLIP_POS", "SLIP_NEG", "STICK", "MODE_NAMES", "FrictionLaw", "rigid_pulse_displacement",
           "pwc_pulse_width", "papwc_pulse", "RigidBound", "rigid_body_min_time", "bang_bound"]

#: The modes of mass 1: ``omega1 > 0``, friction ``+fc``; ``omega1 < 0``, friction ``-fc``;
#: ``omega1 = 0``, held by stiction. (``STICK = 0``, so ``mode * fc`` is the sliding torque of every mode.)
SLIP_POS, SLIP_NEG, STICK = 1, -1, 0
#: Names of the modes, for legends and mode histories.
MODE_NAMES = {SLIP_POS: "slip+", SLIP_NEG: "slip-", STICK: "stick"}


@dataclass(frozen=True)
class FrictionLaw:
    """Static + Coulomb friction of eq. (2).

    Parameters
    ----------
    fc : float
        Coulomb (sliding) friction torque (N m), ``> 0``.
    fs : float
        Static friction (stiction) torque (N m), ``>= fc``.
    """

    fc: float
    fs: float

    def __post_init__(self):
        fc = check_positive(self.fc, "fc")
        fs = check_positive(self.fs, "fs")
        if fs < fc:
            raise ParameterError(f"fs must be >= fc (static friction at least the Coulomb level, "
                             f"eq. (2)); got fs={fs}, fc={fc}")
        object.__setattr__(self, "fc", fc)
        object.__setattr__(self, "fs", fs)

    def torque(self, velocity, u_sum):
        """Friction torque (N m) of eq. (2) for velocity (rad/s) and net torque (N m).

        Exactly zero velocity means "not slipping".

        Parameters
        ----------
        velocity : float or array_like
            Velocity of mass 1 (rad/s).
        u_sum : float or array_like
            Net torque on mass 1 without friction (N m); used only where the
            velocity is zero. Broadcasts with ``velocity``.

        Returns
        -------
        float or ndarray
            ``fc sign(velocity)`` while slipping; at rest ``fs sign(u_sum)``
            beyond breakaway, else ``u_sum`` (N m). A float for scalar arguments.
        """
        v = np.asarray(velocity, dtype=float)
        s = np.asarray(u_sum, dtype=float)
        out = np.where(v != 0, self.fc * np.sign(v),                      # slipping
                       np.where(np.abs(s) > self.fs, self.fs * np.sign(s),  # breakaway
                                s))                                          # stuck
        return float(out) if out.ndim == 0 else out

    def mode(self, omega1: float, u_sum: float) -> int:
        """Mode of mass 1 at velocity ``omega1`` (rad/s) under net torque ``u_sum`` (N m), eq. (2).

        Parameters
        ----------
        omega1 : float
            Velocity of mass 1 (rad/s); exactly 0 means at rest.
        u_sum : float
            Net torque on mass 1 without friction (N m).

        Returns
        -------
        int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        """
        if omega1 > 0:
            return SLIP_POS
        if omega1 < 0:
            return SLIP_NEG
        return self.breakaway(u_sum)

    def breakaway(self, u_sum: float) -> int:
        """The slip mode a resting mass 1 breaks away into, or ``STICK`` while ``|u_sum| <= fs``.

        Parameters
        ----------
        u_sum : float
            Net torque on mass 1 without friction (N m).

        Returns
        -------
        int
            ``SLIP_POS`` above ``+fs``, ``SLIP_NEG`` below ``-fs``, else ``STICK``.
        """
        lo, hi = self.breakaway_levels
        if u_sum > hi:
            return SLIP_POS
        if u_sum < lo:
            return SLIP_NEG
        return STICK

    @property
    def breakaway_levels(self) -> tuple[float, float]:
        """``(lower, upper)``: the net torques (N m) at which a stuck mass 1 breaks away, ``(-fs, +fs)``."""
        return -self.fs, self.fs

    def at_stop(self, mode: int, u_sum: float) -> int:
        """Mode after ``omega1`` reaches 0 in a slip ``mode`` under net torque ``u_sum`` (N m).

        Parameters
        ----------
        mode : int
            The slip mode that ends (``SLIP_POS`` or ``SLIP_NEG``).
        u_sum : float
            Net torque on mass 1 at the stop (N m).

        Returns
        -------
        int
            ``STICK`` (held by stiction), ``-mode`` (the motion reverses) or
            ``mode`` (grazing: the net torque keeps it slipping the same way).
        """
        return self.breakaway(u_sum)

    def drive(self, mode, u):
        """Torque on mass 1 besides spring and damping (N m): ``u - mode fc`` slipping, 0 stuck.

        Parameters
        ----------
        mode : int or array_like of int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        u : float or array_like
            Input torque (N m); broadcasts with ``mode``.

        Returns
        -------
        float or ndarray
            A float for a scalar ``mode`` (the simulator's inner loop), else an array.
        """
        if isinstance(mode, (int, np.integer)):
            return 0.0 if mode == STICK else float(u) - mode * self.fc
        mode = np.asarray(mode)
        return np.where(mode == STICK, 0.0, np.asarray(u, dtype=float) - mode * self.fc)

    def sliding_torque(self, mode):
        """Friction torque while slipping in ``mode`` (N m): ``mode fc`` (0 for ``STICK``, where none slides).

        Parameters
        ----------
        mode : int or array_like of int

        Returns
        -------
        float or ndarray
        """
        return mode * self.fc

@finite_result
def rigid_pulse_displacement(width: float, amplitude: float, J: float, fc: float) -> float:
    """Displacement (rad) of a rigid body at rest after a pulse, Coulomb friction.

    The body (inertia ``J`` kg m^2) accelerates at ``(U - fc)/J`` for ``width``
    seconds, then coasts to rest decelerating at ``fc/J``; the velocity never
    changes sign, so friction acts as a constant bias (the PWC argument):

    .. math:: d = \\frac{U (U - f_c)\\, t_p^2}{2 J f_c}

    Parameters
    ----------
    width : float
        Pulse width ``t_p`` (s), >= 0.
    amplitude : float
        Pulse torque ``U`` (N m), > 0.
    J : float
        Inertia (kg m^2), > 0.
    fc : float
        Coulomb friction (N m), > 0.

    Returns
    -------
    float
        Displacement (rad); 0 if ``amplitude <= fc`` (the body does not move).
    """
    check_positive(width, "width", allow_zero=True)
    J = check_positive(J, "J")
    fc = check_positive(fc, "fc")
    U = check_positive(amplitude, "amplitude")
    if U <= fc:
        return 0.0
    return U * (U - fc) * width ** 2 / (2 * J * fc)

@finite_result
def pwc_pulse_width(displacement: float, amplitude: float, J: float, fc: float) -> float:
    """PWC: width (s) of a pulse that moves a rigid body by ``displacement`` under Coulomb friction.

    The inverse of :func:`rigid_pulse_displacement` in the width.

    Parameters
    ----------
    displacement : float
        Displacement (rad), >= 0.
    amplitude : float
        Pulse torque (N m), > ``fc``.
    J : float
        Inertia (kg m^2), > 0.
    fc : float
        Coulomb friction (N m), > 0.

    Returns
    -------
    float
        Pulse width (s).

    Raises
    ------
    ParameterError
        If ``amplitude <= fc``.
    """
    d = check_positive(displacement, "displacement", allow_zero=True)
    U = check_positive(amplitude, "amplitude")
    J = check_positive(J, "J")
    fc = check_positive(fc, "fc")
    if U <= fc:
        raise ParameterError(f"amplitude must be > fc = {fc} N m, got {U}")
    return math.sqrt(2 * J * fc * d / (U * (U - fc)))

@finite_result
def papwc_pulse(displacement: float, Umax: float, J: float, fc: float, T: float) -> tuple[float, float]:
    """PAPWC: pulse width rounded up to a multiple of ``T`` (s), amplitude lowered to match.

    Parameters
    ----------
    displacement : float
        Displacement ``d`` (rad), >= 0.
    Umax : float
        Largest pulse torque (N m), > ``fc``.
    J : float
        Inertia (kg m^2), > 0.
    fc : float
        Coulomb friction (N m), > 0.
    T : float
        Sampling time (s), > 0.

    Returns
    -------
    width : float
        The PWC width at ``Umax`` rounded up to whole samples, at least one (s).
    amplitude : float
        The amplitude ``U <= Umax`` solving ``U (U - fc) = 2 J fc d / width^2``
        so that the displacement is exact (N m).
    """
    T = check_positive(T, "T")
    tp = pwc_pulse_width(displacement, Umax, J, fc)
    n = max(1, math.ceil(tp / T - 1e-12))
    width = n * T
    c = 2 * J * fc * displacement / width ** 2
    U = 0.5 * (fc + math.sqrt(fc ** 2 + 4 * c))
    return width, U

@dataclass(frozen=True)
class RigidBound:
    """Minimum rest-to-rest time of the rigid body (all inertia lumped, ``J1 + J2``).

    Attributes
    ----------
    t_min : float
        Lower bound on the maneuver time (s).
    t_accel : float
        Duration of the full-torque phase (s).
    v_peak : float
        Peak velocity (rad/s).
    """

    t_min: float
    t_accel: float
    v_peak: float

@finite_result
def rigid_body_min_time(J: float, Umax: float, fc: float, x_f: float, braking: bool = False) -> RigidBound:
    """Lower bound on the LP's minimum time: bang-bang of the lumped rigid body, with or without braking.

    Summing both rows of eq. (1) gives ``J theta_c'' = u - f`` for the centre of
    inertia ``theta_c``. With positive velocity (the LP's assumption) ``f = fc``
    and ``0 <= u <= Umax`` (eq. (8)), so ``theta_c`` is a double integrator with
    acceleration in ``[-fc/J, (Umax - fc)/J]``; its rest-to-rest minimum time
    (accelerate at full torque, then coast on friction) bounds every feasible
    LP profile from below. With braking (``-Umax <= u <= Umax``) the
    deceleration is ``(Umax + fc)/J``. The one rigid-body bound of the package
    (the formula is :func:`bang_bound`).

    Parameters
    ----------
    J : float
        Total inertia ``J1 + J2`` (kg m^2), > 0.
    Umax : float
        Input bound (N m), > ``fc``.
    fc : float
        Coulomb friction (N m), > 0.
    x_f : float
        Rest-to-rest distance (rad), > 0.
    braking : bool
        Decelerate with ``u = -Umax`` instead of coasting with ``u = 0``.

    Returns
    -------
    RigidBound
        Minimum time, full-torque duration (s) and peak velocity (rad/s).

    Raises
    ------
    ParameterError
        If ``Umax <= fc``.
    """
    J = check_positive(J, "J")
    fc = check_positive(fc, "fc")
    Umax = check_positive(Umax, "Umax")
    x_f = check_positive(x_f, "x_f")
    if Umax <= fc:
        raise ParameterError(f"Umax must be > fc = {fc} N m (else nothing moves), got {Umax}")
    return bang_bound(J, Umax, fc, x_f, check_bool(braking, "braking"))


def bang_bound(J: float, Umax: float, fc: float, x_f: float, braking: bool) -> RigidBound:
    """The bang-coast (or bang-brake) formula of :func:`rigid_body_min_time` for values known to be valid.

    ``J, Umax, fc, x_f > 0`` and ``Umax > fc``, as a validated parameter set
    guarantees (an LP specification calls it without checking again).
    Accelerate at ``a = (Umax - fc)/J``, decelerate at ``d = fc/J`` (coast) or
    ``(Umax + fc)/J`` (brake): ``x_f = v^2/(2a) + v^2/(2d)``.

    Parameters
    ----------
    J : float
        Total inertia ``J1 + J2`` (kg m^2).
    Umax : float
        Input bound (N m).
    fc : float
        Coulomb friction (N m).
    x_f : float
        Distance (rad).
    braking : bool
        Decelerate with ``u = -Umax`` instead of ``u = 0``.

    Returns
    -------
    RigidBound
        Minimum time, full-torque duration (s) and peak velocity (rad/s).
    """
    a = (Umax - fc) / J
    d = (Umax + fc) / J if braking else fc / J
    t1 = math.sqrt(2 * x_f / (a * (1 + a / d)))                  # x_f = v^2/(2a) + v^2/(2d), v = a t1
    v = a * t1
    return RigidBound(t_min=t1 + v / d, t_accel=t1, v_peak=v)
