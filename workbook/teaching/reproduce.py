"""One reproduce report: every number the workbook reproduces or adds, next to the paper's.

``python -m workbook reproduce`` prints the table; ``--json FILE`` writes a list of
records ``{"key", "ours", "paper", "unit", "status", "why", "notebook", "precision",
"rel_tol"}``; ``--markdown`` prints the table the README embeds (a test checks that
the README's copy agrees with the current output within each number's precision, so
no number in it is typed by hand); ``--compare A.json B.json`` compares two reports
key by key within each key's precision (CI compares runs under several BLAS kernels).

Every number carries the precision it has across machines (BLAS kernels, thread
counts) and runs: :data:`PRECISION` names the classes, from ``exact`` (only
rounding differs) to ``solver`` (a value that depends on which feasible point one
solver stops at, not on the problem). The table shows each value with as many
digits as that precision supports.

Status values: ``agrees`` (within the stated tolerance of the paper's value),
``differs`` (``why`` says why), ``not in the paper`` (our addition or a number
the paper does not state).
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from ..core.errors import ParameterError, SolverError
from ..core.files import atomic_write

__all__ = ["Record", "PRECISION", "ENTRIES", "report", "format_table", "markdown_table", "write_json",
           "read_json", "compare", "shown_digits"]

#: Precision classes: name -> (relative tolerance, why). The tolerance is what the value may move between
#: machines (BLAS kernels, 1 or 2 threads) and runs; CI checks it by comparing reports under several kernels.
#: Largest spreads measured between four OpenBLAS kernels x {1, 2} threads (2026-12-21): exact 1.4e-15,
#: lp 1.2e-5 (the robust design's residuals), solver 1.7e-2 (HiGHS ipm's interior omega1 minimum).
PRECISION: dict[str, tuple[float, str]] = {
    "exact": (1e-9, "a closed form, a count, or N T of a decided N: only rounding differs between machines"),
    "sim": (1e-6, "a deterministic, seeded simulation or fit: rounding, amplified where a result is a small "
                  "difference or an event time moves"),
    "lp": (1e-3, "computed from the LP profile of an interior-point solver, which stops within its tolerance at a "
                 "point that rounding in the problem data (BLAS) moves slightly"),
    "bisection": (float("nan"), "the upper end of a bisection bracket: precise to the bracket's width"),
    "solver": (0.1, "depends on which feasible point one particular solver stops at, not on the problem: "
                    "rounding in its factorisations moves it by percents"),
}


@dataclass(frozen=True)
class Record:
    """One reproduced or added number.

    Attributes
    ----------
    key : str
        Stable key, e.g. ``"partII.t_min_nominal_s"``.
    ours : float
        Our value.
    paper : float or None
        The paper's value, if it states one.
    unit : str
        Unit of both.
    status : str
        ``"agrees"``, ``"differs"`` or ``"not in the paper"``.
    why : str
        What the number is and, where it differs, why.
    notebook : str
        Where it is shown.
    precision : str
        Its precision class, a key of :data:`PRECISION`.
    rel_tol : float
        The relative tolerance it holds to across machines and runs.
    """

    key: str
    ours: float
    paper: float | None
    unit: str
    status: str
    why: str
    notebook: str
    precision: str = "exact"
    rel_tol: float = 1e-9


def _settled(result, what: str):
    """``result`` if its search ended on its own criteria; a search stopped by a limit (wall clock,
    LP count) would make the report depend on the machine's speed, so it raises instead."""
    status = getattr(result, "status", None)                      # the continuous search's end
    stopped = getattr(result, "stopped_by", None) or (status if status in _LIMIT_STATUSES else None)
    if stopped is None and not getattr(result, "converged", True):  # the MILP bisection's
        stopped = "time_budget"
    if stopped is not None:
        raise SolverError(f"{what}: the search stopped on a limit ({stopped}), not on its tolerance; "
                          "the report would depend on this machine's speed")
    return result


_LIMIT_STATUSES = ("time_budget", "lp_budget")


class _Context:
    """Shared, lazily computed designs and simulations (each computed once per report)."""

    def __init__(self):
        self._cache = {}

    def get(self, name: str, make: Callable[[], object]):
        if name not in self._cache:
            self._cache[name] = _settled(make(), name)
        return self._cache[name]

    # -- Part II
    @property
    def params(self):
        from ..partII import load_two_mass
        return self.get("params", load_two_mass)

    def design(self, design: str, T: float | None = None):
        from ..partII import min_time
        return self.get(f"design {design} {T}", lambda: min_time(self.params, design=design, T=T))

    def final_state(self, u, T: float, model: str, **plant_changes) -> np.ndarray:
        """Final state after the profile on the exact plant or the LP's linear model."""
        from ..partII import discretize, predict_states, simulate_stickslip
        plant = self.params.plant(**plant_changes)
        if model == "exact":
            return simulate_stickslip(plant, u, T).final_state
        Ad, Bd = discretize(plant.A, plant.B, T)
        return predict_states(Ad, Bd, u, plant.fc, np.zeros(4))[:, -1]

    def residual(self, design: str, rel_k: float, model: str) -> float:
        from ..partII import residual_vibration
        d = self.design(design)
        plant = self.params.plant(k=self.params.k * (1 + rel_k))
        x = self.final_state(d.u, d.T, model, k=plant.k)
        return residual_vibration(plant, x)

    def miss_fc(self, rel_fc: float, model: str, solvers=None) -> float:
        """|theta1(t_f) - x_f| (mass 1) of the nominal profile with fc scaled by 1 + rel_fc (fs kept)."""
        from ..partII import min_time
        d = self.design("nominal") if solvers is None else self.get(
            f"design nominal {solvers[0]}", lambda: min_time(self.params, solvers=solvers))
        p = self.params
        x = self.final_state(d.u, d.T, model, fc=p.fc * (1 + rel_fc), fs=max(p.fs, p.fc * (1 + rel_fc)))
        return abs(float(x[0]) - p.x_f)

    # -- Part I
    def example_runs(self):
        from ..partI import run_numerical_example
        return self.get("partI runs", run_numerical_example)

    def axis_runs(self, x0: float):
        from ..partI import case_runs, load_linear_axis
        return self.get(f"axis {x0}", lambda: case_runs(load_linear_axis(), x0))


def _rec(key, ours, paper, unit, why, notebook, precision, agree_tol=0.02, bracket=None):
    """One record; ``precision`` is a class of :data:`PRECISION`; ``agree_tol`` the agreement with the paper
    (default 2 %); ``bracket`` the width of a bisection bracket (class ``"bisection"`` only)."""
    ours = float(ours)
    if precision not in PRECISION:
        raise ParameterError(f"precision must be one of {list(PRECISION)}, got {precision!r}")
    rel_tol = PRECISION[precision][0] if bracket is None else float(bracket) / abs(ours)
    if not math.isfinite(rel_tol):
        raise ParameterError(f"{key}: precision {precision!r} needs the bracket width")
    if paper is None:
        status = "not in the paper"
    else:
        status = "agrees" if math.isclose(ours, paper, rel_tol=agree_tol) else "differs"
    return Record(key, ours, paper, unit, status, why, notebook, precision, rel_tol)


def _partII_times(c: _Context) -> list[Record]:
    from ..partII import rigid_body_min_time
    p = c.params
    rb = rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f).t_min
    return [
        _rec("partII.rigid_bound_s", rb, None, "s",
             "rigid-body bound of the LP's model (friction always +fc, 0 <= u <= Umax); it bounds the "
             "LP, not the physical plant, where stiction up to fs could brake a stuck mass 1", "10", "exact"),
        _rec("partII.t_min_nominal_s", c.design("nominal").t_min, 0.572, "s",
             "our reading of Table I (its labels are lost): the rigid-body bound alone exceeds 0.572 s",
             "10", "exact"),
        _rec("partII.t_min_robust_s", c.design("robust").t_min, None, "s",
             "robust to k (sensitivity states, eq. (16)); the paper gives no value", "11", "exact"),
        _rec("partII.t_min_nominal_T5ms_s", c.design("nominal", 0.005).t_min, None, "s",
             "LP designed directly at the 5 ms loop rate (it lands exactly; the decimated 1 ms profile does not)",
             "10", "exact"),
        _continuous_rec(c),
    ]


def _continuous_rec(c: _Context) -> Record:
    from ..partII.lp.continuous import continuous_min_time
    r = _settled(continuous_min_time(search=c.design("nominal")), "continuous minimum time")
    return _rec("partII.t_min_continuous_s", r.t_min, None, "s",
                f"N = {r.N} samples of a free sample time T* = {r.T_star * 1e3:.5f} ms (the search's N T is "
                f"{r.t_grid:.3f} s); it converges to about 0.72034 s as T -> 0 (notebook 10)", "10", "bisection",
                bracket=max(r.width, r.tol))     # the requested width: the steps to it depend on rounding


def _partII_interior(c: _Context) -> list[Record]:
    from ..partII import min_time, verify_profile
    out = []
    for solver, name in (("CLARABEL", "clarabel"), ("HIGHS-ipm", "highs_ipm")):
        d = c.get(f"design nominal {solver}", lambda: min_time(c.params, solvers=(solver,)))
        v = verify_profile(c.params, d.u, d.T, t_after=0.0)
        w, t = v.min_omega1_interior
        where = f", at t = {t:.3f} s" if solver == "CLARABEL" else ""     # HiGHS's minimum may move between machines
        out.append(_rec(f"partII.omega1_interior_min_{name}_rad_per_s", w, None, "rad/s",
                        f"lowest interior local minimum of omega1 on the exact plant, nominal profile solved "
                        f"by {solver}{where} (omega1 = 0 at t = 0 and at t_f is the target, not a near-stick)",
                        "10", "lp" if solver == "CLARABEL" else "solver"))
    return out


def _partII_robustness(c: _Context) -> list[Record]:
    out = []
    for design in ("nominal", "robust"):
        for rel, tag in ((0.01, "k+1pct"), (-0.01, "k-1pct")):
            for model, name in (("exact", "exact"), ("slip+", "linear")):
                out.append(_rec(f"partII.residual_{name}_{design}_{tag}_rad", c.residual(design, rel, model),
                                None, "rad",
                                f"residual vibration at t_f, {design} profile, stiffness {rel:+.0%}, "
                                + ("exact stick-slip plant" if model == "exact" else "the LP's linear slip+ model"),
                                "11", "lp"))
    for rel, tag in ((0.01, "+1pct"), (1e-4, "+0.01pct")):
        for model, name in (("exact", "exact"), ("slip+", "linear")):
            out.append(_rec(f"partII.miss_{name}_fc{tag}_rad", c.miss_fc(rel, model), None, "rad",
                            f"final error of mass 1 at t_f, nominal profile, fc {rel:+.2%} "
                            + ("on the exact plant (whether mass 1 sticks depends on the profile)"
                               if model == "exact" else "in the LP's linear model (-sum A^(N-k) B dfc)"), "11", "lp"))
    out.append(_rec("partII.miss_exact_fc+0.01pct_highs_ipm_rad", c.miss_fc(1e-4, "exact", ("HIGHS-ipm",)), None,
                    "rad", "the same +0.01 % fc error for the HiGHS interior-point profile, whose interior omega1 "
                    "minimum is lower: mass 1 sticks and the motion misses", "11", "solver"))
    return out


def _partII_braking_margin(c: _Context) -> list[Record]:
    from ..partII.experiments.creep_margin import eps_cap, eps_rule, margin_row
    from ..partII import min_time, rigid_body_min_time
    p = c.params
    rb = c.get("braking", lambda: min_time(p, braking=True))
    eps = eps_rule(p, 0.01 * p.fc, rb.N)
    row = margin_row(p, eps, braking=True, fc_errors=(0.01,), k_errors=(), bisect=False)
    return [
        _rec("partII.t_min_braking_s", rb.t_min, None, "s",
             "minimum time with braking, -Umax <= u <= Umax (the paper restricts u >= 0, eq. (8)); omega1 > 0 "
             "keeps it an LP", "16", "exact"),
        _rec("partII.rigid_bound_braking_s",
             rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f, braking=True).t_min,
             None, "s", "rigid-body bound with braking (deceleration (Umax + fc)/J)", "16", "exact"),
        _rec("partII.eps_cap_rad_per_s", eps_cap(p), None, "rad/s",
             "largest creep margin eps an LP without braking can keep (one sample's velocity change)", "16", "exact"),
        _rec("partII.eps_rule_fc1pct_rad_per_s", eps, None, "rad/s",
             "creep margin from our rule for a +1 % friction error (with braking)", "16", "exact"),
        _rec("partII.t_min_eps_rule_fc1pct_s", row.t_min, None, "s",
             "minimum time with that margin (with braking): the margin costs little time", "16", "exact"),
        _rec("partII.miss_exact_fc+1pct_eps_rule_rad", row.fc_rest[0.01], None, "rad",
             "exact-plant miss at +1 % fc with the rule's margin (it survives: about the linear miss)", "16", "lp"),
    ]


def _partII_between(c: _Context) -> list[Record]:
    from ..partII import between_row, min_time
    from ..partII.lp.verify import STUDY_BETWEEN
    p, b = c.params, STUDY_BETWEEN
    out = [_rec(f"partII.t_min_{name}_between{b}_s", _settled(min_time(p, braking=braking, between=b), name).t_min,
                None, "s",
                f"minimum time with omega1 >= eps also at {b} points inside each sample ({name}): the same N "
                "as with eq. (7) alone", "16", "exact") for name, braking in (("nominal", False), ("braking", True))]
    for between in (0, b):
        row = between_row(p, "HIGHS", True, between)
        out.append(_rec(f"partII.omega1_min_vertex_braking_between{between}_rad_per_s", row.min_omega1_exact, None,
                        "rad/s", f"lowest omega1 on [T, t_f - T] on the exact plant of the HiGHS dual-simplex "
                        f"(vertex) braking profile, {between} points inside each sample (on the exact plant it "
                        + ("lands)" if row.landed else "sticks and misses)"), "16", "solver"))
    return out


def _partII_testbed(c: _Context) -> list[Record]:
    from ..partII.experiments.feedback_runs import feedback_experiments
    from ..partII.experiments.testbed_study import paper_profiles
    from ..partII.lp.mip import analytic_min_time, free_switching_min_time, mip_min_time
    prof = c.get("paper profiles", lambda: paper_profiles(c.params))
    u_loop, T_loop = prof["nominal"]
    st = feedback_experiments(c.params, u_loop, T_loop, n_runs=25, seed=0).summary()
    t_an = analytic_min_time()[0]
    arcs = free_switching_min_time()
    grid = {N: _settled(mip_min_time(N=N), f"MILP bisection at N = {N}") for N in (20, 40, 100)}
    return [
        _rec("partII.mc25_final_error_spread_openloop_rad", st["open_spread"], None, "rad",
             "spread (max - min) of mass 1's final error over 25 seeded virtual runs, nominal LP exported to 5 ms "
             "(the paper's 25 experiments scatter by about 0.3 rad in its Figs. 3-5; ours is a virtual testbed)",
             "14", "lp"),
        _rec("partII.mc25_final_error_spread_feedback_rad", st["closed_spread"], None, "rad",
             "the same runs with the equal-area pulse correction at measured stops (joining Part I)", "15", "lp"),
        _rec("mip.driessen_sadegh_ex1_t_f_s", arcs.t_f, None, "s",
             "minimum time with free switching times (arc sequence fixed, durations free, eq. (M4)): "
             "(1 + 2 sqrt 7) / 3 s (we do not have Driessen & Sadegh's own value)", "15", "exact"),
        *[_rec(f"mip.grid_N{N}_t_f_s", g.t_f, None, "s",
               f"MILP with a friction-sign binary per step on a uniform grid of N = {N} steps (above the "
               "free-switching optimum, not monotonically in N)", "15", "bisection", bracket=g.t_f - g.t_lo)
          for N, g in grid.items()],
        _rec("mip.driessen_sadegh_ex1_analytic_s", t_an, None, "s",
             "analytic minimum time of q'' = u - sign(q'), |u| <= 2, (0, 1) -> (-1, 0) (bang-bang)", "15", "exact"),
    ]


def _partI(c: _Context) -> list[Record]:
    runs = c.example_runs()
    out = [_rec(f"partI.impulses_alpha{a:g}", runs[(a, "sampled")].n_events, None, "-",
                f"sampled 10 kHz law, alpha = {a:g}, beta = 20, with our dead bands (Fig. 6 gives no count; "
                "the paper's claim: fewer impulses for the lower alpha)", "04", "exact")
           for a in (0.9, 0.6)]
    settle = [r.settling_time(0.02) for _, r, _ in c.axis_runs(-0.6)]
    settle = [s for s in settle if not math.isnan(s)]
    out += [_rec("partI.axis_settling_min_s", min(settle), None, "s",
                 "virtual linear axis from -0.6 mm, 10 seeded runs: fastest settling into +-20 um", "05", "sim"),
            _rec("partI.axis_settling_max_s", max(settle), None, "s",
                 "virtual linear axis from -0.6 mm, 10 seeded runs: slowest settling into +-20 um", "05", "sim")]
    from ..partI import frf, load_linear_axis, LinearAxis
    from ..partI.study_settings import load_study_settings
    p, st = load_linear_axis(), load_study_settings()
    amp = max(st.value("frf_amplitudes"))
    exp = frf.frf_experiment(LinearAxis(p, p.coulomb, n_sub=int(st.value("frf_substeps"))), amp, st, p.dt)
    fit = exp["fit"]
    d_eq = frf.friction_bias(p.D, p.coulomb, exp["sigma_v"])
    out += [_rec("partI.frf_d_per_s", fit.d, 22.15, "1/s",
                 f"identified on the virtual axis (random binary input, {amp:g} N m) with the ZOH model; the axis is "
                 "built with the paper's 22.15, so this checks the method, not the paper; the excess is the friction "
                 "bias (partI.frf_d_friction_bias_per_s)", "07", "sim", agree_tol=0.02),
            _rec("partI.frf_d_friction_bias_per_s", d_eq, None, "1/s",
                 "damping predicted for that fit by statistical linearisation, d + a_c sqrt(2/pi) / sigma_v at the "
                 "run's RMS velocity (holds while sigma_v is well above the friction's regularisation velocity)",
                 "07", "sim"),
            _rec("partI.frf_b", fit.b, 2.077e4, "mm/s^2 per N m",
                 "gain identified in the same experiment (agrees = within 2 %)", "07", "sim", agree_tol=0.02)]
    return out


#: The report's sections, in order: each returns its records.
ENTRIES: dict[str, Callable[[_Context], list[Record]]] = {
    "partII.times": _partII_times,
    "partII.interior": _partII_interior,
    "partII.robustness": _partII_robustness,
    "partII.braking_margin": _partII_braking_margin,
    "partII.between": _partII_between,
    "partII.experiments.testbed": _partII_testbed,
    "partI": _partI,
}


def report(only=None, progress: Callable[[str], None] | None = None) -> list[Record]:
    """Compute the report.

    Parameters
    ----------
    only : sequence of str, optional
        Section names of :data:`ENTRIES` (default: all).
    progress : callable, optional
        Called with the name of each section before it is computed.

    Returns
    -------
    list of Record
    """
    names = list(ENTRIES) if only is None else list(only)
    unknown = [n for n in names if n not in ENTRIES]
    if unknown:
        raise ParameterError(f"only must name sections of {list(ENTRIES)}, got unknown {unknown}")
    c = _Context()
    out = []
    for n in names:
        if progress:
            progress(n)
        out += ENTRIES[n](c)
    return out


def shown_digits(rel_tol: float) -> int:
    """Significant digits a value of relative precision ``rel_tol`` is shown with (2 to 4).

    Parameters
    ----------
    rel_tol : float
        The value's relative tolerance (:attr:`Record.rel_tol`).

    Returns
    -------
    int
    """
    return 4 if rel_tol <= 1e-4 else 3 if rel_tol <= 1e-3 else 2


def _fmt(v, digits: int = 4) -> str:
    return "–" if v is None else f"{v:.{digits}g}"


def _percent(rel_tol: float) -> str:
    return f"±{100 * rel_tol:.2g} %"


def _precision_text(r: Record) -> str:
    return r.precision if r.precision in ("exact", "sim") else f"{r.precision} {_percent(r.rel_tol)}"


def format_table(records: list[Record]) -> str:
    """A plain-text table of the records (one line each), each value with the digits its precision supports.

    Parameters
    ----------
    records : list of Record

    Returns
    -------
    str
    """
    w = max(len(r.key) for r in records)
    lines = [f"{'key':{w}s}  {'ours':>10s}  {'paper':>8s}  {'unit':5s}  {'precision':15s}  status"]
    lines += [f"{r.key:{w}s}  {_fmt(r.ours, shown_digits(r.rel_tol)):>10s}  {_fmt(r.paper):>8s}  {r.unit:5s}  "
              f"{_precision_text(r):15s}  {r.status}" for r in records]
    return "\n".join(lines)


def markdown_table(records: list[Record]) -> str:
    """The Markdown table the README embeds, with the legend of the precision classes.

    Parameters
    ----------
    records : list of Record

    Returns
    -------
    str
    """
    lines = ["| key | ours | paper | unit | precision | status | what it is | notebook |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| `{r.key}` | {_fmt(r.ours, shown_digits(r.rel_tol))} | {_fmt(r.paper)} | {r.unit} | "
              f"{_precision_text(r)} | {r.status} | {r.why} | {r.notebook} |" for r in records]
    used = [c for c in PRECISION if any(r.precision == c for r in records)]
    lines += ["", "Precision (relative; what a value may move between machines, BLAS kernels and thread counts, "
              "checked in CI by comparing reports):", ""]
    lines += [f"* `{c}`" + ("" if math.isnan(PRECISION[c][0]) else f" ({_percent(PRECISION[c][0])})")
              + f": {PRECISION[c][1]}." for c in used]
    return "\n".join(lines)


def write_json(path, records: list[Record]):
    """Write the records as a JSON list (atomically).

    Parameters
    ----------
    path : str or Path
        Output file; ``"-"`` is not accepted here (the command line prints instead).
    records : list of Record

    Returns
    -------
    Path
    """
    return atomic_write(path, json.dumps([asdict(r) for r in records], indent=1) + "\n")


def read_json(path) -> list[Record]:
    """Read a report written by :func:`write_json`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    list of Record

    Raises
    ------
    ParameterError
        If the file is not such a report.
    """
    from pathlib import Path
    fields = set(Record.__dataclass_fields__)
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ParameterError(f"cannot read the report {str(path)!r}: {exc}") from None
    if not isinstance(data, list) or not all(isinstance(d, dict) and set(d) == fields for d in data):
        raise ParameterError(f"{str(path)!r} is not a reproduce report (a JSON list of records with the fields "
                             f"{sorted(fields)})")
    return [Record(**d) for d in data]


def compare(a: list[Record], b: list[Record]) -> list[str]:
    """Differences between two reports beyond each key's precision.

    Two reports agree when they have the same keys in the same order, the same
    status, unit and precision class for each, and values within the key's
    relative tolerance (the larger of the two reports' tolerances, so that a
    bisection bracket of either run counts).

    Parameters
    ----------
    a, b : list of Record

    Returns
    -------
    list of str
        One line per disagreement (empty: the reports agree).
    """
    out = []
    ka, kb = [r.key for r in a], [r.key for r in b]
    if ka != kb:
        out.append(f"keys differ: only in the first {sorted(set(ka) - set(kb))}, only in the second "
                   f"{sorted(set(kb) - set(ka))}" + ("" if set(ka) != set(kb) else " (order differs)"))
    rb = {r.key: r for r in b}
    for x in a:
        y = rb.get(x.key)
        if y is None:
            continue
        for f in ("status", "unit", "precision"):
            if getattr(x, f) != getattr(y, f):
                out.append(f"{x.key}: {f} {getattr(x, f)!r} != {getattr(y, f)!r}")
        tol = max(x.rel_tol, y.rel_tol)
        if not math.isclose(x.ours, y.ours, rel_tol=tol, abs_tol=0.0):
            rel = abs(x.ours - y.ours) / max(abs(x.ours), abs(y.ours))
            out.append(f"{x.key}: {x.ours!r} != {y.ours!r} (relative difference {rel:.2e} > its precision "
                       f"{tol:.1e}, {x.precision})")
    return out
