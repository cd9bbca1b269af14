"""Free-motion explorer of notebook 01: damping range and initial state on sliders (ipywidgets).

:class:`FreeMotionExplorer` draws Fig. 1 of Part I (the free-motion lines of
slope ``-D`` and the set ``E_x`` of rest positions,
:func:`workbook.viz.figures.figs_partI.plot_free_motion`) for the damping
range and the initial state set on three sliders.

Drawing. The figure (:func:`workbook.viz.explorers.explorer_figure.explorer_figure`,
Agg, no pyplot) is drawn in the constructor and its PNG is the value of an
``ipywidgets.Image`` before the widget is displayed: the first image a
student sees is complete, and there is no ``Output`` widget that is cleared
and drawn again while "Run All" goes on (what ``ipywidgets.interact`` does).
A slider change removes the artists of the last plot and draws the figure
anew, its layout included (the plot is small: no blitting; the legend, right
of the axes, is as wide as its labels). The image is shown at the figure's
own width in pixels, so the smallest text (the legend, 8 pt at 100 dpi) is
11 px high as shown.
"""
from __future__ import annotations

import time

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_finite_array
from ...partI import DampedMass
from ..figures.style import STYLE
from .explorer_figure import encode_png, explorer_figure
from .explorer_partI import _check_on_slider

__all__ = ["FreeMotionExplorer"]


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
        Wall-clock time (s) of the last :meth:`update` (draw + PNG).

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

    def __init__(self, D_range=(20.0, 35.0), x0: float = -0.3, v0: float = 20.0):
        import ipywidgets as w
        D_range = tuple(float(d) for d in check_finite_array(D_range, "D_range", shape=(2,)))
        wide = dict(layout=w.Layout(width="520px"), style={"description_width": "80px"},
                    continuous_update=False)
        self.sliders = {
            "D_range": w.FloatRangeSlider(value=D_range, min=1.0, max=100.0, step=0.5, description="D (1/s)",
                                          readout_format=".1f", **wide),
            "x0": w.FloatSlider(value=x0, min=-1.0, max=-0.01, step=0.01, description="x0 (m)", **wide),
            "v0": w.FloatSlider(value=v0, min=0.5, max=40.0, step=0.5, description="v0 (m/s)", **wide),
        }
        for name, value in dict(D_range=D_range, x0=x0, v0=v0).items():   # refuse, do not clamp
            self._check(name, value)
        self.image = w.Image(format="png", layout=w.Layout(width=f"{self.WIDTH_PX}px"))
        self.figure = explorer_figure(self.FIGSIZE, self.DPI)
        self._ax = self.figure.add_subplot()
        self._drawn = []            # the artists of the last plot, removed before the next
        self._start = self._ax.get_position(original=True).frozen()
        self.update()                    # the first image is complete before anything is displayed
        for s in self.sliders.values():
            s.observe(lambda _change: self.update(), names="value")
        self.widget = w.VBox(list(self.sliders.values()) + [self.image])
        self.widget.add_class("workbook-explorer-free-motion")

    def _check(self, name: str, value) -> None:
        """Raise unless ``value`` lies on the slider ``name`` (and a damping range is ordered)."""
        _check_on_slider(name, self.sliders[name], value)
        if name == "D_range" and value[0] > value[1]:
            raise ParameterError(f"D_range must satisfy D_min <= D_max, got {tuple(value)}")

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
        unknown = set(params) - set(self.sliders)
        if unknown:
            raise ParameterError(f"parameters must be among {sorted(self.sliders)}, got {sorted(unknown)}")
        for name, value in params.items():
            self._check(name, value)
        for name, value in params.items():
            self.sliders[name].value = value
        return self.last_redraw_s

    def update(self) -> float:
        """Draw the figure for the sliders' values and set the image; return the time (s).

        Returns
        -------
        float
            Wall-clock time (s) of this update: draw and PNG (also :attr:`last_redraw_s`).
        """
        import matplotlib

        from ..figures.figs_partI import plot_free_motion
        t0 = time.perf_counter()
        D_min, D_max = self.sliders["D_range"].value
        x0, v0 = self.sliders["x0"].value, self.sliders["v0"].value
        ax = self._ax
        for artist in self._drawn + [ax.get_legend()]:
            if artist is not None:
                artist.remove()
        ax.relim()
        with matplotlib.rc_context(STYLE):
            plot = plot_free_motion(DampedMass(0.5 * (D_min + D_max), D_min, D_max), [x0, v0], ax=ax)
            self._drawn = plot.artists
            # The layout is made anew (the legend's width follows its labels). The constrained layout
            # refines the axes' last position: from the same start each time, an image depends on
            # the sliders only, not on the moves before.
            ax._set_position(self._start, which="both")
            self.figure.canvas.draw()
        self.image.value = encode_png(np.asarray(self.figure.canvas.buffer_rgba()))
        self.last_redraw_s = time.perf_counter() - t0
        return self.last_redraw_s

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
