"""The robust feedback controls the paper compares itself with: PD, PID, bang-bang, sliding mode (Part I, Sec. I, V).

Every controller is a sampled ``controller(t, state) -> u`` for
:func:`~workbook.core.simulate_sampled`, saturated at the same actuator limit
``u_max``. They are written in acceleration units (the plant (1) is a unit
mass) and divide by ``gain`` (the virtual axis: ``2.077e4`` mm/s^2 per N m).
A sensor turns the plant state into the measured ``(x, v)``: the state
itself (:class:`StateSensor`) or the motor-side encoder of the virtual axis
(:class:`EncoderSensor`, quantised, velocity by backward difference), as the
impulse law sees it.

The linear designs use python-control: :func:`pd_gains` and :func:`pid_gains`
place all closed-loop poles of the nominal model ``x'' + D x' = u`` at ``-omega``
(Ackermann's formula, :func:`control.acker`), :func:`linear_margins` gives
their stability margins (:func:`control.stability_margins`).
"""
from __future__ import annotations

import math

import numpy as np

from ..core.validate import check_positive

__all__ = ["StateSensor", "EncoderSensor", "PDController", "PIDController", "BangBangController",
           "SlidingModeController", "pd_gains", "pid_gains", "linear_margins", "switching_position"]


class StateSensor:
    """The true position and velocity: states ``x_index`` and ``v_index`` of the plant."""

    def __init__(self, x_index: int = 0, v_index: int = 1):
        """Pick the measured states.

        Parameters
        ----------
        x_index, v_index : int
            Indices of position and velocity in the plant state.
        """
        self.x_index, self.v_index = int(x_index), int(v_index)

    def reset(self) -> None:
        """Nothing to forget."""

    def measure(self, state) -> tuple[float, float]:
        """``(x, v)`` from the plant state.

        Parameters
        ----------
        state : sequence of float
            Plant state.

        Returns
        -------
        x, v : float
        """
        return float(state[self.x_index]), float(state[self.v_index])


class EncoderSensor:
    """Motor-side encoder: position quantised to ``resolution``, velocity by backward difference.

    Parameters
    ----------
    resolution : float
        Encoder step (mm), > 0.
    dt : float
        Sample time (s), > 0.
    v_init : float
        Velocity reported at the first sample (mm/s).
    """

    def __init__(self, resolution: float, dt: float, v_init: float = 0.0):
        self.resolution = check_positive(resolution, "resolution")
        self.dt = check_positive(dt, "dt")
        self.v_init = float(v_init)
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample."""
        self._prev = None

    def measure(self, state) -> tuple[float, float]:
        """Quantised position (mm) and backward-difference velocity (mm/s).

        Parameters
        ----------
        state : sequence of float
            Plant state (position first).

        Returns
        -------
        x, v : float
        """
        xq = round(float(state[0]) / self.resolution) * self.resolution
        v = self.v_init if self._prev is None else (xq - self._prev) / self.dt
        self._prev = xq
        return xq, v


class _Saturated:
    """Common part: sensor, gain, saturation, reset."""

    def __init__(self, u_max, gain, sensor):
        self.u_max = check_positive(u_max, "u_max")
        self.gain = check_positive(gain, "gain")
        self.sensor = StateSensor() if sensor is None else sensor

    def reset(self) -> None:
        """Reset the sensor (and the controller's own state)."""
        self.sensor.reset()

    def _out(self, accel: float) -> float:
        return max(-self.u_max, min(self.u_max, accel / self.gain))


class PDController(_Saturated):
    """``u = sat((-kp x - kd v) / gain)``.

    Parameters
    ----------
    kp : float
        Position gain (1/s^2), > 0.
    kd : float
        Velocity gain (1/s), >= 0.
    u_max : float
        Actuator limit (input unit), > 0.
    gain : float
        Acceleration per input unit, > 0 (1 for the unit mass).
    sensor : StateSensor or EncoderSensor, optional
        Default :class:`StateSensor`.
    """

    def __init__(self, kp: float, kd: float, u_max: float, gain: float = 1.0, sensor=None):
        super().__init__(u_max, gain, sensor)
        self.kp = check_positive(kp, "kp")
        self.kd = check_positive(kd, "kd", allow_zero=True)

    def __call__(self, t, state):
        """Input for the sample at ``t`` (s)."""
        x, v = self.sensor.measure(state)
        return self._out(-self.kp * x - self.kd * v)


class PIDController(_Saturated):
    """``u = sat((-kp x - kd v - ki z) / gain)``, ``z`` the integral of ``x`` with anti-windup.

    The integral is frozen while the output is saturated and integrating
    would push it further into saturation (conditional integration).

    Parameters
    ----------
    kp : float
        Position gain (1/s^2), > 0.
    ki : float
        Integral gain (1/s^3), >= 0.
    kd : float
        Velocity gain (1/s), >= 0.
    u_max : float
        Actuator limit (input unit), > 0.
    dt : float
        Sample time (s), > 0 (integration step).
    gain : float
        Acceleration per input unit, > 0.
    sensor : StateSensor or EncoderSensor, optional
        Default :class:`StateSensor`.
    """

    def __init__(self, kp: float, ki: float, kd: float, u_max: float, dt: float, gain: float = 1.0,
                 sensor=None):
        super().__init__(u_max, gain, sensor)
        self.kp = check_positive(kp, "kp")
        self.ki = check_positive(ki, "ki", allow_zero=True)
        self.kd = check_positive(kd, "kd", allow_zero=True)
        self.dt = check_positive(dt, "dt")
        self.reset()

    def reset(self) -> None:
        """Reset the sensor and the integral."""
        super().reset()
        self._z = 0.0

    def __call__(self, t, state):
        """Input for the sample at ``t`` (s)."""
        x, v = self.sensor.measure(state)
        a = -self.kp * x - self.kd * v - self.ki * self._z
        u = self._out(a)
        if abs(u) < self.u_max or (a > 0) == (x > 0):      # unsaturated, or integration unwinds it
            self._z += x * self.dt
        return u


def switching_position(v, u_max_accel: float, D_c: float):
    """Position of the time-optimal switching curve of ``x'' + D_c x' = u``, ``|u| <= U``.

    Braking at full ``U`` from velocity ``v`` reaches rest after
    ``v / D_c - (U / D_c^2) ln(1 + D_c |v| / U) sign(v)``; the curve is minus that
    (``v |v| / (2 U)`` for ``D_c = 0``).

    Parameters
    ----------
    v : float or ndarray
        Velocity (m/s or mm/s).
    u_max_accel : float
        Deceleration ``U`` (acceleration units), > 0.
    D_c : float
        Damping assumed by the curve (1/s), >= 0.

    Returns
    -------
    float or ndarray
        The position on the curve (same length unit).
    """
    U = check_positive(u_max_accel, "u_max_accel")
    D_c = check_positive(D_c, "D_c", allow_zero=True)
    v = np.asarray(v, dtype=float)
    if D_c == 0:
        dist = v * np.abs(v) / (2 * U)
    else:
        dist = v / D_c - U / D_c ** 2 * np.log1p(D_c * np.abs(v) / U) * np.sign(v)
    return -dist


class BangBangController(_Saturated):
    """Bang-bang feedback on the time-optimal switching curve, with the impulse law's dead bands.

    ``u = -u_max sign(x - x_s(v))`` with :func:`switching_position`; ``u = 0``
    while ``|x| <= x_deadband`` and ``|v| <= v_deadband``.

    Parameters
    ----------
    u_max : float
        Actuator limit (input unit), > 0.
    D_c : float
        Damping assumed by the switching curve (1/s), >= 0.
    x_deadband, v_deadband : float
        Dead bands (length, velocity units), >= 0.
    gain : float
        Acceleration per input unit, > 0.
    sensor : StateSensor or EncoderSensor, optional
        Default :class:`StateSensor`.
    """

    def __init__(self, u_max: float, D_c: float, x_deadband: float = 0.0, v_deadband: float = 0.0,
                 gain: float = 1.0, sensor=None):
        super().__init__(u_max, gain, sensor)
        self.D_c = check_positive(D_c, "D_c", allow_zero=True)
        self.x_deadband = check_positive(x_deadband, "x_deadband", allow_zero=True)
        self.v_deadband = check_positive(v_deadband, "v_deadband", allow_zero=True)

    def __call__(self, t, state):
        """Input for the sample at ``t`` (s)."""
        x, v = self.sensor.measure(state)
        if abs(x) <= self.x_deadband and abs(v) <= self.v_deadband:
            return 0.0
        s = x - float(switching_position(v, self.u_max * self.gain, self.D_c))
        return -math.copysign(self.u_max, s) if s else 0.0


class SlidingModeController(_Saturated):
    """Sliding-mode control with a boundary layer: ``u = -u_max sat((v + c x) / phi)``.

    On the surface ``v + c x = 0`` the motion is ``x' = -c x``, whatever the
    damping; inside the layer ``|s| < phi`` the law is linear (no chattering).

    Parameters
    ----------
    c : float
        Slope of the surface (1/s), > 0.
    phi : float
        Boundary-layer width (velocity units), > 0.
    u_max : float
        Actuator limit (input unit), > 0.
    gain : float
        Acceleration per input unit, > 0 (only the saturation uses the input unit).
    sensor : StateSensor or EncoderSensor, optional
        Default :class:`StateSensor`.
    """

    def __init__(self, c: float, phi: float, u_max: float, gain: float = 1.0, sensor=None):
        super().__init__(u_max, gain, sensor)
        self.c = check_positive(c, "c")
        self.phi = check_positive(phi, "phi")

    def __call__(self, t, state):
        """Input for the sample at ``t`` (s)."""
        x, v = self.sensor.measure(state)
        s = (v + self.c * x) / self.phi
        return -self.u_max * max(-1.0, min(1.0, s))


# --------------------------------------------------------------------------
# Linear designs on the nominal model (python-control)
# --------------------------------------------------------------------------

def pd_gains(omega: float, D_nominal: float) -> tuple[float, float]:
    """PD gains placing both closed-loop poles of ``x'' + D x' = u`` at ``-omega`` (Ackermann).

    The closed loop ``s^2 + (D + kd) s + kp`` equals ``(s + omega)^2`` for
    ``kp = omega^2``, ``kd = 2 omega - D``.

    Parameters
    ----------
    omega : float
        Pole magnitude (1/s), > ``D_nominal / 2`` (so that ``kd > 0``).
    D_nominal : float
        Nominal damping (1/s), > 0.

    Returns
    -------
    kp, kd : float
        Gains (1/s^2, 1/s).
    """
    import control as ct     # imported here: python-control costs about 1 s, and only the gains need it
    omega, D = check_positive(omega, "omega"), check_positive(D_nominal, "D_nominal")
    K = ct.acker(np.array([[0.0, 1.0], [0.0, -D]]), np.array([[0.0], [1.0]]), [-omega, -omega])
    K = np.ravel(K)
    return float(K[0]), float(K[1])


def pid_gains(omega: float, D_nominal: float) -> tuple[float, float, float]:
    """PID gains placing the three closed-loop poles (integral state added) at ``-omega``.

    ``s^3 + (D + kd) s^2 + kp s + ki = (s + omega)^3``: ``kp = 3 omega^2``,
    ``ki = omega^3``, ``kd = 3 omega - D``.

    Parameters
    ----------
    omega : float
        Pole magnitude (1/s), > ``D_nominal / 3``.
    D_nominal : float
        Nominal damping (1/s), > 0.

    Returns
    -------
    kp, ki, kd : float
        Gains (1/s^2, 1/s^3, 1/s).
    """
    import control as ct     # imported here: python-control costs about 1 s, and only the gains need it
    omega, D = check_positive(omega, "omega"), check_positive(D_nominal, "D_nominal")
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -D]])
    K = ct.acker(A, np.array([[0.0], [0.0], [1.0]]), [-omega] * 3)
    K = np.ravel(K)
    return float(K[1]), float(K[0]), float(K[2])


def linear_margins(kp: float, kd: float, D: float, ki: float = 0.0) -> dict:
    """Gain and phase margins of the PD/PID loop on ``1 / (s (s + D))`` (python-control).

    Parameters
    ----------
    kp : float
        Position gain (1/s^2), > 0.
    kd : float
        Velocity gain (1/s), >= 0.
    D : float
        Plant damping (1/s), > 0.
    ki : float
        Integral gain (1/s^3), >= 0.

    Returns
    -------
    dict
        ``gain margin`` (-, inf if none), ``phase margin (deg)``,
        ``crossover (rad/s)`` and the closed-loop ``poles`` (1/s).
    """
    import control as ct     # imported here: python-control costs about 1 s, and only the gains need it
    s = ct.tf("s")
    P = 1 / (s * (s + check_positive(D, "D")))
    C = (check_positive(kd, "kd", allow_zero=True) * s ** 2 + check_positive(kp, "kp") * s
         + check_positive(ki, "ki", allow_zero=True)) / s
    L = ct.minreal(C * P, verbose=False)
    gm, pm, _, _, wc, _ = ct.stability_margins(L)
    return {"gain margin": float(gm), "phase margin (deg)": float(pm), "crossover (rad/s)": float(wc),
            "poles": np.sort_complex(ct.poles(ct.feedback(L, 1)))}
