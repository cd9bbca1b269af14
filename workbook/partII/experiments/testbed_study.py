"""The paper's profiles on the virtual testbed and the 5 ms export question (notebook 14).

:func:`paper_profiles` gives the nominal and robust LP at 1 ms exported every
5th sample (Sec. III-B); :func:`compare_export` puts the decimated profile
beside the LP designed at the loop's 5 ms on the nominal exact plant;
:func:`reference_run` repeats a virtual experiment with an independent integrator;
:data:`PAPER_RESULTS` holds what the paper reports, for comparison. The graders
of notebooks 14 and 15 are in :mod:`workbook.teaching.exercises.partII_experiments`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_finite_array, check_int, check_positive
from ..lp.profile_csv import decimate
from ..params import TwoMassParameters
from ..exact.timestepping import simulate_timestepping
from .testbed import RunPlant
from ..lp.verify import verify_profile

__all__ = ["PAPER_RESULTS", "paper_profiles", "ExportComparison", "compare_export", "reference_run"]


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
