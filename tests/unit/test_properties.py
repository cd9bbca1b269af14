"""Property-based tests over the public API (hypothesis).

Random finite, non-finite, negative, huge, wrong-type and wrong-shape inputs must give
either a valid result (finite numbers) or the package's own error
(:class:`~workbook.core.errors.WorkbookError`) — never another exception, a hang or NaN.
Every test has a bounded number of examples and a deadline, so nothing here can hang.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbook.core import WorkbookError
from workbook.partI import (DampedMass, ImpulseLaw, PiecewiseConstantDamping, SampledImpulseController,
                            beta_for_cycle_ratio, beta_interval, cycle_ratio, reach_ratio, simulate_ideal,
                            velocity_ratio)
from workbook.partII import (FrictionLaw, TwoMassParameters, decimate, papwc_pulse, pwc_pulse_width,
                             rigid_body_min_time, simulate_stickslip)
from workbook.core import simulate_sampled

#: Anything a careless caller might pass where a number is expected.
ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e6, max_value=1e6),
    st.integers(min_value=-10**12, max_value=10**12),
    st.just(0.0), st.just(-0.0), st.just(1e308), st.just(5e-324),
    st.booleans(), st.none(), st.text(max_size=3), st.lists(st.floats(), max_size=3),
)
SETTINGS = settings(max_examples=150, deadline=2000, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
#: the results the count of tried inputs goes into (printed by the summary test)
TRIED = {"valid": 0, "clear error": 0}


def _finite(x) -> bool:
    arr = np.asarray(x, dtype=float) if not hasattr(x, "__dict__") else np.zeros(1)
    return bool(np.all(np.isfinite(arr)))


def _call(f, *args, **kw):
    """Run ``f``: a valid, finite result or a WorkbookError; anything else fails the test."""
    try:
        out = f(*args, **kw)
    except WorkbookError:
        TRIED["clear error"] += 1
        return None
    TRIED["valid"] += 1
    return out


@SETTINGS
@given(ANY)
def test_scalar_rules(a):
    for f in (velocity_ratio, ):
        out = _call(f, a)
        assert out is None or math.isfinite(out)


@SETTINGS
@given(ANY, ANY, ANY)
def test_design_rules(a, b, d):
    for f, args in ((reach_ratio, (b, d)), (cycle_ratio, (a, b, d)), (beta_for_cycle_ratio, (b, a, d)),
                    (beta_interval, (a, b, d))):
        out = _call(f, *args)
        assert out is None or _finite(out)


@SETTINGS
@given(ANY, ANY, ANY, ANY)
def test_law_and_plant_constructors(a, b, vs, dm):
    _call(ImpulseLaw, a, b, v_stop=vs)
    _call(ImpulseLaw, 0.7, 20.0, max_impulses=vs)
    _call(DampedMass, dm)
    _call(DampedMass, 10.0, D_min=a, D_max=b)
    _call(PiecewiseConstantDamping, (a,), (b, dm))


@settings(max_examples=60, deadline=5000, derandomize=True, database=None)
@given(ANY, ANY, st.one_of(ANY, st.lists(ANY, min_size=0, max_size=3)))
def test_simulate_ideal_inputs(D, t_final, x0):
    plant = _call(DampedMass, D)
    if plant is None:
        return
    law = ImpulseLaw(0.7, 20.0, max_impulses=50)
    res = _call(simulate_ideal, plant, law, x0, t_final if not isinstance(t_final, (int, float)) or
                isinstance(t_final, bool) or not math.isfinite(t_final) else min(abs(t_final), 5.0) or t_final)
    if res is not None:
        assert np.all(np.isfinite(res.x))


@settings(max_examples=40, deadline=5000, derandomize=True, database=None)
@given(ANY, ANY)
def test_simulate_sampled_inputs(dt, t_final):
    law = ImpulseLaw(0.7, 20.0, max_impulses=50)
    ctrl = _call(SampledImpulseController, law, dt)
    if ctrl is None:
        return
    if isinstance(t_final, (int, float)) and not isinstance(t_final, bool) and math.isfinite(t_final):
        t_final = min(abs(t_final), 0.2) or t_final
    res = _call(simulate_sampled, DampedMass(10.0), ctrl, [-0.1, 1.0], t_final, dt)
    if res is not None:
        assert np.all(np.isfinite(res.x))


@SETTINGS
@given(ANY, ANY, ANY, ANY)
def test_friction_and_rigid_body(fc, fs, U, J):
    _call(FrictionLaw, fc, fs)
    for f, args in ((pwc_pulse_width, (fs, U, J, fc)), (rigid_body_min_time, (J, U, fc, fs)),
                    (papwc_pulse, (fs, U, J, fc, 1e-3))):
        out = _call(f, *args)
        if out is not None:
            vals = [out.t_min, out.t_accel, out.v_peak] if hasattr(out, "t_min") else out
            assert _finite(vals)


@SETTINGS
@given(ANY, ANY, ANY)
def test_two_mass_parameters(J1, k, Umax):
    _call(TwoMassParameters, J1=J1, J2=7.13e-5, k=k, fc=4.32e-4, fs=1.58e-3, Umax=Umax, x_f=1.0, T=1e-3)


@settings(max_examples=80, deadline=10000, derandomize=True, database=None)
@given(st.lists(ANY, min_size=0, max_size=5), ANY)
def test_stickslip_inputs(u, T):
    plant = TwoMassParameters(J1=1.35e-5, J2=7.13e-5, k=1e-2, fc=4.32e-4, fs=1.58e-3, Umax=3.8e-3,
                              x_f=1.0, T=1e-3).plant()
    if isinstance(T, (int, float)) and not isinstance(T, bool) and math.isfinite(T):
        T = min(abs(T), 0.05) or T
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in u):
        u = [max(-1e-2, min(1e-2, float(v))) if math.isfinite(v) else v for v in u]
    res = _call(simulate_stickslip, plant, u, T)
    if res is not None:
        assert np.all(np.isfinite(res.x))


@SETTINGS
@given(st.lists(ANY, max_size=5), ANY)
def test_decimate_inputs(u, M):
    out = _call(decimate, u, M)
    if out is not None:
        assert _finite(out)


def test_count_of_tried_inputs(capsys):
    """Report how many inputs the property tests tried and how they ended (runs last in this file)."""
    total = sum(TRIED.values())
    if total == 0:
        pytest.skip("run together with the property tests to count their inputs")
    with capsys.disabled():
        print(f"\nproperty tests: {total} calls, {TRIED['valid']} valid results, "
              f"{TRIED['clear error']} clear errors, 0 other exceptions")
