"""Part I plant (Ruderman & Iwasaki 2014): the damped unit mass of eq. (1)-(2), with a random ``D(t)``."""
from __future__ import annotations

import bisect
import math
from typing import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.plant import Plant
from ..core.validate import check_finite_array, check_int, check_positive, check_size
from ..core.errors import ParameterError

__all__ = ["PiecewiseConstantDamping", "DampedMass", "sinusoidal_damping", "random_damping", "design_plants"]

#: Most steps :meth:`PiecewiseConstantDamping.staircase` makes (about 50 MB of breakpoints and values).
MAX_STEPS = 1_000_000


@dataclass(frozen=True)
class PiecewiseConstantDamping:
    """A damping profile ``D(t)`` that is constant between breakpoints.

    Parameters
    ----------
    breakpoints : sequence of float
        Increasing times (s) at which ``D`` changes; ``values[i]`` holds on
        ``[breakpoints[i-1], breakpoints[i])`` with ``breakpoints[-1] = -inf``
        and ``breakpoints[len] = +inf``, so ``len(values) == len(breakpoints) + 1``.
    values : sequence of float
        Damping values (1/s), all positive.
    description : str
        How the profile was chosen (shown in figure captions).
    """

    breakpoints: tuple[float, ...]
    values: tuple[float, ...]
    description: str = ""

    def __post_init__(self):
        b = check_finite_array(self.breakpoints, "breakpoints")
        v = check_finite_array(self.values, "values")
        if b.ndim != 1 or v.ndim != 1 or len(v) != len(b) + 1:
            raise ParameterError("values must have exactly one more entry than breakpoints "
                             f"(got {len(v)} values, {len(b)} breakpoints)")
        if np.any(np.diff(b) <= 0):
            raise ParameterError("breakpoints must be strictly increasing")
        if np.any(v <= 0):
            raise ParameterError("values must all be > 0 (positive damping, eq. (2))")
        object.__setattr__(self, "breakpoints", tuple(float(x) for x in b))
        object.__setattr__(self, "values", tuple(float(x) for x in v))

    def __call__(self, t):
        """Damping (1/s) at time(s) ``t`` (s); accepts scalars and arrays."""
        if isinstance(t, float) or np.ndim(t) == 0:      # (the float test is the fast path)
            return self.values[bisect.bisect_right(self.breakpoints, t)]
        return np.asarray(self.values)[np.searchsorted(self.breakpoints, t, side="right")]

    def next_change(self, t: float) -> float:
        """First breakpoint strictly after ``t`` (s), or ``inf``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        float
            Time of the next change of ``D`` (s); ``inf`` after the last breakpoint.
        """
        i = bisect.bisect_right(self.breakpoints, t)
        return self.breakpoints[i] if i < len(self.breakpoints) else math.inf

    @classmethod
    def staircase(cls, func: Callable[[np.ndarray], np.ndarray], t_end: float,
                  step: float, description: str = "") -> "PiecewiseConstantDamping":
        """Sample ``func`` at the start of each ``step``-long interval up to ``t_end``.

        Parameters
        ----------
        func : callable
            ``D(t)`` in 1/s, called once with the array of interval start times (s).
        t_end : float
            End of the sampled range (s), > 0; ``round(t_end / step)`` intervals.
        step : float
            Interval length (s), > 0.
        description : str
            How the profile was chosen.

        Returns
        -------
        PiecewiseConstantDamping
            Breakpoints at ``step, 2 step, ...``; the last value holds on beyond ``t_end``.

        Raises
        ------
        ParameterError
            If ``step`` or ``t_end`` is not positive, or ``t_end / step`` exceeds
            :data:`MAX_STEPS` (refused before anything is allocated).
        """
        step = check_positive(step, "step")
        t_end = check_positive(t_end, "t_end")
        n = check_size(round(t_end / step), f"a damping profile of t_end = {t_end:g} s in steps of {step:g} s",
                       MAX_STEPS, bytes_each=48.0, what="steps")
        starts = step * np.arange(n)
        vals = np.asarray(func(starts), dtype=float)
        return cls(tuple(starts[1:]), tuple(vals), description)


class DampedMass(Plant):
    r"""Unit mass with bounded, unknown damping: eq. (1)-(2) of Part I.

    .. math:: \ddot x(t) + D(\xi(t))\,\dot x(t) = u(t),
              \qquad 0 < \underline D \le D \le \overline D

    Parameters
    ----------
    damping : float, PiecewiseConstantDamping or callable
        ``D`` in 1/s: a constant, a piecewise-constant profile (the exact
        hybrid simulator needs one of these two), or any callable ``D(t)``
        accepting arrays (the sampled simulator holds it over each sample).
    D_min, D_max : float, optional
        Bounds of eq. (2) in 1/s. Default: the constant itself, or the
        extreme values of a piecewise-constant profile. A callable must come
        with both bounds; its values are checked whenever it is evaluated.

    Notes
    -----
    States are position ``x`` (m) and velocity ``v`` (m/s); the input is a
    force per unit mass (m/s^2). The paper gives no units for its numerical
    example; we read it in SI units.
    """

    state_names = ("x", "v")
    state_units = ("m", "m/s")
    input_name = "u"
    input_unit = "m/s²"

    def __init__(self, damping, D_min: float | None = None, D_max: float | None = None):
        if isinstance(damping, PiecewiseConstantDamping):
            lo, hi = min(damping.values), max(damping.values)
        elif callable(damping):
            if D_min is None or D_max is None:
                raise ParameterError("a callable damping needs explicit D_min and D_max")
            lo = hi = None
        else:
            damping = check_positive(damping, "damping")
            lo = hi = damping
        self.D_min = check_positive(D_min if D_min is not None else lo, "D_min")
        self.D_max = check_positive(D_max if D_max is not None else hi, "D_max")
        if self.D_min > self.D_max:
            raise ParameterError(f"D_min must be <= D_max (got D_min={self.D_min}, D_max={self.D_max})")
        if lo is not None and not (self.D_min <= lo and hi <= self.D_max):
            raise ParameterError(f"damping must lie in [D_min, D_max] = [{self.D_min}, {self.D_max}] "
                             f"(eq. (2)); it spans [{lo}, {hi}]")
        self._damping = damping

    @property
    def is_piecewise_constant(self) -> bool:
        """True if ``D`` is a constant or a :class:`PiecewiseConstantDamping`."""
        return not callable(self._damping) or isinstance(self._damping, PiecewiseConstantDamping)

    def damping(self, t):
        """Damping ``D(t)`` in 1/s (scalar or array), checked against eq. (2).

        Parameters
        ----------
        t : float or array_like
            Time(s) (s).

        Returns
        -------
        float or ndarray
            ``D`` (1/s), the shape of ``t``.

        Raises
        ------
        ParameterError
            If a callable ``D(t)`` returns values outside ``[D_min, D_max]`` or non-finite ones.
        """
        d = self._damping
        if isinstance(d, float):
            return d if np.ndim(t) == 0 else np.full(np.shape(t), d)
        if isinstance(d, PiecewiseConstantDamping):  # bounds checked at construction
            return d(t)
        val = d(t)
        arr = np.asarray(val, dtype=float)
        if not np.all(np.isfinite(arr)) or np.any(arr < self.D_min) or np.any(arr > self.D_max):
            raise ParameterError(f"damping D(t) left its bounds [D_min, D_max] = "
                             f"[{self.D_min}, {self.D_max}] (eq. (2)): got values in "
                             f"[{np.nanmin(arr)}, {np.nanmax(arr)}]")
        return float(arr) if arr.ndim == 0 else arr

    def next_damping_change(self, t: float) -> float:
        """Time (s) of the next change of a piecewise-constant ``D`` after ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        float
            The next breakpoint (s); ``inf`` for a constant ``D`` or after the last breakpoint.

        Raises
        ------
        ParameterError
            If ``D`` is a general callable (its change points are unknown).
        """
        if isinstance(self._damping, PiecewiseConstantDamping):
            return self._damping.next_change(t)
        if callable(self._damping):
            raise ParameterError("damping is a general callable: it has no known change points; "
                             "use a constant or PiecewiseConstantDamping for exact simulation")
        return math.inf

    def rhs(self, t, x, u):
        """``[v, u - D(t) v]`` (eq. (1)).

        Parameters
        ----------
        t : float
            Time (s).
        x : array_like, shape (2,)
            State ``[x (m), v (m/s)]``.
        u : float
            Force per unit mass (m/s^2).

        Returns
        -------
        ndarray, shape (2,)
        """
        return np.array([x[1], u - self.damping(t) * x[1]])

    # eq. (1) with constant D and u over [0, h]:  v(h) = u/D + (v0 - u/D) e^{-Dh},
    # x(h) = x0 + u h / D + (v0 - u/D)(1 - e^{-Dh}) / D      (exact ZOH solution)
    @staticmethod
    def exact_step(x0: float, v0: float, u: float, D: float, h: float) -> tuple[float, float]:
        """Exact solution of eq. (1) over ``h`` s with constant ``D`` and ``u`` (floats).

        Parameters
        ----------
        x0, v0 : float
            Initial position (m) and velocity (m/s).
        u : float
            Input held over the step (m/s^2).
        D : float
            Damping (1/s), > 0.
        h : float
            Step length (s).

        Returns
        -------
        x, v : float
            Position (m) and velocity (m/s) after ``h``.
        """
        z = D * h
        e = math.exp(-z)
        if z < 1e-8:                 # a tiny (or subnormal) D: the series of the same solution, no u / D
            g = h * (1.0 - z / 2)    # (1 - e^{-Dh}) / D
            return x0 + v0 * g + u * h * h * (0.5 - z / 6), v0 * e + u * g
        g = -math.expm1(-z) / D  # (1 - e^{-Dh}) / D, accurate for small D h
        vbar = u / D
        return x0 + vbar * h + (v0 - vbar) * g, vbar + (v0 - vbar) * e

    def step(self, t, x, u, dt):
        """Exact ZOH step, with ``D`` held at its value at ``t``.

        Parameters
        ----------
        t : float
            Time at the start of the step (s).
        x : array_like, shape (2,)
            State ``[x (m), v (m/s)]`` at ``t``.
        u : float
            Input held over the step (m/s^2).
        dt : float
            Step length (s).

        Returns
        -------
        ndarray, shape (2,)
            State at ``t + dt``.
        """
        d = self._damping
        D = d if isinstance(d, float) else self.damping(float(t))
        return np.array(self.exact_step(float(x[0]), float(x[1]), float(u), float(D), dt))

    def free_motion(self, x0: Sequence[float], t, D: float | None = None) -> np.ndarray:
        """Free motion (``u = 0``) from ``x0`` at the times ``t`` (s), constant ``D``.

        Along it the velocity is linear in position, ``v = v0 - D (x - x0)``
        (eq. (14), case (c)).

        Parameters
        ----------
        x0 : array_like, shape (2,)
            Initial ``[x (m), v (m/s)]``.
        t : array_like
            Times (s) after the start.
        D : float, optional
            Damping (1/s), > 0; default ``D(0)``.

        Returns
        -------
        ndarray, shape (2, len(t))
            Positions (m) and velocities (m/s).
        """
        x0 = self.check_state(x0)
        D = float(self.damping(0.0)) if D is None else check_positive(D, "D")
        t = np.asarray(t, dtype=float)
        z = D * t
        g = np.where(z < 1e-200, t, -np.expm1(-z) / D)      # (1 - e^{-Dt}) / D; t where D t underflows
        return np.vstack([x0[0] + x0[1] * g, x0[1] * np.exp(-z)])

    def equilibrium_set(self, x0: Sequence[float]) -> tuple[float, float]:
        """Interval of rest positions ``E_x`` reachable by free motion (Fig. 1).

        With constant ``D`` the motion from ``(x0, v0)`` comes to rest at
        ``x0 + v0 / D``; over ``D_min <= D <= D_max`` that sweeps the interval
        returned here.

        Parameters
        ----------
        x0 : array_like, shape (2,)
            Initial ``[x (m), v (m/s)]``.

        Returns
        -------
        lo, hi : float
            Ends of the interval (m), ``lo <= hi``.
        """
        x0 = self.check_state(x0)
        a = x0[0] + x0[1] / self.D_max
        b = x0[0] + x0[1] / self.D_min
        return (min(a, b), max(a, b))


def sinusoidal_damping(D_min: float, D_max: float, t_final: float = 1.0, period: float = 0.4,
                       step: float = 0.01) -> DampedMass:
    """The damped mass whose ``D(t)`` sweeps ``[D_min, D_max]``: the numerical example's damping (Sec. III).

    ``D(t) = mean + amp sin(2 pi t / period)`` held over ``step`` (s), with
    ``mean = (D_min + D_max)/2`` and ``amp = (D_max - D_min)/2``; constant
    ``D`` when ``D_min == D_max``. The numerical example
    (:func:`~workbook.partI.numerical_example`) and the Part I explorer both
    build their plants here.

    Parameters
    ----------
    D_min, D_max : float
        Damping range (1/s), ``0 < D_min <= D_max``.
    t_final, period, step : float
        Length of the profile, period of the sweep and hold time (s), > 0.

    Returns
    -------
    DampedMass
        ``DampedMass(D_min)`` for a constant ``D``, else the mass with the
        staircase profile and the bounds ``D_min``, ``D_max``.
    """
    D_min = check_positive(D_min, "D_min")
    D_max = check_positive(D_max, "D_max")
    if D_min > D_max:
        raise ParameterError(f"D_min must be <= D_max, got D_min={D_min} > D_max={D_max}")
    t_final, period, step = (check_positive(t_final, "t_final"), check_positive(period, "period"),
                             check_positive(step, "step"))
    if D_min == D_max:
        return DampedMass(D_min)
    mean, amp = (D_min + D_max) / 2, (D_max - D_min) / 2
    prof = PiecewiseConstantDamping.staircase(
        lambda t: mean + amp * np.sin(2 * np.pi * t / period), t_final, step,
        description=f"D(t) = {mean:g} + {amp:g} sin(2 pi t / {period:g} s), held over {step * 1e3:g} ms steps")
    return DampedMass(prof, D_min=D_min, D_max=D_max)


def random_damping(seed: int, D_min: float = 20.0, D_max: float = 35.0, t_end: float = 3.0,
                   step: float = 5e-3) -> DampedMass:
    """Damped mass whose ``D`` jumps to a new uniform random value in ``[D_min, D_max]`` every ``step``.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    D_min, D_max : float
        Damping bounds (1/s), ``0 < D_min < D_max``.
    t_end, step : float
        Length of the profile and hold time (s); the last value holds on after ``t_end``.

    Returns
    -------
    DampedMass
        With a :class:`~workbook.partI.PiecewiseConstantDamping` profile and the bounds of eq. (2).
    """
    seed = check_int(seed, "seed", 0)
    D_min, D_max = check_positive(D_min, "D_min"), check_positive(D_max, "D_max")
    if not D_min < D_max:
        raise ParameterError(f"D_min must be < D_max, got D_min={D_min} >= D_max={D_max}")
    rng = np.random.default_rng(seed)
    prof = PiecewiseConstantDamping.staircase(lambda t: rng.uniform(D_min, D_max, len(t)), t_end, step,
                                              description=f"uniform random in [{D_min:g}, {D_max:g}] 1/s, "
                                                          f"new value every {step * 1e3:g} ms, seed {seed}")
    return DampedMass(prof, D_min=D_min, D_max=D_max)


def design_plants() -> list[DampedMass]:
    """The three plants of the design exercise 3.5: constant D at 20 and 35 1/s, and a random D(t) (seed 0).

    Returns
    -------
    list of DampedMass
    """
    return [DampedMass(20.0), DampedMass(35.0), random_damping(0)]
