"""The CasADi peer of `bench --peers` solves the workbook's minimum-time problem with the sample time free."""
import subprocess
import sys

import numpy as np
import pytest

from workbook.core.errors import ParameterError, SolverError
from workbook.partII import continuous_min_time, discretize, load_two_mass, min_time, predict_states

pytest.importorskip("casadi")

from workbook.teaching.peers_casadi import casadi_min_time, casadi_zoh  # noqa: E402

#: IPOPT relaxes every inequality by 1e-8 (its ``bound_relax_factor``, absolute below 1; the input is scaled by
#: Umax, so relative to Umax there).
RELAX = 1e-8


@pytest.fixture(scope="module")
def p():
    return load_two_mass()


@pytest.fixture(scope="module")
def search(p):
    return min_time(p)


@pytest.fixture(scope="module")
def continuous(p, search):
    return continuous_min_time(p, search=search)


@pytest.fixture(scope="module")
def peer(p):
    return casadi_min_time(p)          # the default N: the search's at params.T


def test_closed_form_zoh_matches_the_matrix_exponential(p):
    """Phi(h), Gamma(h) read off expm([[A, B], [0, 0]] h), from a tenth of a sample to the whole motion."""
    from scipy.linalg import expm
    plant = p.plant()
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = plant.A, np.asarray(plant.B).reshape(-1)
    for h in (1e-4, 5e-4, 1e-3, 7.3e-3, 0.05, 0.3, 0.72):
        E = expm(M * h)
        Phi, Gam = casadi_zoh(h, p)
        scale = np.abs(E).max()
        assert np.abs(Phi - E[:4, :4]).max() <= 1e-12 * scale
        assert np.abs(Gam - E[:4, 4]).max() <= 1e-12 * scale


def test_peer_finds_the_continuous_minimum_time(p, search, continuous, peer):
    """Same N, same problem: t_f within the bracket tolerance of t*, above the LP's infeasible end."""
    assert peer.N == search.N == continuous.N == 721
    assert peer.status == "Solve_Succeeded"
    assert 0 < peer.iterations < 3000          # IPOPT iterated, and stopped before its limit (max_iter)
    assert continuous.status == "converged"
    assert abs(peer.t_f - continuous.t_min) <= continuous.tol
    assert continuous.t_lo < peer.t_f
    assert (search.N - 1) * search.T < peer.t_f <= search.N * search.T


def test_peer_profile_meets_the_constraints(p, peer):
    """Re-simulated with the workbook's ZOH at h = t_f / N: bounds, breakaway, omega1 >= eps, the target."""
    u, N = peer.u, peer.N
    assert u.shape == (N,)
    assert u.min() >= -RELAX * p.Umax and u.max() <= p.Umax * (1 + RELAX)
    assert u[0] >= p.fs - RELAX * p.Umax
    plant = p.plant()
    Ad, Bd = discretize(plant.A, plant.B, peer.h)
    x = predict_states(Ad, Bd, u, p.fc, np.zeros(4))
    assert x[2, 1:N].min() >= p.eps_velocity - RELAX
    assert np.abs(x[:, N] - [p.x_f, p.x_f, 0.0, 0.0]).max() <= 1e-6


def test_peer_script_runs_cold(p, peer):
    """The script alone, in a fresh interpreter, prints the warm peer's t_f."""
    code = casadi_min_time(p, N=peer.N, source=True)
    assert "import workbook" not in code
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert abs(float(r.stdout.split()[-1]) - peer.t_f) <= 1e-9


def test_peer_reports_an_unsolved_problem(p):
    """Five intervals cannot reach the target (far below the rigid-body bound's 666 ms at Umax): IPOPT says so."""
    with pytest.raises(SolverError, match="N = 5"):
        casadi_min_time(p, N=5)


def test_peer_checks_its_arguments(p):
    with pytest.raises(ParameterError, match="N"):
        casadi_min_time(p, N=1)
    with pytest.raises(ParameterError, match="T"):
        casadi_min_time(p, T=-1e-3)
    with pytest.raises(ParameterError, match="h"):
        casadi_zoh(0.0, p)
