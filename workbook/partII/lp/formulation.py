"""LP formulations of Part II: the paper's lifted block form (4)-(7) and the sparse form.

Both forms may add rows ``omega1(k T + tau_j) >= eps`` at ``between`` instants
inside every sample, ``tau_j = j T / (between + 1)``, ``j = 1..between``:
``omega1`` there is affine in the inputs (the exact ZOH over a fraction of
the sample, :meth:`~workbook.partII.lp.model.DesignModel.substeps`), so the
problem stays an LP. Eq. (7) alone constrains the sample instants only.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.validate import check_bool, check_int, check_positive
from .model import DesignModel, predict_states

__all__ = ["LiftedLP", "lifted_lp", "sparse_blocks", "state_scales", "build_problem", "input_floor",
           "substep_times", "positivity_instants", "velocity_floors", "check_eps_velocity"]


def substep_times(T: float, between: int) -> np.ndarray:
    """Times after a sample instant of the rows between samples: ``tau_j = j T / (between + 1)`` (s).

    Parameters
    ----------
    T : float
        Sampling time (s), > 0 (checked by the caller).
    between : int
        Interior points per sample, >= 0 (checked by the caller).

    Returns
    -------
    ndarray, shape (between,)
    """
    return T * np.arange(1, between + 1) / (between + 1)


def positivity_instants(T: float, N: int, between: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Instants (s) of the velocity rows: the samples ``s T`` (``s = 1..N-1``, eq. (7)) and those between.

    Parameters
    ----------
    T : float
        Sampling time (s), > 0.
    N : int
        Number of input samples, >= 2.
    between : int
        Interior points per sample, >= 0.

    Returns
    -------
    t_samples : ndarray, shape (N - 1,)
        ``s T``, the instants of rows 2..N of eq. (7).
    t_between : ndarray, shape (N * between,)
        ``k T + tau_j`` for ``k = 0..N-1`` (outer) and ``j = 1..between`` (inner), see :func:`substep_times`.
    """
    tb = (T * np.arange(N)[:, None] + substep_times(T, between)[None, :]).reshape(-1)
    return T * np.arange(1, N), tb


def check_eps_velocity(eps, name: str = "eps_velocity"):
    """Check a velocity floor: a number >= 0 (rad/s) or a callable ``eps(t) -> ndarray`` (checked when called).

    Parameters
    ----------
    eps : float or callable
        The floor.
    name : str
        Its name in an error message.

    Returns
    -------
    float or callable

    Raises
    ------
    ParameterError
        For a number < 0 or not finite.
    ParameterTypeError
        For anything that is neither a real number nor callable.
    """
    if callable(eps):
        return eps
    if isinstance(eps, (bool, np.bool_)) or not isinstance(eps, (int, float, np.integer, np.floating)):
        raise ParameterTypeError(f"{name} must be a number >= 0 (rad/s) or a callable eps(t) -> ndarray of "
                                 f"lower bounds (rad/s) at the instants t (s), got {type(eps).__name__}")
    return check_positive(eps, name, True)


def velocity_floors(eps, T: float, N: int, between: int = 0, name: str = "eps_velocity"):
    """Lower bounds on ``omega1`` (rad/s) at the sample rows and the rows between samples.

    Parameters
    ----------
    eps : float, callable or tuple
        A number >= 0: the floor at every sample row and between the
        samples, except inside the first and the last sample, where mass 1
        starts from rest and comes to rest: there the floor is the linear
        interpolation between 0 (at ``t = 0`` and ``t_f``) and ``eps`` (at
        ``T`` and ``t_f - T``), so that the rows between samples do not
        lower the largest feasible ``eps`` (about ``T (Umax - fc) / J1``,
        one sample's velocity change). Or ``eps(t)``, called once with the
        1-D array (increasing) of all the instants ``t`` (s) of
        :func:`positivity_instants`, returning one floor (rad/s) per instant,
        taken as is: a finite array of that shape, each >= 0 (a tuple is
        taken as floors this function returned already).
    T, N, between
        See :func:`positivity_instants`.
    name : str
        The name of ``eps`` in an error message.

    Returns
    -------
    eps_samples : ndarray, shape (N - 1,)
    eps_between : ndarray, shape (N * between,)

    Raises
    ------
    ParameterError
        If ``eps(t)`` returns a wrong shape, a non-finite or a negative value.
    """
    if isinstance(eps, tuple):                   # floors already evaluated by this function
        return eps
    ts, tb = positivity_instants(T, N, between)
    if not callable(eps):
        eb = np.full((N, between), float(eps))
        ramp = substep_times(T, between) / T
        eb[0], eb[-1] = eps * ramp, eps * ramp[::-1]     # from rest, to rest: 0 at t = 0 and t_f, eps a sample away
        return np.full(len(ts), float(eps)), eb.reshape(-1)
    t = np.concatenate([ts, tb])
    order = np.argsort(t, kind="stable")
    t_sorted = t[order]
    try:
        out = np.asarray(eps(t_sorted.copy()), dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name}(t) must return an array of floats (rad/s), one per instant: {exc}") from exc
    if out.shape != t.shape:
        raise ParameterError(f"{name}(t) must return one lower bound per instant, shape {t.shape}, "
                             f"got shape {out.shape}")
    bad = np.flatnonzero(~np.isfinite(out))
    if len(bad):
        raise ParameterError(f"{name}(t) must return finite values (rad/s), got {float(out[bad[0]])!r} "
                             f"at t = {float(t_sorted[bad[0]])!r} s")
    i = int(np.argmin(out))
    if out[i] < 0:
        raise ParameterError(f"{name}(t) must return values >= 0 rad/s, got {float(out[i])!r} "
                             f"at t = {float(t_sorted[i])!r} s")
    floors = np.empty_like(out)
    floors[order] = out
    return floors[:len(ts)], floors[len(ts):]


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
    Vb : ndarray (N * between, N)
        Rows between samples, ``Vb u <= hb`` (same sign convention as ``V``):
        row ``k between + j - 1`` is ``-omega1(k T + tau_j) <= -eps`` with
        ``-[C Phi(tau_j) A^{k-1} B, ..., C Phi(tau_j) B, C Gamma(tau_j), 0, ...]``
        (``tau_j`` of :func:`substep_times`). Empty without ``between``.
    hb : ndarray (N * between,)
        ``C Phi(tau_j) A^k x(1) - fc (sum_l C Phi(tau_j) A^{k-1-l} B + C Gamma(tau_j)) - eps``.
    """

    G: np.ndarray
    r: np.ndarray
    V: np.ndarray
    h: np.ndarray
    Umax: float
    u_min: float = 0.0
    Vb: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    hb: np.ndarray = field(default_factory=lambda: np.zeros(0))


def lifted_lp(model: DesignModel, N: int, eps_velocity=None,
              eps_torque: float = 0.0, braking: bool = False, between: int = 0) -> LiftedLP:
    """Build eqs. (4)-(8) explicitly for ``N`` samples (dense; use small ``N`` to display).

    Parameters
    ----------
    model : DesignModel
        The discrete design model (nominal only: 4 states).
    N : int
        Number of input samples.
    eps_velocity : float or callable, optional
        Numerical zero of eq. (7) (rad/s), default ``params.eps_velocity``;
        or ``eps(t)``, the floor at each instant (see :func:`velocity_floors`).
    eps_torque : float
        Margin of the first input above stiction (N m).
    braking : bool
        Allow negative torque, ``-Umax <= u <= Umax`` instead of eq. (8)
        (see :func:`input_floor`); the rows (4)-(7) do not change.
    between : int
        Interior points per sample with a row ``omega1 >= eps`` (``Vb``,
        ``hb``), >= 0; default 0, the paper's eq. (7) only.

    Returns
    -------
    LiftedLP
    """
    N = check_int(N, "N", 2)
    between = check_int(between, "between", 0)
    eps = model.params.eps_velocity if eps_velocity is None else check_eps_velocity(eps_velocity)
    return _lifted(model, N, eps, eps_torque, braking, between)


def _lifted(model: DesignModel, N: int, eps, eps_torque: float, braking: bool, between: int = 0) -> LiftedLP:
    """:func:`lifted_lp` for checked values (``N >= 2``, ``eps`` checked): the LP build re-checks nothing."""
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
    eps_s, eps_b = velocity_floors(eps, model.T, N, between)
    h = np.empty(N)
    h[0] = -p.fs - eps_torque
    xk = model.x0.copy()
    xs = np.empty((N, n))
    xs[0] = xk
    for i in range(1, N):
        xk = Ad @ xk                                             # A^i x(1)
        xs[i] = xk
        h[i] = xk[c] - fc * CAjB[:i].sum() - eps_s[i - 1]        # C A^i x(1) - sum C A^{i-j} B fc - eps
    Vb, hb = np.zeros((N * between, N)), np.zeros(N * between)
    if between:
        Phi, Gam = model.substeps(substep_times(model.T, between))
        R, cG = Phi[:, c, :], Gam[:, c]                          # C Phi(tau_j), C Gamma(tau_j)
        rAB = AjB @ R.T                                          # C Phi(tau_j) A^i B, shape (N, between)
        crAB = np.vstack([np.zeros(between), np.cumsum(rAB, axis=0)])
        for k in range(N):                                       # omega1(k T + tau_j), j = 1..between
            rows = slice(k * between, (k + 1) * between)
            Vb[rows, :k] = -rAB[:k][::-1].T
            Vb[rows, k] = -cG
            hb[rows] = R @ xs[k] - fc * (crAB[k] + cG) - eps_b[rows]
    return LiftedLP(G=G, r=r, V=V, h=h, Umax=p.Umax, u_min=input_floor(p.Umax, braking), Vb=Vb, hb=hb)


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
    return -float(Umax) if check_bool(braking, "braking") else 0.0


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


def sparse_blocks(model: DesignModel, N: int, block: int, S: np.ndarray, eps, between: int = 0):
    """Scaled matrices of the sparse form with states every ``block`` samples.

    Decision vector ``[X, v]``: ``X[:, j]`` is the state after ``j * block``
    inputs, divided by the ranges ``S``; ``u = Umax v``. Within a block of
    length ``L`` the states are lifted as in eq. (4):
    ``x(s0 + q) = A^q X_j + sum_{l<q} A^{q-1-l} B (u(s0+l) - fc)``. Returns
    ``(D, d, V, w, nb)``: the dynamics ``D [X; v] = d`` (eq. (5) over each
    block), the velocity rows ``V [X; v] >= w`` (eq. (7), one per sample
    ``s = 1..N-1``, then, with ``between``, one per instant ``s T + tau_j``
    inside each sample ``s = 0..N-1``, ``j = 1..between``:
    ``C (Phi(tau_j) x(s) + Gamma(tau_j) (u(s) - fc))``) and the number of
    blocks. ``block = 1`` is the one-sample sparse form; ``block >= N`` is
    the lifted form plus the two end states.

    Parameters
    ----------
    model : DesignModel
    N : int
        Number of input samples.
    block : int
        Samples per block.
    S : ndarray
        State ranges (:func:`state_scales`).
    eps : float or tuple of ndarray
        Numerical zero of eq. (7) (rad/s): one number, or the floors
        ``(eps_samples, eps_between)`` of :func:`velocity_floors`.
    between : int
        Interior points per sample with a velocity row, >= 0.

    Returns
    -------
    tuple
        ``(D, d, V, w, nb)`` as above (``V`` is ``None`` if there are no velocity rows).
    """
    import scipy.sparse as sp
    D, d, V, w, nb, rows = block_triplets(model, N, block, S, eps, between)
    n_cols = len(model.Bd) * (nb + 1) + N
    Dm = sp.csr_matrix((D[2], (D[0], D[1])), shape=(len(d), n_cols))
    Vm = sp.csr_matrix((V[2], (V[0], V[1])), shape=(rows, n_cols)) if V is not None else None
    return Dm, d, Vm, w, nb


def block_triplets(model: DesignModel, N: int, block: int, S: np.ndarray, eps, between: int = 0):
    """:func:`sparse_blocks` as coordinate triplets: ``(D, d, V, w, nb, rows)``.

    ``D`` and ``V`` are ``(row, column, value)`` arrays (``V`` is ``None``
    without velocity rows; ``rows`` is their number); the arguments are
    :func:`sparse_blocks`'s. :mod:`~workbook.partII.lp.conic` assembles its
    matrix from them directly.

    Returns
    -------
    tuple
        ``(D, d, V, w, nb, rows)``.
    """
    p = model.params
    Ad, Bd, c = model.Ad, model.Bd, model.i_vel
    n = len(Bd)
    eps_s, eps_b = velocity_floors(eps, model.T, N, between)
    M = min(block, N)
    Apow = np.empty((M + 1, n, n))
    Apow[0] = np.eye(n)
    for i in range(M):
        Apow[i + 1] = Ad @ Apow[i]
    AB = Apow[:M] @ Bd                                     # A^i B, i = 0..M-1
    cab = AB[:, c]                                         # C A^i B
    if between:
        Phi, Gam = model.substeps(substep_times(model.T, between))
        R, cG = Phi[:, c, :], Gam[:, c]                    # C Phi(tau_j), C Gamma(tau_j)
        RA = np.einsum("jm,qmn->qjn", R, Apow[:M])         # C Phi(tau_j) A^q, q = 0..M-1
        rAB = AB @ R.T                                     # C Phi(tau_j) A^i B, shape (M, between)
        crAB = np.vstack([np.zeros(between), np.cumsum(rAB, axis=0)])
    nb = -(-N // M)                                        # blocks: nb - 1 of M samples, the last of N - (nb-1) M
    nX = n * (nb + 1)                                      # columns of X; v follows
    D, V, Vb = ([], [], []), ([], [], []), ([], [], [])    # COO triplets (row, col, value)
    d, w, wb = [], [], []
    cum_cab = np.cumsum(cab)

    def put(triplets, r0, c0, dense):                      # dense placed at (r0[i], c0[i]) for every block i
        rr, cc = np.nonzero(dense)
        triplets[0].append((r0[:, None] + rr[None, :]).ravel())
        triplets[1].append((c0[:, None] + cc[None, :]).ravel())
        triplets[2].append(np.tile(dense[rr, cc], len(r0)))

    def blocks(js, L, Q, row_v, row_b):
        """Rows of the blocks ``js`` (all of length ``L``, with velocity rows after q = 1..Q inputs)."""
        s0 = js * M
        # x(s0 + L) = A^L x(s0) + sum_i A^{L-1-i} B (u(s0+i) - fc), scaled by S      (eq. (5))
        put(D, js * n, js * n, -Apow[L] * (1 / S)[:, None] * S[None, :])
        put(D, js * n, (js + 1) * n, np.eye(n))
        put(D, js * n, nX + s0, -(AB[:L][::-1] * p.Umax / S).T)
        d.append(np.tile(-AB[:L].sum(axis=0) * p.fc / S, len(js)))
        # omega1 after q inputs of the block, q = 1..Q (all of them but s = N)       (eq. (7))
        if Q:
            q = np.arange(1, Q + 1)
            rows = row_v + Q * np.arange(len(js))
            put(V, rows, js * n, Apow[q][:, c, :] * S[None, :] / S[c])
            toe = np.zeros((Q, L))
            for k, qk in enumerate(q):
                toe[k, :qk] = cab[:qk][::-1]                    # C A^{q-1-l} B, l = 0..q-1
            put(V, rows, nX + s0, toe * p.Umax / S[c])
            w.append((eps_s[s0[:, None] + q[None, :] - 1] / S[c] + cum_cab[q - 1] * p.fc / S[c]).ravel())
        # omega1 at s T + tau_i inside the samples s = s0 + q, q = 0..L-1 (the rows between samples)
        if between:
            rows = row_b + L * between * np.arange(len(js))
            put(Vb, rows, js * n, RA[:L].reshape(L * between, n) * S[None, :] / S[c])
            toe = np.zeros((L, between, L))
            for qk in range(L):
                toe[qk, :, :qk] = rAB[:qk][::-1].T               # C Phi(tau_i) A^{q-1-l} B, l < q
                toe[qk, :, qk] = cG                              # C Gamma(tau_i), the input held now
            put(Vb, rows, nX + s0, toe.reshape(L * between, L) * p.Umax / S[c])
            wb.append(((eps_b[s0[:, None] * between + np.arange(L * between)[None, :]]
                        + (crAB[:L] + cG[None, :]).reshape(-1)[None, :] * p.fc) / S[c]).ravel())

    # the nb - 1 full blocks are alike (only offsets and floors differ); the last one ends at s = N
    L_last = N - (nb - 1) * M
    blocks(np.arange(nb - 1), M, M, 0, 0)
    blocks(np.array([nb - 1]), L_last, L_last - 1, (nb - 1) * M, (nb - 1) * M * between)
    row_v, row_b = (nb - 1) * M + L_last - 1, N * between
    cat = np.concatenate
    if row_b:                                              # the rows between samples follow eq. (7)'s
        V[0].extend(r + row_v for r in Vb[0])
        V[1].extend(Vb[1])
        V[2].extend(Vb[2])
        w.extend(wb)
    rows = row_v + row_b
    Dt = tuple(cat(x) for x in D)
    Vt = tuple(cat(x) for x in V) if rows else None
    return Dt, cat(d), Vt, (cat(w) if w else np.zeros(0)), nb, rows


def build_problem(spec, N: int):
    """The scaled LP of one specification: minimise the final-state miss ``m`` subject to (5) or (4), (7), (8).

    Parameters
    ----------
    spec : LPSpec
        The LP family (:class:`~workbook.partII.lp.solvers.LPSpec`, validated when
        made): design model, form, block, ``eps_velocity`` (numerical zero of
        eq. (7), rad/s, or ``eps(t)``), ``eps_torque`` (margin of the first
        input above stiction, N m), ``braking`` (bounds ``-Umax <= u <= Umax``
        instead of eq. (8)'s ``0 <= u <= Umax``) and ``between`` (rows
        ``omega1 >= eps`` at that many instants inside each sample).
    N : int
        Number of input samples, >= 2 (not re-checked).

    Returns
    -------
    tuple
        ``(problem, v, m)``: the cvxpy problem, the scaled inputs (``u = Umax v``) and the miss.
    """
    import cvxpy as cp
    model, eps_torque, braking, between = spec.model, spec.eps_torque, spec.braking, spec.between
    eps = velocity_floors(spec.eps_velocity, model.T, N, between)     # floors at the samples, between them
    p = model.params
    Umax = p.Umax
    v = cp.Variable(N, name="u_over_Umax")                       # u = Umax v
    m = cp.Variable(name="final_state_miss")
    cons = [v <= 1]                                              # eq. (8), upper bound
    S = state_scales(model, N)
    c = model.i_vel
    if spec.form == "lifted":
        L = _lifted(model, N, eps, eps_torque, braking, between)
        cons += [v >= L.u_min / Umax, cp.abs((L.G * Umax / S[:, None]) @ v - L.r / S) <= m]   # (8), (6) + m
        rs = np.full(N, S[c])
        rs[0] = Umax
        cons.append((L.V * Umax / rs[:, None]) @ v <= L.h / rs)  # eq. (7), rows scaled
        if between:
            cons.append((L.Vb * Umax / S[c]) @ v <= L.hb / S[c])  # omega1 between the samples
    else:                                                        # the sparse form
        D, d, V, w, nb = sparse_blocks(model, N, spec.block, S, eps, between)
        n = len(model.Bd)
        X = cp.Variable(n * (nb + 1), name="x_scaled")            # x = S * X at block boundaries
        z = cp.hstack([X, v])
        cons += [v >= input_floor(1.0, braking), D @ z == d,      # eq. (8) lower bound; eq. (5), by block
                 X[:n] == model.x0 / S,                          # x(1)
                 cp.abs(X[n * nb:] - model.x_target / S) <= m,   # eq. (6), relaxed by m
                 v[0] >= (p.fs + eps_torque) / Umax]             # eq. (7), row 1
        if V is not None:
            cons.append(V @ z >= w)                              # eq. (7), rows 2..N; then between samples
    return cp.Problem(cp.Minimize(m), cons), v, m

