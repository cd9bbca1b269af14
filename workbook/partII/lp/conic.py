"""The sparse LP in Clarabel's standard form, without cvxpy: the search's lean path.

:func:`~workbook.partII.lp.formulation.build_problem` states the LP with
cvxpy, which is how notebook 09 teaches it. A search solves several LPs of
one family, and cvxpy's compilation of each (about a third of an LP's time
at ``T = 1 ms``) and its import (about 0.5 s of a cold start) are pure
overhead there. This module writes the *same* sparse-form LP straight into
Clarabel's form ``min q'z  s.t.  A z + s = b, s in K``:

* ``z = [X, v, t, m]``: scaled states at block boundaries, scaled inputs
  ``u = Umax v``, the final-state errors' bounds ``t`` and the miss;
* zero cone: the dynamics (5) by block, ``D [X; v] = d``, and ``x(1)``;
* nonnegative cone: ``v <= 1`` and the lower bound of (8), eq. (6) relaxed by
  ``m`` (``|X_end - x_f / S| <= t <= m``: the epigraph that cvxpy makes of
  ``cp.abs(...) <= m``, so that both paths have one central path and an
  interior-point solver returns the same point of the optimal set), row 1 of (7) (``u(1) >= fs``) and rows
  2..N of (7) (with the rows between samples), ``V [X; v] >= w``.

The matrices are :func:`~workbook.partII.lp.formulation.sparse_blocks`'s,
so both paths solve one problem; ``tests/unit/partII/test_partII_conic.py``
checks the decisions, misses and profiles against the cvxpy path.
"""
from __future__ import annotations

import time

import numpy as np

from .formulation import block_triplets, input_floor, state_scales, velocity_floors

__all__ = ["conic_form", "solve_conic"]

#: Clarabel's status names -> the package's LP statuses (an "almost" solution counts, as cvxpy counts it).
_STATUS = {"Solved": "optimal", "AlmostSolved": "optimal", "PrimalInfeasible": "infeasible",
           "AlmostPrimalInfeasible": "infeasible", "MaxTime": "time_limit", "MaxIterations": "unknown",
           "DualInfeasible": "error", "AlmostDualInfeasible": "error", "NumericalError": "unknown",
           "InsufficientProgress": "unknown"}


def conic_form(spec, N: int):
    """The sparse-form LP of ``spec`` at ``N`` samples as Clarabel's data.

    Parameters
    ----------
    spec : LPSpec
        A sparse-form specification (:class:`~workbook.partII.lp.solvers.LPSpec`, checked when made).
    N : int
        Number of input samples, >= 2 (not re-checked).

    Returns
    -------
    dict
        ``P`` (zero, CSC), ``q``, ``A`` (CSC), ``b``, ``n_zero`` and
        ``n_nonneg`` (rows of each cone, in that order), ``iv`` (slice of
        ``v`` in ``z``) and ``im`` (index of ``m``).
    """
    import scipy.sparse as sp
    model, p = spec.model, spec.params
    eps = velocity_floors(spec.eps_velocity, model.T, N, spec.between)
    S = state_scales(model, N)
    D, d, V, w, nb, _ = block_triplets(model, N, spec.block, S, eps, spec.between)
    n = len(model.Bd)
    nX = n * (nb + 1)
    nz = nX + N + n + 1
    it, im = nX + N, nz - 1                            # t (n entries), then m

    rows, cols, vals, rhs = [], [], [], []
    r0 = 0

    def place(parts, b_rows):                          # the next rows: triplets (r, c, v) from column c0
        nonlocal r0
        for (r, c, v), c0 in parts:
            rows.append(r + r0)
            cols.append(c + c0)
            vals.append(v)
        rhs.append(np.asarray(b_rows, dtype=float))
        r0 += len(rhs[-1])

    def eye(k, sign=1.0):                              # the k x k identity (times sign) as triplets
        i = np.arange(k)
        return i, i, np.full(k, sign)

    xt = model.x_target / S
    place([(D, 0)], d)                                 # zero cone: the dynamics (5) by block,
    place([(eye(n), 0)], model.x0 / S)                 # and x(1)
    n_zero = r0
    place([(eye(N), nX)], np.ones(N))                  # (8): v <= 1, v >= its floor
    place([(eye(N, -1.0), nX)], np.full(N, -input_floor(1.0, spec.braking)))
    place([(eye(n), n * nb), (eye(n, -1.0), it)], xt)  # (6) relaxed: |X_end - x_t / S| <= t <= m
    place([(eye(n, -1.0), n * nb), (eye(n, -1.0), it)], -xt)
    place([(eye(n), it), ((np.arange(n), np.zeros(n, dtype=int), np.full(n, -1.0)), im)], np.zeros(n))
    place([(eye(1, -1.0), nX)], [-(p.fs + spec.eps_torque) / p.Umax])   # (7), row 1: u(1) >= fs
    if V is not None:                                  # (7), rows 2..N, then the rows between samples
        place([((V[0], V[1], -V[2]), 0)], -w)
    A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(r0, nz))
    A.sort_indices()
    b = np.concatenate(rhs)
    q = np.zeros(nz)
    q[im] = 1.0
    return {"P": sp.csc_matrix((nz, nz)), "q": q, "A": A, "b": b, "n_zero": n_zero,
            "n_nonneg": r0 - n_zero, "iv": slice(nX, nX + N), "im": im}


def solve_conic(spec, N: int, deadline: float):
    """Solve the sparse-form LP with Clarabel directly.

    Parameters
    ----------
    spec : LPSpec
        A sparse-form specification.
    N : int
        Number of input samples, >= 2.
    deadline : float
        ``time.perf_counter()`` by which build and solve must end (s).

    Returns
    -------
    tuple or None
        ``None`` if building the LP used up the time (no solver started);
        else ``(status, miss or None, v or None, seconds)``: the package's
        status (``"optimal"``, ``"infeasible"``, ``"time_limit"``,
        ``"unknown"`` or ``"error"``) before the miss decides feasibility,
        the optimal miss, the scaled inputs, the solver's wall time.
    """
    import clarabel
    f = conic_form(spec, N)
    t0 = time.perf_counter()
    if deadline - t0 <= 0:
        return None
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.time_limit = float(deadline - t0)
    cones = [clarabel.ZeroConeT(f["n_zero"]), clarabel.NonnegativeConeT(f["n_nonneg"])]
    try:
        sol = clarabel.DefaultSolver(f["P"], f["q"], f["A"], f["b"], cones, settings).solve()
    except Exception:                   # a solver failure is reported, not raised
        return "error", None, None, time.perf_counter() - t0
    status = _STATUS.get(str(sol.status).split(".")[-1], "unknown")
    if status != "optimal":
        return status, None, None, time.perf_counter() - t0
    z = np.asarray(sol.x, dtype=float)
    return status, float(z[f["im"]]), z[f["iv"]], time.perf_counter() - t0
