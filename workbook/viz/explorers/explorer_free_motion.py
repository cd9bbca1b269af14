"""Free-motion explorer of notebook 01: damping range and initial state on sliders (ipywidgets).

:class:`FreeMotionExplorer` draws Fig. 1 of Part I (the free-motion lines of
slope ``-D`` and the set ``E_x`` of rest positions,
:func:`workbook.viz.figures.figs_partI.plot_free_motion`) for the damping
range and the initial state set on three sliders.

Drawing. The figure (:func:`workbook.viz.explorers.explorer_figure.explorer_figure`,
Agg, no pyplot; its canvas keeps rasterised texts) is drawn once by
``plot_free_motion`` in the constructor and its PNG is the value of an
``ipywidgets.Image`` before the widget is displayed: the first image a
student sees is complete, and there is no ``Output`` widget that is cleared
and drawn again while "Run All" goes on (what ``ipywidgets.interact`` does).
The layout is computed once, for the widest legend labels and y tick labels
the sliders can produce, then frozen (the legend, right of the axes, has its
place whatever its labels say). Everything the axes draw at and above the
lines' z-order (the lines of ``plot_free_motion``, the spines, the legend)
is an *animated* artist: a slider change moves the lines (``set_data``, the
trajectories from :meth:`workbook.partI.DampedMass.free_motion`, ``E_x``
from :meth:`~workbook.partI.DampedMass.equilibrium_set`), sets the legend's
labels in place, pastes the cached background (grid, ticks, labels) and draws
the animated artists over it in z-order, then encodes the PNG
(:func:`~workbook.viz.explorers.explorer_figure.render_png`). The axis limits
snap to round values (:func:`~workbook.viz.explorers.limits.sticky_limits`
from the data alone, so an image depends on the sliders only, not on the
moves before); the background is drawn again only for limits whose
background is not among the last :attr:`FreeMotionExplorer.BACKGROUNDS_KEPT`.
The image is shown at the figure's own width in pixels, so the smallest text
(the legend, 8 pt at 100 dpi) is 11 px high as shown.
"""
from __future__ import annotations

import collections
import time

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_finite_array
from ...partI import DampedMass
from ..figures.style import STYLE
from .explorer_figure import explorer_figure, render_png
from .sliders import check_on_control, set_controls, strict_control
from .limits import sticky_limits

__all__ = ["FreeMotionExplorer"]

#: The default setting: damping range (1/s), initial position (m) and velocity (m/s).
_DEFAULT = ((20.0, 35.0), -0.3, 20.0)
#: Numbers whose ``.3g`` form is the widest a rest position can have (sign, ``0.000``, three digits; exponent).
_WIDEST_NUMBERS = (-0.000888, -0.000444, -8.88e-18)


def _fig1():
    """:mod:`workbook.viz.figures.figs_partI` (Fig. 1 and its legend labels), imported when first drawn."""
    from ..figures import figs_partI
    return figs_partI


def _slider_values(slider) -> np.ndarray:
    """Every value a slider can take (its grid from ``min`` to ``max`` by ``step``)."""
    n = round((slider.max - slider.min) / slider.step)
    return slider.min + slider.step * np.arange(n + 1)


class FreeMotionExplorer:
    """Free motion of Part I (Fig. 1) for a damping range and an initial state, with sliders.

    Parameters
    ----------
    D_range : (float, float)
        Initial damping range ``(D_min, D_max)`` (1/s), on the slider ``[1, 100]``,
        ``D_min <= D_max``; default the numerical example's ``(20, 35)``.
    x0 : float
        Initial position (m), on the slider ``[-1, -0.01]``; default -0.3.
    v0 : float
        Initial velocity (m/s), on the slider ``[0.5, 40]``; default 20.

    Attributes
    ----------
    widget : ipywidgets.VBox
        Display this (it is also the explorer's ``_ipython_display_``).
    sliders : dict of str to ipywidgets widget
        ``D_range``, ``x0`` and ``v0``.
    image : ipywidgets.Image
        The PNG of the figure, shown :attr:`WIDTH_PX` wide.
    figure : matplotlib.figure.Figure
        The figure behind the image; displayed in a notebook it shows as a PNG image.
    last_redraw_s : float
        Wall-clock time (s) of the last :meth:`update` (lines, drawing, PNG).

    Raises
    ------
    ParameterError
        If a value lies off its slider (a widget would clamp it silently) or
        ``D_min > D_max``.
    """

    #: Figure size (inch) and resolution (pixels per inch).
    FIGSIZE, DPI = (8.0, 4.0), 100
    #: Width (CSS px) at which the image is shown: the figure's width in pixels.
    WIDTH_PX = round(FIGSIZE[0] * DPI)
    #: About how many tick intervals the snapped axis limits span.
    TICKS = 10
    #: Backgrounds (one per pair of axis limits, 1.3 MB each) kept for moves back.
    BACKGROUNDS_KEPT = 8

    def __init__(self, D_range=_DEFAULT[0], x0: float = _DEFAULT[1], v0: float = _DEFAULT[2]):
        import ipywidgets as w
        D_range = tuple(float(d) for d in check_finite_array(D_range, "D_range", shape=(2,)))
        wide = dict(layout=w.Layout(width="520px"), style={"description_width": "80px"},
                    continuous_update=False)
        self.sliders = {
            "D_range": strict_control(w.FloatRangeSlider, "D_range", value=D_range, min=1.0, max=100.0, step=0.5,
                                      description="D (1/s)", readout_format=".1f", **wide),
            "x0": strict_control(w.FloatSlider, "x0", value=x0, min=-1.0, max=-0.01, step=0.01,
                                 description="x0 (m)", **wide),
            "v0": strict_control(w.FloatSlider, "v0", value=v0, min=0.5, max=40.0, step=0.5,
                                 description="v0 (m/s)", **wide),
        }
        for name, value in dict(D_range=D_range, x0=x0, v0=v0).items():   # refuse, do not clamp
            self._check(name, self.sliders[name], value)
        self.image = w.Image(format="png", layout=w.Layout(width=f"{self.WIDTH_PX}px"))
        self.figure = explorer_figure(self.FIGSIZE, self.DPI)
        self._ax = self.figure.add_subplot()
        self._backgrounds = collections.OrderedDict()     # (xlim, ylim) -> cached background
        self._build()
        self.update()                    # the first image is complete before anything is displayed
        for s in self.sliders.values():
            s.observe(lambda _change: self.update(), names="value")
        self.widget = w.VBox(list(self.sliders.values()) + [self.image])
        self.widget.add_class("workbook-explorer-free-motion")

    @staticmethod
    def _check(name: str, slider, value) -> None:
        """Raise unless ``value`` lies on ``slider`` (and a damping range is ordered)."""
        check_on_control(name, slider, value)
        if name == "D_range" and value[0] > value[1]:
            raise ParameterError(f"D_range must satisfy D_min <= D_max, got {tuple(value)}")

    def _build(self) -> None:
        """Draw Fig. 1 once, find its artists, freeze the layout for the widest labels, animate the lines."""
        import matplotlib

        ax = self._ax
        state = [self.sliders["x0"].value, self.sliders["v0"].value]
        with matplotlib.rc_context(STYLE):
            plot = _fig1().plot_free_motion(self._plant(self.sliders["D_range"].value), state, ax=ax)
        lines = [a for a in plot.artists if a in ax.lines]
        self._trajectories = [ln for ln in lines if len(ln.get_xdata()) > 2]
        self._rest = next(ln for ln in lines if "E_x" in ln.get_label())
        self._start = next(ln for ln in lines if ln.get_label() == "initial state")
        labelled = [ln for ln in lines if not ln.get_label().startswith("_")]
        self._legend_text = dict(zip(labelled, ax.get_legend().get_texts()))   # each labelled line's text
        with matplotlib.rc_context(STYLE):
            self._freeze_layout()
        # at and above the lines in z-order: drawn over the background in every update
        self._moving = sorted([a for a in ax.get_children() if a.zorder >= min(ln.zorder for ln in lines)
                               and a.get_visible() and a is not ax.patch], key=lambda a: a.get_zorder())
        for artist in self._moving:
            artist.set_animated(True)

    def _freeze_layout(self) -> None:
        """Lay the figure out for the widest legend labels and y tick labels of the sliders, then freeze it."""
        ax, fig = self._ax, self.figure
        # Texts are measured without a draw: a layout made now would be where the one below starts
        # from, and the frozen layout would depend on the explorer's first setting.
        renderer = fig.canvas.get_renderer()
        ends = (self._trajectories[0], self._trajectories[-1])
        widest_D = self._widest(self._legend_text[ends[0]], renderer,
                                [_fig1().damping_label(D) for D in _slider_values(self.sliders["D_range"])])
        widest_rest = self._widest(self._legend_text[self._rest], renderer,
                                   [_fig1().rest_set_label(a, b) for a in _WIDEST_NUMBERS for b in _WIDEST_NUMBERS])
        for line in ends:
            self._legend_text[line].set_text(widest_D)
        self._legend_text[self._rest].set_text(widest_rest)
        ax.set_ylim(max(dict.fromkeys(self._v_limits(v0) for v0 in _slider_values(self.sliders["v0"])),
                        key=lambda lim: self._tick_label_width(lim, renderer)))
        ax.set_xlim(self._limits(*_DEFAULT)[0])    # any setting's: the x tick labels' height is the same
        fig.canvas.draw()                           # the constrained layout, for the widest texts
        fig.set_layout_engine("none")               # frozen: no layout per update

    @staticmethod
    def _widest(text, renderer, candidates) -> str:
        """The candidate string that is widest set in ``text``'s font."""
        widths = {}
        for s in dict.fromkeys(candidates):
            text.set_text(s)
            widths[s] = text.get_window_extent(renderer).width
        return max(widths, key=widths.get)

    def _tick_label_width(self, ylim, renderer) -> float:
        """Width (px) of the y axis (tick labels and label) with limits ``ylim``."""
        self._ax.set_ylim(ylim)
        return self._ax.yaxis.get_tightbbox(renderer).width

    def _limits(self, D_range, x0: float, v0: float):
        """``(xlim, ylim)``: round limits around the start, the rest positions and the target (0, 0)."""
        lo, hi = self._plant(D_range).equilibrium_set([x0, v0])
        return sticky_limits([x0, lo, hi, 0.0], ticks=self.TICKS), self._v_limits(v0)

    def _v_limits(self, v0: float):
        """The velocity axis' limits: round, around 0 and ``v0``."""
        return sticky_limits([0.0, v0], ticks=self.TICKS)

    @staticmethod
    def _plant(D_range) -> DampedMass:
        D_min, D_max = D_range
        return DampedMass(0.5 * (D_min + D_max), D_min, D_max)

    def set(self, **params) -> float:
        """Move the sliders (names as in :attr:`sliders`) and return the redraw time (s).

        Each slider whose value changes triggers one :meth:`update`, as in the
        browser (setting a slider to its current value triggers nothing).

        Parameters
        ----------
        **params
            New slider values by name: ``D_range`` (``(D_min, D_max)``, 1/s),
            ``x0`` (m), ``v0`` (m/s).

        Returns
        -------
        float
            :attr:`last_redraw_s`: wall-clock time (s) of the last update.

        Raises
        ------
        ParameterError
            If a name is not a slider, or a value lies off its slider's range
            (nothing is clamped silently).
        """
        set_controls(self.sliders, params, check=self._check)
        return self.last_redraw_s

    def update(self) -> float:
        """Move the lines and labels to the sliders' values, blit them and set the image; return the time (s).

        Returns
        -------
        float
            Wall-clock time (s) of this update: lines, drawing and PNG (also :attr:`last_redraw_s`).
        """
        import matplotlib
        t0 = time.perf_counter()
        D_range = self.sliders["D_range"].value
        state = [self.sliders["x0"].value, self.sliders["v0"].value]
        plant = self._plant(D_range)
        n = len(self._trajectories)
        with np.errstate(divide="ignore"):              # the last point: at rest, after an infinite time
            decay = -np.log1p(-np.linspace(0.0, 1.0, 50))   # D t: points evenly spaced in x, as in Fig. 1
        for i, (line, D) in enumerate(zip(self._trajectories, np.linspace(*D_range, n))):
            line.set_data(*plant.free_motion(state, decay / D, D))
            if i in (0, n - 1):
                self._label(line, _fig1().damping_label(D))
        lo, hi = plant.equilibrium_set(state)
        self._rest.set_data([lo, hi], [0.0, 0.0])
        self._label(self._rest, _fig1().rest_set_label(lo, hi))
        self._start.set_data([state[0]], [state[1]])
        with matplotlib.rc_context(STYLE):
            background = self._background(self._limits(D_range, *state))
            self.image.value = render_png(self.figure, background, [(self._ax, a) for a in self._moving])
        self.last_redraw_s = time.perf_counter() - t0
        return self.last_redraw_s

    def _label(self, line, label: str) -> None:
        """Set a line's label and its text in the legend."""
        line.set_label(label)
        self._legend_text[line].set_text(label)

    def _background(self, limits):
        """Set the axis limits; the figure without its animated artists at those limits (cached)."""
        ax, fig = self._ax, self.figure
        ax.set_xlim(limits[0])
        ax.set_ylim(limits[1])
        if limits in self._backgrounds:
            self._backgrounds.move_to_end(limits)
            return self._backgrounds[limits]
        fig.blitting = True             # the background leaves the animated artists out
        try:
            fig.canvas.draw()
        finally:
            fig.blitting = False
        self._backgrounds[limits] = fig.canvas.copy_from_bbox(fig.bbox)
        while len(self._backgrounds) > self.BACKGROUNDS_KEPT:
            self._backgrounds.popitem(last=False)
        return self._backgrounds[limits]

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
