"""Size of an LP before it is built: variables, rows, nonzeros and memory (Part II, eqs. (4)-(8))."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SPARSE_BLOCK", "BETWEEN", "BYTES_PER_NONZERO", "LPSize", "problem_size"]

#: Samples per block of the sparse form: states are decision variables every
#: ``SPARSE_BLOCK`` samples and lifted (eq. (4)) in between. 1 is the
#: one-sample form; 10 solves about twice as fast with HiGHS and Clarabel
#: (N = 500 to 7200, ``python -m workbook bench``).
SPARSE_BLOCK = 10
#: Interior points per sample with a row ``omega1 >= eps`` (positivity between
#: the samples, :mod:`~workbook.partII.lp.formulation`), the default of an LP
#: specification. 0: the paper's eq. (7), samples only, so that every published
#: number of the workbook stays the paper's LP; the default solvers (interior
#: point) return central profiles that stay positive between the samples
#: anyway. A vertex solver (HiGHS dual simplex, scipy's linprog) needs
#: ``between=3``, measured by :func:`~workbook.partII.lp.verify.between_study`:
#: the same N at T = 1 ms and 0.1 ms (nominal, braking, robust), 1.9 x the
#: rows, 2.6 x the nonzeros, 1.5 to 3 x the search time.
BETWEEN = 0
#: Peak memory per nonzero of the LP's constraint matrix, build and solve
#: together (bytes): measured as the growth of the peak resident set of one
#: ``solve_profile`` at T = 0.1 ms, about 360-480 B for the sparse form
#: (N = 2000 to 20000, Clarabel and HiGHS) and 210 B for the lifted form
#: (N = 3000); the estimate takes the upper end.
BYTES_PER_NONZERO = 400


@dataclass(frozen=True)
class LPSize:
    """Size of one LP before it is built (an estimate used to refuse huge problems).

    Attributes
    ----------
    N : int
        Number of input samples.
    form : str
        ``"sparse"`` or ``"lifted"``.
    block : int
        Samples per block of the sparse form (1 for the lifted form).
    variables : int
        Decision variables (scaled states, inputs, the miss).
    constraints : int
        Constraint rows, bounds included (as cvxpy passes them to a conic solver).
    nonzeros : int
        Nonzeros of the constraint matrix (dense blocks counted in full).
    bytes : int
        Estimated peak memory of build and solve, ``BYTES_PER_NONZERO * nonzeros`` (bytes).
    between : int
        Interior points per sample with a velocity row.
    """

    N: int
    form: str
    block: int
    variables: int
    constraints: int
    nonzeros: int
    bytes: int
    between: int = 0

    def describe(self) -> str:
        """One phrase: ``N``, form, variables, nonzeros and memory.

        Returns
        -------
        str
        """
        form = f"sparse form, block {self.block}" if self.form == "sparse" else "lifted form"
        if self.between:
            form += f", {self.between} points between samples"
        return (f"N = {self.N} samples ({form}): {self.variables:,} variables, "
                f"{self.nonzeros:,} nonzeros, about {self.bytes / 2**20:,.0f} MiB")


def problem_size(n: int, N: int, form: str = "sparse", block: int = SPARSE_BLOCK, between: int = BETWEEN) -> LPSize:
    """Variables, rows, nonzeros and memory of the LP of ``build_problem``, without building it.

    Plain arithmetic on values that are valid already: the states of a design
    model, a number of samples checked at the edge and the form and block of
    an :class:`~workbook.partII.lp.solvers.LPSpec` (its :meth:`~workbook.partII.lp.solvers.LPSpec.size`
    is the usual way in). Nothing is re-checked here.

    Parameters
    ----------
    n : int
        Number of states of the design model (4 nominal, 6 robust), >= 1.
    N : int
        Number of input samples, >= 2.
    form : {"sparse", "lifted"}
        LP form.
    block : int
        Samples per block of the sparse form, >= 1.
    between : int
        Interior points per sample with a velocity row, >= 0 (``N between`` rows).

    Returns
    -------
    LPSize
    """
    bounds = 2 * N                                              # eq. (8)
    b = between
    if form == "lifted":
        rows = 3 * n + N + bounds + b * N                        # eq. (6) as two sides and |.| <= m, eq. (7)
        nnz = (2 * n * (N + 2) + N * (N - 1) // 2 + 1 + bounds   # G dense, V lower triangular
               + b * N * (N + 1) // 2)                           # Vb: row k has k + 1 entries
        return LPSize(N, form, 1, N + 1, rows, nnz, BYTES_PER_NONZERO * nnz, b)
    M = min(block, N)                                            # the sparse form
    full, rest = divmod(N, M)
    nb = full + (rest > 0)

    def per_block(L: int) -> int:                                # eq. (5), the omega1 rows of eq. (7)
        return (n * n + n + n * L + n * L + L * (L + 1) // 2     # and those between: n + q + 1 at q = 0..L-1
                + b * (n * L + L * (L + 1) // 2))
    nnz = full * per_block(M) + (per_block(rest) if rest else 0) + bounds + 2 * n * 2 + n + 1
    rows = n * nb + (N - 1) + bounds + 2 * n + n + 1 + b * N
    variables = n * (nb + 1) + N + 1
    return LPSize(N, form, M, variables, rows, nnz, BYTES_PER_NONZERO * nnz, b)
