"""Braking and the creep margin: the LP's ``eps`` (eq. (7)) as a physical safety margin.

Two additions to the paper's LP, both on the exact stick-slip plant:

* **Braking.** With ``omega1 >= eps > 0`` at the samples (eq. (7)) the
  friction on mass 1 is ``+fc`` whatever the sign of ``u``; the bound (8)
  ``0 <= u <= Umax`` may be widened to ``-Umax <= u <= Umax`` and the
  problem stays an LP (``braking=True`` of :func:`~workbook.partII.min_time`).
  The rigid-body bound (:func:`~workbook.partII.rigid_body_min_time`)
  then decelerates at ``(Umax + fc)/J`` instead of ``fc/J``.
* **Creep margin.** An error ``dfc`` in the Coulomb level shifts the
  velocity of mass 1 of the slip+ model by ``-dfc d(t)`` with
  ``d_k = -d omega1(k) / d fc`` (eq. (5), :func:`velocity_deficit`): it
  does not depend on the input. Where the design creeps at ``omega1 ~ eps``
  mass 1 stops and sticks (``fs > fc``) unless
  ``eps >= S dfc max_k d_k`` (C1), :func:`eps_rule`, safety factor ``S``.
  The first sample must start and the last one stop mass 1: ``eps`` is
  capped at about ``T min(Umax - fc, fc - u_min) / J1`` (C2), :func:`eps_cap`.

A profile *survives* an error if its exact-plant miss after settling is
at most :data:`SURVIVE_FACTOR` times the linear-model miss
``dfc |d theta1(t_f) / d fc|`` (which no open-loop profile avoids).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.validate import check_positive
from ..lp.formulation import input_floor
from ..lp.model import design_model
from ..params import TwoMassParameters
from ..lp.search import min_time
from ..lp.sensitivity import fc_sensitivity
from ..lp.verify import verify_profile

__all__ = ["SAFETY", "SURVIVE_FACTOR", "FC_ERRORS", "K_ERRORS", "velocity_deficit", "deficit_bound",
           "eps_rule", "eps_cap", "linear_miss", "MarginRow", "exact_misses", "margin_row", "margin_sweep"]

#: Safety factor ``S`` of the creep-margin rule (C1).
SAFETY = 1.5
#: A profile survives a model error if its exact-plant miss is at most this times the linear miss.
SURVIVE_FACTOR = 2.0
#: Relative friction errors of the study (``fc`` of the true plant = ``(1 + e) fc``; ``fs`` unchanged).
FC_ERRORS = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2)
#: Relative stiffness errors of the study.
K_ERRORS = (-0.05, -0.01, 0.01, 0.05)


def velocity_deficit(params: TwoMassParameters, N: int, T: float | None = None) -> np.ndarray:
    """``d_k = -d omega1(k) / d fc`` of the slip+ model (5), ``k = 0..N``.

    From eq. (5), ``d x(k) / d fc = -sum_{j<k} A^j B`` (the last entry is
    :func:`~workbook.partII.fc_sensitivity`): the same for every input.

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of samples.
    T : float, optional
        Sampling time (s), default ``params.T``.

    Returns
    -------
    ndarray, shape (N + 1,)
        Velocity deficit per unit friction error (rad/s per N m).
    """
    m = design_model(params, T)
    s, out = np.zeros(len(m.Bd)), np.zeros(N + 1)
    for k in range(1, N + 1):
        s = m.Ad @ s + m.Bd                                     # sum_{j<k} A^j B, eq. (5)
        out[k] = s[m.i_vel]
    return out


def deficit_bound(params: TwoMassParameters, t, spring: bool = True) -> np.ndarray:
    """Closed-form bound on ``d(t)`` (rad/s per N m): rigid drift plus spring oscillation.

    Mass 1 alone (no spring) loses ``t / J1``; with the spring the deficit is
    ``t / J + J2 sin(w t) / (J1 J w)``, ``w = sqrt(k / J1 + k / J2)``,
    bounded by ``t / J + J2 / (J1 J w)`` (C3).

    Parameters
    ----------
    params : TwoMassParameters
    t : array_like
        Times (s), >= 0.
    spring : bool
        ``False``: the spring-free bound ``t / J1``.

    Returns
    -------
    ndarray
    """
    t = np.asarray(t, dtype=float)
    J1, J2 = params.J1, params.J2
    if not spring:
        return t / J1
    J, w = J1 + J2, np.sqrt(params.k / J1 + params.k / J2)
    return t / J + J2 / (J1 * J * w)


def eps_rule(params: TwoMassParameters, dfc: float, N: int, T: float | None = None,
             safety: float = SAFETY) -> float:
    """Creep margin for a friction uncertainty ``dfc``: ``eps = S dfc max_{0<k<N} d_k`` (C1).

    Parameters
    ----------
    params : TwoMassParameters
    dfc : float
        Friction uncertainty (N m), >= 0 (the true ``fc`` up to ``fc + dfc``).
    N : int
        Number of samples of the design (the deficit grows with time).
    T : float, optional
        Sampling time (s), default ``params.T``.
    safety : float
        Safety factor ``S`` > 0.

    Returns
    -------
    float
        ``eps`` (rad/s).
    """
    dfc = check_positive(dfc, "dfc", allow_zero=True)
    return check_positive(safety, "safety") * dfc * float(velocity_deficit(params, N, T)[1:N].max())


def eps_cap(params: TwoMassParameters, T: float | None = None, braking: bool = False) -> float:
    """Estimated largest ``eps`` (rad/s): ``T min(Umax - fc, fc - u_min) / J1`` (C2).

    The first sample must bring mass 1 from rest to ``eps`` and the last one
    from ``eps`` to rest, each within ``T``; the spring torque (small near
    rest) is neglected.

    Parameters
    ----------
    params : TwoMassParameters
    T : float, optional
        Sampling time (s), default ``params.T``.
    braking : bool
        ``u_min = -Umax`` instead of 0.

    Returns
    -------
    float
    """
    T = params.T if T is None else check_positive(T, "T")
    return T * min(params.Umax - params.fc, params.fc - input_floor(params.Umax, braking)) / params.J1


def linear_miss(params: TwoMassParameters, N: int, rel_fc: float, T: float | None = None) -> float:
    """Miss of ``theta1(t_f)`` of the linear slip+ model for ``fc -> (1 + rel_fc) fc`` (rad, signed).

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of samples.
    rel_fc : float
        Relative friction error.
    T : float, optional
        Sampling time (s).

    Returns
    -------
    float
    """
    m = design_model(params, T)
    return float(rel_fc * params.fc * fc_sensitivity(m.Ad, m.Bd, N)[0])


@dataclass
class MarginRow:
    """One design of the creep-margin study and its misses on perturbed exact plants.

    Attributes
    ----------
    eps : float
        Creep margin (rad/s).
    solver : str
        Solver that decided the minimum-time LP.
    braking : bool
    t_min : float
        Minimum time (s).
    N : int
        Samples.
    u : ndarray
        The profile (N m).
    min_omega1_samples : float
        Smallest ``omega1`` of the LP model at samples ``1..N-1`` (rad/s).
    nominal_miss : float
        ``|theta1(t_f) - x_f|`` on the nominal exact plant (rad).
    fc_tf, fc_rest, fc_linear : dict
        Relative fc error -> miss at ``t_f``, after settling (exact plant) and
        of the linear model (rad, absolute values).
    k_rest : dict
        Relative k error -> miss after settling (rad).
    """

    eps: float
    solver: str
    braking: bool
    t_min: float
    N: int
    u: np.ndarray
    min_omega1_samples: float
    nominal_miss: float
    fc_tf: dict
    fc_rest: dict
    fc_linear: dict
    k_rest: dict

    def survives(self, rel_fc: float) -> bool:
        """True if the exact-plant miss for ``rel_fc`` is within :data:`SURVIVE_FACTOR` of the linear one.

        Parameters
        ----------
        rel_fc : float
            One of the studied relative errors.

        Returns
        -------
        bool
        """
        return self.fc_rest[rel_fc] <= SURVIVE_FACTOR * self.fc_linear[rel_fc]

    @property
    def survivable(self) -> float:
        """Largest studied relative fc error such that it and every smaller one survive (0 if none)."""
        best = 0.0
        for e in sorted(self.fc_rest):
            if not self.survives(e):
                break
            best = e
        return best


def exact_misses(params: TwoMassParameters, u, T: float, rel_fc: float = 0.0, rel_k: float = 0.0,
                 t_after: float = 1.0) -> tuple[float, float]:
    """``(|theta1(t_f) - x_f|, |theta1(t_f + t_after) - x_f|)`` on a perturbed exact plant (rad).

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m).
    T : float
        Hold time (s).
    rel_fc, rel_k : float
        Relative errors of ``fc`` and ``k`` of the true plant (``fs`` unchanged).
    t_after : float
        Settling time simulated after ``t_f`` (s).

    Returns
    -------
    tuple of float
    """
    plant = params.plant(fc=params.fc * (1 + rel_fc), k=params.k * (1 + rel_k))
    v = verify_profile(params, u, T, t_after=t_after, plant=plant)
    return abs(float(v.final_error[0])), abs(v.rest_theta1 - params.x_f)


def margin_row(params: TwoMassParameters, eps: float, solvers=("CLARABEL",), braking: bool = False,
               T: float | None = None, fc_errors=FC_ERRORS, k_errors=K_ERRORS) -> MarginRow:
    """Minimum-time design at creep margin ``eps`` and its misses on perturbed exact plants.

    Parameters
    ----------
    params : TwoMassParameters
    eps : float
        Lower bound of ``omega1`` in eq. (7) (rad/s).
    solvers : sequence of str
        E.g. ``("CLARABEL",)`` (interior point) or ``("HIGHS",)`` (dual simplex: a vertex).
    braking : bool
    T : float, optional
        Sampling time (s).
    fc_errors, k_errors : sequence of float
        Relative errors to simulate.

    Returns
    -------
    MarginRow

    Raises
    ------
    ParameterError
        If ``eps`` is above what the last sample can stop (:func:`eps_cap`): no feasible ``N``.
    """
    r = min_time(params, T=T, eps_velocity=eps, solvers=tuple(solvers), braking=braking, time_budget=60.0)
    fc_tf, fc_rest, fc_lin = {}, {}, {}
    for e in fc_errors:
        fc_tf[e], fc_rest[e] = exact_misses(params, r.u, r.T, rel_fc=e)
        fc_lin[e] = abs(linear_miss(params, r.N, e, r.T))
    k_rest = {e: exact_misses(params, r.u, r.T, rel_k=e)[1] for e in k_errors}
    return MarginRow(eps=float(eps), solver=r.lp.solver, braking=braking, t_min=r.t_min, N=r.N, u=r.u,
                     min_omega1_samples=float(r.x[r.lp.model.i_vel, 1:r.N].min()),
                     nominal_miss=abs(float(verify_profile(params, r.u, r.T, t_after=0.0).final_error[0])),
                     fc_tf=fc_tf, fc_rest=fc_rest, fc_linear=fc_lin, k_rest=k_rest)


def margin_sweep(params: TwoMassParameters, eps_values, solvers=("CLARABEL",), braking: bool = False,
                 T: float | None = None) -> list:
    """:func:`margin_row` for each ``eps`` (one minimum-time search each); ``eps >=`` :func:`eps_cap` left out.

    Parameters
    ----------
    params : TwoMassParameters
    eps_values : sequence of float
        Creep margins (rad/s).
    solvers : sequence of str
    braking : bool
    T : float, optional

    Returns
    -------
    list of MarginRow
    """
    cap = eps_cap(params, T, braking)            # above it no N reaches the target (C2)
    return [margin_row(params, eps, solvers, braking, T) for eps in eps_values if eps < cap]
