"""Sensor noise on the zero-crossing and stop detection of the sampled law, and remedies (Part I, Sec. V).

The paper's outlook: "the impact of sensor noise should be analyzed while
been related to the used zero-crossing detection". Here:

* :class:`MeasuredController`: the measurement chain in front of a sampled
  impulse controller: seeded Gaussian noise on the position (and on a
  velocity sensor, or the velocity by backward difference of the noisy
  position), a first-order velocity filter (optionally with the applied
  input fed forward), and a hysteresis band with debounce on the sign of the
  position. Together with the hold-off of :class:`~workbook.partI.pulses.PulseModulator`
  these are the remedies. It records the true states, so that every impulse
  can be classified as genuine or false (:meth:`MeasuredController.classify`).
* The detector at rest, open loop, with its exact false-trigger rate, is in
  :mod:`workbook.partI.detection`.
* :func:`noise_sweep`: closed-loop runs of the numerical example under noise.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import ParameterTypeError
from ..core.sampled import simulate_sampled
from ..core.validate import check_choice, check_int, check_positive
from .controller import SampledImpulseController
from .ideal import ImpulseLaw
from .pulses import PulseModulator

__all__ = ["MeasuredController", "make_controller", "noise_sweep", "remedy_costs"]

_VELOCITY = ("sensor", "difference")


def _law_of(ctrl) -> ImpulseLaw:
    while not isinstance(ctrl, SampledImpulseController):
        ctrl = ctrl.inner
    return ctrl.law


class MeasuredController:
    """A sampled impulse controller behind a noisy, filtered measurement.

    Per sample: ``x_m = x + n_x``; ``v_m = v + n_v`` (``velocity="sensor"``) or
    ``(x_m - x_m,prev) / dt`` (``"difference"``); the velocity filter
    ``v_f = a v_p + (1 - a) v_m`` with ``a = e^{-dt / tau}`` and ``v_p`` the last
    estimate (plus ``dt (u - D_ff v_f)`` with ``feedforward``); the position
    passed to the law is ``x_m`` only once ``|x_m| > hysteresis`` has held with
    the same sign for ``debounce`` samples, else 0. The law compares the sign
    with the last non-zero one, so the band works as a Schmitt trigger (and,
    for control (ii), as an extra position dead band).

    Parameters
    ----------
    inner : SampledImpulseController or PulseModulator
        The law (possibly with pulse modulation and hold-off).
    sigma_x : float
        Standard deviation of the position noise (m), >= 0.
    sigma_v : float
        Standard deviation of the velocity-sensor noise (m/s), >= 0.
    seed : int
        Seed of the numpy Generator of the noise.
    velocity : {"sensor", "difference"}
        Where the velocity comes from.
    tau_filter : float
        Time constant of the velocity filter (s), >= 0 (0: no filter).
    feedforward : bool
        Predict the filter state with the applied input (a simple observer).
    D_ff : float
        Damping used in that prediction (1/s), >= 0.
    hysteresis : float
        Half-width of the band around ``x = 0`` (m), >= 0.
    debounce : int
        Samples the sign must hold before it counts, >= 1.
    """

    def __init__(self, inner, sigma_x: float = 0.0, sigma_v: float = 0.0, seed: int = 0,
                 velocity: str = "sensor", tau_filter: float = 0.0, feedforward: bool = False,
                 D_ff: float = 0.0, hysteresis: float = 0.0, debounce: int = 1):
        if not isinstance(inner, (SampledImpulseController, PulseModulator)):
            raise ParameterTypeError("inner must be a SampledImpulseController or a PulseModulator, "
                                     f"got {type(inner).__name__}")
        check_choice(velocity, _VELOCITY, "velocity")
        self.inner, self.dt, self.velocity, self.seed = inner, inner.dt, velocity, check_int(seed, "seed", 0)
        self.sigma_x = check_positive(sigma_x, "sigma_x", allow_zero=True)
        self.sigma_v = check_positive(sigma_v, "sigma_v", allow_zero=True)
        self.tau_filter = check_positive(tau_filter, "tau_filter", allow_zero=True)
        self.feedforward = bool(feedforward)
        self.D_ff = check_positive(D_ff, "D_ff", allow_zero=True)
        self.hysteresis = check_positive(hysteresis, "hysteresis", allow_zero=True)
        self.debounce = check_int(debounce, "debounce", 1)
        self.reset()

    def reset(self) -> None:
        """Restart the noise generator, the filter, the debounce counter and the records."""
        if hasattr(self.inner, "reset"):
            self.inner.reset()
        self._rng = np.random.default_rng(self.seed)
        self._x_prev = None
        self._v_est = None
        self._u_prev = 0.0
        self._run_sign, self._run = 0, 0
        self.true_states: list[tuple[float, float]] = []

    @property
    def events(self) -> list:
        """The impulses decided by the inner law."""
        return self.inner.events

    @property
    def termination(self) -> str:
        """The inner law's termination reason."""
        return self.inner.termination

    def _velocity(self, x_m: float, v: float) -> float:
        dt = self.dt
        if self.velocity == "sensor" or self._x_prev is None:
            v_m = v + (self.sigma_v * self._rng.standard_normal() if self.sigma_v else 0.0)
        else:
            v_m = (x_m - self._x_prev) / dt
        if not self.tau_filter or self._v_est is None:
            return v_m
        pred = self._v_est + (dt * (self._u_prev - self.D_ff * self._v_est) if self.feedforward else 0.0)
        a = math.exp(-dt / self.tau_filter)
        return a * pred + (1.0 - a) * v_m

    def _position(self, x_m: float) -> float:
        s = 1 if x_m > self.hysteresis else -1 if x_m < -self.hysteresis else 0
        self._run = self._run + 1 if s == self._run_sign else 1
        self._run_sign = s
        return x_m if s and self._run >= self.debounce else 0.0

    def __call__(self, t: float, state) -> float:
        """Input for the sample at ``t`` (s), from the true state ``[x, v]`` seen through the sensor."""
        x, v = float(state[0]), float(state[1])
        self.true_states.append((x, v))
        x_m = x + (self.sigma_x * self._rng.standard_normal() if self.sigma_x else 0.0)
        v_f = self._velocity(x_m, v)
        self._x_prev, self._v_est = x_m, v_f
        u = self.inner(t, (self._position(x_m), v_f))
        self._u_prev = u
        return u

    def velocity_noise_std(self) -> float:
        """Standard deviation of the noise of the velocity estimate (m/s), stationary, filter included.

        ``sigma_v`` for a sensor, ``sqrt(2) sigma_x / dt`` for the backward difference;
        the first-order filter multiplies it by ``sqrt((1 - a) / (1 + a))`` (no feed-forward).

        Returns
        -------
        float
        """
        s = self.sigma_v if self.velocity == "sensor" else math.sqrt(2.0) * self.sigma_x / self.dt
        if self.tau_filter:
            a = math.exp(-self.dt / self.tau_filter)
            s *= math.sqrt((1 - a) / (1 + a))
        return s

    def classify(self, window: int = 2) -> dict:
        """Count genuine and false impulses against the recorded true states.

        An impulse of control (i) at sample ``k`` is genuine if the true
        position changed sign within the ``L`` samples before it, with
        ``L = window + (debounce - 1) + ceil(hysteresis / (|v_k| dt))``; one of
        control (ii) if the true velocity is at most the law's ``v_stop`` plus three
        standard deviations of the velocity estimate's noise (a stop detected a
        little early is not a false trigger), or changed sign within
        ``window + 3 tau_filter / dt`` samples. All others are false.

        Parameters
        ----------
        window : int
            Detection latency allowed without remedies (samples), >= 1.

        Returns
        -------
        dict
            ``{"genuine (i)", "false (i)", "genuine (ii)", "false (ii)"}``: counts.
        """
        window = check_int(window, "window", 1)
        xs = np.array([s[0] for s in self.true_states])
        vs = np.array([s[1] for s in self.true_states])
        law = _law_of(self.inner)
        v_lim = law.v_stop + 3.0 * self.velocity_noise_std()
        out = {"genuine (i)": 0, "false (i)": 0, "genuine (ii)": 0, "false (ii)": 0}
        for e in self.events:
            k = int(round(e.t / self.dt))
            if e.kind == "i":
                extra = math.ceil(self.hysteresis / max(abs(vs[k]) * self.dt, 1e-300)) if self.hysteresis else 0
                L = min(k, window + self.debounce - 1 + min(extra, 10 ** 6))
                ok = bool(np.any(np.sign(xs[k - L:k + 1]) * np.sign(xs[k]) < 0))
            else:
                L = min(k, window + int(math.ceil(3 * self.tau_filter / self.dt)))
                ok = abs(vs[k]) <= v_lim or bool(np.any(np.sign(vs[k - L:k + 1]) * np.sign(vs[k]) < 0))
            out[("genuine " if ok else "false ") + f"({e.kind})"] += 1
        return out


# --------------------------------------------------------------------------
# Closed loop: the numerical example under noise
# --------------------------------------------------------------------------

def make_controller(law: ImpulseLaw, dt: float, sigma_x: float = 0.0, seed: int = 0, holdoff: float = 0.0,
                    u_max: float | None = None, **measurement) -> MeasuredController:
    """The law with pulse modulation and hold-off behind a :class:`MeasuredController`.

    Parameters
    ----------
    law : ImpulseLaw
        The impulse law.
    dt : float
        Sample time (s), > 0.
    sigma_x : float
        Position noise (m), >= 0.
    seed : int
        Seed of the noise.
    holdoff : float
        Detector hold-off after every pulse (s), >= 0.
    u_max : float, optional
        Amplitude limit (input unit), > 0.
    **measurement
        Further arguments of :class:`MeasuredController` (``velocity``, ``tau_filter``, ...).

    Returns
    -------
    MeasuredController
    """
    mod = PulseModulator(SampledImpulseController(law, dt), u_max=u_max, holdoff=holdoff)
    return MeasuredController(mod, sigma_x=sigma_x, seed=seed, **measurement)


def noise_sweep(ex, alpha: float, sigmas, remedies: dict, seeds=(0, 1), t_final: float | None = None) -> list[dict]:
    """Closed-loop runs of the numerical example under position noise, for each remedy.

    Parameters
    ----------
    ex : NumericalExample
        The example (plant, initial state, laws, settling band).
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    sigmas : sequence of float
        Position noise levels (m), >= 0.
    remedies : dict
        ``{name: keyword arguments of make_controller}`` (without ``sigma_x``, ``seed``).
    seeds : sequence of int
        One run per seed; counts are averaged.
    t_final : float, optional
        Simulated time (s), default the example's.

    Returns
    -------
    list of dict
        Per ``(remedy, sigma)``: mean impulses, false (i) and false (ii)
        (:meth:`MeasuredController.classify`), worst settling time (s; nan if a
        run does not settle), mean final ``|x|`` (m) and mean ``int |u| dt`` (m/s).
    """
    t_final = ex.t_final if t_final is None else check_positive(t_final, "t_final")
    rows = []
    for name, kw in remedies.items():
        for sigma in sigmas:
            acc = {"impulses": [], "false (i)": [], "false (ii)": [], "settling": [], "final": [], "norm": []}
            for seed in seeds:
                ctrl = make_controller(ex.law(alpha, "sampled"), ex.dt, sigma_x=sigma, seed=seed, **kw)
                res = simulate_sampled(ex.plant, ctrl, ex.x0, t_final, ex.dt)
                c = ctrl.classify()
                ts = res.settling_time(ex.settle_band)
                for key, val in (("impulses", res.n_events), ("false (i)", c["false (i)"]),
                                 ("false (ii)", c["false (ii)"]), ("settling", math.inf if ts != ts else ts),
                                 ("final", abs(float(res.x[0, -1]))), ("norm", float(np.abs(res.u).sum() * ex.dt))):
                    acc[key].append(val)
            worst = max(acc["settling"])
            rows.append({"remedy": name, "sigma_x (m)": float(sigma), "impulses": float(np.mean(acc["impulses"])),
                         "false (i)": float(np.mean(acc["false (i)"])), "false (ii)": float(np.mean(acc["false (ii)"])),
                         "settling time (s)": float("nan") if math.isinf(worst) else worst,
                         "final |x| (m)": float(np.mean(acc["final"])), "int |u| dt (m/s)": float(np.mean(acc["norm"]))})
    return rows


def _predicted_first(ex, kw, t_c, v_c, D):
    """Predicted detection sample and weight factor of the first crossing (closed forms)."""
    dt = ex.dt
    k = math.floor(t_c / dt + 1e-12) + 1                 # first sample after the crossing
    h = kw.get("hysteresis", 0.0)
    while v_c * -math.expm1(-D * (k * dt - t_c)) / D <= h:  # free motion beyond the band
        k += 1
    k += kw.get("debounce", 1) - 1
    r = math.exp(-D * dt)                                 # free decay per sample
    gain = math.expm1(D * dt) / (D * dt) if kw.get("velocity") == "difference" else 1.0
    tau = kw.get("tau_filter", 0.0)
    if tau:
        a = math.exp(-dt / tau)
        pred = 1.0 - kw.get("D_ff", 0.0) * dt if kw.get("feedforward") else 1.0
        gain *= (1 - a) / (1 - a * pred / r)              # steady response to a geometric sequence
    return k, gain


def remedy_costs(ex, alpha: float, remedies: dict) -> list[dict]:
    """What each remedy costs at the first crossing of the noise-free run: detection delay and weight error.

    Measured from a closed-loop run without noise; predicted in closed form
    from the exact crossing (:func:`~workbook.partI.simulate_ideal`): the first
    sample after it, plus the samples until the free motion leaves the
    hysteresis band, plus ``debounce - 1``; the velocity estimate of a free
    decay ``v_k = v_c e^{-D t}`` is ``(e^{D dt} - 1) / (D dt)`` times too large by
    backward difference, and a first-order filter multiplies it by
    ``(1 - a) / (1 - a p / r)`` (``r = e^{-D dt}``, ``p = 1 - D_ff dt`` with
    feed-forward, else 1).

    Parameters
    ----------
    ex : NumericalExample
        The example.
    alpha : float
        Weight factor of control (i) (-), in (0.5, 1).
    remedies : dict
        ``{name: keyword arguments of make_controller}``.

    Returns
    -------
    list of dict
        ``remedy``, ``delay (samples)`` and ``predicted delay (samples)`` after the
        crossing, ``weight / (2 alpha |v|)`` (``v`` the true velocity at detection)
        and its prediction, and ``jump ratio`` ``v+/v-`` of that impulse on the orbit.
    """
    from .ideal import simulate_ideal
    ideal = simulate_ideal(ex.plant, ex.law(alpha, "ideal"), ex.x0, ex.t_final)
    first = next(e for e in ideal.events if e.kind == "i")
    t_c, v_c, D = first.t, first.v_before, float(ex.plant.damping(first.t))
    rows = []
    for name, kw in remedies.items():
        ctrl = make_controller(ex.law(alpha, "sampled"), ex.dt, **kw)
        simulate_sampled(ex.plant, ctrl, ex.x0, min(ex.t_final, t_c + 0.01), ex.dt)
        e = next(e for e in ctrl.events if e.kind == "i")
        k = int(round(e.t / ex.dt))
        v_true = ctrl.true_states[k][1]
        k_p, g_p = _predicted_first(ex, kw, t_c, abs(v_c), D)
        rows.append({"remedy": name, "delay (samples)": e.t / ex.dt - t_c / ex.dt,
                     "predicted delay (samples)": k_p - t_c / ex.dt,
                     "weight / (2 alpha |v|)": abs(e.weight) / (2 * alpha * abs(v_true)),
                     "predicted weight factor": g_p,
                     "jump ratio": (v_true + e.weight + D * ctrl.true_states[k][0]) / v_c})
    return rows
