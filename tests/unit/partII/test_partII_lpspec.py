"""Part II: the LP specification (LPSpec), validated once when made, and the explorer's search budget."""
import dataclasses

import numpy as np
import pytest

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.partII import FAST_SOLVERS, design_model, min_time, solve_profile
from workbook.partII import rigid_body_min_time as rigid_bound
from workbook.partII.lp.lpsize import problem_size
from workbook.partII.lp.solvers import LPSpec, solve_lp


@pytest.mark.parametrize("field, value, error, match", [
    ("design", "fancy", ParameterError, r"design must be one of \('nominal', 'robust'\), got 'fancy'"),
    ("T", -1e-3, ParameterError, r"T must be > 0, got -0.001"),
    ("T", "1 ms", ParameterTypeError, r"T must be a real number"),
    ("form", "dense", ParameterError, r"form must be one of \('sparse', 'lifted'\), got 'dense'"),
    ("block", 0, ParameterError, r"block must be an integer >= 1, got 0"),
    ("block", 2.0, ParameterTypeError, r"block must be an integer >= 1"),
    ("eps_velocity", -1e-4, ParameterError, r"eps_velocity must be >= 0"),
    ("eps_torque", -1.0, ParameterError, r"eps_torque must be >= 0"),
    ("braking", "yes", ParameterTypeError, r"braking must be True or False"),
    ("solvers", (), ParameterError, r"solvers must name at least one solver"),
    ("solvers", ("CLARABEL", "GLPK"), ParameterError, r"unknown solver 'GLPK'; use HIGHS, HIGHS-ipm, CLARABEL or SCS"),
    ("solvers", "HIGHS", ParameterTypeError, r"solvers must be a sequence of solver names"),
    ("time_limit", 0.0, ParameterError, r"time_limit must be > 0, got 0.0"),
    ("max_nonzeros", 0, ParameterError, r"max_nonzeros must be an integer >= 1, got 0"),
    ("x_f", -1.0, ParameterError, r"x_f must be > 0, got -1.0"),
    ("use_model", "model", ParameterTypeError, r"model must be a DesignModel"),
])
def test_every_field_is_checked_when_made(small, field, value, error, match):
    with pytest.raises(error, match=match):
        LPSpec(small, **{field: value})


def test_params_must_be_a_parameter_set():
    with pytest.raises(ParameterTypeError, match="params must be a TwoMassParameters"):
        LPSpec({"fc": 1.0})


def test_defaults_are_resolved_and_the_spec_is_frozen(small):
    spec = LPSpec(small, solvers=["HIGHS"], braking=np.bool_(True))
    assert (spec.T, spec.x_f, spec.eps_velocity) == (small.T, small.x_f, small.eps_velocity)
    assert spec.solvers == ("HIGHS",) and spec.braking is True and spec.model.T == spec.T
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.T = 1e-3
    assert dataclasses.replace(spec, T=1e-3).model.T == 1e-3          # a new spec: its own model
    assert spec == LPSpec(small, solvers=("HIGHS",), braking=True)


@pytest.mark.parametrize("design, T, x_f", [("nominal", None, None), ("robust", 2e-3, 0.3)])
def test_the_model_is_design_model_bit_for_bit(small, design, T, x_f):
    spec = LPSpec(small, design=design, T=T, x_f=x_f)
    ref = design_model(small, T, design, x_f=x_f)
    for name in ("Ad", "Bd", "x0", "x_target"):
        assert np.array_equal(getattr(spec.model, name), getattr(ref, name)), name
    for name in ("design", "T", "i_vel", "state_names", "state_units", "params"):
        assert getattr(spec.model, name) == getattr(ref, name), name


@pytest.mark.parametrize("braking", [False, True])
def test_rigid_bound_is_formulations_bit_for_bit(small, braking):
    p = small
    assert LPSpec(p, braking=braking).rigid_bound() == rigid_bound(p.J1 + p.J2, p.Umax, p.fc, p.x_f, braking)


def test_rigid_bound_outside_the_float_range_is_an_error(small):
    tiny = small.replace(J1=1e-300, J2=1e-300, Umax=1e300, fs=1e-3, fc=1e-3)
    spec = LPSpec(tiny, use_model=design_model(small))      # a model given: no ZOH of the extreme plant
    with pytest.raises(ParameterError, match="rigid-body bound .* not be finite"):
        spec.rigid_bound()


def test_at_another_T_keeps_the_rest(small):
    spec = LPSpec(small, design="robust", solvers=FAST_SOLVERS, time_limit=3.0, x_f=0.04)
    coarse = spec.at(2e-2, "coarse_T")
    assert coarse.T == coarse.model.T == 2e-2 and spec.T == spec.model.T == small.T
    assert dataclasses.replace(coarse, T=spec.T) == spec
    assert np.array_equal(coarse.model.Ad, design_model(small, 2e-2, "robust", x_f=0.04).Ad)
    with pytest.raises(ParameterError, match="coarse_T must be > 0, got -1.0"):
        spec.at(-1.0, "coarse_T")


def test_a_given_model_sets_T_and_x_f(small):
    m = design_model(small, 2e-3, "robust", x_f=0.04)
    spec = LPSpec(small, design="robust", use_model=m)
    assert spec.model is m and (spec.T, spec.x_f) == (2e-3, 0.04)
    assert spec.at(4e-3).model.T == 4e-3
    with pytest.raises(ParameterError, match="design must be the model's, 'robust', got 'nominal'"):
        LPSpec(small, use_model=m)
    with pytest.raises(ParameterError, match="T must be the model's"):
        LPSpec(small, design="robust", T=1e-3, use_model=m)
    a = solve_profile(small, 60, T=1.0, design="nominal", model=m, solvers=FAST_SOLVERS)   # the model's T, design
    b = solve_lp(LPSpec(small, design="robust", T=2e-3, x_f=0.04, solvers=FAST_SOLVERS), 60)
    assert a.T == 2e-3 and a.model is m and a.status == b.status and a.miss == b.miss


def test_size_and_the_size_limit(small):
    spec = LPSpec(small, design="robust", form="sparse", block=7, max_nonzeros=10_000)
    assert spec.size(300) == problem_size(6, 300, "sparse", 7)
    with pytest.raises(ParameterError, match=r"LP too large, not built: T = 0.005 s, N = 3000 samples"):
        solve_lp(spec, 3000)


def test_solve_lp_takes_the_search_time_limit(small):
    spec = LPSpec(small, solvers=FAST_SOLVERS)
    r = solve_lp(spec, 40, time_limit=1e-9)          # the limit given, not spec.time_limit: no solver started
    assert r.status == "time_limit" and r.attempts == []


def test_solver_names_are_checked_before_any_lp(small, monkeypatch):
    """An unknown solver late in the list used to fail only when reached; now the spec refuses it."""
    from workbook.partII.lp import solvers

    def no_build(*a, **k):
        raise AssertionError("the LP was built")
    monkeypatch.setattr(solvers, "build_problem", no_build)
    with pytest.raises(ParameterError, match="unknown solver 'glpk'"):
        min_time(small, solvers=("CLARABEL", "glpk"))


# -- the Part II explorer keeps the search's own budget -------------------------------------

def test_explorer_passes_its_budget_and_shows_the_searchs_error():
    from workbook.viz import PartIIExplorer
    ex = PartIIExplorer(budget=1e-9)              # no LP fits: the search's SolverError, no profile
    assert ex.verification is None and ex.progress.bar_style == "danger"
    assert "no profile: undecided because of limits: time budget of 1e-09 s exhausted" in ex.status.value


def test_explorer_shows_a_stopped_search_as_an_upper_bound(monkeypatch):
    import workbook.partII as p2
    from workbook.viz import PartIIExplorer
    real, seen = p2.min_time, []

    def stopped(*args, **kw):
        seen.append(kw["time_budget"])
        r = real(*args, **kw)
        return dataclasses.replace(r, stopped_by="time budget of 7 s exhausted after 3 LPs, bracket [1, 2]")
    monkeypatch.setattr(p2, "min_time", stopped)
    ex = PartIIExplorer(budget=7.0)
    assert seen == [7.0] and ex.verification is not None and ex.progress.bar_style == "warning"
    assert ex.status.value.startswith("<b style='color:#c00000'>search stopped early (time budget of 7 s "
                                      "exhausted after 3 LPs, bracket [1, 2]): t_min is an upper bound</b>; t_min = ")
