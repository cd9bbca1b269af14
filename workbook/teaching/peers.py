"""What a user would write instead: the peers of ``python -m workbook bench --peers``.

Each peer is written the way a careful user without this package would
write it, with general-purpose SciPy tools, so that the bench can put the
workbook's own methods next to it in one run:

* :func:`stickslip_solve_ivp`: eq. (1)-(2) of Part II with
  :func:`scipy.integrate.solve_ivp` (DOP853), restarted at every hold
  interval and at every mode change (events: ``omega1 = 0`` while slipping,
  ``|net torque| = fs`` while stuck), against the exact event-driven
  simulator :func:`~workbook.partII.simulate_stickslip`.
* :func:`partI_hybrid_peer`: the impulse law (3) of Part I on the damped
  mass of eqs. (1)-(2) with :func:`scipy.integrate.solve_ivp` (DOP853),
  terminal events at ``x = 0`` (control (i)) and at the stop ``|v| = v_stop``
  (control (ii)), restarted after every impulse and at every step of
  ``D(t)``, against the exact hybrid simulator
  :func:`~workbook.partI.simulate_ideal` (closed-form free motion).
* :data:`LINPROG_SCRIPT`, :func:`linprog_min_time`: the minimum-time LP
  (eqs. (3)-(8), the paper's equality form with the states as variables)
  solved with :func:`scipy.optimize.linprog` (HiGHS interior point) and plain
  bisection on ``N``, as a self-contained script (for the cold, whole-process
  comparison) and as a function (warm), against
  :func:`~workbook.partII.min_time`.

The peers are checked against the workbook's results in
``tests/unit/teaching/test_peers.py`` (the same final state, the same
impulses, the same minimum ``N``): a ratio of times is only worth printing when both sides
compute the same thing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..core.validate import check_choice, check_finite_array, check_int, check_positive

__all__ = ["stickslip_solve_ivp", "HybridPeerResult", "partI_hybrid_peer", "LINPROG_SCRIPT", "linprog_min_time"]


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


@dataclass(frozen=True)
class HybridPeerResult:
    """What :func:`partI_hybrid_peer` found: the impulses and the final state.

    Attributes
    ----------
    t : ndarray
        Impulse times (s), increasing.
    control : tuple of str
        ``"i"`` (at ``x = 0``) or ``"ii"`` (at a stop) per impulse.
    weight : ndarray
        Velocity change of each impulse (m/s).
    final_state : ndarray, shape (2,)
        ``[x (m), v (m/s)]`` at ``t_final``.
    termination : str
        ``"t_final"``, ``"settled"``, ``"stalled"`` or ``"max_impulses"``
        (the words of :data:`workbook.partI.TERMINATIONS`).
    n_solves : int
        Number of ``solve_ivp`` calls (one per piece between impulses and steps of ``D``).
    """

    t: np.ndarray
    control: tuple
    weight: np.ndarray
    final_state: np.ndarray
    termination: str
    n_solves: int


def _crossing_event(x: float, v: float):
    """``x = 0`` reached from the half-plane the state is in (terminal; not the zero it may start on)."""
    side = x if x != 0.0 else v          # on x = 0 the velocity says which half-plane it enters

    def event(_t, y):
        return y[0]
    event.terminal, event.direction = True, (1.0 if side < 0 else -1.0)
    return event


def _slowdown_event(v_stop: float):
    """``|v| = v_stop`` reached from above: the stop detector of control (ii) (terminal)."""
    def event(_t, y):
        return abs(y[1]) - v_stop
    event.terminal, event.direction = True, -1.0
    return event


def _first_event(sol):
    """The terminal event that ended a ``solve_ivp`` run: ``(index, t, x, v)``."""
    hit = [k for k in range(len(sol.t_events)) if len(sol.t_events[k])]
    k = min(hit, key=lambda k: sol.t_events[k][0])
    y = sol.y_events[k][0]
    return k, float(sol.t_events[k][0]), float(y[0]), float(y[1])


def _control_i(law, t: float, v: float, impulses: list) -> float:
    """Control (i) at ``x = 0``: ``v+ = (1 - 2 alpha) v-``, or nothing inside the velocity dead band."""
    if abs(v) <= law.v_deadband:
        return v                                           # too slow: passes through x = 0
    w = -2.0 * law.alpha * v
    impulses.append((t, "i", w))
    return v + w


def _control_ii(law, t: float, x: float, v: float, impulses: list):
    """Control (ii) at a stop: ``(v, armed, active, termination)`` after it."""
    if abs(x) <= law.x_deadband:
        return v, False, False, "settled"
    w = -2.0 * law.beta * abs(x) * np.sign(x)
    impulses.append((t, "ii", w))
    v = v + w
    return (v, True, True, "t_final") if abs(v) > law.v_stop else (v, False, False, "stalled")


def partI_hybrid_peer(example, alpha: float, rtol: float = 1e-10, atol: float = 1e-12, method: str = "DOP853",
                      max_solves: int = 100000, law_overrides: dict | None = None) -> HybridPeerResult:
    """The ideal impulse law (3) on the numerical example by ``solve_ivp`` with events, restarted at every impulse.

    The damped mass ``x'' = -D(t) x'`` (eqs. (1)-(2), no input between
    impulses) is integrated piece by piece: a piece ends at the next step of
    the example's piecewise-constant ``D(t)``, at ``t_final``, or at a
    terminal event. The law's rules: at ``x = 0`` control (i) sets
    ``v+ = (1 - 2 alpha) v-`` unless ``|v-| <= v_deadband`` (then the mass
    passes through); at a stop, ``|v|`` falling to ``v_stop`` while the stop
    detector is armed, control (ii) adds ``-2 beta |x| sign(x)`` unless
    ``|x| <= x_deadband`` (then impulsing ends: settled). The detector
    re-arms only if the kick lifts ``|v|`` above ``v_stop``; otherwise
    impulsing ends (stalled). It also ends after ``max_impulses`` impulses.

    Parameters
    ----------
    example : NumericalExample
        :func:`workbook.partI.numerical_example`: plant, ``x0``, ``beta``,
        ``t_final``, the ideal law's stop threshold and dead bands.
    alpha : float
        Weight factor of control (i), ``0.5 < alpha < 1``.
    rtol, atol : float
        Tolerances of ``solve_ivp``, > 0.
    method : {"DOP853", "RK45", "LSODA", "Radau"}
        The ``solve_ivp`` method.
    max_solves : int
        Most ``solve_ivp`` calls, >= 1.
    law_overrides : dict, optional
        Other settings of the law (``v_stop``, ``x_deadband``,
        ``v_deadband``, ``max_impulses``, ``beta``), passed to
        :meth:`~workbook.partI.NumericalExample.law`; only its values are
        read, none of its methods.

    Returns
    -------
    HybridPeerResult

    Raises
    ------
    ParameterError
        For a bad argument, or more calls than ``max_solves``.
    """
    from scipy.integrate import solve_ivp
    law = example.law(alpha, "ideal", **(law_overrides or {}))
    rtol, atol = check_positive(rtol, "rtol"), check_positive(atol, "atol")
    method = check_choice(method, ("DOP853", "RK45", "LSODA", "Radau"), "method")
    max_solves = check_int(max_solves, "max_solves", 1)
    plant, t_final = example.plant, example.t_final
    t, x, v = 0.0, float(example.x0[0]), float(example.x0[1])
    armed, active, termination, solves = True, True, "t_final", 0
    impulses = []                                          # (t, control, weight)

    while t < t_final:
        if active and len(impulses) >= law.max_impulses:
            active, termination = False, "max_impulses"
        if active and armed and abs(v) <= law.v_stop:      # stopped at the start of the piece
            v, armed, active, termination = _control_ii(law, t, x, v, impulses)
            continue
        solves += 1
        if solves > max_solves:
            raise ParameterError(f"max_solves = {max_solves} exceeded at t = {t:.6g} s")
        D = float(plant.damping(t))
        t_end = min(plant.next_damping_change(t), t_final)
        events = ([_crossing_event(x, v)] + ([_slowdown_event(law.v_stop)] if armed else [])) if active else None
        sol = solve_ivp(lambda _t, y: [y[1], -D * y[1]], (t, t_end), [x, v], method=method, rtol=rtol, atol=atol,
                        events=events)
        if sol.status != 1:                                # no event: on to the next piece
            t, x, v = t_end, float(sol.y[0, -1]), float(sol.y[1, -1])
            continue
        k, t, x, v = _first_event(sol)
        if k == 0:                                         # x = 0: control (i)
            x, v = 0.0, _control_i(law, t, v, impulses)
        else:                                              # a stop: control (ii)
            v, armed, active, termination = _control_ii(law, t, x, v, impulses)
    return HybridPeerResult(np.array([i[0] for i in impulses]), tuple(i[1] for i in impulses),
                            np.array([i[2] for i in impulses]), np.array([x, v]), termination, solves)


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
