"""Figures of the virtual testbed of Part II (Figs. 3-8), the pulse correction and the MIP benchmark.

Every testbed figure is a simulation (no hardware): its title says
"virtual testbed (simulation)". Plotting functions take result objects of
:mod:`workbook.partII.experiments.testbed`, :mod:`workbook.partII.experiments.feedback_runs` and
:mod:`workbook.partII.lp.mip` and return the Figure.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["VT", "plot_extreme_runs", "plot_boxplots", "plot_spring_torque", "plot_final_errors",
           "plot_export", "plot_corrected_run", "plot_feedback_spread", "plot_seed_study", "plot_mip"]

#: Title suffix of every testbed figure.
VT = "virtual testbed (simulation)"
_RUN_COLORS = {"max": COLORS["second"], "min": COLORS["main"], "best": COLORS["third"]}


@figure_function
def plot_extreme_runs(ex, design, axes=None, fig_no=""):
    """Figs. 3-4: positions of the runs with the largest, smallest and best steady-state error.

    Parameters
    ----------
    ex : Experiments
    design : str
        Key of ``ex.runs``.
    axes : pair of Axes, optional
    fig_no : str
        Paper figure number for the title.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 5.6), ax=axes)
    rank = ex.ranking(design)
    for which, i in rank.items():
        r = ex.runs[design][i]
        for j, ax in enumerate(axes):
            ax.plot(r.t, r.x[j], color=_RUN_COLORS[which], lw=1.2,
                    label=f"{which}: run {i}, error {r.final_error:+.3f} rad")
    for j, ax in enumerate(axes):
        ax.axhline(ex.params.x_f, color=COLORS["muted"], ls=":", lw=0.8)
        ax.axvline(ex.t_f(design), color=COLORS["muted"], ls="--", lw=0.8)
        ax.set_ylabel(f"theta{j + 1} (rad)")
    legend_outside(axes[0])
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(f"{fig_no} {design}: extreme and best of {len(ex.runs[design])} runs, {VT}")
    return fig


def _boxes(ax, t, X, every, width):
    idx = np.unique(np.round(np.arange(0, t[-1] + 1e-9, every) / (t[1] - t[0])).astype(int))
    idx = idx[idx < len(t)]
    ax.boxplot(X[:, idx], positions=t[idx], widths=width, whis=1.5, manage_ticks=False,
               flierprops={"marker": ".", "markersize": 3}, medianprops={"color": COLORS["second"]})
    ax.plot(t, X.mean(axis=0), color=COLORS["main"], lw=1.0, label="mean")
    ax.plot(t, X.max(axis=0), color=COLORS["muted"], lw=0.8, label="max / min")
    ax.plot(t, X.min(axis=0), color=COLORS["muted"], lw=0.8)


@figure_function
def plot_boxplots(ex, design, axes=None, every=0.05, fig_no=""):
    """Figs. 5-6: box plots of the positions of all runs at every ``every`` s, mean and max/min curves.

    Boxes: quartiles and median; whiskers: the furthest point within 1.5
    inter-quartile ranges; dots: points beyond (the paper's convention).

    Parameters
    ----------
    ex : Experiments
    design : str
    axes : pair of Axes, optional
    every : float
        Time between boxes (s).
    fig_no : str

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 6.0), ax=axes)
    t, X = ex.states(design)
    for j, ax in enumerate(axes):
        _boxes(ax, t, X[:, j], every, 0.6 * every)
        ax.axvline(ex.t_f(design), color=COLORS["muted"], ls="--", lw=0.8)
        ax.set_ylabel(f"theta{j + 1} (rad)")
    legend_outside(axes[0])
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(f"{fig_no} {design}: distribution of {X.shape[0]} runs per time step, {VT}")
    return fig


@figure_function
def plot_spring_torque(ex, designs=None, ax=None, fig_no="Figs. 7-8"):
    """Figs. 7-8: max and mean over the runs of the spring torque ``k |theta1 - theta2|``.

    Parameters
    ----------
    ex : Experiments
    designs : sequence of str, optional
        Default: all designs of ``ex``.
    ax : Axes, optional
    fig_no : str

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    colors = [COLORS["main"], COLORS["second"], COLORS["third"], COLORS["impulse_ii"]]
    for i, d in enumerate(designs or list(ex.runs)):
        t, mx, mn = ex.spring_torque(d)
        c = colors[i % len(colors)]
        ax.plot(t, mx * 1e3, color=c, label=f"{d}: max (peak {mx.max() * 1e3:.2f} mN m)")
        ax.plot(t, mn * 1e3, color=c, ls="--", lw=1.0, label=f"{d}: mean")
        ax.axvline(ex.t_f(d), color=c, ls=":", lw=0.8)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("spring torque k |theta1 - theta2| (mN m)")
    legend_outside(ax)
    ax.set_title(f"{fig_no}: max and mean spring torque over the runs, {VT}")
    return fig


@figure_function
def plot_final_errors(ex, designs=None, ax=None, paper=None):
    """Steady-state errors of every run per design, with the paper's ranges as bands.

    Parameters
    ----------
    ex : Experiments
    designs : sequence of str, optional
    ax : Axes, optional
    paper : dict, optional
        ``{design: (lo, hi)}`` in rad, drawn as shaded bands.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    names = designs or list(ex.runs)
    for i, d in enumerate(names):
        e = ex.final_errors(d)
        ax.plot(np.full(len(e), i) + np.linspace(-0.15, 0.15, len(e)), e, "o", ms=4, color=COLORS["main"])
        if paper and d in paper:
            ax.fill_between([i - 0.3, i + 0.3], *paper[d], color=COLORS["region"], alpha=0.4, lw=0,
                            label="paper's range" if i == 0 else None)
    ax.axhline(0, color=COLORS["muted"], lw=0.8)
    ax.set_xticks(range(len(names)), names)
    ax.set_ylabel("steady-state error theta1 - x_f (rad)")
    ax.set_xlabel("design")
    if paper:
        ax.legend()
    ax.set_title(f"Final errors of {len(ex.runs[names[0]])} runs per design, {VT}")
    return fig


@figure_function
def plot_export(cmp, ax=None):
    """The 1 ms LP decimated to 5 ms vs the LP designed at 5 ms, on the nominal exact plant.

    Parameters
    ----------
    cmp : ExportComparison
    ax : Axes, optional

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for ver, name, c in ((cmp.decimated, "1 ms LP, every 5th sample", COLORS["second"]),
                         (cmp.direct, "LP designed at 5 ms", COLORS["main"])):
        t, x = ver.sim.dense(n=2000)
        ax.plot(t, x[0], color=c, label=f"{name}: theta1 (miss {ver.final_error[0]:+.2e} rad)")
        ax.plot(t, x[1], color=c, ls="--", lw=1.0, label=f"{name}: theta2")
        ax.axvline(ver.t_f, color=c, ls=":", lw=0.8)
    ax.axhline(cmp.decimated.target[0], color=COLORS["muted"], ls=":", lw=0.8)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("position (rad)")
    legend_outside(ax)
    ax.set_title(f"Export to the 5 ms loop on the nominal plant, {VT}")
    return fig


@figure_function
def plot_corrected_run(run, x_f, axes=None, title=""):
    """A corrected run: positions with the target, and the input (profile, then pulses).

    Parameters
    ----------
    run : CorrectedRun
    x_f : float
        Target (rad).
    axes : pair of Axes, optional
    title : str

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 5.0), ax=axes)
    axes[0].plot(run.t, run.x[0], color=COLORS["main"], label="theta1")
    axes[0].plot(run.t, run.x[1], color=COLORS["second"], lw=1.0, label="theta2")
    axes[0].axhline(x_f, color=COLORS["muted"], ls=":", lw=0.8)
    t_f = run.n_profile * (run.t[1] - run.t[0])
    for a in axes:
        a.axvline(t_f, color=COLORS["muted"], ls="--", lw=0.8)
    axes[0].set_ylabel("position (rad)")
    axes[0].legend(loc="lower right")
    T = run.t[1] - run.t[0]
    axes[1].step(T * np.arange(len(run.u)), run.u * 1e3, where="post", color=COLORS["third"])
    for tp, n, U, _ in run.pulses:
        axes[1].annotate("", (tp, U * 1e3), (tp, 0), arrowprops={"arrowstyle": "->", "color": COLORS["impulse_i"]})
    axes[1].set_ylabel("input u (mN m)")
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(title or f"Pulse correction: {len(run.pulses)} pulses, status '{run.status}', "
                      f"error {run.open_error:+.3f} -> {run.final_error:+.4f} rad, {VT}")
    return fig


@figure_function
def plot_feedback_spread(study, ax=None, band=None):
    """Open-loop vs corrected steady-state error of every run.

    Parameters
    ----------
    study : FeedbackStudy
    ax : Axes, optional
    band : float, optional
        Draw ``+-band`` (rad); default the study's band.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    eo, ec = study.open_errors, study.final_errors
    for e0, e1 in zip(eo, ec):
        ax.plot([0, 1], [e0 * 1e3, e1 * 1e3], color=COLORS["muted"], lw=0.6)
    ax.plot(np.zeros(len(eo)), eo * 1e3, "o", color=COLORS["second"], ms=4, label="open loop")
    ax.plot(np.ones(len(ec)), ec * 1e3, "o", color=COLORS["main"], ms=4, label="with pulse correction")
    b = study.feedback.band if band is None else band
    ax.axhspan(-b * 1e3, b * 1e3, color=COLORS["region"], alpha=0.4, lw=0, label=f"band +-{b * 1e3:g} mrad")
    ax.set_xticks([0, 1], ["open loop", "corrected"])
    ax.set_xlabel("run set")
    ax.set_ylabel("steady-state error theta1 - x_f (mrad)")
    legend_outside(ax)
    ax.set_title(f"Final errors of {len(eo)} runs, {VT}")
    return fig


@figure_function
def plot_seed_study(study, design, intervals=None, ax=None, highlight=0):
    """Final errors of every testbed (seed) as box plots, with one testbed's bootstrap intervals.

    Parameters
    ----------
    study : SeedStudy
        :func:`~workbook.partII.experiments.testbed_study.seed_study`.
    design : str
        Key of ``study.errors``.
    intervals : dict, optional
        ``{statistic: BootstrapInterval}`` of the testbed ``highlight``
        (:func:`~workbook.partII.experiments.testbed_study.bootstrap_statistics`);
        its median interval is drawn as a band across all seeds, its quartile
        intervals as error bars beside the testbed.
    ax : Axes, optional
    highlight : int
        Seed drawn in another colour.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    E = study.errors[design]
    pos = np.arange(len(study.seeds))
    ax.boxplot(E.T * 1e3, positions=pos, widths=0.5, whis=1.5, manage_ticks=False,
               flierprops={"marker": ".", "markersize": 3}, medianprops={"color": COLORS["second"]})
    if highlight in study.seeds:
        i = study.seeds.index(highlight)
        ax.plot(np.full(E.shape[1], i), E[i] * 1e3, "o", ms=4, color=COLORS["third"],
                label=f"seed {highlight}: its {E.shape[1]} runs")
    if intervals:
        b = intervals["median"]
        ax.axhspan(b.lo * 1e3, b.hi * 1e3, color=COLORS["region"], alpha=0.45, lw=0,
                   label=f"{b.level:.0%} bootstrap interval of seed {highlight}'s median ({b.n_boot} resamples)")
        x0 = (study.seeds.index(highlight) if highlight in study.seeds else 0) - 0.38
        for j, k in enumerate(("q25", "q75")):
            q = intervals[k]
            ax.errorbar([x0], [q.estimate * 1e3], yerr=[[(q.estimate - q.lo) * 1e3], [(q.hi - q.estimate) * 1e3]],
                        fmt="s", ms=4, lw=1.5, capsize=3, color=COLORS["second"],
                        label=f"the same for seed {highlight}'s quartiles" if j == 0 else None)
    ax.axhline(0, color=COLORS["muted"], lw=0.8)
    ax.set_xticks(pos, [f"{s}\n{k:.3f}" for s, k in zip(study.seeds, study.stiffness)])
    ax.set_xlabel("testbed (seed) / its stiffness scale 1 + e_k")
    ax.set_ylabel("steady-state error theta1 - x_f (mrad)")
    legend_outside(ax)
    ax.set_title(f"{design}: final errors of {E.shape[1]} runs on each of {len(study.seeds)} testbeds, {VT}")
    return fig


@figure_function
def plot_mip(sol, sim, analytic, ax=None):
    """The MIP's minimum-time trajectory (samples), its independent simulation and the analytic optimum.

    Parameters
    ----------
    sol : MIPSolution
    sim : ndarray, shape (2, N + 1)
        :func:`~workbook.partII.lp.mip.simulate_coulomb` of ``sol.u``.
    analytic : tuple
        :func:`~workbook.partII.lp.mip.analytic_min_time`.
    ax : pair of Axes, optional

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, sharex=True, figsize=(6.4, 5.0), ax=ax)
    t = sol.h * np.arange(sol.N + 1)
    axes[0].plot(t, sol.q, "o", ms=3, color=COLORS["main"], label="MILP samples q")
    axes[0].plot(t, sol.v, "s", ms=3, color=COLORS["second"], label="MILP samples v")
    axes[0].plot(t, sim[0], color=COLORS["main"], lw=0.8, label="event-driven simulation (at the samples)")
    axes[0].plot(t, sim[1], color=COLORS["second"], lw=0.8)
    axes[0].set_ylabel("q (m), v (m/s)")
    legend_outside(axes[0])
    axes[1].step(t, np.r_[sol.u, sol.u[-1]], where="post", color=COLORS["third"],
                 label=f"MILP input, t_f = {sol.t_f:.4f} s")
    tf, t1, ts = analytic
    axes[1].step([0, ts, tf], [-2, 2, 2], where="post", color=COLORS["muted"], ls="--",
                 label=f"analytic bang-bang, t_f* = {tf:.4f} s")
    axes[1].set_ylabel("input u (N)")
    axes[1].set_xlabel("time t (s)")
    legend_outside(axes[1])
    axes[0].set_title(f"Driessen & Sadegh example 1: MILP with N = {sol.N} steps (simulation)")
    return fig


@lru_cache(maxsize=1)
def _default_experiments():
    from ...partII import load_two_mass
    from ...partII.experiments.testbed import virtual_experiments
    from ...partII.experiments.testbed_study import paper_profiles
    p = load_two_mass()
    prof = paper_profiles(p)
    return virtual_experiments(p, {"nominal": prof["nominal"], "robust": prof["robust"]})


def _reg(key, caption, fn):
    register(key, caption + f" ({VT})")(fn)


_reg("partII_fig03", "Fig. 3 analogue: extreme and best of 25 runs, nominal LP decimated to 5 ms",
     lambda: plot_extreme_runs(_default_experiments(), "nominal", fig_no="Fig. 3 (ours):"))
_reg("partII_fig04", "Fig. 4 analogue: extreme and best of 25 runs, robust LP decimated to 5 ms",
     lambda: plot_extreme_runs(_default_experiments(), "robust", fig_no="Fig. 4 (ours):"))
_reg("partII_fig05", "Fig. 5 analogue: box plots per time step, nominal LP",
     lambda: plot_boxplots(_default_experiments(), "nominal", fig_no="Fig. 5 (ours):"))
_reg("partII_fig06", "Fig. 6 analogue: box plots per time step, robust LP",
     lambda: plot_boxplots(_default_experiments(), "robust", fig_no="Fig. 6 (ours):"))
_reg("partII_fig07_08", "Figs. 7-8 analogue: max and mean spring torque over 25 runs",
     lambda: plot_spring_torque(_default_experiments()))
