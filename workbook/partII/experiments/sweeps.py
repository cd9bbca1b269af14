"""Studies on the LP designs: stiffness-error sweeps and the readings of Table I."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, SolverError
from ...core.validate import check_choice, check_finite_array
from ..exact.friction import rigid_body_min_time
from ..lp.model import discretize, predict_states
from ..params import TwoMassParameters, load_two_mass
from ..exact.timestepping import residual_vibration
from ..lp.search import min_time
from ..lp.solvers import FAST_SOLVERS
from ..exact.stickslip import simulate_stickslip

__all__ = ["StiffnessSweep", "stiffness_sweep", "TableSweepRow", "table_I_readings", "table_I_sweep", "final_state_k_derivative"]


@dataclass
class StiffnessSweep:
    """Final error and residual vibration of profiles on plants with a stiffness error.

    Attributes
    ----------
    rel_errors : ndarray
        Relative stiffness errors ``(k_true - k) / k``.
    residual : dict of str -> ndarray
        Residual vibration amplitude at ``t_f`` (rad) per profile name.
    final_error : dict of str -> ndarray
        ``|theta2(t_f) - x_f|`` (rad) per profile name.
    model : str
        ``"exact"`` (stick-slip simulation) or ``"slip+"`` (the LP's linear model).
    """

    rel_errors: np.ndarray
    residual: dict
    final_error: dict
    model: str


def stiffness_sweep(params: TwoMassParameters, profiles: dict, T: float, rel_errors=None,
                    model: str = "exact") -> StiffnessSweep:
    """Simulate each profile ``{name: u}`` on plants with ``k (1 + e)`` for ``e`` in ``rel_errors``.

    Parameters
    ----------
    params : TwoMassParameters
        The design parameters (``k``, ``x_f``, friction).
    profiles : dict of str to array_like
        Input profiles (N m), each sample held ``T``.
    T : float
        Sampling time of the profiles (s).
    rel_errors : array_like, optional
        Relative stiffness errors, > -1; default 25 values in ``[-0.3, 0.3]``.
    model : {"exact", "slip+"}
        ``"exact"``: :func:`~workbook.partII.simulate_stickslip` from rest;
        ``"slip+"``: the LP's linear model (:func:`predict_states`) from rest.

    Returns
    -------
    StiffnessSweep
        Residual vibration (:func:`residual_vibration`) and final error of
        mass 2 at the end of each profile.
    """
    check_choice(model, ("exact", "slip+"), "model")
    e = np.linspace(-0.3, 0.3, 25) if rel_errors is None else check_finite_array(rel_errors, "rel_errors")
    if np.any(e <= -1):
        raise ParameterError("rel_errors must be > -1 (positive stiffness)")
    res, fe = {}, {}
    for name, u in profiles.items():
        r, f = [], []
        for ei in e:
            pl = params.plant(k=params.k * (1 + ei))
            if model == "exact":
                x = simulate_stickslip(pl, u, T).final_state
            else:
                Ad, Bd = discretize(pl.A, pl.B, T)
                x = predict_states(Ad, Bd, u, pl.fc, np.zeros(4))[:, -1]
            r.append(residual_vibration(pl, x))      # (the energy depends only on theta1 - theta2 and the velocities)
            f.append(abs(x[1] - params.x_f))
        res[name], fe[name] = np.array(r), np.array(f)
    return StiffnessSweep(rel_errors=e, residual=res, final_error=fe, model=model)


@dataclass
class TableSweepRow:
    """One reading of Table I: its parameters, rigid-body bound and LP minimum time.

    Attributes
    ----------
    label : str
        Which assignment of the values (a key of :func:`table_I_readings`).
    params : TwoMassParameters
        The parameters of this reading.
    rigid_bound : float
        Rigid-body minimum time (s), :func:`rigid_body_min_time`.
    t_min : float or None
        Nominal LP minimum time (s); ``None`` if the search raised an error.
    note : str
        ``"undecided LPs"``, the error message, or empty.
    """

    label: str
    params: TwoMassParameters
    rigid_bound: float
    t_min: float | None
    note: str


def table_I_readings(params: TwoMassParameters) -> dict:
    """Plausible assignments of Table I's five values (labels lost): ``{label: params}``.

    The five values are Table I's, in the paper's order, read from the shipped
    ``two_mass`` data set (where our reading stores them as J1, J2, k, fc,
    fs). Inertias must be the two small ones, ``k`` the largest, ``fs >= fc``. Readings whose friction
    rows differ from ours take the fourth value as something other than a
    friction level (e.g. a damping coefficient, ignored in the design).

    Parameters
    ----------
    params : TwoMassParameters
        Supplies the other fields (``Umax``, ``x_f``, ``T``, ...); each reading
        is validated again.

    Returns
    -------
    dict of str to TwoMassParameters
        Five readings, ours first.
    """
    table = load_two_mass()                  # the single place of Table I's values
    v = (table.J1, table.J2, table.k, table.fc, table.fs)
    s3, s4 = (f"{x:.2e}".replace("e-0", "e-") for x in v[3:])      # "4.32e-4", as Table I prints it
    r = {"ours: J1, J2, k, fc, fs": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[3], fs=v[4]),
         "J1 <-> J2": params.replace(J1=v[1], J2=v[0], k=v[2], fc=v[3], fs=v[4]),
         f"fc = fs = {s3}": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[3], fs=v[3]),
         f"fc = fs = {s4}": params.replace(J1=v[0], J2=v[1], k=v[2], fc=v[4], fs=v[4]),
         f"J1 <-> J2, fc = fs = {s4}": params.replace(J1=v[1], J2=v[0], k=v[2], fc=v[4], fs=v[4])}
    return r


def table_I_sweep(params: TwoMassParameters, readings: dict | None = None, T: float | None = None,
                  solvers=FAST_SOLVERS, time_limit: float = 10.0) -> list[TableSweepRow]:
    """Rigid-body bound and nominal LP minimum time for each reading of Table I.

    Parameters
    ----------
    params : TwoMassParameters
        Used for :func:`table_I_readings` when ``readings`` is not given.
    readings : dict of str to TwoMassParameters, optional
        Default: :func:`table_I_readings` of ``params``.
    T : float, optional
        LP sampling time (s); default each reading's ``T``.
    solvers : sequence of str
        LP solvers, in order of preference (see :func:`min_time`).
    time_limit : float
        Time limit of each LP (s).

    Returns
    -------
    list of TableSweepRow
        One per reading, in order; a reading whose search raises a
        ``ValueError`` gets ``t_min = None`` and the message as its note.
    """
    readings = table_I_readings(params) if readings is None else readings
    rows = []
    for label, p in readings.items():
        rb = rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f).t_min
        try:
            r = min_time(p, T=T, solvers=solvers, time_limit=time_limit)
            rows.append(TableSweepRow(label, p, rb, r.t_min, "undecided LPs" if r.undecided else ""))
        except (ParameterError, SolverError) as exc:   # not reachable, or undecided within the limits
            rows.append(TableSweepRow(label, p, rb, None, str(exc)))
    return rows


def final_state_k_derivative(plant, u, T: float, rel_step: float = 1e-4) -> np.ndarray:
    """Central finite difference of the final slip+ model state w.r.t. ``k`` (rad/(N m/rad), ...).

    An independent check of the sensitivity states: it uses only the plant
    model (no eq. (16)).

    Parameters
    ----------
    plant : TwoMassFriction
        The nominal plant.
    u : array_like
        Input profile (N m), each sample held ``T``.
    T : float
        Sampling time (s).
    rel_step : float
        Relative step of ``k`` on each side.

    Returns
    -------
    ndarray, shape (4,)
        Derivative of the final state (from rest) with respect to ``k``.
    """
    out = []
    for s in (+1, -1):
        p = plant.with_params(k=plant.k * (1 + s * rel_step))
        Ad, Bd = discretize(p.A, p.B, T)
        out.append(predict_states(Ad, Bd, u, plant.fc, np.zeros(4))[:, -1])
    return (out[0] - out[1]) / (2 * plant.k * rel_step)
