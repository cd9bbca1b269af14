"""Exact stick-slip simulation of the two-mass system with friction (Part II, eq. (1)-(2)).

The plant (:class:`workbook.partII.plant.TwoMassFriction`) has the states::

    x = (theta1, theta2, omega1, omega2)     rad, rad, rad/s, rad/s

and the input ``u`` (N m) on mass 1, where friction acts too.
:func:`simulate_stickslip` integrates it exactly for a piecewise-constant
input: the motion is split into modes

* ``SLIP_POS`` (+1): ``omega1 > 0``, friction ``+fc``: linear, eq. (1) with ``u - fc``;
* ``SLIP_NEG`` (-1): ``omega1 < 0``, friction ``-fc``: linear, eq. (1) with ``u + fc``;
* ``STICK`` (0): ``omega1 = 0``, mass 1 held while ``|u_sum| <= fs`` (eq. (2)): mass 2 oscillates;

each advanced in closed form (:mod:`workbook.partII.modal`: the modal
decomposition of each mode, computed once per plant). Events (``omega1``
reaching zero, breakaway when ``|u_sum|`` exceeds ``fs``) are bracketed on a
sub-grid of 1/16 period and located with Brent's method on the closed-form
scalar function to machine precision (:mod:`workbook.partII.crossing`); a
mode starting at an event does not re-detect it. The result keeps every
segment, so the state at any time is available exactly
(:meth:`StickSlipResult.evaluate`; the result classes live in
:mod:`workbook.partII.segments` and are re-exported here).
"""
from __future__ import annotations

import numpy as np

from ..core.validate import check_finite_array, check_positive
from ..core.errors import ParameterError, ParameterTypeError, SimulationError
from .crossing import first_crossing, n_sub
from .flows import flows
from .friction import SLIP_NEG, SLIP_POS, STICK
from .segments import Event, StickSlipResult

__all__ = ["Event", "StickSlipResult", "simulate_stickslip"]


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
    """
    if not hasattr(plant, "affine") or not hasattr(plant, "friction"):
        raise ParameterTypeError(f"plant must be a TwoMassFriction, got {type(plant).__name__}")
    T = check_positive(T, "T")
    u = check_finite_array(u, "u")
    if u.ndim != 1 or len(u) == 0:
        raise ParameterError("u must be a non-empty 1-D sequence of input samples (N m)")
    x = plant.check_state(np.zeros(4) if x0 is None else x0).copy()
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
