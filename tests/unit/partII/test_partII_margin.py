"""Braking and the creep margin (notebook 16): LP feasibility, bounds, exact-plant checks, checkers, CLI."""
from __future__ import annotations

import math

import numpy as np
import pytest

from workbook.partII import load_two_mass, min_time, read_profile_csv, verify_profile
from workbook.partII import rigid_body_min_time as rigid_bound
from workbook.partII.experiments.creep_margin import deficit_bound, eps_cap, eps_rule, linear_miss, margin_row, velocity_deficit
from workbook.partII.lp.model import design_model, predict_states


@pytest.fixture(scope="module")
def p():
    return load_two_mass()


@pytest.fixture(scope="module")
def plain(p):
    return min_time(p)


@pytest.fixture(scope="module")
def braking(p):
    return min_time(p, braking=True)


def test_braking_profile_is_feasible_and_between_the_bounds(p, plain, braking):
    u = braking.u
    assert u.min() < -0.5 * p.Umax and u.max() <= p.Umax and u.min() >= -p.Umax     # it does brake
    x = predict_states(braking.lp.model.Ad, braking.lp.model.Bd, u, p.fc, np.zeros(4))
    assert np.allclose(x[:, -1], p.x_target, atol=1e-7)                              # eq. (6)
    assert x[2, 1:-1].min() >= p.eps_velocity * (1 - 1e-6)                            # eq. (7)
    J = p.J1 + p.J2
    rb, rb0 = rigid_bound(J, p.Umax, p.fc, p.x_f, True), rigid_bound(J, p.Umax, p.fc, p.x_f)
    assert rb.t_min <= braking.t_min <= plain.t_min
    assert braking.lower_bound == rb.t_min and plain.lower_bound == rb0.t_min
    # closed form, independent of the bang-bang construction: x_f = v^2/2a + v^2/2d at the switch
    a, d = (p.Umax - p.fc) / J, (p.Umax + p.fc) / J
    assert math.isclose(rb.t_min, math.sqrt(2 * p.x_f * (a + d) / (a * d)), rel_tol=1e-12)
    assert math.isclose(rb0.t_min, math.sqrt(2 * p.x_f * (a + p.fc / J) / (a * p.fc / J)), rel_tol=1e-12)


def test_braking_profile_lands_on_the_exact_plant(p, braking):
    v = verify_profile(p, braking.u, braking.T)
    assert np.max(np.abs(v.final_error)) < 1e-6
    assert v.slip_neg_time == 0.0 and not [s for s in v.stuck_intervals if s[0] < v.t_f - 1e-9]


def test_eps_cap_separates_feasible_from_infeasible(p):
    from workbook.partII import solve_profile
    for braking, N in ((False, 760), (True, 400)):
        c = eps_cap(p, braking=braking)
        assert solve_profile(p, N, eps_velocity=0.97 * c, braking=braking).feasible is True
        assert solve_profile(p, N, eps_velocity=1.03 * c, braking=braking).feasible is False


def test_deficit_matches_the_fc_sensitivity_and_its_bound(p):
    from workbook.partII import fc_sensitivity
    m = design_model(p)
    d = velocity_deficit(p, 721)
    assert math.isclose(d[-1], -fc_sensitivity(m.Ad, m.Bd, 721)[2], rel_tol=1e-12)
    t = p.T * np.arange(722)
    assert np.all(d <= deficit_bound(p, t) * (1 + 1e-6) + 1e-9)                      # (C3)
    assert np.all(d <= deficit_bound(p, t, spring=False) + 1e-9)
    assert d.max() > 0.9 * deficit_bound(p, t[-1])                                   # and not loose


def test_rule_survives_where_the_default_sticks(p):
    """No braking, +0.1 % fc; braking, +3 % fc: the rule's eps survives, the default eps does not."""
    for braking, rel, N in ((False, 1e-3, 721), (True, 3e-2, 354)):
        eps = eps_rule(p, rel * p.fc, N)
        assert eps < eps_cap(p, braking=braking)
        good = margin_row(p, eps, braking=braking, fc_errors=(rel,), k_errors=())
        bad = margin_row(p, p.eps_velocity, braking=braking, fc_errors=(rel,), k_errors=())
        assert good.survives(rel) and not bad.survives(rel), (braking, good.fc_rest, bad.fc_rest)
        assert math.isclose(good.fc_linear[rel], abs(linear_miss(p, good.N, rel)), rel_tol=1e-12)
        assert bad.fc_rest[rel] > 2 * bad.fc_linear[rel]


def test_vertex_and_interior_point_differ(p):
    ip = margin_row(p, 1e-4, ("CLARABEL",), fc_errors=(1e-3,), k_errors=())
    vx = margin_row(p, 1e-4, ("HIGHS",), fc_errors=(1e-3,), k_errors=())
    assert vx.min_omega1_samples == pytest.approx(1e-4, rel=1e-3)                    # on the bound (vertex)
    assert ip.min_omega1_samples > 3e-4                                              # inside (central)
    assert ip.fc_rest[1e-3] > 20 * vx.fc_rest[1e-3]                                  # and they fail differently


def test_checkers(p, capsys):
    """The checkers of notebook 16 (``workbook.teaching.exercises.partII_margin``), through the front end."""
    from workbook.core.errors import ParameterError
    from workbook.teaching.exercises import check

    def status(eid, answer):
        return check(eid, answer).status
    assert status("16.1", None) == "not attempted"
    assert status("16.3", None) == "not attempted"
    J = p.J1 + p.J2
    assert status("16.1", rigid_bound(J, p.Umax, p.fc, 2 * p.x_f, True).t_min) == "correct"
    assert status("16.1", rigid_bound(J, p.Umax, p.fc, 2 * p.x_f).t_min) == "wrong"    # no braking (the move is 2 x_f)
    assert status("16.1", "abc") == "wrong"
    assert status("16.2", 0.01 * p.fc * 3066) == "wrong"                          # no-braking linear miss
    assert status("16.3", {"eps": 1e-4, "braking": False}) == "wrong"
    assert status("16.3", {"eps": 1.0, "braking": False}) == "wrong"               # above the cap
    assert status("16.3", 0.03) == "wrong"                                         # not a dict
    assert "eq." in capsys.readouterr().out
    with pytest.raises(ParameterError):
        check("16.9", 1.0)


def test_cli_lp_braking_writes_negative_profile(tmp_path, capsys):
    from workbook.teaching.cli import main
    out = tmp_path / "x.csv"
    assert main(["lp", "--braking", "--out", str(out)]) == 0
    t, u, T = read_profile_csv(out)
    assert T == pytest.approx(1e-3) and u.min() < 0 and len(u) == len(t)
    assert "braking" in capsys.readouterr().out


def test_lifted_and_sparse_forms_agree_with_braking(p, braking):
    from workbook.partII import solve_profile
    for N, feasible in ((braking.N - 1, False), (braking.N + 6, True)):
        for form in ("sparse", "lifted"):
            r = solve_profile(p, N, form=form, braking=True)
            assert r.feasible is feasible, (N, form, r.status)
            if feasible:
                assert r.u.min() >= -p.Umax and r.u.min() < 0
