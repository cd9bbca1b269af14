"""One setting picks the bench: the same run on the virtual bench and through the emulated serial path."""
from __future__ import annotations

import os

import numpy as np
import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.lab import ProfilePlayback, VirtualDevice, run
from workbook.lab.benches import EmulatedBench, open_bench

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="pseudo-terminals only on Linux and macOS")


def test_virtual_and_emulated_benches_give_the_same_run_within_the_duty_quantisation():
    from workbook.partII import load_two_mass, min_time
    p = load_two_mass()
    r = min_time(p, T=0.005)
    with open_bench("two-mass", "virtual") as v:
        assert isinstance(v, VirtualDevice)
        direct = run(v, ProfilePlayback(r.u, r.T, tail=0.3), r.T, 2.0)
    with open_bench("two-mass", "emulator") as e:
        assert isinstance(e, EmulatedBench)
        via = run(e, ProfilePlayback(r.u, r.T, tail=0.3), r.T, 2.0)     # lock-step by default
        emu = e.emulator
    assert via.stop_reason == direct.stop_reason == "done" and via.n == direct.n
    assert np.array_equal(via.u, direct.u)                                 # the controller saw the same counts
    assert np.abs(via.y - direct.y).max() <= 1.0001 * via.resolution[0]   # one count: the 16-bit duty
    assert not emu._thread.is_alive()                                      # closing the bench ends its emulator


def test_bad_settings_are_refused():
    with pytest.raises(ParameterError, match="kind"):
        open_bench("three-mass")
    with pytest.raises(ParameterTypeError, match="setting"):
        open_bench("two-mass", None)
    with pytest.raises(ParameterError, match="bench options"):
        open_bench("two-mass", "/dev/does-not-exist", params=None)


@pytest.mark.parametrize("setting", ["virtual", "emulator"])
def test_a_run_imports_nothing_once_the_bench_is_open(setting):
    """Opening a bench prepares its plant (Plant.prepare): no module is imported in the middle of a
    run. Before, the exact plant imported scipy.optimize at the first stick event, inside the
    emulator's sampling thread: in a fresh process the host's 0.5 s read timed out (notebook 17's
    watchdog cell failed on every first run). A fresh process, lock-step: nothing here is timed."""
    import subprocess
    import sys
    if setting == "emulator" and not hasattr(os, "openpty"):
        pytest.skip("the emulator needs pseudo-terminals")
    code = ("import sys\n"
            "from workbook.lab.benches import open_bench\n"
            f"with open_bench('two-mass', {setting!r}) as dev:\n"
            "    before = set(sys.modules)\n"
            "    dev.start(0.005)\n"
            "    samples = []\n"
            "    for k in range(60):\n"
            "        samples.append(dev.read())\n"
            "        dev.write(0.002 if k < 10 else 0.0)       # a push, then nothing: mass 1 slips, then sticks\n"
            "    after = set(sys.modules)\n"
            "c = [s.counts[0] for s in samples]\n"
            "stuck = any(a == b != 0 for a, b in zip(c, c[1:]))\n"
            "print(stuck, sorted(after - before))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split(maxsplit=1) == ["True", "[]\n"], out.stdout   # mass 1 moved, then stuck: events located
