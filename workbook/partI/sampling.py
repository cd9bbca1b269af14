"""Sampling rate and amplitude limit: sweeps of the sampled law on the numerical example (Part I, Sec. III, V).

* :func:`sampling_sweep`: impulse count and settling time against the
  sampling rate for the weight factors of Fig. 6, each row with an
  independent prediction: the number of control-(i) impulses of the chain of
  crossings from the exact first crossing (the hybrid simulator
  :func:`~workbook.partI.simulate_ideal`) and the mean jump ratio of
  :func:`~workbook.partI.pulses.mean_orbit_ratio`, and the settling time
  from the exact free motion into the band.
* :func:`crossing_experiment`: one zero crossing of control (i) with a
  pulse under an amplitude limit, to check the closed forms of :mod:`workbook.partI.pulses`.
* :func:`amplitude_sweep`: the same law with its impulses modulated into
  equal-area pulses under an amplitude limit (:class:`~workbook.partI.pulses.PulseModulator`).
"""
from __future__ import annotations

import math

import numpy as np

from ..core.sampled import simulate_sampled
from ..core.validate import check_finite_array, check_positive, check_range, check_sequence
from .controller import SampledImpulseController
from .example import NumericalExample, numerical_example
from .ideal import simulate_ideal
from .ideal import ImpulseLaw
from .plant import DampedMass
from .pulses import PulseModulator, mean_orbit_ratio, pulse_heights

__all__ = ["first_crossing", "predicted_chain_length", "predicted_control_norm", "predicted_settling_time",
           "sampling_sweep", "amplitude_sweep", "run_metrics", "crossing_experiment",
           "pulse_width_table", "orbit_ratio_table"]


def first_crossing(ex: NumericalExample, alpha: float) -> tuple[float, float, float]:
    """Time (s), velocity (m/s) and damping (1/s) at the first zero crossing, from the exact hybrid law.

    Parameters
    ----------
    ex : NumericalExample
        The example (plant, initial state, laws).
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).

    Returns
    -------
    t, v, D : float
        Crossing time (s), velocity just before the crossing (m/s), damping there (1/s).
    """
    ideal = simulate_ideal(ex.plant, ex.law(alpha, "ideal"), ex.x0, ex.t_final)
    first = next(e for e in ideal.events if e.kind == "i")
    return first.t, first.v_before, float(ex.plant.damping(first.t))


def predicted_chain_length(v_cross: float, alpha: float, D: float, dt: float, v_deadband: float) -> int:
    """Number of control-(i) impulses until the crossing velocity falls to the dead band.

    Each crossing multiplies ``|v|`` by ``|rho|``, the mean jump ratio of
    :func:`~workbook.partI.pulses.mean_orbit_ratio` (eq. (12) with the
    detection delay of sampling); impulses stop once ``|v| <= v_deadband``:
    ``n = ceil(ln(v_deadband / |v_cross|) / ln |rho|)``.

    Parameters
    ----------
    v_cross : float
        Velocity at the first crossing (m/s), non-zero.
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    D : float
        Damping during the chain (1/s), > 0.
    dt : float
        Sample time (s), > 0.
    v_deadband : float
        Velocity dead band of control (i) (m/s), > 0.

    Returns
    -------
    int
        The predicted number of impulses of control (i) (0 if ``|v_cross| <= v_deadband``).
    """
    v = abs(float(check_finite_array(v_cross, "v_cross")))
    v_deadband = check_positive(v_deadband, "v_deadband")
    if v <= v_deadband:
        return 0
    rho = abs(mean_orbit_ratio(alpha, D, dt))
    return math.ceil(math.log(v_deadband / v) / math.log(rho))


def predicted_control_norm(v_cross: float, alpha: float, D: float, dt: float) -> float:
    """Total impulse area (m/s) of the chain of crossings of control (i): a geometric series.

    Each crossing reverses the velocity on the free-motion lines with the
    mean ratio ``rho`` (:func:`~workbook.partI.pulses.mean_orbit_ratio`, negative),
    so its impulse has area ``(1 + |rho|) |v_n|`` and ``|v_{n+1}| = |rho| |v_n|``:
    ``sum = (1 + |rho|) |v_cross| / (1 - |rho|)``. For the ideal law
    (``rho = 1 - 2 alpha``, eq. (12)) that is ``alpha / (1 - alpha) |v_cross|``.

    Parameters
    ----------
    v_cross : float
        Velocity at the first crossing (m/s).
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    D : float
        Damping (1/s), > 0.
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    float
        The predicted ``int |u| dt`` of control (i) (m/s), the dead band neglected.
    """
    v = abs(float(check_finite_array(v_cross, "v_cross")))
    rho = abs(mean_orbit_ratio(alpha, D, dt))
    return (1.0 + rho) * v / (1.0 - rho)


def predicted_settling_time(ex: NumericalExample, alpha: float, dt: float, n_grid: int = 200001) -> float:
    """First sample time at which the exact free motion is inside the settling band.

    A prediction of the sampled law's settling time when the chain of
    crossings stays inside the band (``|v_cross| dt`` below the band).

    Parameters
    ----------
    ex : NumericalExample
        The example.
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    dt : float
        Sample time (s), > 0.
    n_grid : int
        Points of the grid on which the exact trajectory is evaluated.

    Returns
    -------
    float
        The time (s), rounded up to a sample.
    """
    dt = check_positive(dt, "dt")
    ideal = simulate_ideal(ex.plant, ex.law(alpha, "ideal"), ex.x0, ex.t_final)
    t_c = next(e.t for e in ideal.events if e.kind == "i")
    t = np.linspace(0.0, t_c, n_grid)
    inside = np.nonzero(np.abs(ideal.evaluate(t)[0]) <= ex.settle_band)[0]
    return math.ceil(t[inside[0]] / dt - 1e-9) * dt


def run_metrics(res, band: float) -> dict:
    """Impulse counts, settling time, final error and input norm of one sampled run.

    Parameters
    ----------
    res : SampledResult
        A run of the sampled law.
    band : float
        Settling band (m), > 0.

    Returns
    -------
    dict
        ``impulses``, ``control (i)``, ``control (ii)``, ``settling time (s)``,
        ``final |x| (m)``, ``int |u| dt (m/s)``.
    """
    band = check_positive(band, "band")
    return {"impulses": res.n_events, "control (i)": res.count("i"), "control (ii)": res.count("ii"),
            "settling time (s)": res.settling_time(band), "final |x| (m)": abs(float(res.x[0, -1])),
            "int |u| dt (m/s)": float(np.sum(np.abs(res.u)) * res.dt)}


def sampling_sweep(rates, ex: NumericalExample | None = None, alphas=None) -> list[dict]:
    """Run the sampled law (one-sample pulses) at several sampling rates for each weight factor.

    Parameters
    ----------
    rates : sequence of float
        Sampling rates (Hz), > 0.
    ex : NumericalExample, optional
        Default :func:`~workbook.partI.numerical_example` (Fig. 6 set-up).
    alphas : sequence of float, optional
        Weight factors (default: the example's, 0.9 and 0.6).

    Returns
    -------
    list of dict
        One row per ``(alpha, rate)``: :func:`run_metrics` plus ``alpha``,
        ``rate (Hz)``, ``predicted (i)`` (:func:`predicted_chain_length`),
        ``predicted int |u| dt (m/s)`` (:func:`predicted_control_norm`),
        ``predicted settling (s)`` (:func:`predicted_settling_time`) and
        ``prediction valid`` (``|v_cross| dt`` below the band).
    """
    ex = ex or numerical_example()
    alphas = ex.alphas if alphas is None else tuple(check_range(a, "alphas", 0.5, 1.0)
                                                    for a in check_sequence(alphas, "alphas", example="[0.9]"))
    rates = [check_positive(r, "rates") for r in check_sequence(rates, "rates", example="[1000.0]")]
    rows = []
    for a in alphas:
        _, v_c, D_c = first_crossing(ex, a)
        for rate in rates:
            dt = 1.0 / rate
            ctrl = SampledImpulseController(ex.law(a, "sampled"), dt)
            res = simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, dt)
            row = {"alpha": a, "rate (Hz)": rate, **run_metrics(res, ex.settle_band)}
            row["predicted (i)"] = predicted_chain_length(v_c, a, D_c, dt, ex.v_deadband)
            row["predicted int |u| dt (m/s)"] = predicted_control_norm(v_c, a, D_c, dt)
            row["predicted settling (s)"] = predicted_settling_time(ex, a, dt)
            row["prediction valid"] = abs(v_c) * dt < ex.settle_band
            rows.append(row)
    return rows


def amplitude_sweep(u_maxes, alpha: float, ex: NumericalExample | None = None, holdoff: float = 0.0,
                    shape: str = "saturate") -> list[dict]:
    """Run the sampled law with its impulses modulated under several amplitude limits.

    Parameters
    ----------
    u_maxes : sequence of float or None
        Amplitude limits (m/s^2); ``None`` stands for no limit (one-sample pulses).
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    ex : NumericalExample, optional
        Default :func:`~workbook.partI.numerical_example`.
    holdoff : float
        Detector hold-off after each pulse (s), >= 0.
    shape : {"saturate", "uniform"}
        Pulse shape.

    Returns
    -------
    list of dict
        One row per limit: :func:`run_metrics` plus ``u_max (m/s^2)``,
        ``first pulse train (samples)`` and ``max |u| (m/s^2)``.
    """
    ex = ex or numerical_example()
    rows = []
    for u_max in check_sequence(u_maxes, "u_maxes", example="[None, 2e4]"):
        mod = PulseModulator(SampledImpulseController(ex.law(alpha, "sampled"), ex.dt), u_max=u_max,
                             shape=shape, holdoff=holdoff)
        res = simulate_sampled(ex.plant, mod, ex.x0, ex.t_final, ex.dt)
        nz = np.nonzero(res.u)[0]
        first = 0
        if nz.size:
            gaps = np.nonzero(np.diff(nz) > 1)[0]
            first = int(gaps[0] + 1) if gaps.size else int(nz.size)
        rows.append({"u_max (m/s^2)": math.inf if u_max is None else float(u_max),
                     **run_metrics(res, ex.settle_band), "first pulse train (samples)": first,
                     "max |u| (m/s^2)": float(np.max(np.abs(res.u)))})
    return rows


def crossing_experiment(alpha: float, D: float, dt: float, v_cross: float = 10.0, phase: float = 0.5,
                        u_max: float | None = None, shape: str = "saturate") -> dict:
    """Simulate one zero crossing of control (i) with the sampled law and an amplitude limit.

    The free motion starts one sample before the crossing, chosen so that the
    crossing happens ``phase * dt`` s before the sample that detects it, at
    velocity ``v_cross``. The sampled law (:class:`SampledImpulseController`,
    control (ii) switched off by a large position dead band) issues its impulse
    through a :class:`PulseModulator`; the run ends one sample after the pulse.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    D : float
        Constant damping (1/s), > 0.
    dt : float
        Sample time (s), > 0.
    v_cross : float
        Velocity at the crossing (m/s), > 0.
    phase : float
        Detection delay in samples, in (0, 1).
    u_max : float, optional
        Amplitude limit (m/s^2), > 0; ``None``: a one-sample pulse.
    shape : {"saturate", "uniform"}
        Pulse shape.

    Returns
    -------
    dict
        ``n_samples`` (pulse length), ``width`` (s), ``v_start`` and ``x_start``
        (state when the pulse starts), ``v_end`` and ``x_end`` (one sample after
        it, m/s and m), ``velocity_ratio`` (``v_end / v_start``), ``advance``
        (``x_end - x_start``, m), ``orbit_ratio`` (``(v_end + D x_end) / v_cross``),
        ``delay`` (s) and ``heights`` (the pulse, m/s^2).
    """
    alpha = check_range(alpha, "alpha", 0.5, 1.0)
    D, dt, v_cross = check_positive(D, "D"), check_positive(dt, "dt"), check_positive(v_cross, "v_cross")
    phase = check_range(phase, "phase", 0.0, 1.0)
    t_c = (1.0 - phase) * dt                              # crossing time after the first sample
    x0 = -v_cross * math.expm1(D * t_c) / D               # free motion from (x0, v0) crosses at t_c
    v0 = v_cross * math.exp(D * t_c)
    law = ImpulseLaw(alpha, 1.0, v_stop=1e-9, x_deadband=1e9, v_deadband=0.0)
    mod = PulseModulator(SampledImpulseController(law, dt), u_max=u_max, shape=shape)
    n = len(pulse_heights(-2.0 * alpha * v_cross, dt, u_max, shape)) + 2
    res = simulate_sampled(DampedMass(D), mod, [x0, v0], n * dt, dt)
    heights = np.array([u for _, u in mod.pulses])
    k0, k1 = 1, 1 + len(heights)
    xs, vs = res.x[0], res.x[1]
    return {"n_samples": len(heights), "width": len(heights) * dt, "v_start": vs[k0], "x_start": xs[k0],
            "v_end": vs[k1], "x_end": xs[k1], "velocity_ratio": vs[k1] / vs[k0],
            "advance": xs[k1] - xs[k0], "orbit_ratio": (vs[k1] + D * xs[k1]) / v_cross,
            "delay": phase * dt, "heights": heights}


def pulse_width_table(alpha: float, Ds, widths, dt: float, v_cross: float = 10.0) -> list[dict]:
    """One simulated crossing per ``(D, width)`` next to the closed forms of :mod:`workbook.partI.pulses`.

    Each pulse is uniform over ``round(width / dt)`` samples (``u_max`` chosen
    for that), detected half a sample after the crossing.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    Ds : sequence of float
        Dampings (1/s), > 0.
    widths : sequence of float
        Pulse widths (s), >= ``dt``.
    dt : float
        Sample time (s), > 0.
    v_cross : float
        Crossing velocity (m/s), > 0.

    Returns
    -------
    list of dict
        ``D``, ``width (s)``, ``samples``; simulated ``ratio sim``, ``advance sim (m)``,
        ``orbit sim``; closed forms ``ratio exact``, ``ratio first``, ``advance exact (m)``,
        ``advance first (m)``, ``orbit exact`` (:func:`~workbook.partI.pulses.orbit_ratio`).
    """
    from .pulses import orbit_ratio, position_advance, velocity_ratio_pulse
    dt = check_positive(dt, "dt")
    rows = []
    widths = check_sequence(widths, "widths", example="[1e-4, 5e-4]")
    for D in check_sequence(Ds, "Ds", example="[20.0, 35.0]"):
        for w in widths:
            n = max(1, int(round(check_positive(w, "widths") / dt)))
            r = crossing_experiment(alpha, D, dt, v_cross, 0.5, 2 * alpha * v_cross / (n * dt), "uniform")
            width = r["n_samples"] * dt
            rows.append({"D": float(D), "width (s)": width, "samples": r["n_samples"],
                         "ratio sim": r["velocity_ratio"], "ratio exact": velocity_ratio_pulse(alpha, D, width),
                         "ratio first": velocity_ratio_pulse(alpha, D, width, "first"),
                         "advance sim (m)": r["advance"],
                         "advance exact (m)": position_advance(alpha, D, width, r["v_start"]),
                         "advance first (m)": position_advance(alpha, D, width, r["v_start"], "first"),
                         "orbit sim": r["orbit_ratio"], "orbit exact": orbit_ratio(alpha, D, r["delay"])})
    return rows


def orbit_ratio_table(alpha: float, Ds, rates, phases=(0.1, 0.5, 0.9), v_cross: float = 10.0) -> list[dict]:
    """Jump ratio on the free-motion lines against the sampling rate: simulation and closed forms.

    Parameters
    ----------
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    Ds : sequence of float
        Dampings (1/s), > 0.
    rates : sequence of float
        Sampling rates (Hz), > 0.
    phases : sequence of float
        Detection delays in samples, each in (0, 1).
    v_cross : float
        Crossing velocity (m/s), > 0.

    Returns
    -------
    list of dict
        ``D``, ``rate (Hz)``, ``phase``, ``orbit sim`` (one-sample pulse),
        ``orbit exact`` (:func:`~workbook.partI.pulses.orbit_ratio` at that delay),
        ``orbit mean`` (:func:`~workbook.partI.pulses.mean_orbit_ratio`).
    """
    from .pulses import orbit_ratio
    rows = []
    rates, phases = (check_sequence(rates, "rates", example="[1000.0]"),
                     check_sequence(phases, "phases", example="(0.5,)"))
    for D in check_sequence(Ds, "Ds", example="[20.0, 35.0]"):
        for rate in rates:
            dt = 1.0 / check_positive(rate, "rates")
            for ph in phases:
                r = crossing_experiment(alpha, D, dt, v_cross, ph)
                rows.append({"D": float(D), "rate (Hz)": float(rate), "phase": float(ph),
                             "orbit sim": r["orbit_ratio"], "orbit exact": orbit_ratio(alpha, D, ph * dt),
                             "orbit mean": mean_orbit_ratio(alpha, D, dt)})
    return rows
