"""The paper's profiles on the virtual testbed and the 5 ms export question (notebook 14).

:func:`paper_profiles` gives the nominal and robust LP at 1 ms exported every
5th sample (Sec. III-B); :func:`compare_export` puts the decimated profile
beside the LP designed at the loop's 5 ms on the nominal exact plant;
:func:`reference_run` repeats a virtual experiment with an independent integrator;
:data:`PAPER_RESULTS` holds what the paper reports, for comparison.

Statistics: :func:`bootstrap_statistics` gives quartiles, median and spread of
the final errors with seeded percentile bootstrap intervals; :func:`seed_study`
runs several testbeds (seeds) and :func:`variance_split` splits the variance
into within and between testbeds; :func:`scatter_sources` says which
variation scatters the runs of a testbed and how much the per-testbed
stiffness bias shifts it; :func:`spring_effect` repeats the runs of one
testbed with other springs. The graders
of notebooks 14 and 15 are in :mod:`workbook.teaching.exercises.partII_experiments`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_finite_array, check_int, check_names, check_positive
from ..lp.profile_csv import decimate
from ..params import TwoMassParameters
from ..exact.timestepping import simulate_timestepping
from .testbed import RunPlant, Variation, draw_run, shared_stiffness, virtual_experiments, virtual_run
from ..lp.verify import verify_profile

__all__ = ["PAPER_RESULTS", "paper_profiles", "ExportComparison", "compare_export", "reference_run",
           "STATISTICS", "error_statistics", "BootstrapInterval", "bootstrap_statistics", "variance_split",
           "SeedStudy", "seed_study", "SOURCES", "PER_RUN", "SourceScatter", "scatter_sources", "spring_effect"]


#: What the paper reports for its 25 experiments (Sec. III-B), for comparison only:
#: steady-state error ranges of theta1 (rad, target 1 rad: "0.9 <= x_d <= 1.2", "about +-10 %"),
#: the reduction of the maximum spring torque by the robust design ("approximately 20 %"),
#: and the designed final time (s).
PAPER_RESULTS = {"nominal_range": (-0.10, 0.20), "robust_range": (-0.10, 0.10), "torque_reduction": 0.20,
                 "t_f": 0.572}


def paper_profiles(params: TwoMassParameters, M: int = 5, **min_time_kw) -> dict:
    """The paper's profiles: nominal and robust LP at ``params.T``, exported every ``M``-th sample.

    Parameters
    ----------
    params : TwoMassParameters
    M : int
        Decimation factor (the paper: 5, from 1 ms to the 5 ms loop).
    **min_time_kw
        Passed to :func:`~workbook.partII.min_time`.

    Returns
    -------
    dict
        ``{"nominal": (u, M T), "robust": (u, M T)}`` and, under ``"results"``,
        the two :class:`~workbook.partII.MinTimeResult`.
    """
    from ..lp.search import min_time
    M = check_int(M, "M", 1)
    res = {d: min_time(params, d, **min_time_kw) for d in ("nominal", "robust")}
    out = {d: (decimate(r.u, M), M * r.T) for d, r in res.items()}
    out["results"] = res
    return out


@dataclass
class ExportComparison:
    """The 1 ms LP decimated to the loop vs the LP designed at the loop's sampling time.

    Attributes
    ----------
    decimated, direct : Verification
        Both on the nominal exact plant.
    t_f_decimated, t_f_direct : float
        Profile lengths (s).
    """

    decimated: object
    direct: object
    t_f_decimated: float
    t_f_direct: float


def compare_export(params: TwoMassParameters, u_fine, T_fine: float, u_loop, T_loop: float,
                   t_after: float = 1.0) -> ExportComparison:
    """Simulate ``u_fine`` decimated to ``T_loop`` and ``u_loop`` (designed at ``T_loop``) exactly.

    Parameters
    ----------
    params : TwoMassParameters
    u_fine : array_like
        Profile designed at ``T_fine`` (N m).
    T_fine : float
        Its sampling time (s).
    u_loop : array_like
        Profile designed at ``T_loop`` (N m).
    T_loop : float
        Loop sampling time (s), an integer multiple of ``T_fine``.
    t_after : float
        Simulated time after each profile (s).

    Returns
    -------
    ExportComparison
    """
    T_fine, T_loop = check_positive(T_fine, "T_fine"), check_positive(T_loop, "T_loop")
    M = int(round(T_loop / T_fine))
    if M < 1 or abs(M * T_fine - T_loop) > 1e-9 * T_loop:
        raise ParameterError(f"T_loop must be an integer multiple of T_fine = {T_fine} s, got {T_loop}")
    ud = decimate(u_fine, M)
    vd = verify_profile(params, ud, T_loop, t_after)
    vl = verify_profile(params, u_loop, T_loop, t_after)
    return ExportComparison(vd, vl, len(ud) * T_loop, len(check_finite_array(u_loop, "u_loop")) * T_loop)


def reference_run(params: TwoMassParameters, run, T: float, dt: float = 5e-6) -> np.ndarray:
    """Re-run a virtual experiment with an independent integrator (fine time stepping).

    The same per-sample friction and hold lengths as the testbed
    (:class:`~workbook.partII.experiments.testbed.RunPlant`), but every sample integrated
    by :func:`~workbook.partII.simulate_timestepping` (symplectic Euler with a
    Karnopp stick band, ``O(dt)``) instead of the event-driven simulator.

    Parameters
    ----------
    params : TwoMassParameters
    run : VirtualRun
        The run to repeat (its draw and its input samples).
    T : float
        Loop sampling time (s).
    dt : float
        Integration step (s); marginal stick/slip decisions need ``dt <= 1e-5``.

    Returns
    -------
    ndarray, shape (4, len(run.u) + 1)
        States at the ends of the samples.
    """
    rp = RunPlant(params, run.draw, T)
    x = np.zeros(4)
    out = [x]
    for k, uk in enumerate(run.u):
        pk, _ = rp.plant_at(float(x[0]))
        x = simulate_timestepping(pk, [float(uk)], float(rp.lengths[k]), check_positive(dt, "dt"), x0=x)[1][:, -1]
        out.append(x)
    return np.array(out).T


# -- statistics over runs and testbeds ---------------------------------------------------------

#: Statistics of the final errors that :func:`bootstrap_statistics` and :class:`SeedStudy` report.
STATISTICS = ("q25", "median", "q75", "spread")


def error_statistics(errors) -> dict:
    """Quartiles, median and spread of steady-state errors.

    Parameters
    ----------
    errors : array_like
        Final errors ``theta1 - x_f`` (rad), at least 2.

    Returns
    -------
    dict
        ``{"q25", "median", "q75", "spread"}`` (rad); quartiles by linear
        interpolation (``numpy.quantile``), spread = max - min.
    """
    e = check_finite_array(errors, "errors").ravel()
    if len(e) < 2:
        raise ParameterError(f"errors needs at least 2 values, got {len(e)}")
    q25, med, q75 = np.quantile(e, [0.25, 0.5, 0.75])
    return {"q25": float(q25), "median": float(med), "q75": float(q75), "spread": float(np.ptp(e))}


@dataclass(frozen=True)
class BootstrapInterval:
    """A statistic and its percentile bootstrap interval.

    Attributes
    ----------
    estimate : float
        The statistic of the sample (rad).
    lo, hi : float
        Percentile interval of the resampled statistic (rad).
    level : float
        Two-sided level of the interval (e.g. 0.9).
    n_boot : int
        Number of resamples.
    """

    estimate: float
    lo: float
    hi: float
    level: float
    n_boot: int


def bootstrap_statistics(errors, n_boot: int = 2000, level: float = 0.9, seed: int = 0) -> dict:
    """Percentile bootstrap intervals of :func:`error_statistics`, seeded.

    A 1-D ``errors`` (the runs of one testbed) is resampled run by run. A 2-D
    ``errors[testbed, run]`` is resampled **testbed by testbed** (a cluster
    bootstrap: whole rows drawn with replacement, statistics of the pooled
    runs), so the interval includes the differences between testbeds
    (the stiffness bias) that resampling the runs of one testbed cannot see.

    The percentile bootstrap of the spread (max - min) is biased low: no
    resample reaches beyond the sample's extremes, so its interval lies at or
    below the sample's spread. Read it as a lower bound on the uncertainty.

    Parameters
    ----------
    errors : array_like, shape (n_runs,) or (n_testbeds, n_runs)
        Final errors (rad).
    n_boot : int
        Number of resamples, ``>= 100``.
    level : float
        Two-sided level, in ``(0, 1)``.
    seed : int
        Seed of the resampling.

    Returns
    -------
    dict
        ``{statistic: BootstrapInterval}`` for :data:`STATISTICS`.
    """
    e = check_finite_array(errors, "errors")
    if e.ndim not in (1, 2) or e.shape[0] < 2:
        raise ParameterError(f"errors must be 1-D (runs) or 2-D (testbeds, runs) with at least 2 rows, "
                             f"got shape {e.shape}")
    n_boot = check_int(n_boot, "n_boot", 100)
    if not 0 < float(level) < 1:
        raise ParameterError(f"level must be in (0, 1), got {level}")
    rng = np.random.default_rng(check_int(seed, "seed", 0))
    idx = rng.integers(0, e.shape[0], size=(n_boot, e.shape[0]))
    samples = e[idx].reshape(n_boot, -1)
    q = np.quantile(samples, [0.25, 0.5, 0.75], axis=1)
    boot = {"q25": q[0], "median": q[1], "q75": q[2], "spread": np.ptp(samples, axis=1)}
    est = error_statistics(e)
    a = (1 - float(level)) / 2
    return {k: BootstrapInterval(est[k], float(np.quantile(boot[k], a)), float(np.quantile(boot[k], 1 - a)),
                                 float(level), n_boot) for k in STATISTICS}


def variance_split(errors) -> dict:
    """Law of total variance of ``errors[testbed, run]``: within testbeds + between testbeds.

    With equal runs per testbed and population variances (``ddof = 0``),
    ``total = within + between`` exactly, where ``within`` is the mean over
    testbeds of the variance of their runs and ``between`` the variance of the
    testbed means. Per-run sources make ``within``; a per-testbed bias (the
    stiffness) makes ``between``, on top of the sampling noise of the means,
    about ``within / n_runs``.

    Parameters
    ----------
    errors : array_like, shape (n_testbeds, n_runs)
        Final errors (rad).

    Returns
    -------
    dict
        ``{"total", "within", "between", "between_sampling", "between_excess"}`` (rad^2);
        ``between_sampling = within / (n_runs - 1)`` is the expected variance of
        the means without any bias (unbiased estimate),
        ``between_excess = between - between_sampling``.
    """
    e = check_finite_array(errors, "errors")
    if e.ndim != 2 or e.shape[0] < 2 or e.shape[1] < 2:
        raise ParameterError(f"errors must be 2-D (testbeds, runs), at least 2 x 2, got shape {e.shape}")
    within = float(np.mean(np.var(e, axis=1)))
    between = float(np.var(e.mean(axis=1)))
    sampling = within / (e.shape[1] - 1)
    return {"total": float(np.var(e)), "within": within, "between": between, "between_sampling": sampling,
            "between_excess": between - sampling}


@dataclass
class SeedStudy:
    """The same designs on several virtual testbeds (seeds).

    Attributes
    ----------
    seeds : tuple of int
    errors : dict
        ``{design: ndarray (n_seeds, n_runs)}`` of final errors (rad).
    stiffness : ndarray
        Stiffness scale ``1 + e_k`` of each testbed.
    n_runs : int
    """

    seeds: tuple
    errors: dict
    stiffness: np.ndarray
    n_runs: int

    def statistics(self, design: str) -> dict:
        """Per-testbed :func:`error_statistics`, mean, min and max, as arrays over :attr:`seeds`.

        Parameters
        ----------
        design : str
            A key of :attr:`errors`.

        Returns
        -------
        dict
            ``{statistic: ndarray (n_seeds,)}`` (rad) for :data:`STATISTICS`,
            ``"mean"``, ``"min"`` and ``"max"``.
        """
        e = self.errors[check_names([design], self.errors, "design")[0]]
        rows = [error_statistics(r) for r in e]
        out = {k: np.array([r[k] for r in rows]) for k in STATISTICS}
        out.update(mean=e.mean(axis=1), min=e.min(axis=1), max=e.max(axis=1))
        return out

    def rank(self, design: str, statistic: str = "spread", seed: int = 0) -> int:
        """Rank of testbed ``seed`` by ``statistic``, 1 = largest.

        Parameters
        ----------
        design : str
        statistic : str
            One of :data:`STATISTICS`, ``"mean"``, ``"min"`` or ``"max"``.
        seed : int
            One of :attr:`seeds`.

        Returns
        -------
        int
            ``1 + `` the number of testbeds with a strictly larger value.
        """
        if seed not in self.seeds:
            raise ParameterError(f"seed must be one of {self.seeds}, got {seed}")
        v = self.statistics(design)[check_names([statistic], STATISTICS + ("mean", "min", "max"), "statistic")[0]]
        return 1 + int(np.sum(v > v[self.seeds.index(seed)]))

    def variance_split(self, design: str) -> dict:
        """:func:`variance_split` of the design's errors (rad^2).

        Parameters
        ----------
        design : str

        Returns
        -------
        dict
        """
        return variance_split(self.errors[check_names([design], self.errors, "design")[0]])


def seed_study(params: TwoMassParameters, profiles: dict, seeds=range(10), n_runs: int = 25,
               variation=None, t_after: float = 1.0, known: dict | None = None) -> SeedStudy:
    """Run the virtual testbed of every seed in ``seeds`` (:func:`~workbook.partII.experiments.testbed.virtual_experiments`).

    Parameters
    ----------
    params : TwoMassParameters
    profiles : dict
        ``{design: (u, T)}``.
    seeds : iterable of int
        Testbeds (distinct, ``>= 0``), at least 2.
    n_runs : int
        Runs per testbed.
    variation : Variation, optional
    t_after : float
        Logged time after each profile (s).
    known : dict, optional
        ``{seed: Experiments}`` already run with the same profiles, runs and
        variation (reused, not re-simulated).

    Returns
    -------
    SeedStudy
    """
    seeds = tuple(check_int(s, "seeds", 0) for s in seeds)
    if len(seeds) < 2 or len(set(seeds)) != len(seeds):
        raise ParameterError(f"seeds must be at least 2 distinct seeds, got {seeds}")
    n_runs = check_int(n_runs, "n_runs", 2)
    var = Variation() if variation is None else variation
    known = {} if known is None else dict(known)
    errs = {d: [] for d in profiles}
    for s in seeds:
        ex = known.get(s)
        if ex is None or ex.seed != s or ex.variation != var or any(len(ex.runs.get(d, ())) != n_runs for d in profiles):
            ex = virtual_experiments(params, profiles, n_runs=n_runs, seed=s, variation=var, t_after=t_after)
        for d in profiles:
            errs[d].append(ex.final_errors(d))
    return SeedStudy(seeds, {d: np.array(v) for d, v in errs.items()},
                     np.array([shared_stiffness(var, s) for s in seeds]), n_runs)


#: The sources of variation, by the field of :class:`~workbook.partII.experiments.testbed.Variation` that sizes them.
SOURCES = {"friction level": "friction_sigma", "warpage": "warpage_max", "jitter": "jitter_sigma",
           "stiffness": "stiffness_max"}
#: The sources drawn per run (they scatter the runs of one testbed).
PER_RUN = ("friction level", "warpage", "jitter")


@dataclass
class SourceScatter:
    """Which variation makes the scatter within a testbed, and which shifts it.

    Attributes
    ----------
    within : dict
        ``{configuration: {design: variance}}`` (rad^2) of the final errors of
        the runs of one testbed: ``"all"`` (every source), ``"<source> alone"``
        and ``"all but <source>"`` for the per-run sources (stiffness error
        off in those, so ``"all but stiffness"`` is the three per-run sources).
        Same runs (common random numbers) in every configuration.
    shift : dict
        ``{design: ndarray}``: final error (rad) of each testbed with the
        stiffness bias alone (all its runs end there).
    stiffness : ndarray
        Stiffness scale of each testbed of :attr:`shift_seeds`.
    seed : int
        Testbed of :attr:`within`.
    n_runs : int
    shift_seeds : tuple of int
    """

    within: dict
    shift: dict
    stiffness: np.ndarray
    seed: int
    n_runs: int
    shift_seeds: tuple

    def shift_variance(self, design: str) -> float:
        """Variance (rad^2, ``ddof = 0``) over the testbeds of the shift from the stiffness bias alone.

        Parameters
        ----------
        design : str

        Returns
        -------
        float
        """
        return float(np.var(self.shift[check_names([design], self.shift, "design")[0]]))

    def dominant(self, design: str) -> str:
        """The per-run source with the largest variance alone.

        Parameters
        ----------
        design : str

        Returns
        -------
        str
            One of :data:`PER_RUN`.
        """
        return max(PER_RUN, key=lambda s: self.within[f"{s} alone"][design])


def scatter_sources(params: TwoMassParameters, profiles: dict, n_runs: int = 10, seed: int = 1,
                    shift_seeds=range(10), variation=None, t_after: float = 1.0) -> SourceScatter:
    """Variance of the final errors with each source alone, all but one, and all (:class:`SourceScatter`).

    Within one testbed (``seed``, ``n_runs`` runs): the per-run sources
    (:data:`PER_RUN`) alone and all but one, with the stiffness error off, and
    all four sources. Between testbeds: the stiffness bias alone on each of
    ``shift_seeds`` (one run each: with nothing else varied every run of a
    testbed is the same).

    Parameters
    ----------
    params : TwoMassParameters
    profiles : dict
        ``{design: (u, T)}``.
    n_runs : int
        Runs of the testbed ``seed``, ``>= 2``.
    seed : int
        Testbed of the within-testbed study.
    shift_seeds : iterable of int
        Testbeds of the stiffness shift, at least 2.
    variation : Variation, optional
        Sizes of the sources (default :class:`~workbook.partII.experiments.testbed.Variation`).
    t_after : float
        Logged time after each profile (s).

    Returns
    -------
    SourceScatter
    """
    var = Variation() if variation is None else variation
    n_runs = check_int(n_runs, "n_runs", 2)
    shift_seeds = tuple(check_int(s, "shift_seeds", 0) for s in shift_seeds)
    if len(shift_seeds) < 2:
        raise ParameterError(f"shift_seeds must hold at least 2 seeds, got {shift_seeds}")

    def only(names):
        return replace(var, **{f: (getattr(var, f) if s in names else 0.0) for s, f in SOURCES.items()})

    configs = {"all": var}
    configs.update({f"{s} alone": only({s}) for s in PER_RUN})
    configs.update({f"all but {s}": only(set(PER_RUN) - {s}) for s in PER_RUN})
    configs["all but stiffness"] = only(set(PER_RUN))
    within = {}
    for name, v in configs.items():
        ex = virtual_experiments(params, profiles, n_runs=n_runs, seed=seed, variation=v, t_after=t_after)
        within[name] = {d: float(np.var(ex.final_errors(d))) for d in profiles}
    vk = only({"stiffness"})
    shift = {d: [] for d in profiles}
    for s in shift_seeds:
        ex = virtual_experiments(params, profiles, n_runs=1, seed=s, variation=vk, t_after=t_after)
        for d in profiles:
            shift[d].append(ex.final_errors(d)[0])
    return SourceScatter(within, {d: np.array(v) for d, v in shift.items()},
                         np.array([shared_stiffness(vk, s) for s in shift_seeds]), seed, n_runs, shift_seeds)


def spring_effect(params: TwoMassParameters, profiles: dict, k_scales=(0.95, 1.05), seed: int = 0,
                  n_runs: int = 25, variation=None, t_after: float = 1.0) -> dict:
    """The runs of testbed ``seed`` again, each with another spring: the effect of the stiffness bias.

    Friction level, warpage and jitter of every run are those of
    :func:`~workbook.partII.experiments.testbed.draw_run` ``(variation, seed, i)``
    (common random numbers); only the stiffness scale is replaced by each of
    ``k_scales``. The difference between two scales is what the testbed's
    spring does to the same runs, with every other source acting.

    Parameters
    ----------
    params : TwoMassParameters
    profiles : dict
        ``{design: (u, T)}``.
    k_scales : sequence of float
        Stiffness scales ``1 + e_k`` (-), each in ``(0.5, 1.5)``.
    seed : int
        Testbed whose runs are repeated.
    n_runs : int
        Runs of the testbed.
    variation : Variation, optional
    t_after : float
        Logged time after each profile (s).

    Returns
    -------
    dict
        ``{k_scale: {design: ndarray (n_runs,)}}`` of final errors (rad).
    """
    var = Variation() if variation is None else variation
    ks = [float(check_finite_array(k, "k_scales")) for k in k_scales]
    if not ks or any(not 0.5 < k < 1.5 for k in ks):
        raise ParameterError(f"k_scales must be stiffness scales in (0.5, 1.5), got {list(k_scales)}")
    n_runs = check_int(n_runs, "n_runs", 1)
    draws = [draw_run(var, seed, i) for i in range(n_runs)]
    return {k: {d: np.array([virtual_run(params, u, T, replace(r, stiffness_scale=k), t_after, var).final_error
                             for r in draws]) for d, (u, T) in profiles.items()} for k in ks}
