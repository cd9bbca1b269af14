"""Figures of a bench run (notebook 17): measured positions and output against a simulation, and timing.

The plotting functions take a :class:`workbook.lab.runner.LabRun` (from any
device, virtual or real) and return a :class:`~workbook.viz.figures.style.FigurePlot`.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["plot_lab_run", "plot_lab_timing"]


@figure_function
def plot_lab_run(run, reference=None, axes=None, title: str = ""):
    """Measured positions, output and (with a simulation) the measured minus the simulated positions.

    Parameters
    ----------
    run : LabRun
        The bench's record.
    reference : (t, y, u), optional
        Times (s, those of the run's samples), positions (``n_channels x len(t)``, the run's
        units) and outputs (N m) of a simulation to compare with; adds a panel of the
        difference in encoder counts (of the first channel's resolution).
    axes : sequence of Axes, optional
        Two (three with ``reference``).
    title : str
        Figure title (default: the device and why the run ended).

    Returns
    -------
    FigurePlot
    """
    n_ax = 2 if reference is None else 3
    fig, axes = new_figure(n_ax, 1, sharex=True, figsize=(6.4, 2.3 * n_ax + 0.4), ax=axes)
    colors = (COLORS["main"], COLORS["second"], COLORS["third"])
    for i, name in enumerate(run.channels):
        axes[0].plot(run.t, run.y[i], color=colors[i % 3], lw=1.3, label=f"{name} measured")
    axes[0].set_ylabel(f"position ({run.units[0]})")
    axes[1].step(run.t, run.u, where="post", color=COLORS["main"], lw=1.1, label="output written")
    axes[1].set_ylabel("u (N m)")
    if reference is not None:
        t_ref, y_ref, u_ref = reference
        m = min(len(t_ref), run.n)
        q = run.resolution[0]
        for i, name in enumerate(run.channels):
            axes[2].plot(run.t[:m], (run.y[i, :m] - np.asarray(y_ref)[i, :m]) / q, color=colors[i % 3], lw=1.1,
                         label=f"{name}: measured - simulated")
        axes[2].axhline(0.0, color=COLORS["muted"], lw=0.8)
        axes[2].set_ylabel("diff. (counts)")
        axes[1].step(t_ref[:len(u_ref)], u_ref, where="post", color=COLORS["second"], lw=1.0, ls="--",
                     label="simulation's input")
        legend_outside(axes[2])
    axes[-1].set_xlabel("device time t (s)")
    legend_outside(axes[0])
    legend_outside(axes[1])
    axes[0].set_title(title or f"{run.device}: {run.n} samples at {run.dt * 1e3:g} ms, stopped by {run.stop_reason}")
    return fig


@figure_function
def plot_lab_timing(run, ax=None):
    """Histogram of the intervals between samples as the host received them (microseconds).

    Parameters
    ----------
    run : LabRun
    ax : Axes, optional

    Returns
    -------
    FigurePlot
    """
    fig, ax = new_figure(figsize=(6.4, 3.2), ax=ax)
    per = np.diff(run.t_read) * 1e6
    ax.hist(per, bins=60, color=COLORS["main"], alpha=0.85)
    ax.axvline(run.dt * 1e6, color=COLORS["second"], ls="--", lw=1.2, label=f"dt = {run.dt * 1e6:.0f} us")
    ax.set_yscale("log")
    ax.set_xlabel("interval between samples at the host (us)")
    ax.set_ylabel("samples")
    st = run.timing()
    ax.set_title(f"{run.device}: std {st.period_std * 1e6:.0f} us, worst {st.period_jitter * 1e6:.0f} us off, "
                 f"{st.overruns} overruns")
    legend_outside(ax)
    return fig


@lru_cache(maxsize=1)
def _virtual_lp_run():
    from ...lab import ProfilePlayback, run, two_mass_bench
    from ...partII import load_two_mass, min_time, simulate_stickslip
    p = load_two_mass()
    r = min_time(p, T=0.005)
    lab = run(two_mass_bench(p), ProfilePlayback(r.u, r.T, tail=0.3), r.T, 2.0)
    sim = simulate_stickslip(p.plant(), np.r_[r.u, np.zeros(lab.n - len(r.u))], r.T)
    ts = r.T * np.arange(lab.n)
    return lab, (ts, sim.evaluate(ts)[:2], np.r_[r.u, np.zeros(lab.n - len(r.u))])


@register("lab_lp_playback", "Our addition: the 5 ms LP profile played through the loop runner, against the exact "
          "simulation of the same profile (virtual two-mass bench, no hardware)")
def fig_lab_lp_playback():
    """The registered figure: the LP playback on the virtual two-mass bench."""
    lab, ref = _virtual_lp_run()
    return plot_lab_run(lab, reference=ref, title="LP profile (5 ms) on the virtual two-mass bench").figure
