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
