"""Part I explorer: sliders that re-simulate and redraw in place (ipywidgets).

:class:`PartIExplorer` (notebook 12) varies alpha, beta, the damping range,
the initial state and the dead band / stop threshold of the impulse law and
shows, together, the phase plane, the time response, the impulse count and
the admissible alpha-beta region with the current design marked.

Drawing. The figure (:func:`workbook.viz.explorers.explorer_figure.explorer_figure`,
Agg, no pyplot) is drawn once with the plotting helpers of
:mod:`workbook.viz.figures.figs_partI`. Everything that a slider moves
(trajectories, impulse markers, dead band, design marker) is an *animated*
artist: a slider change re-simulates, moves those artists (``set_data``),
pastes the cached background (axes, ticks, labels, design region) and draws
only them, then encodes the PNG of an ``ipywidgets.Image`` (blitting). The
background is redrawn only when the axis limits must change (they snap to
round values and stay while the data fit and fill a third of them) or the
damping range changes (the design region); the backgrounds of the last
:attr:`PartIExplorer.BACKGROUNDS_KEPT` limit settings are kept, so a slider
moved back to where it was pastes them instead of drawing. ``last_redraw_s`` holds the time
of the last update; ``python -m workbook bench`` reports it. Displayed in a
notebook, ``explorer.figure`` is a PNG image, moving artists included.

The explorers compute nothing themselves beyond what they plot: simulations
are :func:`workbook.partI.simulate_ideal` (exact) or
:func:`workbook.core.sampled.simulate_sampled` (10 kHz law).
"""
from __future__ import annotations

import collections
import math
import time

import numpy as np

from ...core.validate import check_finite_array, check_positive, check_range
from .explorer_figure import explorer_figure, freeze_layout, panel_cells, redraw_cells, render_png
from ..figures.style import COLORS, STYLE
from .limits import nice_step, sticky_limits
from ...partI import beta_interval, example_run
from ...partI.example import RUN_KINDS
from ...core.errors import ParameterError

__all__ = ["PartIExplorer"]


def _check_on_slider(name: str, slider, value) -> None:
    """Raise if ``value`` lies outside the slider's range (a widget would clamp it silently)."""
    base = getattr(slider, "base", None)
    lo, hi = (base ** slider.min, base ** slider.max) if base else (slider.min, slider.max)
    vals = value if isinstance(value, (tuple, list)) else (value,)
    for v in vals:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
            raise ParameterError(f"{name} must be a finite number, got {v!r}")
        if not lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9):
            raise ParameterError(f"{name} must lie on its slider, in [{lo:g}, {hi:g}], got {v}")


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
    BACKGROUNDS_KEPT : int
        How many rendered backgrounds (one per setting of the axis limits) are
        kept for reuse, oldest dropped first (each is one RGBA copy of the
        figure, about 1.7 MB).
    """

    BACKGROUNDS_KEPT = 8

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
        if kind not in RUN_KINDS:
            raise ParameterError(f"kind must be one of {RUN_KINDS}, got {kind!r}")
        if not 0 < D_range[0] <= D_range[1]:
            raise ParameterError(f"D_range must satisfy 0 < D_min <= D_max, got {tuple(D_range)}")
        lay = w.Layout(width="340px")
        st = {"description_width": "110px"}
        self.sliders = {
            "alpha": w.FloatSlider(value=alpha, min=0.51, max=0.99, step=0.01, description="α",
                                   continuous_update=False, layout=lay, style=st),
            "beta": w.FloatSlider(value=beta, min=1.0, max=80.0, step=0.5, description="β (1/s)",
                                  continuous_update=False, layout=lay, style=st),
            "D": w.FloatRangeSlider(value=tuple(D_range), min=1.0, max=80.0, step=0.5,
                                    description="D range (1/s)", continuous_update=False,
                                    layout=lay, style=st, readout_format=".1f"),
            "x": w.FloatSlider(value=x0[0], min=-1.0, max=1.0, step=0.01, description="x(0) (m)",
                               continuous_update=False, layout=lay, style=st),
            "v": w.FloatSlider(value=x0[1], min=-30.0, max=30.0, step=0.5, description="ẋ(0) (m/s)",
                               continuous_update=False, layout=lay, style=st),
            "v_stop": w.FloatLogSlider(value=v_stop, base=10, min=-4, max=0, step=0.1,
                                       description="threshold (m/s)", continuous_update=False,
                                       layout=lay, style=st, readout_format=".1e"),
            "x_deadband": w.FloatLogSlider(value=max(x_deadband, 1e-6), base=10, min=-6, max=-1,
                                           step=0.1, description="dead band (m)",
                                           continuous_update=False, layout=lay, style=st,
                                           readout_format=".1e"),
            "kind": w.ToggleButtons(options=list(RUN_KINDS), value=kind, description="simulation",
                                    style=st),
        }
        requested = dict(alpha=alpha, beta=beta, D=tuple(D_range), x=x0[0], v=x0[1], v_stop=v_stop,
                         x_deadband=max(x_deadband, 1e-6))
        for name, value in requested.items():           # a widget clamps silently: refuse instead
            _check_on_slider(name, self.sliders[name], value)
        self.info = w.HTML()
        self.image = w.Image(format="png", layout=w.Layout(width="820px"))
        for s in self.sliders.values():
            s.observe(self._on_change, names="value")
        self._build_figure()
        self.widget = w.VBox([w.HBox([w.VBox(list(self.sliders.values())[:4]),
                                      w.VBox(list(self.sliders.values())[4:])]),
                              self.info, self.image])
        self.widget.add_class("workbook-explorer-partI")
        self.update()

    # -- figure
    def _build_figure(self):
        import matplotlib

        from ..figures.figs_partI import plot_phase, plot_time_response
        p = self.params
        with matplotlib.rc_context(STYLE):
            fig = explorer_figure((10.0, 6.2), 82)
            gs = fig.add_gridspec(2, 2)
            ax_ph = fig.add_subplot(gs[0, 0])
            ax_reg = fig.add_subplot(gs[0, 1])
            sub = gs[1, :].subgridspec(1, 2)
            ax_x, ax_v = fig.add_subplot(sub[0, 0]), fig.add_subplot(sub[0, 1])
            r = example_run(p["alpha"], p["beta"], p["D_min"], p["D_max"], (p["x"], p["v"]),
                               p["v_stop"], p["x_deadband"], p["kind"])
            plot_phase(r, ax=ax_ph, mark_impulses=False)
            plot_time_response(r, axes=(ax_x, ax_v))
            ax_x.set_xlabel("time t (s)")
            ax_x.set_xlim(0, r.t_final)
            ax_v.set_xlim(0, r.t_final)
            self._lines = {"phase": ax_ph.lines[0], "x": ax_x.lines[0], "v": ax_v.lines[0]}
            for ctrl, (m, c) in {"i": ("v", COLORS["impulse_i"]), "ii": ("^", COLORS["impulse_ii"])}.items():
                self._lines["ph_" + ctrl], = ax_ph.plot([], [], m, color=c, ms=5, ls="none",
                                                        label=f"control ({ctrl})")
                self._lines["t_" + ctrl], = ax_v.plot([], [], m, color=c, ms=4, ls="none")
            self._lines["start"], = ax_ph.plot([], [], "ko", ms=4, label="initial state")
            # a title instead of a legend: a legend costs ~20 ms whenever the panel is redrawn
            ax_ph.set_title("phase plane: ▼ control (i), ▲ control (ii), ● initial state", fontsize=9)
            self._band = ax_x.axhspan(-p["x_deadband"], p["x_deadband"], color=COLORS["region"],
                                      alpha=0.5, lw=0)
        self._dynamic = [(ax_ph, self._lines[k]) for k in ("phase", "ph_i", "ph_ii", "start")] + \
                        [(ax_x, self._band), (ax_x, self._lines["x"])] + \
                        [(ax_v, self._lines[k]) for k in ("v", "t_i", "t_ii")]
        for _, artist in self._dynamic:
            artist.set_animated(True)
        self.figure, self._axes = fig, dict(phase=ax_ph, region=ax_reg, x=ax_x, v=ax_v)
        self._region_key, self._limits, self._bg, self._bg_base, self._cells = None, None, None, None, {}
        self._region_artists, self._region_patch = [], None
        self._base_cache = collections.OrderedDict()   # (limits, region top) -> background pixels

    def _update_region(self) -> tuple[bool, bool]:
        """Redo the design-region content if needed: ``(changed, axes must be redrawn)``.

        The region, its curves, labels, legend and title are kept out of the
        background (animated artists) and drawn over it once per damping
        range (:meth:`_compose_region`). The axes themselves (ticks) are
        redrawn only when the beta axis must grow or shrink: its top snaps to
        round values.
        """
        from ..figures.figs_partI import plot_design_region
        p = self.params
        ax = self._axes["region"]
        want = max(3 * p["D_max"], 1.1 * p["beta"])
        top = math.ceil(want / nice_step(want / 4)) * nice_step(want / 4)
        key = (p["D_min"], p["D_max"], top)
        if key == self._region_key:
            return False, False
        for artist in self._region_artists:
            artist.remove()
        before = set(ax.get_children())
        plot_design_region(p["D_min"], p["D_max"], ax=ax, n=80, top=top)
        ax.set_ylim(0, top)
        self._region_artists = [a for a in ax.get_children() if a not in before]
        if "design" not in self._lines:
            self._lines["design"], = ax.plot([], [], "o", ms=8, mec="k", zorder=5)
        for artist in self._region_artists + [ax.title, self._lines["design"]]:
            artist.set_animated(True)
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
            self._cells = panel_cells(self.figure, self._axes, [("phase", "region"), ("x", "v")])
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
        if "region" in names or self._region_patch is None:
            self._compose_region()
        else:                          # the region cell is unchanged: paste its cached pixels
            canvas.restore_region(self._region_patch)
            self._bg = canvas.copy_from_bbox(self.figure.bbox)

    def _compose_region(self):
        """``_bg`` = the cached background plus the design-region content (drawn once per range)."""
        canvas = self.figure.canvas
        canvas.restore_region(self._bg_base)
        ax = self._axes["region"]
        for artist in sorted(self._region_artists + [ax.title], key=lambda a: a.get_zorder()):
            ax.draw_artist(artist)          # in z-order, as a full draw (savefig) does
        self._region_patch = canvas.copy_from_bbox(self._cells["region"])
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
        unknown = set(params) - set(self.sliders)
        if unknown:
            raise ParameterError(f"parameters must be among {sorted(self.sliders)}, got {sorted(unknown)}")
        for k, v in params.items():
            if k != "kind":
                _check_on_slider(k, self.sliders[k], v)
            self.sliders[k].value = v
        return self.last_redraw_s

    def update(self) -> float:
        """Re-simulate with :attr:`params`, move the artists, render; return the time (s).

        Also sets :attr:`result` and the info line (impulse counts,
        termination, settling time into 1 % of ``|x(0)|``, admissible beta
        interval for the current alpha).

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
        r = example_run(p["alpha"], p["beta"], p["D_min"], p["D_max"], (p["x"], p["v"]),
                           p["v_stop"], p["x_deadband"], p["kind"])
        self.result = r
        t, xv = r.dense(1500)
        L = self._lines
        L["phase"].set_data(xv[0], xv[1])
        L["x"].set_data(t, xv[0])
        L["v"].set_data(t, xv[1])
        L["start"].set_data([p["x"]], [p["v"]])
        ev = r.events
        for ctrl in ("i", "ii"):
            e = [(q.t, q.x, q.v_before) for q in ev if q.control == ctrl]
            a = np.array(e).reshape(-1, 3).T
            L["ph_" + ctrl].set_data(a[1], a[2])
            L["t_" + ctrl].set_data(a[0], a[2])
        self._band.set_y(-p["x_deadband"])  # axhspan is a Rectangle (matplotlib >= 3.9)
        self._band.set_height(2 * p["x_deadband"])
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
        L["design"].set_data([p["alpha"]], [p["beta"]])
        L["design"].set_color(COLORS["third"] if inside else COLORS["impulse_i"])
        L["design"].set_markeredgecolor("k")
        self.image.value = render_png(self.figure, self._bg,
                                      self._dynamic + [(self._axes["region"], L["design"])])
        n_i, n_ii = sum(q.control == "i" for q in ev), sum(q.control == "ii" for q in ev)
        band = 0.01 * max(abs(p["x"]), 1e-3)
        ts = r.settling_time(band)
        status = "inside" if inside else "outside"
        rng = f"({lo:.3g}, {hi:.3g})" if lo < hi else "empty"
        self.last_redraw_s = time.perf_counter() - t0
        self.info.value = (
            f"<b>impulses:</b> {n_i + n_ii} (control (i): {n_i}, control (ii): {n_ii}); "
            f"<b>termination:</b> {getattr(r, 'termination', '-')}; "
            f"<b>settling (1 % of |x(0)|):</b> {'not settled' if math.isnan(ts) else f'{ts:.3f} s'}; "
            f"<b>admissible β for this α:</b> {rng} 1/s, design is <b>{status}</b>; "
            f"<span style='color:gray'>{'first draw' if first else 'redraw'} "
            f"{self.last_redraw_s * 1e3:.0f} ms</span>")
        return self.last_redraw_s

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)

