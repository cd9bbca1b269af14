"""The bench's peers: ``python -m workbook bench --peers``, the workbook next to what a user would write instead.

The peers themselves are in :mod:`workbook.teaching.peers` (SciPy) and
:mod:`workbook.teaching.peers_casadi` (CasADi + IPOPT, where installed); each
is tested to compute what the workbook computes, so the ratios printed here
compare equal work. Rows as in :mod:`workbook.teaching.bench`:
``(name, seconds, goal_seconds or None, note)``.
"""
from __future__ import annotations

import numpy as np

from .bench import best_of, interleaved_best

__all__ = ["peer_rows"]


def _partI_peer_rows(repeat: int):
    """Part I exact hybrid simulation (Fig. 6) vs ``solve_ivp`` with impulse events, interleaved, best of ``repeat``.

    The peer (:func:`~workbook.teaching.peers.partI_hybrid_peer`) at
    ``rtol = 1e-10``, ``atol = 1e-12``: DOP853 per alpha, and RK45
    (``solve_ivp``'s default method) for the first alpha; the note gives the
    largest differences of the impulse times and of the final state.
    """
    from ..partI import numerical_example, simulate_ideal
    from .peers import partI_hybrid_peer
    ex = numerical_example()
    rows = []
    for alpha, method in [(a, "DOP853") for a in ex.alphas] + [(ex.alphas[0], "RK45")]:
        law = ex.law(alpha, "ideal")
        best = interleaved_best({"ours": lambda: simulate_ideal(ex.plant, law, ex.x0, ex.t_final),
                                  "peer": lambda: partI_hybrid_peer(ex, alpha, method=method)}, max(3, repeat))
        exact, peer = simulate_ideal(ex.plant, law, ex.x0, ex.t_final), partI_hybrid_peer(ex, alpha, method=method)
        times = np.array([e.t for e in exact.events])
        dt = np.abs(peer.t - times).max() if len(peer.t) == len(times) else float("inf")
        dx = np.abs(peer.final_state - exact.evaluate(ex.t_final)).max()
        which = "" if method == "DOP853" else f" ({method})"
        rows.append((f"Peers: Part I exact hybrid simulation, Fig. 6, alpha={alpha}{which}", best["ours"], None,
                     f"solve_ivp {method} with events (rtol 1e-10, atol 1e-12; {peer.n_solves} calls) "
                     f"{best['peer'] * 1e3:.0f} ms: {best['peer'] / best['ours']:.0f}x faster; "
                     f"{len(peer.t)}/{len(times)} impulses, times within {dt:.1e} s, final states within {dx:.1e}"))
    return rows


def peer_rows(repeat: int):
    """The workbook next to what a user would write instead (:mod:`workbook.teaching.peers`), in one run.

    Part I's exact hybrid simulation of the impulse law vs ``solve_ivp`` with
    terminal events, restarted at every impulse and step of ``D(t)``
    (:func:`_partI_peer_rows`, impulses and final states compared); exact
    stick-slip simulation vs ``solve_ivp`` (DOP853, restarted at every hold
    and mode change) on the same profiles, final states compared; the
    warm minimum-time search vs ``linprog`` (HiGHS interior point) with plain
    bisection, minimum ``N`` compared; and whole processes, cold:
    ``python -m workbook lp`` vs the ``linprog`` script (interleaved, best of
    ``repeat``; goal: at most 0.6 times the script's time); then, where
    CasADi is installed, the free-final-time CasADi + IPOPT peer (:func:`_casadi_rows`).

    Parameters
    ----------
    repeat : int
        Repetitions of the timed calls (best of them).

    Returns
    -------
    list of tuple
        ``(name, seconds, goal seconds or None, note)`` per row.
    """
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    from ..partII import decimate, load_two_mass, min_time, simulate_stickslip
    from .peers import linprog_min_time, stickslip_solve_ivp
    p = load_two_mass()
    nominal = min_time(p)
    rows = _partI_peer_rows(repeat)
    for label, u, T, plant in (("1 ms profile, nominal plant", nominal.u, 1e-3, p.plant()),
                               ("5 ms export, +2 % k", decimate(nominal.u, 5), 5e-3, p.plant(k=1.02 * p.k))):
        t_f = len(u) * T + 0.5
        ours = best_of(lambda: simulate_stickslip(plant, u, T, t_final=t_f), repeat)
        peer = best_of(lambda: stickslip_solve_ivp(plant, u, T, t_final=t_f), max(1, repeat // 2))
        diff = np.abs(stickslip_solve_ivp(plant, u, T, t_final=t_f)
                      - simulate_stickslip(plant, u, T, t_final=t_f).final_state).max()
        rows.append((f"Peers: exact stick-slip, {label}", ours, None,
                     f"solve_ivp DOP853 {peer * 1e3:.0f} ms: {peer / ours:.1f}x faster; final states within {diff:.1e}"))
    n = [None]
    ours = best_of(lambda: min_time(p), repeat)
    peer = best_of(lambda: n.__setitem__(0, linprog_min_time(p)), 1)
    rows.append(("Peers: warm min-time search T=1 ms", ours, None,
                 f"linprog (HiGHS ipm) + bisection {peer:.2f} s: {peer / ours:.1f}x faster; N {nominal.N} vs {n[0]}"))
    import importlib.util
    casadi = importlib.util.find_spec("casadi") is not None
    with tempfile.TemporaryDirectory() as tmp:
        scripts = {"peer": linprog_min_time(p, source=True)}
        if casadi:
            from .peers_casadi import casadi_min_time
            scripts["casadi"] = casadi_min_time(p, N=nominal.N, source=True)
        cmds = {"workbook": [sys.executable, "-m", "workbook", "lp", "--out", str(Path(tmp) / "u.csv")]}
        for name, code in scripts.items():
            # not casadi.py: that file would shadow the casadi module in its own process
            (Path(tmp) / f"peer_{name}_script.py").write_text(code, encoding="utf-8")
            cmds[name] = [sys.executable, str(Path(tmp) / f"peer_{name}_script.py")]
        best = interleaved_best({name: lambda cmd=cmd: subprocess.run(cmd, check=True, capture_output=True, timeout=600)
                                 for name, cmd in cmds.items()}, max(3, repeat))   # all see the same load
    rows.append(("Peers: cold process, python -m workbook lp (T = 1 ms)", best["workbook"], 0.6 * best["peer"],
                 f"linprog script {best['peer']:.2f} s: ratio {best['workbook'] / best['peer']:.2f} (goal <= 0.6)"))
    if not casadi:
        return rows + [("Peers: CasADi", float("nan"), None, "not installed (not a dependency): not compared")]
    rows.append(("Peers: cold process, python -m workbook lp vs the CasADi script", best["workbook"], None,
                 f"CasADi script (free t_f, N = {nominal.N}) {best['casadi']:.2f} s: ratio "
                 f"{best['workbook'] / best['casadi']:.2f}"))
    return rows + _casadi_rows(p, nominal, repeat)


def _casadi_rows(p, nominal, repeat: int):
    """The search next to the free-final-time CasADi + IPOPT peer, warm (:mod:`~workbook.teaching.peers_casadi`).

    Our search on ``N`` and our continuous minimum time (the same problem
    as the peer's: ``N`` samples of a free length) against
    ``casadi_min_time`` at the same ``N``, interleaved. The caller checks
    that CasADi is installed (it is not a dependency).
    """
    from ..partII import continuous_min_time, min_time
    from .peers_casadi import casadi_min_time
    out = {}
    best = interleaved_best({"search": lambda: min_time(p),
                             "continuous": lambda: out.__setitem__("ours", continuous_min_time(p)),
                             "casadi": lambda: out.__setitem__("peer", casadi_min_time(p, N=nominal.N))},
                            max(1, min(repeat, 3)))
    ours, peer = out["ours"], out["peer"]
    return [("Peers: warm search T=1 ms vs CasADi + IPOPT (free t_f, same N)", best["search"], None,
             f"CasADi {best['casadi']:.3f} s ({peer.iterations} IPOPT iterations): {best['casadi'] / best['search']:.1f}x "
             f"faster; t_min {nominal.t_min:.4f} s vs its t_f {peer.t_f:.7f} s"),
            ("Peers: warm continuous minimum time vs CasADi + IPOPT", best["continuous"], None,
             f"CasADi {best['casadi']:.3f} s: {best['casadi'] / best['continuous']:.1f}x; t* {ours.t_min:.7f} s vs "
             f"t_f {peer.t_f:.7f} s ({peer.t_f - ours.t_min:+.1e} s)")]
