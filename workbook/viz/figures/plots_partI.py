"""Plotting helpers of Part I (Ruderman & Iwasaki 2014): phase planes, time responses, design region.

Each takes result objects of :mod:`workbook.partI` or :mod:`workbook.core.sampled`
and an optional ``ax`` (``axes`` for several panels) to draw into, and
returns the Figure. The registered figures of :mod:`workbook.viz.figures.figs_partI`
are built from them (that module re-exports them).
"""
from __future__ import annotations

import numpy as np

from ...core.validate import check_positive
from ...partI import DampedMass, beta_for_cycle_ratio, beta_interval
from .style import COLORS, figure_function, new_figure

__all__ = ["plot_phase", "plot_time_response", "plot_impulses", "plot_free_motion",
           "plot_design_region", "plot_jump_map"]

_MARK = {"i": ("v", COLORS["impulse_i"], "control (i)"), "ii": ("^", COLORS["impulse_ii"], "control (ii)")}


@figure_function
def plot_phase(result, ax=None, label=None, color=None, mark_impulses=True, **kw):
    """Phase-plane trajectory (x, v) of a simulation result.

    Parameters
    ----------
    result : HybridResult or SampledResult
        A two-state result ``(x (m), v (m/s))``, drawn with
        :meth:`~workbook.core.result.TimeResponse.dense` (4000 points).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    label : str, optional
        Legend label of the trajectory.
    color : str, optional
        Line colour (default ``COLORS["main"]``).
    mark_impulses : bool
        Mark the states just before the impulses (triangles: control (i)
        down, control (ii) up; labelled only when ``label`` is None).
    **kw
        Passed to :meth:`matplotlib.axes.Axes.plot` for the trajectory.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    t, x = result.dense(4000)
    ax.plot(x[0], x[1], color=color or COLORS["main"], label=label, **kw)
    if mark_impulses:
        for ctrl, (m, c, lab) in _MARK.items():
            pts = [(e.x, e.v_before) for e in result.events if e.kind == ctrl]
            if pts:
                a = np.array(pts)
                ax.plot(a[:, 0], a[:, 1], m, color=c, ms=4, ls="none", label=lab if label is None else None)
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("position x (m)")
    ax.set_ylabel("velocity ẋ (m/s)")
    return fig


@figure_function
def plot_time_response(result, axes=None, label=None, color=None, **kw):
    """Position and velocity against time on two axes ``(ax_x, ax_v)``.

    Parameters
    ----------
    result : HybridResult or SampledResult
        A two-state result ``(x (m), v (m/s))`` (4000 dense points).
    axes : sequence of two matplotlib.axes.Axes, optional
        Position and velocity axes (default: a new figure, shared time axis).
    label : str, optional
        Legend label of both lines.
    color : str, optional
        Line colour (default ``COLORS["main"]``).
    **kw
        Passed to :meth:`matplotlib.axes.Axes.plot` for both lines.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        The figure of ``axes[0]``.
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 4.8), ax=axes)
    t, x = result.dense(4000)
    axes[0].plot(t, x[0], color=color or COLORS["main"], label=label, **kw)
    axes[1].plot(t, x[1], color=color or COLORS["main"], label=label, **kw)
    axes[0].set_ylabel("position x (m)")
    axes[1].set_ylabel("velocity ẋ (m/s)")
    axes[1].set_xlabel("time t (s)")
    return fig


@figure_function
def plot_impulses(result, ax=None, label=None, color=None, offset: float = 0.0):
    """Impulse weights (signed velocity change, m/s) as stems at their times.

    Parameters
    ----------
    result : HybridResult or SampledResult
        A result whose events have a time ``t`` (s) and a ``weight`` (m/s).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    label : str, optional
        Legend label of the stems.
    color : str, optional
        Colour (default ``COLORS["main"]``).
    offset : float
        Shift added to the event times (s).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    ev = result.events
    if ev:
        t = np.array([e.t for e in ev]) + offset
        w = np.array([e.weight for e in ev])
        ax.vlines(t, 0, w, color=color or COLORS["main"], lw=1.0, label=label)
        ax.plot(t, w, "o", color=color or COLORS["main"], ms=2.5)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("impulse weight Δẋ (m/s)")
    return fig


@figure_function
def plot_free_motion(plant: DampedMass, x0, n_traj: int = 7, ax=None):
    """Fig. 1: free-motion trajectories for constant D in [D_min, D_max] and the set E_x.

    Along each trajectory ``v = v0 - D (x - x0)`` (eq. (14), case (c)), drawn
    from ``x0`` to its rest position ``x0 + v0 / D``.

    Parameters
    ----------
    plant : DampedMass
        Supplies ``D_min``, ``D_max`` (1/s) and :meth:`~workbook.partI.DampedMass.equilibrium_set`.
    x0 : array_like, shape (2,)
        Initial state ``[x (m), v (m/s)]``.
    n_traj : int
        Number of trajectories, ``D`` evenly spaced over ``[D_min, D_max]``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    x0 = plant.check_state(x0)
    Ds = np.linspace(plant.D_min, plant.D_max, n_traj)
    cmap = __import__("matplotlib").colormaps["viridis"]
    for i, D in enumerate(Ds):
        x_end = x0[0] + x0[1] / D
        xs = np.linspace(x0[0], x_end, 50)
        ax.plot(xs, x0[1] - D * (xs - x0[0]), color=cmap(i / max(n_traj - 1, 1)),
                label=f"D = {D:.3g} 1/s" if i in (0, n_traj - 1) else None)
    lo, hi = plant.equilibrium_set(x0)
    ax.plot([lo, hi], [0, 0], color=COLORS["second"], lw=5, alpha=0.6, solid_capstyle="butt",
            label=f"equilibria $E_x$ = [{lo:.3g}, {hi:.3g}] m")
    ax.plot(*x0, "ko", ms=4, label="initial state")
    ax.plot(0, 0, "k*", ms=8, label="target (0, 0)")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("position x (m)")
    ax.set_ylabel("velocity ẋ (m/s)")
    ax.legend(loc="upper right")
    return fig


@figure_function
def plot_design_region(D_min: float, D_max: float, ax=None, points=None, n: int = 200,
                       top: float | None = None):
    """Admissible alpha-beta region for a damping range (our addition).

    Shaded: ``D_max/2 < beta < D_min alpha/(2 alpha - 1)`` (kick reaches 0 and
    every cycle contracts, see :func:`workbook.partI.beta_interval`).
    Grey lines: worst-case cycle ratio ``max_D rho`` (attained at ``D_min``)
    at 0.1, 0.25, 0.5 and 0.75, in closed form (:func:`workbook.partI.beta_for_cycle_ratio`).

    Parameters
    ----------
    D_min, D_max : float
        Damping bounds (1/s), ``0 < D_min <= D_max``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    points : list of (alpha, beta, label), optional
        Designs to mark.
    n : int
        Number of alpha values of the curves, in ``[0.501, 0.999]``.
    top : float, optional
        Upper end of the beta axis (1/s), > 0; default ``3 D_max``. The
        region is clipped there.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    alpha = np.linspace(0.501, 0.999, n)
    lo, hi = np.array([beta_interval(a, D_min, D_max) for a in alpha]).T
    top = 3 * D_max if top is None else check_positive(top, "top")
    for level in (0.1, 0.25, 0.5, 0.75):      # iso-lines of the worst-case cycle ratio (at D_min)
        b_iso = beta_for_cycle_ratio(level, alpha, D_min)
        keep = (b_iso <= top) & (b_iso > D_max / 2)
        if keep.any():
            ax.plot(alpha[keep], b_iso[keep], color=COLORS["muted"], lw=0.7)
            mid = np.flatnonzero(keep)[keep.sum() // 2]
            ax.text(alpha[mid], b_iso[mid], f"ρ={level:g}", fontsize=7, color=COLORS["muted"],
                    va="bottom", ha="left", clip_on=True)
    ax.fill_between(alpha, lo, np.minimum(hi, top), where=hi > lo, color=COLORS["region"],
                    alpha=0.6, label="admissible: reaches 0 and contracts")
    ax.plot(alpha, np.full_like(alpha, D_max / 2), color=COLORS["second"],
            label="β = D_max/2 (eq. (15))")
    ax.plot(alpha, np.minimum(hi, top), color=COLORS["main"],
            label="β = D_min α/(2α−1) (ρ = 1 at D_min)")
    for a, b, lab in (points or []):
        ax.plot(a, b, "k o", ms=5)
        ax.annotate(lab, (a, b), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlim(0.5, 1.0)
    ax.set_ylim(0, top)
    ax.set_xlabel("α (-)")
    ax.set_ylabel("β (1/s)")
    ax.set_title(f"design region for D in [{D_min:g}, {D_max:g}] 1/s")
    ax.legend(loc="upper right", fontsize=7)
    return fig


@figure_function
def plot_jump_map(results, ax=None):
    """Fig. 4: velocity after vs before each control (i) impulse, for several results.

    Parameters
    ----------
    results : list of (str, result)
        Legend label and result (events with ``control``, ``v_before`` and
        ``v_after`` in m/s); the markers shrink from one result to the next.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for i, (label, res) in enumerate(results):
        ev = res.events
        a = np.array([(e.v_before, e.v_after) for e in ev if e.control == "i"])
        if len(a):
            ax.plot(a[:, 0], a[:, 1], "o", ms=5 - i, label=label)
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("velocity before impulse ẋ(0⁻) (m/s)")
    ax.set_ylabel("velocity after impulse ẋ(0⁺) (m/s)")
    ax.legend(fontsize=7)
    return fig
