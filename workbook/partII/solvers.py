"""Solver adapters: one feasibility LP decided by its final-state miss, with time limits and fallbacks."""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..core.validate import check_int, check_positive
from .formulation import SPARSE_BLOCK, build_problem, input_floor
from .lpsize import size_unchecked
from .model import DesignModel, design_model, predict_states
from .params import TwoMassParameters
from ..core.errors import ParameterError

__all__ = ["silence_highs_banner", "STATUSES", "DEFAULT_SOLVERS", "FAST_SOLVERS", "MISS_FEASIBLE", "MISS_INFEASIBLE", "MAX_NONZEROS", "LPResult",
           "check_size", "installed_lp_solvers", "solve_profile", "solve_validated"]

#: Solver outcomes reported in :attr:`LPResult.status`.
STATUSES = ("optimal", "infeasible", "time_limit", "error", "unknown")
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
#: default: about 800 MB (see :data:`~workbook.partII.lpsize.BYTES_PER_NONZERO`),
#: N of about 110,000 samples in the sparse form, 2000 in the lifted form.
MAX_NONZEROS = 2_000_000


@dataclass
class LPResult:
    """Outcome of one feasibility LP.

    Attributes
    ----------
    status : str
        One of :data:`STATUSES`: ``optimal`` (a feasible profile was found),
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
    elif name == "SCS":
        opts = dict(time_limit_secs=float(time_limit))
        solver = cp.SCS
    else:
        raise ParameterError(f"unknown solver {name!r}; use HIGHS, HIGHS-ipm, CLARABEL or SCS")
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
        miss = None
        if status == "optimal":
            miss = max(0.0, float(m.value))
            if miss > MISS_INFEASIBLE:
                status = "infeasible"
            elif miss > MISS_FEASIBLE:
                status = "unknown"       # too close to call: try the next solver
        attempts.append((name, status, dt))
        if status in ("optimal", "infeasible"):
            break
    return status, name, miss, attempts


def check_size(n: int, N: int, form: str, block: int, max_nonzeros: int, T: float | None = None):
    """Estimate the LP's size (:func:`~workbook.partII.lpsize.problem_size`) and refuse it if too large.

    Parameters
    ----------
    n : int
        Number of states of the design model.
    N : int
        Number of input samples.
    form : {"sparse", "lifted"}
    block : int
        Samples per block of the sparse form.
    max_nonzeros : int
        Largest allowed number of nonzeros of the constraint matrix.
    T : float, optional
        Sampling time (s), only for the message.

    Returns
    -------
    LPSize
        The estimate, if within the limit.

    Raises
    ------
    ParameterError
        If the estimate is above ``max_nonzeros``.
    """
    size = size_unchecked(n, N, form, block)
    if size.nonzeros > max_nonzeros:
        at = "" if T is None else f"T = {T:g} s, "
        raise ParameterError(f"LP too large, not built: {at}{size.describe()}; above max_nonzeros = "
                             f"{max_nonzeros:,}. Use a larger T or raise max_nonzeros")
    return size


def solve_profile(params: TwoMassParameters, N: int, T: float | None = None, design: str = "nominal",
                  form: str = "sparse", solvers=DEFAULT_SOLVERS,
                  time_limit: float = 20.0, eps_velocity: float | None = None,
                  eps_torque: float = 0.0, model: DesignModel | None = None,
                  block: int = SPARSE_BLOCK, max_nonzeros: int = MAX_NONZEROS,
                  braking: bool = False) -> LPResult:
    """Decide the feasibility LP (5)-(8) (robust: with (16)) for ``N`` samples of ``T`` s.

    The final-state equality (6) is relaxed by a miss ``m`` that is
    minimised (see the module docstring): the LP is feasible if ``m* <=``
    :data:`MISS_FEASIBLE`, infeasible if ``m* >`` :data:`MISS_INFEASIBLE`.

    Parameters
    ----------
    params : TwoMassParameters
    N : int
        Number of input samples, ``t_f = N T``.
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
        ``"SCS"``. Default :data:`DEFAULT_SOLVERS`.
    time_limit : float
        Time limit (s) of the whole LP, ``> 0``: the model build and the
        solver attempts share it (each attempt gets what is left; none is
        started once it is used up, and the status is then ``time_limit``).
    eps_velocity : float, optional
        Numerical zero of eq. (7) (rad/s); default ``params.eps_velocity``.
    eps_torque : float
        Margin of the first input above stiction (N m), default 0.
    model : DesignModel, optional
        The discrete model (default: :func:`design_model` of ``params``, ``T``, ``design``).
    block : int
        Samples per block of the sparse form, >= 1 (default :data:`SPARSE_BLOCK`).
    max_nonzeros : int
        Refuse, before building it, an LP whose constraint matrix would have
        more nonzeros than this (default :data:`MAX_NONZEROS`).
    braking : bool
        Allow negative torque: ``-Umax <= u <= Umax`` instead of eq. (8)
        (still an LP while eq. (7) keeps ``omega1 > 0``). Default ``False``.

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
    block = check_int(block, "block", 1)
    time_limit = check_positive(time_limit, "time_limit")
    max_nonzeros = check_int(max_nonzeros, "max_nonzeros", 1)
    if not solvers:
        raise ParameterError("solvers must name at least one solver")
    model = design_model(params, T, design) if model is None else model
    eps = params.eps_velocity if eps_velocity is None else check_positive(eps_velocity, "eps_velocity", True)
    return solve_validated(params, model, N, form, solvers, time_limit, eps, eps_torque, block, max_nonzeros,
                           braking)


def solve_validated(params: TwoMassParameters, model: DesignModel, N: int, form: str, solvers, time_limit: float,
                    eps: float, eps_torque: float, block: int, max_nonzeros: int, braking: bool) -> LPResult:
    """:func:`solve_profile` for arguments that are already validated (the search's inner loop).

    Validation happens once, at the edge (:func:`solve_profile`, :func:`~workbook.partII.search.min_time`);
    this function re-checks nothing but the size limit, which depends on ``N``.

    Parameters
    ----------
    params : TwoMassParameters
        Validated parameter set.
    model : DesignModel
        The discrete model.
    N : int
        Number of input samples, >= 2.
    form : {"sparse", "lifted"}
        LP form.
    solvers : sequence of str
        Solver order.
    time_limit : float
        Time limit of the build and every attempt together (s).
    eps : float
        Lower bound of omega1 in eq. (7) (rad/s).
    eps_torque : float
        Margin of the first input above stiction (N m).
    block : int
        Samples per block of the sparse form.
    max_nonzeros : int
        Size limit (nonzeros).
    braking : bool
        Allow -Umax <= u.

    Returns
    -------
    LPResult
    """
    check_size(len(model.Bd), N, form, block, max_nonzeros, model.T)
    t0 = time.perf_counter()
    prob, v, m = build_problem(model, N, form, eps, eps_torque, block, braking)
    status, name, miss, attempts = _decide(prob, m, solvers, t0 + time_limit)
    solve_time = sum(a[2] for a in attempts)
    u = x = None
    feasible = {"optimal": True, "infeasible": False}.get(status)
    if feasible:
        u = np.clip(np.asarray(v.value, dtype=float) * params.Umax, input_floor(params.Umax, braking), params.Umax)
        x = predict_states(model.Ad, model.Bd, u, params.fc, model.x0)
    return LPResult(status=status, feasible=feasible, miss=miss, u=u, x=x, N=N, T=model.T, form=form,
                    block=block if form == "sparse" else 1, solver=name, solve_time=solve_time, wall_time=time.perf_counter() - t0,
                    attempts=attempts, model=model)

