"""What a user would write instead: the peers of ``python -m workbook bench --peers``.

Each peer is written the way a careful user without this package would
write it, with general-purpose SciPy tools, so that the bench can put the
workbook's own methods next to it in one run:

* :func:`stickslip_solve_ivp`: eq. (1)-(2) of Part II with
  :func:`scipy.integrate.solve_ivp` (DOP853), restarted at every hold
  interval and at every mode change (events: ``omega1 = 0`` while slipping,
  ``|net torque| = fs`` while stuck), against the exact event-driven
  simulator :func:`~workbook.partII.simulate_stickslip`.
* :data:`LINPROG_SCRIPT`, :func:`linprog_min_time`: the minimum-time LP
  (eqs. (3)-(8), the paper's equality form with the states as variables)
  solved with :func:`scipy.optimize.linprog` (HiGHS interior point) and plain
  bisection on ``N``, as a self-contained script (for the cold, whole-process
  comparison) and as a function (warm), against
  :func:`~workbook.partII.min_time`.

The peers are checked against the workbook's results in
``tests/unit/teaching/test_peers.py`` (the same final state, the same
minimum ``N``): a ratio of times is only worth printing when both sides
compute the same thing.
"""
from __future__ import annotations

import numpy as np

from ..core.errors import ParameterError
from ..core.validate import check_finite_array, check_int, check_positive

__all__ = ["stickslip_solve_ivp", "LINPROG_SCRIPT", "linprog_min_time"]


def _mode_rhs(plant, uk: float, mode: int):
    """Right-hand side of eq. (1) in a mode: ``+1``/``-1`` slipping forwards/backwards, ``0`` stuck."""
    A, B, fc = plant.A, plant.B, plant.friction.fc

    def rhs(_t, x):
        dx = A @ x + B * (uk - (fc * mode))
        if mode == 0:                    # stuck: mass 1 held, omega1 = 0
            dx[0] = dx[2] = 0.0
        return dx
    return rhs


def _net_torque(plant, x, uk: float) -> float:
    """Torque on mass 1 other than friction (N m), with ``omega1 = 0``: ``J1 (A x + B u)[2]``."""
    xs = np.array(x, dtype=float)
    xs[2] = 0.0
    return float((plant.A[2] @ xs + plant.B[2] * uk) / plant.B[2])


def _next_mode(plant, x, uk: float) -> int:
    """Mode at ``omega1 = 0`` (eq. (2)): stuck while ``|net| <= fs``, else slipping the way the net torque pushes."""
    net = _net_torque(plant, x, uk)
    return 0 if abs(net) <= plant.friction.fs else (1 if net > 0 else -1)


def stickslip_solve_ivp(plant, u, T: float, t_final: float | None = None, rtol: float = 1e-10,
                        atol: float = 1e-13, max_restarts: int = 100000) -> np.ndarray:
    """Final state of eq. (1)-(2) under a held input, by ``solve_ivp`` (DOP853) restarted at every event.

    Parameters
    ----------
    plant : TwoMassFriction
        The plant (:meth:`~workbook.partII.TwoMassParameters.plant`).
    u : array_like
        Input samples (N m), sample ``i`` held on ``[i T, (i+1) T)``; 0 after them.
    T : float
        Hold time (s), > 0.
    t_final : float, optional
        End time (s), >= ``len(u) T``; default ``len(u) T``.
    rtol, atol : float
        Tolerances of ``solve_ivp``, > 0.
    max_restarts : int
        Most integrator restarts (mode changes plus holds), >= 1.

    Returns
    -------
    ndarray, shape (4,)
        ``(theta1, theta2, omega1, omega2)`` at ``t_final`` (rad, rad, rad/s, rad/s).

    Raises
    ------
    ParameterError
        For a bad argument, or more restarts than ``max_restarts``.
    """
    from scipy.integrate import solve_ivp
    u = check_finite_array(u, "u").reshape(-1)
    T = check_positive(T, "T")
    t_end = len(u) * T if t_final is None else check_positive(t_final, "t_final")
    if t_end < len(u) * T:
        raise ParameterError(f"t_final must be >= len(u) T = {len(u) * T:g} s, got {t_end!r}")
    rtol, atol = check_positive(rtol, "rtol"), check_positive(atol, "atol")
    max_restarts = check_int(max_restarts, "max_restarts", 1)
    x, t, mode, restarts = np.zeros(4), 0.0, 0, 0
    edges = np.append(T * np.arange(1, len(u) + 1), t_end) if t_end > len(u) * T else T * np.arange(1, len(u) + 1)
    for i, te in enumerate(edges):
        uk = float(u[i]) if i < len(u) else 0.0
        if mode == 0:
            mode = _next_mode(plant, x, uk)
        while t < te - 1e-15:
            restarts += 1
            if restarts > max_restarts:
                raise ParameterError(f"max_restarts = {max_restarts} exceeded at t = {t:.6g} s")
            ev = _stop_event(mode) if mode else _breakaway_event(plant, uk)
            sol = solve_ivp(_mode_rhs(plant, uk, mode), (t, te), x, method="DOP853", rtol=rtol, atol=atol,
                            events=ev)
            if sol.status == 1:                          # an event ended the segment
                t, x = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
                if mode:
                    x[2] = 0.0
                    new = _next_mode(plant, x, uk)
                    mode = new if new != mode else -mode   # a reversal if still pushed on
                else:
                    net = _net_torque(plant, x, uk)
                    mode = 1 if net > 0 else -1
            else:
                t, x = te, sol.y[:, -1].copy()
    return x


def _stop_event(mode: int):
    """``omega1 = 0`` reached from the side of the slip ``mode`` (terminal; not the zero it starts from)."""
    def event(_t, x):
        return x[2]
    event.terminal, event.direction = True, -float(mode)
    return event


def _breakaway_event(plant, uk: float):
    """``|net torque| - fs = 0`` while stuck (terminal, rising)."""
    fs = plant.friction.fs

    def event(_t, x):
        return abs(_net_torque(plant, x, uk)) - fs
    event.terminal, event.direction = True, 1
    return event


#: The peer script of the cold comparison (run as ``python -c``): the LP at T = 1 ms of Table I (our
#: reading), states as variables, x(N) = target as equalities, omega1 >= eps at the samples, plain bisection.
LINPROG_SCRIPT = r'''
import numpy as np
from scipy import sparse
from scipy.linalg import expm
from scipy.optimize import linprog

fc, fs, Umax, xf, T, eps = {fc!r}, {fs!r}, {Umax!r}, {x_f!r}, {T!r}, {eps!r}
A = np.array({A!r})          # eq. (1), states (theta1, theta2, omega1, omega2)
B = np.array({B!r})
M = np.zeros((5, 5))
M[:4, :4], M[:4, 4] = A, B
E = expm(M * T)
Ad, Bd = E[:4, :4], E[:4, 4]


def feasible(N):
    """Variables u(0..N-1), x(0..N); x(0) = 0, x(k+1) = Ad x(k) + Bd (u(k) - fc), x(N) = target."""
    nv = N + 4 * (N + 1)
    r, c, v, b = [], [], [], []
    for i in range(4):                                   # x(0) = 0
        r.append(i); c.append(N + i); v.append(1.0); b.append(0.0)
    for j in range(N):                                   # eq. (5): the slip+ model
        for i in range(4):
            row = 4 + 4 * j + i
            r += [row] * 6
            c += [N + 4 * (j + 1) + i, N + 4 * j, N + 4 * j + 1, N + 4 * j + 2, N + 4 * j + 3, j]
            v += [1.0, -Ad[i, 0], -Ad[i, 1], -Ad[i, 2], -Ad[i, 3], -Bd[i]]
            b.append(-Bd[i] * fc)
    for i, target in enumerate((xf, xf, 0.0, 0.0)):      # eq. (6)
        r.append(4 + 4 * N + i); c.append(N + 4 * N + i); v.append(1.0); b.append(target)
    A_eq = sparse.csr_matrix((v, (r, c)), shape=(8 + 4 * N, nv))
    bounds = [(fs, Umax)] + [(0.0, Umax)] * (N - 1) + [(None, None)] * (4 * (N + 1))   # u(1) >= fs: breakaway
    for j in range(1, N):                                # eq. (7): omega1 >= eps at the samples
        bounds[N + 4 * j + 2] = (eps, None)
    res = linprog(np.zeros(nv), A_eq=A_eq, b_eq=b, bounds=bounds, method="highs-ipm")
    return res.status == 0


lo, hi = {lo}, {hi}
while hi - lo > 1:
    mid = (lo + hi) // 2
    if feasible(mid):
        hi = mid
    else:
        lo = mid
print(hi)
'''


def linprog_min_time(params=None, T: float | None = None, lo: int | None = None, hi: int | None = None,
                     source: bool = False):
    """Minimum ``N`` of the nominal LP by ``scipy.optimize.linprog`` and plain bisection (the peer script, warm).

    Parameters
    ----------
    params : TwoMassParameters, optional
        Default: the shipped ``two_mass`` set.
    T : float, optional
        Sampling time (s), default ``params.T``.
    lo, hi : int, optional
        Bisection bracket (``lo`` infeasible, ``hi`` feasible); default the
        rigid-body bound's ``N`` and 1.3 times it.
    source : bool
        Return the script's source (for a cold ``python -c`` run) instead of running it.

    Returns
    -------
    int or str
        The smallest feasible ``N``, or the script.
    """
    from ..partII import load_two_mass
    from ..partII.exact.friction import rigid_body_min_time
    p = load_two_mass() if params is None else params
    T = p.T if T is None else check_positive(T, "T")
    n_rb = int(rigid_body_min_time(p.J1 + p.J2, p.Umax, p.fc, p.x_f).t_min / T)
    lo = n_rb if lo is None else check_int(lo, "lo", 1)
    hi = int(1.3 * n_rb) if hi is None else check_int(hi, "hi", lo + 1)
    plant = p.plant()
    code = LINPROG_SCRIPT.format(A=np.asarray(plant.A).tolist(), B=np.asarray(plant.B).reshape(-1).tolist(), fc=p.fc,
                                 fs=p.fs, Umax=p.Umax, x_f=p.x_f, T=T, eps=p.eps_velocity, lo=lo, hi=hi)
    if source:
        return code
    scope: dict = {}
    import contextlib
    import io
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "<linprog peer>", "exec"), scope)     # noqa: S102 - our own script
    return int(out.getvalue().split()[-1])
