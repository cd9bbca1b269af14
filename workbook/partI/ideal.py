"""The ideal impulse law (3), its exact hybrid simulation and the ratios of its stops (Part I, Sec. II)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ParameterError, ParameterTypeError, SimulationError
from ..core.result import TimeResponse
from ..core.validate import check_int, check_positive, check_range
from .plant import DampedMass

__all__ = ["ImpulseLaw", "Impulse", "HybridResult", "TERMINATIONS", "simulate_ideal", "stop_ratios"]

#: Every termination reason of the impulse law's simulations (:func:`simulate_ideal`, the sampled
#: :class:`~workbook.partI.SampledImpulseController`, :func:`workbook.core.sampled.simulate_sampled`),
#: explained in plain words: the one source for what a word shown to a student means.
TERMINATIONS = {
    "t_final": "the simulated time ran out with the law still active: it had not settled, stalled or reached "
               "its impulse limit (the sampled law never stops impulsing early: inside the dead band it only "
               "skips the kick)",
    "settled": "the mass stopped inside the position dead band: the target is reached and the law stops "
               "impulsing",
    "stalled": "the last kick (ii) was too small to lift |ẋ| above the stop threshold, so the stop detector "
               "cannot re-arm and the law stops impulsing: the mass coasts to rest wherever that kick "
               "leaves it, possibly outside the dead band",
    "max_impulses": "the impulse limit (max_impulses) was reached, a guard against endless impulsing: the "
                    "law stops impulsing",
}


#: Below this ``D t`` the closed forms use their undamped limits (a subnormal damping would round them to 0).
_TINY = 1e-200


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
        ``|v|`` falls to it; the detector re-arms once ``|v| > v_stop``.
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
        """Signed velocity change (m/s) of control (i) at a crossing with velocity ``v``.

        Parameters
        ----------
        v : float
            Velocity at the crossing (m/s).

        Returns
        -------
        float
            ``-2 alpha |v| sign(v)`` (m/s).
        """
        return -2.0 * self.alpha * abs(v) * math.copysign(1.0, v)

    # control (ii): lambda_xdot = beta |x(t_xdot0)| (eq. (15)); impulse 2 lambda towards 0 (eq. (13))
    def weight_ii(self, x: float) -> float:
        """Signed velocity change (m/s) of control (ii) at a stop at position ``x``.

        Parameters
        ----------
        x : float
            Position at the stop (m).

        Returns
        -------
        float
            ``-2 beta |x| sign(x)`` (m/s).
        """
        return -2.0 * self.beta * abs(x) * math.copysign(1.0, x)


@dataclass(frozen=True)
class Impulse:
    """One impulse of the law (3).

    Attributes
    ----------
    t : float
        Time (s).
    control : str
        ``"i"`` (position zero crossing) or ``"ii"`` (velocity zero crossing, a stop).
    weight : float
        Signed velocity change (m/s).
    x : float
        Position at the impulse (m).
    v_before, v_after : float
        Velocity just before and just after (m/s).
    """

    t: float
    control: str
    weight: float
    x: float
    v_before: float
    v_after: float

    @property
    def kind(self) -> str:
        """The event kind of the result interface: ``"i"`` or ``"ii"``."""
        return self.control


@dataclass
class HybridResult(TimeResponse):
    """Result of :func:`simulate_ideal`: the exact trajectory of the ideal law.

    Attributes
    ----------
    plant : DampedMass
        The simulated plant.
    law : ImpulseLaw
        The simulated law.
    x0 : ndarray
        Initial state ``[x (m), v (m/s)]``.
    t_final : float
        End time (s).
    seg_t, seg_x, seg_v, seg_D : ndarray
        Start time (s), state (m, m/s) and damping (1/s) of each free-motion
        segment; segment ``i`` runs from ``seg_t[i]`` to ``seg_t[i+1]``
        (the last to ``t_final``).
    events : list of Impulse
        Every impulse, in time order.
    termination : str
        Why impulsing ended: ``"t_final"``, ``"settled"`` (a stop inside the
        position dead band), ``"stalled"`` (a kick too small to re-arm the
        stop detector) or ``"max_impulses"``; explained in :data:`TERMINATIONS`.
    """

    plant: DampedMass
    law: ImpulseLaw
    x0: np.ndarray
    t_final: float
    seg_t: np.ndarray
    seg_x: np.ndarray
    seg_v: np.ndarray
    seg_D: np.ndarray
    events: list = field(default_factory=list)
    termination: str = "t_final"

    @property
    def t(self) -> np.ndarray:
        """Segment start times and the final time (s)."""
        return np.append(self.seg_t, self.t_final)

    @property
    def x(self) -> np.ndarray:
        """States at :attr:`t` (post-jump values at impulse times), shape ``(2, len(t))``."""
        return self.evaluate(self.t)

    def breakpoints(self) -> np.ndarray:
        """Segment start times (s): impulses and damping changes.

        Returns
        -------
        ndarray
            :attr:`seg_t` (s).
        """
        return np.asarray(self.seg_t, dtype=float)

    def evaluate(self, t) -> np.ndarray:
        """Exact states at times ``t`` (s); post-jump values at impulse times.

        Parameters
        ----------
        t : float or array_like
            Times in ``[0, t_final]`` (s).

        Returns
        -------
        ndarray
            Shape ``(2,)`` for a scalar, ``(2, len(t))`` for an array.
        """
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(t > self.t_final + 1e-12):
            raise ParameterError(f"t must lie in [0, t_final] = [0, {self.t_final}] s")
        i = np.clip(np.searchsorted(self.seg_t, t, side="right") - 1, 0, None)
        tau = t - self.seg_t[i]
        D, x0, v0 = self.seg_D[i], self.seg_x[i], self.seg_v[i]
        e = np.exp(-D * tau)
        z = D * tau                    # (1 - e^{-z}) / D is tau where z underflows (a subnormal D)
        g = np.where(z < _TINY, tau, -np.expm1(-z) / D)
        out = np.vstack([x0 + v0 * g, v0 * e])
        return out[:, 0] if scalar else out

    def dense(self, n: int = 2000, t_end: float | None = None):
        """``(t, x)`` on a plotting grid with both sides of every impulse jump.

        Parameters
        ----------
        n : int
            Number of uniform points, >= 2.
        t_end : float, optional
            Last time (s), default :attr:`t_final`.

        Returns
        -------
        t : ndarray
            Times (s); an impulse time appears twice (pre-jump, then post-jump).
        x : ndarray
            States, shape ``(2, len(t))``.
        """
        t, x = super().dense(n, t_end)
        pre = [(p.t, p.x, p.v_before) for p in self.events if p.t <= t[-1]]
        if pre:
            a = np.array(pre).T
            order = np.argsort(np.concatenate([t, a[0]]), kind="stable")
            t = np.concatenate([t, a[0]])[order]
            x = np.concatenate([x, a[1:]], axis=1)[:, order]
        return t, x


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
    if -r < _TINY:        # r underflowed (a subnormal D): the undamped limit, exact to the ratio r
        return -x / v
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
        Weight factors, stop threshold, dead bands and impulse limit.
    x0 : array_like, shape (2,)
        Initial ``[x (m), v (m/s)]``.
    t_final : float
        End time (s), > 0.

    Returns
    -------
    HybridResult
    """
    if not isinstance(plant, DampedMass):
        raise ParameterTypeError(f"plant must be a DampedMass, got {type(plant).__name__}")
    if not plant.is_piecewise_constant:
        raise ParameterError("simulate_ideal needs constant or PiecewiseConstantDamping damping; "
                         "use the sampled simulator for a general D(t)")
    if not isinstance(law, ImpulseLaw):
        raise ParameterTypeError(f"law must be an ImpulseLaw, got {type(law).__name__}")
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
        g = tau if D * tau < _TINY else -math.expm1(-D * tau) / D
        x, v = x + v * g, v * math.exp(-D * tau)
        t = t + tau
        if tau == tau_c:
            x = 0.0  # exactly on the v-axis
            if abs(v) > law.v_deadband:
                w = law.weight_i(v)  # control (i), eqs. (6), (12)
                res.events.append(Impulse(t, "i", w, x, v, v + w))
                v += w
            else:
                # too slow to reverse: pass through x = 0 (nudged so the
                # crossing is not found again at tau = 0)
                x = math.copysign(1e-300, v)
        elif tau == tau_s:
            if abs(x) <= law.x_deadband:
                active = False
                res.termination = "settled"
            else:
                w = law.weight_ii(x)  # control (ii), eqs. (13), (15)
                res.events.append(Impulse(t, "ii", w, x, v, v + w))
                v += w
                armed = abs(v) > law.v_stop
                if not armed:
                    active = False
                    res.termination = "stalled"
        if active and res.n_events >= law.max_impulses:
            active = False
            res.termination = "max_impulses"
        if not (math.isfinite(x) and math.isfinite(v)):
            raise SimulationError(f"the state became non-finite at t = {t:.6g} s (x = {x}, v = {v}): "
                                  f"beta = {law.beta:g} 1/s, alpha = {law.alpha:g} and x0 = {state.tolist()} are "
                                  "outside the range where the impulses are representable")
        if t >= t_final:
            break
        seg.append((t, x, v, float(plant.damping(t))))
    arr = np.array(seg)
    res.seg_t, res.seg_x, res.seg_v, res.seg_D = arr.T.copy()
    return res


def stop_ratios(result) -> list[float]:
    """Ratios ``|x*_{k+1}| / |x*_k|`` of successive control-(ii) kicks (stops) of a simulation.

    The measured counterpart of the cycle ratio of :func:`~workbook.partI.cycle_ratio`.

    Parameters
    ----------
    result : HybridResult or SampledResult
        A run of the impulse law.

    Returns
    -------
    list of float
        One ratio per pair of successive kicks (empty with fewer than two kicks).
    """
    stops = [abs(e.x) for e in result.events if e.kind == "ii"]
    return [b / a for a, b in zip(stops, stops[1:])]
