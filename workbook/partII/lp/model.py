"""Design model of the LP (Part II, eqs. (3), (5)): ZOH discretisation, prediction, targets."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError
from ...core.validate import check_choice, check_finite_array, check_positive
from ..params import TwoMassParameters, rest_target
from .sensitivity import augmented_model

__all__ = ["DESIGNS", "discretize", "substep_matrices", "predict_states", "DesignModel", "design_model",
           "continuous_model", "build_design_model"]

#: The two designs: the plant states only, or augmented with the sensitivity states.
DESIGNS = ("nominal", "robust")


def discretize(A, B, T: float):
    """Exact ZOH discretisation of ``dx/dt = A x + B w``: eq. (3)'s ``A``, ``B``.

    The exponential of the augmented matrix ``[[A, B], [0, 0]] T`` (the
    sub-sample transition :func:`substep_matrices` at ``tau = T``): bit for bit
    what python-control's ``control.c2d(control.ss(A, B, I, 0), T,
    method="zoh")`` returns (a test checks it), without importing
    python-control (about 0.8 s) on the search's path; the notebooks use
    python-control where they teach its state-space conventions.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Continuous system matrix.
    B : array_like, shape (n,) or (n, 1)
        Continuous input vector (one input).
    T : float
        Sampling time (s), > 0.

    Returns
    -------
    Ad : ndarray, shape (n, n)
        Discrete system matrix.
    Bd : ndarray, shape (n,)
        Discrete input vector.
    """
    T = check_positive(T, "T")
    A = check_finite_array(A, "A")
    n = A.shape[0]
    if A.shape != (n, n):
        raise ParameterError(f"A must be square, got shape {A.shape}")
    B = check_finite_array(B, "B").reshape(-1)
    if B.shape != (n,):
        raise ParameterError(f"B must have {n} entries (one input), got {B.size}")
    return _zoh(A, B, T)


def _zoh(A: np.ndarray, B: np.ndarray, T: float):
    """ZOH of an already checked ``(A, B)`` at ``T`` (see :func:`discretize`)."""
    Phi, Gam = _substeps(A, B, np.array([float(T)]))
    return Phi[0], Gam[0]


def substep_matrices(A, B, taus):
    """Exact ZOH transition over a fraction of a sample: ``Phi(tau)``, ``Gamma(tau)`` for each ``tau``.

    With the input held at ``w`` from ``t_k``, ``x(t_k + tau) = Phi(tau) x(t_k)
    + Gamma(tau) w`` with ``Phi(tau) = expm(A tau)`` and ``Gamma(tau) =
    int_0^tau expm(A s) ds B``, both read off ``expm([[A, B], [0, 0]] tau)``.
    At ``tau = T`` this is eq. (3)'s ZOH (:func:`discretize`); the LP uses it
    for ``omega1`` between the samples (affine in the inputs).

    Parameters
    ----------
    A : array_like, shape (n, n)
        Continuous system matrix.
    B : array_like, shape (n,) or (n, 1)
        Continuous input vector (one input).
    taus : array_like
        Times after the sample instant (s), each >= 0 (usually in ``(0, T)``).

    Returns
    -------
    Phi : ndarray, shape (m, n, n)
        ``expm(A tau)`` for each of the ``m`` values of ``tau``.
    Gamma : ndarray, shape (m, n)
        ``int_0^tau expm(A s) ds B`` for each ``tau``.
    """
    A = check_finite_array(A, "A")
    n = A.shape[0]
    if A.shape != (n, n):
        raise ParameterError(f"A must be square, got shape {A.shape}")
    B = check_finite_array(B, "B").reshape(-1)
    if B.shape != (n,):
        raise ParameterError(f"B must have {n} entries (one input), got {B.size}")
    taus = check_finite_array(taus, "taus").reshape(-1)
    if np.any(taus < 0):
        raise ParameterError(f"taus must be >= 0 s, got min {taus.min()!r}")
    return _substeps(A, B, taus)


def _substeps(A: np.ndarray, B: np.ndarray, taus: np.ndarray):
    """:func:`substep_matrices` for checked values: the one source of the sub-sample transition."""
    from scipy.linalg import expm
    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = A, B
    E = np.array([expm(aug * float(tau)) for tau in taus]).reshape(len(taus), n + 1, n + 1)
    return E[:, :n, :n].copy(), E[:, :n, n].copy()


def predict_states(Ad, Bd, u, fc: float, x0) -> np.ndarray:
    """States ``x(1..N+1)`` of the slip+ model (5): ``x(k+1) = A x(k) + B (u(k) - fc)``.

    Parameters
    ----------
    Ad, Bd : ndarray
        Discrete model (:func:`discretize`).
    u : array_like
        Input samples (N m).
    fc : float
        Coulomb friction (N m).
    x0 : array_like
        Initial state (the paper's ``x(1)``).

    Returns
    -------
    ndarray
        Shape ``(n, N + 1)``; column 0 is ``x0``.
    """
    u = np.asarray(u, dtype=float)
    x = np.empty((len(Bd), len(u) + 1))
    x[:, 0] = x0
    for i, uk in enumerate(u):
        x[:, i + 1] = Ad @ x[:, i] + Bd * (uk - fc)
    return x


@dataclass(frozen=True)
class DesignModel:
    """Discrete slip+ model of one design, with its target and scaling.

    Attributes
    ----------
    design : str
        ``"nominal"`` or ``"robust"``.
    Ad, Bd : ndarray
        ZOH model of eq. (3)/(5) (``robust``: of eq. (16)).
    T : float
        Sampling time (s).
    x0, x_target : ndarray
        Initial and final state (``x(1)``, ``x_f``).
    i_vel : int
        Index of ``omega1`` (the velocity constrained by eq. (7)).
    state_names, state_units : tuple of str
        Names and units of the model's states.
    params : TwoMassParameters
        The parameter set the model was made from.
    Ac, Bc : ndarray or None
        The continuous model ``dx/dt = Ac x + Bc w`` the ZOH was taken of
        (for :meth:`substeps`); ``None`` only for a model made by hand.
    """

    design: str
    Ad: np.ndarray
    Bd: np.ndarray
    T: float
    x0: np.ndarray
    x_target: np.ndarray
    i_vel: int
    state_names: tuple
    state_units: tuple
    params: TwoMassParameters
    Ac: np.ndarray | None = None
    Bc: np.ndarray | None = None

    def substeps(self, taus):
        """``Phi(tau)``, ``Gamma(tau)`` of this model at times ``tau`` after a sample (:func:`substep_matrices`).

        Parameters
        ----------
        taus : array_like
            Times after the sample instant (s), >= 0.

        Returns
        -------
        tuple of ndarray
            ``Phi`` (m, n, n) and ``Gamma`` (m, n); ``x(t_k + tau) = Phi x(t_k) + Gamma (u(k) - fc)``.
        """
        if self.Ac is None:
            A, B = continuous_model(self.params, self.design)[:2]
        else:
            A, B = self.Ac, self.Bc
        return _substeps(A, B, np.asarray(taus, dtype=float).reshape(-1))


def design_model(params: TwoMassParameters, T: float | None = None, design: str = "nominal",
                 x_f: float | None = None) -> DesignModel:
    """The discrete model, start and target of a design (``"nominal"`` or ``"robust"``).

    ``"nominal"``: the plant's slip+ model (4 states); ``"robust"``: augmented
    with the stiffness-sensitivity states (6 states, :func:`augmented_model`).
    Start at rest at 0; target both masses at ``x_f``, at rest, sensitivities zero.

    Parameters
    ----------
    params : TwoMassParameters
        The parameter set (its plant has no damping, as in the paper).
    T : float, optional
        Sampling time (s), > 0; default ``params.T``.
    design : {"nominal", "robust"}
        Which model.
    x_f : float, optional
        Target position (rad), > 0; default ``params.x_f``.

    Returns
    -------
    DesignModel
    """
    check_choice(design, DESIGNS, "design")
    T = params.T if T is None else check_positive(T, "T")
    x_f = params.x_f if x_f is None else check_positive(x_f, "x_f")
    return build_design_model(params, design, T, x_f, continuous_model(params, design))


def continuous_model(params: TwoMassParameters, design: str) -> tuple:
    """``(A, B, state names, state units)`` of a design's continuous model, eq. (1) (robust: with (16)).

    Parameters
    ----------
    params : TwoMassParameters
    design : {"nominal", "robust"}
        Checked by the caller.

    Returns
    -------
    tuple
        ``A`` (n, n), ``B`` (n,), names and units of the ``n`` states.
    """
    plant = params.plant()
    src = plant if design == "nominal" else augmented_model(plant)
    return (np.asarray(src.A, dtype=float), np.asarray(src.B, dtype=float).reshape(-1),
            tuple(src.state_names), tuple(src.state_units))


def build_design_model(params: TwoMassParameters, design: str, T: float, x_f: float,
                       continuous: tuple) -> DesignModel:
    """The design model from values already checked (by :func:`design_model` or an LP specification).

    The one construction of eq. (3) and the target of eq. (6): the exact ZOH of
    the continuous model at ``T``, start at rest at 0, target
    :func:`~workbook.partII.params.rest_target` with the sensitivity states at zero.

    Parameters
    ----------
    params : TwoMassParameters
    design : {"nominal", "robust"}
    T : float
        Sampling time (s), checked > 0.
    x_f : float
        Target position (rad), checked > 0.
    continuous : tuple
        :func:`continuous_model` of ``params`` and ``design``.

    Returns
    -------
    DesignModel
    """
    A, B, names, units = continuous
    Ad, Bd = _zoh(A, B, T)
    n = len(Bd)
    x_target = np.zeros(n)
    x_target[:4] = rest_target(x_f)         # eq. (6); the sensitivity states end at zero
    return DesignModel(design, Ad, Bd, T, np.zeros(n), x_target, 2, tuple(names), tuple(units), params,
                       np.asarray(A, dtype=float), np.asarray(B, dtype=float).reshape(-1))

