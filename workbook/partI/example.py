"""The numerical example of Part I (Sec. III, Fig. 6): its parameter set and its runs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..core.params import ParameterSet, load_parameters
from ..core.sampled import simulate_sampled
from ..core.validate import check_choice, check_finite_array, check_positive, check_range
from .controller import SampledImpulseController
from .ideal import ImpulseLaw, simulate_ideal
from .plant import DampedMass, sinusoidal_damping

__all__ = ["NumericalExample", "numerical_example", "run_numerical_example", "example_run", "summary_table",
           "format_table"]

#: Simulations :func:`example_run` offers.
RUN_KINDS = ("exact", "sampled")


@dataclass(frozen=True)
class NumericalExample:
    """Sec. III of Part I: plant, initial state, laws and their settings.

    Attributes
    ----------
    plant : DampedMass
        With the damping profile of ``partI_numerical_example`` (our assumption for Fig. 6(a)).
    x0 : ndarray
        Initial state ``[x (m), v (m/s)]``.
    alphas : tuple of float
        The two weight factors of control (i).
    beta : float
        Weight factor of control (ii) (1/s).
    dt : float
        Sample time of the sampled law (s).
    t_final : float
        Simulated time (s).
    v_stop_ideal, v_stop_sampled : float
        Stop-detector thresholds (m/s).
    x_deadband, v_deadband : float
        Dead bands (m, m/s).
    settle_band : float
        Settling band (m).
    parameters : ParameterSet
        The loaded set, with units and provenance.
    """

    plant: DampedMass
    x0: np.ndarray
    alphas: tuple[float, ...]
    beta: float
    dt: float
    t_final: float
    v_stop_ideal: float
    v_stop_sampled: float
    x_deadband: float
    v_deadband: float
    settle_band: float
    parameters: ParameterSet

    def law(self, alpha: float, kind: str = "sampled", **overrides) -> ImpulseLaw:
        """The impulse law for one weight factor.

        Parameters
        ----------
        alpha : float
            Weight factor of control (i), in (0.5, 1).
        kind : {"ideal", "sampled"}
            They differ in the stop threshold.
        **overrides
            Replace fields of the :class:`ImpulseLaw`.

        Returns
        -------
        ImpulseLaw
        """
        check_choice(kind, ("ideal", "sampled"), "kind")
        kw = dict(alpha=alpha, beta=self.beta,
                  v_stop=self.v_stop_ideal if kind == "ideal" else self.v_stop_sampled,
                  x_deadband=self.x_deadband, v_deadband=self.v_deadband)
        kw.update(overrides)
        return ImpulseLaw(**kw)


_FIELDS = ("x0", "alphas", "beta", "sample_rate", "t_final", "damping", "v_stop_ideal",
           "v_stop_sampled", "x_deadband", "v_deadband", "settle_band")


def numerical_example(source="partI_numerical_example") -> NumericalExample:
    """Load the numerical example of Part I (Sec. III, Fig. 6).

    Parameters
    ----------
    source : str or Path
        Data-set name or JSON file (see :func:`workbook.core.params.load_parameters`).

    Returns
    -------
    NumericalExample
    """
    ps = load_parameters(source, required=_FIELDS)
    v = ps.value
    dm = v("damping")
    mean, amp = check_positive(dm.get("mean"), "damping.mean"), check_positive(dm.get("amplitude"), "damping.amplitude")
    period, step = check_positive(dm.get("period"), "damping.period"), check_positive(dm.get("step"), "damping.step")
    if amp >= mean:
        raise ParameterError(f"damping.amplitude must be < damping.mean = {mean} (positive damping), got {amp}")
    t_final = check_positive(v("t_final"), "t_final")
    plant = sinusoidal_damping(mean - amp, mean + amp, t_final, period, step)
    alphas = tuple(check_range(a, "alphas", 0.5, 1.0) for a in np.atleast_1d(v("alphas")))
    return NumericalExample(
        plant=plant,
        x0=check_finite_array(v("x0"), "x0", shape=(2,)),
        alphas=alphas,
        beta=check_positive(v("beta"), "beta"),
        dt=1.0 / check_positive(v("sample_rate"), "sample_rate"),
        t_final=t_final,
        v_stop_ideal=check_positive(v("v_stop_ideal"), "v_stop_ideal"),
        v_stop_sampled=check_positive(v("v_stop_sampled"), "v_stop_sampled"),
        x_deadband=check_positive(v("x_deadband"), "x_deadband", allow_zero=True),
        v_deadband=check_positive(v("v_deadband"), "v_deadband", allow_zero=True),
        settle_band=check_positive(v("settle_band"), "settle_band"),
        parameters=ps,
    )


def example_run(alpha: float, beta: float, D_min: float, D_max: float, x0, v_stop: float,
                x_deadband: float, kind: str = "exact", t_final: float = 1.0, dt: float = 1e-4):
    """One run of the impulse law on the example's kind of damping, for any settings (the Part I explorer's run).

    Parameters
    ----------
    alpha : float
        ``0.5 < alpha < 1``.
    beta : float
        > 0 (1/s).
    D_min, D_max : float
        Damping range (1/s), see :func:`~workbook.partI.sinusoidal_damping`.
    x0 : array_like, shape (2,)
        Initial ``[x (m), v (m/s)]``.
    v_stop : float
        Stop-detector threshold (m/s), > 0.
    x_deadband : float
        Position dead band (m), >= 0; the velocity dead band is ``v_stop``.
    kind : {"exact", "sampled"}
        Exact hybrid simulation or the sampled law at ``1/dt``.
    t_final, dt : float
        Simulated time and sample time (s), > 0.

    Returns
    -------
    HybridResult or SampledResult
    """
    check_choice(kind, RUN_KINDS, "kind")
    plant = sinusoidal_damping(D_min, D_max, t_final)
    law = ImpulseLaw(alpha=alpha, beta=beta, v_stop=v_stop, x_deadband=x_deadband,
                     v_deadband=v_stop, max_impulses=2000)
    x0 = check_finite_array(x0, "x0", shape=(2,))
    if kind == "exact":
        return simulate_ideal(plant, law, x0, t_final)
    return simulate_sampled(plant, SampledImpulseController(law, dt), x0, t_final, dt)


def run_numerical_example(ex: NumericalExample | None = None, **law_overrides) -> dict:
    """Simulate the example for every alpha, ideal and sampled.

    Parameters
    ----------
    ex : NumericalExample, optional
        Default: :func:`numerical_example`.
    **law_overrides
        Replace fields of both laws (e.g. ``x_deadband=0`` to remove the dead bands).

    Returns
    -------
    dict
        ``{(alpha, "ideal" | "sampled"): result}`` (:class:`HybridResult` or
        :class:`~workbook.core.sampled.SampledResult`).
    """
    ex = ex or numerical_example()
    out = {}
    for a in ex.alphas:
        out[(a, "ideal")] = simulate_ideal(ex.plant, ex.law(a, "ideal", **law_overrides), ex.x0, ex.t_final)
        ctrl = SampledImpulseController(ex.law(a, "sampled", **law_overrides), ex.dt)
        out[(a, "sampled")] = simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt)
    return out


def summary_table(results: dict, settle_band: float) -> list[dict]:
    """One row per result of :func:`run_numerical_example`.

    Parameters
    ----------
    results : dict
        Output of :func:`run_numerical_example`.
    settle_band : float
        Settling band (m), > 0.

    Returns
    -------
    list of dict
        Impulse counts, settling time (s) into ``|x| <= settle_band``, final
        errors (m, m/s) and the termination reason, one dict per result.
    """
    rows = []
    for (a, kind), r in results.items():
        rows.append({"alpha": a, "law": kind, "impulses": r.n_events,
                     "control (i)": r.count("i"), "control (ii)": r.count("ii"),
                     "settling time (s)": r.settling_time(settle_band),
                     "final |x| (m)": abs(float(r.final_state[0])),
                     "final |v| (m/s)": abs(float(r.final_state[1])),
                     "termination": r.termination})
    return rows


def format_table(rows: list[dict]) -> str:
    """Plain-text table of :func:`summary_table` rows (numbers to 3 significant digits).

    Parameters
    ----------
    rows : list of dict
        Rows with the same keys.

    Returns
    -------
    str
        The table, one line per row plus a header.
    """
    if not rows:
        return ""
    keys = list(rows[0])
    cells = [[k for k in keys]] + [[f"{r[k]:.3g}" if isinstance(r[k], float) else str(r[k])
                                    for k in keys] for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(keys))]
    return "\n".join("  ".join(c[i].rjust(widths[i]) for i in range(len(keys))) for c in cells)
