"""Performance figures: ``python -m workbook bench``.

Each section is a function returning rows ``(name, seconds, goal_seconds or
None, note)``; :func:`run` times them and prints one table. Timings are the
best of ``repeat`` runs (wall clock, this machine).
"""
from __future__ import annotations

import time
from typing import Callable

__all__ = ["best_of", "run", "SECTIONS"]


def best_of(func: Callable[[], object], repeat: int) -> float:
    """Best wall-clock time (s) of ``repeat`` calls of ``func``."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return best


def _partI_rows(repeat: int):
    from .examples import numerical_example
    from .impulse import SampledImpulseController, simulate_ideal
    from .simulate import simulate_sampled
    ex = numerical_example()
    rows = []
    for alpha in ex.alphas:
        law = ex.law(alpha, "ideal")
        t = best_of(lambda: simulate_ideal(ex.plant, law, ex.x0, ex.t_final), repeat)
        rows.append((f"Part I  exact hybrid simulation, Fig. 6, alpha={alpha}", t, None,
                     f"{ex.t_final:g} s simulated"))
    for alpha in ex.alphas:
        ctrl = SampledImpulseController(ex.law(alpha, "sampled"), ex.dt)
        t = best_of(lambda: simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt), repeat)
        rows.append((f"Part I  sampled simulation, Fig. 6, alpha={alpha}", t, 0.050,
                     f"{ex.t_final:g} s at {1 / ex.dt:g} Hz"))
    return rows


def _explorer_rows(repeat: int):
    """Redraw time of the Part I explorer per slider change (simulate + draw + PNG)."""
    from .explorers import PartIExplorer
    ex = PartIExplorer()
    rows = []
    cases = [("alpha", (0.6, 0.9)), ("beta", (25.0, 20.0)), ("v_stop", (0.01, 0.05)),
             ("x", (-0.5, -0.3)), ("D", ((15.0, 40.0), (20.0, 35.0)))]
    for name, values in cases:
        best = float("inf")
        for _ in range(repeat):
            for v in values:
                best = min(best, ex.set(**{name: v}))
        note = "redraws the design region" if name == "D" else "in-place artists, cached region"
        rows.append((f"Explorer  Part I redraw, slider {name}", best, None if name == "D" else 0.100, note))
    ex.set(kind="sampled")
    best = min(ex.set(alpha=a) for a in (0.6, 0.9) * repeat)
    rows.append(("Explorer  Part I redraw, slider alpha (sampled 10 kHz)", best, 0.100,
                 "simulation in the loop"))
    return rows


def _partII_rows(repeat: int):
    """Part II: bisection times at T = 1 ms and 0.1 ms, lifted vs sparse LP at N = 500."""
    from .lp import FAST_SOLVERS, min_time, solve_profile
    from .stickslip import load_two_mass
    p = load_two_mass()
    rows, r = [], [None]
    t = best_of(lambda: r.__setitem__(0, min_time(p, T=1e-3)), 1)
    rows.append(("Part II bisection T=1 ms, default solvers (HiGHS first)", t, 1.0,
                 f"N={r[0].N}, {r[0].n_solves} LPs"))
    t = best_of(lambda: r.__setitem__(0, min_time(p, T=1e-3, solvers=FAST_SOLVERS)), repeat)
    rows.append(("Part II bisection T=1 ms, Clarabel first", t, 1.0, f"N={r[0].N}, {r[0].n_solves} LPs"))
    t = best_of(lambda: r.__setitem__(0, min_time(p, T=1e-4, solvers=FAST_SOLVERS, coarse_T=1e-3,
                                                  time_limit=5.0)), 1)
    und = f", undecided {r[0].undecided}" if r[0].undecided else ""
    rows.append(("Part II bisection T=0.1 ms, Clarabel first, 1 ms bracket", t, 10.0,
                 f"N={r[0].N}, {r[0].n_solves} LPs{und}"))
    res = {}  # N = 500 is feasible at T = 1.6 ms (t_f = 0.8 s)
    for form in ("lifted", "sparse"):
        res[form] = best_of(lambda: solve_profile(p, 500, T=1.6e-3, form=form, solvers=FAST_SOLVERS), repeat)
    rows.append(("Part II one LP N=500, lifted form (4)-(7)", res["lifted"], None, "build + solve"))
    rows.append(("Part II one LP N=500, sparse form", res["sparse"], res["lifted"] / 20,
                 f"lifted/sparse = {res['lifted'] / res['sparse']:.1f}x (goal >= 20x)"))
    return rows


#: Sections in print order; later parts append theirs.
SECTIONS: list[Callable[[int], list]] = [_partI_rows, _explorer_rows, _partII_rows]


def run(quick: bool = False) -> list:
    """Run every section, print the table and return the rows."""
    repeat = 1 if quick else 5
    rows = []
    print(f"{'benchmark':64s} {'time':>10s} {'goal':>9s}  note")
    for section in SECTIONS:
        for name, sec, goal, note in section(repeat):
            rows.append((name, sec, goal, note))
            goal_s = "-" if goal is None else f"<= {goal * 1e3:.0f} ms" if goal < 1 else f"<= {goal:g} s"
            ok = "" if goal is None else ("  ok" if sec <= goal else "  MISSED")
            print(f"{name:64s} {sec * 1e3:8.1f} ms {goal_s:>9s}  {note}{ok}", flush=True)
    return rows
