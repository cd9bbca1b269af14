"""A seeded virtual testbed for the 25 experiments of Part II (Sec. III-B, Figs. 3-8).

There is no hardware: each "experiment" is an exact stick-slip simulation
(:func:`~workbook.partII.simulate_stickslip`) of a plant drawn at random
around the nominal one. What varies from run to run, and how, is **our
assumption** (the paper names the causes, not their size), see
:class:`Variation`:

* friction level: ``fc`` and ``fs`` scaled together by ``s``;
* disk warpage (Sec. III-B: "slight warpage in the disk will result in
  different normal forces"): position-dependent friction
  ``f(theta1) = s f (1 + a sin(theta1 + phi))`` for ``f = fc, fs``. The
  simulator has a constant friction level, so it is made **piecewise
  constant per input sample, evaluated at the true state** at the start of
  the sample (an approximation: the friction does not change during one
  5 ms sample);
* timing jitter of the real-time loop: each held sample lasts
  ``T (1 + delta_i)`` instead of ``T``;
* stiffness error ``k (1 + e_k)``, drawn **once per testbed** (per seed), not
  per run: the torsional spring is one part, the same in all 25 experiments, so its error
  is a bias of the whole series. Friction level, warpage phase and timing
  vary from run to run (temperature, lubricant film, where the disk starts,
  the real-time loop), so they are drawn per run.

A stiffness bias shifts every run of a testbed together: it adds nothing to
the scatter *within* a testbed and shows only *between* testbeds (seeds),
see :func:`~workbook.partII.experiments.testbed_study.scatter_sources`.

States are logged at the end of every loop sample (plotted at the nominal
``k T``). A run without warpage and jitter is one call of the simulator, as
in :func:`~workbook.partII.verify_profile`.

:class:`Variation` holds the assumed distributions; :func:`shared_stiffness`
draws the stiffness of the testbed of ``seed`` (a stream of its own);
:func:`draw_run` draws run ``index`` of the series from the seed
``[seed, index]`` into a :class:`RunDraw` (with the testbed's stiffness);
:func:`virtual_run` simulates it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.validate import check_finite_array, check_int, check_names, check_positive
from ..params import TwoMassParameters, perturbed_plant, rest_target
from ..exact.stickslip import simulate_stickslip

__all__ = ["ENCODER_RESOLUTION", "JITTER_POOL", "Variation", "RunDraw", "VirtualRun", "Experiments",
           "shared_stiffness", "draw_run", "RunPlant", "virtual_run", "virtual_experiments"]

#: Jitter samples drawn per run (shared by all designs: common random numbers).
JITTER_POOL = 4096


@dataclass(frozen=True)
class Variation:
    """Variation of the virtual testbed. Every distribution is our assumption.

    Friction level, warpage and jitter are drawn per run; the stiffness error
    once per testbed (:func:`shared_stiffness`), shared by all its runs.

    Parameters
    ----------
    friction_sigma : float
        Standard deviation of the friction scale ``s`` (normal around 1,
        clipped at 3 sigma); ``fc`` and ``fs`` are scaled together. Default 5 %.
    warpage_max : float
        Warpage amplitude ``a`` uniform in ``[0, warpage_max]``, phase ``phi``
        uniform in ``[0, 2 pi)`` (rad). Default 10 %.
    stiffness_max : float
        Relative stiffness error ``e_k`` uniform in ``[-stiffness_max, stiffness_max]``,
        one value per testbed (seed). Default 5 %.
    jitter_sigma : float
        Relative standard deviation of each held sample length (normal,
        clipped at 3 sigma). Default 2 % (0.1 ms of a 5 ms loop).
    jitter_quantum : float
        Held lengths are rounded to this grid (s), like a timer; default 10 us.
    friction_quantum : float
        Relative grid of the per-sample friction level (reuses plants); default 0.25 %.
    """

    friction_sigma: float = 0.05
    warpage_max: float = 0.10
    stiffness_max: float = 0.05
    jitter_sigma: float = 0.02
    jitter_quantum: float = 1e-5
    friction_quantum: float = 0.0025

    def __post_init__(self):
        for name, hi in (("friction_sigma", 0.3), ("warpage_max", 0.9), ("stiffness_max", 0.5),
                         ("jitter_sigma", 0.3)):
            v = check_positive(getattr(self, name), name, allow_zero=True)
            if v > hi:
                raise ParameterError(f"{name} must be in [0, {hi}], got {v}")
        check_positive(self.jitter_quantum, "jitter_quantum")
        check_positive(self.friction_quantum, "friction_quantum")

    @classmethod
    def none(cls) -> "Variation":
        """No variation at all: every run is the nominal plant.

        Returns
        -------
        Variation
        """
        return cls(0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RunDraw:
    """The realised plant of one virtual experiment.

    Attributes
    ----------
    index : int
        Run number (its seed is ``[seed, index]``).
    friction_scale : float
        ``s`` (fc and fs multiplied by it).
    warpage : float
        Amplitude ``a`` of the position-dependent friction.
    phase : float
        Phase ``phi`` (rad).
    stiffness_scale : float
        ``1 + e_k``, the testbed's (the same for every run of a seed).
    jitter : ndarray
        Relative length errors ``delta_i`` of the held samples.
    """

    index: int
    friction_scale: float
    warpage: float
    phase: float
    stiffness_scale: float
    jitter: np.ndarray = field(repr=False)

    def friction_factor(self, theta1: float) -> float:
        """Friction multiplier ``s (1 + a sin(theta1 + phi))`` at position ``theta1`` (rad).

        Parameters
        ----------
        theta1 : float
            Position of mass 1 (rad).

        Returns
        -------
        float
            Factor (-) applied to both ``fc`` and ``fs``.
        """
        return self.friction_scale * (1.0 + self.warpage * math.sin(theta1 + self.phase))


def _check_variation(variation) -> Variation:
    if not isinstance(variation, Variation):
        raise ParameterTypeError(f"variation must be a Variation, got {type(variation).__name__}")
    return variation


def shared_stiffness(variation: Variation, seed: int) -> float:
    """Stiffness scale ``1 + e_k`` of the testbed of ``seed``: one spring, shared by all its runs.

    Drawn from a stream of its own (``SeedSequence(seed, spawn_key=(1,))``),
    distinct from every run's ``[seed, index]``, so that the per-run draws do
    not depend on it.

    Parameters
    ----------
    variation : Variation
    seed : int
        Seed of the testbed, ``>= 0``.

    Returns
    -------
    float
        ``1 + e_k`` (-), ``e_k`` uniform in ``[-stiffness_max, stiffness_max]``.
    """
    v, seed = _check_variation(variation), check_int(seed, "seed", 0)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))
    return 1.0 + v.stiffness_max * float(rng.uniform(-1, 1))


def draw_run(variation: Variation, seed: int, index: int) -> RunDraw:
    """Draw run ``index`` of the testbed ``seed`` (independent of how many runs there are).

    Per run, from the generator seeded with ``[seed, index]``: the friction
    scale, the warpage amplitude and phase, the jitter of the held samples
    (friction and warpage phase change from run to run with temperature and
    with where the disk starts; the loop's timing with the computer). The
    stiffness is the testbed's, :func:`shared_stiffness` ``(variation, seed)``:
    the same spring in every run, a bias of the series rather than a scatter.
    The same ``(seed, index)`` always gives the same draw.

    Parameters
    ----------
    variation : Variation
    seed : int
        Seed of the testbed (the series), ``>= 0``.
    index : int
        Run number, ``>= 0``.

    Returns
    -------
    RunDraw
    """
    v = _check_variation(variation)
    seed, index = check_int(seed, "seed", 0), check_int(index, "index", 0)
    rng = np.random.default_rng([seed, index])
    s = 1.0 + v.friction_sigma * float(np.clip(rng.standard_normal(), -3, 3))
    a = v.warpage_max * float(rng.uniform())
    phi = 2 * math.pi * float(rng.uniform())
    jit = v.jitter_sigma * np.clip(rng.standard_normal(JITTER_POOL), -3, 3)
    return RunDraw(index, s, a, phi, shared_stiffness(v, seed), jit)

#: Encoder resolution (rad): 2048 cycles per revolution in quadrature (Sec. III-A).
ENCODER_RESOLUTION = 2 * math.pi / (4 * 2048)


@dataclass
class VirtualRun:
    """One virtual experiment: states at the end of every loop sample.

    Attributes
    ----------
    draw : RunDraw
    t : ndarray
        Nominal loop times ``k T`` (s), ``k = 0..n``.
    t_true : ndarray
        Actual times (s) of the same instants (with jitter).
    x : ndarray, shape (4, n + 1)
        True states ``(theta1, theta2, omega1, omega2)`` at ``t_true``.
    u : ndarray
        Input of each loop sample (N m), zero in the tail.
    n_profile : int
        Number of profile samples (the rest is the tail).
    friction : ndarray
        Friction multiplier used in each sample.
    x_f : float
        Target (rad).
    """

    draw: RunDraw
    t: np.ndarray
    t_true: np.ndarray
    x: np.ndarray
    u: np.ndarray
    n_profile: int
    friction: np.ndarray
    x_f: float

    @property
    def final_error(self) -> float:
        """Steady-state error of mass 1, ``theta1(end) - x_f`` (rad)."""
        return float(self.x[0, -1] - self.x_f)

    @property
    def error_tf(self) -> np.ndarray:
        """State minus target at the end of the profile, ``(4,)``."""
        return self.x[:, self.n_profile] - rest_target(self.x_f)

    def spring_torque(self, k: float) -> np.ndarray:
        """``k |theta1 - theta2|`` (N m) at the logged instants, with the model's ``k`` (N m/rad).

        Parameters
        ----------
        k : float
            Stiffness used for the torque (N m/rad), e.g. the nominal one
            (the run's drawn stiffness error is not applied).

        Returns
        -------
        ndarray
            Spring torque magnitude (N m), one per logged instant.
        """
        return k * np.abs(self.x[0] - self.x[1])


class RunPlant:
    """The plant of one run, advanced one loop sample at a time (friction at the state, jittered hold).

    Parameters
    ----------
    params : TwoMassParameters
        Nominal parameters.
    draw : RunDraw
        The realised plant.
    T : float
        Nominal loop sampling time (s).
    variation : Variation, optional
        Only its quanta are used (default :class:`Variation`).
    """

    def __init__(self, params: TwoMassParameters, draw: RunDraw, T: float, variation: Variation | None = None):
        if not isinstance(draw, RunDraw):
            raise ParameterTypeError(f"draw must be a RunDraw, got {type(draw).__name__}")
        self.params, self.draw, self.T = params, draw, check_positive(T, "T")
        var = Variation() if variation is None else variation
        self._fq = var.friction_quantum
        self.lengths = np.maximum(np.round(T * (1.0 + draw.jitter) / var.jitter_quantum), 1.0) * var.jitter_quantum
        if not np.any(draw.jitter):
            self.lengths[:] = T
        self._cache: dict = {}

    def plant_at(self, theta1: float):
        """``(plant, factor)``: the plant with the friction level at ``theta1`` (rad), quantised.

        The factor :meth:`RunDraw.friction_factor` is rounded to the grid
        ``Variation.friction_quantum`` (at least one step); plants are cached
        per level, with the drawn stiffness ``k (1 + e_k)``.

        Parameters
        ----------
        theta1 : float
            Position of mass 1 (rad) at which the friction is evaluated.

        Returns
        -------
        plant : TwoMassFriction
            Plant with ``fc`` and ``fs`` scaled by ``factor``.
        factor : float
            The quantised friction multiplier (-).
        """
        level = max(int(round(self.draw.friction_factor(theta1) / self._fq)), 1)
        if level not in self._cache:
            p, f = self.params, level * self._fq
            self._cache[level] = perturbed_plant(p, k_err=self.draw.stiffness_scale - 1.0, f_err=f - 1.0)
        return self._cache[level], level * self._fq

    def step(self, x, u: float, i: int):
        """State after loop sample ``i`` with input ``u`` (N m) from state ``x``.

        The friction level is the one at ``x[0]`` (:meth:`plant_at`), held
        for the jittered length of sample ``i``; exact stick-slip simulation.

        Parameters
        ----------
        x : array_like, shape (4,)
            State ``(theta1, theta2, omega1, omega2)`` (rad, rad/s) at the
            start of the sample.
        u : float
            Input held during the sample (N m).
        i : int
            Sample number, ``0 <= i < len(lengths)`` (:data:`JITTER_POOL`).

        Returns
        -------
        x_next : ndarray
        h : float
            Actual hold time (s).
        factor : float
            Friction multiplier used.
        """
        if i >= len(self.lengths):
            raise ParameterError(f"at most {len(self.lengths)} loop samples per run, got sample {i}")
        pl, f = self.plant_at(float(x[0]))
        h = float(self.lengths[i])
        return simulate_stickslip(pl, [u], h, x0=x).final_state, h, f


def virtual_run(params: TwoMassParameters, u, T: float, draw: RunDraw, t_after: float = 1.0,
                variation: Variation | None = None, x0=None) -> VirtualRun:
    """One virtual experiment of a profile on the plant of ``draw``.

    Parameters
    ----------
    params : TwoMassParameters
        Nominal parameters.
    u : array_like
        Profile (N m), one value per loop sample of ``T`` s.
    T : float
        Loop sampling time (s).
    draw : RunDraw
        The realised plant (:func:`draw_run`).
    t_after : float
        Logged time after the profile (s), input 0, in loop samples.
    variation : Variation, optional
        Only its quanta are used (default :class:`Variation`).
    x0 : array_like, optional
        Initial state, default rest at 0.

    Returns
    -------
    VirtualRun
    """
    if not isinstance(draw, RunDraw):
        raise ParameterTypeError(f"draw must be a RunDraw, got {type(draw).__name__}")
    T = check_positive(T, "T")
    if (u := check_finite_array(u, "u")).ndim != 1 or len(u) == 0:
        raise ParameterError("u must be a non-empty 1-D sequence of input samples (N m)")
    n_tail = int(round(check_positive(t_after, "t_after", allow_zero=True) / T))
    var = Variation() if variation is None else variation
    uu = np.r_[u, np.zeros(n_tail)]
    n = len(uu)
    x = np.zeros(4) if x0 is None else check_finite_array(x0, "x0", shape=(4,))
    if draw.warpage == 0.0 and not np.any(draw.jitter[:n]):
        pl = perturbed_plant(params, k_err=draw.stiffness_scale - 1.0, f_err=draw.friction_scale - 1.0)
        sim = simulate_stickslip(pl, u, T, x0=x, t_final=n * T if n_tail else None)
        tt = T * np.arange(n + 1)
        xs = np.column_stack([sim.x_samples[:, :len(u) + 1], sim.evaluate(tt[len(u) + 1:])])
        return VirtualRun(draw, tt, tt, xs, uu, len(u), np.full(n, draw.friction_scale), params.x_f)
    rp = RunPlant(params, draw, T, var)
    xs, fr, h = np.empty((4, n + 1)), np.empty(n), np.empty(n)
    xs[:, 0] = x
    for i in range(n):
        x, h[i], fr[i] = rp.step(x, float(uu[i]), i)
        xs[:, i + 1] = x
    return VirtualRun(draw, T * np.arange(n + 1), np.r_[0.0, np.cumsum(h)], xs, uu, len(u), fr, params.x_f)


@dataclass
class Experiments:
    """Virtual experiments of several designs on the same drawn plants.

    Attributes
    ----------
    runs : dict
        ``{design: [VirtualRun, ...]}``.
    profiles : dict
        ``{design: (u, T)}``.
    variation : Variation
    seed : int
    params : TwoMassParameters
    """

    runs: dict
    profiles: dict
    variation: Variation
    seed: int
    params: TwoMassParameters

    def final_errors(self, design: str) -> np.ndarray:
        """Steady-state errors ``theta1(end) - x_f`` (rad), one per run.

        Parameters
        ----------
        design : str
            A key of :attr:`runs`.

        Returns
        -------
        ndarray
            :attr:`VirtualRun.final_error` of each run (rad), in run order.
        """
        return np.array([r.final_error for r in self._runs(design)])

    def _runs(self, design):
        return self.runs[check_names([design], self.runs, "design")[0]]

    def ranking(self, design: str) -> dict:
        """Indices of the runs with the largest, smallest and smallest-magnitude steady-state error (Figs. 3-4).

        Parameters
        ----------
        design : str
            A key of :attr:`runs`.

        Returns
        -------
        dict
            ``{"max": i, "min": i, "best": i}`` over :meth:`final_errors`.
        """
        e = self.final_errors(design)
        return {"max": int(np.argmax(e)), "min": int(np.argmin(e)), "best": int(np.argmin(np.abs(e)))}

    def states(self, design: str) -> tuple[np.ndarray, np.ndarray]:
        """``(t, X)``: nominal loop times (s) and states ``X[run, state, k]`` (common length).

        Parameters
        ----------
        design : str
            A key of :attr:`runs`.

        Returns
        -------
        t : ndarray
            Nominal loop times ``k T`` (s), cut to the shortest run.
        X : ndarray, shape (n_runs, 4, n)
            States ``(theta1, theta2, omega1, omega2)`` (rad, rad/s).
        """
        runs = self._runs(design)
        n = min(r.x.shape[1] for r in runs)
        return runs[0].t[:n], np.stack([r.x[:, :n] for r in runs])

    def spring_torque(self, design: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t, max, mean)`` over the runs of ``k |theta1 - theta2|`` (N m), nominal ``k`` (Figs. 7-8).

        Parameters
        ----------
        design : str
            A key of :attr:`runs`.

        Returns
        -------
        t : ndarray
            Nominal loop times (s), as in :meth:`states`.
        max, mean : ndarray
            Maximum and mean over the runs of the spring torque (N m).
        """
        t, X = self.states(design)
        tau = self.params.k * np.abs(X[:, 0] - X[:, 1])
        return t, tau.max(axis=0), tau.mean(axis=0)

    def t_f(self, design: str) -> float:
        """Designed end of the profile (s).

        Parameters
        ----------
        design : str
            A key of :attr:`profiles`.

        Returns
        -------
        float
            ``len(u) T`` (s) of the design's profile.
        """
        u, T = self.profiles[design]
        return len(u) * T


def virtual_experiments(params: TwoMassParameters, profiles: dict, n_runs: int = 25, seed: int = 0,
                        variation: Variation | None = None, t_after: float = 1.0,
                        progress=None) -> Experiments:
    """Run every profile on the same ``n_runs`` seeded virtual plants.

    Parameters
    ----------
    params : TwoMassParameters
    profiles : dict
        ``{design: (u, T)}``, input samples (N m) held ``T`` s.
    n_runs : int
        Experiments per design (the paper: 25).
    seed : int
        Seed of the testbed: run ``i`` uses ``[seed, i]``, the stiffness
        (one for all runs) :func:`shared_stiffness`.
    variation : Variation, optional
        Default :class:`Variation` (our assumptions).
    t_after : float
        Logged time after each profile (s).
    progress : callable, optional
        Called as ``progress(done, total, design, run)`` after every run.

    Returns
    -------
    Experiments
    """
    if not isinstance(profiles, dict) or not profiles:
        raise ParameterTypeError("profiles must be a non-empty dict {design: (u, T)}")
    if progress is not None and not callable(progress):
        raise ParameterTypeError(f"progress must be callable, got {type(progress).__name__}")
    n_runs = check_int(n_runs, "n_runs", 1)
    var = Variation() if variation is None else variation
    draws = [draw_run(var, seed, i) for i in range(n_runs)]
    runs, total, done = {}, n_runs * len(profiles), 0
    for name, (u, T) in profiles.items():
        runs[name] = []
        for d in draws:
            runs[name].append(virtual_run(params, u, T, d, t_after, var))
            done += 1
            if progress is not None:
                progress(done, total, name, runs[name][-1])
    return Experiments(runs, dict(profiles), var, seed, params)
