"""The baseline study of notebook 07 (hence the name): PD, PID, bang-bang, sliding mode, tuned, against the impulse law.

The robust baselines of :mod:`workbook.partI.baselines` are tuned under one
budget on each plant set (the damped mass, the virtual linear axis) and
compared with the impulse law by the metrics of :mod:`workbook.partI.comparison`.

* :func:`mass_setup`: the damped unit mass of the numerical example (Sec. III)
  with the damping range ``[D_min, D_max]``: constant ``D_min``, constant
  ``D_max`` and the time-varying ``D(t)`` of the example; actuator limit of
  the ``partI_studies`` set.
* :func:`axis_setup`: seeded runs of the virtual linear axis (Sec. IV; friction
  level, ripple, secondary mode vary), encoder measurement, ``|u| <= 1.5 N m``.
* :func:`run_study`: tune every family (:func:`~workbook.partI.comparison.tune`),
  pick two parameter sets per family, the fastest and the fastest within the
  impulse law's control norm (optionally refined coarse-to-fine,
  :func:`~workbook.partI.comparison.refine`), and compare all of them with
  the impulse law; the runs are kept (:attr:`StudyResult.runs`) for other
  bands and for the wear measures.
* :func:`refinement_check`: the norm-matched sets once more with a grid twice
  as fine, and whether the ranking at equal control norm changes.
* :class:`FineStepPlant`: any plant integrated by RK4 sub-steps of its
  right-hand side, the second method that checks the tables.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..core.errors import ParameterError
from ..core.plant import Plant
from ..core.validate import check_int
from .linear_axis import PulseModulatedController, draw_runs, load_linear_axis
from .comparison import baseline_families, compare, refine, rows_from_runs, simulate_all, tune
from .controller import SampledImpulseController
from .example import numerical_example
from .plant import DampedMass
from .pulses import PulseModulator
from .study_settings import load_study_settings

__all__ = ["Setup", "mass_setup", "axis_setup", "StudyResult", "run_study", "refinement_check", "FineStepPlant"]


@dataclass
class Setup:
    """One comparison set-up: the uncertainty set, the start, the controllers to tune and the impulse law.

    Attributes
    ----------
    name : str
        Plant name for tables.
    plants : list of Plant
        The uncertainty set.
    labels : list of str
        One label per plant.
    x0 : callable
        ``x0(plant)``: initial state.
    t_final, dt, band : float
        Horizon (s), sample time (s), settling band (length unit).
    families : list of Candidate
        Robust controllers with their grids.
    impulse : dict
        ``{name: factory}`` of the impulse law (one per alpha).
    units : dict
        Units of the metrics (``length``, ``input`` and ``input_integral``, the unit of ∫|u| dt).
    tune_plants : list of Plant
        The plants used for tuning (default all).
    deadband : float
        Position dead band of the impulse law (length unit): where it stops by design.
    u_max : float
        Actuator limit of every controller (input unit).
    """

    name: str
    plants: list
    labels: list
    x0: object
    t_final: float
    dt: float
    band: float
    families: list
    impulse: dict
    units: dict
    tune_plants: list = field(default_factory=list)
    deadband: float = math.nan
    u_max: float = math.nan


def mass_setup(settings=None) -> Setup:
    """The damped mass of Sec. III under ``D_min``, ``D_max`` and the example's ``D(t)``.

    Parameters
    ----------
    settings : ParameterSet, optional
        Default :func:`~workbook.partI.study_settings.load_study_settings`.

    Returns
    -------
    Setup
        Impulse law with both alphas of Fig. 6, its pulses modulated under the
        same ``u_max`` (:class:`~workbook.partI.pulses.PulseModulator`).
    """
    s = settings or load_study_settings()
    ex = numerical_example()
    u_max = s.value("u_max_mass")
    plants = [DampedMass(ex.plant.D_min), DampedMass(ex.plant.D_max), ex.plant]
    labels = [f"D = {ex.plant.D_min:g} 1/s", f"D = {ex.plant.D_max:g} 1/s", "D(t) of Fig. 6 (ours)"]
    D_nom = 0.5 * (ex.plant.D_min + ex.plant.D_max)
    fams = baseline_families(u_max, ex.dt, D_nom, x_deadband=ex.x_deadband, v_deadband=ex.v_deadband)
    impulse = {f"impulse, alpha = {a:g}": (lambda a=a: PulseModulator(
        SampledImpulseController(ex.law(a, "sampled"), ex.dt), u_max=u_max)) for a in ex.alphas}
    return Setup("damped mass (Sec. III)", plants, labels, lambda p: ex.x0, s.value("comparison_t_final"),
                 ex.dt, ex.settle_band, fams, impulse, {"length": "m", "input": "m/s^2", "input_integral": "m/s"},
                 list(plants), ex.x_deadband, u_max)


def axis_setup(settings=None, substeps: int | None = None) -> Setup:
    """Seeded runs of the virtual linear axis from -0.6 mm at the paper's 50 mm/s.

    Parameters
    ----------
    settings : ParameterSet, optional
        Default :func:`~workbook.partI.study_settings.load_study_settings`.
    substeps : int, optional
        RK4 sub-steps per sample (default ``axis_substeps`` of the settings).

    Returns
    -------
    Setup
        Band: the backlash (20 um, motor side, as in notebook 05); the first
        two runs are the tuning set.
    """
    s = settings or load_study_settings()
    p = load_linear_axis()
    runs = draw_runs(p, int(s.value("axis_runs")), seed=0)
    n_sub = check_int(int(s.value("axis_substeps")) if substeps is None else substeps, "substeps", 1)
    plants = []
    for r in runs:
        pl = r.plant(p)
        pl.rk4_substeps = n_sub
        plants.append(pl)
    labels = [f"run {i}: Coulomb {r.coulomb:.0f} mm/s^2, f2 {r.f2:.0f} Hz" for i, r in enumerate(runs)]
    fams = baseline_families(p.u_max, p.dt, p.D, gain=p.gain, x_deadband=p.x_deadband, v_deadband=p.v_stop,
                             encoder=(p.resolution, p.v0))
    impulse = {f"impulse, alpha = {p.alpha:g}": lambda: PulseModulatedController(p, p.v0)}
    x0 = p.x0_list[0]
    return Setup("virtual linear axis (Sec. IV)", plants, labels, lambda pl: pl.start_state(x0, p.v0),
                 p.t_final, p.dt, p.backlash, fams, impulse, {"length": "mm", "input": "N m", "input_integral": "N m s"},
                 plants[:2], p.x_deadband, p.u_max)


@dataclass
class StudyResult:
    """Outcome of :func:`run_study`.

    Attributes
    ----------
    setup : Setup
        The set-up.
    tuned : dict
        ``{family: TuneResult}``.
    norm_budget : float
        Worst-case ``int |u| dt`` (over the tuning plants) of the most economical impulse law (input unit s).
    fast : dict
        ``{family: params}``: the fastest parameter sets.
    matched : dict
        ``{family: params or None}``: the fastest within ``norm_budget`` (None if none fits),
        after the refinement if there was one.
    rows : list of ComparisonRow
        :func:`~workbook.partI.comparison.compare` rows: impulse laws, then every
        family ``"<family> (fastest)"`` and ``"<family> (norm-matched)"`` (one row
        ``"<family> (fastest = norm-matched)"`` when both choices agree).
    refined : dict
        ``{family: RefineResult}`` of the families whose norm-matched set was
        refined (:func:`~workbook.partI.comparison.refine`); empty without refinement.
    runs : dict
        ``{row name: [SampledResult per plant]}``: the runs behind :attr:`rows`.
    """

    setup: Setup
    tuned: dict
    norm_budget: float
    fast: dict
    matched: dict
    rows: list
    refined: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)

    def rows_in_band(self, band: float) -> list:
        """The rows again with the settling time into another band (same runs, no new simulation).

        Parameters
        ----------
        band : float
            Settling band (length unit), > 0 (e.g. ``setup.deadband``).

        Returns
        -------
        list of ComparisonRow
        """
        return rows_from_runs(self.runs, band)

    def budget_impulse(self) -> str:
        """Name of the impulse law that sets the norm budget (the most economical one on the tuning plants).

        Returns
        -------
        str
            The key of ``setup.impulse`` with the smallest worst-case ``int |u| dt`` on ``setup.tune_plants``.
        """
        su = self.setup
        rows = compare(su.impulse, su.tune_plants, su.x0, su.t_final, su.dt, su.band)
        return min(rows, key=lambda r: r.metrics.abs_integral).controller

    def factories(self) -> dict:
        """``{row name: factory}`` of every controller in :attr:`rows`.

        Returns
        -------
        dict
        """
        out = dict(self.setup.impulse)
        for fam in self.setup.families:
            fast, matched = self.fast.get(fam.name), self.matched.get(fam.name)
            if fast is not None and fast == matched:          # one row when both choices agree
                out[f"{fam.name} (fastest = norm-matched)"] = (lambda f=fam, p=fast: f.make(**p))
                continue
            for tag, chosen in (("fastest", fast), ("norm-matched", matched)):
                if chosen is not None:
                    out[f"{fam.name} ({tag})"] = (lambda f=fam, p=chosen: f.make(**p))
        return out


def run_study(setup: Setup, budget: int = 12, seed: int = 0, refine_levels: int = 0) -> StudyResult:
    """Tune the families on the set-up and compare them with the impulse law.

    Procedure (the same for every family): grid search of at most ``budget``
    parameter sets on ``setup.tune_plants``; "fastest" is the best worst-case
    settling time; "norm-matched" the best worst-case settling time among the
    sets whose worst ``int |u| dt`` does not exceed that of the most economical
    impulse law (the smallest over its alphas), both on the tuning plants.
    With ``refine_levels = L > 0`` the norm-matched set of every family that
    has one on its grid is searched ``L`` levels further, coarse to fine
    (:func:`~workbook.partI.comparison.refine`: as finely as a grid ``2^L``
    times denser). Every controller is measured in the same band, ``setup.band``.

    Parameters
    ----------
    setup : Setup
        From :func:`mass_setup` or :func:`axis_setup`.
    budget : int
        Parameter sets per family, >= 1.
    seed : int
        Seed of the subset choice.
    refine_levels : int
        Levels of the coarse-to-fine search of the norm-matched sets, >= 0.

    Returns
    -------
    StudyResult
    """
    su = setup
    refine_levels = check_int(refine_levels, "refine_levels", 0)
    imp_rows = compare(su.impulse, su.tune_plants, su.x0, su.t_final, su.dt, su.band)
    budget_norm = min(r.metrics.abs_integral for r in imp_rows)
    tuned, fast, matched, refined = {}, {}, {}, {}
    for fam in su.families:
        r = tune(fam, su.tune_plants, su.x0, su.t_final, su.dt, su.band, budget=budget, seed=seed)
        tuned[fam.name] = r
        fast[fam.name] = r.params
        ok = [row for row in r.table if row[2] <= budget_norm and math.isfinite(row[1])]
        matched[fam.name] = min(ok, key=lambda row: (row[1], row[2]))[0] if ok else None
        if refine_levels and ok and fam.axes:
            refined[fam.name] = refine(fam, su.tune_plants, su.x0, su.t_final, su.dt, su.band, budget_norm,
                                       r.table, refine_levels)
            matched[fam.name] = refined[fam.name].params
    res = StudyResult(su, tuned, budget_norm, fast, matched, [], refined)
    res.runs = simulate_all(res.factories(), su.plants, su.x0, su.t_final, su.dt)
    res.rows = rows_from_runs(res.runs, su.band)
    return res


def refinement_check(study: StudyResult, extra: int = 1, bands=None) -> dict:
    """Continue the coarse-to-fine search of the norm-matched sets by ``extra`` levels and rank again.

    Each refined family's search (:attr:`StudyResult.refined`) goes on from
    where it stopped (its evaluated sets are reused), so level ``L + 1``
    searches a grid twice as fine as level ``L``. The ranking at equal control
    norm orders the most economical impulse law and every family's
    norm-matched set by worst-case settling time over all plants.

    Parameters
    ----------
    study : StudyResult
        A :func:`run_study` result with ``refine_levels >= 1``.
    extra : int
        Further levels, >= 1 (1: a grid twice as fine).
    bands : sequence of float, optional
        Settling bands (length unit) of the rankings; default ``(setup.band, setup.deadband)``.

    Returns
    -------
    dict
        ``levels`` ``(L, L + extra)``; ``families`` ``{family: (RefineResult at L, RefineResult at L + extra)}``;
        ``settling`` ``{band: {level: {controller: worst settling (s)}}}``;
        ``ranking`` ``{band: {level: [controller, ...] fastest first}}``; ``same`` True if every
        band ranks alike at both levels.
    """
    extra = check_int(extra, "extra", 1)
    su = study.setup
    if not study.refined:
        raise ParameterError("study has no refined families: run run_study with refine_levels >= 1")
    L = study.refined[next(iter(study.refined))].history[-1][0]
    bands = (su.band, su.deadband) if bands is None else tuple(bands)
    families = {}
    for name, rr in study.refined.items():
        fam = next(f for f in su.families if f.name == name)
        families[name] = (rr, refine(fam, su.tune_plants, su.x0, su.t_final, su.dt, su.band, study.norm_budget,
                                     rr.table, L + extra, first_level=L + 1))
    imp = study.budget_impulse()
    runs = {imp: study.runs[imp]}
    for name, (coarse, finer) in families.items():
        for level, rr in ((L, coarse), (L + extra, finer)):
            fam = next(f for f in su.families if f.name == name)
            runs[(name, level)] = simulate_all({name: lambda f=fam, p=rr.params: f.make(**p)}, su.plants, su.x0,
                                               su.t_final, su.dt)[name]
    settling, ranking = {}, {}
    for band in bands:
        settling[band], ranking[band] = {}, {}
        for level in (L, L + extra):
            sel = {imp: runs[imp]} | {f"{name} (norm-matched)": runs[(name, level)] for name in families}
            ts = {r.controller: (math.inf if math.isnan(r.metrics.settling_time_s) else r.metrics.settling_time_s)
                  for r in rows_from_runs(sel, band)}
            settling[band][level] = ts
            ranking[band][level] = sorted(ts, key=ts.get)
    same = all(ranking[b][L] == ranking[b][L + extra] for b in bands)
    return {"levels": (L, L + extra), "families": families, "settling": settling, "ranking": ranking, "same": same}


class FineStepPlant(Plant):
    """A plant integrated by RK4 sub-steps of its right-hand side (a second method for the tables).

    Parameters
    ----------
    base : Plant
        The plant (its :meth:`~workbook.core.plant.Plant.rhs` is used).
    substeps : int
        RK4 sub-steps per sample, >= 1.
    """

    def __init__(self, base: Plant, substeps: int = 2):
        self.base = base
        self.rk4_substeps = check_int(substeps, "substeps", 1)
        self.state_names, self.state_units = base.state_names, base.state_units
        self.input_name, self.input_unit = base.input_name, base.input_unit

    def rhs(self, t, x, u):
        """The base plant's right-hand side.

        Parameters
        ----------
        t : float
            Time (s).
        x : ndarray
            State.
        u : float
            Input.

        Returns
        -------
        ndarray
        """
        return self.base.rhs(t, x, u)

    def start_state(self, *args):
        """The base plant's start state (the virtual axis).

        Parameters
        ----------
        *args
            Passed to the base plant's ``start_state``.

        Returns
        -------
        ndarray
        """
        return self.base.start_state(*args)
