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


#: Sections in print order; later parts append theirs.
SECTIONS: list[Callable[[int], list]] = [_partI_rows, _explorer_rows]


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
