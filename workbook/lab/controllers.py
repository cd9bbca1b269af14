"""The loop's controllers: what :func:`workbook.lab.runner.run` calls once per sample.

A lab controller is a callable ``controller(t, y) -> u``: ``t`` the sample's
device time (s), ``y`` the measured positions (the device's channels, in their
units: encoder counts times resolution), ``u`` the output (N m). It may have
``reset()`` (called before a run), ``dt`` (the sample time it was designed
for; the runner refuses another) and ``done`` (True when it has nothing left to
do, which ends the run early). The controllers of the papers are used as they
are, with only their measurement adapted:

* :class:`ProfilePlayback`: the LP profile of Part II, open loop, from an array
  or from the CSV with its sidecar (``python -m workbook lp``);
* :class:`ImpulseLaw`: Part I's sampled impulse law (i)/(ii) with its pulses on
  the motor encoder (:class:`workbook.partI.PulseModulatedController`);
* :class:`PulseCorrection`: the equal-area pulse feedback at measured stops
  (:class:`workbook.partII.experiments.feedback.PulseLoop`), after a profile
  with :class:`Sequence`;
* :class:`PDPosition`: a saturated PD on one channel, for comparison.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import ParameterError, ParameterTypeError
from ..core.validate import check_finite_array, check_int, check_positive

__all__ = ["ProfilePlayback", "ImpulseLaw", "PulseCorrection", "PDPosition", "Sequence"]


class ProfilePlayback:
    """Open-loop playback of a sampled profile: ``u[k]`` over sample ``k = round(t / T)``, then zero.

    Parameters
    ----------
    u : array_like
        Samples (N m), one per loop sample.
    T : float
        Their hold time (s): the loop must run at ``dt = T``.
    tail : float
        Time after the profile (s) before :attr:`done` (the plant settles; 0: done at the end).
    """

    def __init__(self, u, T: float, tail: float = 0.0):
        self.u = check_finite_array(u, "u")
        if self.u.ndim != 1 or len(self.u) == 0:
            raise ParameterError("u must be a non-empty 1-D sequence of samples (N m)")
        self.dt = check_positive(T, "T")
        self.n_tail = int(round(check_positive(tail, "tail", allow_zero=True) / self.dt))
        self.reset()

    @classmethod
    def from_csv(cls, path, design: str | None = None, tail: float = 0.0) -> "ProfilePlayback":
        """The profile of a CSV written by ``python -m workbook lp``, checked against its sidecar.

        Parameters
        ----------
        path : str or Path
            The profile's CSV file (header ``t_s,u_Nm``), with its sidecar.
        design : str, optional
            Require this design (as recorded in the sidecar); None: any.
        tail : float
            Time after the profile (s) before :attr:`done` (0: done at the end).

        Returns
        -------
        ProfilePlayback
            The profile's samples (N m) at its hold time ``T`` (s).

        Raises
        ------
        ParameterError
            If the file is missing, changed or truncated (see :func:`workbook.partII.read_profile_csv`).
        """
        from ..partII.lp.profile_csv import read_profile_csv
        _, u, T = read_profile_csv(path, design=design)
        return cls(u, T, tail)

    def reset(self) -> None:
        """Start again at the first sample."""
        self.k = 0

    @property
    def done(self) -> bool:
        """The profile and its tail have been played."""
        return self.k >= len(self.u) + self.n_tail

    def __call__(self, t: float, y) -> float:
        k = int(round(t / self.dt))                # by the device's time: a lost sample keeps the timing
        self.k = k + 1
        return float(self.u[k]) if 0 <= k < len(self.u) else 0.0


class ImpulseLaw:
    """Part I's sampled impulse law on the linear axis (motor encoder, channel 0).

    Parameters
    ----------
    params : AxisParameters
        The axis and the law (its ``dt`` is the loop's sample time).
    v_init : float
        Velocity estimate before the first difference (mm/s), the speed when the loop takes over.
    """

    def __init__(self, params, v_init: float):
        from ..partI import PulseModulatedController
        self.inner = PulseModulatedController(params, v_init)
        self.dt = params.dt

    def reset(self) -> None:
        """Forget the previous samples and pulses."""
        self.inner.reset()

    @property
    def done(self) -> bool:
        """The law has stopped on its own (its impulse budget)."""
        return self.inner.termination != "t_final"

    @property
    def events(self):
        """The impulses decided so far."""
        return self.inner.events

    def __call__(self, t: float, y) -> float:
        return self.inner(t, (float(y[0]),))          # it rounds to its encoder resolution itself


class PulseCorrection:
    """Part II's equal-area pulse correction at measured stops of mass 1 (channels theta1, theta2).

    Parameters
    ----------
    params : TwoMassParameters
        Nominal parameters (the loop does not know the bench's plant).
    T : float
        Loop sample time (s).
    feedback : PulseFeedback, optional
        The design (default :class:`~workbook.partII.experiments.feedback.PulseFeedback`).
    resolution : float, optional
        The bench's encoder resolution (rad); default the testbed's. The loop's own
        reading of a position is refused if it differs (its pulse sizing assumes it).
    """

    def __init__(self, params, T: float, feedback=None, resolution: float | None = None):
        from ..partII.experiments.feedback import PulseFeedback, PulseLoop
        from ..partII.experiments.testbed import ENCODER_RESOLUTION
        if resolution is not None and not math.isclose(resolution, ENCODER_RESOLUTION, rel_tol=1e-9):
            raise ParameterError(f"resolution must be the testbed encoder's {ENCODER_RESOLUTION} rad (the pulse "
                                 f"sizing assumes it), got {resolution}")
        fb = PulseFeedback() if feedback is None else feedback
        if not isinstance(fb, PulseFeedback):
            raise ParameterTypeError(f"feedback must be a PulseFeedback, got {type(fb).__name__}")

        class _Readings(PulseLoop):
            def measure(self, x):                     # the device's readings are already encoder counts
                return float(x[0]), float(x[1])
        self._make = lambda: _Readings(fb, params, T, params.x_f)
        self.dt, self.feedback = check_positive(T, "T"), fb
        self.reset()

    def reset(self) -> None:
        """A fresh loop: no pulses, waiting for a stop."""
        self.loop = self._make()

    @property
    def done(self) -> bool:
        """In band, out of pulses, or below the resolution."""
        return self.loop.status in ("in band", "budget used", "below resolution")

    @property
    def pulses(self) -> list:
        """Pulses fired: ``(t_s, n_samples, amplitude_Nm, measured_error_rad)``."""
        return self.loop.pulses

    def __call__(self, t: float, y) -> float:
        return self.loop.update(y, t)


class Sequence:
    """Controllers one after the other: each runs until it is ``done``, then the next takes over.

    Parameters
    ----------
    *controllers
        Lab controllers with the same ``dt`` (each needs a ``done`` property, but the last).
    """

    def __init__(self, *controllers):
        if not controllers:
            raise ParameterError("Sequence needs at least one controller")
        dts = {getattr(c, "dt", None) for c in controllers} - {None}
        if len(dts) > 1:
            raise ParameterError(f"the controllers of a Sequence must share one sample time, got {sorted(dts)} s")
        for c in controllers[:-1]:
            if not hasattr(c, "done"):
                raise ParameterTypeError(f"{type(c).__name__} has no 'done': it cannot hand over in a Sequence")
        self.controllers, self.dt = controllers, dts.pop() if dts else None
        self.reset()

    def reset(self) -> None:
        """Every controller reset; the first active."""
        for c in self.controllers:
            if hasattr(c, "reset"):
                c.reset()
        self.index = 0

    @property
    def done(self) -> bool:
        """The last controller is done."""
        last = self.controllers[-1]
        return self.index == len(self.controllers) - 1 and bool(getattr(last, "done", False))

    def __call__(self, t: float, y) -> float:
        while self.index < len(self.controllers) - 1 and self.controllers[self.index].done:
            self.index += 1
        return self.controllers[self.index](t, y)


class PDPosition:
    """``u = sat(kp (target - y_c) - kd v_c)`` on channel ``c``, ``v_c`` the backward difference of ``y_c``.

    The saturation at ``u_max`` is the actuator's limit, part of the law (not a silent clip).

    Parameters
    ----------
    kp : float
        Position gain (N m per channel unit), > 0.
    kd : float
        Velocity gain (N m s per channel unit), >= 0.
    target : float
        Set-point (channel unit).
    u_max : float
        Output limit (N m), > 0.
    dt : float
        Sample time (s).
    channel : int
        Measured channel, >= 0.
    """

    def __init__(self, kp: float, kd: float, target: float, u_max: float, dt: float, channel: int = 0):
        self.kp, self.kd = check_positive(kp, "kp"), check_positive(kd, "kd", allow_zero=True)
        self.target, self.u_max = float(target), check_positive(u_max, "u_max")
        self.dt, self.channel = check_positive(dt, "dt"), check_int(channel, "channel", 0)
        if not np.isfinite(self.target):
            raise ParameterError(f"target must be finite, got {target}")
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample."""
        self._prev = None

    def __call__(self, t: float, y) -> float:
        x = float(y[self.channel])
        v = 0.0 if self._prev is None else (x - self._prev) / self.dt
        self._prev = x
        return max(-self.u_max, min(self.u_max, self.kp * (self.target - x) - self.kd * v))
