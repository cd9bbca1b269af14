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
* **Per-sample margin.** ``omega1`` is affine in ``fc``, so eq. (7) at both
  ends of ``[fc - dfc, fc + dfc]`` is ``omega1(t) >= eps0 + dfc |d(t)|`` (C4),
  still an LP (:func:`per_sample_eps`, a callable ``eps_velocity``).

A profile *passes* a friction error ``fc -> (1 + e) fc`` (:func:`check_fc_error`)
if, on the exact plant, mass 1 never leaves forward slip between its
breakaway and the last hold interval ``[t_f - T, t_f]`` (no stick, no
backward slip: a stuck profile never passes), and its miss after settling
is at most :data:`SURVIVE_FACTOR` times the linear-model miss
``dfc |d theta1(t_f) / d fc|`` (which no open-loop profile avoids) plus the
nominal miss. :func:`survivable_fc_error` finds the contiguous survivable
range ``[0, e*]`` by bisection.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_bool, check_int, check_positive
from ..exact.friction import SLIP_NEG, STICK
from ..exact.stickslip import simulate_stickslip
from ..lp.formulation import input_floor
from ..lp.model import design_model, predict_states
from ..params import TwoMassParameters
from ..lp.search import min_time
from ..lp.sensitivity import fc_sensitivity

__all__ = ["SAFETY", "SURVIVE_FACTOR", "MISS_ATOL", "THRESHOLD_RTOL", "THRESHOLD_EVALS", "FC_ERRORS", "K_ERRORS",
           "velocity_deficit", "deficit_bound", "eps_rule", "eps_cap", "linear_miss", "FcCheck", "check_fc_error",
           "FcThreshold", "predicted_fc_threshold", "survivable_fc_error", "per_sample_eps", "MarginRow",
           "exact_misses", "margin_row", "miss_box", "margin_sweep"]

#: Safety factor ``S`` of the creep-margin rule (C1).
SAFETY = 1.5
#: A profile survives a model error if its exact-plant miss is at most this times the linear miss
#: (plus the nominal miss), and mass 1 never sticks inside the profile (:func:`check_fc_error`).
SURVIVE_FACTOR = 2.0
#: Absolute slack of the final-miss bound (rad): simulation round-off.
MISS_ATOL = 1e-9
#: Relative tolerance of the bisection of :func:`survivable_fc_error`: ``hi - lo <= rtol hi``.
THRESHOLD_RTOL = 0.01
#: Evaluation budget (exact simulations) of :func:`survivable_fc_error`.
THRESHOLD_EVALS = 40
#: Relative friction errors of the study (``fc`` of the true plant = ``(1 + e) fc``; ``fs`` unchanged).
FC_ERRORS = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2)
#: Relative stiffness errors of the study.
K_ERRORS = (-0.05, -0.01, 0.01, 0.05)


def _slip_flow(params: TwoMassParameters, tau) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi(tau), Gamma(tau))`` of the continuous slip+ model: ``x(tau) = Phi x(0) + Gamma (u - fc)``.

    One matrix exponential of the augmented matrix ``[[A, B], [0, 0]] tau``
    per entry of ``tau`` (the ZOH of eq. (3) at ``tau``; exact at any instant).

    Parameters
    ----------
    params : TwoMassParameters
    tau : array_like
        Times (s), >= 0.

    Returns
    -------
    Phi : ndarray, shape (len(tau), 4, 4)
    Gamma : ndarray, shape (len(tau), 4)
    """
    from scipy.linalg import expm
    plant = params.plant()
    A, B = np.asarray(plant.A, dtype=float), np.asarray(plant.B, dtype=float).reshape(-1)
    n = len(B)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, B
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    uniq, inv = np.unique(tau, return_inverse=True)          # one exponential per distinct instant
    E = np.array([expm(M * ti) for ti in uniq]).reshape(len(uniq), n + 1, n + 1)[inv.reshape(-1)]
    return E[:, :n, :n], E[:, :n, n]


def velocity_deficit(params: TwoMassParameters, N: int | None = None, T: float | None = None,
                     t=None) -> np.ndarray:
    """``d = -d omega1 / d fc`` of the slip+ model (5): at the samples ``k = 0..N``, or at times ``t``.

    From eq. (5), ``d x(k) / d fc = -sum_{j<k} A^j B`` (the last entry is
    :func:`~workbook.partII.fc_sensitivity`): the same for every input. At
    any instant ``t`` (between samples too) it is the response of ``omega1``
    to a unit step of friction from 0: ``d(t) = C int_0^t e^(A s) B ds``
    (exact, one matrix exponential per instant; at ``t = k T`` equal to the
    sampled value). It is negative on part of the first spring period when
    ``J2 > J1`` (there a *smaller* ``fc`` slows mass 1).

    Parameters
    ----------
    params : TwoMassParameters
    N : int, optional
        Number of samples (required without ``t``).
    T : float, optional
        Sampling time (s), default ``params.T`` (ignored with ``t``).
    t : array_like, optional
        Instants (s), >= 0: return ``d(t)`` there instead of at the samples.

    Returns
    -------
    ndarray
        Velocity deficit per unit friction error (rad/s per N m), shape
        ``(N + 1,)`` or the shape of ``t``.
    """
    if t is not None:
        tt = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(tt)) or np.any(tt < 0):
            raise ParameterError("t must hold finite times >= 0 s")
        flat = tt.reshape(-1)
        T = params.T if T is None else check_positive(T, "T")
        k = np.floor(flat / T * (1 + 1e-12)).astype(int)       # t = k T + tau, 0 <= tau < T
        tau = np.maximum(flat - k * T, 0.0)
        sens = _deficit_states(params, int(k.max(initial=0)), T)
        Phi, Gam = _slip_flow(params, np.round(tau / T, 12) * T)
        out = np.einsum("ia,ia->i", Phi[:, 2, :], sens[:, k].T) + Gam[:, 2]
        return out.reshape(tt.shape)
    if N is None:
        raise ParameterError("velocity_deficit needs N (number of samples) or t (instants, s)")
    N = check_int(N, "N", 1)
    return _deficit_states(params, N, T)[2].copy()


def _deficit_states(params: TwoMassParameters, N: int, T: float | None) -> np.ndarray:
    """``-d x(k) / d fc = sum_{j<k} A^j B`` of eq. (5), ``k = 0..N``: shape ``(4, N + 1)``."""
    m = design_model(params, T)
    out = np.zeros((len(m.Bd), N + 1))
    for k in range(N):
        out[:, k + 1] = m.Ad @ out[:, k] + m.Bd                  # sum_{j<k} A^j B, eq. (5)
    return out


def deficit_bound(params: TwoMassParameters, t, spring: bool = True) -> np.ndarray:
    """Closed-form upper bounds on ``d(t)`` (rad/s per N m): rigid drift plus spring oscillation (C3).

    With the spring (no damping) the deficit is exactly
    ``d(t) = t / J + J2 sin(w t) / (J1 J w)``, ``w = sqrt(k / J1 + k / J2)``,
    ``J = J1 + J2``. Two bounds hold for every ``t >= 0``:
    ``d(t) <= t / J + J2 / (J1 J w)`` (``sin <= 1``, returned with ``spring=True``)
    and ``d(t) <= t / J1`` (``sin x <= x``; mass 1 alone, ``spring=False``).
    Neither is below the other everywhere: ``t / J + J2 / (J1 J w) <= t / J1``
    only for ``t >= 1 / w`` (about 34 ms here); so ``d(t) <= min`` of the two,
    and the chain ``d <= t/J + J2/(J1 J w) <= t/J1`` is false for ``t < 1/w``.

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
    return T * min(params.Umax - params.fc, params.fc - input_floor(params.Umax, check_bool(braking, "braking"))) \
        / params.J1


def per_sample_eps(params: TwoMassParameters, dfc: float, eps0: float | None = None, uniform: bool = False):
    """Velocity floor ``eps(t)`` for a friction interval ``[fc - dfc, fc + dfc]``: the LP's eq. (7) per instant.

    ``omega1`` of the slip+ model is affine in ``fc``:
    ``omega1(t; fc + e) = omega1(t; fc) - e d(t)`` (:func:`velocity_deficit`).
    Requiring ``omega1 >= eps0`` at both ends of the interval is
    ``omega1(t) >= eps0 + dfc |d(t)|`` (per-sample margin): where ``d(t) > 0``
    the end ``fc + dfc`` binds, where ``d(t) < 0`` (part of the first spring
    period, ``J2 > J1``) the end ``fc - dfc``. With ``uniform=True`` the floor
    is ``eps0 + dfc max d`` over the LP's instants: the uniform rule (C1) with
    ``S = 1``, the same for every instant.

    Parameters
    ----------
    params : TwoMassParameters
    dfc : float
        Half-width of the friction interval (N m), >= 0.
    eps0 : float, optional
        Floor kept at both ends (rad/s), >= 0; default ``params.eps_velocity``.
    uniform : bool
        The uniform floor instead of the per-sample one.

    Returns
    -------
    callable
        ``eps(t) -> ndarray`` (rad/s) of the instants ``t`` (s), as accepted by
        ``eps_velocity`` of :func:`~workbook.partII.min_time`.
    """
    dfc = check_positive(dfc, "dfc", allow_zero=True)
    eps0 = params.eps_velocity if eps0 is None else check_positive(eps0, "eps0", allow_zero=True)

    def eps(t):
        d = np.abs(velocity_deficit(params, t=np.asarray(t, dtype=float)))
        return eps0 + dfc * (np.full(d.shape, d.max(initial=0.0)) if uniform else d)
    return eps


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


@dataclass(frozen=True)
class FcCheck:
    """One profile on the exact plant with ``fc -> (1 + rel_fc) fc`` (``fs`` unchanged): pass or fail.

    Attributes
    ----------
    rel_fc : float
        Relative friction error.
    t_stop : float or None
        First instant (s) mass 1 leaves forward slip inside the profile: the start of
        a stick or backward-slip interval in ``[0, t_f - T)`` (a stick starting at
        ``t = 0`` counts only if it lasts beyond the first sample: the breakaway);
        ``None`` if mass 1 slips forwards from its breakaway to the last hold
        interval ``[t_f - T, t_f]``, where every profile stops it (the landing
        window ``t_land`` of :func:`check_fc_error`, default ``T``).
    miss_tf, miss_rest : float
        ``|theta1 - x_f|`` at ``t_f`` and after settling (rad).
    miss_linear : float
        ``|rel_fc fc d theta1(t_f) / d fc|`` of the slip+ model (rad).
    miss_bound : float
        ``SURVIVE_FACTOR miss_linear + nominal miss after settling + MISS_ATOL`` (rad).
    """

    rel_fc: float
    t_stop: float | None
    miss_tf: float
    miss_rest: float
    miss_linear: float
    miss_bound: float

    @property
    def stuck(self) -> bool:
        """True if mass 1 stops (sticks or reverses) inside the profile (see :attr:`t_stop`)."""
        return self.t_stop is not None

    @property
    def passes(self) -> bool:
        """Not :attr:`stuck` and ``miss_rest <= miss_bound``: a stuck profile never passes."""
        return not self.stuck and self.miss_rest <= self.miss_bound


def _first_stop(sim, T: float, t_f: float, t_land: float) -> float | None:
    """Start (s) of the first stick / backward-slip interval in ``[0, t_f - t_land)`` beyond the breakaway."""
    starts = [a for a, b in sim.intervals(STICK) + sim.intervals(SLIP_NEG)
              if b > a and a < t_f - t_land * (1 + 1e-9) and not (a <= 0.0 and b <= T * (1 + 1e-9))]
    return min(starts) if starts else None


def check_fc_error(params: TwoMassParameters, u, T: float, rel_fc: float, nominal_miss: float = 0.0,
                   t_after: float = 1.0, t_land: float | None = None) -> FcCheck:
    """Simulate a profile exactly with ``fc -> (1 + rel_fc) fc`` and apply the pass criterion.

    The criterion (:attr:`FcCheck.passes`): mass 1 never sticks or reverses
    between its breakaway and the last hold interval, and the miss after
    settling is at most ``SURVIVE_FACTOR |linear miss| + nominal_miss + MISS_ATOL``.

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m), each sample held ``T``.
    T : float
        Hold time (s).
    rel_fc : float
        Relative friction error, ``> -1`` and ``(1 + rel_fc) fc <= fs``.
    nominal_miss : float
        Miss after settling of the profile on the nominal plant (rad), >= 0.
    t_after : float
        Settling time simulated after ``t_f`` (s), > 0.
    t_land : float, optional
        Landing window (s): a stop in ``[t_f - t_land, t_f]`` is the landing, not a stick.
        Default ``T``: the last hold interval, after the last sample that eq. (7)
        keeps above ``eps`` (a stop before it means the margin at a constrained
        sample was used up).

    Returns
    -------
    FcCheck
    """
    u = np.asarray(u, dtype=float)
    T, t_after = check_positive(T, "T"), check_positive(t_after, "t_after")
    fc = params.fc * (1 + float(rel_fc))
    if not (0 < fc <= params.fs):
        raise ParameterError(f"rel_fc must give 0 < fc <= fs = {params.fs} N m, got rel_fc = {rel_fc}")
    N, t_f = len(u), len(u) * T
    t_land = T if t_land is None else check_positive(t_land, "t_land")
    sim = simulate_stickslip(params.plant(fc=fc), u, T, t_final=t_f + t_after)
    lin = abs(linear_miss(params, N, rel_fc, T))
    return FcCheck(rel_fc=float(rel_fc), t_stop=_first_stop(sim, T, t_f, t_land),
                   miss_tf=abs(float(sim.x_samples[0, N]) - params.x_f),
                   miss_rest=abs(float(sim.final_state[0]) - params.x_f), miss_linear=lin,
                   miss_bound=SURVIVE_FACTOR * lin + check_positive(nominal_miss, "nominal_miss", True) + MISS_ATOL)


@dataclass(frozen=True)
class FcThreshold:
    """The contiguous survivable friction error ``[0, survivable]`` of a profile (:func:`survivable_fc_error`).

    Attributes
    ----------
    survivable : float
        Largest relative error found to pass (0 if the nominal plant already fails).
    first_failure : float or None
        Smallest error found to fail (``None``: ``e_max`` passes); the threshold is in
        ``(survivable, first_failure]``, ``first_failure - survivable <= rtol first_failure``.
    checks : tuple of FcCheck
        Every evaluation, sorted by ``rel_fc`` (the first is ``rel_fc = 0``).
    rtol : float
        Relative tolerance of the bisection.
    converged : bool
        False if the evaluation budget ran out before the tolerance was met.
    """

    survivable: float
    first_failure: float | None
    checks: tuple
    rtol: float
    converged: bool

    @property
    def n_evals(self) -> int:
        """Number of exact simulations."""
        return len(self.checks)


def predicted_fc_threshold(params: TwoMassParameters, u, T: float, n_sub: int = 64) -> float:
    """Relative fc error at which the slip+ model predicts mass 1 first stops inside the profile.

    Before it stops, the exact plant with ``(1 + e) fc`` *is* the slip+ model:
    ``omega1(t) - e fc d(t)`` (:func:`velocity_deficit`). Mass 1 stays in
    forward slip on ``(0, t_f - T]`` while this is positive, so the first stop
    is at ``e* = min omega1(t) / (fc d(t))`` over the instants with ``d(t) > 0``.
    Evaluated at ``n_sub`` instants per hold interval (an upper estimate of the
    continuous minimum; the bisection of :func:`survivable_fc_error` decides).

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m).
    T : float
        Hold time (s).
    n_sub : int
        Instants per hold interval, >= 1.

    Returns
    -------
    float
        ``e*`` (``inf`` if ``d <= 0`` everywhere).
    """
    u = np.asarray(u, dtype=float)
    T, n_sub = check_positive(T, "T"), check_int(n_sub, "n_sub", 1)
    N = len(u)
    m = design_model(params, T)
    x = predict_states(m.Ad, m.Bd, u, params.fc, m.x0)            # design states at the samples, eq. (5)
    sens = _deficit_states(params, N, T)                          # -d x(k) / d fc
    Phi, Gam = _slip_flow(params, T * np.arange(1, n_sub + 1) / n_sub)
    k = np.arange(N - 1)                                          # hold intervals up to t_f - T
    w = np.einsum("ja,ak->kj", Phi[:, 2, :], x[:, k]) + np.outer(u[k] - params.fc, Gam[:, 2])   # omega1(kT + tau)
    d = np.einsum("ja,ak->kj", Phi[:, 2, :], sens[:, k]) + Gam[None, :, 2]      # d(kT + tau)
    pos = d > 0
    return float(np.min(w[pos] / (params.fc * d[pos]))) if pos.any() else float("inf")


def _bracket(ok, e: float, e_min: float, e_max: float, step: float, budget) -> tuple[float, float | None]:
    """``(lo, hi)``: ``ok(lo)`` (or ``lo = 0``), ``not ok(hi)`` (``None`` if ``e_max`` passes); steps grow geometrically."""
    lo, hi = 0.0, None
    while budget():
        if ok(e):
            lo = e
            if e >= e_max or hi is not None:
                break
            e = min(e * step, e_max)
        else:
            hi = e
            if lo > 0 or e <= e_min:
                break
            e = max(e / step, e_min)
        step *= step
    return lo, hi


def survivable_fc_error(params: TwoMassParameters, u, T: float, rtol: float = THRESHOLD_RTOL,
                        max_evals: int = THRESHOLD_EVALS, guess: float | None = None, e_max: float = 1.0,
                        e_min: float = 1e-7, t_after: float = 1.0, t_land: float | None = None,
                        nominal: FcCheck | None = None) -> FcThreshold:
    """The contiguous survivable relative friction error of a profile on the exact plant, by bisection.

    Pass/fail of each error is :func:`check_fc_error` (a stuck profile never
    passes; miss after settling ``<= SURVIVE_FACTOR`` linear miss + nominal
    miss). From ``e = 0`` (the nominal plant, evaluated first), a bracket is
    grown geometrically from ``guess (1 - rtol / 2)`` (step ``1 + rtol``, squared
    each step) until one error passes and a larger one fails, then bisected until
    ``first_failure - survivable <= rtol first_failure``. This assumes pass/fail
    monotone in ``e`` above 0 (the slip+ deficit ``e fc d(t)`` grows with ``e``;
    tests check it on a fine grid).

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m).
    T : float
        Hold time (s).
    rtol : float
        Relative tolerance, in (0, 0.5).
    max_evals : int
        Budget of exact simulations (>= 3), the nominal one included.
    guess : float, optional
        Start of the bracket (default :func:`predicted_fc_threshold`, clipped to ``[e_min, e_max]``).
    e_max : float
        Largest error tried (returned as ``survivable`` if it passes), ``(1 + e_max) fc <= fs``.
    e_min : float
        Smallest error tried (if it fails, ``survivable = 0``).
    t_after : float
        Settling time after ``t_f`` (s).
    t_land : float, optional
        Landing window of :func:`check_fc_error` (s), default ``T``.
    nominal : FcCheck, optional
        :func:`check_fc_error` at ``rel_fc = 0`` with the same ``t_after`` and ``t_land``, if already
        simulated (else simulated here).

    Returns
    -------
    FcThreshold
    """
    rtol = check_positive(rtol, "rtol")
    if rtol >= 0.5:
        raise ParameterError(f"rtol must be in (0, 0.5), got {rtol}")
    max_evals = check_int(max_evals, "max_evals", 3)
    e_max, e_min = check_positive(e_max, "e_max"), check_positive(e_min, "e_min")
    if e_min >= e_max:
        raise ParameterError(f"e_min must be < e_max = {e_max}, got {e_min}")
    if nominal is None:
        nominal = check_fc_error(params, u, T, 0.0, t_after=t_after, t_land=t_land)
    elif nominal.rel_fc != 0.0:
        raise ParameterError(f"nominal must be the check at rel_fc = 0, got rel_fc = {nominal.rel_fc}")
    nominal = replace(nominal, miss_bound=nominal.miss_bound + nominal.miss_rest)     # its own miss is the nominal
    checks = [nominal]
    if nominal.stuck:
        return FcThreshold(0.0, 0.0, tuple(checks), rtol, True)

    def ok(e: float) -> bool:
        c = check_fc_error(params, u, T, e, nominal.miss_rest, t_after, t_land)
        checks.append(c)
        return c.passes

    e = predicted_fc_threshold(params, u, T) if guess is None else check_positive(guess, "guess")
    e = float(min(max(e * (1 - rtol / 2), e_min), e_max))      # a good guess brackets in two simulations
    lo, hi = _bracket(ok, e, e_min, e_max, 1 + rtol, lambda: len(checks) < max_evals)
    while hi is not None and hi - lo > rtol * hi and len(checks) < max_evals:     # bisection
        e = 0.5 * (lo + hi)
        if ok(e):
            lo = e
        else:
            hi = e
    converged = hi is None and lo >= e_max or hi is not None and (hi - lo <= rtol * hi or (lo == 0 and hi <= e_min))
    return FcThreshold(float(lo), None if hi is None else float(hi),
                       tuple(sorted(checks, key=lambda c: c.rel_fc)), rtol, bool(converged))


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
    T : float
        Hold time of each sample (s).
    u : ndarray
        The profile (N m).
    min_omega1_samples : float
        Smallest ``omega1`` of the LP model at samples ``1..N-1`` (rad/s).
    nominal_miss : float
        ``|theta1(t_f) - x_f|`` on the nominal exact plant (rad).
    fc_checks : dict
        Relative fc error -> :class:`FcCheck` (exact plant).
    fc_rest, fc_linear : dict
        Relative fc error -> miss after settling (exact plant) and of the
        linear model (rad, absolute values); the miss at ``t_f`` is in ``fc_checks``.
    k_rest : dict
        Relative k error -> miss after settling (rad).
    threshold : FcThreshold or None
        The contiguous survivable fc error (:func:`survivable_fc_error`), if computed.
    """

    eps: float
    solver: str
    braking: bool
    t_min: float
    N: int
    T: float
    u: np.ndarray
    min_omega1_samples: float
    nominal_miss: float
    fc_checks: dict
    fc_rest: dict
    fc_linear: dict
    k_rest: dict
    threshold: FcThreshold | None = None

    def survives(self, rel_fc: float) -> bool:
        """True if the profile passes ``rel_fc`` (:attr:`FcCheck.passes`: not stuck, miss within the bound).

        Parameters
        ----------
        rel_fc : float
            One of the studied relative errors.

        Returns
        -------
        bool
        """
        return self.fc_checks[rel_fc].passes

    @property
    def survivable(self) -> float:
        """The contiguous survivable relative fc error found by bisection (:attr:`threshold`)."""
        if self.threshold is None:
            raise ParameterError("this MarginRow was made with bisect=False: no survivable threshold")
        return self.threshold.survivable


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
    u = np.asarray(u, dtype=float)
    T, t_after = check_positive(T, "T"), check_positive(t_after, "t_after", allow_zero=True)
    plant = params.plant(fc=params.fc * (1 + rel_fc), k=params.k * (1 + rel_k))
    t_f = len(u) * T
    sim = simulate_stickslip(plant, u, T, t_final=t_f + t_after if t_after > 0 else None)
    return abs(float(sim.x_samples[0, len(u)]) - params.x_f), abs(float(sim.final_state[0]) - params.x_f)


def margin_row(params: TwoMassParameters, eps, solvers=("CLARABEL",), braking: bool = False,
               T: float | None = None, fc_errors=FC_ERRORS, k_errors=K_ERRORS, bisect: bool = True,
               design: str = "nominal") -> MarginRow:
    """Minimum-time design at creep margin ``eps`` and its misses on perturbed exact plants.

    Parameters
    ----------
    params : TwoMassParameters
    eps : float or callable
        Lower bound of ``omega1`` in eq. (7) (rad/s), passed to
        :func:`~workbook.partII.min_time` as ``eps_velocity`` (a callable: a
        per-instant floor, e.g. :func:`per_sample_eps`; ``MarginRow.eps`` is then
        its largest value at the samples).
    solvers : sequence of str
        E.g. ``("CLARABEL",)`` (interior point) or ``("HIGHS",)`` (dual simplex: a vertex).
    braking : bool
    T : float, optional
        Sampling time (s).
    fc_errors, k_errors : sequence of float
        Relative errors to simulate.
    bisect : bool
        Also find the contiguous survivable fc error (:func:`survivable_fc_error`, about 1 s).
    design : {"nominal", "robust"}
        Design model of the LP (``robust``: with the stiffness-sensitivity states).

    Returns
    -------
    MarginRow

    Raises
    ------
    ParameterError
        If ``eps`` is above what the last sample can stop (:func:`eps_cap`): no feasible ``N``.
    """
    r = min_time(params, T=T, eps_velocity=eps, solvers=solvers, braking=braking, time_budget=60.0,
                 design=design)
    nominal = check_fc_error(params, r.u, r.T, 0.0)
    checks = {e: check_fc_error(params, r.u, r.T, e, nominal.miss_rest) for e in fc_errors}
    k_rest = {e: exact_misses(params, r.u, r.T, rel_k=e)[1] for e in k_errors}
    eps_val = float(eps) if not callable(eps) else float(np.max(eps(r.T * np.arange(1, r.N))))
    return MarginRow(eps=eps_val, solver=r.lp.solver, braking=braking, t_min=r.t_min, N=r.N, T=r.T, u=r.u,
                     min_omega1_samples=float(r.x[r.lp.model.i_vel, 1:r.N].min()),
                     nominal_miss=nominal.miss_tf, fc_checks=checks,
                     fc_rest={e: c.miss_rest for e, c in checks.items()},
                     fc_linear={e: c.miss_linear for e, c in checks.items()}, k_rest=k_rest,
                     threshold=survivable_fc_error(params, r.u, r.T, nominal=nominal) if bisect else None)


def miss_box(params: TwoMassParameters, u, T: float, fc_errors, k_errors, t_after: float = 1.0) -> tuple:
    """Exact-plant miss after settling over a grid of relative (fc, k) errors, and its worst point.

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m).
    T : float
        Hold time (s).
    fc_errors, k_errors : sequence of float
        Relative errors of ``fc`` and ``k`` (``fs`` unchanged).
    t_after : float
        Settling time after ``t_f`` (s).

    Returns
    -------
    misses : ndarray, shape (len(fc_errors), len(k_errors))
        ``|theta1 - x_f|`` after settling (rad).
    worst : tuple
        ``(rel_fc, rel_k, miss)`` of the largest miss.
    """
    fc_errors, k_errors = tuple(float(e) for e in fc_errors), tuple(float(e) for e in k_errors)
    if not fc_errors or not k_errors:
        raise ParameterError("fc_errors and k_errors must each hold at least one relative error")
    m = np.array([[exact_misses(params, u, T, rel_fc=a, rel_k=b, t_after=t_after)[1] for b in k_errors]
                  for a in fc_errors])
    i, j = np.unravel_index(int(np.argmax(m)), m.shape)
    return m, (fc_errors[i], k_errors[j], float(m[i, j]))


def margin_sweep(params: TwoMassParameters, eps_values, solvers=("CLARABEL",), braking: bool = False,
                 T: float | None = None, fc_errors=FC_ERRORS, k_errors=K_ERRORS) -> list:
    """:func:`margin_row` for each ``eps`` (one minimum-time search each); ``eps >=`` :func:`eps_cap` left out.

    Parameters
    ----------
    params : TwoMassParameters
    eps_values : sequence of float
        Creep margins (rad/s).
    solvers : sequence of str
    braking : bool
    T : float, optional
    fc_errors, k_errors : sequence of float
        Relative errors simulated for every row (:func:`margin_row`).

    Returns
    -------
    list of MarginRow
    """
    cap = eps_cap(params, T, braking)            # above it no N reaches the target (C2)
    return [margin_row(params, eps, solvers, braking, T, fc_errors=fc_errors, k_errors=k_errors)
            for eps in eps_values if eps < cap]
