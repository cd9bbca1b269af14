"""The impulse law against robust feedback under the same damping uncertainty and actuator limit (Part I, Sec. V).

The paper claims a lower control norm and less actuator wear than bang-bang
or sliding-mode control. This module measures it:

* :class:`ControlMetrics`: the metrics of one run (or the worst case over
  several) with their units; :class:`ComparisonRow`: one controller's row
  of a comparison table.
* :func:`control_metrics`: settling time into a band, final error,
  ``int |u| dt``, ``int u^2 dt``, sign changes of ``u`` and its total variation.
* :class:`WearMetrics`, :func:`wear_metrics`: physical wear measures of one
  run: reversals of ``u`` above a threshold, ``int u^2 dt`` as thermal load
  and, on the virtual axis, backlash traversals and flank impacts with their
  energy (:func:`~workbook.partI.linear_axis.backlash_events`);
  :class:`WearRow`, :func:`wear_table`: one controller's measures over several runs.
* :func:`tune`: a grid search (seeded random subset if the grid exceeds the
  budget) minimising the worst-case settling time over a set of plants,
  ties broken by the worst ``int |u| dt``.
* :func:`baseline_families`: the controllers of :mod:`workbook.partI.baselines`
  with their tuning grids, for the damped mass of the numerical example and
  for the virtual linear axis.
* :func:`refine`: a coarse-to-fine search of the norm-matched set of a
  family (the fastest within a control-norm budget): the grid step is halved
  per level around the current best set, so that level ``L`` searches as
  finely as a grid ``2^L`` times denser.
* :func:`simulate_all`, :func:`rows_from_runs`, :func:`compare`: every tuned
  controller and the impulse law on every plant; one row per controller
  with the worst case over the plants (the runs can be kept and measured
  again, e.g. in another band or for wear).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from itertools import product
from typing import Callable

import numpy as np

from ..core.errors import ParameterError
from ..core.sampled import simulate_sampled
from ..core.validate import check_choice, check_finite_array, check_int, check_positive
from .baselines import (BangBangController, EncoderSensor, PDController, PIDController,
                        SlidingModeController, pd_gains, pid_gains)
from .linear_axis import LinearAxis, backlash_events

__all__ = ["ControlMetrics", "ComparisonRow", "control_metrics", "reversals", "WearMetrics", "wear_metrics",
           "WearRow", "wear_table", "Candidate", "TuneResult", "tune", "RefineResult", "refine",
           "baseline_families", "simulate_all", "rows_from_runs", "compare", "worst_case", "disagreements"]

#: Column header of each :class:`ControlMetrics` field in a displayed table.
_HEADERS = {"settling_time_s": "settling time (s)", "final_error": "final |x|", "abs_integral": "int |u| dt",
            "square_integral": "int u^2 dt", "sign_changes": "sign changes", "total_variation": "total variation"}


@dataclass(frozen=True)
class ControlMetrics:
    """Metrics of one sampled run, or their worst case over several runs (:func:`worst_case`).

    Lengths are in the plant's length unit (m for the damped mass, mm for the
    virtual axis), inputs in its input unit (m/s^2 or N m).

    Attributes
    ----------
    settling_time_s : float
        Settling time (s): the first sample time after which ``|x| <= band``
        holds to the end; ``nan`` if the run ends outside the band.
    final_error : float
        ``|x|`` at the end of the run (length unit).
    abs_integral : float
        ``int |u| dt``, the control norm (input unit times s).
    square_integral : float
        ``int u^2 dt``, the control "power" (input unit squared times s).
    sign_changes : int
        Sign changes of ``u`` between successive non-zero samples (-).
    total_variation : float
        ``sum |u_{k+1} - u_k|`` (input unit).
    """

    settling_time_s: float
    final_error: float
    abs_integral: float
    square_integral: float
    sign_changes: int
    total_variation: float

    def table_row(self) -> dict:
        """The metrics keyed by their column headers (for :func:`~workbook.partI.format_table`).

        Returns
        -------
        dict
            ``{"settling time (s)": ..., "final |x|": ..., "int |u| dt": ...,
            "int u^2 dt": ..., "sign changes": ..., "total variation": ...}``.
        """
        return {_HEADERS[f.name]: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class ComparisonRow:
    """One row of a comparison table (:func:`compare`): a controller and its worst-case metrics.

    Attributes
    ----------
    controller : str
        Controller name (e.g. ``"PD (fastest)"``, ``"impulse, alpha = 0.6"``).
    metrics : ControlMetrics
        Worst case over the plants of the comparison (units as there).
    """

    controller: str
    metrics: ControlMetrics

    def table_row(self) -> dict:
        """The row keyed by column headers: ``controller``, then :meth:`ControlMetrics.table_row`.

        Returns
        -------
        dict
            For :func:`~workbook.partI.format_table`, e.g.
            ``format_table([r.table_row() for r in rows])``.
        """
        return {"controller": self.controller, **self.metrics.table_row()}


def control_metrics(x, u, dt: float, band: float) -> ControlMetrics:
    """Metrics of one sampled run.

    Parameters
    ----------
    x : array_like, shape (N+1,)
        Position at the samples (length unit).
    u : array_like, shape (N,)
        Input held over each sample (input unit).
    dt : float
        Sample time (s), > 0.
    band : float
        Settling band (length unit), > 0.

    Returns
    -------
    ControlMetrics
        ``settling_time_s`` (s): first sample after which ``|x| <= band`` holds
        to the end (``nan`` if outside at the end); ``final_error`` ``|x|`` at
        the end; ``abs_integral`` ``int |u| dt``; ``square_integral``
        ``int u^2 dt``; ``sign_changes`` of ``u`` (between successive non-zero
        samples); ``total_variation`` ``sum |u_{k+1} - u_k|``.
    """
    x, u = check_finite_array(x, "x"), check_finite_array(u, "u")
    if x.ndim != 1 or u.ndim != 1 or len(x) != len(u) + 1:
        raise ParameterError(f"x must have one sample more than u (got {x.shape} and {u.shape})")
    dt, band = check_positive(dt, "dt"), check_positive(band, "band")
    out = np.abs(x) > band
    if out[-1]:
        ts = math.nan
    else:
        ts = float(dt * (np.nonzero(out)[0][-1] + 1)) if out.any() else 0.0
    nz = np.sign(u[u != 0])
    return ControlMetrics(settling_time_s=ts, final_error=float(abs(x[-1])),
                          abs_integral=float(np.abs(u).sum() * dt), square_integral=float((u ** 2).sum() * dt),
                          sign_changes=int(np.count_nonzero(nz[1:] != nz[:-1])),
                          total_variation=float(np.abs(np.diff(u)).sum()))


def reversals(u, threshold: float) -> int:
    """Sign reversals of ``u`` counting only the samples with ``|u| > threshold``.

    Samples with ``|u| <= threshold`` are skipped; a reversal is a change of
    sign between two successive samples that are left. ``threshold = 0``
    gives the sign changes of :func:`control_metrics`.

    Parameters
    ----------
    u : array_like, shape (N,)
        Input per sample (input unit).
    threshold : float
        Smallest ``|u|`` that counts (input unit), >= 0.

    Returns
    -------
    int
    """
    u = check_finite_array(u, "u")
    threshold = check_positive(threshold, "threshold", allow_zero=True)
    sg = np.sign(u[np.abs(u) > threshold])
    return int(np.count_nonzero(sg[1:] != sg[:-1]))


#: Column header of each :class:`WearMetrics` field in a displayed table (input unit, uJ/kg).
_WEAR_HEADERS = {"reversals": "reversals", "thermal_load": "int u^2 dt", "backlash_traversals": "backlash traversals",
                 "impacts": "flank impacts", "impact_energy": "impact energy (uJ/kg)",
                 "max_impact_energy": "largest impact (uJ/kg)"}


@dataclass(frozen=True)
class WearMetrics:
    """Physical wear measures of one sampled run.

    Attributes
    ----------
    reversals : int
        Sign reversals of ``u`` among the samples with ``|u| > reversal_threshold``
        (:func:`reversals`) (-): reversals of the torque large enough to load
        the drive train.
    reversal_threshold : float
        The threshold (input unit), e.g. 1 % of ``u_max``.
    thermal_load : float
        ``int u^2 dt`` (input unit squared times s): the copper losses of a
        motor whose torque is proportional to its current, up to ``R / k_t^2``.
    backlash_traversals : int or None
        Times the motor side left one flank of the backlash and next touched
        the other (:func:`~workbook.partI.linear_axis.backlash_events`) (-);
        ``None`` for a plant without backlash.
    impacts : int or None
        Flank impacts: contacts made after the gap (-); ``None`` without backlash.
    impact_energy : float or None
        Sum of the relative kinetic energies at the impacts, ``mu (1 - mu) (v_m - v_l)^2 / 2``
        per unit total inertia (uJ/kg, i.e. (mm/s)^2); ``None`` without backlash.
    max_impact_energy : float or None
        The largest of them (uJ/kg; 0 without impacts); ``None`` without backlash.
    """

    reversals: int
    reversal_threshold: float
    thermal_load: float
    backlash_traversals: int | None = None
    impacts: int | None = None
    impact_energy: float | None = None
    max_impact_energy: float | None = None


def wear_metrics(result, threshold: float, n_fine: int = 16) -> WearMetrics:
    """Wear measures of one sampled run (:func:`~workbook.core.simulate_sampled` result).

    Parameters
    ----------
    result : SampledResult
        The run; its plant decides whether backlash measures exist (a
        :class:`~workbook.partI.linear_axis.LinearAxis`, also inside a
        :class:`~workbook.partI.baseline_study.FineStepPlant`).
    threshold : float
        Smallest ``|u|`` counted for reversals (input unit), >= 0.
    n_fine : int
        RK4 steps per sample of the resampling for the backlash events, >= 1.

    Returns
    -------
    WearMetrics
    """
    u, dt = np.asarray(result.u, dtype=float), float(result.dt)
    base = dict(reversals=reversals(u, threshold), reversal_threshold=float(threshold),
                thermal_load=float((u ** 2).sum() * dt))
    plant = getattr(result.plant, "base", result.plant)
    if not isinstance(plant, LinearAxis):
        return WearMetrics(**base)
    ev = backlash_events(plant, result.x, u, dt, n_fine)
    return WearMetrics(**base, backlash_traversals=ev.traversals, impacts=ev.impacts,
                       impact_energy=ev.impact_energy,
                       max_impact_energy=float(ev.impact_energies.max()) if ev.impacts else 0.0)


@dataclass(frozen=True)
class WearRow:
    """One controller's wear measures on every plant of a comparison (:func:`wear_table`).

    Attributes
    ----------
    controller : str
        Controller name.
    runs : tuple of WearMetrics
        One per plant (units as there).
    """

    controller: str
    runs: tuple

    def span(self, name: str) -> tuple:
        """Smallest and largest value of a :class:`WearMetrics` field over the runs.

        Parameters
        ----------
        name : str
            Field name, e.g. ``"backlash_traversals"``.

        Returns
        -------
        tuple
            ``(min, max)``; ``(None, None)`` if the field is ``None`` (no backlash).
        """
        if name not in _WEAR_HEADERS:
            raise ParameterError(f"name must be a wear measure {tuple(_WEAR_HEADERS)}, got {name!r}")
        vals = [getattr(r, name) for r in self.runs]
        if any(v is None for v in vals):
            return (None, None)
        return (min(vals), max(vals))

    def table_row(self) -> dict:
        """The row keyed by column headers: counts as ``"min-max"`` over the runs, energies and loads their maximum.

        Returns
        -------
        dict
            For :func:`~workbook.partI.format_table`; the reversal header names the threshold.
        """
        out = {"controller": self.controller}
        for name, head in _WEAR_HEADERS.items():
            lo, hi = self.span(name)
            if lo is None:
                continue
            if name == "reversals":
                head = f"reversals |u| > {self.runs[0].reversal_threshold:.3g}"
            out[head] = (f"{lo}" if lo == hi else f"{lo}-{hi}") if isinstance(lo, int) else float(hi)
        return out


def wear_table(runs: dict, threshold: float, n_fine: int = 16) -> list[WearRow]:
    """Wear measures of kept runs (:func:`simulate_all`), one :class:`WearRow` per controller.

    Parameters
    ----------
    runs : dict
        ``{controller: [SampledResult per plant]}``.
    threshold : float
        Smallest ``|u|`` counted for reversals (input unit), >= 0 (e.g. ``0.01 u_max``).
    n_fine : int
        RK4 steps per sample of the resampling, >= 1.

    Returns
    -------
    list of WearRow
        In the order of ``runs``.
    """
    return [WearRow(name, tuple(wear_metrics(r, threshold, n_fine) for r in results))
            for name, results in runs.items()]


@dataclass(frozen=True)
class Candidate:
    """One controller family with its tuning grid.

    Attributes
    ----------
    name : str
        Family name (table row).
    make : callable
        ``make(**params) -> controller``.
    grid : list of dict
        Parameter sets to try.
    describe : callable
        ``describe(params) -> str``: the tuned parameters in words, with units.
    axes : dict, optional
        ``{parameter: (values, "log" or "lin")}``: the grid as a product of
        axes, evenly spaced on a log or linear scale (what :func:`refine`
        refines); ``None`` if the grid is not such a product.
    """

    name: str
    make: Callable
    grid: list
    describe: Callable
    axes: dict | None = None


@dataclass(frozen=True)
class TuneResult:
    """Outcome of :func:`tune`.

    Attributes
    ----------
    name : str
        Family name.
    params : dict
        The best parameter set.
    worst_settling : float
        Its worst-case settling time over the plants (s; inf if one does not settle).
    evaluated : int
        Parameter sets simulated.
    table : list of tuple
        ``(params, worst settling (s), worst int |u| dt)`` per evaluated set.
    """

    name: str
    params: dict
    worst_settling: float
    evaluated: int
    table: list


def worst_case(runs: list[ControlMetrics]) -> ControlMetrics:
    """Worst case of :func:`control_metrics` results: the maximum of every metric (``nan`` settling wins).

    Parameters
    ----------
    runs : list of ControlMetrics
        Metrics of one controller on several plants (not empty).

    Returns
    -------
    ControlMetrics
        The maximum of each field over ``runs`` (units unchanged); a field is
        ``nan`` if it is ``nan`` in any run (a run that did not settle).
    """
    if not runs:
        raise ParameterError("runs must not be empty (metrics of at least one run)")
    out = {}
    for f in fields(ControlMetrics):
        vals = [getattr(r, f.name) for r in runs]
        out[f.name] = math.nan if any(isinstance(v, float) and math.isnan(v) for v in vals) else max(vals)
    return ControlMetrics(**out)


def _run(ctrl, plant, x0, t_final, dt, band):
    res = simulate_sampled(plant, ctrl, x0, t_final, dt)
    return control_metrics(res.x[0], res.u, dt, band)


def _evaluate(candidate, params, plants, x0, t_final, dt, band):
    """Worst settling time (inf if a run ends outside the band) and worst int |u| dt of one parameter set."""
    w = worst_case([_run(candidate.make(**params), p, x0(p) if callable(x0) else x0, t_final, dt, band)
                    for p in plants])
    ts = w.settling_time_s
    return (math.inf if math.isnan(ts) else ts), w.abs_integral


def tune(candidate: Candidate, plants, x0, t_final: float, dt: float, band: float,
         budget: int = 12, seed: int = 0) -> TuneResult:
    """Pick the parameter set with the best worst-case settling time over ``plants``.

    If the grid holds more than ``budget`` sets, a seeded random subset of
    ``budget`` sets is tried (numpy Generator with ``seed``). Ties (and runs
    that do not settle) are broken by the worst ``int |u| dt``.

    Parameters
    ----------
    candidate : Candidate
        The family and its grid.
    plants : sequence of Plant
        The plants of the uncertainty set (e.g. ``D_min``, ``D_max`` and a ``D(t)``).
    x0 : array_like or callable
        Initial state, or ``x0(plant)``.
    t_final : float
        Simulated time (s), > 0.
    dt : float
        Sample time (s), > 0.
    band : float
        Settling band (length unit), > 0.
    budget : int
        Largest number of parameter sets simulated, >= 1.
    seed : int
        Seed of the subset choice.

    Returns
    -------
    TuneResult
    """
    budget = check_int(budget, "budget", 1)
    grid = list(candidate.grid)
    if not grid:
        raise ParameterError(f"candidate {candidate.name!r} has an empty grid")
    if len(grid) > budget:
        idx = np.sort(np.random.default_rng(seed).choice(len(grid), size=budget, replace=False))
        grid = [grid[i] for i in idx]
    table = [(params, *_evaluate(candidate, params, plants, x0, t_final, dt, band)) for params in grid]
    best = min(table, key=lambda r: (r[1], r[2]))
    return TuneResult(candidate.name, best[0], best[1], len(table), table)


@dataclass(frozen=True)
class RefineResult:
    """Outcome of :func:`refine`: the norm-matched set of one family, level by level.

    Attributes
    ----------
    name : str
        Family name.
    history : list of tuple
        ``(level, params, worst settling (s), worst int |u| dt, sets evaluated so far)``
        per level, level 0 the starting table; ``params`` is ``None`` (and the
        times ``inf``) while no set fits the budget.
    table : list of tuple
        ``(params, worst settling (s), worst int |u| dt)`` of every evaluated set.
    """

    name: str
    history: list
    table: list

    @property
    def params(self):
        """The norm-matched set of the last level (``None`` if no set fits)."""
        return self.history[-1][1]

    @property
    def worst_settling(self) -> float:
        """Its worst-case settling time (s; inf if none fits)."""
        return self.history[-1][2]


def _key(params: dict) -> tuple:
    return tuple(sorted((k, float(f"{float(v):.12g}")) for k, v in params.items()))


def _matched(table, norm_budget):
    ok = [r for r in table if r[2] <= norm_budget and math.isfinite(r[1])]
    return min(ok, key=lambda r: (r[1], r[2])) if ok else None


def refine(candidate: Candidate, plants, x0, t_final: float, dt: float, band: float, norm_budget: float,
           table, levels: int, first_level: int = 1) -> RefineResult:
    """Coarse-to-fine search of the fastest set within a control-norm budget (the "norm-matched" set).

    Level 0 is ``table`` (e.g. :attr:`TuneResult.table` of the family's
    grid). At level ``l`` the step of every axis of ``candidate.axes`` is
    the grid's step divided by ``2^l`` (on its log or linear scale); every
    neighbour of the current best set at that step (``3^n - 1`` sets for
    ``n`` axes, inside the grid's range) not yet evaluated is simulated on
    ``plants``, and the best set is chosen again: the fastest worst-case
    settling time among the sets whose worst ``int |u| dt`` does not exceed
    ``norm_budget`` (ties: the smaller norm). Level ``L`` resolves the
    parameters as finely as a grid ``2^L`` times denser, at a cost that
    grows only linearly with ``L``. A search can be continued by passing
    its :attr:`RefineResult.table` and ``first_level = L + 1``.

    Parameters
    ----------
    candidate : Candidate
        The family; needs :attr:`Candidate.axes`.
    plants : sequence of Plant
        The plants of the uncertainty set.
    x0 : array_like or callable
        Initial state, or ``x0(plant)``.
    t_final, dt : float
        Simulated time and sample time (s), > 0.
    band : float
        Settling band (length unit), > 0.
    norm_budget : float
        Largest worst-case ``int |u| dt`` (input unit times s), > 0.
    table : list of tuple
        Evaluated sets ``(params, worst settling (s), worst int |u| dt)``, not empty.
    levels : int
        Last level, >= ``first_level - 1`` (``first_level - 1``: no new level).
    first_level : int
        First new level, >= 1.

    Returns
    -------
    RefineResult
    """
    if not candidate.axes:
        raise ParameterError(f"candidate {candidate.name!r} has no axes to refine (Candidate.axes is None)")
    norm_budget = check_positive(norm_budget, "norm_budget")
    first_level = check_int(first_level, "first_level", 1)
    levels = check_int(levels, "levels", first_level - 1)
    table = list(table)
    if not table:
        raise ParameterError("table must hold at least one evaluated set")
    seen = {_key(r[0]) for r in table}
    axes = {}
    for name, (values, scale) in candidate.axes.items():
        check_choice(scale, ("log", "lin"), f"axes[{name!r}] scale")
        v = np.sort(np.asarray(values, dtype=float))
        if scale == "log" and v[0] <= 0:
            raise ParameterError(f"axes[{name!r}] on a log scale needs positive values, got {v[0]}")
        w = np.log(v) if scale == "log" else v
        step = float(np.median(np.diff(w))) if len(w) > 1 else 0.0
        axes[name] = (scale, w[0], w[-1], step)

    def record(level):
        best = _matched(table, norm_budget)
        return (level, None, math.inf, math.inf, len(table)) if best is None else (level, best[0], best[1], best[2],
                                                                                  len(table))
    history = [record(first_level - 1)]
    for level in range(first_level, levels + 1):
        best = history[-1][1]
        if best is None:
            history.append(record(level))
            continue
        offsets = []
        for name, (scale, lo, hi, step) in axes.items():
            c = math.log(best[name]) if scale == "log" else float(best[name])
            h = step / 2 ** level
            vals = [c + k * h for k in (-1, 0, 1) if lo - 1e-9 * abs(h) <= c + k * h <= hi + 1e-9 * abs(h)]
            offsets.append([math.exp(w) if scale == "log" else w for w in vals])
        for combo in product(*offsets):
            params = dict(zip(axes, combo))
            if _key(params) in seen:
                continue
            seen.add(_key(params))
            table.append((params, *_evaluate(candidate, params, plants, x0, t_final, dt, band)))
        history.append(record(level))
    return RefineResult(candidate.name, history, table)


def baseline_families(u_max: float, dt: float, D_nominal: float, gain: float = 1.0, x_deadband: float = 0.0,
                      v_deadband: float = 0.0, encoder: tuple | None = None, omegas=None,
                      slopes=None, layers=None, curve_dampings=None) -> list[Candidate]:
    """PD, PID, bang-bang and sliding mode with their grids (one family each).

    Parameters
    ----------
    u_max : float
        Actuator limit (input unit), > 0.
    dt : float
        Sample time (s), > 0.
    D_nominal : float
        Nominal damping for the pole placement and the switching curve grid (1/s), > 0.
    gain : float
        Acceleration per input unit, > 0.
    x_deadband, v_deadband : float
        Dead bands of the bang-bang law (the impulse law's), >= 0.
    encoder : tuple, optional
        ``(resolution, v_init)``: measure through :class:`EncoderSensor` (virtual axis).
    omegas : sequence of float, optional
        Pole magnitudes (1/s) for PD and PID (default 8 values, ``D_nominal`` to ``40 D_nominal``).
    slopes : sequence of float, optional
        Sliding surface slopes ``c`` (1/s) (default ``[1, 2, 4, 8] D_nominal``).
    layers : sequence of float, optional
        Boundary layers ``phi`` as multiples of ``gain u_max dt`` (default ``[1, 4, 16]``).
    curve_dampings : sequence of float, optional
        Dampings ``D_c`` of the switching curve (1/s) (default ``[0, 0.5, 1, 1.5] D_nominal``).

    Returns
    -------
    list of Candidate
    """
    u_max, dt, D = check_positive(u_max, "u_max"), check_positive(dt, "dt"), check_positive(D_nominal, "D_nominal")
    omegas = list(D * np.geomspace(1.0, 40.0, 8)) if omegas is None else list(omegas)
    slopes = [D * k for k in (1, 2, 4, 8)] if slopes is None else list(slopes)
    step = gain * u_max * dt
    layers = [step * k for k in (1, 4, 16)] if layers is None else [step * k for k in layers]
    curve_dampings = [D * k for k in (0, 0.5, 1, 1.5)] if curve_dampings is None else list(curve_dampings)

    def sensor():
        return None if encoder is None else EncoderSensor(encoder[0], dt, encoder[1])

    def make_pd(omega):
        return PDController(*pd_gains(omega, D), u_max, gain, sensor())

    def make_pid(omega):
        kp, ki, kd = pid_gains(omega, D)
        return PIDController(kp, ki, kd, u_max, dt, gain, sensor())

    return [
        Candidate("PD", make_pd, [{"omega": w} for w in omegas],
                  lambda p: f"poles at -{p['omega']:.4g} 1/s (x2)", {"omega": (omegas, "log")}),
        Candidate("PID", make_pid, [{"omega": w} for w in omegas],
                  lambda p: f"poles at -{p['omega']:.4g} 1/s (x3), anti-windup", {"omega": (omegas, "log")}),
        Candidate("bang-bang", lambda D_c: BangBangController(u_max, D_c, x_deadband, v_deadband, gain, sensor()),
                  [{"D_c": d} for d in curve_dampings],
                  lambda p: f"switching curve for D_c = {p['D_c']:.4g} 1/s", {"D_c": (curve_dampings, "lin")}),
        Candidate("sliding mode", lambda c, phi: SlidingModeController(c, phi, u_max, gain, sensor()),
                  [{"c": c, "phi": f} for c in slopes for f in layers],
                  lambda p: f"c = {p['c']:.4g} 1/s, phi = {p['phi']:.4g}", {"c": (slopes, "log"), "phi": (layers, "log")}),
    ]


def simulate_all(controllers: dict, plants, x0, t_final: float, dt: float) -> dict:
    """Run every controller on every plant and keep the runs.

    Parameters
    ----------
    controllers : dict
        ``{name: factory}``, ``factory()`` returning a fresh controller.
    plants : sequence of Plant
        The uncertainty set.
    x0 : array_like or callable
        Initial state, or ``x0(plant)``.
    t_final : float
        Simulated time (s), > 0.
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    dict
        ``{name: [SampledResult per plant]}`` in the order of ``controllers``.
    """
    return {name: [simulate_sampled(p, factory(), x0(p) if callable(x0) else x0, t_final, dt) for p in plants]
            for name, factory in controllers.items()}


def rows_from_runs(runs: dict, band: float) -> list[ComparisonRow]:
    """Comparison rows of kept runs (:func:`simulate_all`): worst case over the plants, settling into ``band``.

    Parameters
    ----------
    runs : dict
        ``{name: [SampledResult per plant]}``.
    band : float
        Settling band (length unit), > 0.

    Returns
    -------
    list of ComparisonRow
        ``ComparisonRow(name, worst_case(metrics))`` per controller, in the order of ``runs``.
    """
    return [ComparisonRow(name, worst_case([control_metrics(r.x[0], r.u, r.dt, band) for r in results]))
            for name, results in runs.items()]


def compare(controllers: dict, plants, x0, t_final: float, dt: float, band: float) -> list[ComparisonRow]:
    """Run every controller on every plant; one row per controller, worst case over the plants.

    Parameters
    ----------
    controllers : dict
        ``{name: factory}``, ``factory()`` returning a fresh controller.
    plants : sequence of Plant
        The uncertainty set.
    x0 : array_like or callable
        Initial state, or ``x0(plant)``.
    t_final : float
        Simulated time (s), > 0.
    dt : float
        Sample time (s), > 0.
    band : float
        Settling band (length unit), > 0.

    Returns
    -------
    list of ComparisonRow
        ``ComparisonRow(name, worst_case(metrics))`` per controller, in the order of ``controllers``.
    """
    return rows_from_runs(simulate_all(controllers, plants, x0, t_final, dt), band)


def disagreements(rows_a: list[ComparisonRow], rows_b: list[ComparisonRow], rel: float = 0.1,
                  abs_tols: dict | None = None, keys=tuple(_HEADERS)) -> list[str]:
    """Where two :func:`compare` tables (same controllers, e.g. two integration methods) differ.

    A metric agrees if ``|a - b| <= rel * max(|a|, |b|) + abs_tols.get(metric, 0)``;
    two ``nan`` settling times agree.

    Parameters
    ----------
    rows_a, rows_b : list of ComparisonRow
        Rows with the same ``controller`` names in the same order.
    rel : float
        Relative tolerance of the metrics, > 0.
    abs_tols : dict, optional
        Absolute tolerance per metric, keyed by :class:`ControlMetrics` field
        and in its unit (e.g. ``{"settling_time_s": 2e-3, "final_error": 1e-4}``).
    keys : sequence of str
        :class:`ControlMetrics` fields compared (default all).

    Returns
    -------
    list of str
        ``"controller: metric a vs b"`` (the metric by its column header) for
        every metric outside the tolerance (empty if they agree).
    """
    rel = check_positive(rel, "rel")
    abs_tols = dict(abs_tols or {})
    for name, given in (("keys", list(keys)), ("abs_tols", list(abs_tols))):
        unknown = [k for k in given if k not in _HEADERS]
        if unknown:
            raise ParameterError(f"{name} must name fields of ControlMetrics {tuple(_HEADERS)}, got {unknown}")
    for k, v in abs_tols.items():
        check_positive(v, f"abs_tols[{k!r}]", allow_zero=True)
    out = []
    for ra, rb in zip(rows_a, rows_b):
        if ra.controller != rb.controller:
            raise ParameterError(f"rows differ in order: {ra.controller!r} vs {rb.controller!r}")
        for k in keys:
            a, b = float(getattr(ra.metrics, k)), float(getattr(rb.metrics, k))
            if math.isnan(a) and math.isnan(b):
                continue
            tol = rel * max(abs(a), abs(b)) + abs_tols.get(k, 0.0)
            if not abs(a - b) <= tol:
                out.append(f"{ra.controller}: {_HEADERS[k]} {a:.4g} vs {b:.4g}")
    return out
