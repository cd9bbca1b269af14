"""Choosing a bench by one setting: the virtual one, the emulator on a pseudo-terminal, or a real board.

A notebook opens its bench with ``open_bench(kind, BENCH)`` and runs unchanged
against any of them (the TCLab idea):

* ``BENCH = "virtual"``: the simulated bench, called directly (:mod:`workbook.lab.virtual`);
* ``BENCH = "emulator"``: the same simulation behind the serial protocol, on a
  pseudo-terminal (:mod:`workbook.lab.emulator`; Linux and macOS), so the whole
  path of a real bench (frames, CRC, the device's clock) is exercised;
* ``BENCH = "/dev/ttyACM0"`` (or ``"COM3"``, or a pyserial URL): a board running
  ``firmware/``, with the encoder resolution and full-scale output of the
  paper's bench unless ``info`` says otherwise.
"""
from __future__ import annotations

from ..core.errors import ParameterError, ParameterTypeError
from ..core.validate import check_bool, check_choice
from .device import DeviceInfo
from .serial_device import SerialDevice

__all__ = ["KINDS", "EmulatedBench", "open_bench", "timing_run"]

#: The benches: the two-mass torsional testbed (Part II) and the linear axis (Part I).
KINDS = ("two-mass", "linear-axis")


def _virtual(kind: str, realtime: bool, **kw):
    from .virtual import linear_axis_bench, two_mass_bench
    return two_mass_bench(realtime=realtime, **kw) if kind == "two-mass" else linear_axis_bench(realtime=realtime,
                                                                                                 **kw)


def open_bench(kind: str, setting: str = "virtual", realtime: bool = False, info: DeviceInfo | None = None,
               **bench_kw):
    """Open the bench ``kind`` as ``setting`` says.

    Parameters
    ----------
    kind : {"two-mass", "linear-axis"}
        Which bench.
    setting : str
        ``"virtual"``, ``"emulator"`` or a serial port (see the module docstring).
    realtime : bool
        Virtual and emulator: pace by the wall clock (default False: as fast as possible;
        the emulator then runs in lock-step). A real board is always real time.
    info : DeviceInfo, optional
        A real board's channels, encoder resolutions and full-scale output (default: the
        virtual bench's, i.e. the paper's bench).
    **bench_kw
        Passed to :func:`~workbook.lab.virtual.two_mass_bench` or
        :func:`~workbook.lab.virtual.linear_axis_bench` (e.g. ``params``).

    Returns
    -------
    Device
        Use it in a ``with`` block (its exit sets the output to zero and closes it).

    Raises
    ------
    ParameterError
        For an unknown kind, or the emulator on a system without pseudo-terminals (Windows).
    """
    check_choice(kind, KINDS, "kind")
    realtime = check_bool(realtime, "realtime")
    if not isinstance(setting, str) or not setting:
        raise ParameterTypeError(f"setting must be 'virtual', 'emulator' or a serial port name, got {setting!r}")
    if setting == "virtual":
        return _virtual(kind, realtime, **bench_kw)
    if setting == "emulator":
        import os
        if not hasattr(os, "openpty"):
            raise ParameterError("setting='emulator' needs pseudo-terminals (Linux, macOS); use 'virtual' here")
        return EmulatedBench(_virtual(kind, False, **bench_kw), realtime)
    if bench_kw:
        raise ParameterError(f"bench options {sorted(bench_kw)} apply to a virtual bench, not to a board")
    return SerialDevice(setting, info if info is not None else _virtual(kind, False).info)


class EmulatedBench(SerialDevice):
    """A :class:`~workbook.lab.serial_device.SerialDevice` talking to its own emulator; closing it closes both.

    Parameters
    ----------
    device : VirtualDevice
        The simulation behind the protocol (not real time: the emulator paces it).
    realtime : bool
        Real time; else every run is in lock-step (as fast as possible, the same on any machine).
    """

    def __init__(self, device, realtime: bool):
        from .emulator import Emulator              # pseudo-terminals: not on Windows
        self.emulator = Emulator(device, realtime=realtime)
        self._lockstep_default = not realtime
        try:
            super().__init__(self.emulator.port, device.info)
        except BaseException:
            self.emulator.close()
            raise

    def start(self, dt: float, lockstep: bool | None = None) -> None:
        """Start sampling; lock-step unless the bench is real time (or ``lockstep`` says otherwise).

        Parameters
        ----------
        dt : float
            Sample period (s), a whole number of microseconds, at least ``info.min_period``.
        lockstep : bool, optional
            Lock-step (True) or the emulator's clock (False); None: lock-step unless the bench
            was made real time.

        Raises
        ------
        ParameterError
            For a period the emulator cannot serve (see :meth:`~workbook.lab.serial_device.SerialDevice.start`).
        DeviceError
            If the port fails.
        """
        super().start(dt, lockstep=self._lockstep_default if lockstep is None else lockstep)

    def close(self) -> None:
        """Stop, close the port, stop the emulator."""
        try:
            super().close()
        finally:
            self.emulator.close()


def timing_run(device, dt: float, duration: float = 2.0):
    """A run for the loop's timing: a PD holding channel 0 at its start (small outputs), every ``dt``.

    Parameters
    ----------
    device : Device
        Any bench (opened; for the virtual one ``realtime=True`` or the timing means nothing).
    dt : float
        Sample time (s).
    duration : float
        Length (s).

    Returns
    -------
    LabRun
        Its :meth:`~workbook.lab.runner.LabRun.timing` is the figure of interest.
    """
    from .controllers import PDPosition
    from .runner import run
    u_max = device.info.u_max
    q = device.info.resolution[0]
    pd = PDPosition(kp=0.01 * u_max / q, kd=0.0, target=0.0, u_max=0.1 * u_max, dt=dt)
    return run(device, pd, dt, duration)
