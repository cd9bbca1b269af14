"""Part II parameter set (Table I and Sec. III) with units and provenance."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ParameterError
from ..core.params import ParameterSet, load_parameters
from ..core.validate import check_positive, check_range
from .exact.friction import FrictionLaw
from .exact.plant import TwoMassFriction

__all__ = ["TwoMassParameters", "load_two_mass", "rest_target", "perturbed_plant"]

_PARAM_FIELDS = ("J1", "J2", "k", "fc", "fs", "Umax", "x_f", "T")


@dataclass(frozen=True)
class TwoMassParameters:
    """Parameter set of Part II, validated when made (the ``two_mass`` data set).

    Attributes
    ----------
    J1, J2 : float
        Inertias of mass 1 (friction and motor side) and mass 2 (kg m^2).
    k : float
        Torsional stiffness (N m/rad).
    fc, fs : float
        Coulomb and static friction on mass 1 (N m), ``fs >= fc``.
    Umax : float
        Input bound of eq. (8) (N m), ``> fs`` (to break away).
    x_f : float
        Target position of both masses (rad).
    T : float
        LP sampling time (s).
    T_realtime : float
        Sampling time of the real-time loop the profile is exported to (s).
    eps_velocity : float
        Numerical zero of eq. (7) (rad/s).
    parameters : ParameterSet or None
        The loaded set (units, provenance, and the note ``table_I_reading``:
        our reading of Table I's lost labels and the alternatives); ``None``
        for a set built in code.
    """

    J1: float
    J2: float
    k: float
    fc: float
    fs: float
    Umax: float
    x_f: float
    T: float
    T_realtime: float = 0.005
    eps_velocity: float = 1e-4
    parameters: ParameterSet | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        for name in ("J1", "J2", "k", "fc", "fs", "Umax", "x_f", "T", "T_realtime"):
            object.__setattr__(self, name, check_positive(getattr(self, name), name))
        object.__setattr__(self, "eps_velocity",
                           check_positive(self.eps_velocity, "eps_velocity", allow_zero=True))
        FrictionLaw(self.fc, self.fs)  # checks fs >= fc
        if self.Umax <= self.fs:
            raise ParameterError(f"Umax must be > fs = {self.fs} N m (else the input cannot break "
                                 f"mass 1 away from stiction, eq. (7) row 1), got {self.Umax}")

    def plant(self, **overrides) -> TwoMassFriction:
        """The plant with these parameters.

        Parameters
        ----------
        **overrides
            Replace plant parameters (``J1``, ``J2``, ``k``, ``fc``, ``fs``, e.g. ``k=1.01 * p.k``).

        Returns
        -------
        TwoMassFriction
        """
        kw = dict(J1=self.J1, J2=self.J2, k=self.k, fc=self.fc, fs=self.fs)
        kw.update(overrides)
        return TwoMassFriction(**kw)

    def replace(self, **changes) -> "TwoMassParameters":
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            New values of fields.

        Returns
        -------
        TwoMassParameters
        """
        return dataclasses.replace(self, **changes)

    @property
    def x_target(self) -> np.ndarray:
        """Target state ``(x_f, x_f, 0, 0)`` (rad, rad, rad/s, rad/s): :func:`rest_target` of ``x_f``."""
        return rest_target(self.x_f)


def perturbed_plant(params: "TwoMassParameters", k_err: float = 0.0, f_err: float = 0.0) -> TwoMassFriction:
    """The plant with a stiffness error and a friction error: the model-error scenario of the explorer.

    The stiffness is ``k (1 + k_err)``; both friction levels, Coulomb ``fc`` and
    static ``fs``, are scaled by ``1 + f_err`` (a rougher or smoother surface).
    The explorer of notebook 13, its exercises and the virtual testbed's runs
    all build their plants here.

    Parameters
    ----------
    params : TwoMassParameters
        The nominal parameters.
    k_err : float
        Relative stiffness error (-), > -1 (0.2 is +20 %).
    f_err : float
        Relative friction error (-), > -1.

    Returns
    -------
    TwoMassFriction
    """
    k = 1.0 + check_range(k_err, "k_err (relative stiffness error, 0.2 = +20 %)", -1.0, math.inf)
    f = 1.0 + check_range(f_err, "f_err (relative friction error, 0.2 = +20 %)", -1.0, math.inf)
    return params.plant(k=params.k * k, fc=params.fc * f, fs=params.fs * f)


def rest_target(x_f: float) -> np.ndarray:
    """The rest-to-rest target, eq. (6): both masses at ``x_f`` (rad), at rest, the spring relaxed.

    The one definition of the terminal state: the LP's final-state constraint
    (:func:`~workbook.partII.lp.model.design_model`), the verification on the
    exact plant and the virtual testbed's errors all use it.

    Parameters
    ----------
    x_f : float
        Final position (rad).

    Returns
    -------
    ndarray, shape (4,)
        ``(x_f, x_f, 0, 0)`` (rad, rad, rad/s, rad/s).
    """
    return np.array([float(x_f), float(x_f), 0.0, 0.0])


def load_two_mass(source="two_mass") -> TwoMassParameters:
    """Load and validate a Part II parameter set.

    Parameters
    ----------
    source : str or Path
        Data-set name (default ``"two_mass"``, Table I with our reading) or a
        JSON file in the same schema (see :func:`workbook.core.params.load_parameters`): each
        value is converted from its stated unit (e.g. ``"T"`` in ``"ms"``, ``"J1"`` in ``"g cm^2"``,
        ``"x_f"`` in ``"deg"``) to the package's (s, kg m^2, rad, ...; :mod:`workbook.core.units`).

    Returns
    -------
    TwoMassParameters

    Raises
    ------
    ParameterError
        If the file is missing or not JSON, or a field is missing,
        non-numeric, negative or outside its range, or has a unit not in the
        table or of another quantity (the message names it).
    """
    ps = load_parameters(source, required=_PARAM_FIELDS, schema="two_mass")
    vals = {name: ps.value(name) for name in _PARAM_FIELDS + ("T_realtime", "eps_velocity") if name in ps}
    for name, v in vals.items():
        if not isinstance(v, (int, float)):
            raise ParameterError(f"parameter {name!r} must be a number, got {v!r}")
    return TwoMassParameters(**vals, parameters=ps)
