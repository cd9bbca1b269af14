"""The two-mass plant with friction of Part II, eq. (1)-(2)."""
from __future__ import annotations

import math

import numpy as np

from ...core.plant import Plant
from ...core.validate import check_finite_array, check_positive
from .crossing import import_root_finder
from .flows import flows
from .friction import STICK, FrictionLaw
from .stickslip import simulate_stickslip

__all__ = ["TwoMassFriction"]


class TwoMassFriction(Plant):
    """Two inertias coupled by a spring, friction (2) on mass 1: eq. (1) of Part II.

    .. math::

        J_1 \\ddot\\theta_1 + (\\beta + c_1)\\dot\\theta_1 - \\beta\\dot\\theta_2
            + k(\\theta_1 - \\theta_2) = u - f \\\\
        J_2 \\ddot\\theta_2 - \\beta\\dot\\theta_1 + (\\beta + c_2)\\dot\\theta_2
            + k(\\theta_2 - \\theta_1) = 0

    Parameters
    ----------
    J1, J2 : float
        Inertias (kg m^2), ``> 0``.
    k : float
        Stiffness (N m/rad), ``> 0``.
    fc, fs : float
        Coulomb and static friction (N m), ``0 < fc <= fs``.
    beta, c1, c2 : float, optional
        Coupling and absolute damping (N m s/rad), ``>= 0``; default 0 as in
        the paper's design.
    """

    state_names = ("theta1", "theta2", "omega1", "omega2")
    state_units = ("rad", "rad", "rad/s", "rad/s")
    input_name = "u"
    input_unit = "N m"

    def __init__(self, J1, J2, k, fc, fs, beta=0.0, c1=0.0, c2=0.0):
        self.J1 = check_positive(J1, "J1")
        self.J2 = check_positive(J2, "J2")
        self.k = check_positive(k, "k")
        self.friction = FrictionLaw(fc, fs)
        self.beta = check_positive(beta, "beta", allow_zero=True)
        self.c1 = check_positive(c1, "c1", allow_zero=True)
        self.c2 = check_positive(c2, "c2", allow_zero=True)
        J1, J2, k, b = self.J1, self.J2, self.k, self.beta
        # eq. (1) in state space, x = (theta1, theta2, omega1, omega2)
        self.A = np.array([[0, 0, 1, 0],
                           [0, 0, 0, 1],
                           [-k / J1, k / J1, -(b + self.c1) / J1, b / J1],
                           [k / J2, -k / J2, b / J2, -(b + self.c2) / J2]], dtype=float)
        self.B = np.array([0.0, 0.0, 1 / J1, 0.0])
        # stick mode: theta1, omega1 frozen (omega1 = 0), mass 2 moves
        As = self.A.copy()
        As[0, :] = 0.0
        As[2, :] = 0.0
        As[:, 2] = 0.0
        self.A_stick = As

    def prepare(self) -> None:
        """Decompose both modes' flows and import the event locator's root finder now (see
        :meth:`workbook.core.plant.Plant.prepare`): a real-time bench calls it before sampling."""
        flows(self)
        import_root_finder()

    @property
    def fc(self) -> float:
        """Coulomb friction (N m)."""
        return self.friction.fc

    @property
    def fs(self) -> float:
        """Static friction (N m)."""
        return self.friction.fs

    @property
    def omega_n(self) -> float:
        """Natural frequency of the free (slipping) two-mass mode (rad/s)."""
        return math.sqrt(self.k * (1 / self.J1 + 1 / self.J2))

    @property
    def omega_stuck(self) -> float:
        """Frequency of mass 2 while mass 1 is stuck (rad/s)."""
        return math.sqrt(self.k / self.J2)

    def with_params(self, **changes) -> "TwoMassFriction":
        """A copy with some parameters changed, e.g. ``plant.with_params(k=0.9 * plant.k)``.

        Parameters
        ----------
        **changes
            New values of ``J1``, ``J2``, ``k``, ``fc``, ``fs``, ``beta``, ``c1``, ``c2``
            (units as in the class docstring).

        Returns
        -------
        TwoMassFriction
        """
        kw = dict(J1=self.J1, J2=self.J2, k=self.k, fc=self.fc, fs=self.fs,
                  beta=self.beta, c1=self.c1, c2=self.c2)
        kw.update(changes)
        return TwoMassFriction(**kw)

    def u_sum(self, x, u) -> float:
        """Net torque on mass 1 without friction: input, spring and damping.

        Parameters
        ----------
        x : array_like, shape (4,) or (4, n)
            State(s) (rad, rad, rad/s, rad/s).
        u : float
            Input (N m).

        Returns
        -------
        float or ndarray
            ``u_sum`` (N m).
        """
        return (u - self.k * (x[0] - x[1]) - (self.beta + self.c1) * x[2] + self.beta * x[3])

    def energy(self, x) -> np.ndarray:
        """Kinetic + spring energy.

        Parameters
        ----------
        x : array_like, shape (4,) or (4, n)
            State(s) (rad, rad, rad/s, rad/s).

        Returns
        -------
        float or ndarray
            Energy (J).
        """
        x = np.asarray(x, dtype=float)
        return 0.5 * (self.J1 * x[2] ** 2 + self.J2 * x[3] ** 2 + self.k * (x[0] - x[1]) ** 2)

    def mode_of(self, x, u) -> int:
        """Mode at a state under an input (friction law (2)).

        Parameters
        ----------
        x : array_like, shape (4,)
            State (rad, rad, rad/s, rad/s).
        u : float
            Input (N m).

        Returns
        -------
        int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        """
        return self.friction.mode(x[2], self.u_sum(x, u))

    def rhs(self, t, x, u):
        """Right-hand side of eq. (1) with the friction law (2).

        Parameters
        ----------
        t : float
            Time (s), unused (time invariant).
        x : array_like, shape (4,)
            State (rad, rad, rad/s, rad/s).
        u : float
            Input (N m).

        Returns
        -------
        ndarray, shape (4,)
            ``dx/dt``.
        """
        x = np.asarray(x, dtype=float)
        s = self.u_sum(x, u)
        f = self.friction.torque(x[2], s)
        dx = self.A @ x + self.B * (u - f)
        return dx

    def affine(self, mode: int, u: float):
        """Linear dynamics ``dx/dt = A_m x + b_m`` of a mode.

        Parameters
        ----------
        mode : int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        u : float
            Input (N m).

        Returns
        -------
        A_m : ndarray, shape (4, 4)
        b_m : ndarray, shape (4,)
        """
        if mode == STICK:
            return self.A_stick, np.zeros(4)
        return self.A, self.B * self.friction.drive(mode, u)

    def propagate(self, mode: int, x, u: float, tau):
        """Exact state(s) after ``tau`` seconds in ``mode`` (closed-form modal flow).

        Parameters
        ----------
        mode : int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK`` (held for the whole ``tau``).
        x : array_like, shape (4,)
            Start state (rad, rad, rad/s, rad/s).
        u : float
            Input (N m), constant.
        tau : float or array_like
            Time(s) since the start (s), ``>= 0``.

        Returns
        -------
        ndarray
            Shape ``(4,)`` for a scalar ``tau``, ``(4, len(tau))`` for a 1-D array.
        """
        flow = flows(self).by_mode[mode]
        return flow.states(np.asarray(x, dtype=float), self.friction.drive(mode, u), np.asarray(tau, dtype=float))

    def transition(self, mode: int, u: float, h: float):
        """``(Phi, gamma)`` with ``x(h) = Phi x(0) + gamma`` in ``mode`` under input ``u`` (cached).

        Parameters
        ----------
        mode : int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        u : float
            Input (N m).
        h : float
            Time step (s).

        Returns
        -------
        Phi : ndarray, shape (4, 4)
        gamma : ndarray, shape (4,)
        """
        Phi, Gam = flows(self).by_mode[mode].transition(h)
        return Phi, Gam * self.friction.drive(mode, u)

    def grid(self, mode: int, x, u: float, h: float, n: int) -> np.ndarray:
        """Exact states at ``tau = j h / n``, ``j = 0..n``, shape ``(4, n + 1)``.

        Parameters
        ----------
        mode : int
            ``SLIP_POS``, ``SLIP_NEG`` or ``STICK``.
        x : array_like, shape (4,)
            Start state.
        u : float
            Input (N m).
        h : float
            Length (s).
        n : int
            Number of steps, ``>= 1``.

        Returns
        -------
        ndarray, shape (4, n + 1)
        """
        return flows(self).by_mode[mode].grid(np.asarray(x, dtype=float), self.friction.drive(mode, u), h, n)

    def step(self, t, x, u, dt):
        """State after holding an input: exact, with stick-slip events.

        Parameters
        ----------
        t : float
            Time (s), unused (time invariant).
        x : array_like, shape (4,)
            State (rad, rad, rad/s, rad/s).
        u : float
            Input (N m), held for ``dt``.
        dt : float
            Hold time (s), ``> 0``.

        Returns
        -------
        ndarray, shape (4,)
        """
        res = simulate_stickslip(self, [u], dt, x0=x)
        return res.final_state

    def check_state(self, x, name: str = "x0"):
        """Validate a state; ``omega1`` exactly 0 means mass 1 at rest.

        Parameters
        ----------
        x : array_like
            State (rad, rad, rad/s, rad/s).
        name : str
            Name used in the error message.

        Returns
        -------
        ndarray, shape (4,)
        """
        return check_finite_array(x, name, shape=(4,))

