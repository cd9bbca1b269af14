"""The generic plot of any simulation result: every state over time (python-control's ``time_response_plot`` idea)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.result import TimeResponse
from .style import COLORS, new_figure

__all__ = ["ResponsePlot", "plot_response"]


@dataclass
class ResponsePlot:
    """What :func:`plot_response` drew.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure of the axes.
    axes : ndarray of Axes
        One per state.
    lines : list of Line2D
        One per state.
    """

    figure: object
    axes: np.ndarray
    lines: list

    def _repr_png_(self):
        """Show the figure when the plot object is the last value of a notebook cell."""
        import io
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png")
        return buf.getvalue()


def plot_response(result, axes=None, label=None, color=None, n: int = 2000, events: bool = True):
    """Every state of a result against time, one axes per state, with units.

    Parameters
    ----------
    result : TimeResponse
        Any simulation result of the workbook.
    axes : sequence of Axes, optional
        One per state (default: a new figure).
    label : str, optional
        Legend label of the lines.
    color : str, optional
        Line colour.
    n : int
        Uniform evaluation points (plus every breakpoint), >= 2.
    events : bool
        Mark event times with thin vertical lines.

    Returns
    -------
    ResponsePlot
    """
    if not isinstance(result, TimeResponse):
        raise ParameterTypeError(f"result must be a simulation result (TimeResponse), got {type(result).__name__}")
    k = len(result.state_names)
    if axes is None:
        fig, axes = new_figure(k, 1, sharex=True, figsize=(6.4, 1.6 * k + 0.8))
    axes = np.atleast_1d(axes)
    if len(axes) != k:
        raise ParameterError(f"axes must hold one axes per state ({k}), got {len(axes)}")
    t, x = result.dense(n)
    lines = []
    for i, ax in enumerate(axes):
        (ln,) = ax.plot(t, x[i], color=color or COLORS["main"], label=label)
        lines.append(ln)
        ax.set_ylabel(result.state_label(i))
        if events:
            for te in result.event_times():
                ax.axvline(te, color=COLORS["muted"], lw=0.4, alpha=0.5)
    axes[-1].set_xlabel("time t (s)")
    return ResponsePlot(axes[0].figure, axes, lines)
