"""Figures of the Part I studies of notebook 07: FRF identification and robust baselines.

:func:`plot_frf` draws the H1 estimates of :func:`workbook.partI.frf.frf_experiment`
with their first-order fits (cf. Fig. 8); :func:`plot_pareto` the worst-case
settling time against the worst-case input of
:func:`workbook.partI.robust_study.run_study`. Both are re-exported by
:mod:`workbook.viz.figures.figs_partI_extra` (its registered ``fig_frf`` uses
:func:`plot_frf`).
"""
from __future__ import annotations

import math

import numpy as np

from ...partI import frf
from .style import COLORS, figure_function, new_figure

__all__ = ["plot_frf", "plot_pareto"]

_CYCLE = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["impulse_ii"], COLORS["muted"],
          COLORS["impulse_i"])


@figure_function
def plot_frf(experiments, dt: float, paper=(22.15, 2.077e4), axes=None):
    """Bode plot of H1 estimates with their fitted first-order models, and the coherence (cf. Fig. 8).

    Parameters
    ----------
    experiments : dict
        ``{label: (f (Hz), H, coherence, FrfFit)}``.
    dt : float
        Sample time (s) of the sampled model.
    paper : tuple of float
        The paper's ``(d, b)``, drawn in black.
    axes : sequence of three Axes, optional
        Magnitude, phase, coherence.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(3, 1, sharex=True, figsize=(7, 7), ax=axes)
    for (label, (f, H, coh, fit)), c in zip(experiments.items(), _CYCLE):
        sel = (f >= fit.band[0]) & (f <= fit.band[1])
        axes[0].loglog(f[sel], np.abs(H[sel]), ".", color=c, ms=2, alpha=0.6)
        Hm = frf.model_frf(f[sel], fit.d, fit.b, dt)
        axes[0].loglog(f[sel], np.abs(Hm), "-", color=c, lw=1,
                       label=f"{label}: d = {fit.d:.4g} 1/s, b = {fit.b:.4g}")
        axes[1].semilogx(f[sel], np.degrees(np.angle(H[sel])), ".", color=c, ms=2, alpha=0.6)
        axes[1].semilogx(f[sel], np.degrees(np.angle(Hm)), "-", color=c, lw=1)
        axes[2].semilogx(f[sel], coh[sel], "-", color=c, lw=1)
    fl = np.geomspace(0.01, 50, 200)
    axes[0].loglog(fl, np.abs(frf.model_frf(fl, *paper)), "k--", lw=0.8,
                   label=f"paper: {paper[1]:.4g} / (s + {paper[0]:g})")
    axes[1].semilogx(fl, np.degrees(np.angle(frf.model_frf(fl, *paper))), "k--", lw=0.8)
    axes[0].set_ylabel("|v / u| ((mm/s) / (N m))")
    axes[1].set_ylabel("phase (deg)")
    axes[2].set_ylabel("coherence (-)")
    axes[2].set_xlabel("frequency (Hz)")
    axes[0].set_title("virtual axis (simulated, cf. Fig. 8): H1 estimate (dots), fit (lines)")
    axes[0].legend(fontsize=6)
    return fig


@figure_function
def plot_pareto(studies, titles=None, axes=None):
    """Worst-case settling time against worst-case ``int |u| dt``: every tuned set and the impulse laws.

    Parameters
    ----------
    studies : StudyResult or sequence of StudyResult
        From :func:`workbook.partI.robust_study.run_study`; one panel each.
    titles : sequence of str, optional
        Panel titles (default: the set-up names).
    axes : sequence of Axes, optional
        Axes to draw into, one per study.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    studies = [studies] if hasattr(studies, "tuned") else list(studies)
    if axes is None:
        fig, axes = new_figure(1, len(studies), figsize=(5.5 * len(studies), 4), squeeze=False)
        axes = axes[0]
    else:
        fig = axes[0].figure
    for k, (study, ax) in enumerate(zip(studies, axes)):
        for (name, tr), c in zip(study.tuned.items(), _CYCLE):
            pts = np.array([(row[2], row[1]) for row in tr.table if math.isfinite(row[1])])
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1] * 1e3, "o", color=c, ms=4, label=f"{name} (grid, tuning plants)")
        for row, m in zip(study.rows[:len(study.setup.impulse)], ("*", "P")):
            if math.isfinite(row["settling time (s)"]):
                ax.plot(row["int |u| dt"], row["settling time (s)"] * 1e3, m, color="k", ms=10,
                        label=f"{row['controller']} (all plants)")
        ax.axvline(study.norm_budget, color=COLORS["muted"], ls=":", lw=0.8, label="norm budget")
        ax.set_xscale("log")
        ax.set_yscale("log")
        u = study.setup.units
        ax.set_xlabel(f"worst-case ∫|u| dt ({u['input']} s)")
        ax.set_ylabel("worst-case settling time (ms)")
        ax.set_title(titles[k] if titles else study.setup.name)
        ax.legend(fontsize=6)
    return fig
