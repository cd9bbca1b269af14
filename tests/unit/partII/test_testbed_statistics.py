"""The virtual testbed's statistics: one stiffness per testbed, bootstrap intervals, sources of the scatter,
and the spread ratio of the pulse correction (notebooks 14 and 15)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import binom

from workbook.core.errors import ParameterError, ParameterTypeError
from workbook.partII import decimate, load_two_mass, min_time, perturbed_plant, verify_profile
from workbook.partII.experiments.feedback import PulseFeedback
from workbook.partII.experiments.feedback_runs import feedback_experiments
from workbook.partII.experiments.testbed import (ENCODER_RESOLUTION, Variation, draw_run, shared_stiffness,
                                                 virtual_experiments)
from workbook.partII.experiments.testbed_study import (PER_RUN, bootstrap_statistics, error_statistics,
                                                       scatter_sources, seed_study, variance_split)


@pytest.fixture(scope="module")
def params():
    return load_two_mass()


@pytest.fixture(scope="module")
def u5(params):
    """The nominal 1 ms LP exported to the 5 ms loop."""
    return decimate(min_time(params).u, 5)


# -- one spring per testbed ----------------------------------------------------------------------

def test_stiffness_is_one_per_testbed_and_differs_between_testbeds():
    v = Variation()
    for seed in (0, 1, 7):
        ks = {draw_run(v, seed, i).stiffness_scale for i in range(25)}
        assert ks == {shared_stiffness(v, seed)}                      # one spring in all 25 runs
        assert len({draw_run(v, seed, i).friction_scale for i in range(25)}) == 25   # friction: per run
        assert len({draw_run(v, seed, i).phase for i in range(25)}) == 25            # warpage phase: per run
    k = [shared_stiffness(v, s) for s in range(10)]
    assert len(set(k)) == 10 and all(abs(x - 1) <= v.stiffness_max for x in k)
    assert shared_stiffness(Variation.none(), 3) == 1.0


def test_the_testbed_stream_is_not_a_run_stream():
    # [seed] and [seed, 0] seed the same generator; the stiffness has a stream of its own
    v = Variation()
    for seed in range(5):
        e_k = (shared_stiffness(v, seed) - 1) / v.stiffness_max
        assert not np.isclose(e_k, np.random.default_rng([seed, 0]).uniform(-1, 1))
        assert np.isclose(e_k, np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,))).uniform(-1, 1),
                          rtol=1e-12, atol=1e-14)


def test_draws_are_deterministic_and_the_per_run_draws_ignore_the_stiffness_size():
    v, v2 = Variation(), Variation(stiffness_max=0.2)
    a, b, c = draw_run(v, 4, 9), draw_run(v, 4, 9), draw_run(v2, 4, 9)
    assert (a.friction_scale, a.warpage, a.phase, a.stiffness_scale) == (b.friction_scale, b.warpage, b.phase,
                                                                         b.stiffness_scale)
    assert np.array_equal(a.jitter, b.jitter)
    assert (a.friction_scale, a.warpage, a.phase) == (c.friction_scale, c.warpage, c.phase)
    assert np.array_equal(a.jitter, c.jitter)
    assert np.isclose(c.stiffness_scale - 1, 4 * (a.stiffness_scale - 1), rtol=1e-12)   # the same draw, scaled


def test_same_seed_same_runs(params, u5):
    kw = dict(n_runs=3, seed=2, t_after=0.3)
    e1 = virtual_experiments(params, {"n": (u5, 0.005)}, **kw)
    e2 = virtual_experiments(params, {"n": (u5, 0.005)}, **kw)
    assert np.array_equal(e1.final_errors("n"), e2.final_errors("n"))
    assert all(np.array_equal(r1.x, r2.x) for r1, r2 in zip(e1.runs["n"], e2.runs["n"]))


def test_stiffness_alone_shifts_the_testbed_without_scatter(params, u5):
    v = Variation(0.0, 0.0, 0.05, 0.0)
    e = virtual_experiments(params, {"n": (u5, 0.005)}, n_runs=4, seed=3, variation=v, t_after=1.0).final_errors("n")
    assert np.ptp(e) == 0.0                                            # all runs alike: no scatter
    # second method: the deterministic plant with that stiffness error
    pl = perturbed_plant(params, k_err=shared_stiffness(v, 3) - 1, f_err=0.0)
    ref = verify_profile(params, u5, 0.005, t_after=1.0, plant=pl).rest_theta1 - params.x_f
    assert abs(e[0] - ref) < 1e-9


# -- bootstrap -------------------------------------------------------------------------------------

def test_statistics_are_numpy_quantiles():
    e = np.array([0.3, -0.1, 0.2, 0.05, -0.2])
    s = error_statistics(e)
    assert s["median"] == 0.05 and s["q25"] == -0.1 and s["q75"] == 0.2 and np.isclose(s["spread"], 0.5)
    with pytest.raises(ParameterError, match="at least 2"):
        error_statistics([1.0])


def test_bootstrap_contains_the_sample_statistic_and_is_seeded():
    e = np.random.default_rng(5).normal(0.0, 0.1, 25)
    b = bootstrap_statistics(e, n_boot=2000, level=0.9, seed=3)
    for k in ("q25", "median", "q75"):
        assert b[k].lo <= b[k].estimate <= b[k].hi, k
    assert b["spread"].hi <= b["spread"].estimate + 1e-15              # no resample beyond the extremes
    assert b["median"].n_boot == 2000 and b["median"].level == 0.9
    assert bootstrap_statistics(e, 2000, 0.9, 3) == b                  # seeded


def test_bootstrap_equals_a_brute_force_resampling():
    e = np.random.default_rng(6).normal(0.0, 0.1, 12)
    b = bootstrap_statistics(e, n_boot=300, level=0.8, seed=9)
    rng = np.random.default_rng(9)
    idx = rng.integers(0, len(e), size=(300, len(e)))                   # the same draws, one resample at a time
    med = [np.median([e[j] for j in row]) for row in idx]
    spread = [max(e[row]) - min(e[row]) for row in idx]
    assert np.isclose(b["median"].lo, np.quantile(med, 0.1)) and np.isclose(b["median"].hi, np.quantile(med, 0.9))
    assert np.isclose(b["spread"].lo, np.quantile(spread, 0.1))


def test_bootstrap_median_interval_matches_the_exact_binomial_distribution():
    # n odd: the resampled median is <= x_(j) iff at least (n + 1) / 2 draws are <= x_(j), P = binom.sf
    n = 25
    x = np.sort(np.random.default_rng(1).normal(0, 1, n))
    cdf = binom.sf((n + 1) // 2 - 1, n, np.arange(1, n + 1) / n)       # P(median* <= x_(j)), j = 1..n
    lo_exact, hi_exact = x[np.searchsorted(cdf, 0.05)], x[np.searchsorted(cdf, 0.95)]
    b = bootstrap_statistics(x, n_boot=20000, level=0.9, seed=0)["median"]
    j_lo, j_hi = np.searchsorted(x, b.lo), np.searchsorted(x, b.hi)
    assert abs(j_lo - np.searchsorted(x, lo_exact)) <= 1 and abs(j_hi - np.searchsorted(x, hi_exact)) <= 1


def test_bootstrap_interval_shrinks_with_more_runs():
    rng = np.random.default_rng(2)
    w = {n: (lambda b: b.hi - b.lo)(bootstrap_statistics(rng.normal(0, 0.1, n), 2000, 0.9, 0)["median"])
         for n in (25, 400)}
    assert w[400] < 0.5 * w[25]                                        # about 1 / sqrt(16) = 0.25 expected


def test_cluster_bootstrap_resamples_whole_testbeds():
    row = np.random.default_rng(3).normal(0, 0.1, 10)
    b = bootstrap_statistics(np.tile(row, (6, 1)), n_boot=500, seed=1)   # identical testbeds: nothing to resample
    assert all(np.isclose(b[k].lo, b[k].estimate) and np.isclose(b[k].hi, b[k].estimate) for k in ("q25", "median"))
    with pytest.raises(ParameterError, match="level"):
        bootstrap_statistics(row, level=1.0)
    with pytest.raises(ParameterError, match="n_boot"):
        bootstrap_statistics(row, n_boot=10)


def test_variance_split_sums_and_finds_a_testbed_bias():
    rng = np.random.default_rng(4)
    bias = rng.uniform(-0.05, 0.05, 400)                                # a per-testbed shift
    e = bias[:, None] + rng.normal(0, 0.1, (400, 25))
    s = variance_split(e)
    assert np.isclose(s["total"], s["within"] + s["between"], rtol=1e-12, atol=0)   # law of total variance
    assert abs(s["within"] - 0.01 * 24 / 25) < 0.05 * 0.01
    assert abs(s["between_excess"] - 0.1 ** 2 / 12) < 0.25 * 0.1 ** 2 / 12          # var of U[-0.05, 0.05]
    s0 = variance_split(rng.normal(0, 0.1, (400, 25)))                  # no bias: only sampling noise
    assert abs(s0["between_excess"]) < 0.25 * s0["between_sampling"]


# -- sources of the scatter and the seed study -----------------------------------------------------

def test_scatter_sources_small_case(params, u5):
    prof = {"n": (u5, 0.005)}
    sc = scatter_sources(params, prof, n_runs=3, seed=1, shift_seeds=(0, 1, 2), t_after=0.5)
    assert set(sc.within) == {"all", "all but stiffness", *(f"{s} alone" for s in PER_RUN),
                              *(f"all but {s}" for s in PER_RUN)}
    assert all(v["n"] >= 0 for v in sc.within.values())
    assert sc.dominant("n") in PER_RUN
    assert len(sc.shift["n"]) == 3 and np.isclose(sc.shift_variance("n"), np.var(sc.shift["n"]))
    # the "all but stiffness" configuration is the default variation without the stiffness error
    v = replace(Variation(), stiffness_max=0.0)
    e = virtual_experiments(params, prof, n_runs=3, seed=1, variation=v, t_after=0.5).final_errors("n")
    assert np.isclose(sc.within["all but stiffness"]["n"], np.var(e), rtol=1e-12)


def test_seed_study_reuses_a_known_testbed(params, u5):
    prof = {"n": (u5, 0.005)}
    ex0 = virtual_experiments(params, prof, n_runs=3, seed=0, t_after=0.5)
    st = seed_study(params, prof, seeds=(0, 1), n_runs=3, t_after=0.5, known={0: ex0})
    assert np.array_equal(st.errors["n"][0], ex0.final_errors("n"))
    assert np.array_equal(st.errors["n"][1],
                          virtual_experiments(params, prof, n_runs=3, seed=1, t_after=0.5).final_errors("n"))
    assert st.rank("n", "spread", 0) in (1, 2) and np.allclose(st.stiffness, [shared_stiffness(Variation(), s)
                                                                              for s in (0, 1)])
    with pytest.raises(ParameterError, match="seeds"):
        seed_study(params, prof, seeds=(0, 0))
    with pytest.raises(ParameterTypeError):
        shared_stiffness("default", 0)


# -- the spread ratio of the pulse correction ------------------------------------------------------

def test_closed_spread_is_set_by_the_band(params, u5):
    fb = PulseFeedback(band=0.01)
    st = feedback_experiments(params, u5, 0.005, n_runs=6, seed=0, feedback=fb)
    s = st.summary()
    assert s["all_in_band"]
    ec = st.final_errors                                               # floored encoder: error in [-band, band + q)
    assert np.all(ec >= -fb.band - 1e-12) and np.all(ec < fb.band + ENCODER_RESOLUTION)
    assert s["closed_spread"] < 2 * fb.band + ENCODER_RESOLUTION
    assert s["spread_ratio"] <= s["spread_bound"]
    assert np.isclose(s["spread_ratio"], s["band_fill"] * s["band_ratio"], rtol=1e-12)
    assert np.isclose(s["band_ratio"], 2 * fb.band / np.ptp(st.open_errors), rtol=1e-12)
    assert 1 / s["spread_ratio"] >= np.ptp(st.open_errors) / (2 * fb.band + ENCODER_RESOLUTION)   # reduction factor


# -- the statements of notebooks 14 and 15 ---------------------------------------------------------

@pytest.fixture(scope="module")
def designs(params):
    from workbook.partII.experiments.testbed_study import paper_profiles
    prof = paper_profiles(params)
    return {"nominal": prof["nominal"], "robust": prof["robust"]}


@pytest.fixture(scope="module")
def ten_testbeds(params, designs):
    """Seeds 0-9, 25 runs each, both designs (about 20 s)."""
    return seed_study(params, designs, seeds=range(10), n_runs=25)


def _alone_slope(params, u, T, design_k=(-0.05, 0.05)):
    """d(theta1 - x_f)/d e_k (rad per unit) with the stiffness alone, from deterministic plants on a grid."""
    e = np.linspace(*design_k, 11)
    y = [verify_profile(params, u, T, t_after=1.0, plant=perturbed_plant(params, k_err=ek, f_err=0.0)).rest_theta1
         for ek in e]
    return np.polyfit(e, y, 1)[0]


@pytest.mark.slow
def test_14_section5_warpage_dominates_and_the_spring_shifts_the_nominal_testbed(params, designs, ten_testbeds):
    from workbook.partII.experiments.testbed_study import spring_effect
    sc = scatter_sources(params, designs, n_runs=10, seed=1, shift_seeds=range(10))
    slope = {}
    for d in designs:
        w = {k: v[d] for k, v in sc.within.items()}
        assert sc.dominant(d) == "warpage"                                          # largest alone
        assert sorted(PER_RUN, key=lambda s: w[f"all but {s}"]) == ["warpage", "friction level", "jitter"]
        assert w["friction level alone"] > w["jitter alone"]                         # friction second
        assert w["jitter alone"] < 0.05 * w["all"]                                   # jitter adds little
        assert sum(w[f"{s} alone"] for s in PER_RUN) > w["all"]                      # they add to more than all
        alone = _alone_slope(params, *designs[d])                                   # second method: a grid of plants
        assert np.isclose(np.polyfit(sc.stiffness - 1, sc.shift[d], 1)[0], alone, rtol=0.2)
        assert 1e-3 < abs(alone) / 100 < 5e-3                                        # a few mrad per % of k
        slope[d] = alone
    se = spring_effect(params, designs, k_scales=(0.95, 1.05), seed=0, n_runs=25)
    moved = {d: (se[1.05][d].mean() - se[0.95][d].mean()) / 0.10 for d in designs}
    assert abs(moved["nominal"]) > 2 * abs(slope["nominal"])                       # more than twice as much
    assert 0.7 < moved["robust"] / slope["robust"] < 1.3                            # about as much as alone
    assert abs(moved["robust"]) < abs(moved["nominal"])
    ex0 = ten_testbeds.errors["nominal"][0]
    assert np.mean(se[0.95]["nominal"] > 0) >= np.mean(ex0 > 0) + 0.2               # softer: many more beyond
    # a second method: across ten testbeds (other runs, other springs) the nominal mean follows the spring
    ek, m = ten_testbeds.stiffness - 1, ten_testbeds.statistics("nominal")["mean"]
    assert np.corrcoef(ek, m)[0, 1] < -0.5
    assert np.polyfit(ek, m, 1)[0] < 2 * slope["nominal"] < 0


@pytest.mark.slow
def test_14_section6_bootstrap_and_other_testbeds(params, designs, ten_testbeds):
    six = replace(ten_testbeds, seeds=ten_testbeds.seeds[:6],
                  errors={d: e[:6] for d, e in ten_testbeds.errors.items()}, stiffness=ten_testbeds.stiffness[:6])
    outside = {}
    for d in designs:
        b0 = bootstrap_statistics(six.errors[d][0], n_boot=2000, level=0.9, seed=0)
        st = six.statistics(d)
        outside[d] = {k: int(np.sum((st[k] < b0[k].lo) | (st[k] > b0[k].hi))) for k in ("q25", "median")}
        assert b0["spread"].hi == b0["spread"].estimate                            # cannot reach above it
        assert six.rank(d, "spread", 0) == 1                                       # largest of six
        assert ten_testbeds.statistics(d)["spread"].max() > b0["spread"].estimate  # over ten, some spread further
        split = six.variance_split(d)
        assert np.isclose(split["total"], split["within"] + split["between"], rtol=1e-12)
    assert outside["nominal"]["q25"] >= 2 and outside["nominal"]["median"] >= 2     # misses several
    b0 = bootstrap_statistics(six.errors["nominal"][0], n_boot=2000, level=0.9, seed=0)["median"]
    med = six.statistics("nominal")["median"]
    assert np.all(six.stiffness[(med < b0.lo) | (med > b0.hi)] < 1)                 # those with a softer spring
    assert sum(outside["robust"].values()) <= 3                                     # holds most of them
    for st in (six, ten_testbeds):
        assert st.variance_split("nominal")["between"] > st.variance_split("nominal")["between_sampling"]
        assert st.variance_split("robust")["between"] <= st.variance_split("robust")["between_sampling"]
    e = ten_testbeds.errors["nominal"]                                              # two groups of runs
    beyond = np.mean(e > 0, axis=1)
    assert np.all((beyond >= 0.1) & (beyond <= 0.5))
    q = ten_testbeds.statistics("nominal")
    assert np.ptp(q["q75"]) > 2 * np.ptp(q["q25"])                                 # the upper quartile jumps
    ranges = {d: np.ptp(ten_testbeds.errors[d][0]) for d in designs}                # section 7: robust the wider
    assert ranges["robust"] > ranges["nominal"]


@pytest.mark.slow
def test_15_the_band_sets_the_corrected_spread(params, designs):
    u, T = designs["nominal"]
    for band, seed in ((0.005, 0), (0.01, 0), (0.02, 0), (0.01, 1)):
        s = feedback_experiments(params, u, T, n_runs=25, seed=seed, feedback=PulseFeedback(band=band)).summary()
        assert s["all_in_band"], (band, seed)
        assert s["closed_spread"] < 2 * band + ENCODER_RESOLUTION
        assert 0.6 < s["band_fill"] < 1 + ENCODER_RESOLUTION / (2 * band)
        assert s["spread_ratio"] < s["spread_bound"]
        assert abs(np.log(s["spread_ratio"] / s["band_ratio"])) < np.log(1 / 0.6)   # ratio ~ 2 band / open spread
    fine = feedback_experiments(params, u, T, n_runs=25, seed=0, feedback=PulseFeedback(band=1e-3)).summary()
    assert not fine["all_in_band"] and fine["band_fill"] > 1 + ENCODER_RESOLUTION / 2e-3   # no longer bounded
