"""Two-mass system with friction (Part II, eq. (1)-(2)) and its exact stick-slip simulation.

The plant :class:`TwoMassFriction` follows the interface of
:class:`workbook.plants.Plant`. States, in this order::

    x = (theta1, theta2, omega1, omega2)     rad, rad, rad/s, rad/s

Input: the motor torque ``u`` (N m) on mass 1, where friction acts too.

:func:`simulate_stickslip` integrates the plant exactly for a
piecewise-constant input: the motion is split into modes

* ``SLIP_POS`` (+1): ``omega1 > 0``, friction ``+fc``: linear, eq. (1) with ``u - fc``;
* ``SLIP_NEG`` (-1): ``omega1 < 0``, friction ``-fc``: linear, eq. (1) with ``u + fc``;
* ``STICK`` (0): ``omega1 = 0``, mass 1 held while ``|u_sum| <= fs``: mass 2 oscillates;

each advanced with the matrix exponential. Events (``omega1`` reaching zero,
breakaway when ``|u_sum|`` exceeds ``fs``) are bracketed on a sub-grid and
located with Brent's method to machine precision; a mode starting at an event
does not re-detect it. The result keeps every segment, so the state at any
time is available exactly (:meth:`StickSlipResult.evaluate`).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from ._checks import check_finite_array, check_positive
from .friction import FrictionLaw
from .plants import Plant

__all__ = ["SLIP_POS", "SLIP_NEG", "STICK", "MODE_NAMES", "TwoMassParameters", "load_two_mass",
           "TwoMassFriction", "Event", "StickSlipResult", "simulate_stickslip",
           "simulate_timestepping", "residual_vibration"]

SLIP_POS, SLIP_NEG, STICK = 1, -1, 0
#: Names of the modes, for legends and mode histories.
MODE_NAMES = {SLIP_POS: "slip+", SLIP_NEG: "slip-", STICK: "stick"}

_PARAM_FIELDS = ("J1", "J2", "k", "fc", "fs", "Umax", "x_f", "T")


@dataclass(frozen=True)
class TwoMassParameters:
    """Parameter set of Part II with provenance (``data/two_mass.json``).

    Attributes
    ----------
    J1, J2 : float
        Inertias of mass 1 (friction and motor side) and mass 2 (kg m^2).
    k : float
        Torsional stiffness (N m/rad).
    fc, fs : float
        Coulomb and static friction on mass 1 (N m), ``fs >= fc``.
    Umax : float
        Input bound of eq. (8) (N m), ``> fc``.
    x_f : float
        Target position of both masses (rad).
    T : float
        LP sampling time (s).
    T_realtime : float
        Sampling time of the real-time loop the profile is exported to (s).
    eps_velocity : float
        Numerical zero of eq. (7) (rad/s).
    provenance : dict
        ``{name: text}`` for every parameter.
    units : dict
        ``{name: unit}``.
    table_I_reading : dict
        Our reading of Table I's lost labels and the alternatives.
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
    provenance: dict = field(default_factory=dict, compare=False)
    units: dict = field(default_factory=dict, compare=False)
    table_I_reading: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        for name in ("J1", "J2", "k", "fc", "fs", "Umax", "x_f", "T", "T_realtime"):
            object.__setattr__(self, name, check_positive(getattr(self, name), name))
        object.__setattr__(self, "eps_velocity",
                           check_positive(self.eps_velocity, "eps_velocity", allow_zero=True))
        FrictionLaw(self.fc, self.fs)  # checks fs >= fc
        if self.Umax <= self.fc:
            raise ValueError(f"Umax must be > fc = {self.fc} N m (else the input cannot move "
                             f"mass 1 against Coulomb friction), got {self.Umax}")

    def plant(self, **overrides) -> "TwoMassFriction":
        """The plant with these parameters; keyword overrides (e.g. ``k=...``) replace fields."""
        kw = dict(J1=self.J1, J2=self.J2, k=self.k, fc=self.fc, fs=self.fs)
        kw.update(overrides)
        return TwoMassFriction(**kw)

    def replace(self, **changes) -> "TwoMassParameters":
        """A copy with some fields changed (validated again)."""
        import dataclasses
        return dataclasses.replace(self, **changes)

    @property
    def x_target(self) -> np.ndarray:
        """Target state ``(x_f, x_f, 0, 0)`` (rad, rad, rad/s, rad/s)."""
        return np.array([self.x_f, self.x_f, 0.0, 0.0])


def load_two_mass(path: str | Path | None = None) -> TwoMassParameters:
    """Load and validate a Part II parameter file.

    Parameters
    ----------
    path : str or Path, optional
        A JSON file with ``{"value", "unit", "provenance"}`` per parameter. A
        bare file name is looked up in the data folder; default
        ``two_mass.json`` there.

    Raises
    ------
    ValueError
        If the file is missing or not JSON, or a field is missing,
        non-numeric, negative or outside its range (the message names it).
    """
    from .examples import DATA_DIR
    p = Path("two_mass.json" if path is None else path)
    if not p.exists() and not p.is_absolute() and len(p.parts) == 1:
        p = DATA_DIR / p
    if not p.exists():
        raise ValueError(f"parameter file {str(path or p.name)!r} not found")
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"parameter file {p.name} is not valid JSON: {exc}") from None
    if not isinstance(d, dict):
        raise ValueError(f"parameter file {p.name} must contain a JSON object")
    vals, prov, units = {}, {}, {}
    for name in _PARAM_FIELDS + ("T_realtime", "eps_velocity"):
        entry = d.get(name)
        if entry is None:
            if name in _PARAM_FIELDS:
                raise ValueError(f"parameter file {p.name} lacks field {name!r}")
            continue
        if not isinstance(entry, dict) or "value" not in entry:
            raise ValueError(f"field {name!r} must be an object with 'value', 'unit', 'provenance'")
        for key in ("unit", "provenance"):
            if not isinstance(entry.get(key), str) or not entry[key].strip():
                raise ValueError(f"field {name!r} lacks a non-empty {key!r}")
        v = entry["value"]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"field {name!r} must be numeric, got {v!r}")
        vals[name] = v
        prov[name] = entry["provenance"]
        units[name] = entry["unit"]
    return TwoMassParameters(**vals, provenance=prov, units=units,
                             table_I_reading=d.get("table_I_reading", {}))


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
        self._cache: dict = {}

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
        """A copy with some parameters changed, e.g. ``plant.with_params(k=0.9 * plant.k)``."""
        kw = dict(J1=self.J1, J2=self.J2, k=self.k, fc=self.fc, fs=self.fs,
                  beta=self.beta, c1=self.c1, c2=self.c2)
        kw.update(changes)
        return TwoMassFriction(**kw)

    def u_sum(self, x, u) -> float:
        """Net torque on mass 1 without friction (N m): input, spring and damping."""
        return (u - self.k * (x[0] - x[1]) - (self.beta + self.c1) * x[2] + self.beta * x[3])

    def energy(self, x) -> np.ndarray:
        """Kinetic + spring energy (J) of states ``x`` (shape ``(4,)`` or ``(4, n)``)."""
        x = np.asarray(x, dtype=float)
        return 0.5 * (self.J1 * x[2] ** 2 + self.J2 * x[3] ** 2 + self.k * (x[0] - x[1]) ** 2)

    def mode_of(self, x, u) -> int:
        """Mode (``SLIP_POS``, ``SLIP_NEG`` or ``STICK``) at state ``x`` under input ``u``."""
        if x[2] > 0:
            return SLIP_POS
        if x[2] < 0:
            return SLIP_NEG
        s = self.u_sum(x, u)
        if abs(s) > self.fs:
            return SLIP_POS if s > 0 else SLIP_NEG
        return STICK

    def rhs(self, t, x, u):
        """``dx/dt`` of eq. (1) with the friction law (2)."""
        x = np.asarray(x, dtype=float)
        s = self.u_sum(x, u)
        f = self.friction.torque(x[2], s)
        dx = self.A @ x + self.B * (u - f)
        return dx

    def affine(self, mode: int, u: float):
        """``(A_m, b_m)`` of the linear dynamics ``dx/dt = A_m x + b_m`` in a mode."""
        if mode == STICK:
            return self.A_stick, np.zeros(4)
        return self.A, self.B * (u - mode * self.fc)

    def propagate(self, mode: int, x, u: float, tau):
        """Exact state(s) after ``tau`` seconds in ``mode`` (matrix exponential).

        ``tau`` may be a scalar (returns shape ``(4,)``) or a 1-D array
        (returns ``(4, len(tau))``).
        """
        A, b = self.affine(mode, u)
        M = np.zeros((5, 5))
        M[:4, :4] = A
        M[:4, 4] = b
        z = np.append(np.asarray(x, dtype=float), 1.0)
        tau_arr = np.atleast_1d(np.asarray(tau, dtype=float))
        E = expm(M[None, :, :] * tau_arr[:, None, None])
        out = (E @ z)[:, :4].T
        if mode == STICK:
            out[2] = 0.0
        return out[:, 0] if np.ndim(tau) == 0 else out

    def _flow(self, mode: int, h: float):
        """Cached ``(Phi, Gamma)`` with ``x(h) = Phi x + Gamma b`` in ``mode``."""
        key = (mode == STICK, float(h))
        hit = self._cache.get(key)
        if hit is None:
            A = self.A_stick if mode == STICK else self.A
            M = np.zeros((8, 8))
            M[:4, :4] = A
            M[:4, 4:] = np.eye(4)
            E = expm(M * h)
            hit = (E[:4, :4], E[:4, 4:])
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[key] = hit
        return hit

    def grid(self, mode: int, x, u: float, h: float, n: int) -> np.ndarray:
        """Exact states at ``tau = j h / n``, ``j = 0..n``, shape ``(4, n + 1)`` (cached flow)."""
        Phi, Gam = self._flow(mode, h / n)
        b = self.affine(mode, u)[1]
        gb = Gam @ b
        out = np.empty((4, n + 1))
        out[:, 0] = x
        for j in range(n):
            out[:, j + 1] = Phi @ out[:, j] + gb
        if mode == STICK:
            out[2] = 0.0
        return out

    def step(self, t, x, u, dt):
        """State after holding ``u`` for ``dt`` s: exact, with stick-slip events."""
        res = simulate_stickslip(self, [u], dt, x0=x)
        return res.x_final

    def check_state(self, x, name: str = "x0"):
        """Validate a state; ``omega1`` exactly 0 means mass 1 at rest."""
        return check_finite_array(x, name, shape=(4,))


@dataclass(frozen=True)
class Event:
    """A mode change of the stick-slip simulation.

    Attributes
    ----------
    t : float
        Time (s).
    kind : str
        ``"stick"``, ``"breakaway+"``, ``"breakaway-"``, ``"reversal+"`` or ``"reversal-"``
        (``+``/``-``: direction of the new slip).
    x : ndarray
        State at the event (after it), shape ``(4,)``.
    u_sum : float
        Net torque on mass 1 without friction at the event (N m).
    """

    t: float
    kind: str
    x: np.ndarray
    u_sum: float


@dataclass
class StickSlipResult:
    """Exact stick-slip trajectory: segments of constant mode and input.

    Attributes
    ----------
    plant : TwoMassFriction
    seg_t0, seg_t1 : ndarray
        Start and end times (s) of the segments.
    seg_mode : ndarray of int
        Mode of each segment (``SLIP_POS``, ``SLIP_NEG``, ``STICK``).
    seg_u : ndarray
        Input (N m) held over each segment.
    seg_x0 : ndarray, shape (4, n_seg)
        State at the start of each segment.
    events : list of Event
        Every mode change, in time order.
    t_samples : ndarray
        Input sample instants and the final time (s).
    x_samples : ndarray, shape (4, len(t_samples))
        Exact states at ``t_samples``.
    u : ndarray
        The input samples that were applied (N m), one per ``T``.
    T : float
        Hold time of each input sample (s).
    t_final : float
        End of the simulation (s).
    """

    plant: TwoMassFriction
    seg_t0: np.ndarray
    seg_t1: np.ndarray
    seg_mode: np.ndarray
    seg_u: np.ndarray
    seg_x0: np.ndarray
    events: list
    t_samples: np.ndarray
    x_samples: np.ndarray
    u: np.ndarray
    T: float
    t_final: float

    @property
    def x_final(self) -> np.ndarray:
        """State at ``t_final``."""
        return self.x_samples[:, -1].copy()

    @property
    def mode_history(self) -> list[tuple[float, float, str]]:
        """Merged ``(t_start, t_end, mode_name)`` intervals, in time order."""
        out = []
        for t0, t1, m in zip(self.seg_t0, self.seg_t1, self.seg_mode):
            name = MODE_NAMES[int(m)]
            if out and out[-1][2] == name and abs(out[-1][1] - t0) <= 1e-15 * max(1.0, t0):
                out[-1] = (out[-1][0], float(t1), name)
            else:
                out.append((float(t0), float(t1), name))
        return out

    def intervals(self, mode: int) -> list[tuple[float, float]]:
        """``(t_start, t_end)`` intervals spent in ``mode``."""
        name = MODE_NAMES[mode]
        return [(a, b) for a, b, m in self.mode_history if m == name]

    def stuck_intervals(self, min_duration: float = 0.0) -> list[tuple[float, float]]:
        """Intervals (s) where mass 1 sticks, at least ``min_duration`` long."""
        return [(a, b) for a, b in self.intervals(STICK) if b - a >= min_duration]

    def time_in_mode(self, mode: int) -> float:
        """Total time (s) spent in ``mode``."""
        sel = self.seg_mode == mode
        return float(np.sum(self.seg_t1[sel] - self.seg_t0[sel]))

    def mode_at(self, t) -> np.ndarray:
        """Mode at time(s) ``t`` (s)."""
        i = self._segment_index(t)
        return self.seg_mode[i]

    def _segment_index(self, t):
        t = np.asarray(t, dtype=float)
        if np.any(t < self.seg_t0[0] - 1e-12) or np.any(t > self.t_final + 1e-12):
            raise ValueError(f"t must lie in [{self.seg_t0[0]}, {self.t_final}] s")
        return np.clip(np.searchsorted(self.seg_t0, t, side="right") - 1, 0, len(self.seg_t0) - 1)

    def evaluate(self, t) -> np.ndarray:
        """Exact states at times ``t`` (s): shape ``(4,)`` for a scalar, ``(4, n)`` for an array."""
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self._segment_index(t)
        out = np.empty((4, len(t)))
        for i in np.unique(idx):
            sel = idx == i
            tau = np.clip(t[sel] - self.seg_t0[i], 0.0, None)
            out[:, sel] = self.plant.propagate(int(self.seg_mode[i]), self.seg_x0[:, i],
                                               float(self.seg_u[i]), tau)
        return out[:, 0] if scalar else out

    def dense(self, dt: float | None = None, n: int = 2000):
        """``(t, x)`` on a uniform grid plus every segment boundary (for plots, animations)."""
        if dt is not None:
            check_positive(dt, "dt")
            grid = np.arange(0.0, self.t_final, dt)
        else:
            grid = np.linspace(self.seg_t0[0], self.t_final, n)
        t = np.union1d(grid, np.append(self.seg_t0, self.t_final))
        return t, self.evaluate(t)

    def input_at(self, t) -> np.ndarray:
        """The held input (N m) at time(s) ``t``."""
        return self.seg_u[self._segment_index(t)]

    def min_velocity1(self, t0: float = 0.0, t1: float | None = None) -> tuple[float, float]:
        """Minimum of ``omega1`` over ``[t0, t1]`` (exact, between samples too).

        Returns ``(omega1_min rad/s, time s)``. Found on each segment from a
        sub-grid refined by Brent's method on ``d omega1/dt = 0``.
        """
        t1 = self.t_final if t1 is None else t1
        best = (math.inf, t0)
        p = self.plant
        for i in range(len(self.seg_t0)):
            a, b = max(self.seg_t0[i], t0), min(self.seg_t1[i], t1)
            if b < a:
                continue
            m, x0, u = int(self.seg_mode[i]), self.seg_x0[:, i], float(self.seg_u[i])
            tau, val = _segment_min(p, m, x0, u, a - self.seg_t0[i], b - self.seg_t0[i], lambda x: x[2])
            if val < best[0]:
                best = (val, self.seg_t0[i] + tau)
        return best

    def energy_balance(self) -> np.ndarray:
        """Residual of the energy balance at every segment end (J).

        ``E(t) - E(0) - W_input + W_friction`` with the input work
        ``sum u * delta theta1`` and the friction work ``sum fc |delta theta1|``
        (both exact for a piecewise-constant input with no damping). Zero up
        to rounding if the simulation is right; the damping work, if damping
        is on, is not included.
        """
        p = self.plant
        x_end = np.column_stack([self.seg_x0[:, 1:], self.x_final[:, None]])
        dth = x_end[0] - self.seg_x0[0]
        w_in = np.cumsum(self.seg_u * dth)
        w_fr = np.cumsum(np.where(self.seg_mode != STICK, p.fc * np.abs(dth), 0.0))
        return p.energy(x_end) - p.energy(self.seg_x0[:, 0]) - w_in + w_fr


def _segment_min(p, mode, x0, u, ta, tb, fun, n_per_period=16):
    """Minimum of ``fun(x(tau))`` for ``tau`` in ``[ta, tb]`` inside one segment."""
    n = max(2, int(math.ceil((tb - ta) / (2 * math.pi / p.omega_n / n_per_period))) + 1)
    taus = np.linspace(ta, tb, n)
    xs = p.propagate(mode, x0, u, taus)
    vals = np.array([fun(xs[:, j]) for j in range(n)])
    j = int(np.argmin(vals))
    best_tau, best = taus[j], vals[j]
    lo, hi = max(j - 1, 0), min(j + 1, n - 1)
    if hi > lo:
        def dfun(tau):
            h = 1e-9 * max(tb - ta, 1e-6)
            return (fun(p.propagate(mode, x0, u, tau + h)) - fun(p.propagate(mode, x0, u, tau - h))) / (2 * h)
        try:
            for a, b in ((taus[lo], taus[j]), (taus[j], taus[hi])):
                if b > a and dfun(a) < 0 < dfun(b):
                    tm = brentq(dfun, a, b, xtol=1e-14)
                    v = fun(p.propagate(mode, x0, u, tm))
                    if v < best:
                        best_tau, best = tm, v
        except ValueError:
            pass
    return best_tau, best


def _first_crossing(p, mode, x0, u, h, g, dg):
    """First ``tau`` in ``(0, h]`` where ``g(x(tau))`` becomes negative, else None.

    ``g >= 0`` at ``tau = 0``. A start exactly at ``g = 0`` with ``dg > 0`` (the
    state just after an event) is not an event: no re-triggering.
    """
    n = max(1, int(math.ceil(h / (2 * math.pi / max(p.omega_n, 1e-12) / 16))))
    taus = np.linspace(0.0, h, n + 1)
    xs = p.grid(mode, x0, u, h, n)
    gv = np.array([g(xs[:, j]) for j in range(n + 1)])
    dv = np.array([dg(xs[:, j]) for j in range(n + 1)])

    def gt(tau):
        return g(p.propagate(mode, x0, u, tau))

    def dgt(tau):
        return dg(p.propagate(mode, x0, u, tau))

    def root(f, a, b):
        """Root of ``f`` in ``[a, b]``; ``None`` if ``f`` (re-evaluated exactly,
        not on the grid) does not change sign there."""
        fa, fb = f(a), f(b)
        if fa == 0.0:
            return a
        if fb == 0.0:
            return b
        if (fa > 0) == (fb > 0):
            return None
        return brentq(f, a, b, xtol=1e-18, rtol=8.9e-16)

    if gv[0] == 0.0 and dv[0] < 0:
        return 0.0
    for j in range(n):
        a, b = taus[j], taus[j + 1]
        if gv[j + 1] < 0:
            if gv[j] > 0:
                r = root(gt, a, b)
                return b if r is None else r
            # gv[j] == 0 (start of segment after an event): bracket the dip
            lo = a
            if dv[j] > 0:  # rises first, then falls: find the maximum
                lo = root(dgt, a, b)
                if lo is None:
                    continue
            r = root(gt, lo, b) if gt(lo) > 0 else None
            return b if r is None else r
        # both ends >= 0: a dip below zero in between has dg < 0 at a and > 0 at b
        if dv[j] < 0 < dv[j + 1]:
            tm = root(dgt, a, b)
            if tm is not None and gt(tm) < 0:
                r = root(gt, a, tm) if gv[j] > 0 else None
                return tm if r is None else r
    return None


def simulate_stickslip(plant: TwoMassFriction, u, T: float, x0=None, t_final: float | None = None,
                       u_after: float = 0.0, max_events: int = 100000) -> StickSlipResult:
    """Exact event-driven simulation of eq. (1)-(2) for a piecewise-constant input.

    Parameters
    ----------
    plant : TwoMassFriction
    u : array_like
        Input samples (N m); sample ``i`` is held on ``[i T, (i+1) T)``.
    T : float
        Hold time of each sample (s), ``> 0``.
    x0 : array_like, optional
        Initial state ``(theta1, theta2, omega1, omega2)``; default rest at 0.
    t_final : float, optional
        End time (s), ``>= len(u) T``; default ``len(u) T``. After the last
        sample the input is ``u_after``.
    u_after : float
        Input after the profile (N m), default 0.
    max_events : int
        Safety bound on the number of mode changes.

    Returns
    -------
    StickSlipResult
    """
    if not isinstance(plant, TwoMassFriction):
        raise ValueError("plant must be a TwoMassFriction")
    T = check_positive(T, "T")
    u = check_finite_array(u, "u")
    if u.ndim != 1 or len(u) == 0:
        raise ValueError("u must be a non-empty 1-D sequence of input samples (N m)")
    x = plant.check_state(np.zeros(4) if x0 is None else x0).copy()
    t_prof = len(u) * T
    t_final = t_prof if t_final is None else check_positive(t_final, "t_final")
    if t_final < t_prof * (1 - 1e-12):
        raise ValueError(f"t_final must be >= len(u) * T = {t_prof} s, got {t_final}")
    # hold intervals: the samples, then the tail with u_after
    starts = list(T * np.arange(len(u)))
    values = list(u)
    if t_final > t_prof * (1 + 1e-12):
        starts.append(t_prof)
        values.append(float(u_after))
    ends = starts[1:] + [t_final]

    fs = plant.fs
    segs_t0, segs_t1, segs_m, segs_u, segs_x = [], [], [], [], []
    events: list[Event] = []
    t_samples = [0.0]
    x_samples = [x.copy()]
    mode = plant.mode_of(x, values[0])
    if mode != STICK and x[2] == 0.0:
        events.append(Event(0.0, "breakaway+" if mode > 0 else "breakaway-", x.copy(),
                            plant.u_sum(x, values[0])))

    def vel(xx, m):
        return m * xx[2]

    for ts, te, uk in zip(starts, ends, values):
        t = ts
        uk = float(uk)
        if mode == STICK and abs(plant.u_sum(x, uk)) > fs:  # breakaway at an input change
            s = plant.u_sum(x, uk)
            mode = SLIP_POS if s > 0 else SLIP_NEG
            events.append(Event(t, "breakaway+" if s > 0 else "breakaway-", x.copy(), s))
        while True:
            h = te - t
            if h <= 0:
                break
            if mode == STICK:
                def g1(xx):
                    return fs - plant.u_sum(xx, uk)

                def g2(xx):
                    return fs + plant.u_sum(xx, uk)

                A, b = plant.affine(STICK, uk)

                def ds(xx):
                    dx = A @ xx + b
                    return -plant.u_sum(dx, 0.0)  # derivative of u_sum (input constant)
                c1 = _first_crossing(plant, STICK, x, uk, h, g1, lambda xx: ds(xx))
                c2 = _first_crossing(plant, STICK, x, uk, h, g2, lambda xx: -ds(xx))
                cands = [(c, s) for c, s in ((c1, +1), (c2, -1)) if c is not None]
                tau, new = min(cands) if cands else (None, None)
            else:
                A, b = plant.affine(mode, uk)
                m = mode
                tau = _first_crossing(plant, mode, x, uk, h, lambda xx: vel(xx, m),
                                      lambda xx: m * (A @ xx + b)[2])
            if tau is None:
                x_end = plant.grid(mode, x, uk, h, 1)[:, 1]
                segs_t0.append(t), segs_t1.append(te), segs_m.append(mode), segs_u.append(uk), segs_x.append(x.copy())
                x, t = x_end, te
                break
            x_ev = plant.propagate(mode, x, uk, tau)
            if tau > 0:
                segs_t0.append(t), segs_t1.append(t + tau), segs_m.append(mode), segs_u.append(uk), segs_x.append(x.copy())
            t = t + tau
            if mode == STICK:
                mode = new
                events.append(Event(t, "breakaway+" if new > 0 else "breakaway-", x_ev.copy(),
                                    plant.u_sum(x_ev, uk)))
            else:
                x_ev[2] = 0.0  # omega1 = 0 exactly at the event
                s = plant.u_sum(x_ev, uk)
                if abs(s) <= fs:
                    mode = STICK
                    events.append(Event(t, "stick", x_ev.copy(), s))
                elif s * mode < 0:
                    mode = -mode
                    events.append(Event(t, "reversal+" if mode > 0 else "reversal-", x_ev.copy(), s))
                # else: numerically grazing, keep slipping
            x = x_ev
            if len(events) > max_events:
                raise ValueError(f"more than max_events={max_events} mode changes: "
                                 "the motion chatters (check fs >= fc and the input)")
        t_samples.append(te)
        x_samples.append(x.copy())
    return StickSlipResult(
        plant=plant, seg_t0=np.array(segs_t0), seg_t1=np.array(segs_t1),
        seg_mode=np.array(segs_m, dtype=int), seg_u=np.array(segs_u),
        seg_x0=np.array(segs_x).T, events=events, t_samples=np.array(t_samples),
        x_samples=np.array(x_samples).T, u=u.copy(), T=T, t_final=float(t_final))


def simulate_timestepping(plant: TwoMassFriction, u, T: float, dt: float, x0=None,
                          t_final: float | None = None, v_zero: float | None = None):
    """Fine-step reference: fixed-step integration with a Karnopp stick band.

    An independent, deliberately simple check of :func:`simulate_stickslip`:
    symplectic Euler steps of ``dt`` seconds; mass 1 is held at rest while
    ``|omega1| < v_zero`` and ``|u_sum| <= fs``. Accurate to ``O(dt)``.

    Returns ``(t, x)`` with ``x`` of shape ``(4, len(t))``.
    """
    T = check_positive(T, "T")
    dt = check_positive(dt, "dt")
    u = check_finite_array(u, "u")
    x = plant.check_state(np.zeros(4) if x0 is None else x0).copy()
    t_final = len(u) * T if t_final is None else t_final
    n = int(round(t_final / dt))
    v_zero = (plant.fc / plant.J1) * dt if v_zero is None else v_zero
    J1, J2, k, fc, fs = plant.J1, plant.J2, plant.k, plant.fc, plant.fs
    b, c1, c2 = plant.beta, plant.c1, plant.c2
    th1, th2, w1, w2 = map(float, x)
    out = np.empty((4, n + 1))
    out[:, 0] = x
    nu = len(u)
    for i in range(n):
        t = i * dt
        j = int(t / T + 1e-9)
        uk = float(u[j]) if j < nu else 0.0
        s = uk - k * (th1 - th2) - (b + c1) * w1 + b * w2
        if abs(w1) < v_zero and abs(s) <= fs:
            w1 = 0.0
            a1 = 0.0
        else:
            sgn = math.copysign(1.0, w1) if w1 != 0 else math.copysign(1.0, s)
            a1 = (s - fc * sgn) / J1
        a2 = (k * (th1 - th2) + b * w1 - (b + c2) * w2) / J2
        w1n = w1 + dt * a1
        if w1 != 0 and w1n * w1 < 0 and abs(s) <= fs:
            w1n = 0.0  # friction cannot reverse the motion within a step
        w1 = w1n
        w2 += dt * a2
        th1 += dt * w1
        th2 += dt * w2
        out[:, i + 1] = (th1, th2, w1, w2)
    return dt * np.arange(n + 1), out


def residual_vibration(plant: TwoMassFriction, x) -> float:
    """Residual vibration amplitude (rad) of state ``x``: the spring deflection
    amplitude ``sqrt(2 E / k)`` of the energy ``E`` left in the system.

    Zero only at rest with the spring relaxed; a state error ``delta`` gives an
    amplitude of order ``|delta|`` (so a curve that is flat at zero means the
    error is second order).
    """
    return float(math.sqrt(2 * plant.energy(np.asarray(x, dtype=float)) / plant.k))
