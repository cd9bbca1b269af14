"""SerialDevice driven through the Emulator on a pseudo-terminal: handshake, runs, faults, watchdog, clean-up.

The long runs are in lock-step (the same samples on any machine) and are
compared with the same loop written directly to a fresh virtual bench: fed
the quantised outputs (``info.output(info.duty(u))``) the direct run must give
the same counts exactly; fed the exact outputs it may differ by what the
quantisation errors can move the encoders (a bound derived below).
"""
import dataclasses
import os
import select
import sys
import threading

import numpy as np
import pytest
from scipy.linalg import expm

pytest.importorskip("serial")

from workbook.core.errors import ParameterError, ParameterTypeError  # noqa: E402
from workbook.lab import protocol as proto  # noqa: E402
from workbook.lab.device import DeviceError, DeviceInfo  # noqa: E402
from workbook.lab.emulator import Emulator, Faults, serve  # noqa: E402
from workbook.lab.serial_device import SerialDevice  # noqa: E402
from workbook.lab.virtual import linear_axis_bench, two_mass_bench  # noqa: E402

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs pseudo-terminals (POSIX)")


# -- fixtures and helpers
@pytest.fixture
def emulator():
    """Make emulators (``emulator(device, **kwargs)``); every one is closed at the end of the test."""
    made = []

    def make(device=None, **kwargs):
        kwargs.setdefault("watchdog_ms", 5000)      # lock-step runs must not trip on a loaded machine
        emu = Emulator(two_mass_bench() if device is None else device, **kwargs)
        made.append(emu)
        return emu
    yield make
    for emu in made:
        emu.close()


def spy_inputs(device):
    """Record ``{sample index: input}`` of every plant step the device takes (the plant's own input)."""
    inputs = {}
    step = device.plant.step

    def spy(t, x, u, dt):
        inputs[round(t / dt)] = u
        return step(t, x, u, dt)
    device.plant.step = spy
    return inputs


def quantised(info, u):
    """The output the device applies for ``u``: the duty's."""
    return info.output(info.duty(u))


def serial_run(emu, info, dt, n, law, timeout=5.0):
    """Lock-step loop on the emulator: ``law(sample) -> u`` written for every sample read up to k = n - 1."""
    with SerialDevice(emu.port, info) as dev:
        dev.start(dt, lockstep=True)
        samples = []
        while not samples or samples[-1].k < n - 1:
            s = dev.read(timeout)
            samples.append(s)
            dev.write(law(s))
        dev.stop()
        counters = dev.bad_lines, dev.lost_samples, dev.stop_ack
    return samples, counters


def direct_run(device, dt, n, law, quantise=True, skip=()):
    """The same loop on a virtual device; no write at the samples in ``skip`` (the output is held)."""
    device.start(dt)
    counts = []
    for _ in range(n):
        s = device.read()
        counts.append(s.counts)
        u = law(s)
        if s.k not in skip:
            device.write(quantised(device.info, u) if quantise else u)
    device.stop()
    return np.array(counts)


def quantisation_bound(errors, response, resolution):
    """Largest count difference the output errors can explain: ``floor(max_n sum_k |e_k| |h(n - k)| / res) + 1``.

    ``response[j]`` bounds the position ``j`` samples after a unit input held over one
    sample; the ``+ 1``: two positions closer than one count can still floor to
    neighbouring counts.
    """
    e = np.abs(np.asarray(errors))
    worst = max(np.dot(e[:n + 1], response[n::-1]) for n in range(len(e)))
    return int(np.floor(worst / resolution)) + 1


@pytest.fixture(scope="module")
def lp_profile():
    from workbook.partII import load_two_mass, min_time
    return min_time(load_two_mass(), T=0.005).u


# -- handshake and set-up
def test_handshake(emulator):
    emu = emulator(max_rate_hz=2000, name="bench-7")
    dev = SerialDevice(emu.port, two_mass_bench().info, timeout=2.0)
    try:
        assert dev.hello == proto.Hello(1, "bench-7", 2, 2000, 5000)
        dev.stop()                                   # before start: nothing to do
        with pytest.raises(DeviceError, match="before start"):
            dev.read()
        with pytest.raises(DeviceError, match="before a sample"):
            dev.write(0.0)
    finally:
        dev.close()
        dev.close()                                  # twice is fine


def test_version_mismatch_is_refused(emulator):
    emu = emulator(version=2)
    with pytest.raises(DeviceError, match="does not speak protocol version 1"):
        SerialDevice(emu.port, two_mass_bench().info)


def test_encoder_count_mismatch_is_refused(emulator):
    emu = emulator()
    one = DeviceInfo("one encoder", ("theta1",), ("rad",), (1e-3,), 0.0038)
    with pytest.raises(DeviceError, match="has 2 encoders.*1 channels"):
        SerialDevice(emu.port, one)


class Responder:
    """A scripted device on a pseudo-terminal: answers a host's ``H`` with ``reply`` (None: never)."""

    def __init__(self, reply):
        self.master, self.slave = os.openpty()
        self.port = os.ttyname(self.slave)
        self.reply, self.done = reply, threading.Event()
        self.thread = threading.Thread(target=self._run)
        self.thread.start()

    def _run(self):
        seen = b""
        while not self.done.is_set():
            if select.select([self.master], [], [], 0.02)[0]:
                seen += os.read(self.master, 1024)
                if self.reply and proto.hello() in seen:
                    os.write(self.master, self.reply)
                    seen = b""

    def close(self):
        self.done.set()
        self.thread.join(2.0)
        os.close(self.master)
        os.close(self.slave)


@pytest.mark.parametrize("reply, match", [
    (proto.hello_reply("fake", 2, 1000, 50, version=2), "speaks protocol version 2"),
    (proto.encode("H", 1, "fake"), "bad handshake answer"),
    (None, "no handshake answer"),
])
def test_bad_handshake_answers(reply, match):
    r = Responder(reply)
    try:
        with pytest.raises(DeviceError, match=match):
            SerialDevice(r.port, two_mass_bench().info, timeout=0.3)
    finally:
        r.close()


def test_missing_pyserial_says_how_to_install(monkeypatch, emulator):
    monkeypatch.setitem(sys.modules, "serial", None)          # import serial -> ImportError
    with pytest.raises(DeviceError, match="pip install pyserial"):
        SerialDevice(emulator().port, two_mass_bench().info)


def test_bad_arguments(tmp_path, emulator):
    info = two_mass_bench().info
    with pytest.raises(DeviceError, match="cannot open"):
        SerialDevice(str(tmp_path / "no-such-port"), info)
    with pytest.raises(ParameterTypeError):
        SerialDevice(emulator().port, "not an info")
    with pytest.raises(ParameterError):
        Emulator(two_mass_bench(realtime=True))
    with pytest.raises(ParameterTypeError):
        Faults(drop_y=3)
    with pytest.raises(ParameterError):
        Faults(stall_from=-1)


def test_start_refuses_periods_the_device_cannot_serve(emulator):
    emu = emulator(max_rate_hz=1000)
    with SerialDevice(emu.port, two_mass_bench().info) as dev:
        with pytest.raises(ParameterError, match="1000 Hz"):
            dev.start(0.0005)
        with pytest.raises(ParameterError, match="whole number of microseconds"):
            dev.start(0.0012345678)
        with pytest.raises(ParameterError, match="min_period|>= 0.0001"):
            dev.start(1e-5)


# -- the emulator's answers, frame by frame
class Raw:
    """The host side of the pty without SerialDevice: send lines, read decoded frames."""

    def __init__(self, port):
        import serial
        self.port = serial.Serial(port, timeout=0.02)
        self.reader = proto.LineReader()
        self.lines = []

    def send(self, raw):
        self.port.write(raw)

    def frame(self, timeout=2.0):
        for _ in range(int(timeout / 0.02)):
            if self.lines:
                return proto.decode(self.lines.pop(0))
            self.lines += self.reader.feed(self.port.read(max(1, self.port.in_waiting)))
        raise AssertionError("no frame")


def test_emulator_answers_every_command(emulator):
    emu = emulator(max_rate_hz=10000)
    raw = Raw(emu.port)
    try:
        raw.send(proto.hello())
        assert proto.parse_hello(raw.frame()) == proto.Hello(1, "virtual-two-mass-testbed", 2, 10000, 5000)
        raw.send(proto.encode("Q", 1))
        assert raw.frame() == ("E", "C")                         # unknown command
        raw.send(proto.output_frame(0, 5))
        assert raw.frame() == ("E", "S")                         # not sampling
        raw.send(proto.start_frame(50))
        assert raw.frame() == ("E", "P")                         # below 1e6 / max_rate_hz
        raw.send(proto.start_frame(5000, lockstep=True))
        assert proto.parse_sample(raw.frame(), 2) == (0, 0, (0, 0), frozenset())
        raw.send(proto.encode("U", 0, 40000))
        assert raw.frame() == ("E", "D")                         # out of range: refused, output unchanged
        assert proto.parse_sample(raw.frame(), 2) == (1, 5000, (0, 0), {"late"})
        raw.send(b"U 1 7*00\n")                                  # bad CRC: dropped, counted
        assert proto.parse_sample(raw.frame(), 2) == (2, 10000, (0, 0), {"late", "bad_frame"})
        raw.send(b"U 2 " + b"9" * 70 + b"\n")                    # over-long: dropped, counted
        assert proto.parse_sample(raw.frame(), 2)[3] == {"late", "bad_frame"}
        raw.send(proto.output_frame(3, 0))
        assert proto.parse_sample(raw.frame(), 2) == (4, 20000, (0, 0), frozenset())
        raw.send(proto.stop_frame())
        assert raw.frame() == ("X", "4")
        raw.send(proto.stop_frame())
        assert raw.frame() == ("X", "4")                         # twice is fine
        assert emu.bad_lines == 2 and emu.tx_dropped == 0           # the host took every frame
    finally:
        raw.port.close()


# -- full runs, compared with the direct runs
def test_lp_playback_in_lockstep_matches_the_direct_run(emulator, lp_profile):
    from workbook.partII import load_two_mass
    from workbook.partII.experiments.testbed import ENCODER_RESOLUTION
    dt, n = 0.005, len(lp_profile) + 100                      # the profile, then 0.5 s at rest
    law = lambda s: float(lp_profile[s.k]) if s.k < len(lp_profile) else 0.0  # noqa: E731
    samples, (bad, lost, ack) = serial_run(emulator(two_mass_bench()), two_mass_bench().info, dt, n, law)
    counts = np.array([s.counts for s in samples])
    assert [s.k for s in samples] == list(range(n)) and (bad, lost, ack) == (0, 0, n)   # U n-1 released sample n
    assert all(not s.flags for s in samples)
    assert np.array_equal(counts, direct_run(two_mass_bench(), dt, n, law))        # quantised: exact
    exact = direct_run(two_mass_bench(), dt, n, law, quantise=False)
    # the bound: the output errors through the frictionless two-mass model (exact while mass 1 slides
    # one way, as the LP's profile keeps it; the stuck rest only freezes differences)
    p, info = load_two_mass(), two_mass_bench().info
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-p.k / p.J1, p.k / p.J1, 0, 0], [p.k / p.J2, -p.k / p.J2, 0, 0]])
    M = expm(np.block([[A, np.array([[0], [0], [1 / p.J1], [0]])], [np.zeros((1, 5))]]) * dt)
    h, x = [], M[:4, 4].copy()
    for _ in range(n):
        h.append(np.abs(x[:2]).max())
        x = M[:4, :4] @ x
    bound = quantisation_bound([quantised(info, law(s)) - law(s) for s in samples], np.array(h),
                               ENCODER_RESOLUTION)
    assert bound == 1                                        # < 1 count: floors may differ by one
    assert np.abs(counts - exact).max() <= bound
    assert counts[-1, 0] > 1000                              # it did move (x_f = 1 rad is ~1300 counts)


def test_impulse_law_in_lockstep_matches_the_direct_run(emulator):
    from workbook.partI import PulseModulatedController, draw_runs, load_linear_axis
    base = load_linear_axis()
    params, run = dataclasses.replace(base, dt=0.001), draw_runs(base, 1, seed=0)[0]
    dt, n = 0.001, 400

    def make_law():
        ctrl = PulseModulatedController(params, v_init=run.v0)
        outputs = []

        def law(s):
            outputs.append(ctrl(s.t, [s.positions[0]]))
            return outputs[-1]
        return law, ctrl, outputs
    law, ctrl, u_serial = make_law()
    samples, (bad, lost, _) = serial_run(emulator(linear_axis_bench()), linear_axis_bench().info, dt, n, law)
    counts = np.array([s.counts for s in samples])
    assert (bad, lost, len(samples)) == (0, 0, n)
    law_q, ctrl_q, u_q = make_law()
    assert np.array_equal(counts, direct_run(linear_axis_bench(), dt, n, law_q))    # quantised: exact
    assert u_serial == u_q and len(ctrl.events) == len(ctrl_q.events) >= 1
    law_x, _, u_x = make_law()
    exact = direct_run(linear_axis_bench(), dt, n, law_x, quantise=False)
    info = linear_axis_bench().info
    assert u_x == u_serial        # same decisions: the difference is the output errors' open-loop effect
    # free motor side (inertia share motor_share in the backlash gap), damping ignored:
    # a unit input held one sample moves it at most gain / share * dt^2 (j + 1/2) after j samples
    h = base.gain / base.motor_share * dt ** 2 * (np.arange(n) + 0.5)
    bound = quantisation_bound([quantised(info, u) - u for u in u_serial], h, base.resolution)
    assert np.abs(counts - exact).max() <= bound <= 3
    assert np.count_nonzero(u_serial) >= 2 and abs(counts[-1, 0] - counts[0, 0]) > 100


# -- faults
def lp_law(lp_profile):
    return lambda s: float(lp_profile[s.k]) if s.k < len(lp_profile) else 0.0


@pytest.mark.parametrize("fault, bad_lines", [("drop_y", 0), ("corrupt_y", 1)])
def test_lost_sample_frame_is_a_gap_and_the_run_continues(emulator, lp_profile, fault, bad_lines):
    law, n, lost_k = lp_law(lp_profile), 60, 20
    emu = emulator(two_mass_bench(), faults={fault: {lost_k}})
    samples, (bad, lost, _) = serial_run(emu, two_mass_bench().info, 0.005, n, law)
    ks = [s.k for s in samples]
    assert ks == [k for k in range(n) if k != lost_k]
    assert (bad, lost) == (bad_lines, 1)
    assert samples[lost_k].flags == {"late"}                    # sample 21: no U 20 came, output held
    expected = np.delete(direct_run(two_mass_bench(), 0.005, n, law, skip={lost_k}), lost_k, axis=0)
    assert np.array_equal(np.array([s.counts for s in samples]), expected)


def test_corrupted_output_frame_is_dropped_and_the_output_held(emulator, lp_profile):
    law, n, k_bad = lp_law(lp_profile), 40, 20
    device = two_mass_bench()
    inputs = spy_inputs(device)
    emu = emulator(device, faults=Faults(corrupt_rx={k_bad}))
    samples, (bad, lost, _) = serial_run(emu, device.info, 0.005, n, law)
    emu.close()
    assert (bad, lost, emu.bad_lines) == (0, 0, 1)
    assert samples[k_bad + 1].flags == {"bad_frame", "late"}
    assert all(not s.flags for s in samples if s.k != k_bad + 1)
    info = device.info
    assert inputs[k_bad] == quantised(info, law(samples[k_bad - 1])) != quantised(info, law(samples[k_bad]))
    assert inputs[k_bad + 1] == quantised(info, law(samples[k_bad + 1]))
    expected = direct_run(two_mass_bench(), 0.005, n, law, skip={k_bad})
    assert np.array_equal(np.array([s.counts for s in samples]), expected)


def test_stalled_device_times_out(emulator):
    emu = emulator(faults={"stall_from": 10})
    with SerialDevice(emu.port, two_mass_bench().info) as dev:
        dev.start(0.005, lockstep=True)
        for k in range(10):
            assert dev.read(2.0).k == k
            dev.write(0.0)
        with pytest.raises(DeviceError, match=r"no valid sample .*expected sample 10\)"):
            dev.read(0.2)
        dev.stop()
        assert dev.stop_ack is None                              # no answer, and no hang
    assert emu.error is None


def test_disconnect_mid_run_raises(emulator):
    emu = emulator(faults={"disconnect_at": 10})
    with SerialDevice(emu.port, two_mass_bench().info) as dev:
        dev.start(0.005, lockstep=True)
        for k in range(10):
            assert dev.read(2.0).k == k
            dev.write(0.0)
        with pytest.raises(DeviceError, match="failed"):       # the port's error, not the 30 s timeout
            dev.read(30.0)
        dev.stop()
        with pytest.raises(DeviceError):
            dev.write(0.0)
    assert emu.error is None


def test_watchdog_in_real_time(emulator):
    device = two_mass_bench()
    inputs = spy_inputs(device)
    emu = emulator(device, watchdog_ms=200)
    u = 0.5 * device.info.u_max
    with SerialDevice(emu.port, device.info) as dev:
        dev.start(0.01)
        answered = []
        for _ in range(3):                                       # answer three samples, then go silent
            answered.append(dev.read())
            dev.write(u)
        later = [dev.read()]
        while "watchdog" not in later[-1].flags and len(later) < 100:
            later.append(dev.read())
        later += [dev.read() for _ in range(3)]
    emu.close()
    first = next(s for s in later if "watchdog" in s.flags)
    assert all("watchdog" in s.flags for s in later if s.k >= first.k)
    assert first.t - answered[-1].t >= 0.2 - 1e-6               # not before watchdog_ms without a U
    assert [s.k for s in answered + later] == list(range(len(answered) + len(later)))
    assert all(inputs[k] == 0.0 for k in inputs if k >= first.k - 1)        # the plant's input: zero
    assert inputs[first.k - 2] == quantised(device.info, u)                  # held until the trip


def test_watchdog_in_lockstep_trips_for_a_stalled_host(emulator, lp_profile):
    law, device = lp_law(lp_profile), two_mass_bench()
    inputs = spy_inputs(device)
    emu = emulator(device, watchdog_ms=300)
    with SerialDevice(emu.port, device.info) as dev:
        dev.start(0.005, lockstep=True)
        for _ in range(5):
            s = dev.read(2.0)
            dev.write(law(s))
        stalled = dev.read(2.0)                                  # no U 5: only the watchdog releases sample 6
        after = []
        for _ in range(3):
            after.append(dev.read(2.0))
            dev.write(law(after[-1]))
    emu.close()
    assert (s.k, stalled.k, stalled.flags) == (4, 5, frozenset())
    assert after[0].k == 6 and after[0].flags == {"watchdog", "late"}
    assert all(s.flags == {"watchdog"} for s in after[1:])        # latched, although U arrive again
    assert inputs[4] == quantised(device.info, law(s)) != 0
    assert all(inputs[k] == 0.0 for k in (5, 6, 7))


def test_a_refused_start_is_reported_by_read(emulator):
    fast = dataclasses.replace(two_mass_bench().info, min_period=1e-5)   # the host thinks 50 us is fine
    emu = emulator(max_rate_hz=100000)
    with SerialDevice(emu.port, fast) as dev:
        dev.start(5e-5)
        with pytest.raises(DeviceError, match="E P .period refused"):
            dev.read(2.0)


def test_real_time_samples_are_paced_and_consecutive(emulator):
    emu = emulator(watchdog_ms=1000)
    with SerialDevice(emu.port, two_mass_bench().info) as dev:
        dev.start(0.002)
        samples = []
        for _ in range(20):
            samples.append(dev.read())
            dev.write(0.0)
        assert dev.last_receive_time is not None
    assert [s.k for s in samples] == list(range(20))
    assert all(b.t >= a.t for a, b in zip(samples, samples[1:]))
    assert all(s.t >= s.k * 0.002 - 1e-6 for s in samples)      # paced by the clock, never ahead of it
    assert not any("watchdog" in s.flags for s in samples)


# -- clean-up and serve
def fds():
    return set(os.listdir("/proc/self/fd")) if os.path.isdir("/proc/self/fd") else None


def test_no_thread_or_descriptor_left_behind():
    threads, before = threading.active_count(), fds()
    with Emulator(two_mass_bench(), faults={"disconnect_at": 3}) as emu:
        with SerialDevice(emu.port, two_mass_bench().info) as dev:
            dev.start(0.005, lockstep=True)
            with pytest.raises(DeviceError):
                for _ in range(10):
                    dev.read(2.0)
                    dev.write(0.0)
    with Emulator(two_mass_bench()) as emu:
        with SerialDevice(emu.port, two_mass_bench().info) as dev:
            dev.start(0.005)
            dev.read()
    assert threading.active_count() == threads
    assert fds() == before


def test_serve_prints_the_port_and_stops():
    stop, said = threading.Event(), []
    ready = threading.Event()

    def out(message):
        said.append(message)
        ready.set()
    thread = threading.Thread(target=serve, kwargs=dict(bench="linear-axis", realtime=False, stop=stop, out=out))
    thread.start()
    try:
        assert ready.wait(10.0)
        port = said[0].split(" on ")[1].split(" ")[0]
        with SerialDevice(port, linear_axis_bench().info) as dev:
            assert dev.hello.name == "virtual-linear-axis"
            dev.start(0.001)                                     # realtime=False: served in lock-step
            assert dev.read(2.0).k == 0
            dev.write(0.0)
            assert dev.read(2.0).t == pytest.approx(0.001)
    finally:
        stop.set()
        thread.join(10.0)
    assert not thread.is_alive() and "lock-step" in said[0]
    with pytest.raises(ParameterError):
        serve(bench="three-mass")
