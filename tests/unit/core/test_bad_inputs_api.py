"""Bad inputs to the package API, the command line and the explorers: a clear error, never a traceback,
a hang or a silent result.

A table of the cases found by review (each with the error class and the words the message must
contain), the numerical edge cases with their independent expectations, and property-based tests
(hypothesis) per family of arguments: booleans, names, sequences, sizes, slider values. Every
property test has a bounded number of examples (and a deadline, or the package's own size budget
where a valid input may take seconds); the last test prints how many inputs each family tried and
how they ended.
"""
from __future__ import annotations

import collections
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbook.core import WorkbookError
from workbook.core.errors import ParameterError, ParameterTypeError, SimulationError
from workbook.core.sampled import MAX_SAMPLES, simulate_sampled
from workbook.core.validate import (check_bool, check_callback, check_choice, check_int, check_names,
                                    check_sequence, check_size)
from workbook.partI import (DampedMass, ImpulseLaw, PiecewiseConstantDamping, numerical_example,
                            random_damping, simulate_ideal, sinusoidal_damping)
from workbook.partI.sampling import orbit_ratio_table, pulse_width_table, sampling_sweep
from workbook.partII import (LPSpec, load_two_mass, min_time, perturbed_plant, rigid_body_min_time,
                             simulate_stickslip, simulate_timestepping, write_profile_csv)
from workbook.partII.lp.verify import between_study
from workbook.teaching.cli import main

#: outcome counts per family: "valid" (a result, checked) or "clear error" (the package's own error)
TRIED: dict = collections.defaultdict(collections.Counter)
SETTINGS = settings(max_examples=120, deadline=5000, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

#: anything a careless caller might pass
ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(min_value=-10**30, max_value=10**30),
    st.just(5e-324), st.just(1e308), st.booleans(), st.none(), st.text(max_size=8),
    st.lists(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e3, max_value=1e3), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2), st.tuples(st.integers(), st.integers()),
)


def _tried(family: str, f, *args, **kw):
    """Run ``f``: its result, or ``None`` after a WorkbookError (anything else fails the test)."""
    try:
        out = f(*args, **kw)
    except WorkbookError:
        TRIED[family]["clear error"] += 1
        return None
    TRIED[family]["valid"] += 1
    return out


@pytest.fixture(scope="module")
def params():
    return load_two_mass()


@pytest.fixture(scope="module")
def short_run():
    ex = numerical_example()
    return simulate_ideal(ex.plant, ex.law(0.9, "ideal"), ex.x0, 0.1)


# --------------------------------------------------------------------------------------------
# the cases of the review, one row each: (call, error class, words of the message)
# --------------------------------------------------------------------------------------------

def _p():
    return load_two_mass()


CASES = {
    "min_time params dict": (lambda: min_time(params={"k": 1}), ParameterTypeError, r"params must be a TwoMassParameters"),
    "min_time solvers=(1,)": (lambda: min_time(_p(), solvers=(1,)), ParameterTypeError, r"solvers must be solver names"),
    "min_time solvers='CLARABEL'": (lambda: min_time(_p(), solvers="CLARABEL"), ParameterTypeError,
                                    r"solvers must be a sequence of solver names .*got str 'CLARABEL'"),
    "min_time solvers=None": (lambda: min_time(_p(), solvers=None), ParameterTypeError, r"solvers must be a sequence"),
    "min_time progress='yes'": (lambda: min_time(_p(), progress="yes"), ParameterTypeError,
                                r"progress must be True, False or a callable, got str 'yes'"),
    "min_time braking='no'": (lambda: min_time(_p(), braking="no"), ParameterTypeError,
                              r"braking must be True or False, got str 'no'"),
    "min_time design=1": (lambda: min_time(_p(), design=1), ParameterTypeError, r"design must be one of"),
    "min_time T=1e300": (lambda: min_time(_p(), T=1e300), ParameterError,
                         r"T must be <= the rigid-body minimum time .* got 1e\+300 s"),
    "min_time coarse_T=1e300": (lambda: min_time(_p(), coarse_T=1e300), ParameterError,
                                r"coarse_T must be <= the rigid-body minimum time"),
    "min_time T=1e-300": (lambda: min_time(_p(), T=1e-300), ParameterError,
                          r"T = 1e-300 s is too small .* 6\.\d\de\+299 samples"),
    "write_profile_csv u_bounds=(0,)": (lambda: write_profile_csv("-", [0.0, 1e-3], 0.01, u_bounds=(0,)),
                                        ParameterError, r"u_bounds \(N m\) must have shape \(2,\), got \(1,\)"),
    "write_profile_csv u_bounds=0": (lambda: write_profile_csv("-", [0.0], 0.01, u_bounds=0),
                                     ParameterError, r"u_bounds \(N m\) must have shape \(2,\)"),
    "write_profile_csv u_bounds=('a','b')": (lambda: write_profile_csv("-", [0.0], 0.01, u_bounds=("a", "b")),
                                             ParameterTypeError, r"u_bounds \(N m\) must be numeric"),
    "staircase step 1e-9": (lambda: PiecewiseConstantDamping.staircase(lambda t: 1 + 0 * t, 10.0, 1e-9),
                            ParameterError, r"1e\+10 steps .* refused before allocating"),
    "sinusoidal_damping t_final=1e6": (lambda: sinusoidal_damping(20, 35, 1e6), ParameterError,
                                       r"t_end = 1e\+06 s .* 1e\+08 steps"),
    "random_damping t_end=1e6": (lambda: random_damping(0, t_end=1e6), ParameterError, r"2e\+08 steps"),
    "random_damping seed=True": (lambda: random_damping(True), ParameterTypeError, r"seed must be an integer"),
    "simulate_stickslip t_final=1e300": (lambda: simulate_stickslip(_p().plant(), [1e-3] * 10, 0.01, t_final=1e300),
                                         ParameterError, r"grid points .* refused before allocating"),
    "simulate_stickslip t_final=1e6": (lambda: simulate_stickslip(_p().plant(), [1e-3] * 10, 0.01, t_final=1e6),
                                       ParameterError, r"7\.56e\+07 grid points"),
    "simulate_stickslip max_events=0": (lambda: simulate_stickslip(_p().plant(), [1e-3], 0.01, max_events=0),
                                        ParameterError, r"max_events must be an integer >= 1"),
    "simulate_timestepping t_final=1e6": (lambda: simulate_timestepping(_p().plant(), [1e-3], 0.01, 1e-4, t_final=1e6),
                                          ParameterError, r"1e\+10 steps .* above the limit of 5,000,000 steps"),
    "simulate_sampled above MAX_SAMPLES": (lambda: simulate_sampled(DampedMass(1.0), lambda t, x: 0.0, [0, 0],
                                                                    (MAX_SAMPLES + 1) * 1e-3, 1e-3),
                                           ParameterError, r"t_final / dt must be <= 5e\+06 samples"),
    "sampling_sweep alphas=[]": (lambda: sampling_sweep([1000.0], alphas=[]), ParameterError,
                                 r"alphas must not be empty"),
    "sampling_sweep rates=[]": (lambda: sampling_sweep([], alphas=[0.9]), ParameterError, r"rates must not be empty"),
    "sampling_sweep alphas='0.9'": (lambda: sampling_sweep([1000.0], alphas="0.9"), ParameterTypeError,
                                    r"alphas must be a sequence .* got str '0.9'"),
    "pulse_width_table Ds=20.0": (lambda: pulse_width_table(0.9, 20.0, [1e-4], 1e-4), ParameterTypeError,
                                  r"Ds must be a sequence"),
    "orbit_ratio_table phases=()": (lambda: orbit_ratio_table(0.9, [20.0], [1000.0], phases=()), ParameterError,
                                    r"phases must not be empty"),
    "ImpulseLaw(0.9, 1e308) ideal": (lambda: simulate_ideal(DampedMass(27.5), ImpulseLaw(0.9, 1e308), [-0.3, 20], 1.0),
                                     SimulationError, r"non-finite .* beta = 1e\+308"),
    "perturbed_plant k_err=nan": (lambda: perturbed_plant(_p(), k_err=float("nan")), ParameterError,
                                  r"k_err \(relative stiffness error"),
    "rigid_body_min_time braking='yes'": (lambda: rigid_body_min_time(1e-4, 4e-3, 4e-4, 1.0, braking="yes"),
                                          ParameterTypeError, r"braking must be True or False"),
    "between_study braking=True": (lambda: between_study(braking=True), ParameterTypeError,
                                   r"braking must be a sequence of bools"),
    "between_study solvers='HIGHS'": (lambda: between_study(solvers="HIGHS"), ParameterTypeError,
                                      r"solvers must be a sequence of solver names"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_review_case_gives_a_clear_error(case):
    call, exc, words = CASES[case]
    with pytest.raises(exc, match=words):
        call()


def test_dense_refuses_a_huge_grid_before_allocating(short_run):
    with pytest.raises(ParameterError, match=r"n must be an integer in \[2, 10,000,000\], got 10000000000"):
        short_run.dense(10**10)
    t, x = short_run.dense(50)                          # a plotting grid still works
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.1) and x.shape == (2, len(t))


# --------------------------------------------------------------------------------------------
# the command line: lp --params (huge integers, deep nesting) and the T limits
# --------------------------------------------------------------------------------------------

def _lp_file(tmp_path, k_text: str):
    text = json.dumps(json.loads((_data_dir() / "two_mass.json").read_text()))
    text = text.replace('"value": 0.01,', '"value": ' + k_text + ",", 1)
    f = tmp_path / "p.json"
    f.write_text(text)
    return str(f)


def _data_dir():
    from pathlib import Path
    import workbook
    return Path(workbook.__file__).parent / "data"


@pytest.mark.parametrize("k_text, words", [
    ("1" + "0" * 400, r"parameter 'k' must be a finite number, got an integer of 401 digits"),
    ("1" * 5000, r"parameter 'k' must be a finite number, got an integer of 5000 digits"),
    ("[" * 100000 + "]" * 100000, r"nested too deeply"),
])
def test_lp_params_file_gives_one_clear_line(tmp_path, capsys, k_text, words):
    rc = main(["lp", "--params", _lp_file(tmp_path, k_text), "--out", str(tmp_path / "o.csv"), "--fast"])
    err = capsys.readouterr().err
    assert rc == 1 and "Traceback" not in err
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1
    assert __import__("re").search(words, err)


@pytest.mark.parametrize("option, value, words", [
    ("--coarse-T", "1e300", r"coarse_T must be <= the rigid-body minimum time"),
    ("--T", "1e300", r"T must be <= the rigid-body minimum time"),
    ("--T", "1e-300", r"T = 1e-300 s is too small"),
])
def test_lp_time_steps_out_of_scale(tmp_path, capsys, option, value, words):
    rc = main(["lp", "--out", str(tmp_path / "o.csv"), "--fast", option, value])
    err = capsys.readouterr().err
    assert rc == 1 and "raise the time limit" not in err
    assert __import__("re").search(words, err)
    assert not (tmp_path / "o.csv").exists()


# --------------------------------------------------------------------------------------------
# numbers at the edge of the float range: the closed forms keep their limits
# --------------------------------------------------------------------------------------------

def test_subnormal_damping_moves_as_the_undamped_mass():
    """``D = 5e-324`` is the undamped mass to within 1e-300: x = x0 + v0 t, the crossing at -x0 / v0."""
    r = simulate_ideal(DampedMass(5e-324), ImpulseLaw(0.9, 20.0), [-0.3, 20.0], 0.5)
    assert np.allclose(r.evaluate(0.0), [-0.3, 20.0])
    assert np.allclose(r.evaluate(0.01), [-0.3 + 20.0 * 0.01, 20.0])
    first = r.events[0]
    assert first.control == "i" and first.t == pytest.approx(0.3 / 20.0, rel=1e-12)
    assert first.v_after == pytest.approx(20.0 * (1 - 2 * 0.9))            # eq. (12): v -> (1 - 2 alpha) v


@pytest.mark.parametrize("D", [5e-324, 1e-200, 1e-9])
def test_exact_step_with_tiny_damping_is_the_undamped_step(D):
    x0, v0, u, h = -0.3, 20.0, 5.0, 0.1
    x, v = DampedMass.exact_step(x0, v0, u, D, h)
    assert x == pytest.approx(x0 + v0 * h + u * h * h / 2, rel=1e-7)
    assert v == pytest.approx(v0 + u * h, rel=1e-7)
    fm = DampedMass(D).free_motion([x0, v0], [0.0, h])
    assert np.allclose(fm[:, 1], [x0 + v0 * h, v0], rtol=1e-7)


# --------------------------------------------------------------------------------------------
# property tests per family
# --------------------------------------------------------------------------------------------

@SETTINGS
@given(ANY)
def test_booleans_are_booleans(params, value):
    """braking of LPSpec and rigid_body_min_time: True/False accepted and kept, anything else refused."""
    spec = _tried("booleans", LPSpec, params, braking=value)
    if spec is not None:
        assert isinstance(value, (bool, np.bool_)) and spec.braking is bool(value)
    rb = _tried("booleans", rigid_body_min_time, 1e-4, 4e-3, 4e-4, 1.0, braking=value)
    assert (rb is not None) == isinstance(value, bool)
    assert (_tried("booleans", check_callback, value, "progress") is not None) == (isinstance(value, bool))


NAMES = st.one_of(ANY, st.sampled_from(["HIGHS", "CLARABEL", "SCS", "highs", ""]),
                  st.lists(st.sampled_from(["HIGHS", "CLARABEL", "SCS", "GLPK", 1, None]), max_size=3),
                  st.tuples(st.sampled_from(["HIGHS", "SCIPY"])))


@SETTINGS
@given(NAMES, st.one_of(ANY, st.sampled_from(["nominal", "robust", "sparse", "lifted"])))
def test_names_are_names(params, solvers, name):
    """solvers, design and form of LPSpec: a known name (or sequence of them) or a clear error."""
    spec = _tried("names", LPSpec, params, solvers=solvers)
    if spec is not None:
        assert not isinstance(solvers, str) and list(spec.solvers) == list(solvers) and spec.solvers
        assert all(s in ("CLARABEL", "HIGHS-ipm", "HIGHS", "SCIPY", "SCS") for s in spec.solvers)
    spec = _tried("names", LPSpec, params, design=name)
    assert (spec is not None) == (name in ("nominal", "robust") and isinstance(name, str))
    spec = _tried("names", LPSpec, params, form=name)
    assert (spec is not None) == (name in ("sparse", "lifted") and isinstance(name, str))


@SETTINGS
@given(st.one_of(ANY, st.lists(st.floats(min_value=0.51, max_value=0.99), max_size=3)))
def test_sequences_are_sequences(values):
    """check_sequence, the one check behind alphas, rates, Ds, widths, phases, solvers and u_maxes."""
    out = _tried("sequences", check_sequence, values, "alphas")
    if out is not None:
        assert not isinstance(values, (str, bytes, dict)) and len(out) >= 1 and out == list(values)
    names = _tried("sequences", check_names, values, ("a", "b"), "only")
    if names is not None:
        assert all(v in ("a", "b") for v in names)


@SETTINGS
@given(st.one_of(ANY, st.tuples(ANY, ANY), st.lists(st.floats(min_value=-1e-2, max_value=1e-2), max_size=4)))
def test_profile_bounds_are_a_pair(u_bounds):
    """write_profile_csv's u_bounds: a finite pair containing the profile, or a clear error."""
    out = _tried("sequences", write_profile_csv, "-", [0.0, 1e-3], 0.01, u_bounds=u_bounds)
    if out is not None and u_bounds is not None:          # None: the profile's own range
        assert np.shape(u_bounds) == (2,) and u_bounds[0] <= 0.0 and u_bounds[1] >= 1e-3


@SETTINGS
@given(st.one_of(st.integers(min_value=-5, max_value=10**40), ANY))
def test_sizes_are_refused_before_allocating(short_run, n):
    """dense(n) and the size budgets: a result of the asked size or a clear error, nothing allocated first."""
    out = _tried("sizes", short_run.dense, n)
    if out is not None:
        assert 2 <= n <= 10_000_000 and len(out[0]) >= n
    if isinstance(n, (int, float)) and not isinstance(n, bool):
        steps = _tried("sizes", check_size, n, "steps", 1e6)
        assert (steps is not None) == (n <= 1e6)


@settings(max_examples=60, deadline=None, derandomize=True, database=None)   # bounded by the budgets
@given(st.floats(min_value=1e-12, max_value=1e12), st.floats(min_value=1e-12, max_value=1e3))
def test_damping_profiles_have_a_budget(t_end, step):
    prof = _tried("sizes", PiecewiseConstantDamping.staircase, lambda t: 1.0 + 0 * t, t_end, step)
    n = round(t_end / step)
    assert (prof is not None) == (1 <= n <= 1_000_000)
    if prof is not None:
        assert len(prof.values) == n


@settings(max_examples=60, deadline=None, derandomize=True, database=None)   # bounded by the budgets
@given(st.floats(min_value=1e-3, max_value=1e300))
def test_stickslip_has_a_budget(params, t_final):
    plant = params.plant()
    res = _tried("sizes", simulate_stickslip, plant, [1e-3] * 3, 0.01, t_final=max(t_final, 0.03))
    if res is not None:
        assert res.t_final == pytest.approx(max(t_final, 0.03)) and np.all(np.isfinite(res.x_samples))


@SETTINGS
@given(ANY, ANY)
def test_checks_of_the_validation_layer(value, other):
    """check_bool / check_choice / check_int: the value back, or the package's error naming the parameter."""
    for f, args in ((check_bool, (value, "flag")), (check_choice, (value, ("a", "b"), "kind")),
                    (check_int, (value, "n", 1, 100))):
        try:
            out = f(*args)
        except (ParameterError, ParameterTypeError) as exc:
            TRIED["validation layer"]["clear error"] += 1
            assert args[-1] if isinstance(args[-1], str) else True
            assert any(w in str(exc) for w in ("flag", "kind", "n must"))
            continue
        TRIED["validation layer"]["valid"] += 1
        if f is check_bool:
            assert isinstance(value, bool) and out is value
        elif f is check_choice:
            assert out in ("a", "b")
        else:
            assert isinstance(value, int) and not isinstance(value, bool) and 1 <= out <= 100


# --------------------------------------------------------------------------------------------
# explorers: a slider set directly or through set() is refused off its range, never clamped
# --------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def controls():
    import ipywidgets as w
    from workbook.viz.explorers.sliders import strict_control
    return {
        "alpha": strict_control(w.FloatSlider, "alpha", value=0.9, min=0.51, max=0.99, step=0.01),
        "D": strict_control(w.FloatRangeSlider, "D", value=(20.0, 35.0), min=1.0, max=80.0, step=0.5),
        "v_stop": strict_control(w.FloatLogSlider, "v_stop", value=0.05, base=10, min=-4, max=0),
        "kind": strict_control(w.ToggleButtons, "kind", options=["exact", "sampled"], value="exact"),
    }


SLIDER_VALUES = st.one_of(ANY, st.floats(min_value=-100, max_value=100), st.floats(min_value=0.4, max_value=1.1),
                          st.floats(min_value=1e-5, max_value=2.0),
                          st.tuples(st.floats(min_value=-10, max_value=100), st.floats(min_value=-10, max_value=100)),
                          st.sampled_from(["exact", "sampled", "fast"]))


@settings(max_examples=300, deadline=5000, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.sampled_from(["alpha", "D", "v_stop", "kind"]), SLIDER_VALUES)
def test_slider_values_set_directly(controls, name, value):
    c = controls[name]
    before = c.value

    def assign():
        c.value = value
        return True

    if _tried("explorer sliders", assign) is None:
        assert c.value == before                       # refused: nothing changed
        return
    shown = c.value
    if name == "kind":
        assert shown == value
    elif name == "D":
        assert tuple(shown) == pytest.approx(tuple(value)) and 1.0 <= value[0] <= value[1] <= 80.0
    else:
        lo, hi = (0.51, 0.99) if name == "alpha" else (1e-4, 1.0)
        assert shown == pytest.approx(value) and lo * (1 - 1e-9) <= value <= hi * (1 + 1e-9)   # not clamped
    c.value = before


@pytest.fixture(scope="module")
def explorer():
    from workbook.viz.explorers.explorer_partI import PartIExplorer
    return PartIExplorer()


@pytest.mark.parametrize("kw, exc, words", [
    (dict(kind="fast"), ParameterError, r"kind must be one of \['exact', 'sampled'\], got 'fast'"),
    (dict(D=(30, 20)), ParameterError, r"D must satisfy low <= high \(D_min <= D_max\), got \(30, 20\)"),
    (dict(D=25.0), ParameterError, r"D must be a pair \(low, high\) on its slider \[1, 80\], got 25.0"),
    (dict(alpha=True), ParameterError, r"alpha must be a finite number, got True"),
])
def test_explorer_set_refuses(explorer, kw, exc, words):
    before = {k: v.value for k, v in explorer.sliders.items()}
    with pytest.raises(exc, match=words):
        explorer.set(**kw)
    assert {k: v.value for k, v in explorer.sliders.items()} == before


def test_explorer_slider_assigned_directly_is_refused_not_clamped(explorer):
    with pytest.raises(ParameterError, match=r"alpha must lie on its slider, in \[0.51, 0.99\], got 5.0"):
        explorer.sliders["alpha"].value = 5.0
    assert explorer.sliders["alpha"].value == 0.9
    explorer.sliders["alpha"].value = 0.6                           # a value on the slider is taken as it is
    assert explorer.params["alpha"] == 0.6


def test_count_of_tried_inputs(capsys):
    """Report how many inputs each family tried and how they ended (runs last in this file)."""
    if not TRIED:
        pytest.skip("run together with the property tests to count their inputs")
    with capsys.disabled():
        print("\nbad inputs per family (property tests):")
        for fam, c in sorted(TRIED.items()):
            print(f"  {fam}: {sum(c.values())} calls, {c['valid']} valid results, {c['clear error']} clear errors, "
                  "0 other exceptions")
