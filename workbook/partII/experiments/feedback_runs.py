"""The pulse correction of :mod:`~workbook.partII.experiments.feedback` on the virtual testbed.

A corrected run is the LP profile on a drawn plant
(:class:`~workbook.partII.experiments.testbed.RunPlant`, friction at the state, jittered
hold), then the loop :class:`~workbook.partII.experiments.feedback.PulseLoop` at the
5 ms loop rate: its pulses are more input samples, the state carried over.
The same run without correction gives the open-loop error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.validate import check_finite_array, check_int, check_positive
from .feedback import PulseFeedback, PulseLoop
from ..params import TwoMassParameters
from ..exact.timestepping import residual_vibration
from ..exact.stickslip import simulate_stickslip
from .testbed import ENCODER_RESOLUTION, RunPlant, Variation, draw_run

__all__ = ["CorrectedRun", "corrected_run", "FeedbackStudy", "feedback_experiments"]


def _idle(rp: RunPlant, x, i: int, n: int):
    """States after ``n`` samples of zero input: one simulation while mass 1 stays stuck.

    The friction level is constant while ``theta1`` does not move, so one
    call over the summed hold times is exact; if mass 1 moves, the chunk is
    redone sample by sample (friction at the state, as in :class:`RunPlant`).
    """
    h = rp.lengths[i:i + n]
    pl, _ = rp.plant_at(float(x[0]))
    sim = simulate_stickslip(pl, [0.0], float(h.sum()), x0=x)
    if x[2] == 0.0 and all(ev.kind == "stick" for ev in sim.events) and sim.final_state[0] == x[0]:
        return sim.evaluate(np.cumsum(h)), h
    xs = np.empty((4, n))
    for j in range(n):
        x = rp.step(x, 0.0, i + j)[0]
        xs[:, j] = x
    return xs, h


@dataclass
class CorrectedRun:
    """One virtual experiment: the profile, then open loop or the pulse correction.

    Attributes
    ----------
    t : ndarray
        Nominal loop times (s) of the corrected run, ``k T``.
    x : ndarray, shape (4, len(t))
        True states of the corrected run.
    u : ndarray
        Input of every loop sample (N m), profile then correction.
    n_profile : int
        Samples of the profile.
    open_error, final_error : float
        ``theta1 - x_f`` (rad) at the end without and with the correction.
    pulses : list of (t_s, n_samples, amplitude_Nm, measured_error_rad)
    status : str
        ``"in band"``, ``"budget used"``, ``"below resolution"``, ``"waiting"``
        (time ran out) or ``"correcting"``.
    t_done : float
        Time after the profile (s) at which the loop last decided (done or gave up).
    effort : float
        ``int |u| dt`` of the correction (N m s).
    effort_profile : float
        ``int |u| dt`` of the profile (N m s).
    residual_open, residual : float
        Vibration amplitude left at the end (rad), ``sqrt(2 E / k)`` of the
        energy ``E`` relative to mass 1, without and with the correction.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    n_profile: int
    open_error: float
    final_error: float
    pulses: list
    status: str
    t_done: float
    effort: float
    effort_profile: float
    residual_open: float
    residual: float


def _residual(params, x) -> float:
    return residual_vibration(params.plant(), np.asarray(x) - np.array([x[0], x[0], 0.0, 0.0]))


def _tail(rp, x, i0, n, loop=None):
    """Closed (``loop``) or open (``None``) loop from sample ``i0`` for ``n`` samples."""
    xs, us, hs, i, t_done = np.empty((4, n)), np.zeros(n), np.empty(n), 0, 0.0
    while i < n:
        idle = loop is None or (loop.status in ("in band", "budget used", "below resolution")
                                and x[2] == 0.0)
        if idle:
            m = min(20, n - i)
            xs[:, i:i + m], hs[i:i + m] = _idle(rp, x, i0 + i, m)
            if loop is not None:       # let the loop see the chunk's last readings
                loop.idle(xs[:, i + m - 2] if m > 1 else x, xs[:, i + m - 1], m)
            x, i = xs[:, i + m - 1], i + m
            continue
        before = loop.status
        us[i] = loop.update(x, (i0 + i) * rp.T)
        if loop.status != before and loop.status != "correcting":
            t_done = i * rp.T
        x, hs[i], _ = rp.step(x, us[i], i0 + i)
        xs[:, i] = x
        i += 1
    return xs, us, hs, t_done


def corrected_run(params: TwoMassParameters, u, T: float, draw, feedback: PulseFeedback | None = None,
                  variation: Variation | None = None, t_open: float = 1.0) -> CorrectedRun:
    """The profile on the plant of ``draw``, then (a) nothing, (b) the pulse correction.

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m), one value per loop sample.
    T : float
        Loop sampling time (s).
    draw : RunDraw
        The realised plant (:func:`~workbook.partII.experiments.testbed.draw_run`).
    feedback : PulseFeedback, optional
        Default :class:`PulseFeedback`.
    variation : Variation, optional
        Only its quanta are used.
    t_open : float
        Open-loop time after the profile (s) for :attr:`CorrectedRun.open_error`.

    Returns
    -------
    CorrectedRun
    """
    fb = PulseFeedback() if feedback is None else feedback
    if not isinstance(fb, PulseFeedback):
        raise ParameterTypeError(f"feedback must be a PulseFeedback, got {type(fb).__name__}")
    if (u := check_finite_array(u, "u")).ndim != 1 or len(u) == 0:
        raise ParameterError("u must be a non-empty 1-D sequence of input samples (N m)")
    rp = RunPlant(params, draw, T, variation)
    x, xs = np.zeros(4), [np.zeros(4)]
    for i, uk in enumerate(u):
        x = rp.step(x, float(uk), i)[0]
        xs.append(x)
    x_tf = x.copy()
    n_open = int(round(check_positive(t_open, "t_open") / T))
    xo = _tail(rp, x_tf, len(u), n_open)[0]
    loop = PulseLoop(fb, params, T, params.x_f)
    n_fb = int(round(fb.t_max / T))
    xc, uc, hc, t_done = _tail(rp, x_tf, len(u), n_fb, loop)
    X = np.column_stack([np.array(xs).T, xc])
    return CorrectedRun(t=T * np.arange(X.shape[1]), x=X, u=np.r_[u, uc], n_profile=len(u),
                        open_error=float(xo[0, -1] - params.x_f), final_error=float(xc[0, -1] - params.x_f),
                        pulses=loop.pulses, status=loop.status,
                        t_done=t_done if loop.status != "waiting" else fb.t_max,
                        effort=float(np.sum(np.abs(uc) * hc)), effort_profile=float(np.sum(np.abs(u)) * T),
                        residual_open=_residual(params, xo[:, -1]), residual=_residual(params, xc[:, -1]))


@dataclass
class FeedbackStudy:
    """The pulse correction on the seeded virtual testbed.

    Attributes
    ----------
    runs : list of CorrectedRun
    feedback : PulseFeedback
    seed : int
    """

    runs: list
    feedback: PulseFeedback
    seed: int

    @property
    def open_errors(self) -> np.ndarray:
        """Open-loop steady-state errors (rad)."""
        return np.array([r.open_error for r in self.runs])

    @property
    def final_errors(self) -> np.ndarray:
        """Corrected steady-state errors (rad)."""
        return np.array([r.final_error for r in self.runs])

    def summary(self) -> dict:
        """Spreads (max - min, rad), their ratio, pulses, extra time (s), effort (N m s), residual (rad), statuses.

        The closed-loop spread is set by the band, not by the open loop: a run
        ends *in band* when its encoder reading (floored to the resolution
        ``q``, :data:`~workbook.partII.experiments.testbed.ENCODER_RESOLUTION`)
        is within ``band`` of the target, so its true error lies in
        ``[-band, band + q)``. If every run ends in band,
        ``closed_spread < 2 band + q`` and the spread ratio is

        ``spread_ratio = closed_spread / open_spread = c * 2 band / open_spread``,
        ``c = closed_spread / (2 band) < 1 + q / (2 band)``,

        ``c`` being how much of the band the runs fill. The open-loop spread
        divided by twice the band, ``open_spread / (2 band)``, is therefore
        about the *reduction factor* ``1 / spread_ratio`` (up to ``c``), not the
        ratio itself.

        Returns
        -------
        dict
            ``open_spread``, ``closed_spread`` (rad), ``spread_ratio``;
            ``band`` (rad), ``band_ratio = 2 band / open_spread``,
            ``band_fill = closed_spread / (2 band)`` (the ``c`` above),
            ``spread_bound = (2 band + q) / open_spread`` (valid when
            ``all_in_band``), ``all_in_band``; ``pulses_mean``, ``pulses_max``,
            ``t_done_mean``, ``t_done_max`` (s), ``effort_mean``,
            ``effort_profile`` (N m s), ``within_band`` (fraction of runs with
            ``|error| <= band``), ``residual_open_mean``, ``residual_mean``
            (rad) and ``statuses`` (count per status).
        """
        eo, ec = self.open_errors, self.final_errors
        band, po = self.feedback.band, float(np.ptp(eo))
        return {"open_spread": po, "closed_spread": float(np.ptp(ec)),
                "spread_ratio": float(np.ptp(ec) / po) if po > 0 else math.nan,
                "band": band, "band_ratio": 2 * band / po if po > 0 else math.nan,
                "band_fill": float(np.ptp(ec) / (2 * band)),
                "spread_bound": (2 * band + ENCODER_RESOLUTION) / po if po > 0 else math.nan,
                "all_in_band": all(r.status == "in band" for r in self.runs),
                "pulses_mean": float(np.mean([len(r.pulses) for r in self.runs])),
                "pulses_max": int(max(len(r.pulses) for r in self.runs)),
                "t_done_mean": float(np.mean([r.t_done for r in self.runs])),
                "t_done_max": float(max(r.t_done for r in self.runs)),
                "effort_mean": float(np.mean([r.effort for r in self.runs])),
                "effort_profile": float(self.runs[0].effort_profile),
                "within_band": float(np.mean(np.abs(ec) <= self.feedback.band)),
                "residual_open_mean": float(np.mean([r.residual_open for r in self.runs])),
                "residual_mean": float(np.mean([r.residual for r in self.runs])),
                "statuses": {s: sum(r.status == s for r in self.runs) for s in sorted({r.status for r in self.runs})}}


def feedback_experiments(params: TwoMassParameters, u, T: float, n_runs: int = 25, seed: int = 0,
                         feedback: PulseFeedback | None = None, variation: Variation | None = None,
                         progress=None) -> FeedbackStudy:
    """:func:`corrected_run` on ``n_runs`` seeded virtual plants (the same as the open-loop testbed's).

    Parameters
    ----------
    params : TwoMassParameters
    u : array_like
        Profile (N m) at the loop's sampling time.
    T : float
        Loop sampling time (s).
    n_runs : int
        Number of runs.
    seed : int
        Seed of the testbed (run ``i`` uses ``[seed, i]``; one stiffness for all runs,
        :func:`~workbook.partII.experiments.testbed.shared_stiffness`).
    feedback : PulseFeedback, optional
    variation : Variation, optional
        Default :class:`~workbook.partII.experiments.testbed.Variation`.
    progress : callable, optional
        ``progress(done, total, run)`` after every run.

    Returns
    -------
    FeedbackStudy
    """
    if progress is not None and not callable(progress):
        raise ParameterTypeError(f"progress must be callable, got {type(progress).__name__}")
    var = Variation() if variation is None else variation
    fb = PulseFeedback() if feedback is None else feedback
    n_runs = check_int(n_runs, "n_runs", 1)
    runs = []
    for i in range(n_runs):
        runs.append(corrected_run(params, u, T, draw_run(var, seed, i), fb, var))
        if progress is not None:
            progress(i + 1, n_runs, runs[-1])
    return FeedbackStudy(runs, fb, seed)
