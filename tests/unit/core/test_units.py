"""Units are part of the value: every parameter is converted to the package's unit, or refused.

One test per unit family (time, angle, inertia, torque, frequency) through the loaders that use it; the
expected values are computed here from the definitions of the units (1 ms = 1e-3 s, 1 deg = pi/180 rad,
1 g cm^2 = 1e-3 kg * 1e-4 m^2, ...), not from the unit table.
"""
from __future__ import annotations

import json
import math
from importlib.resources import files

import pytest

from workbook.core import DATASETS, ParameterError, load_parameters
from workbook.core.units import DIMENSIONS, SCHEMAS, conversion_factor, dimension_of, normalise_unit
from workbook.partII import load_two_mass


def _shipped(name):
    return json.loads(files("workbook").joinpath("data", f"{name}.json").read_text())


def _write(tmp_path, d, name="set.json"):
    f = tmp_path / name
    f.write_text(json.dumps(d))
    return f


def _two_mass(tmp_path, **entries):
    d = _shipped("two_mass")
    for key, (value, unit) in entries.items():
        d[key].update(value=value, unit=unit)
    return load_two_mass(_write(tmp_path, d))


# -- the shipped sets: read as before ----------------------------------------------------------------

@pytest.mark.parametrize("name", DATASETS)
def test_shipped_sets_are_in_package_units_already(name):
    """Every shipped value is in its package unit: the loader returns the file's numbers unchanged."""
    raw, ps = _shipped(name), load_parameters(name)
    system, specs = SCHEMAS[name]
    for key, q in ps.quantities.items():
        v = raw[key]["value"]
        got = dict(q.value) if isinstance(v, dict) else (list(q.value) if isinstance(v, list) else q.value)
        assert got == v and type(got) is type(v), key


@pytest.mark.parametrize("name", DATASETS)
def test_every_shipped_parameter_is_declared(name):
    """A new parameter needs its quantity, shape and range in ``workbook.core.units.SCHEMAS``."""
    raw, (_, specs) = _shipped(name), SCHEMAS[name]
    undeclared = [k for k, v in raw.items() if isinstance(v, dict) and "value" in v and k not in specs]
    assert not undeclared, f"{name}: declare {undeclared} in workbook.core.units.SCHEMAS"


def test_the_linear_axis_computes_in_millimetres(tmp_path):
    """A length of the axis given in m is converted to the axis's mm, not to SI."""
    d = _shipped("linear_axis")
    d["x0_list"].update(value=[-0.0006, -0.0002], unit="m")
    d["v0"].update(value=0.05, unit="m/s")
    ps = load_parameters(_write(tmp_path, d), required=("x0_list", "v0", "gain", "backlash"))
    assert ps.value("x0_list") == pytest.approx((-0.6, -0.2), rel=1e-12) and ps.unit("x0_list") == "mm"
    assert ps.value("v0") == pytest.approx(50.0, rel=1e-12) and ps.quantities["v0"].file_unit == "m/s"


# -- one test per unit family -----------------------------------------------------------------------------

def test_time(tmp_path):
    p = _two_mass(tmp_path, T=(1, "ms"), T_realtime=(5000, "us"))
    assert p.T == pytest.approx(1e-3, rel=1e-15) and p.T_realtime == pytest.approx(5e-3, rel=1e-15)
    with pytest.raises(ParameterError, match=r"set.json: parameter 'T': unknown unit 'msec'; accepted for a "
                                             r"time: s, ms, us, min"):
        _two_mass(tmp_path, T=(1, "msec"))
    with pytest.raises(ParameterError, match="'T' is a time, but its unit 'Hz' is a frequency"):
        _two_mass(tmp_path, T=(1000, "Hz"))


def test_angle(tmp_path):
    p = _two_mass(tmp_path, x_f=(57.3, "deg"))
    assert p.x_f == pytest.approx(57.3 * math.pi / 180.0, rel=1e-15)     # 1.000 rad, not 57.3 rad
    assert _two_mass(tmp_path, x_f=(0.25, "rev")).x_f == pytest.approx(math.pi / 2, rel=1e-15)
    assert _two_mass(tmp_path, eps_velocity=(60, "rpm")).eps_velocity == pytest.approx(2 * math.pi, rel=1e-15)
    with pytest.raises(ParameterError, match="'x_f' is an angle, but its unit 'mm' is a length"):
        _two_mass(tmp_path, x_f=(1.0, "mm"))
    with pytest.raises(ParameterError, match="accepted for an angle: rad, mrad, deg, rev"):
        _two_mass(tmp_path, x_f=(1.0, "grad"))


def test_inertia(tmp_path):
    p = _two_mass(tmp_path, J1=(135.0, "g cm^2"), J2=(71.3, "kg cm^2"))
    g_cm2 = 1e-3 * (1e-2) ** 2                                              # kg m^2
    assert p.J1 == pytest.approx(135.0 * g_cm2, rel=1e-14) == pytest.approx(1.35e-5, rel=1e-14)
    assert p.J2 == pytest.approx(71.3e-4, rel=1e-14)
    assert _two_mass(tmp_path, J1=(13.5, "kg·mm²")).J1 == pytest.approx(1.35e-5, rel=1e-14)
    with pytest.raises(ParameterError, match="'J1' is an inertia, but its unit 'kg' is a mass|unknown unit 'kg'"):
        _two_mass(tmp_path, J1=(1.0, "kg"))


def test_torque_and_stiffness(tmp_path):
    p = _two_mass(tmp_path, Umax=(3.8, "mN m"), fs=(1.58, "mNm"), fc=(0.432, "N mm"), k=(10.0, "mN m/rad"))
    assert (p.Umax, p.fs, p.fc, p.k) == pytest.approx((3.8e-3, 1.58e-3, 0.432e-3, 1e-2), rel=1e-14)
    assert _two_mass(tmp_path, k=(math.pi / 180 * 0.01, "N m/deg")).k == pytest.approx(0.01 * (math.pi / 180)
                                                                                         * 180 / math.pi)
    with pytest.raises(ParameterError, match="'Umax' is a torque, but its unit 'N' "
                                             "|'Umax': unknown unit 'N'; accepted for a torque"):
        _two_mass(tmp_path, Umax=(1.0, "N"))


def test_frequency(tmp_path):
    """A sample rate in kHz: dt = 1e-4 s (was read as 10 Hz, dt = 0.1 s)."""
    from workbook.partI.example import numerical_example
    d = _shipped("partI_numerical_example")
    d["sample_rate"].update(value=10, unit="kHz")
    assert numerical_example(_write(tmp_path, d)).dt == pytest.approx(1e-4, rel=1e-15)
    d["sample_rate"].update(value=10, unit="1/s")              # a rate is not a frequency: refused
    with pytest.raises(ParameterError, match="'sample_rate' is a frequency, but its unit '1/s' is a rate"):
        numerical_example(_write(tmp_path, d))
    d = _shipped("linear_axis")
    d["f2"].update(value=0.15, unit="kHz")
    ps = load_parameters(_write(tmp_path, d, "axis.json"), required=("gain", "f2", "backlash"))
    assert ps.value("f2") == pytest.approx(150.0, rel=1e-14)


def test_mixed_units_of_a_vector_and_a_group(tmp_path):
    d = _shipped("partI_numerical_example")
    d["x0"].update(value=[-300.0, 20000.0], unit=["mm", "mm/s"])
    d["damping"].update(unit="1/s")
    ps = load_parameters(_write(tmp_path, d), required=("x0", "alphas", "sample_rate"))
    assert ps.value("x0") == pytest.approx((-0.3, 20.0), rel=1e-14) and ps.unit("x0") == ("m", "m/s")
    d["x0"].update(value=[-0.3, 20.0], unit=["m"])
    with pytest.raises(ParameterError, match=r"'x0' has 2 entries but 1 units"):
        load_parameters(_write(tmp_path, d), required=("x0", "alphas", "sample_rate"))


# -- structure and range: clear ParameterErrors naming the file and the key --------------------------------

_ENTRY = '{"value": %s, "unit": "s", "provenance": "p"}'


@pytest.mark.parametrize("text, needle", [
    ('{"T": %s, "T": %s}' % (_ENTRY % 1, _ENTRY % 2), "f.json: key 'T' appears more than once"),
    ('{"T": {"value": 1, "value": 2, "unit": "s", "provenance": "p"}}', "f.json: 'T': key 'value' appears"),
    ('{"T": %s}' % (_ENTRY % "NaN"), "f.json: parameter 'T' must be a finite number, got nan"),
    ('{"T": %s}' % (_ENTRY % "Infinity"), "parameter 'T' must be a finite number, got inf"),
    ('{"T": %s}' % (_ENTRY % "1e999"), "parameter 'T' must be a finite number, got inf"),
    ('{"T": %s}' % (_ENTRY % ("1" + "0" * 40)), "parameter 'T' must be a finite number, got an integer of 41"),
    ('{"T": %s}' % (_ENTRY % ("9" * 5000)), "parameter 'T' must be a finite number, got an integer of 5000"),
    ('{"T": %s}' % (_ENTRY % "[[1.0]]"), r"parameter 'T'\[0\] must be a number, got a nested list"),
    ('{"T": %s}' % (_ENTRY % "[]"), "parameter 'T' must hold at least one number"),
    ('{"T": %s}' % (_ENTRY % '"1"'), "parameter 'T' must be a finite number, got '1'"),
    ('{"T": %s}' % (_ENTRY % "true"), "parameter 'T' must be a finite number, got True"),
    ('{"n": ' + "[" * 200000 + "]" * 200000 + "}", "f.json is nested too deeply|nested deeper"),
    ('{"n": ' + '{"a": ' * 12 + "1" + "}" * 12 + "}", "f.json: 'n'.a.a.a.a.a.a.a.a: nested deeper than 8"),
    ('{"T": {"value": 1, "unit": "parsec", "provenance": "p"}}', "parameter 'T': unknown unit 'parsec'; "
                                                                  "accepted units: "),
])
def test_malformed_files_are_clear_errors(tmp_path, text, needle):
    f = tmp_path / "f.json"
    f.write_text(text)
    with pytest.raises(ParameterError, match=needle):
        load_parameters(f)


@pytest.mark.parametrize("key, value, unit, needle", [
    ("T", -1.0, "s", r"'T' must be > 0 \(s\), got -1.0"),
    ("T", 0, "ms", r"'T' must be > 0 \(s\), got 0.0 \(= 0 ms\)"),
    ("J1", [1e-5, 2e-5], "kg m^2", "'J1' must be a number, got list"),
    ("k", {"a": 1.0}, "N m/rad", "'k' must be a number, got object"),
    ("eps_velocity", -1e-4, "rad/s", "'eps_velocity' must be >= 0"),
])
def test_out_of_range_and_wrong_shape_name_file_and_key(tmp_path, key, value, unit, needle):
    with pytest.raises(ParameterError, match="set.json: parameter " + needle):
        _two_mass(tmp_path, **{key: (value, unit)})


def test_integers_and_shapes_of_the_study_settings(tmp_path):
    from workbook.partI.study_settings import load_study_settings
    d = _shipped("partI_studies")
    d["axis_runs"].update(value=2.5)
    with pytest.raises(ParameterError, match="'axis_runs' must be an integer >= 1"):
        load_study_settings(_write(tmp_path, d))
    d = _shipped("partI_studies")
    d["frf_band"].update(value=[0.5, 50.0, 70.0])
    with pytest.raises(ParameterError, match="'frf_band' must be a list of two numbers"):
        load_study_settings(_write(tmp_path, d))
    d = _shipped("partI_studies")
    d["remedies"].update(unit="m, samples, ms, s", value={**d["remedies"]["value"], "holdoff": 1.0})
    assert load_study_settings(_write(tmp_path, d)).value("remedies")["holdoff"] == pytest.approx(1e-3)


def test_the_table_is_consistent():
    for dim, (si, table) in DIMENSIONS.items():
        assert table[si] == 1.0 and dimension_of(si) == dim
        for unit in table:
            assert normalise_unit(unit) == unit and conversion_factor(unit, si) == table[unit]
    assert conversion_factor("deg", "rad") == pytest.approx(math.pi / 180, rel=1e-16)
    assert normalise_unit(" kg · m² ") == "kg m^2" and normalise_unit("N m / rad") == "N m/rad"
    with pytest.raises(ParameterError, match="cannot convert 's'"):
        conversion_factor("s", "m")
