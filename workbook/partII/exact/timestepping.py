"""Independent references for the stick-slip simulator: fine time stepping, energy."""
from __future__ import annotations

import math

import numpy as np

from ...core.sampled import MAX_SAMPLES
from ...core.validate import check_finite_array, check_positive, check_size

__all__ = ["simulate_timestepping", "residual_vibration"]


def simulate_timestepping(plant, u, T: float, dt: float, x0=None,
                          t_final: float | None = None, v_zero: float | None = None):
    """Fine-step reference: fixed-step integration with a Karnopp stick band.

    An independent, deliberately simple check of :func:`simulate_stickslip`. It
    codes friction law (2) inline, on purpose, not through
    :class:`~workbook.partII.exact.friction.FrictionLaw`, so that it checks that law too:
    symplectic Euler steps of ``dt`` seconds; mass 1 is held at rest while
    ``|omega1| < v_zero`` and ``|u_sum| <= fs``, and a step that would
    reverse its motion while ``|u_sum| <= fs`` stops it instead. Accurate to
    ``O(dt)``.

    Parameters
    ----------
    plant : TwoMassFriction
        The plant (its damping included).
    u : array_like
        Input samples (N m), each held ``T``; 0 after the last one.
    T : float
        Hold time of each input sample (s), > 0.
    dt : float
        Integration step (s), > 0.
    x0 : array_like, shape (4,), optional
        Initial state (rad, rad, rad/s, rad/s); default at rest at 0.
    t_final : float, optional
        Simulated time (s); default ``len(u) * T``. ``round(t_final / dt)`` steps, at most
        :data:`~workbook.core.sampled.MAX_SAMPLES` (refused before anything is allocated).
    v_zero : float, optional
        Stick band of ``omega1`` (rad/s); default ``fc / J1 * dt``, the
        velocity friction removes in one step.

    Returns
    -------
    t : ndarray
        Times (s), ``dt`` apart.
    x : ndarray, shape (4, len(t))
        States.

    Raises
    ------
    ParameterError
        For a bad argument or more than :data:`~workbook.core.sampled.MAX_SAMPLES` steps.
    """
    T = check_positive(T, "T")
    dt = check_positive(dt, "dt")
    u = check_finite_array(u, "u")
    x = plant.check_state(np.zeros(4) if x0 is None else x0).copy()
    t_final = len(u) * T if t_final is None else check_positive(t_final, "t_final")
    n = check_size(round(t_final / dt), f"simulate_timestepping(t_final = {t_final:g} s, dt = {dt:g} s)",
                   MAX_SAMPLES, bytes_each=40.0, what="steps")
    v_zero = (plant.fc / plant.J1) * dt if v_zero is None else check_positive(v_zero, "v_zero", allow_zero=True)
    J1, J2, k, fc, fs = plant.J1, plant.J2, plant.k, plant.fc, plant.fs
    b, c1, c2 = plant.beta, plant.c1, plant.c2
    th1, th2, w1, w2 = map(float, x)
    out = np.empty((4, n + 1))
    out[:, 0] = x
    nu = len(u)
    for i in range(n):
        t = i * dt
        j = int(t / T + 1e-9)
        uk = float(u[j]) if j < nu else 0.0
        s = uk - k * (th1 - th2) - (b + c1) * w1 + b * w2
        if abs(w1) < v_zero and abs(s) <= fs:
            w1 = 0.0
            a1 = 0.0
        else:
            sgn = math.copysign(1.0, w1) if w1 != 0 else math.copysign(1.0, s)
            a1 = (s - fc * sgn) / J1
        a2 = (k * (th1 - th2) + b * w1 - (b + c2) * w2) / J2
        w1n = w1 + dt * a1
        if w1 != 0 and w1n * w1 < 0 and abs(s) <= fs:
            w1n = 0.0  # friction cannot reverse the motion within a step
        w1 = w1n
        w2 += dt * a2
        th1 += dt * w1
        th2 += dt * w2
        out[:, i + 1] = (th1, th2, w1, w2)
    return dt * np.arange(n + 1), out


def residual_vibration(plant, x) -> float:
    """Residual vibration amplitude (rad) of state ``x``: ``sqrt(2 E / k)`` of the energy ``E`` left.

    ``E`` is the kinetic plus spring energy (:meth:`TwoMassFriction.energy`),
    expressed as the spring deflection that would hold it. Zero only at rest
    with the spring relaxed; a state error ``delta`` gives an amplitude of
    order ``|delta|`` (so a curve that is flat at zero means the error is
    second order).

    Parameters
    ----------
    plant : TwoMassFriction
        Its inertias and stiffness.
    x : array_like, shape (4,)
        State (rad, rad, rad/s, rad/s).

    Returns
    -------
    float
        Amplitude (rad).
    """
    return float(math.sqrt(2 * plant.energy(np.asarray(x, dtype=float)) / plant.k))
