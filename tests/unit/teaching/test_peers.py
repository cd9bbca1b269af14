"""The peers of `bench --peers` compute what the workbook computes (a ratio of times means nothing otherwise)."""
import subprocess
import sys

import numpy as np
import pytest

from workbook.core.errors import ParameterError
from workbook.partI import numerical_example, simulate_ideal
from workbook.partII import load_two_mass, min_time, simulate_stickslip
from workbook.teaching.peers import linprog_min_time, partI_hybrid_peer, stickslip_solve_ivp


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


@pytest.fixture(scope="module")
def example():
    return numerical_example()


def _bounds(ex, peer, exact, rtol, atol):
    """Agreement the integrator tolerances allow: ``(impulse times s, weights m/s, final state)``.

    Each ``solve_ivp`` piece keeps its local error below ``rtol |y| + atol``
    and the free motion does not amplify errors (``v' = -D v`` contracts), so
    over ``n_solves`` pieces the state error stays below
    ``K = n_solves (rtol max(|x0|, |v0|) + atol)`` (here ``|x| <= 0.3 m`` and
    ``|v| <= 20 m/s`` throughout). An event time moves by ``K`` over the
    slowest rate of its event function: ``|v|`` at a crossing (i),
    ``D_min v_stop`` at a stop (ii). The weights ``2 alpha |v|`` and
    ``2 beta |x|`` move by at most ``2 max(alpha, beta) K``. At the default
    ``rtol = 1e-10`` this allows about 1.5e-6 s on the times (they agree to
    about 1e-11 s: DOP853 resolves this exponential far below its tolerance).
    """
    K = peer.n_solves * (rtol * np.abs(ex.x0).max() + atol)
    law = exact.law
    rates = [abs(e.v_before) for e in exact.events if e.kind == "i"] + [ex.plant.D_min * law.v_stop]
    return K / min(rates), 2 * max(law.alpha, law.beta) * K, K


@pytest.mark.parametrize("rtol, atol", [(1e-10, 1e-12), (1e-8, 1e-10)])
def test_partI_peer_finds_the_exact_simulators_impulses(example, rtol, atol):
    """Fig. 6, both alphas: the same impulses (kind, time, weight), the same ending and final state."""
    for alpha in example.alphas:
        exact = simulate_ideal(example.plant, example.law(alpha, "ideal"), example.x0, example.t_final)
        peer = partI_hybrid_peer(example, alpha, rtol=rtol, atol=atol)
        tol_t, tol_w, tol_x = _bounds(example, peer, exact, rtol, atol)
        assert peer.control == tuple(e.kind for e in exact.events)
        assert len(peer.t) == len(exact.events) >= 4
        assert np.abs(peer.t - [e.t for e in exact.events]).max() <= tol_t
        assert np.abs(peer.weight - [e.weight for e in exact.events]).max() <= tol_w
        assert peer.termination == exact.termination == "stalled"
        assert np.abs(peer.final_state - exact.evaluate(example.t_final)).max() <= tol_x
        assert peer.n_solves > 100          # a piece per 10 ms step of D(t), and one more per impulse


@pytest.mark.parametrize("overrides, ending", [({"max_impulses": 3}, "max_impulses"), ({"x_deadband": 3e-3}, "settled"),
                                               ({"v_deadband": 0.2}, "stalled"),     # alpha 0.9 passes x = 0 once
                                               ({"v_stop": 1e-4, "x_deadband": 0.0, "v_deadband": 0.2}, "t_final")])
def test_partI_peer_follows_the_dead_bands_and_the_limit(example, overrides, ending):
    """Every way impulsing ends, and a slow crossing passing through x = 0: the same as the exact simulator."""
    for alpha in example.alphas:
        exact = simulate_ideal(example.plant, example.law(alpha, "ideal", **overrides), example.x0, example.t_final)
        peer = partI_hybrid_peer(example, alpha, law_overrides=overrides)
        tol_t, tol_w, tol_x = _bounds(example, peer, exact, 1e-10, 1e-12)
        assert peer.control == tuple(e.kind for e in exact.events)
        assert np.abs(peer.t - [e.t for e in exact.events]).max() <= tol_t
        assert np.abs(peer.weight - [e.weight for e in exact.events]).max() <= tol_w
        assert np.abs(peer.final_state - exact.evaluate(example.t_final)).max() <= tol_x
        assert peer.termination == exact.termination
    assert peer.termination == ending                       # alpha = 0.6 ends the way it is meant to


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


def test_partI_peer_checks_its_arguments(example):
    with pytest.raises(ParameterError, match="alpha"):
        partI_hybrid_peer(example, 0.4)
    with pytest.raises(ParameterError, match="rtol"):
        partI_hybrid_peer(example, 0.9, rtol=-1.0)
    with pytest.raises(ParameterError, match="method"):
        partI_hybrid_peer(example, 0.9, method="Euler")
    with pytest.raises(ParameterError, match="max_solves"):
        partI_hybrid_peer(example, 0.9, max_solves=5)
