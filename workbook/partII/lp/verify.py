"""A profile on the exact stick-slip plant: what the LP does not constrain."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.validate import check_finite_array, check_positive
from ..params import TwoMassParameters, rest_target
from ..exact.flows import flows
from ..exact.friction import SLIP_NEG, SLIP_POS
from ..exact.timestepping import residual_vibration
from ..exact.stickslip import StickSlipResult, simulate_stickslip

__all__ = ["Verification", "interior_min_velocity1", "verify_profile", "pulse_summary"]

@dataclass
class Verification:
    """A profile simulated with the exact stick-slip simulator.

    Attributes
    ----------
    sim : StickSlipResult
        Exact simulation over ``[0, t_f + t_after]`` (input 0 after ``t_f``).
    t_f : float
        End of the profile (s).
    x_tf, target : ndarray
        State at ``t_f`` and the target ``(x_f, x_f, 0, 0)``.
    final_error : ndarray
        ``x_tf - target``.
    residual_tf : float
        Residual vibration amplitude at ``t_f`` (rad), energy based
        (:func:`workbook.partII.residual_vibration`).
    residual_after : float
        Half the peak-to-peak spring deflection ``theta2 - theta1`` after
        ``t_f`` (rad), from the simulation.
    min_omega1_model : tuple (rad/s, s)
        Minimum of ``omega1`` between samples for the LP's slip+ model (the
        LP only constrains sample instants).
    min_omega1_sim : tuple (rad/s, s)
        Minimum of ``omega1`` in the exact simulation on ``[0, t_f]`` (for a
        profile that lands, this is the 0 at rest at the start or at ``t_f``).
    min_omega1_interior : tuple (rad/s, s)
        The lowest *local* minimum of ``omega1`` strictly inside ``(0, t_f)``
        in the exact simulation: how close mass 1 comes to sticking during the
        manoeuvre (``(nan, nan)`` if ``omega1`` has no interior local minimum).
    stuck_intervals : list of (s, s)
        Where mass 1 sticks on ``[0, t_f]`` (exact simulation).
    slip_neg_time : float
        Time (s) mass 1 moves backwards on ``[0, t_f]``.
    rest_theta1 : float
        Position of mass 1 at the end of the simulation (rad).
    """

    sim: StickSlipResult
    t_f: float
    x_tf: np.ndarray
    target: np.ndarray
    final_error: np.ndarray
    residual_tf: float
    residual_after: float
    min_omega1_model: tuple
    min_omega1_sim: tuple
    min_omega1_interior: tuple
    stuck_intervals: list
    slip_neg_time: float
    rest_theta1: float


def _model_min_velocity1(plant, u, T: float, n_sub: int = 8) -> tuple:
    """Minimum of ``omega1`` of the LP's model (slip+ throughout) on ``n_sub`` points per sample.

    Returns ``(omega1 rad/s, time s)``: the lowest value at ``tau = j T / n_sub``,
    ``j = 1..n_sub``, after each sample (the first one in time on ties).
    """
    flow = flows(plant).by_mode[SLIP_POS]
    b = plant.friction.drive(np.full(len(u), SLIP_POS), u)        # drive u - fc of slip+ (the LP's model)
    Phi, gam = flow.transition(T)
    xs = np.zeros((4, len(b)))                                    # states at the samples, eq. (3)
    for i in range(len(b) - 1):
        xs[:, i + 1] = Phi.dot(xs[:, i]) + gam * b[i]
    idx = np.repeat(np.arange(len(b)), n_sub)
    j = np.tile(np.arange(1, n_sub + 1), len(b))
    w = flow.states(xs[:, idx], b[idx], j * (T / n_sub))[2]
    m = int(np.argmin(w))
    return float(w[m]), float((idx[m] + j[m] / n_sub) * T)


def interior_min_velocity1(sim, t_f: float) -> tuple[float, float]:
    """The lowest local minimum of ``omega1`` strictly inside ``(0, t_f)`` (exact).

    Candidates are the local minima of ``omega1`` over the input sample
    instants (already computed by the simulation; many per oscillation
    period); the three lowest are refined exactly with
    :meth:`~workbook.partII.StickSlipResult.min_velocity1` over their two
    neighbouring sample intervals.

    Parameters
    ----------
    sim : StickSlipResult
        An exact simulation covering ``[0, t_f]``.
    t_f : float
        End of the manoeuvre (s), > 0.

    Returns
    -------
    tuple of float
        ``(omega1 rad/s, time s)``, or ``(nan, nan)`` without an interior local minimum.
    """
    t_f = check_positive(t_f, "t_f")
    keep = sim.t_samples <= t_f * (1 + 1e-12)
    t, w = sim.t_samples[keep], sim.x_samples[2, keep]
    i = np.nonzero((w[1:-1] < w[:-2]) & (w[1:-1] <= w[2:]))[0] + 1
    if len(i) == 0:
        return (float("nan"), float("nan"))
    best = (np.inf, np.nan)
    for j in i[np.argsort(w[i])[:3]]:
        cand = sim.min_velocity1(float(t[j - 1]), float(t[j + 1]))
        best = min(best, (float(cand[0]), float(cand[1])))
    return best


def verify_profile(params: TwoMassParameters, u, T: float, t_after: float = 1.0,
                   plant=None, x_f: float | None = None) -> Verification:
    """Simulate a profile exactly and measure what the LP does not constrain.

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Input samples (N m), each held ``T`` s.
    T : float
        Hold time (s).
    t_after : float
        Simulated time after the profile (s), ``>= 0``.
    plant : TwoMassFriction, optional
        The "true" plant (e.g. with a stiffness error); default the nominal one.
    x_f : float, optional
        Target (rad), default ``params.x_f``.

    Returns
    -------
    Verification
    """
    T = check_positive(T, "T")
    u = check_finite_array(u, "u")
    t_after = check_positive(t_after, "t_after", allow_zero=True)
    plant = params.plant() if plant is None else plant
    xf = params.x_f if x_f is None else x_f
    t_f = len(u) * T
    sim = simulate_stickslip(plant, u, T, t_final=t_f + t_after if t_after > 0 else None)
    x_tf = sim.x_samples[:, len(u)]
    target = rest_target(xf)
    best = _model_min_velocity1(plant, u, T)
    m_sim = sim.min_velocity1(0.0, t_f)
    m_int = interior_min_velocity1(sim, t_f)
    if t_after > 0:
        tt = np.linspace(t_f, t_f + t_after, 2001)
        xa = sim.evaluate(tt)
        d = xa[1] - xa[0]
        res_after = 0.5 * float(d.max() - d.min())
    else:
        res_after = float("nan")
    stuck = [(a, min(b, t_f)) for a, b in sim.stuck_intervals() if a < t_f]
    neg = sum(min(b, t_f) - a for a, b in sim.intervals(SLIP_NEG) if a < t_f)
    return Verification(sim=sim, t_f=t_f, x_tf=x_tf, target=target, final_error=x_tf - target,
                        residual_tf=residual_vibration(plant, x_tf - np.r_[x_tf[0], x_tf[0], 0, 0]),
                        residual_after=res_after, min_omega1_model=best, min_omega1_sim=m_sim,
                        min_omega1_interior=m_int,
                        stuck_intervals=stuck, slip_neg_time=float(neg), rest_theta1=float(sim.final_state[0]))



def pulse_summary(u, T: float, Umax: float, tol: float = 1e-3) -> dict:
    """Describe how pulse-like a profile is.

    Parameters
    ----------
    u : array_like
        Input samples (N m).
    T : float
        Hold time (s).
    Umax : float
        Input bound (N m).
    tol : float
        Relative tolerance of "at a bound".

    Returns
    -------
    dict
        ``{"frac_at_bounds": fraction of samples within tol*Umax of 0 or Umax,
        "n_pulses": number of runs at Umax, "pulse_starts_s", "pulse_widths_s"}``.
    """
    u = np.asarray(u, dtype=float)
    at_max = u >= Umax * (1 - tol)
    at_zero = u <= Umax * tol
    edges = np.diff(np.r_[0, at_max.astype(int), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return {"frac_at_bounds": float(np.mean(at_max | at_zero)), "n_pulses": int(len(starts)),
            "pulse_starts_s": (starts * T).tolist(), "pulse_widths_s": ((ends - starts) * T).tolist()}

