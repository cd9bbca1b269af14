"""Performance figures: ``python -m workbook bench``.

Each section is a function returning rows ``(name, seconds, goal_seconds or
None, note)``; :func:`run` times them and prints one table. Timings are the
best of ``repeat`` runs (wall clock, this machine) unless the note says
otherwise (the explorer rows give the median and the worst).
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

__all__ = ["best_of", "median_of", "interleaved_best", "run", "SECTIONS"]


def best_of(func: Callable[[], object], repeat: int) -> float:
    """Best wall-clock time of repeated calls.

    Parameters
    ----------
    func : callable
        Called without arguments.
    repeat : int
        Number of calls.

    Returns
    -------
    float
        The shortest wall-clock time (s).
    """
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return best


def _reference_rows(repeat: int):
    """A fixed pure-Python loop: how fast this machine is right now (compare runs with it)."""
    def loop():
        s = 0
        for i in range(1_000_000):
            s += i
        return s
    return [("Machine reference: 1e6-iteration Python loop", best_of(loop, repeat), None,
             "about 50-70 ms on the machine of the README's figures; scale the rest by it")]


def _partI_rows(repeat: int):
    from ..partI import numerical_example
    from ..partI import SampledImpulseController, simulate_ideal
    from ..core.sampled import simulate_sampled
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


def _p95(times) -> float:
    return float(np.percentile(times, 95))


def _explorer_rows(repeat: int):
    """Update time of the Part I and free-motion explorers per control (simulate + draw + PNG), p95.

    Each control is moved through a spread of values on its slider (single
    steps and jumps, both ways), ``repeat`` rounds, in both simulation modes
    of the Part I explorer; the row gives the 95th percentile (the goal is on
    it: input to image in the browser adds the comm message and the decode)
    and the median. A second Part I explorer keeps no backgrounds, regions or
    runs (``*_KEPT = 0``): every move there is a first visit.
    """
    from ..viz import FreeMotionExplorer, PartIExplorer
    moves = {"alpha": (0.91, 0.9, 0.6, 0.9), "beta": (20.5, 20.0, 40.0, 20.0),
             "D": ((20.5, 35.0), (20.0, 35.0), (20.0, 35.5), (20.0, 35.0), (12.0, 50.0), (20.0, 35.0)),
             "x": (-0.29, -0.3, -0.8, -0.3), "v": (20.5, 20.0, -10.0, 20.0),
             "v_stop": (0.06, 0.05, 0.01, 0.05), "x_deadband": (1.3e-4, 1e-4, 1e-2, 1e-4)}
    rows = []
    fresh = PartIExplorer()
    fresh.BACKGROUNDS_KEPT = fresh.REGIONS_KEPT = fresh.RUNS_KEPT = 0
    for explorer, how in ((PartIExplorer(), ""), (fresh, ", nothing kept (first visits)")):
        for kind in ("exact", "sampled"):
            explorer.set(kind=kind)
            for name, values in moves.items():
                times = [explorer.set(**{name: v}) for _ in range(repeat) for v in values]
                rows.append((f"Explorer  Part I {name}, {kind}{how}, p95", _p95(times), 0.100,
                             f"median {np.median(times) * 1e3:.0f} ms of {len(times)} moves"))
        explorer.set(kind="exact")
        times = [explorer.set(kind=k) for _ in range(repeat) for k in ("sampled", "exact")]
        rows.append((f"Explorer  Part I toggle exact/sampled{how}, p95", _p95(times), 0.100,
                     f"median {np.median(times) * 1e3:.0f} ms of {len(times)} moves"))
    free = FreeMotionExplorer()
    for name, values in {"D_range": ((20.5, 35.0), (20.0, 35.0), (5.0, 90.0), (20.0, 35.0)),
                         "x0": (-0.31, -0.3, -0.9, -0.3), "v0": (20.5, 20.0, 5.0, 20.0)}.items():
        times = [free.set(**{name: v}) for _ in range(repeat) for v in values]
        rows.append((f"Explorer  free motion (notebook 01) {name}, p95", _p95(times), 0.100,
                     f"median {np.median(times) * 1e3:.0f} ms of {len(times)} moves"))
    return rows


def _explorer_partII_rows(repeat: int):
    """The Part II explorer: each model-error slider (verify + draw + PNG), p95, and every first re-design.

    Slider steps use the cached profile (no LP), over the whole slider range.
    A re-design solves the minimum-time search for a ``(T, design)`` not solved
    before (each pair once, the cache emptied first), then draws.
    """
    import time as _time
    from ..viz import PartIIExplorer
    ex = PartIIExplorer()                                     # T = 5 ms, nominal, solved once here
    rows = []
    for name in ("k_err", "f_err"):
        times = []
        for _ in range(repeat):
            for v in (1.0, 0.0, 10.0, -10.0, 30.0, -30.0, 0.0):
                t0 = _time.perf_counter()
                ex.controls[name].value = v
                times.append(_time.perf_counter() - t0)
        rows.append((f"Explorer  Part II {name} slider step (verify + draw), p95", _p95(times), 0.200,
                     f"median {np.median(times) * 1e3:.0f} ms of {len(times)} moves"))
    for T in ex.T_CHOICES:
        for design in ("nominal", "robust"):
            ex._cache.clear()
            ex.controls["design"].value = "robust" if design == "nominal" else "nominal"
            ex.controls["T"].value = T
            ex._cache.clear()
            t0 = _time.perf_counter()
            ex.controls["design"].value = design
            first = _time.perf_counter() - t0
            rows.append((f"Explorer  Part II re-design T={T * 1e3:g} ms, {design} (search + verify + draw)",
                         first, 1.0, f"{ex.profile.n_solves} LPs"))
    return rows


def _partII_rows(repeat: int):
    """Part II: search times at T = 1 ms and 0.1 ms; lifted vs sparse LP at N = 500 (goal) and 1000 (trend).

    "solve" is the time of cvxpy's ``solve`` call (its canonicalisation plus the solver).
    """
    from ..partII import DEFAULT_SOLVERS, min_time, solve_profile
    from ..partII import load_two_mass
    p = load_two_mass()
    min_time(p, T=1e-3)                       # warm-up: imports, first solver instances
    rows, r = [], [None]
    highs_first = ("HIGHS-ipm", "CLARABEL", "HIGHS")
    orders = ((f"default ({' > '.join(DEFAULT_SOLVERS)})", DEFAULT_SOLVERS),
              ("HiGHS interior point first", highs_first))
    for label, solvers in orders:
        t = best_of(lambda: r.__setitem__(0, min_time(p, T=1e-3, solvers=solvers)), repeat)
        rows.append((f"Part II min-time search T=1 ms, {label}", t, 0.3 if solvers == DEFAULT_SOLVERS else None,
                     f"N={r[0].N}, {r[0].n_solves} LPs"))
    for label, solvers in orders:
        t = best_of(lambda: r.__setitem__(0, min_time(p, T=1e-4, solvers=solvers, coarse_T=1e-3,
                                                      time_limit=10.0)), 1)
        fine = r[0].history                   # the LPs at 0.1 ms (the 1 ms ones are counted in n_solves)
        deciders = sorted({h.solver for h in fine})
        und = f", undecided {r[0].undecided}" if r[0].undecided else ""
        rows.append((f"Part II min-time search T=0.1 ms, {label}", t, 2.0 if solvers == DEFAULT_SOLVERS else None,
                     f"N={r[0].N}, {r[0].n_solves} LPs ({len(fine)} at 0.1 ms, decided by "
                     f"{'/'.join(deciders)}){und}"))
    rows.append(_search_overhead_row(p, repeat))
    from ..partII import SPARSE_BLOCK
    forms = (("lifted", 1, "lifted form (4)-(7)"), ("sparse", SPARSE_BLOCK, f"sparse form, block {SPARSE_BLOCK}"),
             ("sparse", 1, "sparse form, block 1"))
    for N, T, reps in ((500, 1.6e-3, repeat), (1000, 0.8e-3, 1)):   # feasible: t_f = 0.8 s
        for label, solvers in orders:
            res = {}
            for form, block, _ in forms:
                runs = [solve_profile(p, N, T=T, form=form, solvers=solvers, block=block) for _ in range(reps)]
                res[form, block] = (min(x.solve_time for x in runs), min(x.wall_time for x in runs))
            lift = res["lifted", 1]
            rows.append((f"Part II one LP N={N}, lifted form (4)-(7), {label}", lift[0], None,
                         f"solve; build + solve {lift[1] * 1e3:.0f} ms"))
            for form, block, name in forms[1:]:
                s = res[form, block]
                goal = lift[0] / 20 if (N == 500 and block == SPARSE_BLOCK and solvers == DEFAULT_SOLVERS) else None
                rows.append((f"Part II one LP N={N}, {name}, {label}", s[0], goal,
                             f"solve lifted/sparse = {lift[0] / s[0]:.1f}x{' (goal >= 20x)' if goal else ''}; "
                             f"build + solve {s[1] * 1e3:.0f} ms, {lift[1] / s[1]:.1f}x"))
    return rows


def _search_overhead_row(p, repeat: int):
    """The warm default search at T = 1 ms against one bare Clarabel solve of its final LP (goal: at most 3x).

    "Bare": Clarabel's set-up and solve of the final LP's data, already
    built (:func:`~workbook.partII.lp.conic.conic_form`); interleaved, best of
    ``max(10, repeat)`` (about 1 s: with 5 a slow period of the host moved the factor from 2.7 to 3.6).
    """
    import clarabel
    from ..partII import min_time
    from ..partII.lp.conic import conic_form
    from ..partII.lp.solvers import LPSpec
    res = min_time(p)
    f = conic_form(LPSpec(p), res.N)

    def bare():
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        cones = [clarabel.ZeroConeT(f["n_zero"]), clarabel.NonnegativeConeT(f["n_nonneg"])]
        clarabel.DefaultSolver(f["P"], f["q"], f["A"], f["b"], cones, settings).solve()
    best = interleaved_best({"search": lambda: min_time(p), "bare": bare}, max(10, repeat))
    fine = len(res.history)
    return ("Part II search overhead T=1 ms: warm default search", best["search"], 3 * best["bare"],
            f"one bare Clarabel solve of its final LP (N={res.N}) {best['bare'] * 1e3:.1f} ms: factor "
            f"{best['search'] / best['bare']:.2f} (goal <= 3); {fine} LPs at 1 ms, {res.n_solves - fine} at 10 ms")


def _sample_time_rows(repeat: int):
    """Part II minimum-time search with the defaults at T = 5 ms down to 0.01 ms (nominal; robust at 0.01 ms).

    One run each (the finest take tens of seconds; ``--quick`` stops at
    0.05 ms); the note gives N, the LPs (at the finest T / in all), the peak
    memory of the process so far and, on the last nominal row, the growth
    exponent of time over N from 0.2 ms down.
    """
    import resource
    from ..partII import load_two_mass, min_time
    p = load_two_mass()
    rows, pts = [], []
    for T, design in ((5e-3, "nominal"), (1e-3, "nominal"), (2e-4, "nominal"), (1e-4, "nominal"),
                      (5e-5, "nominal"), (2e-5, "nominal"), (1e-5, "nominal"), (1e-5, "robust")):
        if repeat == 1 and T < 5e-5:
            continue
        r = [None]
        t = best_of(lambda: r.__setitem__(0, min_time(p, T=T, design=design)), 1)
        res = r[0]
        if design == "nominal":
            pts.append((res.N, t))
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024          # KiB on Linux
        note = (f"N={res.N}, {len(res.history)}/{res.n_solves} LPs, peak memory {rss:.0f} MiB"
                + ("" if res.stopped_by is None else f"; stopped: {res.stopped_by}"))
        if design == "nominal" and len(pts) >= 4 and pts[-1][0] == max(q[0] for q in pts):
            n, s = np.log([q[0] for q in pts[2:]]), np.log([q[1] for q in pts[2:]])
            note += f"; time ~ N^{np.polyfit(n, s, 1)[0]:.2f} from 0.2 ms down"
        rows.append((f"Part II min-time search, defaults, T = {T * 1e3:g} ms, {design}", t, None, note))
    return rows


def median_of(func: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Median and worst wall-clock time of repeated calls.

    Parameters
    ----------
    func : callable
        Called without arguments.
    repeat : int
        Number of calls.

    Returns
    -------
    tuple (float, float)
        Median and largest time (s).
    """
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), max(times)


def _stickslip_rows(repeat: int):
    """Part II exact stick-slip simulator: verifying a profile on a plant with a model error.

    ``verify_profile`` simulates ``[0, t_f + t_after]`` exactly (every event),
    evaluates 2001 points after ``t_f`` and finds the interior minimum of
    ``omega1``. Median of several repetitions (each is a few ms).
    """
    from ..partII import decimate, load_two_mass, min_time, verify_profile
    p = load_two_mass()
    nominal_1ms = min_time(p, T=1e-3)
    explorer_5ms = min_time(p, T=5e-3)            # the explorer's default profile (T = 5 ms, nominal)
    reps = max(5, 4 * repeat)
    rows = []
    u5 = decimate(nominal_1ms.u, 5)
    plant = p.plant(k=1.02 * p.k)
    ver = verify_profile(p, u5, 5e-3, t_after=0.5, plant=plant)
    med, worst = median_of(lambda: verify_profile(p, u5, 5e-3, t_after=0.5, plant=plant), reps)
    rows.append(("Part II exact stick-slip: verify nominal 5 ms profile, +2 % k, t_after 0.5 s", med, 0.020,
                 f"median of {reps}, worst {worst * 1e3:.1f} ms; {len(u5)} samples, "
                 f"{len(ver.sim.seg_t0)} segments, {len(ver.sim.events)} events"))
    med, worst = median_of(lambda: verify_profile(p, nominal_1ms.u, 1e-3, t_after=0.5, plant=plant), reps)
    rows.append(("Part II exact stick-slip: verify nominal 1 ms profile, +2 % k, t_after 0.5 s", med, None,
                 f"median of {reps}, worst {worst * 1e3:.1f} ms; {len(nominal_1ms.u)} samples"))
    moves = iter(range(10**6))       # every step a new (k, f) error: a plant never seen (no cached flows)

    def step():
        i = next(moves)
        k_err, f_err = -25 + i % 51, (-1) ** i * 5.0
        f = 1 + f_err / 100
        pl = p.plant(k=p.k * (1 + k_err / 100 + 1e-6 * i), fc=p.fc * f, fs=p.fs * f)
        verify_profile(p, explorer_5ms.u, explorer_5ms.T, t_after=0.5, plant=pl)
    med, worst = median_of(step, 2 * reps)
    rows.append(("Part II explorer model-error step (verify only)", med, 0.020,
                 f"median of {2 * reps}, worst {worst * 1e3:.1f} ms; T = 5 ms profile, a new k and "
                 "f error each step (new plant: modal decomposition included; no LP, no drawing)"))
    return rows


def interleaved_best(funcs: dict, repeat: int) -> dict:
    """Best wall-clock time of each function, called in turn ``repeat`` times (both sides see the same load).

    Parameters
    ----------
    funcs : dict of str to callable
        Called without arguments.
    repeat : int
        Rounds.

    Returns
    -------
    dict of str to float
        The shortest time (s) per key.
    """
    best = {k: float("inf") for k in funcs}
    for _ in range(repeat):
        for name, func in funcs.items():
            t0 = time.perf_counter()
            func()
            best[name] = min(best[name], time.perf_counter() - t0)
    return best


def _emulator_process(bench: str):
    """``python -m workbook emulate`` in its own process: ``(process, port)``."""
    import os
    import signal
    import subprocess
    import sys
    # Ctrl-C ends the emulator (as from a terminal) even where the bench itself was started in the
    # background: a shell's background job ignores SIGINT and its children would inherit that.
    default_sigint = (lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)) if os.name == "posix" else None
    proc = subprocess.Popen([sys.executable, "-m", "workbook", "emulate", "--bench", bench], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True, preexec_fn=default_sigint)
    line = proc.stdout.readline()
    port = line.split(" on ", 1)[1].split(" ", 1)[0] if " on " in line else None
    if port is None:
        proc.kill()
        raise RuntimeError(f"the emulator did not start: {line!r}")
    return proc, port


def _stop_process(proc, sig, rows: list) -> None:
    """End a child process with ``sig`` (Ctrl-C for the emulator); killed, and said in a row, after 10 s."""
    import subprocess
    proc.send_signal(sig)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)
        rows.append(("Lab: emulator process", float("nan"), None,
                     f"did not end within 10 s of signal {sig}: killed (exit code {proc.returncode})"))


def _lab_rows(repeat: int):
    """The real-time loop: period jitter and overruns at 200 Hz and 1 kHz (2 s each), virtual and over a pty."""
    import os
    import signal
    from ..lab.benches import open_bench, timing_run
    from ..lab.serial_device import SerialDevice
    rows = []

    def row(what, lab, dt):
        st = lab.timing()
        rows.append((f"Lab loop {1 / dt:.0f} Hz, {what}: period std", st.period_std, None,
                     f"worst deviation {st.period_jitter * 1e6:.0f} us, latency p99 {st.latency_p99 * 1e6:.0f} us, "
                     f"overruns {st.overruns} of {lab.n}, lost {st.lost}, stopped by {lab.stop_reason}"))
    for dt in (0.005, 0.001):
        with open_bench("two-mass", "virtual", realtime=True) as dev:
            row("virtual two-mass bench", timing_run(dev, dt), dt)
    if hasattr(os, "openpty"):
        proc, port = _emulator_process("two-mass")
        try:
            info = open_bench("two-mass").info
            for dt in (0.005, 0.001):
                with SerialDevice(port, info) as dev:
                    row("serial, emulator process", timing_run(dev, dt), dt)
        finally:
            _stop_process(proc, signal.SIGINT, rows)
    from ..lab.export_c import find_compiler, time_per_call
    if find_compiler() is None:
        rows.append(("C export: per call", float("nan"), None, "no C compiler on this machine"))
        return rows
    names = {"profile": "LP profile (u and duty)", "impulse": "sampled impulse law", "pulse": "pulse correction"}
    for what, name in names.items():
        rows.append((f"C export: {name}, per call", time_per_call(what) * 1e-9, None,
                     "mean over the recorded closed-loop inputs, system C compiler, -O2"))
    return rows


#: Run in a fresh process: the set-up cell (stdin) in IPython's shell, its CPU time on the last line
#: (``enable_gui`` a no-op, as for the inline backend in a kernel).
_SETUP_PROBE = """
import resource, sys
from IPython.core.interactiveshell import InteractiveShell
source = sys.stdin.read()


class Shell(InteractiveShell):
    def enable_gui(self, gui=None):      # the inline backend needs no event loop (as in a kernel)
        pass


shell = Shell.instance()
usage = resource.getrusage(resource.RUSAGE_SELF)
before = usage.ru_utime + usage.ru_stime
result = shell.run_cell(source, store_history=False)
usage = resource.getrusage(resource.RUSAGE_SELF)
print("\\nSETUP-CPU", usage.ru_utime + usage.ru_stime - before, int(result.success))
"""


def _setup_cell_rows(repeat: int):
    """CPU time (user + sys) of each notebook's set-up cell in a fresh process, goal 1 s.

    The set-up cell is the first code cell after the Colab cell (tagged
    :data:`~workbook.teaching.hosting.CELL_TAG`). It runs in IPython's
    ``InteractiveShell`` (so ``%matplotlib inline`` works), in the notebook's
    folder; the CPU time is read just before and after ``run_cell``, so the
    interpreter's and IPython's start are not counted. Best of ``repeat``
    processes, at most 3. Skipped when the notebooks are not there (an
    installed wheel).
    """
    import json
    import subprocess
    import sys
    from .book import NOTEBOOK_DIR, list_notebooks
    from .hosting import CELL_TAG
    if not NOTEBOOK_DIR.is_dir():
        return [("Set-up cell CPU of each notebook", float("nan"), None,
                 "skipped: no notebooks folder (an installed package)")]
    runs, rows = min(max(repeat, 1), 3), []
    for path in list_notebooks():
        code = [c for c in json.loads(path.read_text(encoding="utf-8"))["cells"]
                if c["cell_type"] == "code" and CELL_TAG not in c.get("metadata", {}).get("tags", [])]
        best, note = float("inf"), f"CPU time (user + sys) of the cell alone, fresh IPython shell, best of {runs}"
        for _ in range(runs):
            out = subprocess.run([sys.executable, "-c", _SETUP_PROBE], input="".join(code[0]["source"]),
                                 capture_output=True, text=True, cwd=path.parent, timeout=600).stdout
            last = (out.strip().splitlines() or ["no output"])[-1]
            if not last.startswith("SETUP-CPU") or not last.endswith(" 1"):
                best, note = float("nan"), f"the cell failed: {last[:80]}"
                break
            best = min(best, float(last.split()[1]))
        rows.append((f"Set-up cell CPU, notebook {path.stem}", best, 1.0, note))
    return rows


def _cli_start_rows(repeat: int):
    """``python -m workbook --help`` as a whole process (goal 0.2 s), next to a bare ``python -c pass``.

    Wall time, interleaved, best of ``max(3, repeat)``.
    """
    import subprocess
    import sys
    cmds = {"help": [sys.executable, "-m", "workbook", "--help"], "bare": [sys.executable, "-c", "pass"]}
    best = interleaved_best({name: lambda cmd=cmd: subprocess.run(cmd, check=True, capture_output=True, timeout=120)
                             for name, cmd in cmds.items()}, max(3, repeat))
    return [("python -m workbook --help, whole process", best["help"], 0.2,
             f"wall time, best of {max(3, repeat)}; python -c pass {best['bare'] * 1e3:.0f} ms")]


SECTIONS: list[Callable[[int], list]] = [_reference_rows, _partI_rows, _explorer_rows, _explorer_partII_rows,
                                         _partII_rows, _sample_time_rows,
                                         _stickslip_rows, _lab_rows, _cli_start_rows, _setup_cell_rows]


def _shown(sec: float) -> str:
    """A time in ms, or in us or ns when it is below a tenth of a millisecond (the C rows, the jitter)."""
    if sec >= 1e-4:
        return f"{sec * 1e3:8.1f} ms"
    return f"{sec * 1e6:8.1f} us" if sec >= 1e-7 else f"{sec * 1e9:8.1f} ns"


def run(quick: bool = False, lab: bool = False, sections=None) -> list:
    """Run the sections, print the table and return the rows.

    Parameters
    ----------
    quick : bool
        One repetition per row instead of five.
    lab : bool
        Only the bench: the real-time loop's timing and the exported C (:func:`_lab_rows`).
    sections : list of callable, optional
        Other sections instead (``python -m workbook bench --peers`` passes
        :func:`~workbook.teaching.bench_peers.peer_rows`); default :data:`SECTIONS`.

    Returns
    -------
    list of tuple
        ``(name, seconds, goal seconds or None, note)`` per row.
    """
    repeat = 1 if quick else 5
    rows = []
    print(f"{'benchmark':64s} {'time':>10s} {'goal':>9s}  note")
    for section in (sections if sections is not None else [_lab_rows] if lab else SECTIONS):
        for name, sec, goal, note in section(repeat):
            rows.append((name, sec, goal, note))
            goal_s = "-" if goal is None else f"<= {goal * 1e3:.0f} ms" if goal < 1 else f"<= {goal:g} s"
            ok = "" if goal is None else ("  ok" if sec <= goal else "  MISSED")
            shown = "       - ms" if sec != sec else _shown(sec)                       # nan: nothing timed
            print(f"{name:64s} {shown} {goal_s:>9s}  {note}{ok}", flush=True)
    return rows
