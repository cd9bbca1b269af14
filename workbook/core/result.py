"""One result shape for every simulator (python-control's ``TimeResponseData`` style).

A :class:`TimeResponse` knows its plant (state names and units), its key
times ``t`` and states ``x`` there, its events, and how to evaluate the
trajectory at any time in between. Figures and scenes use only this
interface, so any simulator's result can be drawn by any of them:
:meth:`TimeResponse.dense` gives a plotting grid, :meth:`TimeResponse.plot`
hands off to :func:`workbook.viz.figures.response.plot_response`.
"""
from __future__ import annotations

import numpy as np

from .errors import ParameterError
from .validate import check_int, check_positive

__all__ = ["TimeResponse", "MAX_DENSE_POINTS"]

#: Most points :meth:`TimeResponse.dense` makes (about 400 MB for 4 states): a plot needs a few thousand.
MAX_DENSE_POINTS = 10_000_000


class TimeResponse:
    """Base of the results of every simulator of the workbook.

    Subclasses set the attributes ``plant`` (a :class:`~workbook.core.plant.Plant`),
    ``t`` (key times, s, increasing), ``x`` (states at ``t``, shape
    ``(n_states, len(t))``), ``t_final`` (end time, s), ``events`` (list of objects with a time ``t`` and
    a ``kind``) and ``termination`` (str), and implement :meth:`evaluate`.
    """

    # (no annotated class attributes here: subclasses are dataclasses with their own fields)

    # -- names and units
    @property
    def state_names(self) -> tuple:
        """Names of the states, e.g. ``("x", "v")``."""
        return tuple(self.plant.state_names)

    @property
    def state_units(self) -> tuple:
        """Units of the states, e.g. ``("m", "m/s")``."""
        return tuple(self.plant.state_units)

    @property
    def input_name(self) -> str:
        """Name of the input."""
        return self.plant.input_name

    @property
    def input_unit(self) -> str:
        """Unit of the input."""
        return self.plant.input_unit

    def state_label(self, i: int) -> str:
        """Axis label ``"name (unit)"`` of state ``i``.

        Parameters
        ----------
        i : int
            Index of the state.

        Returns
        -------
        str
        """
        return f"{self.state_names[i]} ({self.state_units[i]})"

    # -- time (subclasses provide ``t_final``, the end of the simulation in s)
    @property
    def final_state(self) -> np.ndarray:
        """State at :attr:`t_final`."""
        return np.asarray(self.x[:, -1], dtype=float).copy()

    def _check_times(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lo, hi = float(self.t[0]), self.t_final
        if not np.all(np.isfinite(t)) or np.any(t < lo - 1e-12) or np.any(t > hi + 1e-12):
            raise ParameterError(f"t must lie in [{lo}, {hi}] s")
        return t

    def evaluate(self, t) -> np.ndarray:
        """States at times ``t`` (s).

        Parameters
        ----------
        t : float or array_like
            Times inside ``[t[0], t_final]`` (s).

        Returns
        -------
        ndarray
            Shape ``(n_states,)`` for a scalar ``t``, ``(n_states, len(t))`` otherwise.
        """
        raise NotImplementedError

    def breakpoints(self) -> np.ndarray:
        """Times (s) where the trajectory may have a kink or a jump (default: :attr:`t`).

        Returns
        -------
        ndarray
            Increasing times (s).
        """
        return np.asarray(self.t, dtype=float)

    def dense(self, n: int = 2000, t_end: float | None = None):
        """``(t, x)`` on ``n`` uniform points plus every breakpoint, up to ``t_end``.

        Parameters
        ----------
        n : int
            Number of uniform points, in ``[2, MAX_DENSE_POINTS]``.
        t_end : float, optional
            Last time (s), default :attr:`t_final`.

        Returns
        -------
        t : ndarray
            Times (s).
        x : ndarray
            States, shape ``(n_states, len(t))``.
        """
        n = check_int(n, "n", 2, MAX_DENSE_POINTS)
        t_end = self.t_final if t_end is None else min(check_positive(t_end, "t_end"), self.t_final)
        bp = self.breakpoints()
        t = np.union1d(np.linspace(float(self.t[0]), t_end, n), bp[bp <= t_end])
        return t, self.evaluate(t)

    #: Uniform points added to :meth:`breakpoints` by :meth:`settling_time` (0: breakpoints only).
    settle_grid = 20001

    def settling_time(self, band: float) -> float:
        """Time (s) after which ``|x[0]| <= band`` holds to the end.

        Parameters
        ----------
        band : float
            Settling band of the first state (its unit), > 0.

        Returns
        -------
        float
            0 if always inside, ``nan`` if still outside at :attr:`t_final`.
        """
        band = check_positive(band, "band")
        t = self.breakpoints()
        if self.settle_grid:
            t = np.union1d(np.linspace(float(self.t[0]), self.t_final, self.settle_grid), t)
        out = np.abs(self.evaluate(t)[0]) > band
        if out[-1]:
            return float("nan")
        return float(t[np.nonzero(out)[0][-1] + 1]) if out.any() else 0.0

    # -- events
    @property
    def n_events(self) -> int:
        """Number of recorded events."""
        return len(self.events)

    def count(self, kind: str) -> int:
        """Number of events of kind ``kind``.

        Parameters
        ----------
        kind : str
            Event kind, e.g. ``"i"`` or ``"ii"`` (Part I impulses).

        Returns
        -------
        int
        """
        return sum(1 for e in self.events if getattr(e, "kind", None) == kind)

    def event_times(self, kind: str | None = None) -> np.ndarray:
        """Times (s) of the events (of one ``kind``, or all).

        Parameters
        ----------
        kind : str, optional
            Event kind (default: every event).

        Returns
        -------
        ndarray
            Event times (s) in the order of :attr:`events`.
        """
        return np.array([e.t for e in self.events if kind is None or getattr(e, "kind", None) == kind])

    # -- plotting
    def plot(self, **kwargs):
        """Plot every state over time (hands off to :func:`workbook.viz.figures.response.plot_response`).

        Parameters
        ----------
        **kwargs
            Passed to :func:`workbook.viz.figures.response.plot_response` (e.g. ``axes=``, ``label=``).

        Returns
        -------
        ResponsePlot
            The figure, the axes and the line artists.
        """
        from ..viz.figures.response import plot_response  # the plot hand-off (allowed upward import)
        return plot_response(self, **kwargs)
