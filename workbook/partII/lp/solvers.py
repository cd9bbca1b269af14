"""One feasibility LP: its specification (made and validated once), the solver adapters, time limits, fallbacks.

:class:`LPSpec` holds everything that defines a family of LPs (5)-(8) but
the number of samples ``N``, checked when it is made; :func:`solve_lp`
decides one LP of a specification and re-checks nothing.
:func:`solve_profile` is the convenience for one LP (it makes the spec);
the minimum-time search (:func:`~workbook.partII.lp.search.min_time`) makes
one spec and solves all its LPs with it.
"""
from __future__ import annotations

import copy
import math
import time
import warnings
from dataclasses import InitVar, dataclass, field

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.validate import check_bool, check_choice, check_int, check_positive, check_sequence
from .formulation import build_problem, check_eps_velocity, input_floor
from ..exact.friction import RigidBound, bang_bound
from .lpsize import BETWEEN, SPARSE_BLOCK, LPSize, problem_size
from .model import DESIGNS, DesignModel, build_design_model, continuous_model, predict_states
from ..params import TwoMassParameters

__all__ = ["silence_highs_banner", "LP_STATUSES", "SOLVER_NAMES", "DEFAULT_SOLVERS", "FAST_SOLVERS", "MISS_FEASIBLE",
           "MISS_INFEASIBLE", "MAX_NONZEROS", "FORMS", "LPSpec", "LPResult", "installed_lp_solvers", "solve_lp",
           "solve_profile"]

#: Solver outcomes reported in :attr:`LPResult.status`.
LP_STATUSES = ("optimal", "infeasible", "time_limit", "error", "unknown")
#: The solvers an :class:`LPSpec` may name (see :func:`solve_profile`).
SOLVER_NAMES = ("CLARABEL", "HIGHS-ipm", "HIGHS", "SCIPY", "SCS")
#: The LP forms: the sparse form (states as variables) and the paper's lifted form (4)-(7).
FORMS = ("sparse", "lifted")
#: Default solver order, chosen by measurement (2 shared cores, median of
#: several runs): Clarabel (interior point: the central solution, pulse +
#: spring-compensation ramp as in Fig. 2, not a chattering vertex), then
#: HiGHS interior point (no crossover), then HiGHS dual simplex. Against
#: HiGHS interior point first, the search takes 0.23 s instead of 0.39 s at
#: T = 1 ms (N = 721, 6 LPs, both) and 1.2 s instead of 3.4 s at T = 0.1 ms
#: with ``coarse_T = 1 ms`` (N = 7204; there HiGHS interior point left the
#: boundary LP undecided and Clarabel decided it anyway); same N at
#: T = 0.5 to 5 ms, nominal and robust, with no fallback needed. On the exact
#: plant (``verify_profile``) Clarabel's profiles land within 3e-11 rad at
#: 1 ms (HiGHS interior point: 1e-8 rad), 2e-9 rad at worst (2.5e-8), and
#: neither sticks mass 1 before t_f.
DEFAULT_SOLVERS = ("CLARABEL", "HIGHS-ipm", "HIGHS")
#: The default without the dual-simplex fallback (whose vertex solutions chatter).
FAST_SOLVERS = ("CLARABEL", "HIGHS-ipm")
#: Scaled final-state miss (fraction of each state's range) at or below which
#: an LP counts as feasible, and above which it counts as infeasible; in
#: between the LP is undecided (status ``unknown``).
MISS_FEASIBLE, MISS_INFEASIBLE = 1e-8, 1e-7
#: Largest constraint matrix (nonzeros) that :func:`solve_profile` builds by
#: default: about 800 MB (see :data:`~workbook.partII.lp.lpsize.BYTES_PER_NONZERO`),
#: N of about 110,000 samples in the sparse form, 2000 in the lifted form.
MAX_NONZEROS = 2_000_000


@dataclass(frozen=True)
class LPSpec:
    """One family of feasibility LPs (5)-(8) (robust: with (16)): everything but ``N``, validated once, when made.

    Making a spec checks every field, with an error that names the field and
    its allowed range; the optional fields are resolved (``T``, ``x_f`` and
    ``eps_velocity`` from the parameter set) and the discrete design model
    is built. Nothing that takes a spec checks these again:
    :func:`solve_lp` decides one LP of it, the search
    (:func:`~workbook.partII.lp.search.min_time`) all of its LPs.

    Parameters
    ----------
    params : TwoMassParameters
        The parameter set (validated when it was made; not re-checked).
    design : {"nominal", "robust"}
        The design model: the plant's states, or with the sensitivity states (16).
    T : float, optional
        Sampling time (s), > 0; default ``params.T``.
    form : {"sparse", "lifted"}
        Sparse: states as variables, dynamics (5) as equalities (the states
        every ``block`` samples, lifted in between). Lifted: the paper's
        block form (4)-(7).
    block : int
        Samples per block of the sparse form, >= 1 (default :data:`SPARSE_BLOCK`).
    eps_velocity : float or callable, optional
        Numerical zero of eq. (7) (rad/s), >= 0; default ``params.eps_velocity``.
        Or a callable ``eps(t) -> ndarray``: called once per LP with the 1-D
        array (increasing) of the instants ``t`` (s) of its velocity rows (the
        samples ``s T``, ``s = 1..N-1``, and with ``between`` the instants
        inside the samples), it returns the floor on ``omega1`` (rad/s) at each
        instant: same shape, finite, >= 0 (checked at each build,
        :func:`~workbook.partII.lp.formulation.velocity_floors`).
    eps_torque : float
        Margin of the first input above stiction (N m), >= 0; default 0.
    braking : bool
        Allow negative torque: ``-Umax <= u <= Umax`` instead of eq. (8).
    between : int
        Interior points per sample, >= 0, with a row ``omega1(s T + tau_j) >= eps``
        at ``tau_j = j T / (between + 1)``, ``j = 1..between`` (exact ZOH over a
        fraction of the sample: still an LP; a number ``eps`` ramps from 0 to
        ``eps`` inside the first sample and back to 0 inside the last,
        :func:`~workbook.partII.lp.formulation.velocity_floors`); 0 is the
        paper's eq. (7), the samples only. Default :data:`~workbook.partII.lp.lpsize.BETWEEN`.
    solvers : sequence of str
        Tried in order until one decides, each one of :data:`SOLVER_NAMES`
        (see :func:`solve_profile`); default :data:`DEFAULT_SOLVERS`.
    time_limit : float
        Time limit (s) of each LP, build and solver attempts together, > 0.
    max_nonzeros : int
        Largest constraint matrix (nonzeros, estimated before building), >= 1.
    x_f : float, optional
        Target position (rad), > 0; default ``params.x_f``.
    use_model : DesignModel, optional
        A discrete model to use instead of building one; ``design`` must be
        its design, ``T`` and ``x_f`` ``None`` or its own.

    Attributes
    ----------
    model : DesignModel
        The discrete design model (built from ``params``, ``T``, ``design``,
        ``x_f``, or the one given). Not a constructor argument:
        ``dataclasses.replace`` builds it anew for the new fields.
    solvers : tuple of str

    Raises
    ------
    ParameterError
        For a value out of its range (the message names the field and the range).
    ParameterTypeError
        For a value of the wrong type.
    """

    params: TwoMassParameters
    design: str = "nominal"
    T: float | None = None
    form: str = "sparse"
    block: int = SPARSE_BLOCK
    eps_velocity: float | None = None
    eps_torque: float = 0.0
    braking: bool = False
    between: int = BETWEEN
    solvers: tuple = DEFAULT_SOLVERS
    time_limit: float = 20.0
    max_nonzeros: int = MAX_NONZEROS
    x_f: float | None = None
    use_model: InitVar[DesignModel | None] = None
    model: DesignModel = field(init=False, compare=False, repr=False)
    _plant: tuple = field(default=None, init=False, compare=False, repr=False)   # continuous A, B, names, units

    def __post_init__(self, use_model):
        p = self.params
        if not isinstance(p, TwoMassParameters):
            raise ParameterTypeError(f"params must be a TwoMassParameters, got {type(p).__name__}")
        check_choice(self.design, DESIGNS, "design")
        check_choice(self.form, FORMS, "form")
        put = object.__setattr__
        put(self, "braking", check_bool(self.braking, "braking"))
        put(self, "block", check_int(self.block, "block", 1))
        put(self, "eps_velocity", p.eps_velocity if self.eps_velocity is None
            else check_eps_velocity(self.eps_velocity))
        put(self, "between", check_int(self.between, "between", 0))
        put(self, "eps_torque", check_positive(self.eps_torque, "eps_torque", True))
        put(self, "solvers", _solver_names(self.solvers))
        put(self, "time_limit", check_positive(self.time_limit, "time_limit"))
        put(self, "max_nonzeros", check_int(self.max_nonzeros, "max_nonzeros", 1))
        if use_model is None:
            put(self, "T", p.T if self.T is None else check_positive(self.T, "T"))
            put(self, "x_f", p.x_f if self.x_f is None else check_positive(self.x_f, "x_f"))
            put(self, "_plant", continuous_model(p, self.design))
            put(self, "model", self._discrete(self.T))
        else:
            self._take_model(use_model)

    def _take_model(self, m):
        """Use a given design model: ``T`` and ``x_f`` are its own; ``design`` must match."""
        if not isinstance(m, DesignModel):
            raise ParameterTypeError(f"model must be a DesignModel, got {type(m).__name__}")
        own = {"design": m.design, "T": m.T, "x_f": float(m.x_target[0])}
        for name, value in own.items():
            given = getattr(self, name)
            if given is not None and given != value:
                raise ParameterError(f"{name} must be the model's, {value!r}, got {given!r}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "model", m)

    def at(self, T: float, name: str = "T", check: bool = True) -> LPSpec:
        """The same family at another sampling time: ``T`` is checked, the other fields are kept.

        Parameters
        ----------
        T : float
            Sampling time (s), > 0.
        name : str
            The name of ``T`` in an error message (e.g. ``"coarse_T"``).
        check : bool
            ``False`` for a ``T`` the package computed from checked values
            (the search's default pre-search, :func:`~workbook.partII.lp.search.auto_coarse_T`).

        Returns
        -------
        LPSpec
            A copy with ``T`` and its design model (``model``) replaced.
        """
        T = check_positive(T, name) if check else float(T)
        other = copy.copy(self)                       # no __init__: the kept fields are valid already
        if other._plant is None:                      # made with a given model: the plant's matrices now
            object.__setattr__(other, "_plant", continuous_model(self.params, self.design))
        object.__setattr__(other, "T", T)
        object.__setattr__(other, "model", other._discrete(T))
        return other

    def _discrete(self, T: float) -> DesignModel:
        """The design model at ``T`` from the spec's checked values and its continuous model (made once)."""
        return build_design_model(self.params, self.design, T, self.x_f, self._plant)

    def size(self, N: int) -> LPSize:
        """Size of the LP at ``N`` samples before it is built (:func:`~workbook.partII.lp.lpsize.problem_size`).

        Parameters
        ----------
        N : int
            Number of input samples, >= 2 (from a checked caller; not re-checked).

        Returns
        -------
        LPSize
        """
        return problem_size(len(self.model.Bd), N, self.form, self.block, self.between)

    def rigid_bound(self) -> RigidBound:
        """Rigid-body lower bound on the minimum time of this family (with braking if it brakes).

        Returns
        -------
        RigidBound
            See :func:`~workbook.partII.exact.friction.rigid_body_min_time`.

        Raises
        ------
        ParameterError
            If the parameters are outside the range where the bound is a finite number.
        """
        p = self.params
        rb = bang_bound(p.J1 + p.J2, p.Umax, p.fc, self.x_f, self.braking)
        if not all(math.isfinite(v) for v in (rb.t_min, rb.t_accel, rb.v_peak)):
            raise ParameterError(f"rigid-body bound of J = {p.J1 + p.J2!r}, Umax = {p.Umax!r}, fc = {p.fc!r}, "
                                 f"x_f = {self.x_f!r}: the values are outside the range where it is "
                                 "representable (it would not be finite)")
        return rb


def _solver_names(solvers) -> tuple:
    names = tuple(check_sequence(solvers, "solvers", 0, example="('HIGHS',)", what="solver names"))
    if not names:
        raise ParameterError("solvers must name at least one solver")
    for name in names:
        if not isinstance(name, str):
            raise ParameterTypeError(f"solvers must be solver names (str) such as 'HIGHS', got {name!r} "
                                     f"({type(name).__name__})")
        if name not in SOLVER_NAMES:
            raise ParameterError(f"unknown solver {name!r}; use HIGHS, HIGHS-ipm, CLARABEL or SCS, "
                                 "or SCIPY (scipy.optimize.linprog, HiGHS dual simplex)")
    return names


@dataclass
class LPResult:
    """Outcome of one feasibility LP.

    Attributes
    ----------
    status : str
        One of :data:`LP_STATUSES`: ``optimal`` (a feasible profile was found),
        ``infeasible`` (proved: the minimal final-state miss is above
        :data:`MISS_INFEASIBLE`, or the other constraints alone are
        infeasible), ``time_limit`` (undecided: never read as infeasible),
        ``error`` or ``unknown`` (including a miss between the two thresholds).
    feasible : bool or None
        ``True``/``False`` when decided, ``None`` when not.
    miss : float or None
        Minimal final-state miss: ``max_i |x_i(N+1) - x_f,i| / S_i`` with
        ``S_i`` the range of state ``i`` (dimensionless); 0 when feasible.
        ``None`` when the LP was not solved to optimality.
    u : ndarray or None
        Input samples (N m), length ``N``, when feasible.
    x : ndarray or None
        States ``x(1..N+1)`` predicted by the slip+ model, shape ``(n, N+1)``.
    N, T : int, float
    form : str
        ``"sparse"`` or ``"lifted"``.
    block : int
        Samples per block of the sparse form (1 for the lifted form: unused).
    solver : str
        Solver that decided (e.g. ``"HIGHS"``, ``"HIGHS-ipm"``, ``"CLARABEL"``).
    solve_time : float
        Solver time (s), summed over the attempts.
    wall_time : float
        Model build + solve wall time (s).
    attempts : list of (solver, status, seconds)
    model : DesignModel
    """

    status: str
    feasible: bool | None
    miss: float | None
    u: np.ndarray | None
    x: np.ndarray | None
    N: int
    T: float
    form: str
    block: int
    solver: str
    solve_time: float
    wall_time: float
    attempts: list
    model: DesignModel

    @property
    def decided(self) -> bool:
        """True if the solver proved feasibility or infeasibility."""
        return self.feasible is not None

    @property
    def t(self) -> np.ndarray:
        """Sample start times ``i T`` (s), ``i = 0..N-1``."""
        return self.T * np.arange(self.N)


def installed_lp_solvers() -> list[str]:
    """LP solvers of cvxpy usable here (HIGHS first if present).

    Returns
    -------
    list of str
    """
    import cvxpy as cp
    inst = cp.installed_solvers()
    return [s for s in ("HIGHS", "CLARABEL", "SCS") if s in inst]



_CVX_TO_OURS = {"optimal": "optimal", "optimal_inaccurate": "optimal", "infeasible": "infeasible",
                "infeasible_inaccurate": "infeasible", "user_limit": "time_limit",
                "unbounded": "error", "infeasible_or_unbounded": "infeasible"}


_HIGHS_BANNER_DONE = False


def silence_highs_banner() -> None:
    """Create one ``highspy.Highs`` with file descriptor 1 sent to /dev/null.

    HiGHS prints its copyright banner from C on the first ``Highs()`` of a
    process, whatever ``output_flag`` says; this keeps it out of the
    command-line tables. Later instances print nothing.
    """
    global _HIGHS_BANNER_DONE
    if _HIGHS_BANNER_DONE:
        return
    _HIGHS_BANNER_DONE = True
    import os
    import sys
    import highspy
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _attempt(prob, name: str, time_limit: float):
    import cvxpy as cp
    if name.startswith("HIGHS"):
        silence_highs_banner()
        opts = dict(time_limit=float(time_limit), highs_options={"output_flag": False})
        if name == "HIGHS-ipm":
            opts["highs_options"].update(solver="ipm", run_crossover="off")
        solver = cp.HIGHS
    elif name == "CLARABEL":
        opts = dict(time_limit=float(time_limit))
        solver = cp.CLARABEL
    elif name == "SCIPY":                     # scipy.optimize.linprog, HiGHS dual simplex: a vertex
        opts = dict(scipy_options={"method": "highs-ds", "time_limit": float(time_limit)})
        solver = cp.SCIPY
    else:                                     # "SCS", the last of SOLVER_NAMES (an LPSpec names no other)
        opts = dict(time_limit_secs=float(time_limit))
        solver = cp.SCS
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver=solver, **opts)
        st = _CVX_TO_OURS.get(prob.status, "unknown")
        if st == "unknown" and prob.solver_stats is not None and (prob.solver_stats.solve_time or 0) >= time_limit:
            st = "time_limit"
    except Exception as exc:  # a solver failure is reported, not raised
        msg = str(exc)
        if "USER_LIMIT" in msg or "time limit" in msg.lower():
            st = "time_limit"
        elif "status=UNKNOWN" in msg or "unknown" in msg.lower():
            st = "unknown"       # e.g. HiGHS interior point without crossover, imprecise at the boundary
        else:
            st = "error"
    dt = time.perf_counter() - t0
    if st != "time_limit" and dt > time_limit * 1.05 and st not in ("optimal", "infeasible"):
        st = "time_limit"
    return st, dt


def _judge(status: str, miss):
    """The miss decides a solved LP: ``(status, miss)`` with ``"infeasible"`` above :data:`MISS_INFEASIBLE`,
    ``"unknown"`` (too close to call) between the two thresholds."""
    if status != "optimal":
        return status, None
    miss = max(0.0, float(miss))
    if miss > MISS_INFEASIBLE:
        return "infeasible", miss
    return ("unknown" if miss > MISS_FEASIBLE else "optimal"), miss


def _decide(prob, m, solvers, deadline: float):
    """Try the solvers in turn until one decides, each within what is left before ``deadline``.

    Returns ``(status, solver, miss, attempts)``.
    """
    attempts, status, name, miss = [], "time_limit", solvers[0], None
    for candidate in solvers:
        left = deadline - time.perf_counter()
        if left <= 0:
            status = "time_limit"        # the build or the earlier attempts used up the LP's time limit
            break
        name = candidate
        status, dt = _attempt(prob, name, left)
        status, miss = _judge(status, m.value if status == "optimal" else None)
        attempts.append((name, status, dt))
        if status in ("optimal", "infeasible"):
            break
    return status, name, miss, attempts


def solve_profile(params: TwoMassParameters, N: int, T: float | None = None, design: str = "nominal",
                  form: str = "sparse", solvers=DEFAULT_SOLVERS,
                  time_limit: float = 20.0, eps_velocity: float | None = None,
                  eps_torque: float = 0.0, model: DesignModel | None = None,
                  block: int = SPARSE_BLOCK, max_nonzeros: int = MAX_NONZEROS,
                  braking: bool = False, between: int = BETWEEN) -> LPResult:
    """Decide the feasibility LP (5)-(8) (robust: with (16)) for ``N`` samples of ``T`` s.

    The final-state equality (6) is relaxed by a miss ``m`` that is
    minimised (see the module docstring): the LP is feasible if ``m* <=``
    :data:`MISS_FEASIBLE`, infeasible if ``m* >`` :data:`MISS_INFEASIBLE`.
    The arguments but ``N`` make an :class:`LPSpec` (checked there, once);
    :func:`solve_lp` decides the LP.

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of input samples, ``t_f = N T``, >= 2.
    T : float, optional
        Sampling time (s); default ``params.T``.
    design : {"nominal", "robust"}
    form : {"sparse", "lifted"}
        Sparse: states as variables, dynamics (5) as equalities (the states
        every ``block`` samples, lifted in between). Lifted: the paper's
        block form (4)-(7).
    solvers : sequence of str
        Tried in order until one decides: ``"CLARABEL"``, ``"HIGHS-ipm"``
        (interior point, no crossover), ``"HIGHS"`` (dual simplex: vertex
        solutions, which chatter between 0 and Umax in the stuck region),
        ``"SCIPY"`` (``scipy.optimize.linprog``, method ``highs-ds``: a
        vertex too), ``"SCS"``. Default :data:`DEFAULT_SOLVERS`.
    time_limit : float
        Time limit (s) of the whole LP, ``> 0``: the model build and the
        solver attempts share it (each attempt gets what is left; none is
        started once it is used up, and the status is then ``time_limit``).
    eps_velocity : float or callable, optional
        Numerical zero of eq. (7) (rad/s); default ``params.eps_velocity``;
        or ``eps(t)``, the floor at each instant of a velocity row (see :class:`LPSpec`).
    eps_torque : float
        Margin of the first input above stiction (N m), default 0.
    model : DesignModel, optional
        The discrete model (default: :func:`~workbook.partII.lp.model.design_model`
        of ``params``, ``T``, ``design``); when given, its own ``T`` and
        design are used and the arguments ``T`` and ``design`` are ignored.
    block : int
        Samples per block of the sparse form, >= 1 (default :data:`SPARSE_BLOCK`).
    max_nonzeros : int
        Refuse, before building it, an LP whose constraint matrix would have
        more nonzeros than this (default :data:`MAX_NONZEROS`).
    braking : bool
        Allow negative torque: ``-Umax <= u <= Umax`` instead of eq. (8)
        (still an LP while eq. (7) keeps ``omega1 > 0``). Default ``False``.
    between : int
        Interior points per sample with a row ``omega1 >= eps`` (see
        :class:`LPSpec`), >= 0; default :data:`~workbook.partII.lp.lpsize.BETWEEN`.

    Returns
    -------
    LPResult

    Raises
    ------
    ParameterError
        For a bad argument, or an LP above ``max_nonzeros`` (the message
        states the estimated size and memory).
    """
    N = check_int(N, "N", 2)
    if model is not None:                     # the model's own T and design, as the arguments say
        T, design = None, getattr(model, "design", design)
    spec = LPSpec(params, design=design, T=T, form=form, block=block, eps_velocity=eps_velocity,
                  eps_torque=eps_torque, braking=braking, between=between, solvers=solvers, time_limit=time_limit,
                  max_nonzeros=max_nonzeros, use_model=model)
    return solve_lp(spec, N)


def _lean_first(spec: LPSpec, N: int, deadline: float):
    """Clarabel on the sparse form without cvxpy (:mod:`~workbook.partII.lp.conic`), when it is the first solver.

    The same LP as :func:`~workbook.partII.lp.formulation.build_problem`'s, so
    the same decisions and, to the solver's tolerance, the same profile
    (tested); it skips cvxpy's compilation and import.

    Returns
    -------
    tuple or None
        ``None`` when the lean path does not apply; else ``(status, solver,
        miss, attempts, v)`` (``attempts`` empty if the build used up the time).
    """
    if spec.form != "sparse" or spec.solvers[0] != "CLARABEL":
        return None
    from .conic import solve_conic
    out = solve_conic(spec, N, deadline)
    if out is None:
        return "time_limit", "CLARABEL", None, [], None
    status, miss, v, dt = out
    status, miss = _judge(status, miss)
    return status, "CLARABEL", miss, [("CLARABEL", status, dt)], v


def refuse_too_large(spec: LPSpec, N: int) -> None:
    """Refuse, before building it, an LP of ``spec`` at ``N`` samples above ``spec.max_nonzeros``.

    Parameters
    ----------
    spec : LPSpec
    N : int
        Number of input samples, >= 2.

    Raises
    ------
    ParameterError
        Naming ``T``, the estimated size and the limit.
    """
    size = spec.size(N)
    if size.nonzeros > spec.max_nonzeros:
        raise ParameterError(f"LP too large, not built: T = {spec.T:g} s, {size.describe()}; above max_nonzeros = "
                             f"{spec.max_nonzeros:,}. Use a larger T or raise max_nonzeros")


def solve_lp(spec: LPSpec, N: int, time_limit: float | None = None) -> LPResult:
    """Decide the LP of ``spec`` at ``N`` samples: refuse it if too large, build it, try the solvers.

    Nothing is re-checked: the spec was validated when made, ``N`` and
    ``time_limit`` come from a checked caller (:func:`solve_profile`, the
    search's bracket and budget).

    Parameters
    ----------
    spec : LPSpec
        The LP family.
    N : int
        Number of input samples, >= 2.
    time_limit : float, optional
        Time limit (s) of this LP, build and attempts together, > 0;
        default ``spec.time_limit`` (the search passes what its budget leaves).

    Returns
    -------
    LPResult

    Raises
    ------
    ParameterError
        If the LP's estimated size is above ``spec.max_nonzeros`` (it is not built).
    """
    refuse_too_large(spec, N)
    t0 = time.perf_counter()
    limit = spec.time_limit if time_limit is None else time_limit
    lean = _lean_first(spec, N, t0 + limit)
    status, name, miss, attempts, v = lean or ("time_limit", spec.solvers[0], None, [], None)
    solvers = spec.solvers[1:] if lean else spec.solvers
    if status not in ("optimal", "infeasible") and solvers and time.perf_counter() < t0 + limit:
        prob, v_var, m = build_problem(spec, N)                       # through cvxpy: the other solvers
        status, name, miss, more = _decide(prob, m, solvers, t0 + limit)
        attempts += more
        v = v_var.value if status == "optimal" else None
    solve_time = sum(a[2] for a in attempts)
    u = x = None
    feasible = {"optimal": True, "infeasible": False}.get(status)
    model, Umax = spec.model, spec.params.Umax
    if feasible:
        u = np.clip(np.asarray(v, dtype=float) * Umax, input_floor(Umax, spec.braking), Umax)
        x = predict_states(model.Ad, model.Bd, u, spec.params.fc, model.x0)
    return LPResult(status=status, feasible=feasible, miss=miss, u=u, x=x, N=N, T=model.T, form=spec.form,
                    block=spec.block if spec.form == "sparse" else 1, solver=name, solve_time=solve_time,
                    wall_time=time.perf_counter() - t0, attempts=attempts, model=model)
