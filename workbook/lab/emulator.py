"""The line protocol served on a pseudo-terminal by a virtual bench (a board without the board).

:class:`Emulator` opens a pseudo-terminal (``os.openpty``, raw mode) and
answers the frames of :mod:`workbook.lab.protocol` on its master side in a
background thread, with a :class:`~workbook.lab.virtual.VirtualDevice` as the
plant: ``SerialDevice(emu.port, info)`` then talks to it exactly as to a
board. Each sample is one ``device.read()`` (the plant advanced over the
sample just ended with the output held), each valid ``U`` one
``device.write(info.output(duty))``: the quantised output, applied from the
start of the current sample (the virtual plant holds one output per sample).

* **Real time** (``S <period_us>``): samples are paced by the wall clock
  (``time.perf_counter``), ``t_us`` is the time since ``S`` the sample was taken at; the watchdog sets
  the output to zero when no valid ``U`` arrived for ``watchdog_ms``.
* **Lock-step** (``S <period_us> L``, or every ``S`` with ``realtime=False``):
  sample ``k + 1`` is taken as soon as ``U k`` arrived, or a bad line (the
  previous output is held; flags ``bad_frame`` and ``late``), or a refused
  ``U`` (``E D``), or the watchdog tripped (a stalled host still trips it),
  or an injected fault lost the ``Y`` frame of sample ``k`` (the host cannot
  answer a sample it never got). ``t_us = k period_us``: the same samples on
  any machine.

:class:`Faults` injects the line's and the board's failures for tests: a
dropped or corrupted ``Y`` frame, a corrupted received line, a device that
stops answering, a disconnect. :func:`serve` runs an emulator until Ctrl-C.
"""
from __future__ import annotations

import os
import select
import threading
import time
import tty
from dataclasses import dataclass, field

from ..core.errors import ParameterError, ParameterTypeError
from ..core.validate import check_bool, check_choice, check_int
from . import protocol as proto
from .device import FULL_SCALE, DeviceError
from .virtual import VirtualDevice

__all__ = ["Faults", "Emulator", "serve"]


def _indices(values, name: str) -> frozenset:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterTypeError(f"{name} must be a collection of sample indices, got {values!r}")
    return frozenset(check_int(v, name, 0) for v in values)


@dataclass(frozen=True)
class Faults:
    """Faults an :class:`Emulator` injects (sample indices ``k`` since the last ``S``).

    Attributes
    ----------
    drop_y : frozenset of int
        Samples whose ``Y`` frame is not sent.
    corrupt_y : frozenset of int
        Samples whose ``Y`` frame is sent with one bit flipped (its CRC fails).
    corrupt_rx : frozenset of int
        Samples during which the first line received gets one bit flipped (in
        lock-step: the host's ``U k``).
    stall_from : int or None
        From this sample on the device answers nothing (no ``Y``, no answer to any command).
    disconnect_at : int or None
        At this sample the emulator closes the pseudo-terminal (a pulled cable).
    """

    drop_y: frozenset = field(default_factory=frozenset)
    corrupt_y: frozenset = field(default_factory=frozenset)
    corrupt_rx: frozenset = field(default_factory=frozenset)
    stall_from: int | None = None
    disconnect_at: int | None = None

    def __post_init__(self):
        for name in ("drop_y", "corrupt_y", "corrupt_rx"):
            object.__setattr__(self, name, _indices(getattr(self, name), name))
        for name in ("stall_from", "disconnect_at"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_int(getattr(self, name), name, 0))


def _flip(line: bytes) -> bytes:
    """``line`` with the lowest bit of its third byte flipped (a single-bit error, which CRC-8 detects)."""
    i = min(2, len(line) - 2)
    return line[:i] + bytes([line[i] ^ 1]) + line[i + 1:]


class _Disconnected(Exception):
    """The emulator pulled its cable (fault injection)."""


class Emulator:
    """The protocol served on a pseudo-terminal, backed by a virtual bench (see the module docstring).

    Parameters
    ----------
    device : VirtualDevice
        The plant; not real-time (the emulator paces the samples).
    watchdog_ms : int
        The watchdog's time (ms), >= 1.
    max_rate_hz : int
        Highest sample rate served (``S`` with a shorter period is answered ``E P``).
    name : str, optional
        The handshake's name (no spaces); default the device's name with ``-`` for spaces.
    realtime : bool
        Serve ``S`` without ``L`` in real time (default); False serves every ``S`` in lock-step.
    faults : Faults or dict, optional
        Faults to inject.
    version : int
        Protocol version spoken (another than :data:`~workbook.lab.protocol.VERSION`
        refuses a host's handshake with ``E V``; for tests).

    Attributes
    ----------
    port : str
        Path of the pseudo-terminal's slave: ``SerialDevice(emu.port, info)``.
    bad_lines : int
        Received lines dropped (too long, malformed, bad CRC).
    samples : int
        Samples taken.
    tx_dropped : int
        Frames (or their ends) the host did not take in time (the pty's buffer was full).
    error : Exception or None
        What stopped the serving thread, if it stopped on an error.

    Raises
    ------
    ParameterError, ParameterTypeError
        For a bad argument, a real-time device.
    """

    def __init__(self, device: VirtualDevice, watchdog_ms: int = 50, max_rate_hz: int = 10000,
                 name: str | None = None, realtime: bool = True, faults=None, version: int = proto.VERSION):
        if not isinstance(device, VirtualDevice):
            raise ParameterTypeError(f"device must be a VirtualDevice, got {type(device).__name__}")
        if device.realtime:
            raise ParameterError("device must not be real-time (realtime=False): the emulator paces the samples")
        self.device, self.info = device, device.info
        self.watchdog_ms = check_int(watchdog_ms, "watchdog_ms", 1)
        self.max_rate_hz = check_int(max_rate_hz, "max_rate_hz", 1)
        self.realtime = check_bool(realtime, "realtime")
        self.version = check_int(version, "version", 1)
        self.name = device.info.name.replace(" ", "-") if name is None else name
        proto.hello_reply(self.name, self.info.n_channels, self.max_rate_hz, self.watchdog_ms)  # checks the name
        if faults is None or isinstance(faults, dict):
            faults = Faults(**(faults or {}))
        if not isinstance(faults, Faults):
            raise ParameterTypeError(f"faults must be a Faults or a dict, got {type(faults).__name__}")
        self.faults = faults
        self.bad_lines = self.samples = self.tx_dropped = 0
        self.error = None
        self._reader = proto.LineReader()
        self._sampling = self._stalled = False
        self._k = -1
        self._fds = []
        try:
            self._master, self._slave = os.openpty()
            self._fds += [self._master, self._slave]
            tty.setraw(self._slave)
            os.set_blocking(self._master, False)
            self.port = os.ttyname(self._slave)
            self._wake_r, self._wake_w = os.pipe()
            self._fds += [self._wake_r, self._wake_w]
            self._stop = threading.Event()
            self._thread = threading.Thread(target=self._serve, name=f"emulator {self.port}", daemon=True)
            self._thread.start()
        except BaseException:
            self._close_fds()
            raise

    # -- life cycle
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self) -> None:
        """Stop the serving thread and close the pseudo-terminal (safe to call twice).

        Raises
        ------
        DeviceError
            If the thread did not end within 5 s (its descriptors are closed anyway).
        """
        if not self._fds:
            return
        self._stop.set()
        try:
            os.write(self._wake_w, b"x")
        except OSError:
            pass
        self._thread.join(5.0)
        alive = self._thread.is_alive()
        self._close_fds()
        if alive:
            raise DeviceError(f"the emulator thread of {self.port} did not stop within 5 s")

    def _close_fds(self) -> None:
        for fd in self._fds:
            try:
                os.close(fd)
            except OSError:
                pass
        self._fds = []

    # -- the thread
    def _serve(self) -> None:
        try:
            while not self._stop.is_set():
                ready, _, _ = select.select([self._master, self._wake_r], [], [], self._wait())
                if self._master in ready:
                    self._receive()
                self._on_time()
        except _Disconnected:
            pass
        except Exception as exc:               # a failed simulation: the host sees a silent device
            self.error = exc
        finally:
            if self._sampling:
                self.device.stop()

    def _wait(self) -> float | None:
        """Seconds until the next thing to do (a tick, the watchdog), None for nothing."""
        if not self._sampling or self._stalled:
            return None
        now = time.perf_counter()
        due = [] if self._tripped else [self._last_u + self.watchdog_ms * 1e-3]
        if self._release:
            due.append(now)
        elif not self._lockstep:
            due.append(self._t0 + (self._k + 1) * self._dt)
        return max(0.0, min(due) - now) if due else None

    def _send(self, frame: bytes) -> None:
        if self._stalled:
            return
        try:
            if os.write(self._master, frame) < len(frame):
                self.tx_dropped += 1
        except BlockingIOError:
            self.tx_dropped += 1

    def _receive(self) -> None:
        try:
            data = os.read(self._master, 4096)
        except (BlockingIOError, InterruptedError):
            return
        if self._stalled:
            return
        dropped = self._reader.dropped
        lines = self._reader.feed(data)
        for _ in range(self._reader.dropped - dropped):
            self._bad_line()
            self._released()
        for line in lines:
            if self._sampling and self._k in self.faults.corrupt_rx and self._k not in self._corrupted:
                self._corrupted.add(self._k)
                line = _flip(line)
            self._handle(line)
            self._released()

    def _released(self) -> None:
        """In lock-step, take the sample a line released before the next line is handled."""
        if self._sampling and self._release and not self._stalled:
            self._take_sample()

    def _handle(self, line: bytes) -> None:
        try:
            fields = proto.decode(line)
            handler = {"H": self._on_hello, "S": self._on_start, "U": self._on_output, "X": self._on_stop}.get(
                fields[0])
            if handler is None:
                self._send(proto.error_frame("C"))
            else:
                handler(fields)
        except proto.FrameError:
            self._bad_line()

    def _bad_line(self) -> None:
        self.bad_lines += 1
        if self._sampling:
            self._bad_since = True
            self._release = self._release or self._lockstep

    # -- commands
    def _on_hello(self, fields) -> None:
        if proto.parse_hello_request(fields) != self.version:
            self._send(proto.error_frame("V"))
        else:
            self._send(proto.hello_reply(self.name, self.info.n_channels, self.max_rate_hz, self.watchdog_ms,
                                         self.version))

    def _on_start(self, fields) -> None:
        period_us, lockstep = proto.parse_start(fields)
        if period_us * self.max_rate_hz < 1e6 or period_us * 1e-6 < self.info.min_period * (1 - 1e-9):
            self._send(proto.error_frame("P"))
            return
        if self._sampling:
            self.device.stop()
        self._dt, self._period_us = period_us * 1e-6, period_us
        self.device.start(self._dt)
        self._lockstep = lockstep or not self.realtime
        self._sampling, self._stalled, self._tripped = True, False, False
        self._k, self._answered, self._bad_since, self._release = -1, False, False, False
        self._corrupted = set()
        self._t0 = self._last_u = time.perf_counter()
        self._take_sample()

    def _on_output(self, fields) -> None:
        k, duty = proto.parse_output(fields)
        if not self._sampling:
            self._send(proto.error_frame("S"))
            return
        current = k == self._k
        if abs(duty) > FULL_SCALE:
            self._send(proto.error_frame("D"))        # the output is unchanged
        elif not self._tripped:
            self.device.write(self.info.output(duty))
            self._last_u = time.perf_counter()
            self._answered = self._answered or current
        else:
            self._answered = self._answered or current     # latched at zero until X or S
        self._release = self._release or (self._lockstep and current)

    def _on_stop(self, fields) -> None:
        proto.parse_stop(fields)
        if self._sampling:
            self.device.stop()
            self._sampling = False
        self._send(proto.stopped_frame(self._k))

    # -- sampling
    def _on_time(self) -> None:
        if not self._sampling or self._stalled:
            return
        now = time.perf_counter()
        if not self._tripped and now - self._last_u >= self.watchdog_ms * 1e-3:
            self._tripped = True
            self.device.write(0.0)
            self._release = self._release or self._lockstep
        if self._release or (not self._lockstep and now >= self._t0 + (self._k + 1) * self._dt):
            self._take_sample()

    def _take_sample(self) -> None:
        taken = time.perf_counter()
        s = self.device.read()
        k = self._k = s.k
        self.samples += 1
        flags = set(s.flags & {"limit"})
        if self._tripped:
            flags.add("watchdog")
        if k > 0 and not self._answered:
            flags.add("late")
        if self._bad_since:
            flags.add("bad_frame")
        self._answered = self._bad_since = self._release = False
        t_us = k * self._period_us if self._lockstep else round((taken - self._t0) * 1e6)
        frame = proto.sample_frame(k % 2 ** 32, t_us % 2 ** 32, s.counts, flags)
        f = self.faults
        if k == f.disconnect_at:
            self._close_fds_from_thread()
            raise _Disconnected
        if f.stall_from is not None and k >= f.stall_from:
            self._stalled = True
            return
        if k in f.drop_y or k in f.corrupt_y:
            self._release = self._lockstep          # the host cannot answer a sample it did not get
            if k in f.drop_y:
                return
            frame = _flip(frame)
        self._send(frame)

    def _close_fds_from_thread(self) -> None:
        """Close the pseudo-terminal (both sides the emulator holds): the host's port hangs up."""
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
            self._fds.remove(fd)


def serve(bench: str = "two-mass", realtime: bool = True, watchdog_ms: int = 50, stop=None, out=print) -> None:
    """Serve a virtual bench on a pseudo-terminal until Ctrl-C (``python -m workbook emulate``).

    Parameters
    ----------
    bench : {"two-mass", "linear-axis"}
        The virtual bench (:func:`~workbook.lab.virtual.two_mass_bench`,
        :func:`~workbook.lab.virtual.linear_axis_bench`).
    realtime : bool
        Serve in real time (False: every ``S`` in lock-step, as fast as the host answers).
    watchdog_ms : int
        The watchdog's time (ms).
    stop : threading.Event, optional
        Serve until it is set (default: until Ctrl-C).
    out : callable
        Receives the messages (default ``print``): the port first.

    Raises
    ------
    ParameterError
        For an unknown bench.
    """
    from .virtual import linear_axis_bench, two_mass_bench
    check_choice(bench, ("two-mass", "linear-axis"), "bench")
    device = two_mass_bench() if bench == "two-mass" else linear_axis_bench()
    stop = threading.Event() if stop is None else stop
    with Emulator(device, watchdog_ms=watchdog_ms, realtime=realtime) as emu:
        out(f"{device.info.name} on {emu.port} (protocol version {proto.VERSION}, "
            f"{'real time' if realtime else 'lock-step'}, watchdog {watchdog_ms} ms); Ctrl-C ends")
        try:
            while not stop.wait(0.2):
                if emu.error is not None:
                    raise DeviceError(f"the emulator stopped: {emu.error}") from emu.error
        except KeyboardInterrupt:
            out("emulator stopped")
