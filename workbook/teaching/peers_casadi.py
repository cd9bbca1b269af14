"""What a user would write instead of the minimum-time search: free-final-time optimal control with CasADi and IPOPT.

The workbook finds the minimum time of Part II by a search on the number of
samples ``N`` of a feasibility LP (:func:`~workbook.partII.min_time`) and, at
that ``N``, by a search on the sample time
(:func:`~workbook.partII.continuous_min_time`, ``t* = N T*``). A user who
knows optimal control but not this package would write the second problem
directly as one nonlinear programme with the final time free, and hand it to
IPOPT through CasADi (:data:`CASADI_SCRIPT`, :func:`casadi_min_time`):

* ``N`` equal intervals of length ``h = t_f / N``, ``t_f`` a decision
  variable, the input ``u(k)`` held on each (ZOH);
* the slip+ model ``x' = A x + B (u - fc)`` of eq. (1) (the nominal design;
  states ``theta1, theta2, omega1, omega2``) by multiple shooting, the states
  at the samples as variables and ``x(k+1) = Phi(h) x(k) + Gamma(h) (u(k) - fc)``
  as equality constraints;
* ``x(0) = 0``, ``x(N) = (x_f, x_f, 0, 0)`` (eq. (6)), ``0 <= u <= Umax``
  (eq. (8)), ``u(0) >= fs`` (breakaway) and ``omega1 >= eps`` at the samples
  ``k = 1..N-1`` (eq. (7)); minimise ``t_f``.

``Phi(h)`` and ``Gamma(h)`` are written exactly, in closed form in ``h``
(:func:`casadi_zoh`), not by a Runge-Kutta step: the plant is a rigid mode
plus one undamped oscillatory mode, so with ``A = [[0, I], [-K, 0]]`` and
``K`` of rank one (``K K = w^2 K``, ``w^2 = trace K``), ``expm(A h)`` is
built from ``cos(w h)`` and ``sin(w h)`` on the two spectral projectors of
``K``. The peer therefore solves exactly the LP family of Part II with the
sample time free, which is what makes the comparison fair: both sides
compute the same ``t_f`` at the same ``N``, one by LPs and a bracket on
``T``, the other by one interior-point NLP. The input is scaled by ``Umax``
(IPOPT's bound relaxation of about 1e-8 is then relative to ``Umax``) and
IPOPT's tolerance set to 1e-10, so that ``t_f`` is resolved far below the
1e-5 s of the comparison. The initial guess uses nothing of this package:
``t_f`` 1.2 times the rigid-body bound, its bang-coast input, the states on
a straight line from start to target.

``tests/unit/teaching/test_peers_casadi.py`` checks the closed-form ZOH
against :func:`scipy.linalg.expm`, the peer's ``t_f`` against
:func:`~workbook.partII.continuous_min_time` at the same ``N`` (and inside
``((N - 1) T, N T]`` of the search), its input against the constraints by
re-simulating it with :func:`~workbook.partII.predict_states` at
``h = t_f / N``, and the cold script against the warm function. CasADi is
not a dependency of the workbook: it is imported only when a peer runs.
"""
from __future__ import annotations

import contextlib
import io
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import SolverError
from ..core.validate import check_int, check_positive

__all__ = ["CASADI_SCRIPT", "CasadiMinTime", "casadi_zoh", "casadi_min_time"]

#: The data and the closed-form ZOH of the peer script (also run alone by :func:`casadi_zoh`).
_HEAD = r'''
import numpy as np
import casadi as ca

fc, fs, Umax, xf, eps, J, N = {fc!r}, {fs!r}, {Umax!r}, {x_f!r}, {eps!r}, {J!r}, {N!r}
A = np.array({A!r})          # eq. (1), states (theta1, theta2, omega1, omega2), no damping
B = np.array({B!r})

# Exact ZOH of x' = A x + B w over a free step h. Two masses and a spring: A = [[0, I], [-K, 0]],
# B = [0; b], K of rank one, K @ K = w2 K with w2 = trace K (the oscillatory mode's w^2). P1 = K / w2 and
# P0 = I - P1 project onto the oscillatory and the rigid mode, and
#   expm(A h) = [[C, S], [-K S, C]],       C = P0 + cos(w h) P1,  S = h P0 + sin(w h) / w P1,
#   int_0^h expm(A s) ds B = [R b; S b],   R = h^2 / 2 P0 + (1 - cos(w h)) / w2 P1.
K, b = -A[2:, :2], B[2:]
w2 = float(np.trace(K))
assert np.allclose(A[:2], np.hstack([np.zeros((2, 2)), np.eye(2)])) and np.allclose(A[2:, 2:], 0)
assert np.allclose(B[:2], 0) and np.allclose(K @ K, w2 * K), "not a two-mass spring plant"
w = w2 ** 0.5
P1 = ca.DM(K / w2)
P0 = ca.DM.eye(2) - P1


def zoh(h):
    """Phi(h) (4 x 4) and Gamma(h) (4 x 1) of the ZOH; h a number or a CasADi expression."""
    c, s = ca.cos(w * h), ca.sin(w * h) / w
    r = 2 * ca.sin(w * h / 2) ** 2 / w2                  # (1 - cos(w h)) / w2 without the cancellation
    C, S, R = P0 + c * P1, h * P0 + s * P1, h ** 2 / 2 * P0 + r * P1
    Phi = ca.vertcat(ca.horzcat(C, S), ca.horzcat(-ca.DM(K) @ S, C))
    return Phi, ca.vertcat(R @ ca.DM(b), S @ ca.DM(b))
'''

#: The problem and its solution (after :data:`_HEAD`).
_BODY = r'''

# The guess, without a model of the spring: 1.2 x the rigid-body bound, its bang-coast input, a straight line.
a1, a2 = (Umax - fc) / J, fc / J                        # rigid body: accelerating at Umax, coasting against fc
v_peak = (2 * xf * a1 * a2 / (a1 + a2)) ** 0.5
tf0 = 1.2 * (v_peak / a1 + v_peak / a2)
s = np.linspace(0.0, 1.0, N + 1)

opti = ca.Opti()
X = opti.variable(4, N + 1)                             # x(0..N) at the samples: multiple shooting
v = opti.variable(1, N)                                 # u(k) / Umax, held on [k h, (k + 1) h)
tf = opti.variable()
Phi, Gam = zoh(tf / N)
opti.minimize(tf)
opti.subject_to(X[:, 1:] == Phi @ X[:, :-1] + Gam @ (Umax * v - fc))    # eq. (5): the slip+ model
opti.subject_to(X[:, 0] == 0)
opti.subject_to(X[:, N] == ca.DM([xf, xf, 0.0, 0.0]))                  # eq. (6)
opti.subject_to(opti.bounded(0, v, 1))                                 # eq. (8)
opti.subject_to(v[0] >= fs / Umax)                                     # breakaway
opti.subject_to(X[2, 1:N] >= eps)                                      # eq. (7): omega1 >= eps at the samples
opti.subject_to(tf >= 0)
opti.set_initial(tf, tf0)
opti.set_initial(v, (np.arange(N) * tf0 / N < v_peak / a1).astype(float))
opti.set_initial(X, np.vstack([xf * s, xf * s, np.full(N + 1, xf / tf0), np.full(N + 1, xf / tf0)]))
opti.solver("ipopt", {{"print_time": 0, "record_time": True}}, {{"print_level": 0, "sb": "yes", "tol": 1e-10}})
sol = opti.solve()
t_f = float(sol.value(tf))
print(repr(t_f))
'''

#: The peer script of the cold comparison (run as ``python -c``; it prints ``t_f`` in s): the LP of Part II
#: with the sample time free, ``N`` intervals of ``t_f / N``, exact ZOH, multiple shooting, CasADi ``Opti`` + IPOPT.
CASADI_SCRIPT = _HEAD + _BODY


@dataclass(frozen=True)
class CasadiMinTime:
    """What :func:`casadi_min_time` found.

    Attributes
    ----------
    t_f : float
        Minimum final time (s) with ``N`` equal intervals.
    N : int
        Number of intervals (input samples).
    u : ndarray, shape (N,)
        The input (N m), ``u[k]`` held on ``[k h, (k + 1) h)``, ``h = t_f / N``.
    iterations : int
        IPOPT iterations.
    status : str
        IPOPT's return status (``"Solve_Succeeded"``, ...).
    solve_time : float
        IPOPT's own wall time (s), its calls back into CasADi included.
    wall_time : float
        Wall time (s) of building the problem and solving it (the script run in this process).
    """

    t_f: float
    N: int
    u: np.ndarray
    iterations: int
    status: str
    solve_time: float
    wall_time: float

    @property
    def h(self) -> float:
        """Interval length ``t_f / N`` (s)."""
        return self.t_f / self.N


def _script(p, N: int, part: str) -> str:
    """``part`` of the script (a format string) filled in with the values of ``p`` and ``N``."""
    plant = p.plant()
    return part.format(A=np.asarray(plant.A).tolist(), B=np.asarray(plant.B).reshape(-1).tolist(), fc=p.fc,
                       fs=p.fs, Umax=p.Umax, x_f=p.x_f, eps=p.eps_velocity, J=p.J1 + p.J2, N=N)


def _run(code: str, name: str, scope: dict | None = None) -> dict:
    """Run the script ``code`` in ``scope`` (default a fresh one), its output swallowed: the scope it leaves."""
    scope = {} if scope is None else scope
    scope["__name__"] = name
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(code, f"<{name}>", "exec"), scope)     # noqa: S102 - our own script
    return scope


def casadi_zoh(h, params=None):
    """The peer's closed-form ZOH at a step ``h`` (the head of :data:`CASADI_SCRIPT`, run alone).

    Parameters
    ----------
    h : float
        Step (s), > 0.
    params : TwoMassParameters, optional
        Default: the shipped ``two_mass`` set.

    Returns
    -------
    Phi : ndarray, shape (4, 4)
        ``expm(A h)``.
    Gamma : ndarray, shape (4,)
        ``int_0^h expm(A s) ds B``.

    Raises
    ------
    ParameterError
        For ``h`` not > 0.
    """
    from ..partII import load_two_mass
    h = check_positive(h, "h")
    p = load_two_mass() if params is None else params
    Phi, Gam = _run(_script(p, 1, _HEAD), "casadi zoh")["zoh"](h)
    return np.array(Phi, dtype=float), np.array(Gam, dtype=float).reshape(-1)


def casadi_min_time(params=None, N: int | None = None, T: float | None = None, source: bool = False):
    """Minimum final time with ``N`` equal ZOH intervals by CasADi + IPOPT (the peer script, warm).

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: the shipped ``two_mass`` set.
    N : int, optional
        Number of intervals, >= 2; default the ``N`` of the workbook's
        search at ``T`` (``min_time(params, T=T).N``, 721 at 1 ms).
    T : float, optional
        Sampling time (s) of that search, > 0, default ``params.T``; not
        used when ``N`` is given.
    source : bool
        Return the script's source (for a cold ``python -c`` run) instead of running it.

    Returns
    -------
    CasadiMinTime or str
        The solution, or the script.

    Raises
    ------
    ParameterError
        For a bad argument.
    SolverError
        If IPOPT does not solve the problem.
    """
    from ..partII import load_two_mass
    p = load_two_mass() if params is None else params
    if N is None:
        from ..partII import min_time
        N = min_time(p, T=p.T if T is None else check_positive(T, "T")).N
    N = check_int(N, "N", 2)
    code = _script(p, N, CASADI_SCRIPT)
    if source:
        return code
    scope: dict = {}
    t0 = time.perf_counter()
    try:
        _run(code, "casadi peer", scope)
    except RuntimeError as exc:                     # opti.solve() failed: IPOPT's status says why
        status = scope["opti"].stats().get("return_status", exc) if "opti" in scope else exc
        raise SolverError(f"IPOPT did not solve the peer's problem with N = {N}: {status}") from exc
    wall = time.perf_counter() - t0
    stats = scope["sol"].stats()
    u = p.Umax * np.asarray(scope["sol"].value(scope["v"]), dtype=float).reshape(-1)
    return CasadiMinTime(t_f=scope["t_f"], N=N, u=u, iterations=int(stats["iter_count"]),
                         status=str(stats["return_status"]), solve_time=float(stats["t_wall_total"]),
                         wall_time=wall)
