"""The crossing and stop detectors of the sampled law on a mass at rest under sensor noise (Part I, Sec. V).

Open loop (the impulses are not applied), so that the false-trigger rate can
be predicted exactly and compared with a seeded simulation:

* :func:`detector_test`: the law behind a :class:`~workbook.partI.noise.MeasuredController`,
  fed the state of a mass at rest; every impulse it decides is false.
* :func:`predicted_detector_rate`: the expected number of false control-(i)
  detections per sample for independent Gaussian noise on position and
  velocity sensor: the flip rate of the latched sign of the position
  (:func:`flip_rate`, a renewal closed form for the hysteresis band and the
  debounce) times the probability that the (filtered)
  velocity noise exceeds the velocity dead band (:func:`filtered_noise_std`).
"""
from __future__ import annotations

import math

from ..core.errors import ParameterError, ParameterTypeError
from ..core.roots import bracketed_root
from ..core.validate import check_int, check_positive
from .controller import SampledImpulseController
from .ideal import ImpulseLaw
from .noise import MeasuredController

__all__ = ["flip_rate", "filtered_noise_std", "predicted_detector_rate", "detector_test", "noise_threshold"]


# --------------------------------------------------------------------------

def flip_rate(q_high: float, q_low: float, debounce: int = 1) -> float:
    """Expected flips per sample of the latched sign for i.i.d. samples (a renewal closed form).

    Each sample is above the band with probability ``q_high``, below with
    ``q_low``, inside otherwise; a sign counts once it has held ``debounce``
    samples; the latch flips when a counted sign differs from it.

    After a flip the latch waits for a run of ``m = debounce`` samples on the
    other side, and that run starts afresh (the last ``m`` samples were all on
    the latched side). The mean number of samples until the first run of ``m``
    successes of probability ``q`` is ``E(q) = sum_{j=1..m} q^{-j}``; the latch
    alternates, so by the renewal-reward theorem the rate is
    ``2 / (E(q_high) + E(q_low))`` (for ``m = 1``: ``2 q_high q_low / (q_high + q_low)``).
    Every term is positive, so the value is accurate to rounding wherever it is
    representable; it is computed in logarithms, so tiny probabilities give a
    tiny rate, never an overflow. (The stationary distribution of the Markov
    chain over (latch, run class, run length) gives the same number; the tests
    check it against that chain and against seeded runs of the detector.)

    Parameters
    ----------
    q_high, q_low : float
        Probabilities (-), >= 0, ``q_high + q_low <= 1``.
    debounce : int
        Samples a sign must hold, >= 1.

    Returns
    -------
    float
        Flips per sample in the stationary regime (0 if one side is never reached).
    """
    qh = check_positive(q_high, "q_high", allow_zero=True)
    ql = check_positive(q_low, "q_low", allow_zero=True)
    m = check_int(debounce, "debounce", 1)
    if qh + ql > 1 + 1e-12:
        raise ParameterError(f"q_high + q_low must be <= 1, got {qh + ql}")
    if qh == 0 or ql == 0:
        return 0.0
    log_h, log_l = _log_mean_run_wait(qh, m), _log_mean_run_wait(ql, m)
    big, small = max(log_h, log_l), min(log_h, log_l)
    return 2.0 * math.exp(-big) / (1.0 + math.exp(small - big))


def _log_mean_run_wait(q: float, m: int) -> float:
    """``log E``, ``E = sum_{j=1..m} q^{-j} = q^{-m} sum_{i<m} q^i``: mean samples until ``m`` successes in a row."""
    return -m * math.log(q) + math.log(math.fsum(q ** i for i in range(m)))


def filtered_noise_std(sigma: float, tau_filter: float, dt: float) -> float:
    """Stationary standard deviation of white noise through the first-order filter of :class:`MeasuredController`.

    ``v_f = a v_f + (1 - a) n`` gives ``var = sigma^2 (1 - a) / (1 + a)``, ``a = e^{-dt / tau}``.

    Parameters
    ----------
    sigma : float
        Noise standard deviation (its unit), >= 0.
    tau_filter : float
        Filter time constant (s), >= 0 (0: no filter).
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    float
        The filtered standard deviation (same unit).
    """
    sigma = check_positive(sigma, "sigma", allow_zero=True)
    tau = check_positive(tau_filter, "tau_filter", allow_zero=True)
    dt = check_positive(dt, "dt")
    if tau == 0:
        return sigma
    a = math.exp(-dt / tau)
    return sigma * math.sqrt((1 - a) / (1 + a))


def predicted_detector_rate(sigma_x: float, sigma_v: float, v_deadband: float, dt: float,
                            x_true: float = 0.0, hysteresis: float = 0.0, debounce: int = 1,
                            tau_filter: float = 0.0) -> float:
    """Expected false control-(i) detections per sample of a mass at rest, independent sensor noise.

    A detection needs a flip of the latched sign (:func:`flip_rate` with
    ``q_high = P(x + n_x > h)``, ``q_low = P(x + n_x < -h)``) and
    ``|v_f| > v_deadband`` (probability ``2 Phi(-v_deadband / sigma_f)``,
    :func:`filtered_noise_std`); the two noises are independent.

    Parameters
    ----------
    sigma_x : float
        Position noise (m), > 0.
    sigma_v : float
        Velocity-sensor noise (m/s), >= 0.
    v_deadband : float
        Velocity dead band of control (i) (m/s), >= 0.
    dt : float
        Sample time (s), > 0.
    x_true : float
        Rest position (m).
    hysteresis : float
        Band half-width (m), >= 0.
    debounce : int
        Debounce samples, >= 1.
    tau_filter : float
        Velocity filter time constant (s), >= 0.

    Returns
    -------
    float
        Expected detections per sample (-).
    """
    from scipy.special import ndtr      # imported here: scipy.special costs about 0.15 s at a notebook's start
    sx = check_positive(sigma_x, "sigma_x")
    h = check_positive(hysteresis, "hysteresis", allow_zero=True)
    vdb = check_positive(v_deadband, "v_deadband", allow_zero=True)
    qh = float(ndtr((float(x_true) - h) / sx))
    ql = float(ndtr((-float(x_true) - h) / sx))
    sf = filtered_noise_std(sigma_v, tau_filter, dt)
    p_v = (1.0 if vdb == 0 else 0.0) if sf == 0 else 2.0 * float(ndtr(-vdb / sf))
    return flip_rate(qh, ql, debounce) * p_v


def detector_test(law: ImpulseLaw, dt: float, n: int, sigma_x: float, sigma_v: float = 0.0, seed: int = 0,
                  x_true: float = 0.0, **remedies) -> dict:
    """Run the detectors open loop on a mass at rest at ``x_true`` (the impulses are not applied).

    Parameters
    ----------
    law : ImpulseLaw
        The law (its ``max_impulses`` is lifted to ``n`` here).
    dt : float
        Sample time (s), > 0.
    n : int
        Number of samples, >= 1.
    sigma_x, sigma_v : float
        Noise on position (m) and velocity sensor (m/s), >= 0.
    seed : int
        Seed of the noise.
    x_true : float
        Rest position (m).
    **remedies
        ``hysteresis``, ``debounce``, ``tau_filter``, ``velocity`` of :class:`MeasuredController`.

    Returns
    -------
    dict
        ``{"(i)": count, "(ii)": count, "per sample (i)": rate}``; every one is false (the mass is at rest).
    """
    if not isinstance(law, ImpulseLaw):
        raise ParameterTypeError(f"law must be an ImpulseLaw, got {type(law).__name__}")
    n = check_int(n, "n", 1)
    law = ImpulseLaw(law.alpha, law.beta, law.v_stop, law.x_deadband, law.v_deadband, max_impulses=n + 1)
    ctrl = MeasuredController(SampledImpulseController(law, dt), sigma_x, sigma_v, seed, **remedies)
    state = (float(x_true), 0.0)
    for k in range(n):
        ctrl(k * ctrl.dt, state)
    n_i = sum(1 for e in ctrl.events if e.kind == "i")
    return {"(i)": n_i, "(ii)": len(ctrl.events) - n_i, "per sample (i)": n_i / n}


def noise_threshold(rate_per_s: float, v_deadband: float, dt: float, velocity_ratio: float | None = None,
                    x_true: float = 0.0, **remedies) -> float:
    """Position noise (m) at which a mass at rest sees ``rate_per_s`` false control-(i) detections per second.

    The velocity sensor's noise is tied to the position noise,
    ``sigma_v = velocity_ratio sigma_x`` (default ``sqrt(2) / dt``: as large as
    the noise of a backward difference, but independent of the position noise).

    Parameters
    ----------
    rate_per_s : float
        Acceptable false detections per second, > 0.
    v_deadband : float
        Velocity dead band of control (i) (m/s), > 0.
    dt : float
        Sample time (s), > 0.
    velocity_ratio : float, optional
        ``sigma_v / sigma_x`` (1/s), > 0.
    x_true : float
        Rest position (m).
    **remedies
        ``hysteresis``, ``debounce``, ``tau_filter`` of :func:`predicted_detector_rate`.

    Returns
    -------
    float
        The threshold ``sigma_x`` (m), from :func:`predicted_detector_rate` by root finding.
    """
    rate = check_positive(rate_per_s, "rate_per_s")
    dt = check_positive(dt, "dt")
    check_positive(v_deadband, "v_deadband")
    k = math.sqrt(2.0) / dt if velocity_ratio is None else check_positive(velocity_ratio, "velocity_ratio")

    def excess(log_s):
        s = math.exp(log_s)
        return predicted_detector_rate(s, k * s, v_deadband, dt, x_true, **remedies) / dt - rate

    what = (f"noise threshold (sigma_x between 1e-15 and 1 m) for rate_per_s = {rate:g}, v_deadband = "
            f"{v_deadband:g} m/s, dt = {dt:g} s" + "".join(f", {k_} = {v!r}" for k_, v in remedies.items()))
    return math.exp(bracketed_root(excess, math.log(1e-15), math.log(1.0), what=what, xtol=1e-10))
