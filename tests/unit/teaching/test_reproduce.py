"""The reproduce report: the README's copy is current, and its headline numbers hold against
independent references (a second method or a closed form computed here, never the report's own code)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from workbook.teaching.cli import main
from workbook.teaching.reproduce import markdown_table, report

ROOT = Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.slow          # the whole report is computed once for this file (about 10 s)
REQUIRED = ("partII.t_min_nominal_s", "partII.t_min_robust_s", "partII.t_min_braking_s", "partII.rigid_bound_s",
            "partII.t_min_nominal_T5ms_s", "partII.residual_exact_nominal_k+1pct_rad",
            "partII.residual_exact_robust_k+1pct_rad", "partII.miss_exact_fc+1pct_rad",
            "partII.mc25_final_error_spread_openloop_rad", "partII.mc25_final_error_spread_feedback_rad",
            "mip.driessen_sadegh_ex1_t_f_s", "partI.impulses_alpha0.9", "partI.impulses_alpha0.6",
            "partI.frf_d_per_s", "partI.frf_d_friction_bias_per_s", "partI.frf_b")


@pytest.fixture(scope="module")
def records():
    return report()


@pytest.fixture(scope="module")
def r(records):
    return {x.key: x for x in records}


def test_keys_and_statuses(records, r):
    for key in REQUIRED:
        assert key in r, key
    assert len(r) == len(records)                                   # stable, unique keys
    for x in records:
        assert x.status in ("agrees", "differs", "not in the paper") and x.why and x.notebook
        assert math.isfinite(x.ours)
        assert (x.paper is None) == (x.status == "not in the paper")


def _shown(text: str) -> float:
    return float(text)


def _half_unit(text: str) -> float:
    """Half a unit in the last digit shown (``0.000449`` -> 5e-7, ``2.205`` -> 5e-4)."""
    mant = text.lower().split("e")[0].lstrip("-")
    exp = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 0.5 * 10.0 ** (exp - decimals)


def _rows(block: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in block.splitlines()
            if line.startswith("| `")]


def test_readme_copy_is_current(records):
    """The README's table is the current output: text exactly, each number within its precision.

    A number shown in the README may differ from this machine's value by half a unit in its last
    digit plus the key's tolerance (a solver-dependent value moves between machines; its digits
    are still those the README shows)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("<!-- reproduce:begin -->\n", 1)[1].split("\n<!-- reproduce:end -->", 1)[0]
    fresh = markdown_table(records)
    hint = "run `python -m workbook reproduce --markdown` and paste it"
    readme_rows, fresh_rows = _rows(block), _rows(fresh)
    assert [r[0] for r in readme_rows] == [r[0] for r in fresh_rows], hint
    for old, new, rec in zip(readme_rows, fresh_rows, records):
        assert old[2:] == new[2:], f"{rec.key}: {hint}"
        shown = _shown(old[1])
        assert abs(shown - rec.ours) <= _half_unit(old[1]) + rec.rel_tol * abs(rec.ours), (rec.key, old[1], rec.ours)
    assert block.split("\n\n", 1)[1] == fresh.split("\n\n", 1)[1], f"the precision legend: {hint}"


def test_readme_check_tolerates_a_value_within_its_precision(records):
    """The comparison above accepts a value moved within its tolerance and refuses one moved beyond it."""
    from workbook.teaching.reproduce import shown_digits
    rec = next(r for r in records if r.precision == "solver")
    digits = shown_digits(rec.rel_tol)
    for factor, ok in ((1 + 0.5 * rec.rel_tol, True), (1 + 3 * rec.rel_tol, False)):
        shown = f"{rec.ours * factor:.{digits}g}"
        assert (abs(_shown(shown) - rec.ours) <= _half_unit(shown) + rec.rel_tol * abs(rec.ours)) is ok
    assert _half_unit("0.000449") == pytest.approx(5e-7) and _half_unit("2.205") == pytest.approx(5e-4)
    assert _half_unit("1.9e-04") == pytest.approx(5e-6) and _half_unit("12") == pytest.approx(0.5)


def test_every_record_states_its_precision(records):
    from workbook.teaching.reproduce import PRECISION
    for r in records:
        assert r.precision in PRECISION, r.key
        assert 0 < r.rel_tol < 1, r.key
        if r.precision != "bisection":
            assert r.rel_tol == PRECISION[r.precision][0], r.key


def test_compare_reports(records, tmp_path, capsys):
    """Two reports agree within precision; a value moved beyond its tolerance, a changed status or a missing
    key is named (the check CI runs between BLAS kernels)."""
    import dataclasses
    from workbook.teaching.reproduce import compare, write_json
    assert compare(records, records) == []
    moved = [dataclasses.replace(r, ours=r.ours * (1 + 0.5 * r.rel_tol)) for r in records]
    assert compare(records, moved) == []
    far = [dataclasses.replace(r, ours=r.ours * (1 + 2 * r.rel_tol)) if i == 3 else r for i, r in enumerate(records)]
    problems = compare(records, far)
    assert len(problems) == 1 and records[3].key in problems[0] and "precision" in problems[0]
    flipped = [dataclasses.replace(r, status="differs") if i == 0 else r for i, r in enumerate(records)]
    assert any("status" in p for p in compare(records, flipped))
    assert any("keys differ" in p for p in compare(records, records[1:]))
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    write_json(a, records)
    write_json(b, far)
    assert main(["reproduce", "--compare", str(a), str(a)]) == 0
    assert main(["reproduce", "--compare", str(a), str(b)]) == 1
    assert records[3].key in capsys.readouterr().out
    (tmp_path / "bad.json").write_text("[1, 2]")
    assert main(["reproduce", "--compare", str(a), str(tmp_path / "bad.json")]) == 1
    assert "is not a reproduce report" in capsys.readouterr().err


def test_rigid_bound_by_integration(r):
    """The rigid body (J1 + J2) accelerating at (Umax - fc)/J, then coasting on fc, covers x_f (Euler steps)."""
    from workbook.partII import load_two_mass
    p = load_two_mass()
    a, d = (p.Umax - p.fc) / (p.J1 + p.J2), p.fc / (p.J1 + p.J2)
    t_min = r["partII.rigid_bound_s"].ours
    t1 = t_min * d / (a + d)                          # the velocity peaks where a t1 = d (t_min - t1)
    h = 1e-6
    t = np.arange(0.0, t_min, h)
    v = np.where(t < t1, a * t, a * t1 - d * (t - t1))
    assert v[-1] == pytest.approx(0.0, abs=2 * a * h) and np.sum(v) * h == pytest.approx(p.x_f, rel=1e-4)
    assert r["partII.t_min_nominal_s"].ours >= t_min
    assert r["partII.rigid_bound_braking_s"].ours <= r["partII.t_min_braking_s"].ours < r["partII.t_min_nominal_s"].ours


def test_headline_profiles_land_on_the_exact_plant(r):
    """Every headline minimum time belongs to a profile that reaches the target on the exact plant."""
    from workbook.partII import load_two_mass, min_time, verify_profile
    p = load_two_mass()
    for key, kw in (("partII.t_min_nominal_s", {}), ("partII.t_min_robust_s", {"design": "robust"}),
                    ("partII.t_min_braking_s", {"braking": True}), ("partII.t_min_nominal_T5ms_s", {"T": 0.005})):
        res = min_time(p, **kw)
        assert res.t_min == pytest.approx(r[key].ours)
        v = verify_profile(p, res.u, res.T, t_after=0.0)
        assert np.abs(v.final_error[:2]).max() < 1e-6, key
        below = [h for h in res.history if h.N == res.N - 1]
        assert below and below[0].feasible is False or res.N - 1 < res.lower_bound / res.T, key


def test_exact_residual_against_fine_time_stepping(r):
    """The exact stick-slip residual at +1 % k against the independent fine-step reference."""
    from workbook.partII import load_two_mass, min_time, residual_vibration, simulate_timestepping
    p = load_two_mass()
    res = min_time(p)
    pl = p.plant(k=1.01 * p.k)
    t, x = simulate_timestepping(pl, res.u, res.T, dt=2e-6)
    ref = residual_vibration(pl, x[:, -1])
    assert r["partII.residual_exact_nominal_k+1pct_rad"].ours == pytest.approx(ref, rel=0.05)
    # the linear model's residual is a different (smaller) number: the two must not be confused
    assert r["partII.residual_linear_nominal_k+1pct_rad"].ours < 0.5 * ref


def test_linear_friction_miss_is_the_sensitivity_sum(r):
    """-sum A^(N-k) B dfc (eq. (5) differentiated) for a +1 % fc error, summed here from the matrices."""
    from workbook.partII import discretize, load_two_mass, min_time
    p = load_two_mass()
    res = min_time(p)
    Ad, Bd = discretize(p.plant().A, p.plant().B, res.T)
    s, M = np.zeros(4), np.eye(4)
    for _ in range(res.N):
        s += M @ Bd
        M = Ad @ M
    assert r["partII.miss_linear_fc+1pct_rad"].ours == pytest.approx(abs(s[0]) * 0.01 * p.fc, rel=1e-6)
    assert r["partII.miss_exact_fc+1pct_rad"].ours > 3 * r["partII.miss_linear_fc+1pct_rad"].ours


def test_feedback_halves_the_spread_and_mip_respects_the_analytic_bound(r):
    assert r["partII.mc25_final_error_spread_feedback_rad"].ours <= 0.5 * r["partII.mc25_final_error_spread_openloop_rad"].ours
    # the free-switching optimum is the closed form; every uniform grid lies above it (the MILP is exact)
    assert r["mip.driessen_sadegh_ex1_t_f_s"].ours == pytest.approx((1 + 2 * math.sqrt(7)) / 3, rel=1e-12)
    for N in (20, 40, 100):
        assert r[f"mip.grid_N{N}_t_f_s"].ours >= r["mip.driessen_sadegh_ex1_t_f_s"].ours
    # the LP's continuous minimum time: inside the last sample of the search, near CasADi's 0.720344 s
    t_c = r["partII.t_min_continuous_s"].ours
    assert r["partII.t_min_nominal_s"].ours - 1e-3 < t_c <= r["partII.t_min_nominal_s"].ours
    assert t_c == pytest.approx(0.720344, abs=2e-5)
    # the analytic time (1 + 2 sqrt 7) / 3 s, derived in notebook 15
    assert r["mip.driessen_sadegh_ex1_analytic_s"].ours == pytest.approx((1 + 2 * math.sqrt(7)) / 3, rel=1e-12)


def test_impulse_counts_and_frf(r):
    """Lower alpha needs fewer impulses (the paper's claim for Fig. 6); the FRF fit is near the simulated model."""
    assert r["partI.impulses_alpha0.6"].ours < r["partI.impulses_alpha0.9"].ours
    from workbook.partI import load_linear_axis
    p = load_linear_axis()
    # the fitted damping is the friction-biased one (statistical linearisation), not the d the axis is built with
    assert r["partI.frf_d_per_s"].ours == pytest.approx(r["partI.frf_d_friction_bias_per_s"].ours, rel=0.02)
    assert r["partI.frf_d_per_s"].ours > 1.05 * p.D and r["partI.frf_d_per_s"].status == "differs"
    assert r["partI.frf_b"].ours == pytest.approx(p.gain, rel=0.05)


def test_json_output(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["reproduce", "--only", "partII.times", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {d["key"] for d in data} >= {"partII.t_min_nominal_s", "partII.rigid_bound_s"}
    assert set(data[0]) == {"key", "ours", "paper", "unit", "status", "why", "notebook", "precision", "rel_tol"}
    assert main(["reproduce", "--only", "nope"]) == 1
    assert "only must name sections" in capsys.readouterr().err


def test_keys_quoted_in_the_readme_exist(r):
    """Every reproduce key the README's prose quotes is a key of the report (no stale names)."""
    import re
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    prose = text.split("<!-- reproduce:begin -->")[0] + text.split("<!-- reproduce:end -->")[1]
    quoted = set(re.findall(r"`((?:partI|partII|mip)\.[A-Za-z0-9_.+\-]+)`", prose))
    pattern = [q for q in quoted if q.endswith("_*")]
    for q in quoted - set(pattern):
        assert q in r, q
    for q in pattern:
        assert any(k.startswith(q[:-1]) for k in r), q


def test_a_search_stopped_by_a_limit_is_refused_not_reported():
    """On a slow or loaded machine a wall-clock budget can end a search early; its number would then
    differ from another machine's, so the report refuses it (the kernel test compares reports)."""
    from types import SimpleNamespace as NS

    from workbook.core.errors import SolverError
    from workbook.partII.lp.mip import mip_min_time
    from workbook.teaching.reproduce import _settled
    for done in (NS(stopped_by=None), NS(status="converged"), NS(converged=True)):
        assert _settled(done, "x") is done
    cut = mip_min_time(16, tol=1e-6, time_budget=1e-9)
    for stopped in (NS(stopped_by="time_budget"), NS(status="time_budget"), NS(status="lp_budget"), cut):
        with pytest.raises(SolverError, match="stopped on a limit"):
            _settled(stopped, "search")
