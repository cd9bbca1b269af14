"""One device interface for the virtual and a real bench (the TCLab idea).

A :class:`Device` is sampled by its own clock: :meth:`Device.start` sets the
sample period, :meth:`Device.read` blocks until the next sample and returns
it (encoder counts, their positions in physical units, the device's time),
:meth:`Device.write` sets the output held until the next write (zero-order
hold), :meth:`Device.stop` sets the output to zero and ends the sampling.
The same loop (:func:`workbook.lab.runner.run`) drives every implementation:

* :class:`workbook.lab.virtual.VirtualDevice`: a simulated plant advanced
  sample by sample (the two-mass testbed of Part II on its exact stick-slip
  simulator, the linear axis of Part I), in real time or as fast as possible;
* :class:`workbook.lab.serial_device.SerialDevice`: a board speaking the line
  protocol of :mod:`workbook.lab.protocol` over a serial port (or the
  emulator of :mod:`workbook.lab.emulator` on a pseudo-terminal).

The output is given in physical units (N m) and sent as a signed integer duty
of :data:`FULL_SCALE` steps per ``u_max``: :meth:`DeviceInfo.duty` is the
one conversion, and it refuses rather than clips an output beyond ``u_max``.
"""
from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ParameterError, ParameterTypeError, WorkbookError
from ..core.validate import check_positive

__all__ = ["FULL_SCALE", "SPIN", "DeviceError", "DeviceInfo", "Sample", "Device", "wait_until"]

#: Duty steps of a full-scale output (signed 16 bit: -32767 ... 32767).
FULL_SCALE = 32767

#: The last part of a wait spent polling the clock instead of sleeping (s): the operating
#: system wakes a sleeper up to a millisecond or more late, a poll within microseconds.
SPIN = 1.5e-3


def wait_until(deadline: float) -> None:
    """Wait until ``time.perf_counter()`` reaches ``deadline``: sleep, then poll the last :data:`SPIN` s.

    Parameters
    ----------
    deadline : float
        A time of :func:`time.perf_counter` (s); a deadline in the past returns at once.
    """
    left = deadline - time.perf_counter()
    if left > SPIN:
        time.sleep(left - SPIN)
    while time.perf_counter() < deadline:
        time.sleep(0)


class DeviceError(WorkbookError, RuntimeError):
    """A device that does not answer, answers wrongly, or reports a fault (the message says which)."""


@dataclass(frozen=True)
class DeviceInfo:
    """What a loop needs to know about a device.

    Attributes
    ----------
    name : str
        Device name (the handshake's).
    channels : tuple of str
        Names of the measured positions (one encoder each), e.g. ``("theta1", "theta2")``.
    units : tuple of str
        Unit of each channel's position (``"rad"``, ``"mm"``).
    resolution : tuple of float
        One encoder count in the channel's unit (> 0).
    u_max : float
        Full-scale output (N m), > 0.
    input_unit : str
        Unit of the output.
    min_period : float
        Shortest sample period the device serves (s).
    """

    name: str
    channels: tuple
    units: tuple
    resolution: tuple
    u_max: float
    input_unit: str = "N m"
    min_period: float = 1e-3

    def __post_init__(self):
        if not (len(self.channels) == len(self.units) == len(self.resolution) >= 1):
            raise ParameterError("channels, units and resolution must have the same length (>= 1), got "
                                 f"{len(self.channels)}, {len(self.units)}, {len(self.resolution)}")
        object.__setattr__(self, "resolution", tuple(check_positive(r, "resolution") for r in self.resolution))
        object.__setattr__(self, "u_max", check_positive(self.u_max, "u_max"))
        object.__setattr__(self, "min_period", check_positive(self.min_period, "min_period"))

    @property
    def n_channels(self) -> int:
        """Number of encoders."""
        return len(self.channels)

    def duty(self, u: float) -> int:
        """The integer duty sent for the output ``u`` (N m): ``round(u / u_max * FULL_SCALE)``.

        Parameters
        ----------
        u : float
            The output (N m), ``|u| <= u_max``.

        Returns
        -------
        int
            The duty, in ``[-FULL_SCALE, FULL_SCALE]`` (:data:`FULL_SCALE` steps per ``u_max``).

        Raises
        ------
        ParameterError
            If ``u`` is not finite or ``|u| > u_max`` (an output is refused, never clipped).
        ParameterTypeError
            If ``u`` is not a number.
        """
        try:
            u = float(u)
        except (TypeError, ValueError):
            raise ParameterTypeError(f"the output u must be a number (N m), got {type(u).__name__}") from None
        if not math.isfinite(u) or abs(u) > self.u_max * (1 + 1e-12):
            raise ParameterError(f"the output u must be finite with |u| <= u_max = {self.u_max} {self.input_unit}, "
                                 f"got {u}")
        return max(-FULL_SCALE, min(FULL_SCALE, round(u / self.u_max * FULL_SCALE)))

    def output(self, duty: int) -> float:
        """The output (N m) a duty stands for (the inverse of :meth:`duty` up to its rounding).

        Parameters
        ----------
        duty : int
            A duty (:data:`FULL_SCALE` steps per ``u_max``).

        Returns
        -------
        float
            The output ``duty * u_max / FULL_SCALE`` (N m).
        """
        return duty * self.u_max / FULL_SCALE

    def positions(self, counts) -> np.ndarray:
        """Positions (channel units) of encoder counts.

        Parameters
        ----------
        counts : array_like of int
            Encoder counts, one per channel (along the last axis).

        Returns
        -------
        ndarray
            ``counts`` times each channel's resolution, in the channels' units (float, same shape).
        """
        return np.asarray(counts, dtype=float) * np.asarray(self.resolution)


@dataclass(frozen=True)
class Sample:
    """One sample of a device.

    Attributes
    ----------
    k : int
        Sample index since :meth:`Device.start` (a gap means samples were lost).
    t : float
        Device time of the sample (s) since the start.
    counts : tuple of int
        Encoder counts, one per channel.
    positions : ndarray
        ``counts`` in the channels' units.
    flags : frozenset of str
        Faults the device reports with this sample (:data:`workbook.lab.protocol.FLAGS`):
        ``"watchdog"``, ``"late"``, ``"bad_frame"``, ``"limit"``.
    truth : ndarray or None
        The simulated plant's full state (virtual devices only; ``None`` on a real bench).
    """

    k: int
    t: float
    counts: tuple
    positions: np.ndarray
    flags: frozenset = field(default_factory=frozenset)
    truth: np.ndarray | None = None


class Device(ABC):
    """The interface of every bench, virtual or real (see the module docstring).

    Subclasses implement :meth:`start`, :meth:`read`, :meth:`write`, :meth:`stop`
    and may override :meth:`close`; a device is a context manager whose exit
    stops and closes it, so the output is zero however the block ends.
    """

    info: DeviceInfo

    @abstractmethod
    def start(self, dt: float) -> None:
        """Start sampling every ``dt`` s (>= ``info.min_period``); the output starts at zero.

        Parameters
        ----------
        dt : float
            Sample period (s), at least ``info.min_period``.

        Raises
        ------
        ParameterError
            If ``dt`` is not positive or below ``info.min_period`` (see :meth:`check_period`).
        """

    @abstractmethod
    def read(self, timeout: float | None = None) -> Sample:
        """The next sample; blocks until it is taken.

        Parameters
        ----------
        timeout : float, optional
            Longest wait for the sample (s); None: the device's default.

        Returns
        -------
        Sample
            The sample: index ``k``, device time (s), encoder counts, positions (channel units), flags.

        Raises
        ------
        DeviceError
            If no sample arrives within ``timeout`` s (default: a device-specific multiple of ``dt``).
        """

    @abstractmethod
    def write(self, u: float) -> None:
        """Output ``u`` (N m), held until the next write; refused if ``|u| > info.u_max``.

        Parameters
        ----------
        u : float
            The output (N m), ``|u| <= info.u_max``.

        Raises
        ------
        ParameterError
            If ``u`` is not finite or ``|u| > info.u_max`` (see :meth:`DeviceInfo.duty`).
        DeviceError
            If the device is not sampling or fails.
        """

    @abstractmethod
    def stop(self) -> None:
        """Output zero and stop sampling (safe to call twice, and before :meth:`start`)."""

    def close(self) -> None:
        """Release the device (the port, the simulator); :meth:`stop` first."""
        self.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def check_period(self, dt: float) -> float:
        """``dt`` checked against the device's shortest period.

        Parameters
        ----------
        dt : float
            Sample period (s).

        Returns
        -------
        float
            ``dt`` as a float.

        Raises
        ------
        ParameterError
            If ``dt`` is not finite and positive, or below ``info.min_period``.
        ParameterTypeError
            If ``dt`` is not a real number.
        """
        dt = check_positive(dt, "dt")
        if dt < self.info.min_period * (1 - 1e-9):
            raise ParameterError(f"dt must be >= {self.info.min_period} s (the shortest period {self.info.name} "
                                 f"serves), got {dt}")
        return dt
