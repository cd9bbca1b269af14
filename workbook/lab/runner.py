"""The real-time loop: ``run(device, controller, dt, duration)``, its timing and its log.

Every sample: :meth:`Device.read` (which waits for the device's clock), the
checks (a latched watchdog, a limit switch, a position limit), the controller,
:meth:`Device.write`; the host's times of the read and of the write are kept.
The loop ends at ``duration``, when the controller is ``done``, on a check, on
Ctrl-C, on a device fault or when the wall-clock ``budget`` is used, and in
every case the device's output is set to zero (:meth:`Device.stop`) before
:func:`run` returns a :class:`LabRun` that says why it ended. The log of every
sample (time, output, measurements, flags, host times) is written to one CSV
file atomically, its header holding the run's metadata.

A ``monitor`` (e.g. :class:`workbook.viz.lab_view.LiveRunView`) is called with
the run so far every ``monitor_every`` seconds of wall time: live plotting and
a progress indication in a notebook, outside the loop's timing.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ParameterError, ParameterTypeError
from ..core.files import atomic_write, check_output_path
from ..core.validate import check_positive
from .device import Device, DeviceError

__all__ = ["MAX_SAMPLES", "LabRun", "TimingStats", "run"]

#: Largest number of samples of one run (an hour at 1 kHz is 3.6 million).
MAX_SAMPLES = 4_000_000

#: Why a run ended.
STOP_REASONS = ("duration", "done", "watchdog", "limit switch", "position limit", "interrupted", "device",
                "budget")


@dataclass(frozen=True)
class TimingStats:
    """Timing of a run, from the host's clock (s).

    Attributes
    ----------
    period_mean, period_std : float
        Mean and standard deviation of the intervals between samples as received.
    period_jitter : float
        Largest ``|interval - dt|``.
    latency_max, latency_p99 : float
        Largest and 99th-percentile time from a sample's arrival to its output written.
    overruns : int
        Samples whose output was written after the next sample was due, plus samples the
        device flagged ``"late"``.
    lost : int
        Samples missing from the device's index (frames lost).
    """

    period_mean: float
    period_std: float
    period_jitter: float
    latency_max: float
    latency_p99: float
    overruns: int
    lost: int

    def table(self, dt: float) -> str:
        """A plain-text summary in microseconds.

        Parameters
        ----------
        dt : float
            The run's sample time (s), shown next to the mean period.

        Returns
        -------
        str
            One line: period (mean, standard deviation, worst deviation), latency (max, p99) in µs,
            overruns and lost samples.
        """
        us = 1e6
        return (f"period {self.period_mean * us:.1f} us mean (dt {dt * us:.0f} us), std {self.period_std * us:.1f} us, "
                f"worst deviation {self.period_jitter * us:.1f} us; latency max {self.latency_max * us:.1f} us, "
                f"p99 {self.latency_p99 * us:.1f} us; overruns {self.overruns}, lost samples {self.lost}")


@dataclass
class LabRun:
    """The record of a run.

    Attributes
    ----------
    device : str
        The device's name.
    channels, units : tuple of str
        Measured channels and their units.
    resolution : tuple of float
        One encoder count of each channel (its unit).
    dt : float
        Sample time (s).
    k : ndarray of int
        Device sample index of each sample.
    t : ndarray
        Device time of each sample (s).
    y : ndarray, shape (n_channels, n)
        Measured positions.
    u : ndarray
        Output written after each sample (N m).
    flags : list of frozenset
        Each sample's device flags.
    t_read, t_write : ndarray
        Host times (s, from the run's start) of each sample's arrival and output.
    truth : ndarray or None
        The simulated state at each sample (virtual devices).
    stop_reason : str
        One of :data:`STOP_REASONS` (another is refused).
    message : str
        Detail of the stop (the device error, the limit that was hit).
    meta : dict
        Anything the caller adds to the log's header (the controller, the profile's source);
        JSON-serialisable.
    """

    device: str
    channels: tuple
    units: tuple
    resolution: tuple
    dt: float
    k: np.ndarray
    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    flags: list
    t_read: np.ndarray
    t_write: np.ndarray
    truth: np.ndarray | None = None
    stop_reason: str = "duration"
    message: str = ""
    meta: dict = field(default_factory=dict)
    """Anything the caller adds to the log's header (the controller, the profile's source)."""

    def __post_init__(self):
        if self.stop_reason not in STOP_REASONS:
            raise ParameterError(f"stop_reason must be one of {STOP_REASONS}, got {self.stop_reason!r}")

    @property
    def n(self) -> int:
        """Samples recorded."""
        return len(self.k)

    def timing(self) -> TimingStats:
        """Period, jitter, latency and overruns of the run (:class:`TimingStats`).

        Returns
        -------
        TimingStats
            From the host times ``t_read``, ``t_write`` (s) and the device index ``k``.
        """
        per = np.diff(self.t_read) if self.n > 1 else np.array([self.dt])
        lat = self.t_write - self.t_read
        due = self.t_read[0] + (self.k - self.k[0] + 1) * self.dt if self.n else np.array([])
        late = int(np.sum(self.t_write > due)) + sum("late" in f for f in self.flags)
        lost = int(self.k[-1] - self.k[0] + 1 - self.n) if self.n else 0
        return TimingStats(float(per.mean()), float(per.std()), float(np.abs(per - self.dt).max()),
                           float(lat.max()) if self.n else 0.0,
                           float(np.percentile(lat, 99)) if self.n else 0.0, late, lost)

    def csv_text(self) -> str:
        """The log as CSV: ``# `` metadata lines (JSON), a header, one row per sample.

        Returns
        -------
        str
            The CSV text: a ``# {...}`` line with :attr:`meta` and the run's fields (JSON), the header
            ``k,t_s,u_Nm,<channel>_<unit>...,flags,t_read_s,t_write_s``, one row per sample.
        """
        meta = dict(self.meta, device=self.device, channels=list(self.channels), units=list(self.units),
                    resolution=list(self.resolution), dt=self.dt, stop_reason=self.stop_reason, message=self.message, n=self.n)
        head = ["k", "t_s", "u_Nm"] + [f"{c}_{u}" for c, u in zip(self.channels, self.units)] + [
            "flags", "t_read_s", "t_write_s"]
        lines = ["# " + json.dumps(meta, sort_keys=True), ",".join(head)]
        for i in range(self.n):
            ys = ",".join(repr(float(v)) for v in self.y[:, i])
            lines.append(f"{int(self.k[i])},{self.t[i]!r},{float(self.u[i])!r},{ys},"
                         f"{'|'.join(sorted(self.flags[i]))},{self.t_read[i]:.7f},{self.t_write[i]:.7f}")
        return "\n".join(lines) + "\n"

    def save(self, path) -> str:
        """Write :meth:`csv_text` to ``path`` atomically (a killed run leaves the old file or none).

        Parameters
        ----------
        path : str or Path
            The CSV file; its folder must exist.

        Returns
        -------
        str
            The path written.
        """
        return str(atomic_write(path, self.csv_text()))


def _check_limits(limits, n_channels: int):
    if limits is None:
        return None
    out = [None if lh is None else tuple(float(v) for v in lh) for lh in limits]
    if len(out) != n_channels or any(lh is not None and not (len(lh) == 2 and lh[0] < lh[1]) for lh in out):
        raise ParameterError(f"position_limits must give (low, high) with low < high, or None, for each of the "
                             f"{n_channels} channels, got {limits}")
    return out


def _checks(sample, limits) -> tuple[str, str] | None:
    if "watchdog" in sample.flags:
        return "watchdog", f"the device's watchdog tripped (sample {sample.k}): the output is zero"
    if "limit" in sample.flags:
        return "limit switch", f"a limit switch closed at sample {sample.k}"
    if limits is not None:
        for i, lh in enumerate(limits):
            if lh is not None and not lh[0] <= sample.positions[i] <= lh[1]:
                return "position limit", (f"channel {i} at {sample.positions[i]:.6g} left its limits {lh} "
                                          f"at sample {sample.k}")
    return None


def run(device: Device, controller, dt: float, duration: float, *, position_limits=None,
        budget: float | None = None, timeout: float | None = None, monitor=None, monitor_every: float = 0.2,
        log_path=None, start_kwargs: dict | None = None) -> LabRun:
    """Run ``controller`` on ``device`` every ``dt`` for ``duration``; the output is zero at the end.

    Parameters
    ----------
    device : Device
        A virtual or a real bench.
    controller : callable ``(t, y) -> u``
        See :mod:`workbook.lab.controllers`; ``reset()`` is called first if it exists.
    dt : float
        Sample time (s); must equal the controller's ``dt`` if it has one.
    duration : float
        Length of the run (s), at most :data:`MAX_SAMPLES` samples.
    position_limits : sequence of (low, high) or None, optional
        Per channel: the run stops (output zero) when a position leaves them.
    budget : float, optional
        Wall-clock limit of the run (s).
    timeout : float, optional
        Longest wait for a sample (s), passed to :meth:`Device.read`.
    monitor : callable ``(run_so_far, fraction_done)``, optional
        Called every ``monitor_every`` s of wall time and once at the end.
    monitor_every : float
        Seconds between monitor calls.
    log_path : str or Path, optional
        Write the log there (checked before the run starts).
    start_kwargs : dict, optional
        Extra arguments of ``device.start`` (e.g. ``{"lockstep": True}`` for the emulator).

    Returns
    -------
    LabRun
        The log; ``stop_reason`` says why it ended.

    Raises
    ------
    ParameterError, ParameterTypeError
        For bad arguments (before the device is started).
    """
    n, limits, budget = _check_run(device, controller, dt, duration, position_limits, budget, log_path)
    if hasattr(controller, "reset"):
        controller.reset()
    rec = _Recorder(device, float(dt), n)
    reason, message = "duration", ""
    try:
        device.start(float(dt), **(start_kwargs or {}))
        reason, message = _loop(device, controller, rec, n, limits, budget, timeout, monitor, monitor_every)
    except KeyboardInterrupt:
        reason, message = "interrupted", "Ctrl-C: the output was set to zero"
    except DeviceError as exc:
        reason, message = "device", str(exc)
    finally:
        try:
            device.stop()
        except DeviceError as exc:             # the port may be gone: the run's record still counts
            message = (message + "; " if message else "") + f"stop failed: {exc}"
    out = rec.result(reason, message)
    if monitor is not None:
        monitor(out, 1.0)
    if log_path is not None:
        out.save(log_path)
    return out


def _check_run(device, controller, dt, duration, position_limits, budget, log_path):
    """The arguments of :func:`run` checked before the device starts: ``(n, limits, budget)``."""
    if not isinstance(device, Device):
        raise ParameterTypeError(f"device must be a workbook.lab Device, got {type(device).__name__}")
    if not callable(controller):
        raise ParameterTypeError(f"controller must be callable (t, y) -> u, got {type(controller).__name__}")
    dt, duration = check_positive(dt, "dt"), check_positive(duration, "duration")
    c_dt = getattr(controller, "dt", None)
    if c_dt is not None and not math.isclose(float(c_dt), dt, rel_tol=1e-9):
        raise ParameterError(f"dt must equal the controller's sample time {c_dt} s, got {dt}")
    n = int(round(duration / dt))
    if not 1 <= n <= MAX_SAMPLES:
        raise ParameterError(f"duration / dt must give 1 to {MAX_SAMPLES} samples, got {duration / dt:.6g}")
    limits = _check_limits(position_limits, device.info.n_channels)
    if budget is not None:
        budget = check_positive(budget, "budget")
    if log_path is not None:
        check_output_path(log_path, "log_path")
    return n, limits, budget


def _loop(device, controller, rec, n, limits, budget, timeout, monitor, monitor_every) -> tuple[str, str]:
    """The samples of a run until one of its ends: ``(stop_reason, message)``."""
    t0 = time.perf_counter()
    next_monitor = t0
    for _ in range(n):
        s = device.read(timeout)
        t_read = time.perf_counter()
        stop = _checks(s, limits)
        u = 0.0 if stop else controller(s.t, s.positions)
        device.write(u)
        rec.add(s, u, t_read - t0, time.perf_counter() - t0)
        if stop:
            return stop
        if getattr(controller, "done", False):
            return "done", ""
        if budget is not None and t_read - t0 > budget:
            return "budget", f"the wall-clock budget of {budget} s was used"
        if monitor is not None and t_read >= next_monitor:
            monitor(rec.result("duration", ""), rec.i / n)
            next_monitor = time.perf_counter() + monitor_every
    return "duration", ""


class _Recorder:
    """Preallocated arrays of a run (no allocation in the loop)."""

    def __init__(self, device: Device, dt: float, n: int):
        self.info, self.dt, self.i = device.info, dt, 0
        self.k = np.zeros(n, dtype=np.int64)
        self.t, self.u, self.tr, self.tw = (np.zeros(n) for _ in range(4))
        self.y = np.zeros((device.info.n_channels, n))
        self.flags: list = []
        self.truth = None

    def add(self, s, u: float, t_read: float, t_write: float) -> None:
        i = self.i
        self.k[i], self.t[i], self.u[i], self.tr[i], self.tw[i] = s.k, s.t, u, t_read, t_write
        self.y[:, i] = s.positions
        self.flags.append(s.flags)
        if s.truth is not None:
            if self.truth is None:
                self.truth = np.full((len(s.truth), len(self.k)), np.nan)
            self.truth[:, i] = s.truth
        self.i += 1

    def result(self, reason: str, message: str) -> LabRun:
        i = self.i
        return LabRun(self.info.name, tuple(self.info.channels), tuple(self.info.units),
                      tuple(self.info.resolution), self.dt,
                      self.k[:i].copy(), self.t[:i].copy(), self.y[:, :i].copy(), self.u[:i].copy(),
                      list(self.flags), self.tr[:i].copy(), self.tw[:i].copy(),
                      None if self.truth is None else self.truth[:, :i].copy(), reason, message)
