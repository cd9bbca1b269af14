"""A board speaking the line protocol of :mod:`workbook.lab.protocol` over a serial port.

:class:`SerialDevice` is the host side of the protocol behind the
:class:`~workbook.lab.device.Device` interface: the constructor opens the port
(a device path, ``COM3``, or any pyserial URL such as ``socket://host:port``)
and shakes hands (``X`` first, stopping a board an earlier host left sampling,
then ``H 1``: the device must speak version 1 and have as many encoders as the
:class:`~workbook.lab.device.DeviceInfo` has channels);
:meth:`~SerialDevice.start` sends ``S``, :meth:`~SerialDevice.read` returns the
next valid ``Y`` frame, :meth:`~SerialDevice.write` answers it with ``U``,
:meth:`~SerialDevice.stop` sends ``X``. Lines that fail to decode are dropped
and counted (``bad_lines``), gaps in the sample index are counted
(``lost_samples``); nothing waits without a timeout.

pyserial is imported when a port is opened (``pip install pyserial``).
"""
from __future__ import annotations

import time
from collections import deque

from ..core.errors import ParameterError, ParameterTypeError
from ..core.validate import check_bool, check_positive
from . import protocol as proto
from .device import Device, DeviceError, DeviceInfo, Sample

__all__ = ["SerialDevice"]

#: Longest wait (s) for the device's ``X <k>`` after a stop.
STOP_WAIT = 0.25
#: Granularity (s) of the waits on the port (a read returns as soon as bytes arrive).
POLL = 0.02


def _open_port(port: str, baudrate: int, write_timeout: float):
    """The pyserial port ``port`` (a path or a pyserial URL), opened."""
    try:
        import serial
    except ImportError as exc:
        raise DeviceError("SerialDevice needs pyserial, which is not installed: pip install pyserial") from exc
    try:
        return serial.serial_for_url(port, baudrate=baudrate, timeout=POLL, write_timeout=write_timeout)
    except (serial.SerialException, OSError, ValueError) as exc:
        raise DeviceError(f"cannot open the serial port {port!r}: {exc}") from exc


class SerialDevice(Device):
    """A bench on a serial port (a board, or :class:`~workbook.lab.emulator.Emulator`'s pseudo-terminal).

    Parameters
    ----------
    port : str
        Device path (``/dev/ttyACM0``, ``COM3``) or pyserial URL.
    info : DeviceInfo
        The bench: channels, encoder resolutions, ``u_max`` (the board knows only counts and duties).
    baudrate : int
        Line speed of a UART (ignored by USB CDC ports and pseudo-terminals).
    timeout : float
        Longest wait (s) for the handshake's answer, and for a write to be accepted.

    Attributes
    ----------
    hello : Hello
        The device's handshake answer (name, encoders, max rate, watchdog).
    bad_lines : int
        Received lines dropped since :meth:`start` (too long, malformed, bad CRC, unexpected).
    lost_samples : int
        Samples missing from the sequence ``k = 0, 1, ...`` since :meth:`start`.
    last_receive_time : float or None
        ``time.perf_counter()`` when the last sample returned by :meth:`read` was received.
    stop_ack : int or None
        ``k_last`` of the device's answer to the last :meth:`stop` (None: no answer in time).

    Raises
    ------
    DeviceError
        If pyserial is missing, the port cannot be opened, or the handshake fails
        (no answer, another protocol version, another number of encoders).
    """

    def __init__(self, port: str, info: DeviceInfo, baudrate: int = 115200, timeout: float = 1.0):
        if not isinstance(port, str) or not port:
            raise ParameterTypeError(f"port must be a device path or a pyserial URL (str), got {port!r}")
        if not isinstance(info, DeviceInfo):
            raise ParameterTypeError(f"info must be a DeviceInfo, got {type(info).__name__}")
        if isinstance(baudrate, bool) or not isinstance(baudrate, int) or baudrate <= 0:
            raise ParameterError(f"baudrate must be a positive integer, got {baudrate!r}")
        self.port, self.info = port, info
        self.timeout = check_positive(timeout, "timeout")
        self._reader = proto.LineReader()
        self._lines = deque()
        self._dt = None
        self._k = None
        self._sampling = False
        self.bad_lines = self.lost_samples = 0
        self.last_receive_time = None
        self.stop_ack = None
        self._ser = _open_port(port, baudrate, self.timeout)
        try:
            self.hello = self._handshake()
        except BaseException:
            self._ser.close()
            raise

    # -- the line
    def _send(self, frame: bytes) -> None:
        try:
            self._ser.write(frame)
        except Exception as exc:            # SerialException, SerialTimeoutException, OSError
            raise DeviceError(f"writing to {self.port} failed: {exc}") from exc

    def _next_line(self, deadline: float) -> bytes | None:
        """The next received line, or None at ``deadline`` (``perf_counter`` time)."""
        while not self._lines:
            if time.perf_counter() >= deadline:
                return None
            try:
                waiting = self._ser.in_waiting
                data = self._ser.read(waiting if waiting else 1)
            except Exception as exc:        # SerialException, OSError: the port is gone
                raise DeviceError(f"reading from {self.port} failed (disconnected?): {exc}") from exc
            dropped = self._reader.dropped
            self._lines.extend(self._reader.feed(data))
            self.bad_lines += self._reader.dropped - dropped
        return self._lines.popleft()

    def _next_frame(self, deadline: float):
        """The fields of the next valid frame, or None at ``deadline``; bad lines are counted."""
        while (line := self._next_line(deadline)) is not None:
            try:
                return proto.decode(line)
            except proto.FrameError:
                self.bad_lines += 1
        return None

    def _flush(self) -> None:
        try:
            self._ser.reset_input_buffer()
        except Exception as exc:
            raise DeviceError(f"flushing {self.port} failed: {exc}") from exc
        self._lines.clear()
        self._reader.reset()

    # -- handshake
    def _handshake(self) -> proto.Hello:
        self._flush()
        self._send(proto.stop_frame() + proto.hello())      # a board left sampling is stopped first
        deadline = time.perf_counter() + self.timeout
        while (fields := self._next_frame(deadline)) is not None:
            if fields[0] == "E" and fields[1:] == ("V",):
                raise DeviceError(f"the device on {self.port} does not speak protocol version {proto.VERSION}")
            if fields[0] == "H":
                try:
                    h = proto.parse_hello(fields)
                except proto.FrameError as exc:
                    raise DeviceError(f"bad handshake answer from {self.port}: {exc}") from None
                return self._check_hello(h)
        raise DeviceError(f"no handshake answer from {self.port} within {self.timeout} s (is it the bench, "
                          "running the firmware?)")

    def _check_hello(self, h: proto.Hello) -> proto.Hello:
        if h.version != proto.VERSION:
            raise DeviceError(f"the device on {self.port} speaks protocol version {h.version}, this host "
                              f"version {proto.VERSION}")
        if h.n_enc != self.info.n_channels:
            raise DeviceError(f"the device {h.name} on {self.port} has {h.n_enc} encoders, the DeviceInfo "
                              f"{self.info.name!r} {self.info.n_channels} channels {self.info.channels}")
        return h

    # -- the interface
    def start(self, dt: float, lockstep: bool = False) -> None:
        """Start sampling every ``dt`` s (``S <period_us>``; ``S <period_us> L`` in lock-step).

        Parameters
        ----------
        dt : float
            Sample period (s), a whole number of microseconds, at least ``info.min_period``
            and ``1 / max_rate_hz`` of the device.
        lockstep : bool
            Ask for lock-step (emulator only: sample ``k + 1`` is taken after ``U k``).

        Raises
        ------
        ParameterError
            For a period the device cannot serve or that is not a whole number of µs.
        DeviceError
            If the port fails.
        """
        dt = self.check_period(dt)
        lockstep = check_bool(lockstep, "lockstep")
        period_us = round(dt * 1e6)
        if abs(period_us - dt * 1e6) > 1e-3:
            raise ParameterError(f"dt must be a whole number of microseconds (the protocol's period), got {dt}")
        if period_us * self.hello.max_rate_hz < 1e6:
            raise ParameterError(f"dt must be >= {1 / self.hello.max_rate_hz} s (the device {self.hello.name} "
                                 f"serves at most {self.hello.max_rate_hz} Hz), got {dt}")
        self._flush()
        self._send(proto.start_frame(period_us, lockstep))
        self._dt, self._k, self._t_wrap, self._t_last = dt, None, 0, 0
        self._sampling, self.lockstep = True, lockstep
        self.bad_lines = self.lost_samples = 0

    def read(self, timeout: float | None = None) -> Sample:
        """The next valid sample (a ``Y`` frame); lines that fail are dropped and counted.

        Parameters
        ----------
        timeout : float, optional
            Longest wait (s); default ``max(0.5, 50 dt)``.

        Returns
        -------
        Sample
            Counts, positions (counts x resolution), device time, flags; ``truth`` None.

        Raises
        ------
        DeviceError
            Before :meth:`start`, if no valid sample arrives within ``timeout``, if the
            device answers an error frame, or if the port fails.
        """
        if not self._sampling:
            raise DeviceError("read() before start(): call start(dt) first")
        timeout = max(0.5, 50 * self._dt) if timeout is None else check_positive(timeout, "timeout")
        deadline = time.perf_counter() + timeout
        while (fields := self._next_frame(deadline)) is not None:
            if fields[0] == "E":
                code = fields[1] if len(fields) == 2 else "?"
                raise DeviceError(f"the device on {self.port} refused a command: E {code} "
                                  f"({proto.ERRORS.get(code, 'unknown code')})")
            sample = self._sample(fields)
            if sample is not None:
                return sample
        expected = 0 if self._k is None else self._k + 1
        raise DeviceError(f"no valid sample from {self.port} within {timeout} s (expected sample {expected})")

    def _sample(self, fields) -> Sample | None:
        """The Sample of a frame, or None (counted as a bad line) if it is no new ``Y`` frame."""
        try:
            k, t_us, counts, flags = proto.parse_sample(fields, self.info.n_channels)
        except proto.FrameError:
            self.bad_lines += 1
            return None
        if self._k is not None and k <= self._k:         # repeated or out of order
            self.bad_lines += 1
            return None
        self.lost_samples += k - (0 if self._k is None else self._k + 1)
        if t_us < self._t_last:                         # the device's 32-bit microseconds wrapped
            self._t_wrap += 2 ** 32
        self._t_last = t_us
        self._k = k
        self.last_receive_time = time.perf_counter()
        return Sample(k, (t_us + self._t_wrap) * 1e-6, counts, self.info.positions(counts), flags)

    def write(self, u: float) -> None:
        """Send ``U <k> <duty>`` for the last sample read, ``duty = info.duty(u)``.

        Parameters
        ----------
        u : float
            The output (N m), ``|u| <= info.u_max``.

        Raises
        ------
        ParameterError
            If ``|u| > info.u_max`` (refused, never clipped).
        DeviceError
            Before the first :meth:`read` after :meth:`start`, or if the port fails.
        """
        if not self._sampling or self._k is None:
            raise DeviceError("write() before a sample was read: call start(dt) and read() first")
        self._send(proto.output_frame(self._k, self.info.duty(u)))

    def stop(self) -> None:
        """Send ``X`` and wait up to :data:`STOP_WAIT` s for ``X <k>``; never raises for a dead port.

        Safe to call twice and before :meth:`start` (then nothing is sent). The device's
        answer is kept in ``stop_ack`` (None if it did not come).
        """
        if not self._sampling:
            return
        self._sampling = False
        self.stop_ack = None
        try:
            self._send(proto.stop_frame())
            deadline = time.perf_counter() + STOP_WAIT
            while (fields := self._next_frame(deadline)) is not None:
                if fields[0] == "X" and len(fields) == 2:
                    self.stop_ack = proto.parse_stopped(fields)
                    return
        except DeviceError:                  # the port is gone: nothing more to tell the device
            return

    def close(self) -> None:
        """Stop, then close the port (safe to call twice)."""
        try:
            self.stop()
        finally:
            self._ser.close()
