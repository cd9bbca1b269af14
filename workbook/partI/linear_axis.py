"""The Part I case study on a virtual linear axis (Ruderman & Iwasaki, Sec. IV): the axis, the law, the runs.

There is no hardware here: this is a *virtual testbed* built from what the
paper states (nominal model ``x'' + 22.15 x' = 2.077e4 u`` (Sec. IV-A), 500 us
sampling, ``|u| <= 1.5 N m``, 0.3 um encoder, 20 um ball-screw backlash, a
secondary mode that depends on the load position) plus our stated
assumptions (the ``linear_axis`` parameter set):

* :class:`AxisParameters` and :func:`load_linear_axis`: the validated parameter set.
* :class:`LinearAxis`: two inertias, motor side and carriage (load), coupled
  through the ball screw with backlash (a dead zone of the total gap) and a
  contact stiffness (the secondary mode); viscous damping of the nominal model
  split between the two, Coulomb friction on the carriage, regularised, with a
  position-dependent ripple. Mass-normalised: the rigid, backlash-free limit
  is the paper's nominal model plus Coulomb friction.
* :func:`identify_coulomb`: the Coulomb level that reproduces one of the
  paper's reported zero-crossing velocities (the data set's ``coulomb_from``
  names which: 45 mm/s from -0.2 mm); :func:`crossing_velocity` then predicts
  the other case (paper: about 15 mm/s from -0.6 mm).
* :func:`backlash_events`: what the motor side does in the backlash during a
  run (traversals from flank to flank, flank impacts and their energy), on
  the run resampled between its samples (:func:`fine_states`).
* :class:`PulseModulatedController`: the impulse law of Part I as in the
  experiment: motor-side encoder (quantised), velocity by backward difference,
  every impulse modulated into pulses of at most ``u_max`` with the same area
  (the paper's "modulated pulses").
* :func:`case_runs`: seeded repeated runs (friction level and ripple, secondary
  mode, initial velocity vary from run to run) and their ranking.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import NumericalError, ParameterError
from ..core.params import ParameterSet, load_parameters
from ..core.plant import Plant, rk4_step
from ..core.roots import bracketed_root
from ..core.sampled import SampledResult, simulate_sampled
from ..core.validate import check_int, check_positive, check_range
from .controller import SampledImpulseController
from .ideal import ImpulseLaw

__all__ = ["AxisParameters", "load_linear_axis", "LinearAxis", "fine_states", "count_traversals",
           "BacklashEvents", "backlash_events", "identify_coulomb",
           "crossing_velocity", "PulseModulatedController", "AxisRun", "draw_runs",
           "free_motion", "controlled_run", "case_runs", "rank_runs"]

@dataclass(frozen=True)
class AxisParameters:
    """Parameters of the virtual axis (see ``data/linear_axis.json`` for provenance).

    Units: mm, s, N m; accelerations are per unit total mass (mm/s^2).
    Validated when made (:class:`~workbook.core.errors.ParameterError` names
    the field and its range).

    Attributes
    ----------
    gain, D : float
        Nominal model ``x'' + D x' = gain u``: gain (mm/s^2 per N m) and
        viscous damping (1/s), > 0.
    dt : float
        Sampling time of the control loop (s), > 0.
    u_max : float
        Input bound (N m), > 0.
    resolution : float
        Motor-side encoder resolution (mm), > 0.
    backlash : float
        Total ball-screw gap (mm), > 0.
    alpha, beta : float
        Weight factors of the impulse law: alpha (-) in (0.5, 1), beta (1/s) > 0.
    v0 : float
        Nominal velocity when the PI loop is switched off (mm/s), > 0.
    x0_list : tuple of float
        Start positions of the case study (mm), all < 0.
    v_cross_paper : tuple of float
        The paper's velocity at the first zero crossing (mm/s), one per start.
    motor_share : float
        Share of the inertia on the motor side of the backlash (-), in (0, 1).
    f2, zeta2 : float
        Secondary mode (Hz), > 0, and its damping ratio (-), in [0, 1).
    coulomb_from : int
        Index into ``x0_list`` of the crossing that identifies the Coulomb level.
    v_reg : float
        Velocity of the ``tanh`` regularisation of Coulomb friction (mm/s), > 0.
    spread : dict
        Run-to-run variation: relative ``coulomb``, ``position_ripple``, ``f2``
        and ``v0`` in [0, 1), and ``ripple_period`` (mm), > 0.
    x_deadband, v_stop : float
        Position dead band (mm) and stop threshold (mm/s) of the law, > 0.
    t_final : float
        Simulated time of a run (s), > 0.
    holdoff : float
        Detector hold-off after the last sample of a pulse (s), >= 0.
    parameters : ParameterSet
        The loaded set (units, provenance); ``None`` for a set built in code.
    """

    gain: float
    D: float
    dt: float
    u_max: float
    resolution: float
    backlash: float
    alpha: float
    beta: float
    v0: float
    x0_list: tuple
    v_cross_paper: tuple
    motor_share: float
    f2: float
    zeta2: float
    coulomb_from: int
    v_reg: float
    spread: dict
    x_deadband: float
    v_stop: float
    t_final: float
    holdoff: float
    parameters: ParameterSet = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        check_positive(self.holdoff, "holdoff", allow_zero=True)
        for name in ("gain", "D", "dt", "u_max", "resolution", "backlash", "beta", "v0", "f2",
                     "v_reg", "x_deadband", "v_stop", "t_final"):
            check_positive(getattr(self, name), name)
        check_range(self.alpha, "alpha", 0.5, 1.0)
        check_range(self.motor_share, "motor_share", 0.0, 1.0)
        check_range(self.zeta2, "zeta2", 0.0, 1.0, lo_open=False)
        if not self.x0_list or any(x >= 0 for x in self.x0_list):
            raise ParameterError(f"x0_list must hold negative start positions (mm), got {self.x0_list}")
        if len(self.v_cross_paper) != len(self.x0_list):
            raise ParameterError("v_cross_paper must have one entry per x0_list entry")
        if not 0 <= self.coulomb_from < len(self.x0_list):
            raise ParameterError(f"coulomb_from must index x0_list (0..{len(self.x0_list) - 1}), "
                             f"got {self.coulomb_from}")
        for key in ("coulomb", "position_ripple", "f2", "v0"):
            check_range(self.spread.get(key, -1), f"spread.{key}", 0.0, 1.0, lo_open=False, hi_open=True)
        check_positive(self.spread.get("ripple_period", -1), "spread.ripple_period")

    @property
    def coulomb(self) -> float:
        """Coulomb level (mm/s^2, whole axis) identified from the paper's crossing velocity."""
        i = self.coulomb_from
        return identify_coulomb(self.D, self.x0_list[i], self.v0, self.v_cross_paper[i])

    def law(self) -> ImpulseLaw:
        """The impulse law of Sec. IV-C with our dead bands (mm, mm/s).

        Returns
        -------
        ImpulseLaw
            ``alpha`` and ``beta`` of the set (0.65 and 20 1/s in the shipped
            one), ``v_stop`` also as the velocity dead band, ``x_deadband``,
            and at most 200 impulses.
        """
        return ImpulseLaw(alpha=self.alpha, beta=self.beta, v_stop=self.v_stop,
                          x_deadband=self.x_deadband, v_deadband=self.v_stop, max_impulses=200)


def load_linear_axis(source="linear_axis") -> AxisParameters:
    """Read and validate the virtual linear axis's parameter set.

    Parameters
    ----------
    source : str or Path
        Data-set name or JSON file (see :func:`workbook.core.params.load_parameters`).

    Returns
    -------
    AxisParameters
    """
    names = tuple(f for f in AxisParameters.__dataclass_fields__ if f != "parameters")
    ps = load_parameters(source, required=names)
    kw = {}
    for name in names:
        v = ps.value(name)
        kw[name] = dict(v) if name == "spread" else v
    return AxisParameters(**kw, parameters=ps)


# rigid axis with Coulomb friction, free motion forwards (v > 0):
#   dv/dx = -D - a / v   =>   x(v) - x0 = (v0 - v)/D - (a/D^2) ln((D v0 + a)/(D v + a))
def _distance(D: float, a: float, v0: float, v: float) -> float:
    if a == 0.0:
        return (v0 - v) / D
    return (v0 - v) / D - a / D ** 2 * math.log((D * v0 + a) / (D * v + a))


def identify_coulomb(D: float, x0: float, v0: float, v_cross: float) -> float:
    """Coulomb level ``a`` (mm/s^2) such that free motion from ``(x0, v0)`` crosses 0 at ``v_cross``.

    Rigid model ``x'' = -D x' - a`` (moving forwards), solved for ``a`` by
    root finding on the closed-form distance.

    Parameters
    ----------
    D : float
        Viscous damping (1/s), > 0.
    x0 : float
        Start position (mm), < 0.
    v0 : float
        Start velocity (mm/s), > 0.
    v_cross : float
        Velocity at ``x = 0`` to reproduce (mm/s), in (0, v0).

    Returns
    -------
    float
        The Coulomb level ``a`` (mm/s^2), >= 0.

    Raises
    ------
    ParameterError
        If ``x0 >= 0`` or ``v_cross >= v0``, or if viscous damping alone
        already slows the axis below ``v_cross`` (no ``a >= 0`` fits).
    """
    D, v0, v_cross = check_positive(D, "D"), check_positive(v0, "v0"), check_positive(v_cross, "v_cross")
    dist = -x0
    if dist <= 0 or v_cross >= v0:
        raise ParameterError(f"need x0 < 0 and v_cross < v0, got x0={x0}, v_cross={v_cross}, v0={v0}")
    if _distance(D, 0.0, v0, v_cross) < dist:
        raise ParameterError(f"viscous damping alone (D={D}) reaches x=0 below {v_cross} mm/s: no Coulomb level fits")
    hi, doublings = 1.0, 0
    while _distance(D, hi, v0, v_cross) > dist:
        hi, doublings = 2 * hi, doublings + 1
        if doublings > 200:                                        # the budget of the bracket search
            raise NumericalError(f"identify_coulomb: no bracket for the Coulomb level up to {hi:.3g} mm/s^2 "
                                 f"(D = {D}, x0 = {x0}, v0 = {v0}, v_cross = {v_cross})")
    return bracketed_root(lambda a: _distance(D, a, v0, v_cross) - dist, 0.0, hi, xtol=1e-10,
                          what=f"Coulomb level for v_cross = {v_cross} mm/s from x0 = {x0} mm, v0 = {v0} mm/s, "
                               f"D = {D} 1/s")


def crossing_velocity(D: float, a: float, x0: float, v0: float) -> float:
    """Velocity (mm/s) at ``x = 0`` of the rigid free motion from ``(x0, v0)``; 0 if it stops before.

    Parameters
    ----------
    D : float
        Viscous damping (1/s), > 0.
    a : float
        Coulomb level (mm/s^2), >= 0.
    x0 : float
        Start position (mm), normally < 0.
    v0 : float
        Start velocity (mm/s), > 0.

    Returns
    -------
    float
        Velocity at the crossing (mm/s), in ``[0, v0)``.
    """
    D, v0 = check_positive(D, "D"), check_positive(v0, "v0")
    a = check_positive(a, "a", allow_zero=True)
    if _distance(D, a, v0, 0.0) <= -x0:
        return 0.0
    return bracketed_root(lambda v: _distance(D, a, v0, v) + x0, 0.0, v0, xtol=1e-10,
                          what=f"crossing velocity from x0 = {x0} mm, v0 = {v0} mm/s, D = {D} 1/s, a = {a} mm/s^2")


class LinearAxis(Plant):
    """Motor side and carriage coupled through a ball screw with backlash (mass-normalised).

    With ``mu`` the motor share of the inertia, ``delta = x_m - x_l`` and
    ``h`` half the backlash, the screw force (per unit total mass) is
    ``f = k s + c (v_m - v_l)`` in contact (``s = delta -+ h`` beyond the gap)
    and 0 inside it; ``k = (2 pi f2)^2 mu (1 - mu)``, ``c = 2 zeta2 (2 pi f2) mu (1 - mu)``.

    .. math:: \\mu \\ddot x_m = g u - \\mu D \\dot x_m - f, \\qquad
              (1-\\mu) \\ddot x_l = f - (1-\\mu) D \\dot x_l - a(x_l) \\tanh(\\dot x_l / v_r)

    with ``a(x) = a_c (1 + r sin(2 pi x / p + phi))``. The rigid limit is the
    paper's nominal model ``x'' + D x' = g u`` plus Coulomb friction.

    Parameters
    ----------
    params : AxisParameters
        Gain, damping, motor share, backlash, secondary mode, ripple period.
    coulomb : float
        Coulomb level ``a_c`` (mm/s^2), >= 0.
    ripple, ripple_phase : float
        Relative ripple ``r`` in [0, 1) and its phase ``phi`` (rad).
    f2 : float, optional
        Secondary mode (Hz), default ``params.f2``.
    n_sub : int
        RK4 sub-steps per sample (:meth:`Plant.step`), >= 1.
    """

    state_names = ("x_m", "v_m", "x_l", "v_l")
    state_units = ("mm", "mm/s", "mm", "mm/s")
    input_name = "u"
    input_unit = "N m"

    def __init__(self, params: AxisParameters, coulomb: float, ripple: float = 0.0,
                 ripple_phase: float = 0.0, f2: float | None = None, n_sub: int = 10):
        self.params = params
        self.coulomb = check_positive(coulomb, "coulomb", allow_zero=True)
        self.ripple = check_range(ripple, "ripple", 0.0, 1.0, lo_open=False)
        self.ripple_phase = float(ripple_phase)
        self.f2 = check_positive(params.f2 if f2 is None else f2, "f2")
        mu = params.motor_share
        w2 = 2 * math.pi * self.f2
        self.k = w2 ** 2 * mu * (1 - mu)
        self.c = 2 * params.zeta2 * w2 * mu * (1 - mu)
        self.rk4_substeps = check_int(n_sub, "n_sub", 1)     # Plant.step: RK4 (backlash and friction are nonlinear)

    def friction(self, x_l, v_l):
        """Carriage friction per unit total mass (mm/s^2): regularised Coulomb with ripple.

        Parameters
        ----------
        x_l : float or ndarray
            Carriage position (mm).
        v_l : float or ndarray
            Carriage velocity (mm/s).

        Returns
        -------
        float or ndarray
            ``a_c (1 + r sin(2 pi x_l / p + phi)) tanh(v_l / v_reg)`` (mm/s^2).
        """
        p = self.params
        level = self.coulomb * (1 + self.ripple * np.sin(2 * np.pi * x_l / p.spread["ripple_period"]
                                                         + self.ripple_phase))
        return level * np.tanh(v_l / p.v_reg)

    def penetration(self, delta):
        """Compression of the screw contact (mm): how far ``delta = x_m - x_l`` lies beyond the gap.

        ``delta - h`` beyond the drive flank (``delta > h``), ``delta + h``
        beyond the opposite flank (``delta < -h``), 0 inside the gap
        (``|delta| <= h``), with ``h`` half the backlash: ``delta`` minus
        ``delta`` clipped to ``[-h, h]``. The one definition of the backlash
        that :meth:`screw_force`, :meth:`contact_side` and
        :func:`backlash_events` use.

        Parameters
        ----------
        delta : float or ndarray
            Motor minus carriage position (mm).

        Returns
        -------
        float or ndarray
            The penetration (mm), same shape as ``delta``.
        """
        h = self.params.backlash / 2
        if isinstance(delta, np.ndarray):
            return delta - np.minimum(np.maximum(delta, -h), h)
        return delta - min(max(delta, -h), h)

    def contact_side(self, delta):
        """Which flank of the backlash the motor side touches: +1 drive flank, -1 opposite flank, 0 in the gap.

        Parameters
        ----------
        delta : float or ndarray
            Motor minus carriage position ``x_m - x_l`` (mm).

        Returns
        -------
        int or ndarray of int
            ``sign(penetration(delta))``.
        """
        side = np.sign(self.penetration(delta))
        return side.astype(int) if isinstance(side, np.ndarray) else int(side)

    def screw_force(self, x):
        """Force of the screw on the carriage per unit total mass (mm/s^2); 0 inside the backlash.

        Parameters
        ----------
        x : array_like, shape (4,) or (4, n)
            State ``(x_m, v_m, x_l, v_l)`` (mm, mm/s), or ``n`` states side by side.

        Returns
        -------
        float or ndarray, shape (n,)
            ``k s + c (v_m - v_l)`` in contact (``s`` = :meth:`penetration`), 0 inside the gap (mm/s^2).
        """
        s = self.penetration(x[0] - x[2])
        if isinstance(s, np.ndarray):
            return np.where(s != 0, self.k * s + self.c * (x[1] - x[3]), 0.0)
        if s == 0:
            return 0.0
        return self.k * s + self.c * (x[1] - x[3])

    def rhs(self, t, x, u):
        """Right-hand side of the two-inertia model (class docstring); states side by side allowed.

        Parameters
        ----------
        t : float
            Time (s).
        x : array_like, shape (4,) or (4, n)
            State ``(x_m, v_m, x_l, v_l)`` (mm, mm/s).
        u : float or ndarray, shape (n,)
            Input (N m).

        Returns
        -------
        ndarray, shape (4,) or (4, n)
        """
        p = self.params
        mu = p.motor_share
        f = self.screw_force(x)
        return np.array([x[1], (p.gain * u - mu * p.D * x[1] - f) / mu,
                         x[3], (f - (1 - mu) * p.D * x[3] - self.friction(x[2], x[3])) / (1 - mu)])

    def start_state(self, x0: float, v0: float) -> np.ndarray:
        """Moving forwards at ``v0`` (mm/s), motor at ``x0`` (mm) pushing: gap closed on the drive side.

        The carriage lags by half the backlash plus the steady deflection
        ``friction / k`` that carries the friction.

        Parameters
        ----------
        x0 : float
            Motor-side position (mm).
        v0 : float
            Velocity of both sides (mm/s).

        Returns
        -------
        ndarray, shape (4,)
            ``(x_m, v_m, x_l, v_l)`` (mm, mm/s).
        """
        h = self.params.backlash / 2
        s = self.friction(x0, v0) / self.k        # steady deflection that carries the friction
        return np.array([x0, v0, x0 - h - s, v0])



def fine_states(plant: Plant, x, u, dt: float, n_fine: int = 16) -> np.ndarray:
    """States between the samples of a sampled run: each interval integrated again in ``n_fine`` RK4 steps.

    Every sample interval ``[t_k, t_k + dt]`` starts from the recorded state
    ``x_k`` with its held input ``u_k`` and is integrated by ``n_fine``
    classical RK4 steps of ``plant.rhs`` (all intervals at once, states side
    by side); the recorded ``x_{k+1}`` closes it, so errors do not accumulate
    from one interval to the next.

    Parameters
    ----------
    plant : Plant
        A plant whose :meth:`~workbook.core.plant.Plant.rhs` accepts states of
        shape ``(n_states, n)`` (e.g. :class:`LinearAxis`).
    x : array_like, shape (n_states, N + 1)
        Recorded states at the samples.
    u : array_like, shape (N,)
        Input held over each sample (plant input unit).
    dt : float
        Sample time (s), > 0.
    n_fine : int
        RK4 steps per sample interval, >= 1.

    Returns
    -------
    ndarray, shape (n_states, N n_fine + 1)
        States at ``t_k + j dt / n_fine`` (``j = 0 .. n_fine - 1``) and the
        last recorded state; every ``n_fine``-th column is a recorded sample.
    """
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    if x.ndim != 2 or u.ndim != 1 or x.shape[1] != len(u) + 1:
        raise ParameterError(f"x must have shape (n_states, N + 1) for u of shape (N,), got {x.shape} and {u.shape}")
    dt = check_positive(dt, "dt")
    n_fine = check_int(n_fine, "n_fine", 1)
    h = dt / n_fine
    n_s, N = x.shape[0], len(u)
    out = np.empty((n_s, N, n_fine))
    t = dt * np.arange(N)
    xi = x[:, :-1].copy()
    for j in range(n_fine):
        out[:, :, j] = xi
        xi = rk4_step(plant.rhs, t + j * h, xi, u, h)      # every sample's sub-step at once
    return np.concatenate([out.reshape(n_s, N * n_fine), x[:, -1:]], axis=1)


def count_traversals(side) -> int:
    """Backlash traversals in a sequence of contact sides: changes of flank between successive contacts.

    Parameters
    ----------
    side : array_like of int
        Contact side per instant (:meth:`LinearAxis.contact_side`): +1, -1 or
        0 (in the gap).

    Returns
    -------
    int
        How often the next contact is with the other flank than the last one
        (instants in the gap are skipped): the motor side left one flank and
        touched the other.
    """
    side = np.asarray(side)
    touching = side[side != 0]
    return int(np.count_nonzero(touching[1:] != touching[:-1]))


@dataclass(frozen=True)
class BacklashEvents:
    """What the motor side did in the backlash during one run (:func:`backlash_events`).

    Energies are per unit total (mass-normalised) inertia: ``(mm/s)^2``,
    i.e. uJ per kg of the axis's inertia (the virtual axis gives no mass).

    Attributes
    ----------
    traversals : int
        Backlash traversals: the motor side left one flank and next touched
        the other (:func:`count_traversals`) (-).
    impact_times : ndarray
        Time of each impact (s): every instant a flank is touched after the
        gap (or the other flank).
    impact_sides : ndarray of int
        Flank of each impact: +1 drive flank, -1 opposite flank.
    impact_energies : ndarray
        Relative kinetic energy at each impact, ``mu (1 - mu) (v_m - v_l)^2 / 2``
        at the flank (uJ/kg): the energy of the relative motion that the
        contact takes up (reduced inertia ``mu (1 - mu)`` of the two sides).
    n_fine : int
        RK4 steps per sample of the resampling (:func:`fine_states`).
    """

    traversals: int
    impact_times: np.ndarray
    impact_sides: np.ndarray
    impact_energies: np.ndarray
    n_fine: int

    @property
    def impacts(self) -> int:
        """Number of flank impacts (-)."""
        return len(self.impact_energies)

    @property
    def impact_energy(self) -> float:
        """Sum of the impact energies (uJ/kg)."""
        return float(np.sum(self.impact_energies))


def backlash_events(plant: LinearAxis, x, u, dt: float, n_fine: int = 16) -> BacklashEvents:
    """Backlash traversals and flank impacts of one sampled run of the virtual axis.

    The run is resampled by :func:`fine_states` (``n_fine`` RK4 steps per
    sample); at every instant the contact side of ``x_m - x_l`` is taken
    from :meth:`LinearAxis.contact_side` (the plant's own backlash). An
    *impact* is an instant in contact with a flank whose predecessor was in
    the gap or at the other flank; the instant of contact is interpolated
    linearly in ``x_m - x_l``, the relative velocity ``v_m - v_l`` there is
    extrapolated linearly from the last two instants in the gap (the contact
    force sets in at the flank). A *traversal* is a
    change of flank between successive contacts (:func:`count_traversals`);
    the run starts in contact (:meth:`LinearAxis.start_state`), so the first
    flank touched counts against the starting one.

    Parameters
    ----------
    plant : LinearAxis
        The simulated axis.
    x : array_like, shape (4, N + 1)
        Recorded states ``(x_m, v_m, x_l, v_l)`` at the samples (mm, mm/s).
    u : array_like, shape (N,)
        Input held over each sample (N m).
    dt : float
        Sample time (s), > 0.
    n_fine : int
        RK4 steps per sample interval of the resampling, >= 1.

    Returns
    -------
    BacklashEvents
    """
    xf = fine_states(plant, x, u, dt, n_fine)
    t = dt / n_fine * np.arange(xf.shape[1])
    delta, dv = xf[0] - xf[2], xf[1] - xf[3]
    side = plant.contact_side(delta)
    hit = np.nonzero((side[1:] != 0) & (side[1:] != side[:-1]))[0] + 1
    flank = side[hit] * plant.params.backlash / 2
    theta = (flank - delta[hit - 1]) / (delta[hit] - delta[hit - 1])
    # v_m - v_l at the flank, extrapolated from the gap side (the contact force sets in at the flank: a kink)
    before = np.maximum(hit - 2, 0)
    smooth = (side[before] == 0) & (before < hit - 1)
    v_rel = dv[hit - 1] + np.where(smooth, theta * (dv[hit - 1] - dv[before]), 0.0)
    mu = plant.params.motor_share
    return BacklashEvents(traversals=count_traversals(side), impact_times=t[hit - 1] + theta * (t[hit] - t[hit - 1]),
                          impact_sides=side[hit], impact_energies=0.5 * mu * (1 - mu) * v_rel ** 2, n_fine=int(n_fine))


class PulseModulatedController:
    """The sampled impulse law on the motor-side encoder, impulses modulated into pulses.

    Each sample: the encoder position is quantised to ``resolution``, the
    velocity is its backward difference; :class:`~workbook.partI.SampledImpulseController`
    decides the impulse weights (mm/s); their area ``weight / gain`` (N m s)
    is issued as pulses of at most ``u_max`` over as many samples as needed
    (the paper's "modulated pulses" of equal energy content). While a pulse
    is issued and for ``params.holdoff`` s after its last sample the law's
    detectors only record the samples (:meth:`~workbook.partI.SampledImpulseController.observe`):
    the motor side rattling in the backlash would otherwise trigger new impulses.

    Parameters
    ----------
    params : AxisParameters
        The law (:meth:`AxisParameters.law`), ``dt``, ``gain``, ``u_max``,
        ``resolution`` and ``holdoff``.
    v_init : float
        Velocity estimate (mm/s) before the first difference (the PI loop's speed).
    """

    def __init__(self, params: AxisParameters, v_init: float):
        self.params = params
        self.inner = SampledImpulseController(params.law(), params.dt)
        self.v_init = float(v_init)
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample, pending pulse area, hold-off, pulses and impulses."""
        self.inner.reset()
        self._x_prev = None
        self._pending = 0.0       # impulse area still to be issued (N m s)
        self._hold = 0            # samples left in the detector hold-off
        self.pulses = []          # (t, u) of every non-zero sample

    @property
    def events(self):
        """The impulses decided so far (:class:`~workbook.partI.Impulse`, weights in mm/s)."""
        return self.inner.events

    @property
    def termination(self):
        """Termination reason of the inner law: ``"t_final"`` or ``"max_impulses"``."""
        return self.inner.termination

    def __call__(self, t: float, state) -> float:
        p = self.params
        xq = round(float(state[0]) / p.resolution) * p.resolution      # encoder, motor side
        v = self.v_init if self._x_prev is None else (xq - self._x_prev) / p.dt
        self._x_prev = xq
        if self._pending or self._hold:
            self.inner.observe((xq, v))                                  # hold-off: no decision
            self._hold = max(0, self._hold - 1)
        else:
            self._pending = self.inner(t, (xq, v)) * p.dt / p.gain       # impulse weight -> area
        u = max(-p.u_max, min(p.u_max, self._pending / p.dt))
        self._pending -= u * p.dt
        if abs(self._pending) < 1e-12 * p.u_max * p.dt:
            self._pending = 0.0
        if u:
            self.pulses.append((t, u))
            if not self._pending:
                self._hold = int(round(p.holdoff / p.dt))                # after the last pulse sample
        return u


@dataclass(frozen=True)
class AxisRun:
    """One run of the virtual testbed: its seeded variations.

    Attributes
    ----------
    coulomb : float
        Coulomb level of the run (mm/s^2).
    ripple, ripple_phase : float
        Relative position ripple of the friction (-) and its phase (rad).
    f2 : float
        Secondary mode of the run (Hz).
    v0 : float
        Start velocity of the run (mm/s).
    """

    coulomb: float
    ripple: float
    ripple_phase: float
    f2: float
    v0: float

    def plant(self, params: AxisParameters) -> LinearAxis:
        """The axis of this run.

        Parameters
        ----------
        params : AxisParameters
            The nominal axis.

        Returns
        -------
        LinearAxis
            With this run's Coulomb level, ripple and secondary mode.
        """
        return LinearAxis(params, self.coulomb, self.ripple, self.ripple_phase, self.f2)


def draw_runs(params: AxisParameters, n: int, seed: int = 0) -> list[AxisRun]:
    """``n`` seeded runs: Coulomb level, ripple phase, secondary mode and start velocity vary.

    Each varies uniformly within ``params.spread`` around its nominal value
    (the ripple phase over ``[0, 2 pi)``); the ripple amplitude is
    ``spread["position_ripple"]`` in every run.

    Parameters
    ----------
    params : AxisParameters
        The nominal axis and its spreads.
    n : int
        Number of runs, >= 1.
    seed : int
        Seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    list of AxisRun
    """
    n = check_int(n, "n", 1)
    rng = np.random.default_rng(check_int(seed, "seed", 0))
    s = params.spread
    a = params.coulomb
    return [AxisRun(coulomb=a * (1 + s["coulomb"] * rng.uniform(-1, 1)), ripple=s["position_ripple"],
                    ripple_phase=rng.uniform(0, 2 * np.pi), f2=params.f2 * (1 + s["f2"] * rng.uniform(-1, 1)),
                    v0=params.v0 * (1 + s["v0"] * rng.uniform(-1, 1))) for _ in range(n)]


def free_motion(params: AxisParameters, run: AxisRun, x0: float, t_final: float | None = None) -> SampledResult:
    """Free motion (``u = 0``) of one run from the motor at ``x0`` (mm) moving at ``run.v0``.

    Parameters
    ----------
    params : AxisParameters
        The nominal axis (``dt``, ``t_final``).
    run : AxisRun
        The run's variations.
    x0 : float
        Motor-side start position (mm).
    t_final : float, optional
        Simulated time (s), default ``params.t_final``.

    Returns
    -------
    SampledResult
        Samples every ``params.dt`` from :meth:`LinearAxis.start_state`.
    """
    plant = run.plant(params)
    return simulate_sampled(plant, lambda t, x: 0.0, plant.start_state(x0, run.v0),
                            params.t_final if t_final is None else t_final, params.dt)


def controlled_run(params: AxisParameters, run: AxisRun, x0: float,
                   t_final: float | None = None) -> tuple[SampledResult, PulseModulatedController]:
    """One run of the impulse law (Sec. IV-C) from ``x0`` (mm).

    Parameters
    ----------
    params : AxisParameters
        The nominal axis and the law.
    run : AxisRun
        The run's variations; ``run.v0`` is also the controller's first velocity estimate.
    x0 : float
        Motor-side start position (mm).
    t_final : float, optional
        Simulated time (s), default ``params.t_final``.

    Returns
    -------
    result : SampledResult
        The run (its events are the impulses).
    controller : PulseModulatedController
        The controller after the run (its ``pulses``).
    """
    plant = run.plant(params)
    ctrl = PulseModulatedController(params, run.v0)
    res = simulate_sampled(plant, ctrl, plant.start_state(x0, run.v0),
                           params.t_final if t_final is None else t_final, params.dt)
    return res, ctrl


def case_runs(params: AxisParameters, x0: float, n: int = 10, seed: int = 0):
    """``n`` seeded controlled runs from ``x0`` (mm).

    Parameters
    ----------
    params : AxisParameters
        The nominal axis and the law.
    x0 : float
        Motor-side start position (mm).
    n : int
        Number of runs, >= 1.
    seed : int
        Seed of :func:`draw_runs`.

    Returns
    -------
    list of tuple
        ``(run, result, controller)`` per run (see :func:`controlled_run`).
    """
    return [(r, *controlled_run(params, r, x0)) for r in draw_runs(params, n, seed)]


def rank_runs(runs, band: float | None = None) -> dict:
    """'best', 'middle' and 'worst' of :func:`case_runs` by settling time of the motor side.

    A run that never settles ranks last; ties are broken by the number of
    impulses.

    Parameters
    ----------
    runs : list of tuple
        ``(run, result, controller)`` as returned by :func:`case_runs`, not empty.
    band : float, optional
        Settling band of the motor-side position (mm), > 0; default the
        backlash (the steady-state error band of Fig. 10).

    Returns
    -------
    dict
        ``{"best": ..., "middle": ..., "worst": ...}``, each one entry of
        ``runs`` (the middle one is at index ``len(runs) // 2`` of the ranking).
    """
    if not runs:
        raise ParameterError("runs must not be empty")
    band = runs[0][1].plant.params.backlash if band is None else check_positive(band, "band")

    def key(item):
        ts = item[1].settling_time(band)
        return (math.inf if math.isnan(ts) else ts, item[1].n_events)
    order = sorted(runs, key=key)
    return {"best": order[0], "middle": order[len(order) // 2], "worst": order[-1]}
