"""Result of the exact stick-slip simulation (Part II, eq. (1)-(2)): segments and events.

A :class:`StickSlipResult` keeps every segment of constant mode and input
(its start state, mode and input), so the state at any time is available
exactly from the closed-form flows (:mod:`workbook.partII.modal`);
:func:`workbook.partII.stickslip.simulate_stickslip` produces it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..core.result import TimeResponse
from .crossing import segment_minimum
from .flows import flows
from .friction import MODE_NAMES, SLIP_POS, STICK

__all__ = ["Event", "StickSlipResult"]


@dataclass(frozen=True)
class Event:
    """A mode change of the stick-slip simulation.

    Attributes
    ----------
    t : float
        Time (s).
    kind : str
        ``"stick"``, ``"breakaway+"``, ``"breakaway-"``, ``"reversal+"`` or ``"reversal-"``
        (``+``/``-``: direction of the new slip).
    x : ndarray
        State at the event (after it), shape ``(4,)``.
    u_sum : float
        Net torque on mass 1 without friction at the event (N m).
    """

    t: float
    kind: str
    x: np.ndarray
    u_sum: float


@dataclass
class StickSlipResult(TimeResponse):
    """Exact stick-slip trajectory: segments of constant mode and input.

    Attributes
    ----------
    plant : TwoMassFriction
    seg_t0, seg_t1 : ndarray
        Start and end times (s) of the segments.
    seg_mode : ndarray of int
        Mode of each segment (``SLIP_POS``, ``SLIP_NEG``, ``STICK``).
    seg_u : ndarray
        Input (N m) held over each segment.
    seg_x0 : ndarray, shape (4, n_seg)
        State at the start of each segment.
    events : list of Event
        Every mode change, in time order.
    t_samples : ndarray
        Input sample instants and the final time (s).
    x_samples : ndarray, shape (4, len(t_samples))
        Exact states at ``t_samples``.
    u : ndarray
        The input samples that were applied (N m), one per ``T``.
    T : float
        Hold time of each input sample (s).
    t_final : float
        End of the simulation (s).
    """

    plant: object
    seg_t0: np.ndarray
    seg_t1: np.ndarray
    seg_mode: np.ndarray
    seg_u: np.ndarray
    seg_x0: np.ndarray
    events: list
    t_samples: np.ndarray
    x_samples: np.ndarray
    u: np.ndarray
    T: float
    t_final: float

    @property
    def t(self) -> np.ndarray:
        """Input sample instants and the final time (s) (:attr:`t_samples`)."""
        return self.t_samples

    @property
    def x(self) -> np.ndarray:
        """Exact states at :attr:`t` (:attr:`x_samples`), shape ``(4, len(t))``."""
        return self.x_samples

    def breakpoints(self) -> np.ndarray:
        """Segment start times: input changes and mode changes.

        Returns
        -------
        ndarray
            Start time of every segment (s).
        """
        return np.asarray(self.seg_t0, dtype=float)

    @property
    def mode_history(self) -> list[tuple[float, float, str]]:
        """Merged ``(t_start, t_end, mode_name)`` intervals, in time order."""
        out = []
        for t0, t1, m in zip(self.seg_t0, self.seg_t1, self.seg_mode):
            name = MODE_NAMES[int(m)]
            if out and out[-1][2] == name and abs(out[-1][1] - t0) <= 1e-15 * max(1.0, t0):
                out[-1] = (out[-1][0], float(t1), name)
            else:
                out.append((float(t0), float(t1), name))
        return out

    def intervals(self, mode: int) -> list[tuple[float, float]]:
        """Intervals spent in one mode.

        Parameters
        ----------
        mode : int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.

        Returns
        -------
        list of (float, float)
            ``(t_start, t_end)`` (s), merged across input changes.
        """
        name = MODE_NAMES[mode]
        return [(a, b) for a, b, m in self.mode_history if m == name]

    def stuck_intervals(self, min_duration: float = 0.0) -> list[tuple[float, float]]:
        """Intervals where mass 1 sticks.

        Parameters
        ----------
        min_duration : float
            Shortest interval kept (s).

        Returns
        -------
        list of (float, float)
            ``(t_start, t_end)`` (s).
        """
        return [(a, b) for a, b in self.intervals(STICK) if b - a >= min_duration]

    def mode_at(self, t) -> np.ndarray:
        """Mode at given times.

        Parameters
        ----------
        t : float or array_like
            Times inside ``[0, t_final]`` (s).

        Returns
        -------
        int or ndarray of int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK`` at each time.
        """
        i = self._segment_index(t)
        return self.seg_mode[i]

    def _segment_index(self, t):
        t = np.asarray(t, dtype=float)
        if np.any(t < self.seg_t0[0] - 1e-12) or np.any(t > self.t_final + 1e-12):
            raise ParameterError(f"t must lie in [{self.seg_t0[0]}, {self.t_final}] s")
        return np.clip(np.searchsorted(self.seg_t0, t, side="right") - 1, 0, len(self.seg_t0) - 1)

    def drives(self) -> np.ndarray:
        """Drive of each segment: the torque on mass 1 besides spring and damping.

        Returns
        -------
        ndarray
            ``u - mode fc`` when slipping, 0 when stuck (N m), one per segment.
        """
        return self.plant.friction.drive(self.seg_mode, self.seg_u)

    def evaluate(self, t) -> np.ndarray:
        """Exact states at times ``t`` (s).

        Parameters
        ----------
        t : float or array_like
            Times inside ``[0, t_final]`` (s).

        Returns
        -------
        ndarray
            Shape ``(4,)`` for a scalar ``t``, ``(4, n)`` for an array.
        """
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self._segment_index(t)
        tau = np.maximum(t - self.seg_t0[idx], 0.0)
        out = np.empty((4, len(t)))
        pf, b = flows(self.plant), self.drives()
        for m in (SLIP_POS, STICK):                  # one flow for both slip directions
            sel = (self.seg_mode[idx] != STICK) == (m != STICK)
            if sel.any():
                i = idx[sel]
                out[:, sel] = pf.by_mode[m].states(self.seg_x0[:, i], b[i], tau[sel])
        return out[:, 0] if scalar else out

    def min_velocity1(self, t0: float = 0.0, t1: float | None = None) -> tuple[float, float]:
        """Minimum of ``omega1`` over ``[t0, t1]`` (exact, between samples too).

        Parameters
        ----------
        t0, t1 : float
            Time window (s); ``t1`` defaults to :attr:`t_final`.

        Returns
        -------
        tuple (float, float)
            ``(omega1_min rad/s, time s)``. Each segment is sampled on a grid
            of 1/16 period; every grid cell whose minimum can lie below the
            grid minimum (a bound on ``|d^2 omega1/dt^2|``) is refined by
            Brent's method on the exact ``d omega1/dt``.
        """
        t1 = self.t_final if t1 is None else t1
        lo, hi = np.maximum(self.seg_t0, t0), np.minimum(self.seg_t1, t1)
        keep = np.flatnonzero(hi >= lo)
        if len(keep) == 0:
            return (math.inf, t0)
        st = self.seg_t0[keep]
        return segment_minimum(flows(self.plant), self.seg_x0[:, keep], self.drives()[keep],
                               self.seg_mode[keep], lo[keep] - st, hi[keep] - st, st)

    def energy_balance(self) -> np.ndarray:
        """Residual of the energy balance at every segment end (J).

        ``E(t) - E(0) - W_input + W_friction`` with the input work
        ``sum u * delta theta1`` and the friction work ``sum fc |delta theta1|``
        (both exact for a piecewise-constant input with no damping). Zero up
        to rounding if the simulation is right; the damping work, if damping
        is on, is not included.

        Returns
        -------
        ndarray
            One residual (J) per segment.
        """
        p = self.plant
        x_end = np.column_stack([self.seg_x0[:, 1:], self.final_state[:, None]])
        dth = x_end[0] - self.seg_x0[0]
        w_in = np.cumsum(self.seg_u * dth)
        w_fr = np.cumsum(np.abs(p.friction.sliding_torque(self.seg_mode) * dth))
        return p.energy(x_end) - p.energy(self.seg_x0[:, 0]) - w_in + w_fr
