"""Exact stick-slip simulation of the two-mass system with friction (Part II, eq. (1)-(2)).

The plant (:class:`workbook.partII.exact.plant.TwoMassFriction`) has the states::

    x = (theta1, theta2, omega1, omega2)     rad, rad, rad/s, rad/s

and the input ``u`` (N m) on mass 1, where friction acts too.
:func:`simulate_stickslip` integrates it exactly for a piecewise-constant
input: the motion is split into modes

* ``SLIP_POS`` (+1): ``omega1 > 0``, friction ``+fc``: linear, eq. (1) with ``u - fc``;
* ``SLIP_NEG`` (-1): ``omega1 < 0``, friction ``-fc``: linear, eq. (1) with ``u + fc``;
* ``STICK`` (0): ``omega1 = 0``, mass 1 held while ``|u_sum| <= fs`` (eq. (2)): mass 2 oscillates;

each advanced in closed form (:mod:`workbook.partII.exact.modal`: the modal
decomposition of each mode, computed once per plant). Events (``omega1``
reaching zero, breakaway when ``|u_sum|`` exceeds ``fs``) are bracketed on a
sub-grid of 1/16 period and located with Brent's method on the closed-form
scalar function to machine precision (:mod:`workbook.partII.exact.crossing`); a
mode starting at an event does not re-detect it. The result keeps every
segment, so the state at any time is available exactly
(:meth:`StickSlipResult.evaluate`): a :class:`StickSlipResult` keeps every
segment of constant mode and input (its start state, mode and input) and
every mode change (:class:`Event`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError, SimulationError
from ...core.result import TimeResponse
from ...core.validate import check_finite_array, check_int, check_positive, check_size
from .crossing import PER_PERIOD, first_crossing, n_sub, segment_minimum
from .flows import flows
from .friction import MODE_NAMES, SLIP_NEG, SLIP_POS, STICK

__all__ = ["Event", "StickSlipResult", "simulate_stickslip"]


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



def _breakaway_kind(mode: int) -> str:
    """Event kind of a breakaway into slip ``mode``."""
    return "breakaway+" if mode == SLIP_POS else "breakaway-"


class _Run:
    """Segments, events and samples of one simulation, collected in time order."""

    def __init__(self, plant, x):
        self.plant, self.pf = plant, flows(plant)
        self.segs: list = []
        self.events: list[Event] = []
        self.t_samples, self.x_samples = [0.0], [x.copy()]

    def segment(self, t0, t1, mode, u, x):
        self.segs.append((t0, t1, mode, u, x.copy()))

    def event(self, t, kind, x, s):
        self.events.append(Event(t, kind, x.copy(), s))

    def result(self, u, T, t_final) -> StickSlipResult:
        t0, t1, m, us, xs = zip(*self.segs)
        return StickSlipResult(
            plant=self.plant, seg_t0=np.array(t0), seg_t1=np.array(t1), seg_mode=np.array(m, dtype=int),
            seg_u=np.array(us), seg_x0=np.array(xs).T, events=self.events,
            t_samples=np.array(self.t_samples), x_samples=np.array(self.x_samples).T,
            u=u.copy(), T=T, t_final=float(t_final))


def _next_event(run, mode, x, uk, h):
    """``(tau, new mode, state at h)``: the first event within ``h`` s, ``tau = None`` if none."""
    pf, p = run.pf, run.plant
    flow, b = pf.by_mode[mode], p.friction.drive(mode, uk)
    xs = flow.grid(x, b, h, n_sub(h, pf.period))
    if mode != STICK:   # omega1 reaches 0: g = mode omega1, dg/dt = mode (A x + B b)[2]
        rg, rdg = pf.slip_rows[mode]
        return first_crossing(flow, x, b, h, xs, (rg, 0.0), (rdg, mode * b * pf.inv_J1)), None, xs[:, -1]
    # stuck: u_sum reaches the upper break-away level (g1 = upper - u_sum) or the lower one
    # (g2 = u_sum - lower), eq. (2)
    (lower, upper), r, dr = p.friction.breakaway_levels, pf.r_usum, pf.r_dusum_stick
    neg_r, neg_dr = pf.stick_rows_neg
    c1 = first_crossing(flow, x, b, h, xs, (neg_r, upper - uk), (neg_dr, 0.0))
    c2 = first_crossing(flow, x, b, h, xs, (r, uk - lower), (dr, 0.0))
    cands = [(c, s) for c, s in ((c1, SLIP_POS), (c2, SLIP_NEG)) if c is not None]
    tau, new = min(cands) if cands else (None, None)
    return tau, new, xs[:, -1]


def _switch(run, mode, new, t, x_ev, uk) -> int:
    """Record the event at ``t`` (state ``x_ev``, updated) and return the new mode."""
    p = run.plant
    if mode == STICK:
        run.event(t, _breakaway_kind(new), x_ev, p.u_sum(x_ev, uk))
        return new
    x_ev[2] = 0.0  # omega1 = 0 exactly at the event
    s = p.u_sum(x_ev, uk)
    after = p.friction.at_stop(mode, s)
    if after == STICK:
        run.event(t, "stick", x_ev, s)
    elif after == -mode:
        run.event(t, "reversal+" if mode < 0 else "reversal-", x_ev, s)
    return after  # the same mode: numerically grazing, keep slipping


def _hold(run, mode, x, t, te, uk, max_events):
    """Advance over one hold interval ``[t, te]`` with input ``uk``; ``(mode, x)`` at ``te``."""
    p = run.plant
    if mode == STICK:                                  # breakaway at an input change
        s = p.u_sum(x, uk)
        mode = p.friction.breakaway(s)
        if mode != STICK:
            run.event(t, _breakaway_kind(mode), x, s)
    while te - t > 0:
        tau, new, x_end = _next_event(run, mode, x, uk, te - t)
        if tau is None:
            run.segment(t, te, mode, uk, x)
            return mode, x_end
        x_ev = run.pf.by_mode[mode].states(x, p.friction.drive(mode, uk), tau)
        if tau > 0:
            run.segment(t, t + tau, mode, uk, x)
        t = t + tau
        mode = _switch(run, mode, new, t, x_ev, uk)
        x = x_ev
        if len(run.events) > max_events:
            raise SimulationError(f"more than max_events={max_events} mode changes: "
                                  "the motion chatters (check fs >= fc and the input)")
    return mode, x


def _hold_intervals(u, T, t_final, u_after):
    """Start times, end times and inputs of the hold intervals; the checked ``t_final``."""
    t_prof = len(u) * T
    t_final = t_prof if t_final is None else check_positive(t_final, "t_final")
    if t_final < t_prof * (1 - 1e-12):
        raise ParameterError(f"t_final must be >= len(u) * T = {t_prof} s, got {t_final}")
    starts = list(T * np.arange(len(u)))   # the samples, then the tail with u_after
    values = [float(v) for v in u]
    if t_final > t_prof * (1 + 1e-12):
        starts.append(t_prof)
        values.append(float(u_after))
    return starts, starts[1:] + [t_final], values, t_final


#: Largest number of bracketing grid points (:func:`~workbook.partII.exact.crossing.n_sub`) of one
#: simulation, summed over its hold intervals: about 20 000 s of the shipped plant, 64 MB in one interval.
MAX_GRID = 2_000_000


def simulate_stickslip(plant, u, T: float, x0=None, t_final: float | None = None,
                       u_after: float = 0.0, max_events: int = 100000) -> StickSlipResult:
    """Exact event-driven simulation of eq. (1)-(2) for a piecewise-constant input.

    Parameters
    ----------
    plant : TwoMassFriction
    u : array_like
        Input samples (N m); sample ``i`` is held on ``[i T, (i+1) T)``.
    T : float
        Hold time of each sample (s), ``> 0``.
    x0 : array_like, optional
        Initial state ``(theta1, theta2, omega1, omega2)`` (rad, rad, rad/s,
        rad/s); default rest at 0.
    t_final : float, optional
        End time (s), ``>= len(u) T``; default ``len(u) T``. After the last
        sample the input is ``u_after``.
    u_after : float
        Input after the profile (N m), default 0.
    max_events : int
        Safety bound on the number of mode changes.

    Returns
    -------
    StickSlipResult

    Raises
    ------
    ParameterError
        For a bad argument, or a simulation whose bracketing grid would exceed
        :data:`MAX_GRID` points (too long a ``t_final`` or too many samples).
    SimulationError
        If the state becomes non-finite or the motion chatters beyond ``max_events``.
    """
    if not hasattr(plant, "affine") or not hasattr(plant, "friction"):
        raise ParameterTypeError(f"plant must be a TwoMassFriction, got {type(plant).__name__}")
    T = check_positive(T, "T")
    u = check_finite_array(u, "u")
    if u.ndim != 1 or len(u) == 0:
        raise ParameterError("u must be a non-empty 1-D sequence of input samples (N m)")
    x = plant.check_state(np.zeros(4) if x0 is None else x0).copy()
    max_events = check_int(max_events, "max_events", 1)
    u_after = check_finite_array(u_after, "u_after", shape=())
    t_end = len(u) * T if t_final is None else check_positive(t_final, "t_final")
    per = flows(plant).period / PER_PERIOD             # the bracketing grid: its size is the memory and time
    check_size(len(u) * max(1.0, math.ceil(T / per)) + max(0.0, t_end - len(u) * T) / per,
               f"simulate_stickslip(len(u) = {len(u)}, T = {T:g} s, t_final = {t_end:g} s)", MAX_GRID,
               bytes_each=32.0, what="grid points")
    starts, ends, values, t_final = _hold_intervals(u, T, t_final, u_after)
    run = _Run(plant, x)
    mode = plant.mode_of(x, values[0])
    if mode != STICK and x[2] == 0.0:
        run.event(0.0, _breakaway_kind(mode), x, plant.u_sum(x, values[0]))
    for ts, te, uk in zip(starts, ends, values):
        with np.errstate(over="ignore", invalid="ignore"):
            mode, x = _hold(run, mode, x, ts, te, uk, max_events)
        if not np.all(np.isfinite(x)):
            raise SimulationError(f"the state became non-finite at t = {te:.6g} s (input {uk:.3g} N m, "
                                  f"hold {T:.3g} s): inputs or times far outside the plant's range")
        run.t_samples.append(te)
        run.x_samples.append(x.copy())
    return run.result(u, T, t_final)
