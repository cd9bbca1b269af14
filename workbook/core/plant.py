"""The plant interface every simulator of the workbook uses (Part I and Part II alike).

Every plant is a subclass of :class:`Plant`. Like TCLab's emulator and
device, or python-control's ``ss``/``nlsys`` objects, a plant exposes

* ``state_names`` / ``state_units`` and ``input_name`` / ``input_unit``,
* ``rhs(t, x, u)``: the continuous dynamics ``dx/dt = f(t, x, u)``,
* ``step(t, x, u, dt)``: the state after holding ``u`` constant for ``dt``
  (exact where the plant is linear between events, otherwise numerical),
* ``check_state(x)``: validation of a state vector (shape, finiteness).

so that one sampled-data simulator (:func:`workbook.core.sampled.simulate_sampled`)
runs any plant with any controller. Parameters are validated when a plant is
constructed; bad values raise ``ValueError`` naming the parameter and the
allowed range.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from .validate import check_finite_array

__all__ = ["Plant", "rk4_step"]


def rk4_step(rhs, t, x, u, h: float):
    """One classical Runge-Kutta step of ``dx/dt = rhs(t, x, u)`` with ``u`` held.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, x, u) -> dx/dt``; may be vectorised (``x`` of shape
        ``(n_states, m)`` with ``t`` and ``u`` of shape ``(m,)``).
    t : float or ndarray
        Time(s) at the start of the step (s).
    x : ndarray
        State(s) at ``t``.
    u : float or ndarray
        Input(s), held over the step.
    h : float
        Step (s).

    Returns
    -------
    ndarray
        State(s) at ``t + h``.
    """
    k1 = rhs(t, x, u)
    k2 = rhs(t + h / 2, x + h / 2 * k1, u)
    k3 = rhs(t + h / 2, x + h / 2 * k2, u)
    k4 = rhs(t + h, x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


class Plant(ABC):
    """Common interface of every plant.

    Subclasses set the class attributes ``state_names``, ``state_units``,
    ``input_name`` and ``input_unit`` and implement :meth:`rhs`. They may
    override :meth:`step` with an exact solution.
    """

    state_names: tuple[str, ...] = ()
    state_units: tuple[str, ...] = ()
    input_name: str = "u"
    input_unit: str = ""
    #: RK4 sub-steps per :meth:`step` of the default (numerical) step.
    rk4_substeps: int = 20

    @property
    def n_states(self) -> int:
        """Number of states."""
        return len(self.state_names)

    def check_state(self, x, name: str = "x0") -> np.ndarray:
        """Return ``x`` as a float array of shape ``(n_states,)``.

        Parameters
        ----------
        x : array_like
            A state vector (units: :attr:`state_units`).
        name : str
            Parameter name used in the error message.

        Returns
        -------
        ndarray, shape (n_states,)

        Raises
        ------
        ValueError
            If ``x`` has the wrong shape or contains NaN or inf
            (:class:`~workbook.core.errors.ParameterError`).
        """
        return check_finite_array(x, name, shape=(self.n_states,))

    @abstractmethod
    def rhs(self, t: float, x: np.ndarray, u: float) -> np.ndarray:
        """Continuous dynamics ``dx/dt`` at time ``t`` (s), state ``x``, input ``u``.

        Parameters
        ----------
        t : float
            Time (s).
        x : ndarray, shape (n_states,)
            State (units: :attr:`state_units`).
        u : float
            Input (unit: :attr:`input_unit`).

        Returns
        -------
        ndarray, shape (n_states,)
            Time derivative of the state.
        """

    def prepare(self) -> None:
        """Load now what :meth:`step` would load on first use (decompositions, lazily imported numerics).

        A real-time loop calls it before its first sample, so that no step in the middle of
        a run pays an import or a set-up (a pause of up to a second on a loaded machine).
        The default does nothing; plants with such first-use costs override it.
        """

    def step(self, t: float, x: np.ndarray, u: float, dt: float) -> np.ndarray:
        """State after holding input ``u`` for ``dt`` seconds from state ``x`` at ``t``.

        The default is :attr:`rk4_substeps` classical Runge-Kutta (RK4)
        sub-steps of :meth:`rhs`; plants with an exact solution override it.

        Parameters
        ----------
        t : float
            Time at the start of the step (s).
        x : array_like, shape (n_states,)
            State at ``t``.
        u : float
            Input, held constant over the step (unit: :attr:`input_unit`).
        dt : float
            Step length (s), > 0.

        Returns
        -------
        ndarray, shape (n_states,)
            State at ``t + dt``.
        """
        n = self.rk4_substeps
        h = dt / n
        x = np.asarray(x, dtype=float)
        for i in range(n):
            x = rk4_step(self.rhs, t + i * h, x, u, h)
        return x

