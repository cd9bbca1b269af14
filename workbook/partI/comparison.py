"""The impulse law against robust feedback under the same damping uncertainty and actuator limit (Part I, Sec. V).

The paper claims a lower control norm and less actuator wear than bang-bang
or sliding-mode control. This module measures it:

* :class:`ControlMetrics`: the metrics of one run (or the worst case over
  several) with their units; :class:`ComparisonRow`: one controller's row
  of a comparison table.
* :func:`control_metrics`: settling time into a band, final error,
  ``int |u| dt``, ``int u^2 dt``, sign changes of ``u`` and its total variation.
* :func:`tune`: a grid search (seeded random subset if the grid exceeds the
  budget) minimising the worst-case settling time over a set of plants,
  ties broken by the worst ``int |u| dt``.
* :func:`baseline_families`: the controllers of :mod:`workbook.partI.baselines`
  with their tuning grids, for the damped mass of the numerical example and
  for the virtual linear axis.
* :func:`compare`: every tuned controller and the impulse law on every plant;
  one row per controller with the worst case over the plants.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Callable

import numpy as np

from ..core.errors import ParameterError
from ..core.sampled import simulate_sampled
from ..core.validate import check_finite_array, check_int, check_positive
from .baselines import (BangBangController, EncoderSensor, PDController, PIDController,
                        SlidingModeController, pd_gains, pid_gains)

__all__ = ["ControlMetrics", "ComparisonRow", "control_metrics", "Candidate", "TuneResult", "tune",
           "baseline_families", "compare", "worst_case", "disagreements"]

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
    """

    name: str
    make: Callable
    grid: list
    describe: Callable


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
    table = []
    for params in grid:
        runs = [_run(candidate.make(**params), p, x0(p) if callable(x0) else x0, t_final, dt, band)
                for p in plants]
        w = worst_case(runs)
        ts = w.settling_time_s
        table.append((params, math.inf if math.isnan(ts) else ts, w.abs_integral))
    best = min(table, key=lambda r: (r[1], r[2]))
    return TuneResult(candidate.name, best[0], best[1], len(table), table)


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
                  lambda p: f"poles at -{p['omega']:.4g} 1/s (x2)"),
        Candidate("PID", make_pid, [{"omega": w} for w in omegas],
                  lambda p: f"poles at -{p['omega']:.4g} 1/s (x3), anti-windup"),
        Candidate("bang-bang", lambda D_c: BangBangController(u_max, D_c, x_deadband, v_deadband, gain, sensor()),
                  [{"D_c": d} for d in curve_dampings],
                  lambda p: f"switching curve for D_c = {p['D_c']:.4g} 1/s"),
        Candidate("sliding mode", lambda c, phi: SlidingModeController(c, phi, u_max, gain, sensor()),
                  [{"c": c, "phi": f} for c in slopes for f in layers],
                  lambda p: f"c = {p['c']:.4g} 1/s, phi = {p['phi']:.4g}"),
    ]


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
    rows = []
    for name, factory in controllers.items():
        runs = [_run(factory(), p, x0(p) if callable(x0) else x0, t_final, dt, band) for p in plants]
        rows.append(ComparisonRow(name, worst_case(runs)))
    return rows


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
