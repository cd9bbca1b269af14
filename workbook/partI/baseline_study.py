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
  impulse law's control norm, and compare all of them with the impulse law.
* :class:`FineStepPlant`: any plant integrated by RK4 sub-steps of its
  right-hand side, the second method that checks the tables.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..core.plant import Plant
from ..core.validate import check_int
from .linear_axis import PulseModulatedController, draw_runs, load_linear_axis
from .comparison import baseline_families, compare, tune
from .controller import SampledImpulseController
from .example import numerical_example
from .plant import DampedMass
from .pulses import PulseModulator
from .study_settings import load_study_settings

__all__ = ["Setup", "mass_setup", "axis_setup", "StudyResult", "run_study", "FineStepPlant"]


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
                 ex.dt, ex.settle_band, fams, impulse, {"length": "m", "input": "m/s^2", "input_integral": "m/s"}, list(plants))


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
                 p.t_final, p.dt, p.backlash, fams, impulse, {"length": "mm", "input": "N m", "input_integral": "N m s"}, plants[:2])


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
        ``{family: params or None}``: the fastest within ``norm_budget`` (None if none fits).
    rows : list of ComparisonRow
        :func:`~workbook.partI.comparison.compare` rows: impulse laws, then every
        family ``"<family> (fastest)"`` and ``"<family> (norm-matched)"`` (one row
        ``"<family> (fastest = norm-matched)"`` when both choices agree).
    """

    setup: Setup
    tuned: dict
    norm_budget: float
    fast: dict
    matched: dict
    rows: list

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


def run_study(setup: Setup, budget: int = 12, seed: int = 0) -> StudyResult:
    """Tune the families on the set-up and compare them with the impulse law.

    Procedure (the same for every family): grid search of at most ``budget``
    parameter sets on ``setup.tune_plants``; "fastest" is the best worst-case
    settling time; "norm-matched" the best worst-case settling time among the
    sets whose worst ``int |u| dt`` does not exceed that of the most economical
    impulse law (the smallest over its alphas), both on the tuning plants.

    Parameters
    ----------
    setup : Setup
        From :func:`mass_setup` or :func:`axis_setup`.
    budget : int
        Parameter sets per family, >= 1.
    seed : int
        Seed of the subset choice.

    Returns
    -------
    StudyResult
    """
    su = setup
    imp_rows = compare(su.impulse, su.tune_plants, su.x0, su.t_final, su.dt, su.band)
    budget_norm = min(r.metrics.abs_integral for r in imp_rows)
    tuned, fast, matched = {}, {}, {}
    for fam in su.families:
        r = tune(fam, su.tune_plants, su.x0, su.t_final, su.dt, su.band, budget=budget, seed=seed)
        tuned[fam.name] = r
        fast[fam.name] = r.params
        ok = [row for row in r.table if row[2] <= budget_norm and math.isfinite(row[1])]
        matched[fam.name] = min(ok, key=lambda row: (row[1], row[2]))[0] if ok else None
    res = StudyResult(su, tuned, budget_norm, fast, matched, [])
    res.rows = compare(res.factories(), su.plants, su.x0, su.t_final, su.dt, su.band)
    return res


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
