"""Figures of the Part I case study: the virtual linear axis (Sec. IV, Figs. 9-13).

All runs are simulations of the *virtual* testbed of :mod:`workbook.partI`
(no hardware); every title says so.
"""
from __future__ import annotations

import numpy as np

from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["plot_axis_free_motion", "plot_ranked_runs", "fig09", "fig10_11"]

_RANK_COLORS = {"best": COLORS["third"], "middle": COLORS["main"], "worst": COLORS["impulse_i"]}


@figure_function
def plot_axis_free_motion(results, D: float, x0: float, v0: float, ax=None):
    """Phase plane of free-motion runs (motor side) with the nominal line ``v = v0 - D (x - x0)``.

    Parameters
    ----------
    results : sequence of SampledResult
        Free-motion runs of :func:`workbook.partI.free_motion` (motor side
        ``x_m`` in mm, ``v_m`` in mm/s).
    D : float
        Nominal damping (1/s), > 0.
    x0 : float
        Start position of the nominal line (mm).
    v0 : float
        Start velocity of the nominal line (mm/s).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for i, r in enumerate(results):
        ax.plot(r.x[0], r.x[1], color=COLORS["muted"], lw=0.8, label="virtual runs" if i == 0 else None)
    x = np.linspace(x0, x0 + v0 / D, 50)
    ax.plot(x, v0 - D * (x - x0), "--", color=COLORS["main"], label=f"nominal: ẋ = {v0:g} − {D:g} (x − x0)")
    ax.axvline(0, color="k", lw=0.6)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("motor-side position x (mm)")
    ax.set_ylabel("velocity ẋ (mm/s)")
    ax.set_title("Fig. 9 (virtual testbed): free motion with friction spread")
    legend_outside(ax)
    return fig


@figure_function
def plot_ranked_runs(ranked: dict, backlash: float, axes=None, title: str = ""):
    """Best, middle and worst runs: motor-side position with the backlash band, and the pulses.

    Parameters
    ----------
    ranked : dict
        :func:`workbook.partI.rank_runs`'s ``{"best" | "middle" | "worst":
        (run, result, controller)}``.
    backlash : float
        Half-width of the shaded band (mm).
    axes : sequence of two matplotlib.axes.Axes, optional
        Position and input axes (default: a new figure, shared time axis).
    title : str
        Title of the first axes (default: "Controlled position (virtual testbed)").

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        The figure of ``axes[0]``.
    """
    fig, axes = new_figure(2, 1, ax=axes, sharex=True, figsize=(6.4, 5.6)) if axes is None \
        else (axes[0].figure, axes)
    for which, (run, res, ctrl) in ranked.items():
        c = _RANK_COLORS[which]
        axes[0].plot(res.t, res.x[0], color=c, label=f"{which}: {res.n_events} impulses")
        axes[1].step(res.t[:-1], res.u, where="post", color=c, lw=1)
    axes[0].axhspan(-backlash, backlash, color=COLORS["region"], alpha=0.6, lw=0,
                    label=f"± backlash ({backlash * 1e3:g} µm)")
    axes[0].set_ylabel("motor-side\nposition x (mm)")
    legend_outside(axes[0])
    axes[0].set_title(title or "Controlled position (virtual testbed)")
    axes[1].set_ylabel("control\nu (N m)")
    axes[1].set_xlabel("time t (s)")
    return fig


@register("partI_fig09_virtual", "Fig. 9 analogue: free motion of the virtual linear axis (10 seeded runs)")
@figure_function
def fig09(n_runs: int = 10, seed: int = 0, ax=None):
    """Free motion from -0.6 mm at about 50 mm/s, ``n_runs`` seeded runs of the virtual axis.

    Start position and velocity are the shipped set's ``x0_list[0]`` and ``v0``.

    Parameters
    ----------
    n_runs : int
        Number of seeded runs, >= 1.
    seed : int
        Seed of :func:`workbook.partI.draw_runs`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partI import draw_runs, free_motion, load_linear_axis
    p = load_linear_axis()
    x0 = p.x0_list[0]
    runs = [free_motion(p, r, x0) for r in draw_runs(p, n_runs, seed)]
    return plot_axis_free_motion(runs, p.D, x0, p.v0, ax=ax)


@register("partI_fig10_11_virtual", "Figs. 10-11 analogue: best/middle/worst controlled runs from -0.6 mm (virtual axis)")
@figure_function
def fig10_11(n_runs: int = 10, seed: int = 0, axes=None):
    """Impulse control from -0.6 mm: best, middle and worst of ``n_runs`` seeded runs.

    Start position is the shipped set's ``x0_list[0]``; runs ranked by
    :func:`workbook.partI.rank_runs` (settling into the backlash band).

    Parameters
    ----------
    n_runs : int
        Number of seeded runs, >= 1.
    seed : int
        Seed of :func:`workbook.partI.draw_runs`.
    axes : sequence of two matplotlib.axes.Axes, optional
        Position and input axes (default: a new figure, shared time axis).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partI import case_runs, load_linear_axis, rank_runs
    p = load_linear_axis()
    ranked = rank_runs(case_runs(p, p.x0_list[0], n=n_runs, seed=seed))
    return plot_ranked_runs(ranked, p.backlash, axes=axes,
                            title=f"Figs. 10-11 (virtual testbed): from {p.x0_list[0]:g} mm, "
                                  f"α = {p.alpha:g}, β = {p.beta:g}, best/middle/worst of {n_runs}")
