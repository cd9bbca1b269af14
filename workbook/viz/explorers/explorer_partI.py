"""Part I explorer: sliders that re-simulate and redraw in place (ipywidgets).

:class:`PartIExplorer` (notebook 12) varies alpha, beta, the damping range,
the initial state and the dead band / stop threshold of the impulse law and
shows, together, the phase plane, the admissible alpha-beta region with the
current design marked, the time response (position, velocity with the
impulses marked) and ``|x(t)|`` on a log scale with the dead band shaded, so
that the dead band and the final accuracy are visible at any size. The
threshold and the dead band are written above their panels: every step of
every slider changes the image. The info line counts the impulses and
explains the termination reason in plain words
(:data:`workbook.partI.ideal.TERMINATIONS`).

Drawing. The figure (:func:`workbook.viz.explorers.explorer_figure.explorer_figure`,
Agg, no pyplot; its canvas keeps rasterised texts) is drawn once with the
plotting helpers of :mod:`workbook.viz.figures.figs_partI`; the design region
is the picture of ``plot_design_region`` drawn as artists whose data a damping
range changes, its legend in a corner the region never reaches. Everything that a
slider moves (trajectories, impulse markers, dead band, design marker, the
titles with values) is an *animated* artist: a slider change re-simulates,
moves those artists (``set_data``), pastes the cached background (axes,
ticks, labels) and draws only them, then encodes the PNG of an
``ipywidgets.Image`` (blitting). The background is redrawn only when the axis
limits must change (they snap to round values and stay while the data fit
and fill a third of them): only the panels concerned, inside their grid
cells. The design region is drawn over the background once per damping
range. The backgrounds of the last :attr:`PartIExplorer.BACKGROUNDS_KEPT`
limit settings, the region pixels of the last
:attr:`PartIExplorer.REGIONS_KEPT` damping ranges and the last
:attr:`PartIExplorer.RUNS_KEPT` simulations are kept, so a slider moved back
to where it was (or the exact/sampled toggle) pastes them instead of drawing
or simulating again. ``last_redraw_s`` holds the time of the last update;
``python -m workbook bench`` reports it. Displayed in a notebook,
``explorer.figure`` is a PNG image, moving artists included.

The explorers compute nothing themselves beyond what they plot: simulations
are :func:`workbook.partI.example_run` (exact hybrid or the 10 kHz sampled law).
"""
from __future__ import annotations

import collections
import math
import time

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_choice, check_finite_array, check_positive, check_range
from ...partI import beta_for_cycle_ratio, beta_interval, example_run
from ...partI.example import RUN_KINDS
from ...partI.ideal import TERMINATIONS
from ..figures.style import COLORS, STYLE
from .sliders import check_on_control, set_controls, strict_control
from .explorer_figure import explorer_figure, freeze_layout, panel_cells, redraw_cells, render_png
from .limits import nice_step, sticky_limits

__all__ = ["PartIExplorer", "termination_text"]

#: Worst-case cycle ratios drawn as grey lines in the design region (as in ``plot_design_region``).
ISO_LEVELS = (0.1, 0.25, 0.5, 0.75)
#: The fixed range of the log-scale panel (m): the dead band slider's range and the largest excursions.
LOG_RANGE = (1e-8, 1e2)


def termination_text(result, v_stop: float, x_deadband: float) -> str:
    """The termination reason of a run, explained in plain words, with the numbers behind it.

    Parameters
    ----------
    result : HybridResult or SampledResult
        A run of :func:`workbook.partI.example_run`.
    v_stop : float
        Its stop threshold (m/s).
    x_deadband : float
        Its position dead band (m).

    Returns
    -------
    str
        ``"<word>: <explanation> (<numbers>)"``, the explanation from
        :data:`workbook.partI.ideal.TERMINATIONS`.
    """
    word = result.termination
    x_end = float(result.final_state[0])
    last = result.events[-1] if result.events else None
    if word == "stalled" and last is not None:
        facts = (f"last kick at t = {last.t:.3f} s, x = {last.x:.2e} m, left |ẋ| = {abs(last.v_after):.1e} m/s "
                 f"≤ threshold {v_stop:.1e} m/s; x at the end = {x_end:.2e} m, dead band ±{x_deadband:.1e} m")
    elif word == "max_impulses" and last is not None:
        facts = f"{result.n_events} impulses, the last at t = {last.t:.3f} s"
    else:
        facts = f"x at t = {result.t_final:g} s: {x_end:.2e} m, dead band ±{x_deadband:.1e} m"
    return f"{word}: {TERMINATIONS[word]} ({facts})"


class PartIExplorer:
    """Part I explorer: impulse law under uncertain damping, with widgets.

    Parameters
    ----------
    alpha, beta : float
        Initial design (default: 0.9 and 20 1/s, the numerical example).
    D_range : (float, float)
        Initial damping range (1/s), default the example's ``[20, 35]``.
    x0 : (float, float)
        Initial state ``[x (m), v (m/s)]``, default ``[-0.3, 20]``.
    v_stop : float
        Stop threshold and velocity dead band (m/s), default 0.05.
    x_deadband : float
        Position dead band (m), default 1e-4.
    kind : {"exact", "sampled"}
        Simulation used, default exact.

    Attributes
    ----------
    widget : ipywidgets.VBox
        Display this (it is also the explorer's ``_ipython_display_``).
    figure : matplotlib.figure.Figure
        The figure behind the image. Displayed in a notebook it shows as a PNG
        image; saved (``savefig``) it includes the moving artists.
    result : HybridResult or SampledResult
        The last simulation.
    last_redraw_s : float
        Wall-clock time (s) of the last :meth:`update` (simulate + draw + PNG).
    WIDTH_PX : int
        Width (px) the image is shown at; the figure is drawn at that many
        pixels, so a text of ``s`` pt is ``s * 82 / 72`` px high as shown.
    BACKGROUNDS_KEPT : int
        How many rendered backgrounds (one per setting of the axis limits) are
        kept for reuse, oldest dropped first (each is one RGBA copy of the
        figure, about 2 MB).
    REGIONS_KEPT : int
        How many drawn design regions (one per damping range and beta axis)
        are kept, oldest dropped first (each about 0.5 MB).
    RUNS_KEPT : int
        How many simulations are kept, oldest dropped first (a sampled one
        is about 0.3 MB).
    """

    WIDTH_PX = 820
    BACKGROUNDS_KEPT = 8
    REGIONS_KEPT = 16
    RUNS_KEPT = 64

    def __init__(self, alpha: float = 0.9, beta: float = 20.0, D_range=(20.0, 35.0),
                 x0=(-0.3, 20.0), v_stop: float = 0.05, x_deadband: float = 1e-4,
                 kind: str = "exact"):
        import ipywidgets as w
        D_range = check_finite_array(D_range, "D_range", shape=(2,))
        x0 = check_finite_array(x0, "x0", shape=(2,))
        self.params = dict(alpha=check_range(alpha, "alpha", 0.5, 1.0),
                           beta=check_positive(beta, "beta"),
                           D_min=float(D_range[0]), D_max=float(D_range[1]),
                           x=float(x0[0]), v=float(x0[1]),
                           v_stop=check_positive(v_stop, "v_stop"),
                           x_deadband=check_positive(x_deadband, "x_deadband", allow_zero=True),
                           kind=kind)
        check_choice(kind, RUN_KINDS, "kind")
        if not 0 < D_range[0] <= D_range[1]:
            raise ParameterError(f"D_range must satisfy 0 < D_min <= D_max, got {tuple(D_range)}")
        lay = w.Layout(width="340px")
        st = {"description_width": "110px"}
        self.sliders = {
            "alpha": strict_control(w.FloatSlider, "alpha", value=alpha, min=0.51, max=0.99, step=0.01,
                                    description="α", continuous_update=False, layout=lay, style=st),
            "beta": strict_control(w.FloatSlider, "beta", value=beta, min=1.0, max=80.0, step=0.5,
                                   description="β (1/s)", continuous_update=False, layout=lay, style=st),
            "D": strict_control(w.FloatRangeSlider, "D", value=tuple(D_range), min=1.0, max=80.0, step=0.5,
                                description="D range (1/s)", continuous_update=False, layout=lay, style=st,
                                readout_format=".1f"),
            "x": strict_control(w.FloatSlider, "x", value=x0[0], min=-1.0, max=1.0, step=0.01,
                                description="x(0) (m)", continuous_update=False, layout=lay, style=st),
            "v": strict_control(w.FloatSlider, "v", value=x0[1], min=-30.0, max=30.0, step=0.5,
                                description="ẋ(0) (m/s)", continuous_update=False, layout=lay, style=st),
            "v_stop": strict_control(w.FloatLogSlider, "v_stop", value=v_stop, base=10, min=-4, max=0, step=0.1,
                                     description="threshold (m/s)", continuous_update=False, layout=lay, style=st,
                                     readout_format=".1e"),
            "x_deadband": strict_control(w.FloatLogSlider, "x_deadband", value=max(x_deadband, 1e-6), base=10,
                                         min=-6, max=-1, step=0.1, description="dead band (m)",
                                         continuous_update=False, layout=lay, style=st, readout_format=".1e"),
            "kind": strict_control(w.ToggleButtons, "kind", options=list(RUN_KINDS), value=kind,
                                   description="simulation", style=st),
        }
        requested = dict(alpha=alpha, beta=beta, D=tuple(D_range), x=x0[0], v=x0[1], v_stop=v_stop,
                         x_deadband=max(x_deadband, 1e-6))
        for name, value in requested.items():           # a widget clamps silently: refuse instead
            check_on_control(name, self.sliders[name], value)
        self.info = w.HTML()
        self.image = w.Image(format="png", layout=w.Layout(width=f"{self.WIDTH_PX}px"))
        for s in self.sliders.values():
            s.observe(self._on_change, names="value")
        self._runs = collections.OrderedDict()          # simulation settings -> result
        self._build_figure()
        self.widget = w.VBox([w.HBox([w.VBox(list(self.sliders.values())[:4]),
                                      w.VBox(list(self.sliders.values())[4:])]),
                              self.info, self.image])
        self.widget.add_class("workbook-explorer-partI")
        self.update()

    # -- simulation
    def _run(self):
        """The simulation for :attr:`params`, from the kept runs when these settings were run before."""
        p = self.params
        key = tuple(p[k] for k in ("alpha", "beta", "D_min", "D_max", "x", "v", "v_stop", "x_deadband", "kind"))
        r = self._runs.pop(key, None)
        if r is None:
            r = example_run(p["alpha"], p["beta"], p["D_min"], p["D_max"], (p["x"], p["v"]),
                            p["v_stop"], p["x_deadband"], p["kind"])
        self._runs[key] = r                              # the newest last
        while len(self._runs) > self.RUNS_KEPT:
            self._runs.popitem(last=False)
        return r

    # -- figure
    def _build_figure(self):
        import matplotlib
        from matplotlib.ticker import FixedLocator, FuncFormatter

        from ..figures.figs_partI import plot_phase, plot_time_response
        with matplotlib.rc_context(STYLE):
            fig = explorer_figure((self.WIDTH_PX / 82, 6.6), 82)
            gs = fig.add_gridspec(2, 1, height_ratios=(1.1, 1.0))
            top, bottom = gs[0].subgridspec(1, 2), gs[1].subgridspec(1, 3)
            ax_ph, ax_reg = fig.add_subplot(top[0, 0]), fig.add_subplot(top[0, 1])
            ax_x, ax_v, ax_log = (fig.add_subplot(bottom[0, i]) for i in range(3))
            r = self._run()
            plot_phase(r, ax=ax_ph, mark_impulses=False)
            plot_time_response(r, axes=(ax_x, ax_v))
            L = {"phase": ax_ph.lines[0], "x": ax_x.lines[0], "v": ax_v.lines[0]}
            for ctrl, (m, c) in {"i": ("v", COLORS["impulse_i"]), "ii": ("^", COLORS["impulse_ii"])}.items():
                L["ph_" + ctrl], = ax_ph.plot([], [], m, color=c, ms=5, ls="none")
                L["t_" + ctrl], = ax_v.plot([], [], m, color=c, ms=5, ls="none")
            L["start"], = ax_ph.plot([], [], "ko", ms=5)
            # a title instead of a legend: the markers move, a legend would have to find room every draw
            # every title at y = 1: matplotlib would otherwise measure the tick labels on every draw to place it
            ax_ph.set_title("phase plane: ▼ control (i), ▲ control (ii), ● initial state", fontsize=9, y=1.0)
            L["log"], = ax_log.plot([], [], color=COLORS["main"])
            ax_log.set_yscale("log")
            ax_log.set_ylim(*LOG_RANGE)
            # every second decade, as 1e-4 (a superscript exponent would be too small to read)
            ax_log.yaxis.set_major_locator(FixedLocator(np.logspace(-8, 2, 6)))
            ax_log.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"1e{round(math.log10(y))}".replace("-", "\u2212")))
            ax_log.set_ylabel("|x| (m), log scale")
            for ax in (ax_x, ax_v, ax_log):
                ax.set_xlabel("time t (s)")
                ax.set_xlim(0, r.t_final)
            self._band = ax_x.axhspan(-1, 1, color=COLORS["region"], alpha=0.5, lw=0)
            self._log_band = ax_log.axhspan(LOG_RANGE[0], 1, color=COLORS["region"], alpha=0.5, lw=0)
            self._titles = {"v": ax_v.set_title(" ", fontsize=9, y=1.0), "log": ax_log.set_title(" ", fontsize=9, y=1.0)}
            self._lines = L
            self._build_region(ax_reg)
        self._dynamic = [(ax_ph, L[k]) for k in ("phase", "ph_i", "ph_ii", "start")] + \
                        [(ax_x, self._band), (ax_x, L["x"])] + \
                        [(ax_v, L[k]) for k in ("v", "t_i", "t_ii")] + \
                        [(ax_log, self._log_band), (ax_log, L["log"])] + \
                        [(ax_v, self._titles["v"]), (ax_log, self._titles["log"])]
        for _, artist in self._dynamic:
            artist.set_animated(True)
        self.figure = fig
        self._axes = dict(phase=ax_ph, region=ax_reg, x=ax_x, v=ax_v, log=ax_log)
        self._region_key, self._limits, self._bg, self._bg_base, self._cells = None, None, None, None, {}
        self._base_cache = collections.OrderedDict()     # (limits, region top) -> background pixels
        self._region_cache = collections.OrderedDict()   # region key -> pixels of its cell

    def _region_top(self) -> float:
        """Top of the beta axis (1/s): round, >= 3 D_max and >= 2 beta (the design in the lower half)."""
        p = self.params
        want = max(3 * p["D_max"], 2 * p["beta"])
        step = nice_step(want / 4)
        return math.ceil(want / step) * step

    def _build_region(self, ax):
        """The design-region panel: axes, legend (static) and the artists a damping range moves.

        The same picture as :func:`~workbook.viz.figures.figs_partI.plot_design_region`
        (its rules and colours), as artists whose data change instead of new
        ones per range. The legend sits in the upper right quarter, which the
        curves never enter (``beta <= 1.5 D_min`` there, the top is at least
        ``3 D_max``) nor the design (the top is at least ``2 beta``), so it
        belongs to the background.
        """
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch, Polygon
        muted = dict(color=COLORS["muted"], lw=0.7)
        self._region = dict(fill=ax.add_patch(Polygon(np.zeros((0, 2)), closed=True, color=COLORS["region"],
                                                      alpha=0.6, lw=0)),
                            iso=[ax.plot([], [], **muted)[0] for _ in ISO_LEVELS],
                            lo=ax.plot([], [], color=COLORS["second"])[0],
                            hi=ax.plot([], [], color=COLORS["main"])[0])
        self._lines["design"], = ax.plot([], [], "o", ms=8, mec="k", zorder=5)
        handles = [Patch(color=COLORS["region"], alpha=0.6, lw=0), Line2D([], [], color=COLORS["second"]),
                   Line2D([], [], color=COLORS["main"]), Line2D([], [], **muted),
                   Line2D([], [], marker="o", ms=7, mec="k", color=COLORS["third"], ls="none")]
        labels = ["admissible β", "β = D_max/2", "β = D_min α/(2α−1)",
                  "ρ = " + " … ".join(f"{r:g}" for r in ISO_LEVELS[::len(ISO_LEVELS) - 1]),
                  "design (black: outside)"]
        ax.legend(handles, labels, loc="upper right", fontsize=9, handlelength=1.5, borderaxespad=0.3,
                  labelspacing=0.25)
        ax.set_xlim(0.5, 1.0)
        ax.set_xlabel("α (-)")
        ax.set_ylabel("β (1/s)")
        ax.set_title(" ", y=1.0)
        for artist in [*self._region.values(), *self._region["iso"], ax.title, self._lines["design"]]:
            if not isinstance(artist, list):
                artist.set_animated(True)

    def _update_region(self) -> tuple[bool, bool]:
        """Move the design-region artists to the damping range: ``(changed, axes must be redrawn)``.

        Shaded: ``D_max/2 < beta < D_min alpha/(2 alpha - 1)``
        (:func:`workbook.partI.beta_interval`); grey: the worst-case cycle
        ratio at :data:`ISO_LEVELS` (:func:`workbook.partI.beta_for_cycle_ratio`),
        from left to right. The region is drawn over the background once per
        damping range (:meth:`_compose_region`); the axes themselves (ticks)
        are redrawn only when the beta axis must grow or shrink: its top snaps
        to round values.
        """
        p = self.params
        top = self._region_top()
        key = (p["D_min"], p["D_max"], top)
        if key == self._region_key:
            return False, False
        ax, reg = self._axes["region"], self._region
        alpha = np.linspace(0.501, 0.999, 60)
        lo, hi = np.array([beta_interval(a, p["D_min"], p["D_max"]) for a in alpha]).T
        upper = np.minimum(hi, top)
        ok = hi > lo
        reg["fill"].set_xy(np.r_[np.c_[alpha[ok], lo[ok]], np.c_[alpha[ok], upper[ok]][::-1]] if ok.any()
                           else np.zeros((0, 2)))
        for line, level in zip(reg["iso"], ISO_LEVELS):
            b = beta_for_cycle_ratio(level, alpha, p["D_min"])
            line.set_data(alpha, np.where((b <= top) & (b > lo), b, np.nan))
        reg["lo"].set_data(alpha, lo)
        reg["hi"].set_data(alpha, upper)
        ax.title.set_text(f"design region for D in [{p['D_min']:g}, {p['D_max']:g}] 1/s")
        ax.set_ylim(0, top)
        rescaled = self._region_key is None or self._region_key[2] != top
        self._region_key = key
        return True, rescaled

    def _update_limits(self, x, v) -> set:
        """Snap the position and velocity ranges to round values; the names of the axes changed."""
        new = (sticky_limits(x, None if self._limits is None else self._limits[0]),
               sticky_limits(v, None if self._limits is None else self._limits[1]))
        old = self._limits or (None, None)
        ax = self._axes
        changed = set()
        if new[0] != old[0]:
            ax["phase"].set_xlim(*new[0])
            ax["x"].set_ylim(*new[0])
            changed |= {"phase", "x"}
        if new[1] != old[1]:
            ax["phase"].set_ylim(*new[1])
            ax["v"].set_ylim(*new[1])
            changed |= {"phase", "v"}
        self._limits = new
        return changed

    def _draw_background(self, names=()):
        """Draw the static parts and cache their pixels (``_bg_base``), then the region (``_bg``).

        The first call draws the whole figure and freezes its layout; later
        calls redraw only the panels in ``names`` (their grid cells are
        cleared and the axes drawn again), the rest comes from the cache.
        """
        canvas = self.figure.canvas
        key = (self._limits, self._region_key[2])   # all the static pixels depend on
        if self._bg_base is None:
            freeze_layout(self.figure, self._axes.values())
            self._cells = panel_cells(self.figure, self._axes, [("phase", "region"), ("x", "v", "log")])
            self._bg_base = canvas.copy_from_bbox(self.figure.bbox)
        elif key in self._base_cache:       # limits seen before (a slider moved back): paste them
            self._base_cache.move_to_end(key)
            self._bg_base = self._base_cache[key]
            canvas.restore_region(self._bg_base)
        else:
            canvas.restore_region(self._bg_base)
            redraw_cells(self.figure, self._cells, self._axes, names)
            self._bg_base = canvas.copy_from_bbox(self.figure.bbox)
        self._base_cache[key] = self._bg_base
        while len(self._base_cache) > self.BACKGROUNDS_KEPT:
            self._base_cache.popitem(last=False)
        self._compose_region()

    def _compose_region(self):
        """``_bg`` = the cached background plus the design-region content (drawn once per range).

        The region cell's pixels are kept per damping range and beta axis
        (:attr:`REGIONS_KEPT`); a range seen before is pasted.
        """
        canvas = self.figure.canvas
        canvas.restore_region(self._bg_base)
        patch = self._region_cache.pop(self._region_key, None)
        if patch is None:
            ax, reg = self._axes["region"], self._region
            for artist in sorted([reg["fill"], *reg["iso"], reg["lo"], reg["hi"], ax.title],
                                 key=lambda a: a.get_zorder()):
                ax.draw_artist(artist)          # in z-order, as a full draw (savefig) does
            patch = canvas.copy_from_bbox(self._cells["region"])
        else:
            canvas.restore_region(patch)
        self._region_cache[self._region_key] = patch        # the newest last
        while len(self._region_cache) > self.REGIONS_KEPT:
            self._region_cache.popitem(last=False)
        self._bg = canvas.copy_from_bbox(self.figure.bbox)

    # -- updates
    def _on_change(self, change):
        s = self.sliders
        self.params.update(alpha=s["alpha"].value, beta=s["beta"].value,
                           D_min=float(s["D"].value[0]), D_max=float(s["D"].value[1]),
                           x=s["x"].value, v=s["v"].value, v_stop=s["v_stop"].value,
                           x_deadband=s["x_deadband"].value, kind=s["kind"].value)
        self.update()

    def set(self, **params) -> float:
        """Move the sliders (names as in :attr:`sliders`) and return the redraw time (s).

        Each slider whose value changes triggers one :meth:`update`, as in the
        browser (setting a slider to its current value triggers nothing).

        Parameters
        ----------
        **params
            New slider values by name: ``alpha`` (-), ``beta`` (1/s), ``D``
            (``(D_min, D_max)``, 1/s), ``x`` (m), ``v`` (m/s), ``v_stop``
            (m/s), ``x_deadband`` (m), ``kind`` (``"exact"`` or ``"sampled"``).
            Slider limits and steps apply to the values.

        Returns
        -------
        float
            :attr:`last_redraw_s`: wall-clock time (s) of the last update
            (simulate + draw + PNG).

        Raises
        ------
        ParameterError
            If a name is not a slider, or a value lies outside its slider's range
            (nothing is clamped silently).
        """
        set_controls(self.sliders, params)
        return self.last_redraw_s

    def _move_artists(self, r) -> tuple:
        """Give the moving artists the run ``r`` and the current settings; the plotted ``(x, v)``."""
        p = self.params
        t, xv = r.dense(1500)
        L = self._lines
        L["phase"].set_data(xv[0], xv[1])
        L["x"].set_data(t, xv[0])
        L["v"].set_data(t, xv[1])
        L["log"].set_data(t, np.clip(np.abs(xv[0]), LOG_RANGE[0], None))   # a zero crossing dips to the bottom
        L["start"].set_data([p["x"]], [p["v"]])
        for ctrl in ("i", "ii"):
            a = np.array([(q.t, q.x, q.v_before) for q in r.events if q.control == ctrl]).reshape(-1, 3).T
            L["ph_" + ctrl].set_data(a[1], a[2])
            L["t_" + ctrl].set_data(a[0], a[2])
        db = p["x_deadband"]
        self._band.set_y(-db)               # axhspan is a Rectangle (matplotlib >= 3.9)
        self._band.set_height(2 * db)
        self._log_band.set_height(db - LOG_RANGE[0])
        self._titles["v"].set_text(f"stop threshold |ẋ| = {p['v_stop']:.1e} m/s")
        self._titles["log"].set_text(f"dead band |x| ≤ {db:.1e} m (shaded)")
        return xv

    def update(self) -> float:
        """Re-simulate with :attr:`params`, move the artists, render; return the time (s).

        Also sets :attr:`result` and the info line (impulse counts,
        termination and what it means, settling time into 1 % of ``|x(0)|``,
        admissible beta interval for the current alpha).

        Returns
        -------
        float
            Wall-clock time (s) of this update (also :attr:`last_redraw_s`).

        Raises
        ------
        ParameterError
            If the damping range does not satisfy ``0 < D_min <= D_max``.
        """
        t0 = time.perf_counter()
        p = self.params
        if p["D_min"] <= 0 or p["D_min"] > p["D_max"]:
            raise ParameterError(f"D range must satisfy 0 < D_min <= D_max, got {p['D_min']}, {p['D_max']}")
        r = self.result = self._run()
        xv = self._move_artists(r)
        stale = self._update_limits(np.r_[xv[0], p["x"], -p["x_deadband"], p["x_deadband"]],
                                    np.r_[xv[1], p["v"]])
        changed, rescaled = self._update_region()
        if rescaled:
            stale.add("region")
        first = self._bg is None
        if stale or first:
            self._draw_background(stale)
        elif changed:
            self._compose_region()
        lo, hi = beta_interval(p["alpha"], p["D_min"], p["D_max"])
        inside = lo < p["beta"] < hi
        design = self._lines["design"]
        design.set_data([p["alpha"]], [p["beta"]])
        design.set_color(COLORS["third"] if inside else COLORS["impulse_i"])
        design.set_markeredgecolor("k")
        self.image.value = render_png(self.figure, self._bg, self._dynamic + [(self._axes["region"], design)])
        n_i, n_ii = r.count("i"), r.count("ii")
        ts = r.settling_time(0.01 * max(abs(p["x"]), 1e-3))
        rng = f"({lo:.3g}, {hi:.3g})" if lo < hi else "empty"
        self.last_redraw_s = time.perf_counter() - t0
        self.info.value = (
            f"<b>impulses:</b> {n_i + n_ii} (control (i): {n_i}, control (ii): {n_ii}); "
            f"<b>settling (1 % of |x(0)|):</b> {'not settled' if math.isnan(ts) else f'{ts:.3f} s'}; "
            f"<b>admissible β for this α:</b> {rng} 1/s, design is <b>{'inside' if inside else 'outside'}</b>; "
            f"<span style='color:gray'>{'first draw' if first else 'redraw'} "
            f"{self.last_redraw_s * 1e3:.0f} ms</span><br>"
            f"<b>termination:</b> {termination_text(r, p['v_stop'], p['x_deadband'])}")
        return self.last_redraw_s

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
