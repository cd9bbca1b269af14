"""Closed-form (modal) flow of each mode of the two-mass plant, eq. (1)-(2) of Part II.

In every mode the motion is affine, ``dx/dt = A_m x + B b`` with a constant
scalar ``b``: the net drive on mass 1 (slip: ``b = u -+ fc``, eq. (1) with the
Coulomb branch of eq. (2); stick: mass 1 is held, ``b = 0``). ``A`` itself has
a double zero eigenvalue (the rigid-body mode, a Jordan block), so it is not
diagonalised. Only the twist ``d = theta1 - theta2`` and the velocities enter
the dynamics, so we use the reduced coordinates

* slip:  ``y = (w d, omega1, omega2)``,  ``dtheta1/dt = omega1``;
* stick: ``y = (w d, omega2)``,          ``theta1`` constant, ``omega1 = 0``

(``w`` a frequency, so that every coordinate is in rad/s). They obey
``dy/dt = F y + g b`` with ``x = L y + (1, 1, 0, 0) theta1``. ``F`` is
diagonalised once per plant, ``F = V diag(lam) V^-1`` (undamped: ``lam = 0``
for the rigid body and ``+-i omega``); with ``a = V^-1 y(0)`` and
``beta = V^-1 g b``::

    y(tau)      = V (exp(lam tau) a + tau phi1(lam tau) beta)
    theta1(tau) = theta1(0) + c V (tau phi1(lam tau) a + tau^2 phi2(lam tau) beta)

with ``phi1(z) = (e^z - 1)/z`` and ``phi2(z) = (e^z - 1 - z)/z^2`` (a series
for small ``|z|``): exact for ``lam = 0`` (``tau``, ``tau^2/2``: the rigid body
under a constant torque) and at any ``tau``. Propagating, a dense grid and
the scalar event functions then cost a few exponentials and small
elementwise products (no matrix exponential, no multi-threaded BLAS call).

A plant whose ``F`` is (nearly) defective, e.g. a critically damped
oscillator, has an ill-conditioned eigenbasis; its flows fall back to the
matrix exponential of the augmented matrix (:class:`ExpmFlow`: exact, slower). The flows of a plant are built and
cached in :mod:`workbook.partII.exact.flows`.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["ModalFlow", "ExpmFlow"]

#: ``|z|`` below which ``phi2(z)`` is summed as a series (9 terms: error < 1e-17).
_SMALL_Z = 0.05
_PHI2_SERIES = [1.0 / math.factorial(j + 2) for j in range(9)][::-1]   # Horner order


def expm(a):
    """The matrix exponential, :func:`scipy.linalg.expm` itself, imported at the first call.

    Only the fallback flow (:class:`ExpmFlow`) needs it, so building a plant does not load
    ``scipy.linalg``; the name is the module's so that a test can replace it.

    Parameters
    ----------
    a : ndarray, shape (..., n, n)
        A matrix or a stack of matrices.

    Returns
    -------
    ndarray
        The exponential of each matrix.
    """
    from scipy.linalg import expm as scipy_expm
    return scipy_expm(a)


def _phi2_series(z):
    """``phi2(z)`` by its Taylor series (``|z| < _SMALL_Z``); numpy arrays or Python numbers."""
    s = _PHI2_SERIES[0]
    for c in _PHI2_SERIES[1:]:
        s = s * z + c
    return s


def _terms(lam: complex, tau):
    """``(exp(lam tau) - 1, tau phi1(lam tau), tau^2 phi2(lam tau))`` on an array ``tau``."""
    if lam == 0:
        return np.zeros_like(tau), tau, 0.5 * tau * tau
    z = lam * tau
    em1 = np.expm1(z)
    t1 = em1 / lam
    t2 = (t1 - tau) / lam
    small = np.abs(z) < _SMALL_Z
    if small.any():
        t2 = np.where(small, tau * tau * _phi2_series(z), t2)
    return em1, t1, t2


def _terms_scalar(lam: complex, tau: float, need_t2: bool):
    """:func:`_terms` for one Python float ``tau`` (fast, for root finding)."""
    if lam == 0:
        return 0.0, tau, 0.5 * tau * tau
    z = lam * tau
    x, y = z.real, z.imag
    s = math.sin(0.5 * y)
    em1 = complex(math.expm1(x) * math.cos(y) - 2.0 * s * s, math.exp(x) * math.sin(y))
    t1 = em1 / lam
    if not need_t2:
        return em1, t1, 0.0
    t2 = tau * tau * _phi2_series(z) if abs(z) < _SMALL_Z else (t1 - tau) / lam
    return em1, t1, t2


def _dot4(r, x, r0: float) -> float:
    """``r . x + r0`` in Python floats, in the order of :func:`workbook.partII.exact.crossing` (bit-identical)."""
    (r_0, r_1, r_2, r_3), (a, b, c, d) = [float(v) for v in r], [float(v) for v in x]
    return r_0 * a + r_1 * b + r_2 * c + r_3 * d + r0


def _add_start(x0, dx):
    """``x0 + dx``, ``x0`` of shape ``(4,)`` or ``(4, m)`` broadcast over the times of ``dx``."""
    return (x0.reshape((4,) + (1,) * (dx.ndim - 1)) if x0.ndim == 1 else x0) + dx


def _mv(M, X):
    """``M @ X`` as a sum of elementwise products (small ``M``; no BLAS threads)."""
    out = np.multiply.outer(M[:, 0], X[0])
    for j in range(1, M.shape[1]):
        out = out + np.multiply.outer(M[:, j], X[j])
    return out


class ModalFlow:
    """Closed-form flow of one mode (see the module docstring).

    Parameters
    ----------
    A : ndarray, shape (4, 4)
        State matrix of the mode (1/s, 1/s^2).
    B : ndarray, shape (4,)
        Input vector of the drive ``b`` (1/(kg m^2)).
    Ty : ndarray, shape (n, 4)
        Reduced coordinates ``y = Ty x``.
    L : ndarray, shape (4, n)
        Reconstruction ``x = L y + (1, 1, 0, 0) theta1``.
    stick : bool
        True for the stick mode (``omega1`` is set to exactly 0).
    """

    def __init__(self, A, B, Ty, L, stick: bool):
        self.stick = stick
        AL = A @ L
        F, g = Ty @ AL, Ty @ B
        lam, V = np.linalg.eig(F)
        self.cond = float(np.linalg.cond(V))
        lam = np.where((lam.imag == 0) & (np.abs(lam) <= 1e-13 * np.abs(F).max()), 0.0, lam)
        Vinv = np.linalg.inv(V)
        sel = np.flatnonzero(lam.imag >= 0)               # one of each conjugate pair, weight 2
        w = np.where(lam[sel].imag > 0, 2.0, 1.0)
        self.lam = [complex(v) for v in lam[sel]]
        self.Wi = (Vinv @ Ty)[sel]                         # a = Wi x0
        self.gv = (Vinv @ g)[sel]                          # beta = gv b
        self.LVw = (L @ V)[:, sel] * w                     # x = Re(LVw y_modal) + theta1 (1,1,0,0)
        self.cVw = (AL[0] @ V)[sel] * w                    # dtheta1/dt = Re(cVw y_modal)
        self.moves_theta1 = bool(np.any(self.cVw != 0))
        self._transitions: dict = {}

    def coefficients(self, x0, b):
        """Modal coefficients of start states and drives.

        Parameters
        ----------
        x0 : array_like, shape (4,) or (4, m)
            Start state(s).
        b : float or array_like, shape (m,)
            Drive(s) (N m).

        Returns
        -------
        a, beta : ndarray of complex
            ``a = V^-1 y(0)`` and ``beta = V^-1 g b``, shape ``(k,)`` or ``(k, m)``.
        """
        x0 = np.asarray(x0, dtype=float)
        return _mv(self.Wi, x0), np.multiply.outer(self.gv, b)

    def states(self, x0, b, tau) -> np.ndarray:
        """Exact states after ``tau`` s from ``x0`` with drive ``b`` (N m).

        Parameters
        ----------
        x0 : array_like, shape (4,) or (4, m)
            Start state(s).
        b : float or array_like, shape (m,)
            Drive(s) (N m), see :func:`drive`.
        tau : array_like
            Times since the start (s): any shape for one ``x0``, shape ``(m,)``
            (one per column) for ``m`` start states.

        Returns
        -------
        ndarray
            Shape ``(4,) + shape of the result of broadcasting``.
        """
        x0 = np.asarray(x0, dtype=float)
        tau = np.asarray(tau, dtype=float)
        a, beta = self.coefficients(x0, b)
        shape = np.broadcast_shapes(tau.shape, x0.shape[1:])
        dx = np.zeros((4,) + shape)           # increments from x0: exact x0 at tau = 0
        dth = np.zeros(shape)
        for i, lam in enumerate(self.lam):
            em1, t1, t2 = _terms(lam, tau)
            dx += (np.multiply.outer(self.LVw[:, i], em1 * a[i] + t1 * beta[i])).real
            if self.moves_theta1:
                dth = dth + (self.cVw[i] * (t1 * a[i] + t2 * beta[i])).real
        dx[0] = dth
        dx[1] += dth
        out = _add_start(x0, dx)
        if self.stick:
            out[2] = 0.0
        return out

    def transition(self, h: float):
        """``(Phi, Gamma)`` with ``x(h) = Phi x(0) + Gamma b`` (cached per ``h``).

        Parameters
        ----------
        h : float
            Time step (s).

        Returns
        -------
        Phi : ndarray, shape (4, 4)
        Gamma : ndarray, shape (4,)
        """
        h = float(h)
        hit = self._transitions.get(h)
        if hit is None:
            z = np.zeros((4, 5))
            z[:, :4] = np.eye(4)
            cols = self.states(z, np.r_[0.0, 0.0, 0.0, 0.0, 1.0], np.full(5, h))
            hit = (np.ascontiguousarray(cols[:, :4]), cols[:, 4].copy())
            if len(self._transitions) > 512:
                self._transitions.clear()
            self._transitions[h] = hit
        return hit

    def grid(self, x0, b: float, h: float, n: int) -> np.ndarray:
        """States on a uniform grid.

        Parameters
        ----------
        x0 : array_like, shape (4,)
            Start state.
        b : float
            Drive (N m).
        h : float
            Length (s).
        n : int
            Number of steps, ``>= 1``.

        Returns
        -------
        ndarray, shape (4, n + 1)
            States at ``tau = j h / n``, ``j = 0..n``.
        """
        if n == 1:
            Phi, Gam = self.transition(h)
            out = np.empty((4, 2))
            out[:, 0] = x0
            out[:, 1] = Phi.dot(x0) + Gam * b     # 4x4 matrix-vector product: single-threaded
            return out
        return self.states(x0, b, np.linspace(0.0, h, n + 1))

    def functional(self, r, r0: float, x0, b: float):
        """Exact scalar function ``tau -> r . x(tau) + r0`` from ``x0`` with drive ``b``.

        Parameters
        ----------
        r : array_like, shape (4,)
            Weights of the states.
        r0 : float
            Constant.
        x0 : ndarray, shape (4,)
            Start state.
        b : float
            Drive (N m).

        Returns
        -------
        callable
            ``f(tau)`` for a float ``tau`` (s), returning a float.
        """
        r = np.asarray(r, dtype=float)
        a, beta = self.coefficients(x0, b)
        wr = r @ self.LVw
        rt = float(r[0] + r[1])
        terms = []
        for i, lam in enumerate(self.lam):
            P = complex(wr[i] * a[i])
            Q = complex(wr[i] * beta[i] + rt * self.cVw[i] * a[i])
            R = complex(rt * self.cVw[i] * beta[i])
            terms.append((lam, P, Q, R, R != 0))
        const = _dot4(r, x0, r0)            # the value at tau = 0, as the event grid computes it

        def f(tau):
            s = 0.0
            for lam, P, Q, R, need in terms:
                em1, t1, t2 = _terms_scalar(lam, tau, need)
                s += (P * em1 + Q * t1 + R * t2).real
            return const + s
        return f

    def omega1_curvature(self, x0, b, tau_max):
        """Upper bound of ``|d^2 omega1/dt^2|`` (rad/s^3) on ``[0, tau_max]`` for each start state.

        Parameters
        ----------
        x0 : ndarray, shape (4, m)
        b, tau_max : ndarray, shape (m,)
            Drives (N m) and segment lengths (s).

        Returns
        -------
        ndarray, shape (m,)
        """
        a, beta = self.coefficients(x0, b)
        out = np.zeros(np.shape(tau_max))
        for i, lam in enumerate(self.lam):
            grow = np.exp(max(lam.real, 0.0) * np.asarray(tau_max))
            out += np.abs(self.LVw[2, i] * lam * (lam * a[i] + beta[i])) * grow
        return out


class ExpmFlow(ModalFlow):
    """Fallback flow of one mode by the matrix exponential of the augmented matrix.

    Used when the eigenbasis of :class:`ModalFlow` is ill-conditioned (a
    nearly defective ``F``, e.g. critical damping). Same methods, exact, slower.

    Parameters
    ----------
    A : ndarray, shape (4, 4)
        State matrix of the mode.
    B : ndarray, shape (4,)
        Input vector of the drive.
    stick : bool
        True for the stick mode.
    """

    def __init__(self, A, B, stick: bool):
        self.stick = stick
        self.A, self.B = np.asarray(A, float), np.asarray(B, float)
        self._transitions: dict = {}

    def states(self, x0, b, tau) -> np.ndarray:   # docstring: ModalFlow.states
        x0 = np.asarray(x0, dtype=float)
        tau = np.asarray(tau, dtype=float)
        shape = np.broadcast_shapes(tau.shape, x0.shape[1:])
        X0 = np.broadcast_to(x0.reshape(4, -1) if x0.ndim > 1 else x0[:, None], (4, int(np.prod(shape))))
        bb = np.broadcast_to(np.asarray(b, dtype=float).ravel(), (X0.shape[1],))
        tt = np.broadcast_to(tau, shape).ravel()
        M = np.zeros((len(tt), 5, 5))                   # one augmented matrix per column
        M[:, :4, :4] = self.A
        M[:, :4, 4] = np.multiply.outer(bb, self.B)
        E = expm(M * tt[:, None, None])
        out = (E[:, :4, :4] * X0.T[:, None, :]).sum(axis=2).T + E[:, :4, 4].T
        if self.stick:
            out[2] = 0.0
        return out.reshape((4,) + shape)

    def functional(self, r, r0: float, x0, b: float):   # docstring: ModalFlow.functional
        r = np.asarray(r, dtype=float)

        def f(tau):
            return _dot4(r, self.states(x0, b, float(tau)), r0)
        return f

    def omega1_curvature(self, x0, b, tau_max):   # no bound: inf, every grid cell is refined
        return np.full(np.shape(tau_max), np.inf)
