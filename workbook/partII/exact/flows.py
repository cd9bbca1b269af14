"""The flows of a plant's modes, cached per parameter set, and the functionals of its events.

:func:`flows` builds (once per set of mechanical parameters) the closed-form
flows of :mod:`workbook.partII.exact.modal` for the slip and stick modes of eq. (1)
and the affine functionals of the state that the events of friction law (2)
are zeros of (``omega1``, ``u_sum``, and their time derivatives).
"""
from __future__ import annotations

import math

import numpy as np

from .friction import SLIP_NEG, SLIP_POS, STICK
from .modal import ExpmFlow, ModalFlow

__all__ = ["PlantFlows", "flows"]

#: Largest condition number of the eigenvector matrix for the closed form (else the expm fallback).
MAX_COND = 1e6


class PlantFlows:
    """The flows of one plant's modes and the linear functionals of its events.

    Parameters
    ----------
    plant : TwoMassFriction

    Attributes
    ----------
    by_mode : dict
        ``{SLIP_POS: flow, SLIP_NEG: flow, STICK: flow}`` (one flow for both slips).
    r_usum : tuple of 4 floats
        ``u_sum(x, u) = u + r_usum . x`` (N m per state unit).
    r_dusum_stick : tuple of 4 floats
        ``d u_sum/dt = r_dusum_stick . x`` while stuck.
    r_domega1 : tuple of 4 floats
        ``d omega1/dt = r_domega1 . x + b / J1`` while slipping.
    e_omega1 : tuple of 4 floats
        ``omega1 = e_omega1 . x``.
    slip_rows : dict
        Per slip mode ``m``: the weights of ``m omega1`` and of ``m d omega1/dt``.
    stick_rows_neg : tuple
        The weights of ``-u_sum`` and of ``-d u_sum/dt`` while stuck.
    inv_J1 : float
        ``1 / J1`` (1/(kg m^2)).
    period : float
        Period of the free two-mass oscillation (s).
    """

    def __init__(self, plant):
        wn, ws = plant.omega_n, plant.omega_stuck
        Ty = np.array([[wn, -wn, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
        L = np.array([[0, 0, 0], [-1 / wn, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
        Tys = np.array([[ws, -ws, 0, 0], [0, 0, 0, 1]], dtype=float)
        Ls = np.array([[0, 0], [-1 / ws, 0], [0, 0], [0, 1]], dtype=float)
        slip = ModalFlow(plant.A, plant.B, Ty, L, stick=False)
        if slip.cond > MAX_COND:
            slip = ExpmFlow(plant.A, plant.B, stick=False)
        stick = ModalFlow(plant.A_stick, np.zeros(4), Tys, Ls, stick=True)
        if stick.cond > MAX_COND:
            stick = ExpmFlow(plant.A_stick, np.zeros(4), stick=True)
        self.by_mode = {SLIP_POS: slip, SLIP_NEG: slip, STICK: stick}
        r_usum = np.array([-plant.k, plant.k, -(plant.beta + plant.c1), plant.beta])
        self.r_usum = tuple(r_usum.tolist())
        self.r_dusum_stick = tuple((r_usum @ plant.A_stick).tolist())
        self.r_domega1 = tuple(plant.A[2].tolist())
        self.e_omega1 = (0.0, 0.0, 1.0, 0.0)
        #: per slip mode m: weights of g = m omega1 and of dg/dt = m (A x)[2] (+ m b / J1)
        self.slip_rows = {m: (tuple(m * v for v in self.e_omega1), tuple(m * v for v in self.r_domega1))
                          for m in (SLIP_POS, SLIP_NEG)}
        #: weights of g1 = upper level - u_sum (breakaway forwards) and of its time derivative while stuck
        self.stick_rows_neg = (tuple(-v for v in self.r_usum), tuple(-v for v in self.r_dusum_stick))
        self.inv_J1 = 1.0 / plant.J1
        self.period = 2 * math.pi / max(wn, 1e-12)


_FLOWS: dict = {}


def flows(plant) -> PlantFlows:
    """The (cached) :class:`PlantFlows` of a plant, one per set of mechanical parameters.

    Parameters
    ----------
    plant : TwoMassFriction

    Returns
    -------
    PlantFlows
    """
    key = (plant.J1, plant.J2, plant.k, plant.beta, plant.c1, plant.c2)
    hit = _FLOWS.get(key)
    if hit is None:
        if len(_FLOWS) > 64:
            _FLOWS.clear()
        hit = _FLOWS[key] = PlantFlows(plant)
    return hit
