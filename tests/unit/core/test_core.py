"""The shared core: error hierarchy, the one parameter loader, the result shape, discretisation."""
from __future__ import annotations

import json
from importlib.resources import files

import numpy as np
import pytest
from scipy.linalg import expm

from workbook.core import (DATASETS, ParameterError, ParameterTypeError, SimulationError, SolverError,
                           TimeResponse, WorkbookError, load_parameters, simulate_sampled)
from workbook.partI import DampedMass, ImpulseLaw, SampledImpulseController, simulate_ideal
from workbook.partII import discretize, load_two_mass, simulate_stickslip


def test_error_hierarchy():
    assert issubclass(ParameterError, ValueError) and issubclass(ParameterError, WorkbookError)
    assert issubclass(ParameterTypeError, TypeError) and issubclass(ParameterTypeError, WorkbookError)
    assert issubclass(SimulationError, WorkbookError) and issubclass(SolverError, WorkbookError)
    assert not issubclass(ParameterTypeError, ValueError)


@pytest.mark.parametrize("name", DATASETS)
def test_every_shipped_set_loads_with_units_and_provenance(name):
    ps = load_parameters(name)
    raw = json.loads((files("workbook") / "data" /
                      f"{name}.json").read_text())
    expected = [k for k, v in raw.items() if isinstance(v, dict) and "value" in v]
    assert list(ps.quantities) == expected
    for key in expected:
        assert ps.unit(key) and ps.provenance(key).strip()
    text = ps.describe(width=60)
    assert all(len(line) <= 60 for line in text.splitlines() if line.startswith("    "))


def test_loader_errors_name_the_problem(tmp_path):
    with pytest.raises(ParameterError, match="not found"):
        load_parameters(tmp_path / "missing.json")
    with pytest.raises(ParameterTypeError, match="source"):
        load_parameters(42)
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    with pytest.raises(ParameterError, match="not valid JSON"):
        load_parameters(f)
    f.write_text(json.dumps({"a": {"value": 1.0, "unit": "m"}}))
    with pytest.raises(ParameterError, match="'a' lacks a non-empty 'provenance'"):
        load_parameters(f)
    f.write_text(json.dumps({"a": {"value": "x", "unit": "m", "provenance": "p"}}))
    with pytest.raises(ParameterError, match="finite number"):
        load_parameters(f)
    f.write_text(json.dumps({"a": {"value": 1.0, "unit": "m", "provenance": "p"}}))
    with pytest.raises(ParameterError, match=r"lacks parameter\(s\) \['b'\]"):
        load_parameters(f, required=("a", "b"))
    with pytest.raises(ParameterError, match="has no parameter 'zz'"):
        load_parameters(f).value("zz")


def test_two_mass_loads_from_a_user_file(tmp_path):
    from importlib.resources import files
    d = json.loads(files("workbook").joinpath("data", "two_mass.json").read_text())
    d["k"]["value"] = 0.02
    f = tmp_path / "stiff.json"
    f.write_text(json.dumps(d))
    assert load_two_mass(f).k == 0.02 and load_two_mass().k == 0.01
    d["Umax"]["value"] = 1.0e-3          # between fc and fs: cannot break away
    f.write_text(json.dumps(d))
    with pytest.raises(ParameterError, match="Umax must be > fs"):
        load_two_mass(f)


def _results():
    plant = DampedMass(10.0)
    law = ImpulseLaw(0.7, 20.0)
    p = load_two_mass()
    return [simulate_ideal(plant, law, [-0.3, 2.0], 1.0),
            simulate_sampled(plant, SampledImpulseController(law, 1e-3), [-0.3, 2.0], 1.0, 1e-3),
            simulate_stickslip(p.plant(), [p.Umax] * 30 + [0.0] * 30, p.T, t_final=0.1)]


@pytest.mark.parametrize("i", range(3))
def test_one_result_shape(i):
    r = _results()[i]
    assert isinstance(r, TimeResponse)
    assert len(r.state_names) == len(r.state_units) == r.x.shape[0]
    assert r.x.shape[1] == len(r.t) and r.t_final == pytest.approx(r.t[-1])
    np.testing.assert_allclose(r.evaluate(r.t), r.x, rtol=0, atol=1e-12)   # dense evaluation hits the samples
    np.testing.assert_allclose(r.final_state, r.x[:, -1])
    t, x = r.dense(50)
    assert x.shape == (len(r.state_names), len(t)) and np.all(np.diff(t) >= 0)
    with pytest.raises(ParameterError, match="t must lie"):
        r.evaluate(r.t_final + 1.0)
    plot = r.plot()
    assert len(plot.lines) == len(r.state_names)
    assert plot.axes[0].get_ylabel() == r.state_label(0)
    import matplotlib.pyplot as plt
    plt.close(plot.figure)


def test_discretize_matches_the_augmented_matrix_exponential():
    """python-control's ZOH against expm([[A, B], [0, 0]] T), computed here independently."""
    plant = load_two_mass().plant()
    T = 1e-3
    Ad, Bd = discretize(plant.A, plant.B, T)
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = plant.A, plant.B
    E = expm(M * T)
    np.testing.assert_allclose(Ad, E[:4, :4], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Bd, E[:4, 4], rtol=1e-12, atol=1e-18)
    with pytest.raises(ParameterError, match="A must be square"):
        discretize(np.ones((2, 3)), [1, 2], T)


def test_linear_axis_states_the_assumptions_that_live_in_code():
    notes = load_parameters("linear_axis").notes["assumptions_in_code"]
    for key in ("gain_units", "equal_energy_is_equal_area", "damping_split", "screw_contact_damping",
                "start_state", "velocity_measurement"):
        assert notes[key].strip(), key
