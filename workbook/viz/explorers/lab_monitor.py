"""Live view of a bench run in a notebook: a progress bar, a status line and a plot that follows the run.

:class:`LiveRunView` is a ``monitor`` for :func:`workbook.lab.runner.run`.
The loop only hands it the run so far (a copy); the plot is drawn by a
background thread on an Agg figure (no pyplot, no interactive backend) and
shown as a PNG, so a draw (tens of milliseconds) never holds up a sample.
The loop's timing statistics include whatever the view still costs (the
interpreter switching threads): compare a run with and without it.
"""
from __future__ import annotations

import threading

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_positive
from ..figures.style import COLORS
from .explorer_figure import explorer_figure, render_png
from .limits import sticky_limits

__all__ = ["LiveRunView"]


def _limits(lim, name: str):
    if lim is None:
        return None
    try:
        lo, hi = (float(v) for v in lim)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be (low, high), got {lim!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ParameterError(f"{name} must be finite with low < high, got {lim!r}")
    return lo, hi


class LiveRunView:
    """A progress bar, a status line and live plots of positions and output.

    Give the axes' limits (``duration``, ``ylim``, ``ulim``) when you know them: the axes
    are then drawn once, before the run, and every update only redraws the curves over
    them (blitting, a few milliseconds). Without them the limits follow the data and
    each change redraws the whole figure (about 0.1 s, during which the loop may wait).

    Parameters
    ----------
    duration : float, optional
        Length of the run (s): the time axis.
    ylim : (float, float), optional
        Position axis limits (channel unit).
    ulim : (float, float), optional
        Output axis limits (N m).
    channels : sequence of str
        Names of the channels plotted (the legend).
    unit : str
        Their unit.
    width : float
        Figure width (inches, at 100 dpi as shown).
    window : float, optional
        Show only the last ``window`` seconds (default: the whole run; not with ``duration``).

    Attributes
    ----------
    widget : ipywidgets.VBox
        What the notebook displays (``display(view.widget)`` or just ``view`` as the cell's value).
    draws : int
        Plots shown so far.
    full_draws : int
        Of those, the ones that redrew the axes (a limit changed); the others only
        redrew the curves over the cached axes (blitting).
    """

    def __init__(self, duration: float | None = None, ylim=None, ulim=None, channels=("theta1", "theta2"),
                 unit: str = "rad", width: float = 6.4, window: float | None = None):
        import ipywidgets as w
        self.window = None if window is None else check_positive(window, "window")
        self.duration = None if duration is None else check_positive(duration, "duration")
        if self.window is not None and self.duration is not None:
            raise ParameterError("give duration (a fixed time axis) or window (the last seconds), not both")
        self._fixed = {"y": _limits(ylim, "ylim"), "u": _limits(ulim, "ulim")}
        self.progress = w.FloatProgress(value=0.0, min=0.0, max=1.0, description="run",
                                        layout=w.Layout(width="60%"))
        self.status = w.HTML("waiting for the first sample")
        self.image = w.Image(format="png", layout=w.Layout(width=f"{int(width * 100)}px"))
        self.widget = w.VBox([w.HBox([self.progress, self.status]), self.image])
        self.fig = explorer_figure((width, 3.4), 100)
        self.ax_y, self.ax_u = self.fig.subplots(2, 1, sharex=True)
        self.ax_y.set_ylabel(f"position ({unit})")
        self.ax_u.set_ylabel("output u (N m)")
        self.ax_u.set_xlabel("device time t (s)")
        colors = (COLORS["main"], COLORS["second"], COLORS["third"])
        self._lines = [self.ax_y.plot([], [], color=colors[i % 3], lw=1.2, label=name, animated=True)[0]
                       for i, name in enumerate(channels)]
        self.ax_y.legend(handles=self._lines, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(self._lines), fontsize=10, frameon=False)
        self._line_u, = self.ax_u.step([], [], where="post", color=COLORS["main"], lw=1.0, animated=True)
        if self.duration is not None:
            self.ax_u.set_xlim(0.0, self.duration)
        for ax, key in ((self.ax_y, "y"), (self.ax_u, "u")):
            if self._fixed[key] is not None:
                ax.set_ylim(*self._fixed[key])
        self._bg, self._fraction, self.full_draws, self.draws = None, 0.0, 0, 0
        self._pending, self._lock = None, threading.Lock()
        self._wake = threading.Event()
        self._thread = None
        self.fig.canvas.draw()                    # the axes before any sample: drawn on first display
        self._bg = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        self.image.value = render_png(self.fig, self._bg, [])

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)

    def __call__(self, run, fraction: float) -> None:
        """Take the run so far (called by the loop); the plot follows in the background."""
        self.progress.value = float(fraction)
        self.status.value = (f"{run.n} samples, t = {run.t[-1]:.3f} s" if run.n else "no sample yet") + (
            f" &mdash; stopped by <b>{run.stop_reason}</b> {run.message}" if fraction >= 1.0 else "")
        with self._lock:
            self._pending, self._fraction = run, max(float(fraction), 1e-9)
        if fraction >= 1.0:                      # the last call: draw now, in the caller, and stop the thread
            self._stop_thread()
            self._draw_pending()
            return
        if self._thread is None:
            self._thread = threading.Thread(target=self._worker, name="live-run-view", daemon=True)
            self._thread.start()
        self._wake.set()

    def _worker(self) -> None:
        while self._wake.wait(timeout=5.0):
            self._wake.clear()
            if self._thread is None:
                return
            self._draw_pending()

    def _stop_thread(self) -> None:
        t, self._thread = self._thread, None
        if t is not None:
            self._wake.set()
            t.join(timeout=5.0)

    def _limits(self, run, keep, t, fraction):
        """The time axis and the (fixed or data-following) limits of both panels."""
        if self.duration is not None:
            x_lim = (0.0, self.duration)
        elif self.window is not None:
            x_lim = (t[-1] - self.window, t[-1])
        else:
            x_lim = (0.0, max(run.t[-1] / max(fraction, 1e-9), run.dt))
        lims = {self.ax_y: self._fixed["y"] or sticky_limits(run.y[:, keep], self.ax_y.get_ylim()),
                self.ax_u: self._fixed["u"] or sticky_limits(run.u[keep], self.ax_u.get_ylim())}
        return x_lim, lims

    def _draw_pending(self) -> None:
        with self._lock:
            run, self._pending, fraction = self._pending, None, self._fraction
        if run is None or run.n == 0:
            return
        keep = slice(None) if self.window is None else run.t >= run.t[-1] - self.window
        t = run.t[keep]
        full = len(self._lines) != len(run.channels) or any(
            ln.get_label() != name for ln, name in zip(self._lines, run.channels))
        if full:                                  # other channels than announced: new curves and legend
            for ln in self._lines:
                ln.remove()
            colors = (COLORS["main"], COLORS["second"], COLORS["third"])
            self._lines = [self.ax_y.plot([], [], color=colors[i % 3], lw=1.2, label=name, animated=True)[0]
                           for i, name in enumerate(run.channels)]
            self.ax_y.legend(handles=self._lines, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(self._lines), fontsize=10, frameon=False)
            self.ax_y.set_ylabel(f"position ({run.units[0]})")
        for line, y in zip(self._lines, run.y):
            line.set_data(t, y[keep])
        self._line_u.set_data(t, run.u[keep])
        x_lim, lims = self._limits(run, keep, t, fraction)
        x_now = self.ax_u.get_xlim()
        if full or abs(x_now[1] - x_lim[1]) > 0.05 * (x_lim[1] - x_lim[0]) or abs(x_now[0] - x_lim[0]) > 0.05 * (
                x_lim[1] - x_lim[0]) or any(tuple(ax.get_ylim()) != tuple(lim) for ax, lim in lims.items()):
            self.ax_u.set_xlim(*x_lim)
            for ax, lim in lims.items():
                ax.set_ylim(*lim)
            self.fig.canvas.draw()                # the axes, labels and ticks: only when a limit changes
            self._bg = self.fig.canvas.copy_from_bbox(self.fig.bbox)
            self.full_draws += 1
        self.image.value = render_png(self.fig, self._bg, [(self.ax_y, ln) for ln in self._lines] +
                                      [(self.ax_u, self._line_u)])
        self.draws += 1

    @property
    def data_shown(self) -> np.ndarray:
        """The plotted positions (channels x samples), for tests."""
        return np.array([ln.get_ydata() for ln in self._lines])
