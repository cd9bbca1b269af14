"""A profile on the exact stick-slip plant: what the LP does not constrain, and positivity between the samples.

Eq. (7) asks ``omega1 >= eps`` at the sample instants only. Inside a sample
the input is held, so ``omega1(k T + tau) = C (Phi(tau) x(k) + Gamma(tau)
(u(k) - fc))`` is affine in the inputs too (exact ZOH over a fraction of the
sample, :meth:`~workbook.partII.lp.model.DesignModel.substeps`): rows
``omega1 >= eps`` at ``between`` instants inside every sample keep the
problem an LP (``between=`` of :func:`~workbook.partII.min_time`).
Between two constrained instants ``h`` apart ``omega1`` can still dip by at
most ``max|d^2 omega1/dt^2| h^2 / 8``; while mass 1 slips forwards with the
input held, ``d^2 omega1/dt^2 = -(k / J1) (omega1 - omega2)`` (eq. (1)):
:func:`dip_bound`. :func:`between_study` measures, per solver and with or
without braking, the minimum time, the LP size, the lowest ``omega1``
between the samples on the exact plant and the final miss there.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.validate import check_bool, check_finite_array, check_int, check_positive, check_sequence
from ..params import TwoMassParameters, load_two_mass, rest_target
from ..exact.flows import flows
from ..exact.friction import SLIP_NEG, SLIP_POS
from ..exact.timestepping import residual_vibration
from ..exact.stickslip import StickSlipResult, simulate_stickslip
from .formulation import substep_times
from .model import predict_states

__all__ = ["Verification", "interior_min_velocity1", "verify_profile", "pulse_summary", "STUDY_SOLVERS",
           "STUDY_BETWEEN", "LANDED_MISS", "BetweenRow", "model_min_velocity1", "dip_bound", "between_row",
           "between_study"]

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


# -- positivity between the samples ----------------------------------------------------------

#: The solvers of the study: two interior points, HiGHS dual simplex and ``scipy.optimize.linprog``
#: (``highs-ds``, through cvxpy), the last two returning vertices.
STUDY_SOLVERS = ("CLARABEL", "HIGHS-ipm", "HIGHS", "SCIPY")
#: Interior points per sample of the study's rows between samples: spacing ``T / 4``, where the dip
#: bound (:func:`dip_bound`) of every profile of the study is below ``eps = 1e-4 rad/s`` at ``T = 1 ms``
#: (at most 6.7e-5 rad/s, the vertex braking profile; one point leaves it above ``eps``).
STUDY_BETWEEN = 3
#: A profile lands if its exact-plant miss at ``t_f`` is at most this (rad), both masses.
LANDED_MISS = 1e-6


@dataclass(frozen=True)
class BetweenRow:
    """One minimum-time profile and what it does between the samples on the exact plant.

    Attributes
    ----------
    solver : str
        The only solver of the search.
    braking : bool
        Bounds ``-Umax <= u <= Umax`` instead of eq. (8).
    between : int
        Interior points per sample with a row ``omega1 >= eps`` (0: eq. (7) only).
    t_min : float
        Minimum time (s).
    N : int
        Its number of samples.
    rows, nonzeros : int
        Constraint rows and nonzeros of the LP at ``N`` (:meth:`~workbook.partII.LPSpec.size`).
    min_omega1_model : float
        Lowest ``omega1`` of the LP's slip+ model between the samples, on a grid of
        ``n_sub`` points per sample, samples ``1..N-2`` (rad/s).
    min_omega1_exact : float
        Lowest ``omega1`` on the exact plant on ``[T, t_f - T]`` (rad/s): negative
        or 0 if mass 1 reverses or sticks between the samples.
    stuck_time : float
        Time mass 1 is stuck or moves backwards before ``t_f`` on the exact plant (s).
    miss : float
        ``max(|theta1(t_f) - x_f|, |theta2(t_f) - x_f|)`` on the exact plant (rad).
    dip : float
        :func:`dip_bound` of the profile at the spacing of its constrained instants (rad/s).
    """

    solver: str
    braking: bool
    between: int
    t_min: float
    N: int
    rows: int
    nonzeros: int
    min_omega1_model: float
    min_omega1_exact: float
    stuck_time: float
    miss: float
    dip: float

    @property
    def landed(self) -> bool:
        """True if the exact-plant miss is at most :data:`LANDED_MISS`."""
        return self.miss <= LANDED_MISS


def model_min_velocity1(model, u, n_sub: int = 32) -> tuple[float, float]:
    """Lowest ``omega1`` of the slip+ model (5) inside samples ``1..N-2`` on ``n_sub - 1`` points each.

    The first and the last sample are left out (``omega1`` is 0 at ``t = 0``
    and at ``t_f`` by design).

    Parameters
    ----------
    model : DesignModel
        The LP's design model.
    u : array_like
        Input samples (N m).
    n_sub : int
        Sub-intervals per sample, >= 2.

    Returns
    -------
    tuple of float
        ``(omega1 rad/s, time s)``.
    """
    n_sub = check_int(n_sub, "n_sub", 2)
    u = np.asarray(u, dtype=float)
    fc, c, T = model.params.fc, model.i_vel, model.T
    x = predict_states(model.Ad, model.Bd, u, fc, model.x0)
    taus = substep_times(T, n_sub - 1)
    Phi, Gam = model.substeps(taus)
    k = np.arange(1, len(u) - 1)
    w = Phi[:, c, :] @ x[:, k] + Gam[:, c][:, None] * (u[k] - fc)[None, :]     # (taus, samples)
    j, i = np.unravel_index(int(np.argmin(w)), w.shape)
    return float(w[j, i]), float(k[i] * T + taus[j])


def dip_bound(params: TwoMassParameters, x, h: float) -> float:
    """Largest dip of ``omega1`` below its values at instants ``h`` apart: ``k max|omega1 - omega2| h^2 / (8 J1)``.

    With the input held, ``d^2 omega1/dt^2 = -(k/J1)(omega1 - omega2)`` while
    mass 1 slips forwards (eq. (1)); a function whose second derivative is
    bounded by ``M`` lies at most ``M h^2 / 8`` below the chord of two points
    ``h`` apart. ``max|omega1 - omega2|`` is taken at the samples, times 1.1
    for its change within a sample (an estimate, not a proof).

    Parameters
    ----------
    params : TwoMassParameters
    x : ndarray, shape (n, N + 1)
        States at the samples (``omega1``, ``omega2`` are rows 2 and 3).
    h : float
        Spacing of the constrained instants (s): ``T / (between + 1)``.

    Returns
    -------
    float
        The bound (rad/s).
    """
    dw = 1.1 * float(np.abs(x[2] - x[3]).max())
    return params.k / params.J1 * dw * h ** 2 / 8


def between_row(params: TwoMassParameters, solver: str, braking: bool, between: int,
                T: float | None = None, eps_velocity=None) -> BetweenRow:
    """Search the minimum time with one solver and measure the profile between the samples (exact plant).

    Parameters
    ----------
    params : TwoMassParameters
    solver : str
        One of :data:`~workbook.partII.lp.solvers.SOLVER_NAMES`, the only one tried.
    braking : bool
    between : int
        Interior points per sample with a velocity row, >= 0.
    T : float, optional
        Sampling time (s), default ``params.T``.
    eps_velocity : float or callable, optional
        See :func:`~workbook.partII.min_time`.

    Returns
    -------
    BetweenRow
    """
    from .search import min_time
    from .solvers import LPSpec
    r = min_time(params, T=T, solvers=(solver,), braking=braking, between=between, eps_velocity=eps_velocity)
    size = LPSpec(params, T=T, braking=braking, between=between, solvers=(solver,)).size(r.N)
    v = verify_profile(params, r.u, r.T, t_after=0.0)
    t_f = r.N * r.T
    w_exact = v.sim.min_velocity1(r.T, t_f - r.T)[0]
    stuck = sum(b - a for a, b in v.stuck_intervals) + v.slip_neg_time
    return BetweenRow(solver=solver, braking=bool(braking), between=int(between), t_min=r.t_min, N=r.N,
                      rows=size.constraints, nonzeros=size.nonzeros,
                      min_omega1_model=model_min_velocity1(r.lp.model, r.u)[0], min_omega1_exact=float(w_exact),
                      stuck_time=float(stuck), miss=float(np.abs(v.final_error[:2]).max()),
                      dip=dip_bound(params, r.x, r.T / (between + 1)))


def between_study(params: TwoMassParameters | None = None, solvers=STUDY_SOLVERS, braking=(False, True),
                  between=(0, STUDY_BETWEEN), T: float | None = None) -> list[BetweenRow]:
    """:func:`between_row` for every solver, braking setting and number of points between samples.

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: ``data/two_mass.json``.
    solvers : sequence of str
        Default :data:`STUDY_SOLVERS`.
    braking : sequence of bool
    between : sequence of int
        Default ``(0, STUDY_BETWEEN)``: eq. (7) alone, then with the rows between samples.
    T : float, optional
        Sampling time (s).

    Returns
    -------
    list of BetweenRow
        In the order braking, solver, between.
    """
    params = load_two_mass() if params is None else params
    braking = [check_bool(b, "braking") for b in check_sequence(braking, "braking", what="bools", example="(False,)")]
    solvers = check_sequence(solvers, "solvers", what="solver names", example="('HIGHS',)")
    between = [check_int(b, "between", 0) for b in check_sequence(between, "between", what="ints", example="(0, 4)")]
    return [between_row(params, s, br, b, T) for br in braking for s in solvers for b in between]
