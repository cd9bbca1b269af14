"""LP formulations of Part II: the paper's lifted block form (4)-(7) and the sparse form."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.validate import check_int, check_positive
from .model import DesignModel, predict_states

__all__ = ["LiftedLP", "lifted_lp", "sparse_blocks", "state_scales", "build_problem", "input_floor"]


@dataclass(frozen=True)
class LiftedLP:
    """The paper's block form: ``G u = r`` (4)/(6), ``V u <= h`` (7), ``u_min <= u <= Umax`` (8).

    Attributes
    ----------
    G : ndarray (n, N)
        ``[A^{N-1} B, A^{N-2} B, ..., B]`` of eq. (4).
    r : ndarray (n,)
        ``x_f - A^N x(1) + sum_k A^{N-k} B fc``, left side of eq. (6).
    V : ndarray (N, N)
        Eq. (7) with the sign moved: row 1 ``-e_1`` (first input above
        stiction), row ``i+1`` ``-[C A^{i-1} B, ..., C B, 0, ...]``. Erratum:
        the paper's last row repeats ``C A^{N-2} B``; it is
        ``C A^{N-2} B, C A^{N-3} B, ..., C B, 0``.
    h : ndarray (N,)
        Right side of eq. (7): ``-fs - eps_u``, then
        ``C A^i x(1) - sum C A^{i-j} B fc - eps``.
    Umax : float
        Upper input bound of eq. (8) (N m).
    u_min : float
        Lower input bound (N m): 0 in the paper's eq. (8), ``-Umax`` with braking.
    """

    G: np.ndarray
    r: np.ndarray
    V: np.ndarray
    h: np.ndarray
    Umax: float
    u_min: float = 0.0


def lifted_lp(model: DesignModel, N: int, eps_velocity: float | None = None,
              eps_torque: float = 0.0, braking: bool = False) -> LiftedLP:
    """Build eqs. (4)-(8) explicitly for ``N`` samples (dense; use small ``N`` to display).

    Parameters
    ----------
    model : DesignModel
        The discrete design model (nominal only: 4 states).
    N : int
        Number of input samples.
    eps_velocity : float, optional
        Numerical zero of eq. (7) (rad/s), default ``params.eps_velocity``.
    eps_torque : float
        Margin of the first input above stiction (N m).
    braking : bool
        Allow negative torque, ``-Umax <= u <= Umax`` instead of eq. (8)
        (see :func:`input_floor`); the rows (4)-(7) do not change.

    Returns
    -------
    LiftedLP
    """
    N = check_int(N, "N", 2)
    eps = model.params.eps_velocity if eps_velocity is None else check_positive(eps_velocity, "eps_velocity", True)
    return _lifted(model, N, eps, eps_torque, braking)


def _lifted(model: DesignModel, N: int, eps: float, eps_torque: float, braking: bool) -> LiftedLP:
    """:func:`lifted_lp` for checked values (``N >= 2``, ``eps >= 0``): the LP build re-checks nothing."""
    p = model.params
    Ad, Bd, fc = model.Ad, model.Bd, p.fc
    n = len(Bd)
    # powers A^j B, j = 0..N-1 (columns), and A^j x(1)
    AjB = np.empty((N, n))
    AjB[0] = Bd
    for j in range(1, N):
        AjB[j] = Ad @ AjB[j - 1]
    G = AjB[::-1].T                                              # eq. (4)
    AN = np.linalg.matrix_power(Ad, N)
    r = model.x_target - AN @ model.x0 + fc * AjB.sum(axis=0)    # eq. (6)
    c = model.i_vel
    CAjB = AjB[:, c]                                             # C A^j B
    V = np.zeros((N, N))
    V[0, 0] = -1.0                                               # eq. (7), row 1: u(1) >= fs
    for i in range(1, N):                                        # row i+1: omega1 at sample i+1
        V[i, :i] = -CAjB[:i][::-1]                               # erratum: ..., C A B, C B, 0
    h = np.empty(N)
    h[0] = -p.fs - eps_torque
    xk = model.x0.copy()
    for i in range(1, N):
        xk = Ad @ xk                                             # A^i x(1)
        h[i] = xk[c] - fc * CAjB[:i].sum() - eps                 # C A^i x(1) - sum C A^{i-j} B fc - eps
    return LiftedLP(G=G, r=r, V=V, h=h, Umax=p.Umax, u_min=input_floor(p.Umax, braking))


def input_floor(Umax: float, braking: bool = False) -> float:
    """Lower input bound: 0 (the paper's eq. (8)) or ``-Umax`` (braking).

    With ``omega1 >= eps > 0`` (eq. (7)) friction is ``+fc`` whatever the
    sign of ``u``: the LP stays linear, braking changes only the bound (8).

    Parameters
    ----------
    Umax : float
        Input bound (N m), > 0.
    braking : bool
        Allow negative torque down to ``-Umax``.

    Returns
    -------
    float
        ``u_min`` (N m).
    """
    return -float(Umax) if braking else 0.0


def state_scales(model: DesignModel, N: int) -> np.ndarray:
    """State ranges used to scale the LP: max |x| of a reference bang-coast input.

    Parameters
    ----------
    model : DesignModel
    N : int
        Number of input samples.

    Returns
    -------
    ndarray
        One range per state (units of the state), all > 0.
    """
    p = model.params
    # the rigid-body bang-coast input accelerates for the fraction d / (a + d) = fc / Umax of the time
    # (a = (Umax - fc)/J, d = fc/J); the parameters are validated already, so nothing is re-checked here
    n_acc = max(1, int(round(N * p.fc / p.Umax)))
    u_ref = np.where(np.arange(N) < n_acc, p.Umax, p.fc)
    xs = predict_states(model.Ad, model.Bd, u_ref, p.fc, model.x0)
    s = np.maximum(np.abs(xs).max(axis=1), np.abs(model.x_target))
    return np.where(s > 0, s, 1.0)


def sparse_blocks(model: DesignModel, N: int, block: int, S: np.ndarray, eps: float):
    """Scaled matrices of the sparse form with states every ``block`` samples.

    Decision vector ``[X, v]``: ``X[:, j]`` is the state after ``j * block``
    inputs, divided by the ranges ``S``; ``u = Umax v``. Within a block of
    length ``L`` the states are lifted as in eq. (4):
    ``x(s0 + q) = A^q X_j + sum_{l<q} A^{q-1-l} B (u(s0+l) - fc)``. Returns
    ``(D, d, V, w, nb)``: the dynamics ``D [X; v] = d`` (eq. (5) over each
    block), the velocity rows ``V [X; v] >= w`` (eq. (7), one per sample
    ``s = 1..N-1``) and the number of blocks. ``block = 1`` is the
    one-sample sparse form; ``block >= N`` is the lifted form plus the two
    end states.

    Parameters
    ----------
    model : DesignModel
    N : int
        Number of input samples.
    block : int
        Samples per block.
    S : ndarray
        State ranges (:func:`state_scales`).
    eps : float
        Numerical zero of eq. (7) (rad/s).

    Returns
    -------
    tuple
        ``(D, d, V, w, nb)`` as above (``V`` is ``None`` if there are no velocity rows).
    """
    import scipy.sparse as sp
    p = model.params
    Ad, Bd, c = model.Ad, model.Bd, model.i_vel
    n = len(Bd)
    M = min(block, N)
    Apow = np.empty((M + 1, n, n))
    Apow[0] = np.eye(n)
    for i in range(M):
        Apow[i + 1] = Ad @ Apow[i]
    AB = Apow[:M] @ Bd                                     # A^i B, i = 0..M-1
    cab = AB[:, c]                                         # C A^i B
    starts = np.arange(0, N, M)
    nb = len(starts)
    nX = n * (nb + 1)                                      # columns of X; v follows
    D, V = ([], [], []), ([], [], [])                      # COO triplets (row, col, value)
    d, w = [], []

    def put(triplets, r0, c0, dense):
        rr, cc = np.nonzero(dense)
        triplets[0].append(rr + r0)
        triplets[1].append(cc + c0)
        triplets[2].append(dense[rr, cc])

    row_v = 0
    for j, s0 in enumerate(starts):
        L = min(M, N - s0)
        # x(s0 + L) = A^L x(s0) + sum_i A^{L-1-i} B (u(s0+i) - fc), scaled by S      (eq. (5))
        put(D, j * n, j * n, -Apow[L] * (1 / S)[:, None] * S[None, :])
        put(D, j * n, (j + 1) * n, np.eye(n))
        put(D, j * n, nX + s0, -(AB[:L][::-1] * p.Umax / S).T)
        d.append(-AB[:L].sum(axis=0) * p.fc / S)
        # omega1 after q inputs of the block, q = 1..L, except at s = N             (eq. (7))
        q = np.arange(1, L + 1)
        q = q[s0 + q < N]
        if len(q):
            put(V, row_v, j * n, Apow[q][:, c, :] * S[None, :] / S[c])
            toe = np.zeros((len(q), L))
            for k, qk in enumerate(q):
                toe[k, :qk] = cab[:qk][::-1]                    # C A^{q-1-l} B, l = 0..q-1
            put(V, row_v, nX + s0, toe * p.Umax / S[c])
            w.append(eps / S[c] + np.cumsum(cab)[q - 1] * p.fc / S[c])
            row_v += len(q)
    cat = np.concatenate
    Dm = sp.csr_matrix((cat(D[2]), (cat(D[0]), cat(D[1]))), shape=(n * nb, nX + N))
    Vm = sp.csr_matrix((cat(V[2]), (cat(V[0]), cat(V[1]))), shape=(row_v, nX + N)) if row_v else None
    return Dm, cat(d), Vm, (cat(w) if w else np.zeros(0)), nb


def build_problem(spec, N: int):
    """The scaled LP of one specification: minimise the final-state miss ``m`` subject to (5) or (4), (7), (8).

    Parameters
    ----------
    spec : LPSpec
        The LP family (:class:`~workbook.partII.lp.solvers.LPSpec`, validated when
        made): design model, form, block, ``eps_velocity`` (numerical zero of
        eq. (7), rad/s), ``eps_torque`` (margin of the first input above
        stiction, N m) and ``braking`` (bounds ``-Umax <= u <= Umax`` instead
        of eq. (8)'s ``0 <= u <= Umax``).
    N : int
        Number of input samples, >= 2 (not re-checked).

    Returns
    -------
    tuple
        ``(problem, v, m)``: the cvxpy problem, the scaled inputs (``u = Umax v``) and the miss.
    """
    import cvxpy as cp
    model, eps, eps_torque, braking = spec.model, spec.eps_velocity, spec.eps_torque, spec.braking
    p = model.params
    Umax = p.Umax
    v = cp.Variable(N, name="u_over_Umax")                       # u = Umax v
    m = cp.Variable(name="final_state_miss")
    cons = [v <= 1]                                              # eq. (8), upper bound
    S = state_scales(model, N)
    c = model.i_vel
    if spec.form == "lifted":
        L = _lifted(model, N, eps, eps_torque, braking)
        cons += [v >= L.u_min / Umax, cp.abs((L.G * Umax / S[:, None]) @ v - L.r / S) <= m]   # (8), (6) + m
        rs = np.full(N, S[c])
        rs[0] = Umax
        cons.append((L.V * Umax / rs[:, None]) @ v <= L.h / rs)  # eq. (7), rows scaled
    else:                                                        # the sparse form
        D, d, V, w, nb = sparse_blocks(model, N, spec.block, S, eps)
        n = len(model.Bd)
        X = cp.Variable(n * (nb + 1), name="x_scaled")            # x = S * X at block boundaries
        z = cp.hstack([X, v])
        cons += [v >= input_floor(1.0, braking), D @ z == d,      # eq. (8) lower bound; eq. (5), by block
                 X[:n] == model.x0 / S,                          # x(1)
                 cp.abs(X[n * nb:] - model.x_target / S) <= m,   # eq. (6), relaxed by m
                 v[0] >= (p.fs + eps_torque) / Umax]             # eq. (7), row 1
        if V is not None:
            cons.append(V @ z >= w)                              # eq. (7), rows 2..N
    return cp.Problem(cp.Minimize(m), cons), v, m

