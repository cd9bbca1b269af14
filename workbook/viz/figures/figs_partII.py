"""Figures of Part II (Kased & Singh): stick-slip, the LP's bounds and search, profiles (Fig. 2), verification, robustness.

Plotting functions take result objects of :mod:`workbook.partII` and an
optional ``ax`` (``axes`` for several panels); they return the Figure. All
simulations here are of the virtual two-mass model (no hardware): the
captions say so.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .registry import register
from .style import COLORS, figure_function, legend_outside, new_figure

__all__ = ["plot_friction_law", "plot_stickslip", "plot_profile", "plot_profiles", "plot_verification",
           "plot_stiffness_models", "plot_pwc", "plot_coast_floor", "plot_miss_vs_tf", "plot_table_I_sweep",
           "fig02a", "fig02b"]


@figure_function
def plot_friction_law(law, ax=None):
    """Friction torque of eq. (2) against velocity (slipping) and net torque (stuck).

    Parameters
    ----------
    law : FrictionLaw
        ``fc`` and ``fs`` (N m); drawn in mN m over ``omega1`` in [-1, 1] rad/s.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    v = np.linspace(-1, 1, 401)
    ax.plot(v[v < 0], law.torque(v[v < 0], 0.0) * 1e3, color=COLORS["main"], label="slipping: fc sign(w1)")
    ax.plot(v[v > 0], law.torque(v[v > 0], 0.0) * 1e3, color=COLORS["main"])
    ax.plot([0, 0], [-law.fs * 1e3, law.fs * 1e3], color=COLORS["second"], lw=3, label="stuck: f = u_sum, |u_sum| <= fs")
    ax.set_xlabel("velocity of mass 1 omega1 (rad/s)")
    ax.set_ylabel("friction torque f (mN m)")
    legend_outside(ax)
    ax.set_title("Static + Coulomb friction, eq. (2)")
    return fig


def _shade_stuck(ax, sim, t_max=None):
    for a, b in sim.stuck_intervals():
        if t_max is None or a < t_max:
            ax.axvspan(a, b if t_max is None else min(b, t_max), color=COLORS["region"], alpha=0.4, lw=0)


@figure_function
def plot_stickslip(sim, axes=None, title="Exact stick-slip simulation (virtual two-mass model)"):
    """Positions, velocity of mass 1 and input of an exact simulation; stuck intervals shaded.

    Parameters
    ----------
    sim : StickSlipResult
        A :func:`~workbook.partII.simulate_stickslip` result (3000 dense
        points; the input in mN m).
    axes : sequence of three matplotlib.axes.Axes, optional
        Position, velocity and input axes (default: a new figure, shared time axis).
    title : str
        Title of the first axes (``"; shaded: mass 1 stuck"`` is appended).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
        The figure of ``axes[0]``.
    """
    fig, axes = new_figure(3, 1, ax=axes, sharex=True, figsize=(6.4, 6.0))
    t, x = sim.dense(n=3000)
    axes[0].plot(t, x[0], color=COLORS["main"], label="theta1")
    axes[0].plot(t, x[1], color=COLORS["second"], label="theta2")
    axes[0].set_ylabel("position (rad)")
    axes[0].legend()
    axes[1].plot(t, x[2], color=COLORS["main"])
    axes[1].set_ylabel("omega1 (rad/s)")
    axes[2].step(sim.seg_t0, sim.seg_u * 1e3, where="post", color=COLORS["third"])
    axes[2].set_ylabel("u (mN m)")
    axes[2].set_xlabel("time t (s)")
    for a in axes:
        _shade_stuck(a, sim)
    axes[0].set_title(title + "; shaded: mass 1 stuck")
    return fig


@figure_function
def plot_profile(res, ax=None, label=None, color=None, title=None):
    """An LP input profile (a :class:`~workbook.partII.MinTimeResult` or ``(t, u)``) with Umax and fc.

    Parameters
    ----------
    res : MinTimeResult or tuple of array_like
        Anything with ``t`` (s) and ``u`` (N m), or ``(t, u)``; samples held
        ``t[1] - t[0]``, drawn in mN m. ``Umax`` and ``fc`` are drawn when it
        has ``params``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    label : str, optional
        Legend label of the profile.
    color : str, optional
        Line colour (default ``COLORS["main"]``).
    title : str, optional
        Axes title.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    t, u = (res.t, res.u) if hasattr(res, "u") else res
    T = t[1] - t[0]
    ax.step(np.r_[t, t[-1] + T], np.r_[u, u[-1]] * 1e3, where="post", color=color or COLORS["main"], label=label)
    if hasattr(res, "params"):
        p = res.params
        ax.axhline(p.Umax * 1e3, color=COLORS["muted"], ls="--", lw=0.8, label="Umax")
        ax.axhline(p.fc * 1e3, color=COLORS["muted"], ls=":", lw=0.8, label="fc")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("input torque u (mN m)")
    if title:
        ax.set_title(title)
    legend_outside(ax)
    return fig


@figure_function
def plot_profiles(results, ax=None):
    """Several profiles (e.g. shrinking t_f), stacked with an offset of 5 mN m each.

    Parameters
    ----------
    results : sequence of MinTimeResult
        Anything with ``t`` (s), ``u`` (N m), ``N`` and ``T`` (s).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new, taller figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax, figsize=(6.4, 5.0))
    colors = [COLORS["main"], COLORS["second"], COLORS["third"], COLORS["muted"], COLORS["impulse_ii"]]
    for i, r in enumerate(results):
        off = 5.0 * i
        ax.step(r.t, r.u * 1e3 + off, where="post", color=colors[i % len(colors)],
                label=f"t_f = {r.N * r.T:.3f} s")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("u (mN m), offset 5 per profile")
    ax.set_title("LP profiles as t_f shrinks: pulses emerge")
    ax.legend()
    return fig


@figure_function
def plot_verification(ver, axes=None, title="LP profile on the exact stick-slip simulation (virtual model)"):
    """A :class:`~workbook.partII.Verification`: positions vs target, omega1, stuck intervals, t_f marked.

    Parameters
    ----------
    ver : Verification
        Its ``sim`` (drawn by :func:`plot_stickslip`), ``t_f`` (s, dashed
        line) and ``target`` (rad, dotted line on the positions).
    axes : sequence of three matplotlib.axes.Axes, optional
        As in :func:`plot_stickslip`.
    title : str
        Title of the first axes.

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig = plot_stickslip(ver.sim, axes=axes, title=title)
    panels = fig.axes if axes is None else list(axes)
    for a in panels:
        a.axvline(ver.t_f, color=COLORS["muted"], ls="--", lw=0.8)
    panels[0].axhline(ver.target[0], color=COLORS["muted"], ls=":", lw=0.8)
    return fig


_MODELS = {"exact": ("exact stick-slip plant", "o-"), "slip+": ("linear slip+ model", "--")}


@figure_function
def plot_stiffness_models(sweeps, floor: float = 1e-9, ax=None):
    """Residual vibration vs stiffness error on a log scale: each profile on each model (notebook 11).

    One colour per profile; the exact stick-slip plant as dots and lines,
    the linear slip+ model dashed.

    Parameters
    ----------
    sweeps : dict or sequence of StiffnessSweep
        :func:`~workbook.partII.stiffness_sweep` results of the same
        profiles, one per ``model`` (``"exact"``, ``"slip+"``; a dict's keys
        are not used).
    floor : float
        Smallest residual drawn (rad), > 0: a residual of zero (the robust
        profile at ``e = 0`` in the linear model) is drawn at ``floor``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax, figsize=(7, 4))
    sweeps = list(sweeps.values()) if isinstance(sweeps, dict) else list(sweeps)
    colors = [COLORS["main"], COLORS["second"], COLORS["third"]]
    for i, name in enumerate(sweeps[0].residual):
        for sw in sweeps:
            label, fmt = _MODELS[sw.model]
            ax.semilogy(sw.rel_errors * 100, np.maximum(sw.residual[name], floor), fmt, color=colors[i % 3],
                        label=f"{name}, {label}")
    ax.set_xlabel("stiffness error e = (k_true - k) / k (%)")
    ax.set_ylabel("residual vibration at t_f (rad)")
    ax.set_title("Residual vibration vs stiffness error (virtual model)")
    legend_outside(ax)
    return fig


@figure_function
def plot_pwc(J, fc, Umax, T, displacements=None, ax=None):
    """Rigid body under Coulomb friction: PWC pulse width and PAPWC width/amplitude vs displacement.

    The PAPWC amplitude is drawn on a twin y-axis; one legend, right of both.

    Parameters
    ----------
    J : float
        Inertia (kg m^2), > 0.
    fc : float
        Coulomb friction (N m), > 0.
    Umax : float
        Largest pulse torque (N m), > ``fc``.
    T : float
        Sampling time of PAPWC (s), > 0.
    displacements : array_like, optional
        Displacements (rad); default 200 values in ``[0.001, 1]``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partII import papwc_pulse, pwc_pulse_width
    d = np.linspace(1e-3, 1.0, 200) if displacements is None else np.asarray(displacements)
    fig, ax = new_figure(ax=ax)
    w = [pwc_pulse_width(di, Umax, J, fc) * 1e3 for di in d]
    pw = [papwc_pulse(di, Umax, J, fc, T) for di in d]
    ax.plot(d, w, color=COLORS["main"], label="PWC width at Umax (ms)")
    ax.step(d, [p[0] * 1e3 for p in pw], where="post", color=COLORS["second"], label=f"PAPWC width (ms), T = {T * 1e3:g} ms")
    ax.set_xlabel("displacement (rad)")
    ax.set_ylabel("pulse width (ms)")
    ax2 = ax.twinx()
    ax2.plot(d, [p[1] * 1e3 for p in pw], color=COLORS["third"], lw=0.8, label="PAPWC amplitude (mN m)")
    ax2.set_ylabel("PAPWC amplitude (mN m)")
    handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax2.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.18, 1.0), borderaxespad=0.0)
    ax.set_title("Rigid body with Coulomb friction: pulse width / amplitude")
    return fig


@figure_function
def plot_coast_floor(J, fc, x_f, Umax, torques=None, ax=None):
    """The rigid-body bound (R1) of the LP's model against the torque bound, with its coast floor (notebook 09).

    As the torque bound grows, (R1) falls towards ``sqrt(2 x_f J / fc)``, the
    time to coast to rest on friction alone: no torque bound beats it.

    Parameters
    ----------
    J : float
        Inertia of the rigid body (kg m^2), > 0 (``J1 + J2``).
    fc : float
        Coulomb friction (N m), > 0.
    x_f : float
        Displacement of the manoeuvre (rad), > 0.
    Umax : float
        The parameter set's torque bound (N m), marked by a dotted line.
    torques : array_like, optional
        Torque bounds (N m), each > ``fc``; default 60 values from ``1.05 fc``
        to ``50 Umax``, log-spaced.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    from ...partII import rigid_body_min_time
    U = np.geomspace(1.05 * fc, 50 * Umax, 60) if torques is None else np.asarray(torques, dtype=float)
    fig, ax = new_figure(ax=ax)
    ax.semilogx(U * 1e3, [rigid_body_min_time(J, u, fc, x_f).t_min for u in U], color=COLORS["main"],
                label="rigid-body bound (R1)")
    ax.axhline(np.sqrt(2 * x_f * J / fc), color=COLORS["muted"], ls="--", label="coast floor sqrt(2 x_f J / fc)")
    ax.axvline(Umax * 1e3, color=COLORS["muted"], ls=":", lw=0.8, label="Umax of Table I (our reading)")
    ax.set_xlabel("torque bound Umax (mN m)")
    ax.set_ylabel("minimum time t_min (s)")
    ax.set_title(f"Rigid-body bound of the LP model, x_f = {x_f:g} rad (virtual model)")
    ax.legend()
    return fig


@figure_function
def plot_miss_vs_tf(lps, t_min=None, floor: float = 1e-12, ax=None):
    """The minimal final-state miss of the LP against the final time, on a log scale (notebook 10).

    Parameters
    ----------
    lps : sequence of LPResult or LPRecord
        Solved LPs: anything with ``miss`` (scaled, dimensionless) and
        ``t_f`` (s), or ``N`` and ``T`` (s).
    t_min : float, optional
        The minimum time (s), drawn as a dashed line.
    floor : float
        Smallest miss drawn, > 0: a feasible LP (miss 0) is drawn at ``floor``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    t_f = [r.t_f if hasattr(r, "t_f") else r.N * r.T for r in lps]
    fig, ax = new_figure(ax=ax)
    ax.semilogy(t_f, np.maximum([r.miss for r in lps], floor), "o-", color=COLORS["main"], label="LP miss m*")
    if t_min is not None:
        ax.axvline(t_min, color=COLORS["muted"], ls="--", label=f"t_min = {t_min:.3f} s")
    ax.set_xlabel("final time t_f = N T (s)")
    ax.set_ylabel("minimal final-state miss m* (scaled, -)")
    ax.set_title(f"Final-state miss of the LP against t_f (virtual model; {floor:g} = feasible)")
    ax.legend()
    return fig


@register("partII_fig02a", "LP non-robust minimum-time profile, T = 1 ms (our Table I reading; virtual model)")
@figure_function
def fig02a(res=None, ax=None):
    """Fig. 2(a): the nominal minimum-time profile (computed with the defaults if not given).

    Parameters
    ----------
    res : MinTimeResult, optional
        Default: :func:`~workbook.partII.min_time` with the shipped
        parameters and ``FAST_SOLVERS``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    res = _default_min_time("nominal") if res is None else res
    return plot_profile(res, ax=ax, title=f"Fig. 2(a): non-robust LP, t_f = {res.t_min:.3f} s")


@register("partII_fig02b", "LP robust (k-sensitivity) minimum-time profile, T = 1 ms (our Table I reading; virtual model)")
@figure_function
def fig02b(res=None, ax=None):
    """Fig. 2(b): the robust minimum-time profile (computed with the defaults if not given).

    Parameters
    ----------
    res : MinTimeResult, optional
        Default: :func:`~workbook.partII.min_time` with ``design="robust"``,
        the shipped parameters and ``FAST_SOLVERS``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    res = _default_min_time("robust") if res is None else res
    return plot_profile(res, ax=ax, title=f"Fig. 2(b): robust LP, t_f = {res.t_min:.3f} s")


def plot_table_I_sweep(rows, paper: float = 0.572, ax=None):
    """Rigid-body bound and LP minimum time for each reading of the unlabelled Table I.

    Parameters
    ----------
    rows : sequence of TableSweepRow
        :func:`~workbook.partII.table_I_sweep` rows (``label``,
        ``rigid_bound`` and ``t_min`` in s; ``t_min`` may be ``None``).
    paper : float
        The paper's minimum time (s), drawn as a dashed line.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).

    Returns
    -------
    FigurePlot
        The figure, the axes drawn into and the artists added (:class:`~workbook.viz.figures.style.FigurePlot`).
    """
    fig, ax = new_figure(ax=ax)
    y = np.arange(len(rows))
    ax.barh(y + 0.2, [r.rigid_bound for r in rows], height=0.4, color=COLORS["region"],
            label="rigid-body lower bound")
    ax.barh(y - 0.2, [np.nan if r.t_min is None else r.t_min for r in rows], height=0.4,
            color=COLORS["main"], label="LP minimum time (virtual model)")
    ax.axvline(paper, color=COLORS["second"], ls="--", label=f"paper: {paper:g} s")
    ax.set_yticks(y, [r.label for r in rows])
    ax.invert_yaxis()
    ax.set_xlabel("minimum maneuver time t_f (s)")
    ax.set_title("Readings of Table I: no reading reaches the paper's time")
    legend_outside(ax)
    return fig


@lru_cache(maxsize=2)
def _default_min_time(design: str):
    from ...partII import FAST_SOLVERS, load_two_mass, min_time
    return min_time(load_two_mass(), design=design, solvers=FAST_SOLVERS)


def _default_stickslip():
    from ...partII import load_two_mass, simulate_stickslip
    p = load_two_mass()
    u = np.r_[np.full(60, p.Umax), np.zeros(200), np.full(30, 2e-3), np.zeros(300)]
    return plot_stickslip(simulate_stickslip(p.plant(), u, 1e-3, t_final=1.0))


def _default_verification(decimation: int):
    from ...partII import decimate, load_two_mass, verify_profile
    res = _default_min_time("nominal")
    ver = verify_profile(load_two_mass(), decimate(res.u, decimation), decimation * res.T, t_after=1.0)
    return plot_verification(ver, title=f"{decimation} ms export on the exact simulation (virtual model)"
                             if decimation > 1 else "LP profile on the exact stick-slip simulation (virtual model)")


def _default_stiffness_sweep():
    from ...partII import load_two_mass, stiffness_sweep
    u = {d: _default_min_time(d).u for d in ("nominal", "robust")}
    e = np.unique(np.r_[np.linspace(-0.3, 0.3, 13), [-0.01, -0.003, -0.001, 0.001, 0.003, 0.01]])
    return plot_stiffness_models({m: stiffness_sweep(load_two_mass(), u, 1e-3, e, model=m) for m in ("exact", "slip+")})


def _default_pwc():
    from ...partII import load_two_mass
    p = load_two_mass()
    return plot_pwc(p.J1 + p.J2, p.fc, p.Umax, 5e-3)


def _default_coast_floor():
    from ...partII import load_two_mass
    p = load_two_mass().replace(x_f=0.05, T=0.005)      # notebook 09's small manoeuvre
    return plot_coast_floor(p.J1 + p.J2, p.fc, p.x_f, p.Umax)


def _default_miss_vs_tf():
    from ...partII import FAST_SOLVERS, load_two_mass, solve_profile
    res = _default_min_time("nominal")
    return plot_miss_vs_tf([solve_profile(load_two_mass(), int(n), solvers=FAST_SOLVERS)
                            for n in np.arange(res.N - 40, res.N + 3, 6)], t_min=res.t_min)


def _default_table_sweep():
    from ...partII import load_two_mass, table_I_sweep
    return plot_table_I_sweep(table_I_sweep(load_two_mass()))


def _default_friction_law():
    from ...partII import load_two_mass
    return plot_friction_law(load_two_mass().plant().friction)


_VM = "virtual two-mass model, no hardware"
for _key, _caption, _fn in (
        ("partII_friction_law", "Eq. (2): static + Coulomb friction law (our Table I reading)", _default_friction_law),
        ("partII_stickslip", f"Exact event-driven stick-slip simulation, stuck intervals shaded ({_VM})",
         _default_stickslip),
        ("partII_pwc", "Our addition: PWC and PAPWC pulse width/amplitude vs displacement (rigid body)",
         _default_pwc),
        ("partII_coast_floor", "Our addition: rigid-body bound (R1) against the torque bound Umax, with the coast "
         "floor sqrt(2 x_f J / fc) (x_f = 0.05 rad)", _default_coast_floor),
        ("partII_miss_vs_tf", f"Our addition: minimal final-state miss of the LP against t_f near the minimum time ({_VM})",
         _default_miss_vs_tf),
        ("partII_verification", f"Nominal LP profile verified on the exact stick-slip plant ({_VM})",
         lambda: _default_verification(1)),
        ("partII_verification_5ms", f"The 1 ms LP profile exported at 5 ms, on the exact plant ({_VM})",
         lambda: _default_verification(5)),
        ("partII_stiffness_sweep", "Residual vibration vs stiffness error, nominal and robust LP, "
         f"exact plant and linear model ({_VM})",
         _default_stiffness_sweep),
        ("partII_tableI_sweep", "Our addition: minimum time per reading of Table I vs the paper's 0.572 s",
         _default_table_sweep)):
    register(_key, _caption)(_fn)
