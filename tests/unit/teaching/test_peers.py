"""The peers of `bench --peers` compute what the workbook computes (a ratio of times means nothing otherwise)."""
import subprocess
import sys

import numpy as np
import pytest

from workbook.core.errors import ParameterError
from workbook.partII import load_two_mass, min_time, simulate_stickslip
from workbook.teaching.peers import linprog_min_time, stickslip_solve_ivp


@pytest.fixture(scope="module")
def p():
    return load_two_mass()


@pytest.fixture(scope="module")
def nominal(p):
    return min_time(p, T=5e-3)


def test_solve_ivp_peer_matches_the_exact_simulator(p, nominal):
    """Nominal plant (slips throughout) and +2 % k (sticks and breaks away): the same final state."""
    for plant in (p.plant(), p.plant(k=1.02 * p.k), p.plant(fc=1.05 * p.fc)):
        t_f = len(nominal.u) * nominal.T + 0.4
        sim = simulate_stickslip(plant, nominal.u, nominal.T, t_final=t_f)
        peer = stickslip_solve_ivp(plant, nominal.u, nominal.T, t_final=t_f)
        assert np.allclose(peer, sim.final_state, rtol=0, atol=1e-8)


def test_solve_ivp_peer_sticks_where_the_exact_simulator_does(p):
    """A pulse below fs never breaks away; one above it moves mass 1 (both simulators)."""
    for amp in (0.9 * p.fs, 1.5 * p.fs):
        u = np.r_[np.full(20, amp), np.zeros(20)]
        sim = simulate_stickslip(p.plant(), u, 1e-3, t_final=0.2)
        peer = stickslip_solve_ivp(p.plant(), u, 1e-3, t_final=0.2)
        assert np.allclose(peer, sim.final_state, atol=1e-9)
        assert (abs(peer[0]) > 1e-6) == (amp > p.fs)


def test_linprog_peer_finds_the_same_minimum_N(p, nominal):
    assert linprog_min_time(p, T=5e-3) == nominal.N


def test_linprog_peer_script_runs_alone(p, nominal):
    code = linprog_min_time(p, T=5e-3, source=True)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout.split()[-1]) == nominal.N


def test_peers_check_their_arguments(p):
    with pytest.raises(ParameterError, match="t_final"):
        stickslip_solve_ivp(p.plant(), [p.fs * 2] * 3, 1e-3, t_final=1e-3)
    with pytest.raises(ParameterError, match="T"):
        stickslip_solve_ivp(p.plant(), [0.0], -1.0)
    with pytest.raises(ParameterError, match="hi"):
        linprog_min_time(p, lo=10, hi=5)
