"""Frequency-response identification of the nominal model, as in Part I, Sec. IV-A (Fig. 8).

The paper identifies ``x'' + 22.15 x' = 2.077e4 u`` from an FRF measured with
a random binary excitation in 0.01-50 Hz, velocity as output. Here the same
on a simulated plant:

* :func:`random_binary_signal`: a seeded random binary (telegraph) input.
* :class:`NominalModel`: the nominal model ``x'' + d x' = b u`` as a plant
  (exact ZOH step), for clean data.
* :func:`record`: excite a plant (the nominal model or the virtual axis
  :class:`~workbook.partI.LinearAxis`) through :func:`~workbook.core.simulate_sampled`.
* :func:`estimate_frf`: the H1 estimate ``P_uy / P_uu`` (Welch averaging,
  :func:`scipy.signal.csd`, :func:`scipy.signal.welch`) and the coherence.
* :func:`fit_first_order`: least squares of ``v / u = b / (s + d)`` on the FRF,
  (optionally) through the zero-order hold of the sampled loop: a linear
  (Levy) start, refined by nonlinear least squares weighted by the coherence.
* :func:`welch_averages`: how many Welch segments an estimate averages.
* :func:`friction_bias`: the damping a linear fit assigns to viscous plus
  Coulomb friction (statistical linearisation, Gaussian velocity), and
  :func:`friction_bias_sweep`: that prediction against the fits over the
  excitation level.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..core.plant import Plant
from ..core.sampled import simulate_sampled
from ..core.validate import check_finite_array, check_int, check_positive
from .plant import DampedMass
from .study_settings import load_study_settings

__all__ = ["random_binary_signal", "NominalModel", "record", "estimate_frf", "model_frf",
           "fit_first_order", "FrfFit", "frf_experiment", "welch_averages", "friction_bias", "friction_bias_sweep"]


def random_binary_signal(n: int, dt: float, amplitude: float, bit_time: float, seed: int = 0) -> np.ndarray:
    """A seeded random binary signal: ``+-amplitude``, a new random sign every ``bit_time``.

    Its power spectrum is ``amplitude^2 T_b sinc^2(f T_b)``: flat to within
    3 dB up to about ``0.44 / T_b`` (``T_b = 4 ms``: 110 Hz).

    Parameters
    ----------
    n : int
        Number of samples, >= 1.
    dt : float
        Sample time (s), > 0.
    amplitude : float
        Level (input unit), > 0.
    bit_time : float
        Duration of one bit (s), >= ``dt`` (rounded to whole samples).
    seed : int
        Seed of the numpy Generator.

    Returns
    -------
    ndarray, shape (n,)
        The input, one value per sample.
    """
    n = check_int(n, "n", 1)
    dt, amplitude = check_positive(dt, "dt"), check_positive(amplitude, "amplitude")
    bit_time = check_positive(bit_time, "bit_time")
    per = int(round(bit_time / dt))
    if per < 1:
        raise ParameterError(f"bit_time must be >= dt = {dt} s, got {bit_time}")
    rng = np.random.default_rng(seed)
    bits = rng.choice([-1.0, 1.0], size=-(-n // per))
    return amplitude * np.repeat(bits, per)[:n]


class NominalModel(Plant):
    """The nominal model ``x'' + d x' = b u`` (Sec. IV-A) with its exact ZOH step.

    Parameters
    ----------
    d : float
        Damping (1/s), > 0.
    b : float
        Input gain (mm/s^2 per N m), > 0.
    """

    state_names = ("x", "v")
    state_units = ("mm", "mm/s")
    input_name = "u"
    input_unit = "N m"

    def __init__(self, d: float, b: float):
        self.d = check_positive(d, "d")
        self.b = check_positive(b, "b")

    def rhs(self, t, x, u):
        """``[v, b u - d v]``.

        Parameters
        ----------
        t : float
            Time (s).
        x : array_like, shape (2,)
            ``[x (mm), v (mm/s)]``.
        u : float
            Input (N m).

        Returns
        -------
        ndarray, shape (2,)
        """
        return np.array([x[1], self.b * u - self.d * x[1]])

    def step(self, t, x, u, dt):
        """Exact step over ``dt`` with ``u`` held (the ZOH solution of eq. (1), scaled by ``b``).

        Parameters
        ----------
        t : float
            Time (s).
        x : array_like, shape (2,)
            State at ``t``.
        u : float
            Input held over the step (N m).
        dt : float
            Step (s).

        Returns
        -------
        ndarray, shape (2,)
        """
        return np.array(DampedMass.exact_step(float(x[0]), float(x[1]), self.b * float(u), self.d, dt))


class _Playback:
    """Controller that plays a stored input sequence (one value per sample)."""

    def __init__(self, u, dt):
        self.u, self.dt = u, dt

    def __call__(self, t, x):
        return float(self.u[min(int(round(t / self.dt)), len(self.u) - 1)])


def record(plant: Plant, u, dt: float, velocity_index: int = 1, x0=None) -> np.ndarray:
    """Apply the input sequence ``u`` to ``plant`` (sampled, ZOH) and return the sampled velocity.

    Parameters
    ----------
    plant : Plant
        E.g. :class:`NominalModel` or :class:`~workbook.partI.LinearAxis`.
    u : array_like
        Input per sample (plant input unit).
    dt : float
        Sample time (s), > 0.
    velocity_index : int
        Index of the measured velocity state (1: the motor side of the axis).
    x0 : array_like, optional
        Initial state (default: zeros, at rest).

    Returns
    -------
    ndarray, shape (len(u),)
        The velocity at the start of each sample (the output paired with ``u``).
    """
    u = check_finite_array(u, "u")
    dt = check_positive(dt, "dt")
    x0 = np.zeros(plant.n_states) if x0 is None else x0
    res = simulate_sampled(plant, _Playback(u, dt), x0, len(u) * dt, dt)
    return res.x[velocity_index, :-1].copy()


def welch_averages(n_samples: int, nperseg: int) -> int:
    """Segments a Welch estimate with 50 % overlap averages (as :func:`scipy.signal.welch` cuts them).

    Segments of ``nperseg`` samples start every ``nperseg - nperseg // 2``
    samples; a last, incomplete segment is dropped.

    Parameters
    ----------
    n_samples : int
        Samples used (after the discarded start), >= ``nperseg``.
    nperseg : int
        Samples per segment, >= 1.

    Returns
    -------
    int
        ``(n_samples - nperseg) // (nperseg - nperseg // 2) + 1``.
    """
    nperseg = check_int(nperseg, "nperseg", 1)
    n_samples = check_int(n_samples, "n_samples", nperseg)
    return (n_samples - nperseg) // (nperseg - nperseg // 2) + 1


def estimate_frf(u, y, dt: float, nperseg: int, discard: int = 0):
    """H1 estimate of the FRF from ``u`` to ``y`` with Welch averaging, and the coherence.

    ``H1(f) = P_uy(f) / P_uu(f)`` (Hann window, 50 % overlap).

    Parameters
    ----------
    u, y : array_like
        Input and output samples, same length.
    dt : float
        Sample time (s), > 0.
    nperseg : int
        Samples per Welch segment (the resolution is ``1 / (nperseg dt)``), >= 8.
    discard : int
        Leading samples dropped (start-up transient), >= 0.

    Returns
    -------
    f : ndarray
        Frequencies (Hz), from 0 to the Nyquist frequency.
    H : ndarray of complex
        The FRF (output unit per input unit).
    coherence : ndarray
        Magnitude-squared coherence (-), in [0, 1].
    """
    u, y = check_finite_array(u, "u"), check_finite_array(y, "y")
    if u.shape != y.shape or u.ndim != 1:
        raise ParameterError(f"u and y must be 1-D of the same length, got {u.shape} and {y.shape}")
    dt = check_positive(dt, "dt")
    discard = check_int(discard, "discard", 0)
    u, y = u[discard:], y[discard:]
    nperseg = check_int(nperseg, "nperseg", 8)
    if nperseg > len(u):
        raise ParameterError(f"nperseg must be <= the record length {len(u)}, got {nperseg}")
    from scipy import signal      # imported here: scipy.signal (with scipy.stats) costs about 0.8 s at start-up
    fs = 1.0 / dt
    f, Puu = signal.welch(u, fs=fs, nperseg=nperseg)
    _, Puy = signal.csd(u, y, fs=fs, nperseg=nperseg)
    _, coh = signal.coherence(u, y, fs=fs, nperseg=nperseg)
    with np.errstate(divide="ignore", invalid="ignore"):
        H = Puy / Puu
    return f, H, coh


def model_frf(f, d: float, b: float, dt: float | None = None) -> np.ndarray:
    """FRF of ``v / u = b / (s + d)``, continuous or as seen by a sampled loop (ZOH in, samples out).

    With ``dt`` the zero-order-hold equivalent
    ``b (1 - e^{-d dt}) / (d (z - e^{-d dt}))`` at ``z = e^{j 2 pi f dt}``.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    d : float
        Damping (1/s), > 0.
    b : float
        Gain (output unit per input unit, times 1/s).
    dt : float, optional
        Sample time (s); ``None``: the continuous model.

    Returns
    -------
    ndarray of complex
    """
    f = np.asarray(f, dtype=float)
    if dt is None:
        return b / (2j * np.pi * f + d)
    a = math.exp(-d * dt)
    z = np.exp(2j * np.pi * f * dt)
    return b * (1 - a) / d / (z - a)


@dataclass(frozen=True)
class FrfFit:
    """A least-squares fit of ``b / (s + d)`` to an FRF.

    Attributes
    ----------
    d : float
        Identified damping (1/s).
    b : float
        Identified gain (output unit per input unit per s, e.g. mm/s^2 per N m).
    band : tuple of float
        Frequency band of the fit (Hz).
    n_points : int
        Number of FRF points used.
    rms_log_error : float
        RMS of ``|log(H_model / H)|`` over the band (-).
    sampled : bool
        True if the fit used the ZOH model of :func:`model_frf`.
    """

    d: float
    b: float
    band: tuple
    n_points: int
    rms_log_error: float
    sampled: bool


def fit_first_order(f, H, band=(0.1, 50.0), coherence=None, dt: float | None = None) -> FrfFit:
    """Least-squares fit of ``v / u = b / (s + d)`` (the nominal model of Sec. IV-A) to an FRF.

    Start: Levy's linear least squares of ``j w H = b - d H`` (real and
    imaginary parts). Refinement: :func:`scipy.optimize.least_squares` on the
    complex log error ``log(H_model / H)`` (relative magnitude and phase
    errors alike), each point weighted by ``sqrt(coherence)``.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    H : array_like of complex
        FRF estimate at ``f``.
    band : tuple of float
        ``(f_lo, f_hi)`` in Hz, ``0 < f_lo < f_hi``: points used.
    coherence : array_like, optional
        Coherence at ``f`` (weights); default all ones.
    dt : float, optional
        Sample time (s): fit the ZOH model of :func:`model_frf` (right for
        sampled data); ``None``: the continuous model.

    Returns
    -------
    FrfFit
    """
    f = check_finite_array(f, "f")
    H = np.asarray(H, dtype=complex)
    if H.shape != f.shape:
        raise ParameterError(f"H must have the shape of f {f.shape}, got {H.shape}")
    lo, hi = (check_positive(v, "band") for v in band)
    if lo >= hi:
        raise ParameterError(f"band must be (f_lo, f_hi) with f_lo < f_hi, got {band}")
    coh = np.ones_like(f) if coherence is None else check_finite_array(coherence, "coherence", shape=f.shape)
    sel = (f >= lo) & (f <= hi) & np.isfinite(H) & (np.abs(H) > 0)
    if sel.sum() < 3:
        raise ParameterError(f"band {band} Hz holds fewer than 3 FRF points")
    fs, Hs, ws = f[sel], H[sel], np.sqrt(np.clip(coh[sel], 1e-6, 1.0))
    jw = 2j * np.pi * fs
    A = np.vstack([np.r_[np.ones_like(fs), np.zeros_like(fs)], np.r_[-Hs.real, -Hs.imag]]).T
    rhs = np.r_[(jw * Hs).real, (jw * Hs).imag]
    W = np.r_[ws, ws] / np.abs(np.r_[Hs, Hs])
    b0, d0 = np.linalg.lstsq(A * W[:, None], rhs * W, rcond=None)[0]
    d0, b0 = max(d0, 1e-3), max(abs(b0), 1e-12)

    def resid(p):
        r = np.log(model_frf(fs, math.exp(p[0]), math.exp(p[1]), dt) / Hs)
        return np.r_[r.real * ws, r.imag * ws]

    from scipy.optimize import least_squares     # imported here: not needed to import the module
    sol = least_squares(resid, [math.log(d0), math.log(b0)], method="lm")
    d, b = math.exp(sol.x[0]), math.exp(sol.x[1])
    err = np.log(model_frf(fs, d, b, dt) / Hs)
    return FrfFit(d=d, b=b, band=(lo, hi), n_points=int(sel.sum()),
                  rms_log_error=float(np.sqrt(np.mean(np.abs(err) ** 2))), sampled=dt is not None)


def frf_experiment(plant: Plant, amplitude: float, settings=None, dt: float = 5e-4, seed: int | None = None,
                   velocity_index: int = 1) -> dict:
    """One identification experiment: excite, record, estimate the FRF, fit the nominal model.

    Record length, Welch segment, discarded start, bit time, band and seed
    come from the ``partI_studies`` set (``frf_*``).

    Parameters
    ----------
    plant : Plant
        :class:`NominalModel` or :class:`~workbook.partI.LinearAxis` (at rest at the start).
    amplitude : float
        Level of the random binary input (N m), > 0.
    settings : ParameterSet, optional
        Default :func:`~workbook.partI.study_settings.load_study_settings`.
    dt : float
        Sample time (s), > 0 (the axis: 500 us).
    seed : int, optional
        Seed of the input (default ``frf_seed``).
    velocity_index : int
        Measured velocity state (1: motor side).

    Returns
    -------
    dict
        ``u``, ``y`` (the records), ``f`` (Hz), ``H`` ((mm/s)/(N m)), ``coherence``,
        ``fit`` (:class:`FrfFit` of the ZOH model), ``sigma_v`` (RMS of ``y`` after
        the discarded start, mm/s) and ``averages`` (Welch segments averaged,
        :func:`welch_averages`).
    """
    s = settings or load_study_settings()
    dt = check_positive(dt, "dt")
    n = int(round(s.value("frf_record") / dt))
    u = random_binary_signal(n, dt, amplitude, s.value("frf_bit_time"),
                             int(s.value("frf_seed")) if seed is None else seed)
    y = record(plant, u, dt, velocity_index)
    nperseg, skip = int(round(s.value("frf_segment") / dt)), int(round(s.value("frf_discard") / dt))
    f, H, coh = estimate_frf(u, y, dt, nperseg, discard=skip)
    fit = fit_first_order(f, H, tuple(s.value("frf_band")), coh, dt)
    return {"u": u, "y": y, "f": f, "H": H, "coherence": coh, "fit": fit,
            "sigma_v": float(np.sqrt(np.mean(y[skip:] ** 2))), "averages": welch_averages(n - skip, nperseg)}


def friction_bias(d: float, coulomb: float, sigma_v):
    """Damping that a linear fit assigns to ``d v + a_c sign(v)`` for a Gaussian velocity of RMS ``sigma_v``.

    Statistical linearisation: the best linear stand-in for ``a_c sign(v)``
    is ``E[a_c sign(v) v] / E[v^2] = a_c sqrt(2 / pi) / sigma_v``, so
    ``d_eq = d + a_c sqrt(2 / pi) / sigma_v``. It assumes an ideal sign (no
    regularisation: ``sigma_v`` well above the friction's regularisation
    velocity) and a Gaussian velocity.

    Parameters
    ----------
    d : float
        Viscous damping (1/s), >= 0.
    coulomb : float
        Coulomb level ``a_c`` (mm/s^2 per unit mass), >= 0.
    sigma_v : float or ndarray
        RMS velocity (mm/s), > 0.

    Returns
    -------
    float or ndarray
        ``d_eq`` (1/s).
    """
    d = check_positive(d, "d", allow_zero=True)
    coulomb = check_positive(coulomb, "coulomb", allow_zero=True)
    sv = np.asarray(sigma_v, dtype=float)
    if not np.all(sv > 0):
        raise ParameterError(f"sigma_v must be > 0 (mm/s), got {sigma_v}")
    out = d + coulomb * math.sqrt(2 / math.pi) / sv
    return float(out) if out.ndim == 0 else out


def friction_bias_sweep(make_plant, d: float, coulomb: float, amplitudes, settings=None, dt: float = 5e-4) -> list:
    """Identified damping against :func:`friction_bias` over the excitation level.

    Parameters
    ----------
    make_plant : callable
        ``make_plant() -> Plant`` (at rest), e.g. the virtual axis without backlash.
    d : float
        Its viscous damping (1/s), >= 0.
    coulomb : float
        Its Coulomb level (mm/s^2), >= 0.
    amplitudes : sequence of float
        Levels of the random binary input (N m), each > 0.
    settings : ParameterSet, optional
        Default :func:`~workbook.partI.study_settings.load_study_settings`.
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    list of dict
        Per amplitude: ``u0 (N m)``, ``rms v (mm/s)``, ``d fit (1/s)``, ``d_eq (1/s)``,
        ``fit / d_eq`` (-) and ``kurtosis of v`` (-; 3 for a Gaussian velocity).
    """
    s = settings or load_study_settings()
    skip = int(round(s.value("frf_discard") / check_positive(dt, "dt")))
    rows = []
    for amp in amplitudes:
        e = frf_experiment(make_plant(), check_positive(amp, "amplitudes"), s, dt)
        y = e["y"][skip:]
        d_eq = friction_bias(d, coulomb, e["sigma_v"])
        rows.append({"u0 (N m)": float(amp), "rms v (mm/s)": e["sigma_v"], "d fit (1/s)": e["fit"].d,
                     "d_eq (1/s)": d_eq, "fit / d_eq": e["fit"].d / d_eq,
                     "kurtosis of v": float(np.mean(y ** 4) / np.mean(y ** 2) ** 2)})
    return rows
