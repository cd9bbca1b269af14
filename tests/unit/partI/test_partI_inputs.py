"""Part I: bad input raises ValueError naming the parameter and range; nothing clipped."""
import math

import numpy as np
import pytest

from workbook.partI import ImpulseLaw, SampledImpulseController, beta_interval, cycle_ratio, simulate_ideal
from workbook.partI import DampedMass, PiecewiseConstantDamping
from workbook.core import simulate_sampled


@pytest.mark.parametrize("alpha", [0.5, 1.0, 0.3, 1.2, math.nan, math.inf])
def test_alpha_out_of_range(alpha):
    with pytest.raises(ValueError, match="alpha"):
        ImpulseLaw(alpha, 20.0)


@pytest.mark.parametrize("beta", [0.0, -1.0, math.nan])
def test_beta_not_positive(beta):
    with pytest.raises(ValueError, match="beta"):
        ImpulseLaw(0.7, beta)


@pytest.mark.parametrize("field,value", [("v_stop", 0.0), ("x_deadband", -1e-3),
                                         ("v_deadband", -1.0), ("max_impulses", 0)])
def test_law_fields(field, value):
    with pytest.raises(ValueError, match=field):
        ImpulseLaw(0.7, 20.0, **{field: value})


def test_wrong_types_raise_type_errors():
    with pytest.raises(TypeError, match="max_impulses"):
        ImpulseLaw(0.7, 20.0, max_impulses=2.5)
    with pytest.raises(TypeError, match="alpha"):
        ImpulseLaw("0.7", 20.0)
    with pytest.raises(TypeError, match="x0"):
        simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), "ab", 1.0)


def test_damping_bounds():
    with pytest.raises(ValueError, match="D_min must be <= D_max"):
        DampedMass(10.0, D_min=20.0, D_max=5.0)
    with pytest.raises(ValueError, match=r"\[D_min, D_max\]"):
        DampedMass(40.0, D_min=5.0, D_max=30.0)
    with pytest.raises(ValueError, match="damping"):
        DampedMass(-1.0)
    with pytest.raises(ValueError, match="D_min"):
        beta_interval(0.7, 30.0, 20.0)
    with pytest.raises(ValueError, match="explicit D_min and D_max"):
        DampedMass(lambda t: 10.0 + 0 * t)
    plant = DampedMass(lambda t: 10.0 + 100.0 * t, D_min=5.0, D_max=20.0)
    with pytest.raises(ValueError, match="left its bounds"):
        plant.damping(1.0)
    with pytest.raises(ValueError, match="values"):
        PiecewiseConstantDamping((0.1,), (10.0, -1.0))
    with pytest.raises(ValueError, match="one more entry"):
        PiecewiseConstantDamping((0.1, 0.2), (10.0, 5.0))


@pytest.mark.parametrize("x0", [[np.nan, 1.0], [0.0, np.inf], [1.0], [[1.0, 2.0]]])
def test_bad_states(x0):
    law = ImpulseLaw(0.7, 20.0)
    with pytest.raises(ValueError, match="x0"):
        simulate_ideal(DampedMass(10.0), law, x0, 1.0)
    with pytest.raises(ValueError, match="x0"):
        simulate_sampled(DampedMass(10.0), SampledImpulseController(law, 1e-3), x0, 1.0, 1e-3)


@pytest.mark.parametrize("dt", [0.0, -1e-4, math.nan])
def test_bad_rate(dt):
    law = ImpulseLaw(0.7, 20.0)
    with pytest.raises(ValueError, match="dt"):
        SampledImpulseController(law, dt)
    with pytest.raises(ValueError, match="dt"):
        simulate_sampled(DampedMass(10.0), SampledImpulseController(law, 1e-3), [0, 1], 1.0, dt)
    with pytest.raises(ValueError, match="t_final"):
        simulate_ideal(DampedMass(10.0), law, [0, 1], -1.0)


def test_cycle_ratio_arrays_validated():
    assert cycle_ratio(np.array([0.6, 0.9]), 20.0, 20.0).shape == (2,)
    with pytest.raises(ValueError, match="alpha"):
        cycle_ratio(np.array([0.6, 1.0]), 20.0, 20.0)
    with pytest.raises(ValueError, match="D"):
        cycle_ratio(0.6, 20.0, [10.0, 0.0])


def test_ideal_needs_piecewise_constant_damping():
    plant = DampedMass(lambda t: 10.0 + 0 * t, D_min=5.0, D_max=20.0)
    with pytest.raises(ValueError, match="PiecewiseConstantDamping"):
        simulate_ideal(plant, ImpulseLaw(0.7, 20.0), [0, 1], 1.0)


def test_exercise_checkers_accept_solutions_and_reject_wrong_answers(capsys):
    from workbook.teaching.exercises import check
    assert check("1.1", 20 / 0.3) and not check("1.1", 50.0)
    assert check("3.1", True) and not check("3.1", False)
    assert check("3.2", lambda r: r / (2 * (r - 1))) and not check("3.2", lambda r: 0.7)
    assert check("4.2", 5) and not check("4.2", 4) and not check("4.2", "five")
    out = capsys.readouterr().out                 # verdicts printed as text outside a kernel
    assert "exercise 1.1: correct" in out and "exercise 4.2: wrong - answer with a whole number" in out
    with pytest.raises(ValueError, match="exercise must be one of"):
        check("9.9", 1)
