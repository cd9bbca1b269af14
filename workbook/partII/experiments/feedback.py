"""Feedback for what open loop cannot fix: equal-area pulses at measured stops of mass 1.

Part II's LP profile cannot be desensitised to the friction level (the
miss depends on ``fc`` whatever ``u`` is), so the virtual testbed ends
scattered around the target. Part I's idea closes the gap: at a measured
velocity zero crossing (a *stop* of mass 1, control (ii) of Part I) kick
towards the target with a weight sized from the measured error; under the
actuator limit the impulse becomes a pulse of equal effect (Part I's
"modulated pulses", Part II's PWC/PAPWC), sized by
:func:`~workbook.partII.experiments.pulse_sizing.plan_pulse` (eqs. (F1)-(F2)).

The flexible mode needs two more rules (:class:`PulseLoop`):

* **settle**: mass 2 oscillates about the stuck mass 1 with amplitude
  ``A``; while ``k A`` can exceed ``fs`` the spring may drag mass 1 again,
  so the loop waits (``k A <= fs / settle``, or no motion for a period);
* **two-pulse rule**: pulses fire at turning points of mass 2 (at rest at
  ``theta2``), moving mass 1 to the midpoint of ``theta2`` and the target;
  half a period later mass 2 turns at the target, and the next pulse moves
  mass 1 there: both at rest, no vibration (:meth:`PulseLoop.goal`).

The loop sees quantised encoder positions only, and adapts: a pulse that
did not move mass 1 raises the breakaway amplitude (the run's friction is
unknown); measured over predicted displacement scales the next pulse
(adaptive PWC in the spirit of Yang & Tomizuka).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_choice, check_int, check_positive
from ..params import TwoMassParameters
from .pulse_sizing import plan_pulse, resolution
from .testbed import ENCODER_RESOLUTION

__all__ = ["PulseFeedback", "PulseLoop"]


@dataclass(frozen=True)
class PulseFeedback:
    """Design of the correction.

    Parameters
    ----------
    band : float
        Stop correcting when the measured error is within ``band`` (rad).
    max_pulses : int
        Pulse budget per run.
    n_still : int
        Loop samples without an encoder change that count as a stop of mass 1.
    gain : float
        Fraction of the measured error each pulse aims at, in ``(0, 1.5]``.
    margin : float
        Breakaway margin: the pulse gives ``U + tau >= margin fs`` (nominal ``fs``), ``>= 1``.
    settle : float
        Mass 1 counts as settled when the spring torque amplitude of the
        stuck oscillation of mass 2 is below ``fs / settle`` (or mass 1 has
        not moved for a whole period of mass 2); pulses wait for it and for
        mass 2 near a turning point (its momentum would drag mass 1 along).
    t_max : float
        Time allowed for the correction after the profile (s).
    sizing : {"spring", "rigid"}
        Pulse sizing (F2) with the measured spring torque, or (F1) rigid PWC on mass 1.
    shaped : bool
        Move mass 1 to the midpoint of mass 2 and the target at turning
        points of mass 2 (:meth:`PulseLoop.goal`), else straight to the target.
    adapt : bool
        Adapt breakaway amplitude and displacement ratio from the measured response.
    """

    band: float = 5e-3
    max_pulses: int = 8
    n_still: int = 3
    gain: float = 1.0
    margin: float = 1.1
    settle: float = 1.5
    t_max: float = 1.5
    sizing: str = "spring"
    shaped: bool = True
    adapt: bool = True

    def __post_init__(self):
        check_positive(self.band, "band")
        check_int(self.max_pulses, "max_pulses", 0)
        check_int(self.n_still, "n_still", 1)
        if not 0 < check_positive(self.gain, "gain") <= 1.5:
            raise ParameterError(f"gain must be in (0, 1.5], got {self.gain}")
        if check_positive(self.margin, "margin") < 1:
            raise ParameterError(f"margin must be >= 1 (break away above fs), got {self.margin}")
        check_positive(self.t_max, "t_max")
        if check_positive(self.settle, "settle") < 1:
            raise ParameterError(f"settle must be >= 1, got {self.settle}")
        check_choice(self.sizing, ("spring", "rigid"), "sizing")


class PulseLoop:
    """The correction loop: from encoder readings to the next input sample (:meth:`update`).

    Parameters
    ----------
    fb : PulseFeedback
        The design.
    params : TwoMassParameters
        Nominal parameters (the loop does not know the run's plant).
    T : float
        Loop sampling time (s).
    x_f : float
        Target of mass 1 (rad).

    Attributes
    ----------
    pulses : list of (t_s, n_samples, amplitude_Nm, measured_error_rad)
        Pulses fired so far.
    status : str
        ``"waiting"``, ``"correcting"``, ``"in band"``, ``"budget used"``
        or ``"below resolution"``.
    reason : str
        Why the last decision waited.
    """

    def __init__(self, fb: PulseFeedback, params: TwoMassParameters, T: float, x_f: float):
        self.fb, self.params, self.T, self.x_f = fb, params, check_positive(T, "T"), float(x_f)
        self.pulses: list = []
        self.status, self.reason = "waiting", ""
        self._last = self._last2 = math.nan          # last encoder readings of mass 1 and 2
        self._still = self._still2 = self._dir2 = 0  # samples without change; direction of mass 2
        self._queue, self._pending = [], None
        self._kappa, self._boost = 1.0, 1.0          # adapted displacement ratio and breakaway factor

    @property
    def period(self) -> int:
        """Loop samples in one period of mass 2 while mass 1 is stuck, ``2 pi sqrt(J2/k)``."""
        return int(2 * math.pi * math.sqrt(self.params.J2 / self.params.k) / self.T)

    def idle(self, x_prev, x_last, m: int) -> None:
        """Account for ``m`` samples of zero input simulated in one piece (mass 1 stuck, loop idle).

        Parameters
        ----------
        x_prev, x_last : array_like
            States at the end of the last two of those samples.
        m : int
            Number of samples.
        """
        self._last, self._still = self.measure(x_last)[0], self._still + m
        self._last2 = self.measure(x_prev)[1]
        self._dir2, self._still2 = 0, 0

    def measure(self, x) -> tuple[float, float]:
        """Encoder readings of both masses: positions floored to the resolution.

        Parameters
        ----------
        x : array_like
            State ``(theta1, theta2, omega1, omega2)``.

        Returns
        -------
        (float, float)
            Readings of ``theta1`` and ``theta2`` (rad).
        """
        q = ENCODER_RESOLUTION
        return q * math.floor(x[0] / q), q * math.floor(x[1] / q)

    def _learn(self, th1: float) -> None:
        """After a pulse: compare the measured displacement with the prediction."""
        start, d_pred = self._pending
        self._pending = None
        moved = abs(th1 - start)
        if not self.fb.adapt:
            return
        if moved < ENCODER_RESOLUTION:
            self._boost = min(self._boost * 1.15, self.params.Umax / self.params.fs)
        elif moved > 3 * ENCODER_RESOLUTION:
            self._kappa = float(np.clip(moved / d_pred, 0.5, 2.0))

    def _fire(self, s, n, U, d, e, th1, t):
        self.status = "correcting"
        self._queue = [s * U] * n
        self.pulses.append((t, n, s * U, e))
        self._pending = (th1, d)

    def goal(self, th1: float, th2: float, limit: float) -> float:
        """Where mass 1 goes next (rad): the target, or (``shaped``) the midpoint of mass 2 and the target.

        Moved at a turning point of mass 2 (at rest at ``th2``), mass 1 at the
        midpoint ``m`` makes mass 2 swing about ``m`` to the target, where it
        turns at rest half a period later; a second move to the target then
        leaves both at rest there (a two-pulse, zero-vibration correction;
        landing off ``m`` by ``delta`` leaves ``2 delta`` of vibration).
        ``m`` is kept within ``0.8 limit`` of mass 2 so that mass 1 stays
        stuck. A pulse is fired only if its predicted landing (F2) is nearer
        to the goal than staying put, and keeps mass 1 stuck afterwards.

        Parameters
        ----------
        th1, th2 : float
            Readings of mass 1 and of mass 2 at its turning point (rad).
        limit : float
            Largest stuck-oscillation amplitude that keeps mass 1 stuck (rad).

        Returns
        -------
        float
            Goal of mass 1 (rad).
        """
        if not self.fb.shaped:
            return self.x_f
        return min(max(0.5 * (th2 + self.x_f), th2 - 0.8 * limit), th2 + 0.8 * limit)

    def _decide(self, th1: float, th2: float, v2: float, turning: bool, t: float) -> None:
        """At a stop of mass 1: done, wait (not settled, or not a turning point of mass 2), or pulse."""
        e, p, fb = self.x_f - th1, self.params, self.fb
        limit = p.fs / fb.settle / p.k             # stuck-oscillation amplitude that cannot drag mass 1
        a, b = th2 - th1, v2 * math.sqrt(p.J2 / p.k)  # stuck oscillation of mass 2: offset, velocity / w2
        settled = (math.sqrt(a * a + b * b) <= limit
                   or self._still > self.period)     # predicted, or seen over a whole period
        if abs(e) <= fb.band and settled:
            self.status = "in band"
            return
        if len(self.pulses) >= fb.max_pulses:
            self.status = "budget used"
            return
        if not settled:
            self.reason = "not settled"            # the spring may still drag mass 1: watch
            return
        if not turning:
            self.reason = "mass 2 moving"          # its momentum would drag mass 1 along
            return
        goal = self.goal(th1, th2, limit)
        sgn, res = (1.0 if goal > th1 else -1.0), resolution(p, self.T, fb.margin * self._boost) * self._kappa
        if res > abs(e) + fb.band:
            self.status = "below resolution"       # even without spring torque one sample overshoots
            return
        tau = sgn * p.k * (th2 - th1)
        n, U, d = plan_pulse(max(fb.gain * abs(goal - th1) / self._kappa, 1e-9), tau, p, self.T,
                             fb.margin * self._boost * p.fs - tau, fb.sizing)
        land = th1 + sgn * d * self._kappa
        if abs(land - goal) > abs(th1 - goal) - 0.5 * res or (fb.shaped and abs(th2 - land) > limit):
            self.reason = "no move helps now"      # too small, or the spring would throw mass 1 too far
            return
        self._fire(sgn, n, U, d, e, th1, t)

    def _track2(self, th2: float) -> bool:
        """Follow mass 2's reading; True at a turning point (reversal, or no change for 2 samples)."""
        inc = 0.0 if math.isnan(self._last2) else th2 - self._last2
        self._last2 = th2
        if inc == 0.0:
            self._still2 += 1
            return self._still2 >= 2
        sgn, self._still2 = (1 if inc > 0 else -1), 0
        turned, self._dir2 = self._dir2 != 0 and sgn != self._dir2, sgn
        return turned

    def update(self, x, t: float) -> float:
        """Input of the next loop sample.

        Parameters
        ----------
        x : array_like
            State at the sample (only its encoder readings are used).
        t : float
            Time (s), for the record of pulses.

        Returns
        -------
        float
            Input (N m), ``|u| <= Umax``.
        """
        th1, th2 = self.measure(x)
        prev2 = self._last2
        turning = self._track2(th2)
        if self._queue:
            return self._queue.pop(0)
        self._still = self._still + 1 if th1 == self._last else 0
        self._last = th1
        if self._still < self.fb.n_still:
            if self.status in ("in band", "below resolution", "budget used"):
                self.status = "waiting"            # moving again: watch
            return 0.0
        if self._pending is not None:
            self._learn(th1)
        if self.status in ("waiting", "correcting"):
            v2 = 0.0 if math.isnan(prev2) else (th2 - prev2) / self.T
            self._decide(th1, th2, v2, turning, t)
            if self._queue:
                self._still = 0
                return self._queue.pop(0)
        return 0.0
