"""The virtual benches: a simulated plant behind the :class:`~workbook.lab.device.Device` interface.

:class:`VirtualDevice` advances any :class:`~workbook.core.plant.Plant` one
sample at a time with the plant's own step (the exact stick-slip simulator
of the two-mass testbed, RK4 for the linear axis) and the output held over
the sample, and measures its positions as an incremental encoder does:
``floor(position / resolution)`` counts. As fast as possible
(``realtime=False``, the default) the loop sets the pace; in real time every
sample waits for its tick of the wall clock, and an output written after the
next tick takes effect one sample late (flagged ``"late"``), as on a board.

:func:`two_mass_bench` and :func:`linear_axis_bench` build the two benches of
the papers from their parameter files.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..core.errors import ParameterError, ParameterTypeError
from ..core.plant import Plant
from ..core.validate import check_bool
from .device import Device, DeviceError, DeviceInfo, Sample, wait_until

__all__ = ["VirtualDevice", "two_mass_bench", "linear_axis_bench"]


class VirtualDevice(Device):
    """A simulated plant as a device.

    Parameters
    ----------
    plant : Plant
        The plant (its :meth:`~workbook.core.plant.Plant.step` advances one sample).
    x0 : array_like
        Initial state.
    info : DeviceInfo
        Channels, resolutions, ``u_max``.
    position_states : tuple of int
        Index in the state of each channel's position.
    realtime : bool
        Pace the samples by the wall clock (default False: as fast as possible).
    limit_switches : sequence of (float, float) or None
        Per channel ``(low, high)`` positions beyond which the sample carries the
        ``"limit"`` flag (None: no switches).
    """

    def __init__(self, plant: Plant, x0, info: DeviceInfo, position_states: tuple, realtime: bool = False,
                 limit_switches=None):
        if not isinstance(plant, Plant):
            raise ParameterTypeError(f"plant must be a workbook Plant, got {type(plant).__name__}")
        if not isinstance(info, DeviceInfo):
            raise ParameterTypeError(f"info must be a DeviceInfo, got {type(info).__name__}")
        self.plant, self.info = plant, info
        plant.prepare()             # now, not at a first event in the middle of a real-time run (or the emulator's)
        self.x0 = plant.check_state(x0)
        self.position_states = tuple(int(i) for i in position_states)
        if len(self.position_states) != info.n_channels or not all(
                0 <= i < plant.n_states for i in self.position_states):
            raise ParameterError(f"position_states must give one state index in [0, {plant.n_states}) per "
                                 f"channel ({info.n_channels}), got {position_states}")
        self.realtime = check_bool(realtime, "realtime")
        self.limit_switches = None if limit_switches is None else [tuple(map(float, lh)) for lh in limit_switches]
        if self.limit_switches is not None and len(self.limit_switches) != info.n_channels:
            raise ParameterError(f"limit_switches must give (low, high) for each of the {info.n_channels} "
                                 f"channels, got {limit_switches}")
        self._dt = None

    # -- the interface
    def start(self, dt: float) -> None:
        """Start again at ``x0`` (sample 0, at time 0, is the state ``x0``); the output is zero until written.

        Parameters
        ----------
        dt : float
            Sample period (s), at least ``info.min_period``.

        Raises
        ------
        ParameterError
            If ``dt`` is not positive or below ``info.min_period``.
        """
        self._dt = self.check_period(dt)
        self._x = self.x0.copy()
        self._k = -1
        self._u = self._u_next = 0.0             # output over the current sample; the next one's (if late)
        self._late = False
        self._t0 = time.perf_counter()

    def read(self, timeout: float | None = None) -> Sample:
        """The next sample: the plant advanced over the last sample with its held output.

        Parameters
        ----------
        timeout : float, optional
            Real time only: the longest wait for the next tick (s); None: no limit (a tick is
            at most ``dt`` away). Ignored as fast as possible.

        Returns
        -------
        Sample
            Index ``k``, time ``k * dt`` (s), encoder counts ``floor(position / resolution)``,
            their positions (channel units), flags (``"late"``, ``"limit"``) and ``truth``, the
            plant's full state.

        Raises
        ------
        DeviceError
            Before :meth:`start`, if the simulated states are not finite, or (real time) if the
            next tick is more than ``timeout`` s away.
        """
        if self._dt is None:
            raise DeviceError("read() before start(): call start(dt) first")
        dt = self._dt
        if self._k >= 0:                          # advance over the sample just ended
            self._x = self.plant.step(self._k * dt, self._x, self._u, dt)
            if not np.all(np.isfinite(self._x)):
                raise DeviceError(f"the simulated {self.info.name} produced non-finite states at sample {self._k}")
            self._u = self._u_next
        self._k += 1
        if self.realtime:
            tick = self._t0 + self._k * dt
            wait = tick - time.perf_counter()
            if timeout is not None and wait > timeout:
                raise DeviceError(f"no sample within timeout = {timeout} s")
            wait_until(tick)
        flags = {"late"} if self._late else set()
        self._late = False
        pos = np.array([self._x[i] for i in self.position_states])
        counts = tuple(int(math.floor(p / r + 1e-9)) for p, r in zip(pos, self.info.resolution))
        if self.limit_switches is not None and any(not lo <= p <= hi for p, (lo, hi) in
                                                   zip(pos, self.limit_switches)):
            flags.add("limit")
        return Sample(self._k, self._k * dt, counts, self.info.positions(counts), frozenset(flags),
                      self._x.copy())

    def write(self, u: float) -> None:
        """Output ``u`` (N m) over the current sample (in real time after its tick: from the next, ``"late"``).

        Parameters
        ----------
        u : float
            The output (N m), ``|u| <= info.u_max``.

        Raises
        ------
        ParameterError
            If ``u`` is not finite or ``|u| > info.u_max`` (refused, never clipped).
        ParameterTypeError
            If ``u`` is not a number.
        DeviceError
            Before :meth:`start`.
        """
        if self._dt is None:
            raise DeviceError("write() before start(): call start(dt) first")
        self.info.duty(u)                        # refuses a non-number or |u| > u_max
        u = float(u)
        late = self.realtime and time.perf_counter() > self._t0 + (self._k + 1) * self._dt
        if late:                                  # the tick passed: held output this sample, u from the next
            self._u_next, self._late = u, True
        else:
            self._u = self._u_next = u

    def stop(self) -> None:
        if self._dt is not None:
            self._u = self._u_next = 0.0
        self._dt = None


def two_mass_bench(params=None, realtime: bool = False) -> VirtualDevice:
    """The virtual two-disk torsional testbed of Part II (exact stick-slip plant, two encoders).

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: Table I (:func:`workbook.partII.load_two_mass`).
    realtime : bool
        Pace by the wall clock.

    Returns
    -------
    VirtualDevice
        Channels ``theta1``, ``theta2`` (rad) at the testbed's encoder resolution
        (2048 lines in quadrature), ``u_max = params.Umax``, at rest at zero.
    """
    from ..partII import load_two_mass
    from ..partII.experiments.testbed import ENCODER_RESOLUTION
    p = load_two_mass() if params is None else params
    info = DeviceInfo("virtual two-mass testbed", ("theta1", "theta2"), ("rad", "rad"),
                      (ENCODER_RESOLUTION, ENCODER_RESOLUTION), p.Umax, min_period=1e-4)
    return VirtualDevice(p.plant(), np.zeros(4), info, (0, 1), realtime=realtime)


def linear_axis_bench(params=None, run=None, x0: float = -0.2, realtime: bool = False) -> VirtualDevice:
    """The virtual linear axis of Part I, Sec. IV (motor encoder and carriage scale).

    Parameters
    ----------
    params : AxisParameters, optional
        Default: :func:`workbook.partI.load_linear_axis`.
    run : AxisRun, optional
        The run's variations (friction, ripple, secondary mode, start speed); default the
        first of :func:`workbook.partI.draw_runs` with seed 0.
    x0 : float
        Motor-side start position (mm); the axis starts moving at ``run.v0`` (the paper's
        PI loop switched off).
    realtime : bool
        Pace by the wall clock.

    Returns
    -------
    VirtualDevice
        Channels ``x_m``, ``x_l`` (mm), both at the motor encoder's resolution, ``u_max = params.u_max``.
    """
    from ..partI import draw_runs, load_linear_axis
    p = load_linear_axis() if params is None else params
    r = draw_runs(p, 1, seed=0)[0] if run is None else run
    plant = r.plant(p)
    info = DeviceInfo("virtual linear axis", ("x_m", "x_l"), ("mm", "mm"), (p.resolution, p.resolution),
                      p.u_max, min_period=1e-4)
    return VirtualDevice(plant, plant.start_state(x0, r.v0), info, (0, 2), realtime=realtime)
