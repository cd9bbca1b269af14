"""Impulse-based discrete feedback control (Part I: Ruderman & Iwasaki 2014).

Everything of Section II of the paper lives here:

* the control law (3) split into control (i), the position zero crossing with
  the alpha rule (6) and jump map (12), and control (ii), the velocity zero
  crossing with the beta rule (15)/(17);
* the design rules and our addition, the cycle map ``rho`` and the admissible
  alpha-beta region (derived in notebook 03, not in the paper);
* :func:`simulate_ideal`: exact hybrid simulation of the ideal law, free
  motion solved analytically between events located to machine precision;
* :class:`SampledImpulseController`: the law as a sampled controller (zero
  crossings detected on sampled signals, impulses applied as one-sample pulses
  of equal area), run by :func:`workbook.simulate.simulate_sampled`.

Stop detection. With viscous damping the velocity after a reversal decays as
``exp(-D t)`` and never reaches zero, so control (ii) needs a detector: it
fires when ``|v|`` falls to the threshold ``v_stop`` (or, sampled, when the
velocity changes sign). The detector is re-armed only when ``|v|`` exceeds
``v_stop`` again. Dead bands ``x_deadband`` (no kick (ii) when ``|x|`` is
inside) and ``v_deadband`` (no impulse (i) when ``|v|`` is inside) end the
Zeno-like sequence of ever smaller impulses; ``max_impulses`` is a last
guard. The result always says why a simulation stopped impulsing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._checks import check_int, check_positive, check_range
from .plants import DampedMass

__all__ = [
    "ImpulseLaw", "Impulse", "HybridResult",
    "velocity_ratio", "jump_control_i", "reach_ratio", "beta_min", "cycle_ratio",
    "beta_for_cycle_ratio", "beta_interval", "cycle_map_with_threshold",
    "simulate_ideal", "SampledImpulseController",
]


# --------------------------------------------------------------------------
# Design rules
# --------------------------------------------------------------------------

def velocity_ratio(alpha: float) -> float:
    """Velocity jump ratio of control (i): ``v+ / v- = 1 - 2 alpha`` (eq. (12)).

    Independent of the damping ``D``. With ``0.5 < alpha < 1`` (eq. (6)) the
    velocity reverses and shrinks by ``2 alpha - 1``.
    """
    alpha = check_range(alpha, "alpha", 0.5, 1.0)
    return 1.0 - 2.0 * alpha


def jump_control_i(v_minus: float, alpha: float) -> float:
    """Velocity (m/s) right after the impulse of control (i) (eq. (12)).

    ``v+ = v- - 2 lambda_x sign(v-)`` with ``lambda_x = alpha |v-|`` (eq. (6)).
    """
    alpha = check_range(alpha, "alpha", 0.5, 1.0)
    return v_minus - 2.0 * alpha * abs(v_minus) * math.copysign(1.0, v_minus)


def reach_ratio(beta: float, D: float) -> float:
    """Distance covered by one kick of control (ii), relative to ``|x*|``.

    A kick ``2 beta |x*|`` from rest travels ``2 beta |x*| / D`` (Prop. 3),
    so it reaches ``x = 0`` iff ``2 beta / D >= 1`` (eq. (17)).
    """
    return 2.0 * check_positive(beta, "beta") / check_positive(D, "D")


def beta_min(D_max: float) -> float:
    """Lower bound of the beta rule, ``beta > D_max / 2`` (eq. (15))."""
    return check_positive(D_max, "D_max") / 2.0


def cycle_ratio(alpha, beta, D):
    """Cycle map of the combined law (our addition, see notebook 03).

    One cycle, stop at ``x*`` -> kick (ii) -> crossing -> reversal (i) ->
    next stop, maps ``|x*|`` to ``rho |x*|`` with
    ``rho = (2 alpha - 1) (2 beta / D - 1)``. Arguments broadcast as arrays.
    """
    a, b, d = (np.asarray(v, dtype=float) for v in (alpha, beta, D))
    if np.any(~(a > 0.5) | ~(a < 1.0)):
        raise ValueError("alpha must lie in (0.5, 1.0) (eq. (6))")
    if np.any(~(b > 0)):
        raise ValueError("beta must be > 0")
    if np.any(~(d > 0)):
        raise ValueError("D must be > 0")
    r = (2 * a - 1) * (2 * b / d - 1)
    return float(r) if r.ndim == 0 else r


def beta_for_cycle_ratio(rho, alpha, D):
    """The ``beta`` (1/s) at which the cycle ratio equals ``rho`` (inverse of :func:`cycle_ratio`).

    ``beta = D/2 (rho / (2 alpha - 1) + 1)``; ``rho >= 0``, arrays broadcast.
    """
    r, a, d = (np.asarray(v, dtype=float) for v in (rho, alpha, D))
    if np.any(~(r >= 0)):
        raise ValueError("rho must be >= 0")
    if np.any(~(a > 0.5) | ~(a < 1.0)):
        raise ValueError("alpha must lie in (0.5, 1.0) (eq. (6))")
    if np.any(~(d > 0)):
        raise ValueError("D must be > 0")
    b = d / 2 * (r / (2 * a - 1) + 1)
    return float(b) if b.ndim == 0 else b


def beta_interval(alpha: float, D_min: float, D_max: float) -> tuple[float, float]:
    """Admissible beta for given alpha and damping range (our addition).

    The kick must reach ``x = 0`` for every ``D`` (eq. (15)): ``beta > D_max/2``;
    the cycle must contract for every ``D``: ``rho(D_min) < 1``, i.e.
    ``beta < D_min alpha / (2 alpha - 1)``. Returns ``(low, high)``; the
    interval is empty when ``low >= high``.
    """
    alpha = check_range(alpha, "alpha", 0.5, 1.0)
    D_min = check_positive(D_min, "D_min")
    D_max = check_positive(D_max, "D_max")
    if D_min > D_max:
        raise ValueError(f"D_min must be <= D_max (got {D_min} > {D_max})")
    return D_max / 2.0, D_min * alpha / (2 * alpha - 1)


def cycle_map_with_threshold(x_det: float, alpha: float, beta: float, D: float,
                             v_stop: float) -> float:
    """Exact cycle map of the ideal law with a stop detector (constant ``D``).

    ``x_det`` is the distance ``|x|`` (m) from the origin at which the stop
    detector fires (``|v| = v_stop``, still moving away from the origin).
    Kick: ``v = 2 beta x_det - v_stop`` towards the origin; arrival at
    ``x = 0`` with ``v_c = v - D x_det``; reversal ``(2 alpha - 1) v_c``; the
    next detection is at ``((2 alpha - 1) v_c - v_stop) / D``. Returns that
    distance (m). For ``v_stop -> 0`` it is ``cycle_ratio * x_det``.
    """
    v_c = (2 * beta - D) * x_det - v_stop
    if v_c <= 0:
        raise ValueError("the kick does not reach x = 0 (2 beta x_det - v_stop <= D x_det)")
    return ((2 * alpha - 1) * v_c - v_stop) / D


# --------------------------------------------------------------------------
# The law and its events
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class ImpulseLaw:
    """Parameters of the impulse-based law (3) with rules (6) and (15).

    Parameters
    ----------
    alpha : float
        Weight factor of control (i), ``0.5 < alpha < 1`` (eq. (6)).
    beta : float
        Weight factor of control (ii) in 1/s, ``> 0``; the rule (15) asks for
        ``beta > D_max / 2`` but smaller values are allowed so that the
        boundary can be shown.
    v_stop : float
        Stop-detector threshold (m/s), ``> 0``: control (ii) fires when
        ``|v|`` falls to it (see module docstring).
    x_deadband : float
        No kick (ii) while ``|x| <= x_deadband`` (m), ``>= 0``.
    v_deadband : float
        No impulse (i) while ``|v| <= v_deadband`` (m/s), ``>= 0``.
    max_impulses : int
        Stop impulsing after this many impulses (guard against Zeno
        behaviour), ``>= 1``. Reaching it is reported.
    """

    alpha: float
    beta: float
    v_stop: float = 1e-3
    x_deadband: float = 0.0
    v_deadband: float = 0.0
    max_impulses: int = 10_000

    def __post_init__(self):
        object.__setattr__(self, "alpha", check_range(self.alpha, "alpha", 0.5, 1.0))
        object.__setattr__(self, "beta", check_positive(self.beta, "beta"))
        object.__setattr__(self, "v_stop", check_positive(self.v_stop, "v_stop"))
        object.__setattr__(self, "x_deadband",
                           check_positive(self.x_deadband, "x_deadband", allow_zero=True))
        object.__setattr__(self, "v_deadband",
                           check_positive(self.v_deadband, "v_deadband", allow_zero=True))
        object.__setattr__(self, "max_impulses", check_int(self.max_impulses, "max_impulses"))

    # control (i): lambda_x = alpha |v(t_x0)| (eq. (6)); impulse 2 lambda_x against v (eq. (7))
    def weight_i(self, v: float) -> float:
        """Signed velocity change (m/s) of control (i) at a crossing with velocity ``v``."""
        return -2.0 * self.alpha * abs(v) * math.copysign(1.0, v)

    # control (ii): lambda_xdot = beta |x(t_xdot0)| (eq. (15)); impulse 2 lambda towards 0 (eq. (13))
    def weight_ii(self, x: float) -> float:
        """Signed velocity change (m/s) of control (ii) at a stop at position ``x``."""
        return -2.0 * self.beta * abs(x) * math.copysign(1.0, x)


@dataclass(frozen=True)
class Impulse:
    """One impulse: time (s), which control, signed weight (m/s), state around it."""

    t: float
    control: str  # "i" (position zero crossing) or "ii" (velocity zero crossing / stop)
    weight: float
    x: float
    v_before: float
    v_after: float


@dataclass
class HybridResult:
    """Result of :func:`simulate_ideal`.

    Attributes
    ----------
    seg_t, seg_x, seg_v, seg_D : ndarray
        Start time (s), state (m, m/s) and damping (1/s) of each free-motion
        segment; segment ``i`` runs from ``seg_t[i]`` to ``seg_t[i+1]``
        (the last to ``t_final``).
    impulses : list of Impulse
    termination : str
        Why impulsing ended: ``"t_final"``, ``"settled"`` (a stop inside the
        position dead band), ``"stalled"`` (a kick too small to re-arm the
        stop detector) or ``"max_impulses"``.
    """

    plant: DampedMass
    law: ImpulseLaw
    x0: np.ndarray
    t_final: float
    seg_t: np.ndarray
    seg_x: np.ndarray
    seg_v: np.ndarray
    seg_D: np.ndarray
    impulses: list = field(default_factory=list)
    termination: str = "t_final"
    termination_time: float = math.nan

    @property
    def n_impulses(self) -> int:
        """Total number of impulses."""
        return len(self.impulses)

    def count(self, control: str) -> int:
        """Number of impulses of control ``"i"`` or ``"ii"``."""
        return sum(1 for p in self.impulses if p.control == control)

    def evaluate(self, t) -> np.ndarray:
        """States at times ``t`` (s), shape ``(2, len(t))``; post-jump values at impulse times."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if np.any(t < 0) or np.any(t > self.t_final + 1e-12):
            raise ValueError(f"t must lie in [0, t_final] = [0, {self.t_final}]")
        i = np.clip(np.searchsorted(self.seg_t, t, side="right") - 1, 0, None)
        tau = t - self.seg_t[i]
        D, x0, v0 = self.seg_D[i], self.seg_x[i], self.seg_v[i]
        e = np.exp(-D * tau)
        return np.vstack([x0 + v0 * (-np.expm1(-D * tau)) / D, v0 * e])

    @property
    def final_state(self) -> np.ndarray:
        """State at ``t_final``."""
        return self.evaluate([self.t_final])[:, 0]

    def settling_time(self, band: float, n: int = 20001) -> float:
        """Last time (s) at which ``|x|`` exceeds ``band`` (m), on a dense grid
        plus the segment ends; 0 if never, ``nan`` if still outside at ``t_final``."""
        t = np.union1d(np.linspace(0, self.t_final, n), self.seg_t)
        x = self.evaluate(t)[0]
        out = np.abs(x) > band
        if out[-1]:
            return math.nan
        return float(t[np.nonzero(out)[0][-1] + 1]) if out.any() else 0.0


# --------------------------------------------------------------------------
# Exact hybrid simulation of the ideal law
# --------------------------------------------------------------------------

def _time_to_crossing(x: float, v: float, D: float) -> float:
    """Time until free motion from (x, v) reaches x = 0, or inf.

    From eq. (14) case (c): x(t) = x + v (1 - e^{-Dt}) / D; zero when
    e^{-Dt} = 1 + x D / v, possible iff v points to 0 and |x| D < |v|.
    """
    if x == 0.0 or v == 0.0 or (x > 0) == (v > 0):
        return math.inf
    r = x * D / v  # in (-1, 0) when reachable
    if r <= -1.0:
        return math.inf
    return -math.log1p(r) / D


def simulate_ideal(plant: DampedMass, law: ImpulseLaw, x0, t_final: float) -> HybridResult:
    """Exact hybrid simulation of law (3) on the plant (1) (ideal impulses).

    Between events the free motion is solved analytically (constant ``D`` per
    segment); crossing and stop times are computed in closed form. At
    ``x = 0`` control (i) applies the jump (12); the trajectory then leaves
    ``x = 0`` back into the half-plane it came from. At a detected stop
    control (ii) applies the kick (13) with the weight (15).

    Parameters
    ----------
    plant : DampedMass
        With constant or piecewise-constant damping.
    law : ImpulseLaw
    x0 : array_like, shape (2,)
        Initial ``[x (m), v (m/s)]``.
    t_final : float
        End time (s), > 0.

    Returns
    -------
    HybridResult
    """
    if not isinstance(plant, DampedMass):
        raise ValueError("plant must be a DampedMass")
    if not plant.is_piecewise_constant:
        raise ValueError("simulate_ideal needs constant or PiecewiseConstantDamping damping; "
                         "use the sampled simulator for a general D(t)")
    if not isinstance(law, ImpulseLaw):
        raise ValueError("law must be an ImpulseLaw")
    state = plant.check_state(x0)
    t_final = check_positive(t_final, "t_final")
    t, x, v = 0.0, float(state[0]), float(state[1])
    armed = True  # a system found at rest away from 0 at t = 0 is kicked at once
    active = True  # False once impulsing has ended (settled / stalled / max)
    seg = [(t, x, v, float(plant.damping(t)))]
    res = HybridResult(plant, law, state, t_final, *(np.empty(0),) * 4)
    while True:
        D = float(plant.damping(t))
        t_end = min(plant.next_damping_change(t), t_final)
        tau_c = _time_to_crossing(x, v, D) if active else math.inf
        if active and armed:
            tau_s = 0.0 if abs(v) <= law.v_stop else math.log(abs(v) / law.v_stop) / D
        else:
            tau_s = math.inf
        tau = min(tau_c, tau_s, t_end - t)
        # free motion over tau (eq. (14), case (c))
        g = -math.expm1(-D * tau) / D
        x, v = x + v * g, v * math.exp(-D * tau)
        t = t + tau
        if tau == tau_c:
            x = 0.0  # exactly on the v-axis
            if abs(v) > law.v_deadband:
                w = law.weight_i(v)  # control (i), eqs. (6), (12)
                res.impulses.append(Impulse(t, "i", w, x, v, v + w))
                v += w
            else:
                # too slow to reverse: pass through x = 0 (nudged so the
                # crossing is not found again at tau = 0)
                x = math.copysign(1e-300, v)
        elif tau == tau_s:
            if abs(x) <= law.x_deadband:
                active = False
                res.termination, res.termination_time = "settled", t
            else:
                w = law.weight_ii(x)  # control (ii), eqs. (13), (15)
                res.impulses.append(Impulse(t, "ii", w, x, v, v + w))
                v += w
                armed = abs(v) > law.v_stop
                if not armed:
                    active = False
                    res.termination, res.termination_time = "stalled", t
        if active and res.n_impulses >= law.max_impulses:
            active = False
            res.termination, res.termination_time = "max_impulses", t
        if t >= t_final:
            break
        seg.append((t, x, v, float(plant.damping(t))))
    arr = np.array(seg)
    res.seg_t, res.seg_x, res.seg_v, res.seg_D = arr.T.copy()
    return res


# --------------------------------------------------------------------------
# Sampled implementation
# --------------------------------------------------------------------------

class SampledImpulseController:
    """Law (3) as a sampled controller: one call per sample.

    At sample ``k`` it sees ``(x_k, v_k)`` and the previous sample:

    * control (i) fires when ``sign(x)`` changed between the samples and
      ``|v_k| > v_deadband``: weight ``-2 alpha |v_k| sign(v_k)`` (eq. (6));
    * control (ii) fires when the stop detector is armed and either
      ``|v_k| <= v_stop`` or ``sign(v)`` changed, and ``|x_k| > x_deadband``:
      weight ``-2 beta |x_k| sign(x_k)`` (eq. (15)). Both may fire in the same
      sample (their sum is eq. (18), corrected: ``2 beta |x|``).

    The sum of the weights (m/s) is returned as a one-sample pulse of equal
    area, ``u = weight / dt`` (m/s^2), held over the next sample.

    Parameters
    ----------
    law : ImpulseLaw
    dt : float
        Sample time (s), > 0.
    """

    def __init__(self, law: ImpulseLaw, dt: float):
        if not isinstance(law, ImpulseLaw):
            raise ValueError("law must be an ImpulseLaw")
        self.law = law
        self.dt = check_positive(dt, "dt")
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample and all recorded impulses."""
        self._prev = None
        self._sign_x = 0          # sign of the last non-zero position sample
        self._armed = True
        self.events: list[Impulse] = []
        self.termination = "t_final"

    def observe(self, state) -> None:
        """Take ``[x, v]`` as the previous sample without deciding (a detector hold-off)."""
        self._prev = (float(state[0]), float(state[1]))
        self._sign_x = self._sign_x if state[0] == 0 else (1 if state[0] > 0 else -1)

    def __call__(self, t: float, state) -> float:
        """Pulse height (m/s^2) for the sample starting at ``t`` (s) in state ``[x, v]``."""
        law = self.law
        x, v = float(state[0]), float(state[1])
        prev, self._prev = self._prev, (x, v)
        last = self._sign_x
        sign_x = 1 if x > 0 else -1 if x < 0 else 0
        if sign_x:
            self._sign_x = sign_x
        if self.termination == "max_impulses":
            return 0.0
        # a crossing is a change of the sign of x; a sample exactly at 0 (e.g. a
        # quantised encoder) does not hide it: compare with the last non-zero sign
        fire_i = sign_x * last < 0 and abs(v) > law.v_deadband
        stopped = self._armed and (abs(v) <= law.v_stop or (
            prev is not None and prev[1] != 0.0 and (v > 0) != (prev[1] > 0)))
        weight = 0.0
        if fire_i:
            w = law.weight_i(v)
            self.events.append(Impulse(t, "i", w, x, v, v + w))
            weight += w
        if stopped:
            self._armed = False
            if abs(x) > law.x_deadband:
                w = law.weight_ii(x)
                self.events.append(Impulse(t, "ii", w, x, v, v + weight + w))
                weight += w
        else:
            self._armed = self._armed or abs(v) > law.v_stop
        if len(self.events) >= law.max_impulses:
            self.termination = "max_impulses"
        return weight / self.dt
