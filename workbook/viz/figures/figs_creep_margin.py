"""Figures of notebook 16: braking, the velocity deficit and the creep-margin trade-off (Part II).

Plotting functions take result objects of :mod:`workbook.partII` (``MinTimeResult``,
:class:`~workbook.partII.experiments.creep_margin.MarginRow`) and an optional ``ax``/``axes``;
they return the Figure. Every simulation is of the virtual two-mass model
(no hardware).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["plot_braking", "plot_deficit", "plot_margin_study", "plot_tradeoff", "fig_braking", "fig_creep_tradeoff"]

_LINE_COLORS = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["impulse_ii"], COLORS["muted"])


@figure_function
def plot_braking(results: dict, axes=None):
    """Input and LP-model velocity of mass 1 of minimum-time profiles (e.g. without and with braking).

    Parameters
    ----------
    results : dict
        ``{label: MinTimeResult}``.
    axes : sequence of two matplotlib.axes.Axes, optional
        Input and velocity axes (default: a new figure, shared time axis).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 5.0), ax=axes)
    for (label, r), col in zip(results.items(), _LINE_COLORS):
        axes[0].step(r.t, r.u * 1e3, where="post", color=col, label=f"{label}:\nt_min = {r.t_min:.3f} s")
        axes[1].plot(r.T * np.arange(r.N + 1), r.x[2], color=col, label=label)
    axes[0].set_ylabel("input torque\nu (mN m)")
    legend_outside(axes[0])
    axes[0].set_title("Minimum-time LP profiles (virtual two-mass model)")
    axes[1].set_ylabel("mass 1:\nomega1 (rad/s)")
    axes[1].set_xlabel("time t (s)")
    return fig


@figure_function
def plot_deficit(params, N: int, T: float | None = None, ax=None):
    """Velocity deficit ``d(t) = -d omega1 / d fc`` of the LP model and its two closed-form bounds (C3).

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of samples.
    T : float, optional
        Sampling time (s), default ``params.T``.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partII.experiments.creep_margin import deficit_bound, velocity_deficit
    fig, ax = new_figure(ax=ax)
    T = params.T if T is None else T
    t = T * np.arange(N + 1)
    w = np.sqrt(params.k / params.J1 + params.k / params.J2)
    ax.plot(t, velocity_deficit(params, N, T), color=COLORS["main"], label="LP model d(t) (eq. (5))")
    ax.plot(t, deficit_bound(params, t), color=COLORS["second"], ls="--", label="t/J + J2/(J1 J w) (C3)")
    ax.plot(t, deficit_bound(params, t, spring=False), color=COLORS["muted"], ls=":",
            label="t/J1 (C3), sharper for t < 1/w")
    ax.axvline(1.0 / w, color=COLORS["muted"], lw=0.8)
    ax.set_ylim(-0.1 * deficit_bound(params, t[-1]), 1.5 * deficit_bound(params, t[-1]))
    ax.set_xlabel("time t (s); thin line: t = 1/w")
    ax.set_ylabel("deficit per friction error (rad/s per N m)")
    ax.set_title("Velocity lost by mass 1 per unit error of fc")
    legend_outside(ax)
    return fig


@figure_function
def plot_margin_study(studies: dict, rel_fc: float = 0.01, axes=None):
    """``t_min(eps)`` and the exact-plant miss at ``+rel_fc`` friction against the creep margin ``eps``.

    Parameters
    ----------
    studies : dict
        ``{label: list of MarginRow}`` (:func:`~workbook.partII.experiments.creep_margin.margin_sweep`).
    rel_fc : float
        Relative friction error of the lower panel (one of the studied errors).
    axes : sequence of two matplotlib.axes.Axes, optional

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 5.6), ax=axes)
    for (label, rows), col in zip(studies.items(), _LINE_COLORS):
        eps = [r.eps for r in rows]
        axes[0].semilogx(eps, [r.t_min for r in rows], "o-", color=col, label=label)
        axes[1].loglog(eps, [r.fc_rest[rel_fc] for r in rows], "o-", color=col, label=f"{label}: exact plant")
        axes[1].loglog(eps, [r.fc_linear[rel_fc] for r in rows], ":", color=col)
    axes[0].set_ylabel("minimum time t_min (s)")
    legend_outside(axes[0])
    axes[0].set_title("Creep margin eps of eq. (7) (virtual two-mass model)")
    axes[1].set_ylabel(f"miss |theta1 - x_f| at fc +{rel_fc:.0%} (rad)")
    axes[1].set_xlabel("creep margin eps (rad/s)")
    legend_outside(axes[1], title="dotted: linear model")   # the misses rise through every corner
    return fig


@figure_function
def plot_tradeoff(studies: dict, ax=None):
    """Trade-off: survivable friction error against the time the margin costs.

    Parameters
    ----------
    studies : dict
        ``{label: list of MarginRow}`` made with the bisection (``MarginRow.survivable``);
        the time cost is ``t_min - t_min`` of the label's smallest ``eps``.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for (label, rows), col in zip(studies.items(), _LINE_COLORS):
        t0 = min(r.t_min for r in rows)
        cost = [1e3 * (r.t_min - t0) for r in rows]
        surv = [max(r.survivable, 1e-5) * 100 for r in rows]           # bisection (contiguous from 0)
        ax.semilogy(cost, surv, "o-", color=col, label=label)
    ax.set_xlabel("time cost t_min(eps) - t_min(smallest eps) (ms)")
    ax.set_ylabel("contiguous survivable dfc/fc (%)")
    ax.set_title("What the creep margin buys (exact stick-slip plant)")
    ax.legend()
    return fig


@register("partII_braking", "Minimum-time profiles with 0 <= u <= Umax (eq. (8)) and with braking (virtual model)")
@figure_function
def fig_braking(axes=None):
    """Registered figure: the nominal minimum-time profile without and with braking.

    Parameters
    ----------
    axes : sequence of Axes, optional
        Draw into these axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partII import load_two_mass, min_time
    p = load_two_mass()
    return plot_braking({"0 <= u <= Umax": min_time(p), "braking": min_time(p, braking=True)}, axes=axes)


@register("partII_creep_tradeoff", "Creep margin eps: survivable friction error against time cost (virtual model)")
@figure_function
def fig_creep_tradeoff(ax=None):
    """Registered figure: the creep-margin trade-off, interior point and vertex, with and without braking.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Draw into this axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    return plot_tradeoff(_tradeoff_studies(), ax=ax)


@lru_cache(maxsize=1)
def _tradeoff_studies():
    """The margin sweeps of :func:`fig_creep_tradeoff` (about 30 s; computed once per process)."""
    from ...partII import load_two_mass
    from ...partII.experiments.creep_margin import margin_sweep
    p = load_two_mass()
    grid = np.geomspace(1e-4, 0.3, 7)
    kw = dict(fc_errors=(0.01,), k_errors=())
    return {"interior point": margin_sweep(p, grid, **kw),
            "vertex (dual simplex)": margin_sweep(p, grid, ("HIGHS",), **kw),
            "interior point, braking": margin_sweep(p, grid, braking=True, **kw)}
