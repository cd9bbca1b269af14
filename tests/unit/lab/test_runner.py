"""The device interface, the virtual benches, the loop runner and its controllers, each against a second path:
the exact simulator of the whole profile, the package's sampled-data loop, hand-made timing records."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.core.sampled import simulate_sampled
from workbook.lab import (Device, DeviceError, DeviceInfo, ImpulseLaw, LabRun, PDPosition, ProfilePlayback,
                          PulseCorrection, Sample, Sequence, linear_axis_bench, run, two_mass_bench)
from workbook.partI import PulseModulatedController, draw_runs, load_linear_axis
from workbook.partII import load_two_mass, simulate_stickslip, write_profile_csv


@pytest.fixture(scope="module")
def two_mass():
    return load_two_mass()


@pytest.fixture(scope="module")
def profile(two_mass):
    from workbook.partII import min_time
    r = min_time(two_mass, T=0.005)
    return r.u, r.T


def test_lp_playback_follows_the_exact_simulation_of_the_whole_profile(two_mass, profile):
    """Sample by sample through the runner = the event-driven simulation of the profile in one piece."""
    u, T = profile
    lab = run(two_mass_bench(two_mass), ProfilePlayback(u, T, tail=0.2), T, 5.0)
    assert lab.stop_reason == "done" and lab.n == len(u) + int(round(0.2 / T))
    assert np.array_equal(lab.u[:len(u)], u) and not lab.u[len(u):].any()
    sim = simulate_stickslip(two_mass.plant(), lab.u, T)
    x = sim.evaluate(lab.t)
    assert np.abs(lab.truth - x).max() < 1e-9
    q = lab.resolution[0]
    assert np.array_equal(lab.y, q * np.floor(x[:2] / q + 1e-9))           # an incremental encoder: floor
    assert abs(lab.truth[0, len(u)] - two_mass.x_f) < 1e-6                 # the profile lands


def test_impulse_law_on_the_axis_equals_the_package_sampled_loop():
    """The runner on the virtual axis vs core.sampled's loop with the same encoder (floor to a count)."""
    p = dataclasses.replace(load_linear_axis(), dt=0.001)
    r0 = draw_runs(p, 1, seed=0)[0]
    lab = run(linear_axis_bench(p, r0, x0=-0.2), ImpulseLaw(p, r0.v0), p.dt, 0.3)
    ctrl, q = PulseModulatedController(p, r0.v0), p.resolution
    plant = r0.plant(p)
    ref = simulate_sampled(plant, lambda t, x: ctrl(t, (q * math.floor(x[0] / q + 1e-9),)),
                           plant.start_state(-0.2, r0.v0), 0.3, p.dt)
    assert np.count_nonzero(lab.u) >= 2                                     # the law fired pulses
    assert np.array_equal(lab.u, ref.u[:lab.n])
    assert np.allclose(lab.truth, ref.x[:, :lab.n], rtol=0, atol=1e-12)


def test_pulse_correction_after_the_profile_on_a_bench_with_more_friction(two_mass, profile):
    """On a bench with 10 % more Coulomb friction the profile stops 0.19 rad short; the correction,
    knowing only the nominal parameters and the device's readings, brings mass 1 into its band."""
    u, T = profile
    bench = dataclasses.replace(two_mass, fc=1.1 * two_mass.fc, fs=max(two_mass.fs, 1.1 * two_mass.fc))
    open_loop = run(two_mass_bench(bench), ProfilePlayback(u, T, tail=1.0), T, 5.0)
    assert open_loop.y[0, -1] - two_mass.x_f < -0.1
    corr = PulseCorrection(two_mass, T)
    seq = Sequence(ProfilePlayback(u, T), corr)
    lab = run(two_mass_bench(bench), seq, T, 5.0)
    assert lab.stop_reason == "done" and seq.index == 1 and corr.loop.status == "in band"
    assert len(corr.pulses) >= 1 and abs(lab.y[0, -1] - two_mass.x_f) <= corr.feedback.band
    k = len(u) + 5
    assert corr.loop.measure(lab.y[:, k]) == (lab.y[0, k], lab.y[1, k])     # the readings, not re-floored


class _Scripted(Device):
    """A device that replays given samples (for the runner's stops)."""

    def __init__(self, samples, fail_at=None):
        self.info = DeviceInfo("scripted", ("a",), ("mm",), (0.001,), 1.0)
        self.samples, self.fail_at, self.written, self.stopped = list(samples), fail_at, [], 0

    def start(self, dt):
        self.i = 0

    def read(self, timeout=None):
        if self.i == self.fail_at:
            raise DeviceError("port vanished")
        s = self.samples[self.i]
        self.i += 1
        return s

    def write(self, u):
        self.info.duty(u)
        self.written.append(u)

    def stop(self):
        self.stopped += 1
        self.written.append(0.0)


def _samples(n, flags_at=None, flag=None, pos=None):
    out = []
    for k in range(n):
        f = frozenset({flag}) if k == flags_at else frozenset()
        c = int(round((pos[k] if pos is not None else 0.0) / 0.001))
        out.append(Sample(k, 0.01 * k, (c,), np.array([c * 0.001]), f))
    return out


@pytest.mark.parametrize("flag, reason", [("watchdog", "watchdog"), ("limit", "limit switch")])
def test_device_faults_stop_the_run_with_zero_output(flag, reason):
    dev = _Scripted(_samples(10, flags_at=4, flag=flag))
    lab = run(dev, lambda t, y: 0.5, 0.01, 0.1)
    assert lab.stop_reason == reason and lab.n == 5 and lab.u[-1] == 0.0
    assert dev.stopped == 1 and dev.written[-1] == 0.0


def test_position_limit_interrupt_device_error_and_budget():
    pos = np.linspace(0, 1, 20)
    lab = run(_Scripted(_samples(20, pos=pos)), lambda t, y: 0.1, 0.01, 0.2, position_limits=[(-1.0, 0.5)])
    assert lab.stop_reason == "position limit" and lab.y[0, -1] > 0.5 and lab.u[-1] == 0.0

    def boom(t, y):
        if t > 0.03:
            raise KeyboardInterrupt
        return 0.2
    dev = _Scripted(_samples(20))
    lab = run(dev, boom, 0.01, 0.2)
    assert lab.stop_reason == "interrupted" and lab.n == 4 and dev.written[-1] == 0.0
    dev = _Scripted(_samples(20), fail_at=7)
    lab = run(dev, lambda t, y: 0.2, 0.01, 0.2)
    assert lab.stop_reason == "device" and "port vanished" in lab.message and lab.n == 7 and dev.stopped == 1
    lab = run(_Scripted(_samples(20)), lambda t, y: 0.0, 0.01, 0.2, budget=1e-9)
    assert lab.stop_reason == "budget" and lab.n == 1


def test_bad_arguments_and_outputs_are_refused():
    dev = _Scripted(_samples(5))
    with pytest.raises(ParameterError, match="controller's sample time"):
        run(dev, ProfilePlayback([0.1], 0.005), 0.01, 0.05)
    with pytest.raises(ParameterError, match="samples"):
        run(dev, lambda t, y: 0.0, 1e-9, 1e3)
    with pytest.raises(ParameterError, match="position_limits"):
        run(dev, lambda t, y: 0.0, 0.01, 0.05, position_limits=[(1.0, 0.0)])
    with pytest.raises(ParameterTypeError, match="device"):
        run(object(), lambda t, y: 0.0, 0.01, 0.05)
    dev = _Scripted(_samples(5))
    with pytest.raises(ParameterError, match=r"\|u\| <= u_max"):       # refused, not clipped; output zeroed
        run(dev, lambda t, y: 2.0, 0.01, 0.05)
    assert dev.stopped == 1 and dev.written == [0.0]
    info = dev.info
    assert info.duty(1.0) == 32767 and info.duty(-0.5) == -16384 and info.duty(0.0) == 0
    with pytest.raises(ParameterError, match="finite"):
        info.duty(float("nan"))
    with pytest.raises(ParameterError, match="same length"):
        DeviceInfo("x", ("a", "b"), ("mm",), (1.0,), 1.0)
    b = two_mass_bench()
    with pytest.raises(DeviceError, match="start"):
        b.read()
    with pytest.raises(ParameterError, match="dt must be >="):
        b.start(1e-6)


def test_timing_statistics_of_a_hand_made_record():
    dt = 0.001
    t_read = np.array([0.0, 0.001, 0.0025, 0.003, 0.004])
    t_write = t_read + np.array([10e-6, 20e-6, 30e-6, 1.2e-3, 5e-6])       # sample 3 written after the next was due
    r = LabRun("x", ("a",), ("mm",), (1.0,), dt, np.array([0, 1, 2, 3, 5]), 0.001 * np.arange(5), np.zeros((1, 5)),
               np.zeros(5), [frozenset()] * 4 + [frozenset({"late"})], t_read, t_write)
    st = r.timing()
    per = np.diff(t_read)
    assert math.isclose(st.period_mean, per.mean()) and math.isclose(st.period_std, per.std())
    assert math.isclose(st.period_jitter, 0.0015 - 0.001) and math.isclose(st.latency_max, 1.2e-3)
    assert st.lost == 1                                                      # k = 4 missing
    # overdue: sample 3 (written at 4.2 ms, due 4 ms) and sample 5 (written 4.005 ms, its index due at 6 ms: in time)
    assert st.overruns == 1 + 1                                              # one overdue write, one "late" flag


def test_log_is_one_csv_with_its_metadata_and_round_trips(tmp_path, two_mass, profile):
    u, T = profile
    path = tmp_path / "run.csv"
    lab = run(two_mass_bench(two_mass), ProfilePlayback(u, T), T, 0.2, log_path=path)
    lines = path.read_text().splitlines()
    meta = json.loads(lines[0][2:])
    assert meta["stop_reason"] == "duration" and meta["n"] == lab.n == 40 and meta["dt"] == T
    assert lines[1].split(",")[:5] == ["k", "t_s", "u_Nm", "theta1_rad", "theta2_rad"]
    data = np.genfromtxt(path, delimiter=",", skip_header=2, usecols=(0, 1, 2, 3, 4))
    assert np.array_equal(data[:, 2], lab.u) and np.array_equal(data[:, 3:].T, lab.y)
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]               # no temporary left
    with pytest.raises(ParameterError):
        run(two_mass_bench(two_mass), ProfilePlayback(u, T), T, 0.2, log_path=tmp_path / "missing" / "x.csv")


def test_profile_from_csv_and_sequence_rules(tmp_path, profile):
    u, T = profile
    path = tmp_path / "p.csv"
    write_profile_csv(path, u, T, design="nominal")
    pb = ProfilePlayback.from_csv(path, design="nominal")
    assert np.array_equal(pb.u, u) and pb.dt == T
    assert pb(0.0, None) == u[0] and pb(T * (len(u) - 1), None) == u[-1] and pb(T * len(u), None) == 0.0
    assert pb.done
    with pytest.raises(ParameterError, match="share one sample time"):
        Sequence(ProfilePlayback(u, T), PDPosition(1.0, 0.0, 0.0, 1.0, 0.001))
    with pytest.raises(ParameterTypeError, match="done"):
        Sequence(lambda t, y: 0.0, ProfilePlayback(u, T))


def test_pd_saturates_at_its_limit_and_differences_the_position():
    pd = PDPosition(kp=2.0, kd=0.5, target=1.0, u_max=1.5, dt=0.01)
    assert pd(0.0, [0.0]) == 1.5                                             # 2.0 beyond the limit
    assert pd(0.01, [0.9]) == -1.5                                           # 0.2 - 0.5 * 90 = -44.8: the limit
    pd.reset()
    assert math.isclose(pd(0.0, [0.95]), 2.0 * 0.05) and math.isclose(pd(0.01, [0.951]), 2.0 * 0.049 - 0.5 * 0.1)
    with pytest.raises(ParameterError, match="kp"):
        PDPosition(kp=0.0, kd=0.1, target=0.0, u_max=1.0, dt=0.01)


def test_realtime_virtual_bench_paces_by_the_clock(two_mass):
    """Real time: 50 samples of 5 ms take at least 49 periods of wall time (as fast as possible: far less)."""
    import time
    t0 = time.perf_counter()
    lab = run(two_mass_bench(two_mass, realtime=True), lambda t, y: 0.0, 0.005, 0.25)
    wall = time.perf_counter() - t0
    assert lab.n == 50 and wall >= 49 * 0.005
    assert lab.t_read[-1] - lab.t_read[0] >= 49 * 0.005 * (1 - 1e-6)


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(__import__("signal"), "SIGINT") or __import__("os").name != "posix",
                    reason="a real Ctrl-C (SIGINT) is sent on POSIX only")
def test_ctrl_c_stops_a_real_time_run_with_zero_output_and_a_complete_log(tmp_path):
    """The user's Ctrl-C (SIGINT to the process), mid-run: the run ends "interrupted", the device's
    output is zero and the log is complete (every recorded sample, no temporary file left)."""
    import signal
    import subprocess
    import sys
    import time
    log = tmp_path / "run.csv"
    code = ("import sys\n"
            "from workbook.lab import run, two_mass_bench, PDPosition\n"
            "dev = two_mass_bench(realtime=True)\n"
            "print('go', flush=True)\n"
            f"r = run(dev, PDPosition(1.0, 0.0, 0.5, dev.info.u_max, 0.005), 0.005, 30.0, log_path={str(log)!r})\n"
            "print(r.stop_reason, r.n, r.u[-1], dev._u, flush=True)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # as from a shell: a runner started in the background ignores SIGINT, and children
                            # inherit that (the run then ends "duration")
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stdout.readline().strip() == "go"
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    reason, n, _, held = out.split()
    assert proc.returncode == 0, err
    assert reason == "interrupted" and float(held) == 0.0                    # the device's output: zero
    rows = log.read_text().splitlines()
    assert len(rows) == 2 + int(n) and int(n) >= 10                          # metadata, header, every sample
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]
