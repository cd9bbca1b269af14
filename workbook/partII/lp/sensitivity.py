"""Sensitivity states w.r.t. the stiffness ``k``: eqs. (9)-(16) of Part II.

Differentiating eq. (1) (no damping, slip+ so ``f = fc`` does not depend on
``k``) with respect to ``k`` gives, with ``x_is = d theta_i / dk`` (9),

.. math::

    J_1 \\ddot x_{1s} + (\\theta_1 - \\theta_2) + k (x_{1s} - x_{2s}) = 0 \\\\
    J_2 \\ddot x_{2s} - (\\theta_1 - \\theta_2) - k (x_{1s} - x_{2s}) = 0     \\qquad (10)

Adding both rows: ``J1 x1s'' + J2 x2s'' = 0`` (13); the initial state does not
depend on ``k``, so ``J1 x1s + J2 x2s = 0`` holds identically (14) (the paper
argues from the final conditions; the initial ones suffice). Substituting
``x1s = -(J2/J1) x2s`` into the second row:

.. math:: \\ddot x_{2s} = \\frac{1}{J_2}(\\theta_1 - \\theta_2)
          - \\left(\\frac{k}{J_1} + \\frac{k}{J_2}\\right) x_{2s}      \\qquad (15)

Errata (BRIEFING, checked here): in eq. (16) the third row of the stiffness
matrix must read ``[-1/J2, +1/J2, k/J1 + k/J2]`` (it follows from (15)), and
the third state is ``theta_2s``, not ``theta_1s``. Eq. (12)'s second row is
garbled; after the row operation it is all zeros.

The augmented state used here is ``(theta1, theta2, omega1, omega2, x2s, v2s)``
with ``v2s = dx2s/dt`` (units rad/(N m/rad) and rad/s/(N m/rad)).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError


__all__ = ["AugmentedModel", "augmented_model", "sensitivity_matrices_paper",
           "fc_sensitivity"]


@dataclass(frozen=True)
class AugmentedModel:
    """Continuous slip+ dynamics augmented with the sensitivity states (eq. (16)).

    Attributes
    ----------
    A : ndarray, shape (6, 6)
        System matrix.
    B : ndarray, shape (6,)
        Input vector: ``dx/dt = A x + B (u - fc)``.
    state_names, state_units : tuple of str
        ``(theta1, theta2, omega1, omega2, x2s, v2s)`` and their units.
    """

    A: np.ndarray
    B: np.ndarray
    state_names: tuple = ("theta1", "theta2", "omega1", "omega2", "x2s", "v2s")
    state_units: tuple = ("rad", "rad", "rad/s", "rad/s", "rad/(N m/rad)", "rad/s/(N m/rad)")


def sensitivity_matrices_paper(plant, corrected: bool = True):
    """Mass and stiffness matrices of eq. (16) for ``(theta1, theta2, theta2s)``.

    Parameters
    ----------
    plant : TwoMassFriction
        Its ``J1``, ``J2`` (kg m^2) and ``k`` (N m/rad).
    corrected : bool
        ``False``: the matrices as printed (third row ``[-1/J2, -1/J2, k/J1 + k/J2]``);
        ``True``: the corrected ones (``[-1/J2, +1/J2, k/J1 + k/J2]``).

    Returns
    -------
    M, K : ndarray, shape (3, 3)
        Mass and stiffness matrices of ``M q'' + K q = F (u - fc)``.
    F : ndarray, shape (3,)
        Input vector ``(1, 0, 0)``.
    """
    J1, J2, k = plant.J1, plant.J2, plant.k
    M = np.diag([J1, J2, 1.0])
    K = np.array([[k, -k, 0.0],
                  [-k, k, 0.0],
                  [-1 / J2, (1 if corrected else -1) / J2, k / J1 + k / J2]])
    F = np.array([1.0, 0.0, 0.0])
    return M, K, F


def augmented_model(plant) -> AugmentedModel:
    """Slip+ model of eq. (1) augmented with the sensitivity state of eq. (15)-(16).

    Built from the corrected matrices of :func:`sensitivity_matrices_paper`.

    Parameters
    ----------
    plant : TwoMassFriction
        Without damping (``beta = c1 = c2 = 0``).

    Returns
    -------
    AugmentedModel

    Raises
    ------
    ParameterError
        If the plant has damping.
    """
    if plant.beta or plant.c1 or plant.c2:
        raise ParameterError("the sensitivity model of eqs. (10)-(16) assumes no damping "
                         "(beta = c1 = c2 = 0)")
    M, K, F = sensitivity_matrices_paper(plant, corrected=True)
    Minv = np.linalg.inv(M)
    A = np.zeros((6, 6))
    # positions (theta1, theta2, x2s) at indices (0, 1, 4), velocities at (2, 3, 5)
    pos, vel = [0, 1, 4], [2, 3, 5]
    for i, j in zip(pos, vel):
        A[i, j] = 1.0
    A[np.ix_(vel, pos)] = -Minv @ K          # eq. (16): q'' = -M^{-1} K q + M^{-1} F (u - fc)
    B = np.zeros(6)
    B[vel] = Minv @ F
    return AugmentedModel(A=A, B=B)


def fc_sensitivity(Ad: np.ndarray, Bd: np.ndarray, N: int) -> np.ndarray:
    """``d x(N+1) / d fc = -sum_{k=1}^{N} A^{N-k} B`` from eq. (5).

    It contains no input: every profile of ``N`` samples has the same
    sensitivity of its final state to the Coulomb friction level, so no
    open-loop profile of fixed length can be desensitised to ``fc``.

    Parameters
    ----------
    Ad : ndarray, shape (n, n)
        Discrete system matrix.
    Bd : ndarray, shape (n,)
        Discrete input vector.
    N : int
        Number of samples.

    Returns
    -------
    ndarray, shape (n,)
        Derivative of the final state with respect to ``fc`` (state units per N m).
    """
    s = np.zeros(len(Bd))
    for _ in range(N):
        s = Ad @ s + Bd
    return -s
