"""Figures of Part I (Ruderman & Iwasaki 2014): phase planes, design region, Fig. 6, the regimes of control (ii).

One module for the Part I phase-plane figures:

- plot functions (``plot_*``): they take result objects of :mod:`workbook.partI`
  and :mod:`workbook.core.sampled` and an optional ``ax`` (``axes`` for several
  panels) to draw into, and return a
  :class:`~workbook.viz.figures.style.FigurePlot` (the figure, the axes and the
  artists drawn);
- the registered figures (``fig0X``, ``design_region``, ``threshold_effect``,
  ``fig_*``), built from them; they compute their data with the defaults
  documented in their docstrings (the numerical example of ``data/``) and
  accept ``ax`` (``axes`` for Fig. 6) as well.

Notebook 03's two-panel figures (:func:`plot_regimes`: creeping against
one-kick crossing; :func:`plot_ideal_vs_sampled`: a design outside the region,
ideal against sampled law) take the notebook's runs; their registered
``fig_*`` functions simulate them with the notebook's settings.
"""
from __future__ import annotations

import numpy as np

from ...core.errors import ParameterError
from ...core.sampled import simulate_sampled
from ...core.validate import check_positive
from ...partI import (DampedMass, ImpulseLaw, SampledImpulseController, beta_for_cycle_ratio, beta_interval,
                     numerical_example, random_damping, simulate_ideal, stop_ratios)
from .registry import register
from .style import COLORS, STYLES, active_style, figure_function, legend_outside, new_figure

__all__ = [
    "plot_phase", "plot_time_response", "plot_impulses", "plot_free_motion", "damping_label", "rest_set_label",
    "plot_design_region", "plot_jump_map", "fig01", "fig02", "fig03", "fig04", "fig05",
    "fig06", "design_region", "threshold_effect", "plot_regimes", "fig_regimes", "plot_ideal_vs_sampled",
    "fig_ideal_vs_sampled",
]

# --------------------------------------------------------------------------
# Plot functions: draw results into ``ax``, return what they drew
# --------------------------------------------------------------------------

_MARK = {"i": ("v", COLORS["impulse_i"], "control (i)"), "ii": ("^", COLORS["impulse_ii"], "control (ii)")}
_JUMP_MARKERS = ("o", "s", "D", "^", "v", "P")
_JUMP_COLORS = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["impulse_ii"], COLORS["muted"],
                COLORS["impulse_i"])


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


def damping_label(D: float) -> str:
    """The legend label of a free-motion trajectory at damping ``D`` (Fig. 1 and its explorer).

    Parameters
    ----------
    D : float
        Damping (1/s).

    Returns
    -------
    str
    """
    return f"D = {D:.3g} 1/s"


def rest_set_label(lo: float, hi: float) -> str:
    """The legend label of the set ``E_x`` of rest positions ``[lo, hi]`` (m) (Fig. 1 and its explorer).

    Parameters
    ----------
    lo, hi : float
        Ends of the set (m).

    Returns
    -------
    str
    """
    return f"equilibria $E_x$ = [{lo:.3g}, {hi:.3g}] m"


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
                label=damping_label(D) if i in (0, n_traj - 1) else None)
    lo, hi = plant.equilibrium_set(x0)
    ax.plot([lo, hi], [0, 0], color=COLORS["second"], lw=5, alpha=0.6, solid_capstyle="butt",
            label=rest_set_label(lo, hi))
    ax.plot(*x0, "ko", ms=4, label="initial state")
    ax.plot(0, 0, "k*", ms=8, label="target (0, 0)")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("position x (m)")
    ax.set_ylabel("velocity ẋ (m/s)")
    legend_outside(ax)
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
            ax.text(alpha[mid], b_iso[mid], f"ρ={level:g}", fontsize="small", color=COLORS["muted"],
                    va="bottom", ha="left", clip_on=True)
    ax.fill_between(alpha, lo, np.minimum(hi, top), where=hi > lo, color=COLORS["region"],
                    alpha=0.6, label="admissible: reaches 0 and contracts")
    ax.plot(alpha, np.full_like(alpha, D_max / 2), color=COLORS["second"],
            label="β = D_max/2 (eq. (15))")
    ax.plot(alpha, np.minimum(hi, top), color=COLORS["main"],
            label="β = D_min α/(2α−1) (ρ = 1 at D_min)")
    for a, b, lab in (points or []):
        ax.plot(a, b, "k o", ms=5)
        ax.annotate(lab, (a, b), textcoords="offset points", xytext=(4, 4), fontsize="small")
    ax.set_xlim(0.5, 1.0)
    ax.set_ylim(0, top)
    ax.set_xlabel("α (-)")
    ax.set_ylabel("β (1/s)")
    ax.set_title(f"design region for D in [{D_min:g}, {D_max:g}] 1/s")
    legend_outside(ax)
    return fig


@figure_function
def plot_jump_map(results, ax=None, colors=None, markers=None):
    """Fig. 4: velocity after vs before each control (i) impulse, for several results.

    Parameters
    ----------
    results : list of (str, result)
        Legend label and result (events with ``control``, ``v_before`` and
        ``v_after`` in m/s); each its own hollow marker, shrinking from one
        result to the next (8 pt to 4 pt) so coinciding points stay visible.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    colors : sequence of str, optional
        One colour per result (default: one colour role each).
    markers : sequence of (str, float), optional
        Marker and its size (pt) per result (default: the shrinking markers).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    sizes = np.linspace(8.0, 4.0, max(len(results), 2))
    colors = colors or [_JUMP_COLORS[i % len(_JUMP_COLORS)] for i in range(len(results))]
    markers = markers or [(_JUMP_MARKERS[i % len(_JUMP_MARKERS)], sizes[i]) for i in range(len(results))]
    for (label, res), c, (m, ms) in zip(results, colors, markers):
        a = np.array([(e.v_before, e.v_after) for e in res.events if e.control == "i"])
        if len(a):
            ax.plot(a[:, 0], a[:, 1], m, ms=ms, mfc="none", mew=1.2, color=c, label=label)
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("velocity before impulse ẋ(0⁻) (m/s)")
    ax.set_ylabel("velocity after impulse ẋ(0⁺) (m/s)")
    legend_outside(ax)
    return fig


# --------------------------------------------------------------------------
# Registered figures (data from the numerical example unless stated)
# --------------------------------------------------------------------------

@register("partI_fig01", "Fig. 1: free-motion trajectory manifold and equilibria E_x")
@figure_function
def fig01(D_min: float = 20.0, D_max: float = 35.0, x0=(-0.3, 20.0), ax=None):
    """Fig. 1 for ``D`` in ``[D_min, D_max]`` (default: the numerical example's range).

    Parameters
    ----------
    D_min, D_max : float
        Damping bounds (1/s), ``0 < D_min <= D_max``.
    x0 : array_like, shape (2,)
        Initial state ``[x (m), v (m/s)]``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        See :func:`plot_free_motion` (seven trajectories).
    """
    fig = plot_free_motion(DampedMass(0.5 * (D_min + D_max), D_min, D_max), x0, ax=ax)
    (ax if ax is not None else fig.axes[0]).set_title("Fig. 1: free motion with damping uncertainty")
    return fig


@register("partI_fig02", "Fig. 2: trajectory with control (i), exact hybrid simulation")
@figure_function
def fig02(alpha: float = 0.75, Ds=(20.0, 27.5, 35.0), x0=(-0.3, 20.0), ax=None):
    """Fig. 2: control (i) alone reverses the motion at x = 0 (ideal law, constant D).

    Control (ii) is disabled by a dead band larger than the motion (10 m) and
    the law stops after one impulse; ``beta = 20`` 1/s, 0.3 s simulated. An
    arrow marks each jump.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    Ds : sequence of float
        Constant damping values (1/s), at most three (one colour each).
    x0 : array_like, shape (2,)
        Initial state ``[x (m), v (m/s)]``, moving towards ``x = 0``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for D, c in zip(Ds, (COLORS["main"], COLORS["second"], COLORS["third"])):
        law = ImpulseLaw(alpha, 20.0, v_stop=0.05, x_deadband=10.0, max_impulses=1)
        res = simulate_ideal(DampedMass(D), law, x0, 0.3)
        plot_phase(res, ax=ax, color=c, label=f"D = {D:g} 1/s")
        p = res.events[0]
        ax.annotate("", xy=(0, p.v_after), xytext=(0, p.v_before),
                    arrowprops=dict(arrowstyle="->", color=c, lw=1.2))
    ax.set_title(f"Fig. 2: control (i), α = {alpha}: jump ẋ⁺ = (1 − 2α) ẋ⁻ at x = 0")
    ax.legend()
    return fig


@register("partI_fig03", "Fig. 3: inclined cyclic orbits around x = 0 from finite sampling")
@figure_function
def fig03(alpha: float = 0.75, rate: float = 1000.0, ax=None):
    """Fig. 3: sampled control (i) near x = 0 (default 1 kHz so the orbits are visible).

    The sampled position overshoots x = 0 by about ``v dt``, the return
    crossing fires control (i) again: the trajectory chatters on inclined
    orbits around the ẋ-axis whose velocity shrinks by ``2 alpha - 1`` per
    crossing. ``D = 27.5`` 1/s, ``beta = 20`` 1/s, 0.1 s from ``(-0.3 m, 20 m/s)``;
    the x-range is three times the largest ``|x|`` of a control (i) impulse.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    rate : float
        Sampling rate (Hz), > 0.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    law = ImpulseLaw(alpha, 20.0, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    res = simulate_sampled(DampedMass(27.5), SampledImpulseController(law, 1 / rate),
                           (-0.3, 20.0), 0.1, 1 / rate)
    plot = plot_phase(res, ax=ax, marker=".", ms=4)
    plot.artists[0].set_label(f"trajectory, dots: samples every {1e3 / rate:g} ms")
    xs = [e.x for e in res.events if e.control == "i"]
    if xs:
        w = 3 * max(abs(min(xs)), abs(max(xs)))
        ax.set_xlim(-w, w)
    ax.set_title(f"Fig. 3: sampled control (i) at {rate:g} Hz, α = {alpha}: orbits around x = 0")
    legend_outside(ax)
    return fig


@register("partI_fig04", "Fig. 4: velocity transitions of control (i), independent of D")
@figure_function
def fig04(alphas=(0.6, 0.75, 0.9), Ds=(20.0, 35.0), ax=None):
    """Fig. 4: jump map of control (i) for several alpha and D (ideal law).

    Points for different ``D`` fall on the same line ``v+ = (1 - 2 alpha) v-``
    (drawn in grey). Each run: ``beta = 20`` 1/s, 2 s from ``(-0.3 m, 20 m/s)``.

    Parameters
    ----------
    alphas : sequence of float
        Weight factors of control (i) (-), each in (0.5, 1); one colour each (at most six).
    Ds : sequence of float
        Constant damping values (1/s); one marker each (at most three).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    results, colors, markers = [], [], []
    shapes = [("o", 8.0), ("s", 4.5), ("D", 3.5)]           # one per D: a large circle around a small square
    for a, c in zip(alphas, _JUMP_COLORS):
        for D, m in zip(Ds, shapes):
            law = ImpulseLaw(a, 20.0, v_stop=0.05)
            results.append((f"α = {a}, D = {D:g} 1/s", simulate_ideal(DampedMass(D), law, (-0.3, 20.0), 2.0)))
            colors.append(c)
            markers.append(m)
    plot_jump_map(results, ax=ax, colors=colors, markers=markers)
    v = np.linspace(0, 16, 2)
    for a in alphas:
        ax.plot(v, (1 - 2 * a) * v, color=COLORS["muted"], lw=0.7)
    ax.set_title("Fig. 4: ẋ⁺ = (1 − 2α) ẋ⁻ for every D (eq. (12))")
    return fig


@register("partI_fig05", "Fig. 5: trajectories after a stop, kick of control (ii) on both sides of beta = D/2")
@figure_function
def fig05(D: float = 30.0, x_star: float = -0.3, ratios=(0.3, 0.45, 0.5, 0.55, 0.8), ax=None):
    """Fig. 5: from rest at ``x*`` a kick ``2 beta |x*|`` travels ``2 beta |x*| / D``.

    For ``beta < D/2`` it stops short of ``x = 0`` and control (ii) kicks
    again (creeping); for ``beta > D/2`` it crosses (eq. (17)). Each run:
    ``alpha = 0.75``, at most four impulses, 0.5 s simulated.

    Parameters
    ----------
    D : float
        Constant damping (1/s), > 0.
    x_star : float
        Rest position of the start (m), < 0 for the drawn x-range.
    ratios : sequence of float
        ``beta / D`` of the runs (-).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    cmap = __import__("matplotlib").colormaps["plasma"]
    for i, r in enumerate(ratios):
        law = ImpulseLaw(0.75, r * D, v_stop=0.01, x_deadband=1e-3, max_impulses=4)
        res = simulate_ideal(DampedMass(D), law, (x_star, 0.0), 0.5)
        plot_phase(res, ax=ax, color=cmap(i / len(ratios)), label=f"β = {r:.2g} D",
                   mark_impulses=False)
    ax.set_xlim(x_star * 1.05, -0.25 * x_star)
    ax.set_title(f"Fig. 5: kicks of control (ii) from x* = {x_star} m, D = {D:g} 1/s")
    legend_outside(ax)
    return fig


@register("partI_design_region", "Our addition: admissible alpha-beta region for D in [20, 35] 1/s")
@figure_function
def design_region(D_min: float = 20.0, D_max: float = 35.0, ax=None):
    """alpha-beta design region with the paper's designs marked.

    Parameters
    ----------
    D_min, D_max : float
        Damping bounds (1/s), ``0 < D_min <= D_max``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        See :func:`plot_design_region`; marked: ``(0.9, 20)`` and ``(0.6, 20)``.
    """
    return plot_design_region(D_min, D_max, ax=ax, points=[
        (0.9, 20.0, "α=0.9, β=20"), (0.6, 20.0, "α=0.6, β=20")])


def _five_axes(axes):
    """``axes`` as a list of five Axes (the panels of Fig. 6 and the zoom)."""
    axes = list(np.ravel(axes))
    if len(axes) != 5:
        raise ParameterError(f"axes must hold five Axes (panels (a)-(d) and the zoom (e)), got {len(axes)}")
    return axes


def _fig06_axes(axes):
    """Figure, panels (a)-(e) and the legend's own axes (None: legend right of (b)) of :func:`fig06`.

    Given ``axes`` are checked and used as they are. A new figure is laid out
    for the style in force: slides (16:9) put (a)-(c) left and (d), (e) and
    the legend right; paper (one column) stacks full-width panels over the
    legend; the notebook stacks the panels and puts the legend right of (b).
    """
    if axes is not None:
        axes = _five_axes(axes)
        return axes[0].figure, axes, None
    legend_ax, inner = None, 3              # panels above (d): no tick labels on their time axis
    if active_style() is STYLES["slides"]:
        fig, grid = new_figure(3, 2, figsize=STYLES["slides"]["figure.figsize"])
        axes, legend_ax, inner = [grid[0, 0], grid[1, 0], grid[2, 0], grid[0, 1], grid[1, 1]], grid[2, 1], 2
        axes[2].set_xlabel("time t (s)")
    elif active_style() is STYLES["paper"]:
        fig, grid = new_figure(6, 1, figsize=(6.4, 11.0), layout="constrained",
                               gridspec_kw={"height_ratios": [1, 1, 1, 1, 1, 0.6]})
        axes, legend_ax = list(grid[:5]), grid[5]
    else:
        fig, axes = new_figure(5, 1, figsize=(6.4, 10.5), gridspec_kw={"height_ratios": [1, 1, 1, 1, 0.9],
                                                                          "hspace": 0.6})
    for ax in axes[1:4]:
        ax.sharex(axes[0])
    for ax in axes[:inner]:
        ax.tick_params(labelbottom=False)
    if legend_ax is not None:
        legend_ax.set_axis_off()
    return fig, list(axes), legend_ax


@register("partI_fig06", "Fig. 6: numerical example, (a) damping, (b) position, (c) velocity, (d) impulses; "
                        "(e) zoom of (c)")
@figure_function
def fig06(example=None, sampled=None, ideal=None, zoom=(0.0175, 0.0215), axes=None):
    """Fig. 6 (a)-(d): sampled law at 10 kHz (solid) and ideal law (dashed), and (e) a zoom of (c).

    Parameters
    ----------
    example : NumericalExample, optional
        Default :func:`workbook.partI.numerical_example`.
    sampled, ideal : dict alpha -> result, optional
        Default: simulated here with ``example.law(alpha, "sampled")`` and
        ``example.law(alpha, "ideal")``.
    zoom : (float, float)
        Time window (s) of panel (e): the velocity of the sampled law, its chattering.
    axes : sequence of five matplotlib.axes.Axes, optional
        Panels (a)-(e) to draw into (default: a new figure; (a)-(d) share the
        time axis, (e) has its own).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        The figure of ``axes[0]``.
    """
    ex = example or numerical_example()
    if sampled is None:
        sampled = {a: simulate_sampled(ex.plant, SampledImpulseController(ex.law(a), ex.dt),
                                       ex.x0, ex.t_final, ex.dt) for a in ex.alphas}
    if ideal is None:
        ideal = {a: simulate_ideal(ex.plant, ex.law(a, "ideal"), ex.x0, ex.t_final)
                 for a in ex.alphas}
    fig, axes, legend_ax = _fig06_axes(axes)
    t = np.linspace(0, ex.t_final, 2001)
    axes[0].step(t, ex.plant.damping(t), where="post", color=COLORS["muted"])
    rate = f"{1e-3 / ex.dt:g} kHz"
    if legend_ax is None:
        axes[0].set_title(f"Fig. 6: numerical example; solid: sampled at {rate}, dashed: ideal law"
                          "\n(damping profile: our assumption)")
    else:                                   # slides: one short title over both columns
        fig.suptitle(f"Fig. 6: sampled at {rate} (solid), ideal law (dashed)")
        axes[0].set_title("damping profile: our assumption", loc="left")
    axes[0].set_ylabel("damping D (1/s)")
    for a, c in zip(ex.alphas, (COLORS["main"], COLORS["second"])):
        res, ide = sampled[a], ideal[a]
        axes[1].plot(res.t, res.x[0], color=c, label=f"α = {a}: sampled, {res.n_events} impulses")
        ti, xi = ide.dense(4000)
        axes[1].plot(ti, xi[0], "--", color=c, lw=1, label=f"α = {a}: ideal, {ide.n_events} impulses")
        axes[2].plot(res.t, res.x[1], color=c)
        axes[2].plot(ti, xi[1], "--", color=c, lw=1)
        m = (res.t >= zoom[0]) & (res.t <= zoom[1])
        axes[4].plot(res.t[m] * 1e3, res.x[1][m], ".-", color=c, ms=4, lw=0.8)
        plot_impulses(res, ax=axes[3], color=c)
        plot_impulses(ide, ax=axes[3], color=c, label=None)
    axes[1].set_ylabel("position x (m)")
    axes[2].set_ylabel("velocity ẋ (m/s)")
    axes[2].axvspan(*zoom, color=COLORS["region"], alpha=0.6, lw=0)
    if legend_ax is None:
        legend_outside(axes[1])
    else:
        legend_ax.legend(*axes[1].get_legend_handles_labels(), loc="center", frameon=False)
    axes[3].set_xlabel("time t (s)")
    axes[4].set_xlabel("time t (ms)")
    axes[4].set_ylabel("velocity ẋ (m/s)")
    window = f"{zoom[0] * 1e3:g}-{zoom[1] * 1e3:g} ms"
    axes[4].set_title(f"(e) zoom of (c), shaded there: sampled law, {window}" if legend_ax is None
                      else f"(e) zoom of (c), sampled law, {window}", loc="left")
    if legend_ax is not None:               # slides: the short names, the panel letters say which is which
        for ax, label in zip(axes, ("D (1/s)", "x (m)", "ẋ (m/s)", "Δẋ (m/s)", "ẋ (m/s)")):
            ax.set_ylabel(label)
    for ax, letter in zip(axes, "abcd"):
        ax.text(0.995, 0.95, f"({letter})", transform=ax.transAxes, ha="right", va="top")
    return fig


@register("partI_threshold", "Our addition: effect of the stop-detector threshold v_stop (ideal law)")
@figure_function
def threshold_effect(v_stops=(0.5, 0.1, 0.02, 0.005), alpha: float = 0.6, D: float = 27.5, ax=None):
    """Position against time of the ideal law for several stop thresholds.

    A lower ``v_stop`` waits longer for each stop (``ln(|v|/v_stop)/D``), so
    settling slows down although each cycle contracts by the same ``rho``.
    Each run: ``beta = 20`` 1/s, 1.5 s from ``(-0.3 m, 20 m/s)``.

    Parameters
    ----------
    v_stops : sequence of float
        Stop-detector thresholds (m/s), > 0.
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    D : float
        Constant damping (1/s), > 0.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    cmap = __import__("matplotlib").colormaps["cividis"]
    for i, vs in enumerate(v_stops):
        law = ImpulseLaw(alpha, 20.0, v_stop=vs, x_deadband=1e-4, v_deadband=1e-3)
        res = simulate_ideal(DampedMass(D), law, (-0.3, 20.0), 1.5)
        t, x = res.dense(4000)
        ax.plot(t, x[0], color=cmap(i / len(v_stops)),
                label=f"v_stop = {vs:g} m/s: {res.n_events} impulses, {res.termination}")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("position x (m)")
    ax.set_title(f"ideal law, α = {alpha}, β = 20 1/s, D = {D:g} 1/s: stop threshold")
    ax.legend()
    return fig


# --------------------------------------------------------------------------
# Notebook 03: the two regimes of control (ii), ideal against sampled law
# --------------------------------------------------------------------------

_JUMPS = {"i": (COLORS["impulse_i"], "jump of control (i)"), "ii": (COLORS["impulse_ii"], "kick of control (ii)")}


@figure_function
def plot_regimes(runs, axes=None):
    """Phase planes side by side, every impulse drawn as a vertical jump (notebook 03).

    One legend, right of the last panel, names the jumps of every panel.

    Parameters
    ----------
    runs : dict
        ``{title: result}``: one panel each, the title completed with the
        counts of kicks (ii) and jumps (i); results of two states
        ``(x (m), v (m/s))`` whose events have ``kind``, ``x``,
        ``v_before`` and ``v_after``.
    axes : sequence of Axes, optional
        One per run (default: a new figure, one row).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    column = axes is None and active_style() in (STYLES["paper"], STYLES["slides"])   # legend below, titles wrapped
    fig, axes = new_figure(1, len(runs), figsize=(4.2 * len(runs), 4.6 if column else 3.8), ax=axes, squeeze=False,
                           **({"layout": "constrained"} if column else {}))
    handles = {}
    for ax, (name, res) in zip(np.ravel(axes), runs.items()):
        plot_phase(res, ax=ax, mark_impulses=False, lw=1)
        for kind, (color, label) in _JUMPS.items():
            ev = [e for e in res.events if e.kind == kind]
            if ev:
                handles[label] = ax.vlines([e.x for e in ev], [e.v_before for e in ev], [e.v_after for e in ev],
                                           color=color, lw=1.5, label=label)
        ax.set_title((name.replace(", ", ",\n", 1) if column else name)
                     + f":\n{res.count('ii')} kicks (ii), {res.count('i')} jumps (i)")
    if handles and column:
        fig.legend(handles=list(handles.values()), loc="outside lower center", ncols=len(handles))
    elif handles:
        legend_outside(np.ravel(axes)[-1], handles=list(handles.values()))
    return fig


@register("partI_regimes", "Our addition: creeping (beta < D_min/2) and one-kick crossing (beta > D_max/2), "
          "random D(t) in [20, 35] 1/s")
@figure_function
def fig_regimes(D_min: float = 20.0, D_max: float = 35.0, betas=(8.0, 20.0), seed: int = 0, axes=None):
    """The two regimes of the kick (ii) for a damping jumping at random in ``[D_min, D_max]`` every 5 ms.

    Each run: ``alpha = 0.75``, stop threshold 1e-6 m/s, dead band 1 mm,
    20 s from rest at ``x = -0.3`` m, :func:`~workbook.partI.random_damping`
    with ``seed`` (the same profile for every ``beta``).

    Parameters
    ----------
    D_min, D_max : float
        Damping bounds (1/s), ``0 < D_min < D_max``.
    betas : sequence of float
        Gains of control (ii) (1/s), one panel each.
    seed : int
        Seed of the damping profile.
    axes : sequence of Axes, optional
        One per ``beta`` (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        See :func:`plot_regimes`.
    """
    runs = {_regime(beta, D_min, D_max): simulate_ideal(random_damping(seed, D_min, D_max, t_end=20.0),
                                                        ImpulseLaw(0.75, beta, v_stop=1e-6, x_deadband=1e-3),
                                                        (-0.3, 0.0), 20.0)
            for beta in betas}
    return plot_regimes(runs, axes=axes)


def _regime(beta: float, D_min: float, D_max: float) -> str:
    """Panel title of :func:`fig_regimes`: what ``beta`` (1/s) buys for ``D`` in ``[D_min, D_max]``."""
    if beta < D_min / 2:
        return f"creeping, beta = {beta:g} 1/s < D_min/2"
    if beta > D_max / 2:
        return f"one-kick crossing, beta = {beta:g} 1/s > D_max/2"
    return f"creeping or crossing, beta = {beta:g} 1/s in [D_min/2, D_max/2]"


@figure_function
def plot_ideal_vs_sampled(ideal, sampled, t_ideal: float = 3.0, t_sampled: float = 0.1, axes=None):
    """Position against time of the ideal law (left) and of the sampled law (right), the same design.

    The left title gives the measured cycle ratio (the geometric mean of
    :func:`~workbook.partI.stop_ratios`), the right one the sampling rate
    and the final ``|x|`` of the run (which may go on past ``t_sampled``).

    Parameters
    ----------
    ideal : HybridResult
        The ideal law (:func:`~workbook.partI.simulate_ideal`).
    sampled : SampledResult
        The sampled law (:func:`~workbook.core.simulate_sampled`; ``dt`` in s).
    t_ideal, t_sampled : float
        Time shown of each run (s), > 0.
    axes : sequence of two Axes, optional
        Ideal and sampled panels (default: a new figure, one row).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(1, 2, figsize=(10, 3.6), ax=axes)
    t, x = ideal.dense(4000, t_end=t_ideal)
    axes[0].plot(t, x[0], color=COLORS["main"])
    ratios = stop_ratios(ideal)
    title = "ideal law"
    if ratios:
        rho = float(np.exp(np.mean(np.log(ratios))))
        title += f":\n|x*| {'grows' if rho > 1 else 'shrinks'} by ρ = {rho:.2g} per cycle"
    axes[0].set_title(title)
    axes[1].plot(sampled.t, sampled.x[0], color=COLORS["main"])
    axes[1].set_xlim(0, t_sampled)
    axes[1].set_title(f"sampled law, {1e-3 / sampled.dt:g} kHz:\n"
                      f"|x| = {abs(sampled.x[0, -1]):.0e} m at t = {sampled.t[-1]:.3g} s")
    for ax in axes:
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("position x (m)")
    return fig


@register("partI_ideal_vs_sampled", "Our addition: beyond the design region (rho = 2.4) the ideal law diverges, "
          "the 10 kHz sampled law converges")
@figure_function
def fig_ideal_vs_sampled(alpha: float = 0.9, beta: float = 20.0, D: float = 10.0, rate: float = 1e4, axes=None):
    """A design above the upper bound of the region: ideal law against the sampled law, constant ``D``.

    Both from rest at ``x = -0.3`` m. Ideal: stop threshold 1e-6 m/s, dead
    band 0.1 mm, at most 12 impulses, 20 s. Sampled: stop threshold and
    velocity dead band 1e-3 m/s, dead band 0.1 mm, 1 s.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    beta : float
        Gain of control (ii) (1/s), > 0.
    D : float
        Constant damping (1/s), > 0.
    rate : float
        Sampling rate of the sampled law (Hz), > 0.
    axes : sequence of two Axes, optional
        As in :func:`plot_ideal_vs_sampled`.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    ideal = simulate_ideal(DampedMass(D), ImpulseLaw(alpha, beta, v_stop=1e-6, x_deadband=1e-4, max_impulses=12),
                           (-0.3, 0.0), 20.0)
    law = ImpulseLaw(alpha, beta, v_stop=1e-3, x_deadband=1e-4, v_deadband=1e-3)
    sampled = simulate_sampled(DampedMass(D), SampledImpulseController(law, 1 / rate), (-0.3, 0.0), 1.0, 1 / rate)
    return plot_ideal_vs_sampled(ideal, sampled, axes=axes)
