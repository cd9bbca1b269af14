"""Figures of the Part I studies (notebooks 06 and 07): pulses, orbit ratio, sampling, detector, noise, FRF, Pareto.

Plotting functions (``plot_*``) take the rows or results that the study
functions of :mod:`workbook.partI` return (so a notebook computes once,
asserts, and draws) and an optional ``ax`` (``axes`` for several panels);
they return a :class:`~workbook.viz.figures.style.FigurePlot`. The registered
``fig_*`` functions build their data with the defaults of the
``partI_studies`` parameter set (:func:`~workbook.partI.study_settings.load_study_settings`).
:func:`plot_frf` draws the H1 estimates of :func:`workbook.partI.frf.frf_experiment`
with their first-order fits (cf. Fig. 8, registered as :func:`fig_frf`);
:func:`plot_pareto` the worst-case settling time against the worst-case
input of :func:`workbook.partI.baseline_study.run_study`.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from ...partI import LinearAxis, detection, frf, load_linear_axis, load_study_settings, numerical_example, sampling
from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["plot_pulse_study", "plot_orbit_ratio", "plot_sampling_sweep", "plot_detector_rates",
           "plot_noise_sweep", "plot_frf", "plot_pareto", "fig_pulses", "fig_sampling", "fig_detector",
           "fig_frf"]

_CYCLE = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["impulse_ii"], COLORS["muted"],
          COLORS["impulse_i"])


def _by(rows, key):
    out = {}
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out


@figure_function
def plot_pulse_study(rows, alpha: float, axes=None):
    """Velocity ratio across a pulse and position advance against the pulse width (simulation vs closed forms).

    Parameters
    ----------
    rows : list of dict
        :func:`workbook.partI.sampling.pulse_width_table` rows.
    alpha : float
        Weight factor of control (i) used for the rows (-).
    axes : sequence of two Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, figsize=(6.4, 6.8), sharex=True, ax=axes, layout="constrained")
    keys = []                               # one legend: the colour names D, the style names the curve
    for (D, rs), c in zip(_by(rows, "D").items(), _CYCLE):
        w = np.array([r["width (s)"] for r in rs]) * 1e3
        err = lambda k: np.array([r[k] for r in rs]) - (1 - 2 * alpha)  # noqa: E731
        keys.append(axes[0].plot(w, err("ratio exact"), "-", color=c, label=f"D = {D:g} 1/s")[0])
        axes[0].plot(w, err("ratio first"), "--", color=c)
        axes[0].plot(w, err("ratio sim"), "o", color=c, ms=4)
        axes[0].plot(w, err("orbit sim"), "s", color=c, ms=5, mfc="none")
        adv = lambda k: np.array([r[k] for r in rs]) * 1e3  # noqa: E731
        axes[1].plot(w, adv("advance exact (m)"), "-", color=c)
        axes[1].plot(w, adv("advance first (m)"), "--", color=c)
        axes[1].plot(w, adv("advance sim (m)"), "o", color=c, ms=4)
    ink = "k"
    keys += [Line2D([], [], color=ink, ls="-", label="exact"),
             Line2D([], [], color=ink, ls="--", label="first order:\n−(1 − α) D w, v₀ w (1 − α)"),
             Line2D([], [], color=ink, ls="none", marker="o", ms=4, label="simulated"),
             Line2D([], [], color=ink, ls="none", marker="s", ms=5, mfc="none", label="simulated,\norbit v + D x")]
    axes[0].set_xscale("log")
    axes[0].set_ylabel("ratio − (1 − 2α)\n(-)")
    axes[0].set_title(f"velocity ratio across the pulse, α = {alpha:g}")
    legend_outside(axes[0], handles=keys)
    axes[1].set_xscale("log")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("pulse width w (ms)")
    axes[1].set_ylabel("advance during\nthe pulse (mm)")
    axes[1].set_title("position advance during the pulse")
    return fig


@figure_function
def plot_orbit_ratio(rows, alpha: float, ax=None):
    """Jump ratio on the free-motion lines against the sampling rate.

    Parameters
    ----------
    rows : list of dict
        :func:`workbook.partI.sampling.orbit_ratio_table` rows.
    alpha : float
        Weight factor of control (i) (-).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for (D, rs), c in zip(_by(rows, "D").items(), _CYCLE):
        f = np.array([r["rate (Hz)"] for r in rs])
        order = np.argsort(f, kind="stable")
        ax.plot(f[order], np.array([r["orbit mean"] for r in rs])[order], "-", color=c,
                label=f"D = {D:g} 1/s: mean over the delay")
        ax.plot(f, [r["orbit sim"] for r in rs], "o", color=c, ms=3, label="simulated (delays 0.1, 0.5, 0.9 dt)")
        ax.plot(f, [r["orbit exact"] for r in rs], "x", color="k", ms=4)
    ax.axhline(1 - 2 * alpha, color=COLORS["muted"], lw=0.8, label="ideal 1 − 2α (eq. (12))")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("sampling rate (Hz)")
    ax.set_ylabel("next / previous crossing velocity (-)")
    ax.set_title(f"jump ratio of sampled control (i), α = {alpha:g}: 1 − 2α e^(−D δ)")
    legend_outside(ax)
    return fig


@figure_function
def plot_sampling_sweep(rows, axes=None):
    """Impulse count and settling time against the sampling rate, with the predictions.

    Parameters
    ----------
    rows : list of dict
        :func:`workbook.partI.sampling.sampling_sweep` rows.
    axes : sequence of two Axes, optional
        Axes to draw into.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(2, 1, figsize=(6.4, 6.8), sharex=True, ax=axes)
    for (a, rs), c in zip(_by(rows, "alpha").items(), _CYCLE):
        f = [r["rate (Hz)"] for r in rs]
        axes[0].plot(f, [r["control (i)"] for r in rs], "o-", color=c, label=f"α = {a:g}: control (i), simulated")
        axes[0].plot(f, [r["predicted (i)"] for r in rs], "x--", color=c, label="predicted (chain of crossings)")
        axes[0].plot(f, [r["impulses"] for r in rs], "s:", color=c, ms=3, label="all impulses")
        axes[1].plot(f, [r["settling time (s)"] * 1e3 for r in rs], "o-", color=c, label=f"α = {a:g}: simulated")
        axes[1].plot(f, [r["predicted settling (s)"] * 1e3 for r in rs], "x--", color=c,
                     label="free motion enters the band")
    for ax in axes:
        ax.set_xscale("log")
        legend_outside(ax)
    axes[1].set_xlabel("sampling rate (Hz)")
    axes[0].set_ylabel("number of\nimpulses (-)")
    axes[1].set_ylabel("settling time\ninto ±3 mm (ms)")
    axes[0].set_title("impulses of the sampled law (numerical example)")
    axes[1].set_title("settling time")
    return fig


@figure_function
def plot_detector_rates(curves, sims, dt: float, ax=None):
    """False crossing detections per second of a mass at rest against the position noise.

    Parameters
    ----------
    curves : dict
        ``{remedy: (sigmas (m), predicted per-sample rates)}`` (lines).
    sims : dict
        ``{remedy: (sigmas (m), simulated per-sample rates)}`` (markers).
    dt : float
        Sample time (s).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    for (name, (s, r)), c in zip(curves.items(), _CYCLE):
        ax.plot(np.asarray(s) * 1e6, np.asarray(r) / dt, "-", color=c, label=f"{name}: exact")
        if name in sims:
            s2, r2 = sims[name]
            ax.plot(np.asarray(s2) * 1e6, np.maximum(np.asarray(r2) / dt, 1e-3), "o", color=c, ms=4)
    ax.axhline(1.0, color=COLORS["muted"], lw=0.8, ls=":", label="1 per second")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-2, 1.0 / dt)
    ax.set_xlabel("position noise σx (µm)")
    ax.set_ylabel("false control-(i) detections (1/s)")
    ax.set_title("mass at rest, independent sensor noise:\nexact rate (lines), seeded runs (dots)")
    legend_outside(ax)
    return fig


@figure_function
def plot_noise_sweep(rows, axes=None):
    """Closed-loop impulses and false triggers against the position noise, one line per remedy.

    Parameters
    ----------
    rows : list of dict
        :func:`workbook.partI.noise.noise_sweep` rows.
    axes : sequence of two Axes, optional
        Axes to draw into.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, axes = new_figure(1, 2, figsize=(10, 4), ax=axes)
    for (name, rs), c in zip(_by(rows, "remedy").items(), _CYCLE):
        s = np.array([r["sigma_x (m)"] for r in rs])
        s = np.where(s > 0, s, 1e-9)
        axes[0].plot(s * 1e6, [max(r["impulses"], 0.5) for r in rs], "o-", color=c, label=name)
        axes[1].plot(s * 1e6, [max(r["false (i)"] + r["false (ii)"], 0.5) for r in rs], "o-", color=c, label=name)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("position noise σx (µm; 0 drawn at 1e-3)")
        ax.legend()
    axes[0].set_ylabel("impulses in 1 s (-)")
    axes[1].set_ylabel("false impulses in 1 s (-; 0 drawn at 0.5)")
    axes[0].set_title("numerical example,\nvelocity by backward difference")
    axes[1].set_title("false crossings and stops\n(the true state did not cross or stop)")
    return fig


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
    fig, axes = new_figure(3, 1, sharex=True, figsize=(7, 7), ax=axes, height_ratios=(1.4, 1, 1))
    for (label, (f, H, coh, fit)), c in zip(experiments.items(), _CYCLE):
        sel = (f >= fit.band[0]) & (f <= fit.band[1])
        axes[0].loglog(f[sel], np.abs(H[sel]), ".", color=c, ms=2, alpha=0.6)
        Hm = frf.model_frf(f[sel], fit.d, fit.b, dt)
        axes[0].loglog(f[sel], np.abs(Hm), "-", color=c, lw=1,
                       label=f"{label}:\nd = {fit.d:.4g} 1/s, b = {fit.b:.4g}")
        axes[1].semilogx(f[sel], np.degrees(np.angle(H[sel])), ".", color=c, ms=2, alpha=0.6)
        axes[1].semilogx(f[sel], np.degrees(np.angle(Hm)), "-", color=c, lw=1)
        axes[2].semilogx(f[sel], coh[sel], "-", color=c, lw=1)
    fl = np.geomspace(0.01, 50, 200)
    axes[0].loglog(fl, np.abs(frf.model_frf(fl, *paper)), "k--", lw=0.8,
                   label=f"paper:\n{paper[1]:.4g} / (s + {paper[0]:g})")
    axes[1].semilogx(fl, np.degrees(np.angle(frf.model_frf(fl, *paper))), "k--", lw=0.8)
    axes[0].set_ylabel("|v / u|\n((mm/s) / (N m))")
    axes[1].set_ylabel("phase\n(deg)")
    axes[2].set_ylabel("coherence\n(-)")
    axes[2].set_xlabel("frequency (Hz)")
    axes[0].set_title("virtual axis (simulated, cf. Fig. 8): H1 estimate (dots), fit (lines)")
    legend_outside(axes[0])
    return fig


def _plain_log_ticks(axis):
    """Ticks of a log axis at 1, 2 and 5 of every decade, written as plain numbers (20, 50, 100, 200)."""
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    axis.set_minor_locator(LogLocator(base=10, subs=(3.0, 4.0, 6.0, 7.0, 8.0, 9.0)))
    axis.set_minor_formatter(NullFormatter())


@figure_function
def plot_pareto(studies, titles=None, axes=None):
    """Worst-case settling time against worst-case ``int |u| dt``: every tuned set and the impulse laws.

    The sets of a coarse-to-fine search (:attr:`StudyResult.refined`) are drawn as crosses.

    Parameters
    ----------
    studies : StudyResult or sequence of StudyResult
        From :func:`workbook.partI.baseline_study.run_study`; one panel each.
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
        fig, axes = new_figure(len(studies), 1, figsize=(6.4, 4 * len(studies)), squeeze=False, layout="constrained")
        axes = axes[:, 0]
    else:
        fig = axes[0].figure
    for k, (study, ax) in enumerate(zip(studies, axes)):
        for (name, tr), c in zip(study.tuned.items(), _CYCLE):
            pts = np.array([(row[2], row[1]) for row in tr.table if math.isfinite(row[1])])
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1] * 1e3, "o", color=c, ms=4, label=f"{name} (grid, tuning plants)")
            rr = getattr(study, "refined", {}).get(name)           # coarse-to-fine search of the norm-matched set
            extra = np.array([(row[2], row[1]) for row in (rr.table[len(tr.table):] if rr else [])
                              if math.isfinite(row[1])])
            if len(extra):
                ax.plot(extra[:, 0], extra[:, 1] * 1e3, "x", color=c, ms=5, label=f"{name} (refined)")
        for row, m in zip(study.rows[:len(study.setup.impulse)], ("*", "P")):
            if math.isfinite(row.metrics.settling_time_s):
                ax.plot(row.metrics.abs_integral, row.metrics.settling_time_s * 1e3, m, color="k", ms=10,
                        label=f"{row.controller} (all plants)")
        ax.axvline(study.norm_budget, color=COLORS["muted"], ls=":", lw=0.8, label="norm budget")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_log_ticks(ax.yaxis)
        u = study.setup.units
        ax.set_xlabel(f"worst-case ∫|u| dt ({u['input_integral']})")
        ax.set_ylabel("worst-case settling time (ms)")
        ax.set_title(titles[k] if titles else study.setup.name)
        legend_outside(ax)                  # the points fill every corner of a tuning grid
    return fig


# --------------------------------------------------------------------------
# Registered figures (exported by ``python -m workbook figures``)
# --------------------------------------------------------------------------

@register("partI_pulse_width", "Our study: equal-area pulses, velocity ratio and position advance vs width")
@figure_function
def fig_pulses(alpha: float = 0.6, axes=None):
    """Pulse-width study at 10 kHz with the dampings and widths of ``partI_studies``.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-).
    axes : sequence of Axes, optional
        Draw into these axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    s = load_study_settings()
    rows = sampling.pulse_width_table(alpha, s.value("pulse_dampings"), s.value("pulse_widths"), 1e-4)
    return plot_pulse_study(rows, alpha, axes=axes)


@register("partI_sampling_rate", "Our study: impulses and settling time vs sampling rate (numerical example)")
@figure_function
def fig_sampling(axes=None):
    """Sampling-rate sweep of the numerical example for both alphas of Fig. 6.

    Parameters
    ----------
    axes : sequence of Axes, optional
        Draw into these axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    return plot_sampling_sweep(sampling.sampling_sweep(load_study_settings().value("sampling_rates")), axes=axes)


@register("partI_noise_detector", "Our study: false crossing detections at rest vs sensor noise, with remedies")
@figure_function
def fig_detector(n: int = 20000, ax=None):
    """False detections at rest (exact rate and seeded runs) for no remedy and the hysteresis band.

    Parameters
    ----------
    n : int
        Samples per seeded run.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    ex = numerical_example()
    h = load_study_settings().value("remedies")["hysteresis"]
    law = ex.law(0.6, "sampled")
    sig = np.geomspace(1e-9, 1e-4, 30)
    curves, sims = {}, {}
    for name, kw in (("none", {}), (f"hysteresis {h * 1e6:g} µm", {"hysteresis": h})):
        curves[name] = (sig, [detection.predicted_detector_rate(s, math.sqrt(2) * s / ex.dt, ex.v_deadband,
                                                                ex.dt, **kw) for s in sig])
        s2 = sig[::6]
        sims[name] = (s2, [detection.detector_test(law, ex.dt, n, s, math.sqrt(2) * s / ex.dt, seed=0,
                                                   **kw)["per sample (i)"] for s in s2])
    return plot_detector_rates(curves, sims, ex.dt, ax=ax)


@register("partI_fig08_virtual", "Fig. 8 analogue: FRF of the virtual axis at three excitation levels, first-order fits")
@figure_function
def fig_frf(axes=None):
    """FRF identification of the virtual axis with the settings of ``partI_studies``.

    Parameters
    ----------
    axes : sequence of Axes, optional
        Draw into these axes (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    return plot_frf(_frf_experiments(), load_linear_axis().dt, axes=axes)


@lru_cache(maxsize=1)
def _frf_experiments():
    """The FRF experiments of :func:`fig_frf` (about 8 s; computed once per process)."""
    s, p = load_study_settings(), load_linear_axis()
    exps = {}
    for amp in s.value("frf_amplitudes"):
        plant = LinearAxis(p, p.coulomb, n_sub=int(s.value("frf_substeps")))
        e = frf.frf_experiment(plant, amp, s, p.dt)
        exps[f"{amp:g} N m"] = (e["f"], e["H"], e["coherence"], e["fit"])
    return exps
