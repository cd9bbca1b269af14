"""Size of an LP before it is built: variables, rows, nonzeros and memory (Part II, eqs. (4)-(8))."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SPARSE_BLOCK", "BYTES_PER_NONZERO", "LPSize", "problem_size"]

#: Samples per block of the sparse form: states are decision variables every
#: ``SPARSE_BLOCK`` samples and lifted (eq. (4)) in between. 1 is the
#: one-sample form; 10 solves about twice as fast with HiGHS and Clarabel
#: (N = 500 to 7200, ``python -m workbook bench``).
SPARSE_BLOCK = 10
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
    """

    N: int
    form: str
    block: int
    variables: int
    constraints: int
    nonzeros: int
    bytes: int

    def describe(self) -> str:
        """One phrase: ``N``, form, variables, nonzeros and memory.

        Returns
        -------
        str
        """
        form = f"sparse form, block {self.block}" if self.form == "sparse" else "lifted form"
        return (f"N = {self.N} samples ({form}): {self.variables:,} variables, "
                f"{self.nonzeros:,} nonzeros, about {self.bytes / 2**20:,.0f} MiB")


def problem_size(n: int, N: int, form: str = "sparse", block: int = SPARSE_BLOCK) -> LPSize:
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

    Returns
    -------
    LPSize
    """
    bounds = 2 * N                                              # eq. (8)
    if form == "lifted":
        rows = 3 * n + N + bounds                                # eq. (6) as two sides and |.| <= m, eq. (7)
        nnz = 2 * n * (N + 2) + N * (N - 1) // 2 + 1 + bounds    # G dense, V lower triangular
        return LPSize(N, form, 1, N + 1, rows, nnz, BYTES_PER_NONZERO * nnz)
    M = min(block, N)                                            # the sparse form
    full, rest = divmod(N, M)
    nb = full + (rest > 0)

    def per_block(L: int) -> int:                                # eq. (5) and the omega1 rows of eq. (7)
        return n * n + n + n * L + n * L + L * (L + 1) // 2
    nnz = full * per_block(M) + (per_block(rest) if rest else 0) + bounds + 2 * n * 2 + n + 1
    rows = n * nb + (N - 1) + bounds + 2 * n + n + 1
    variables = n * (nb + 1) + N + 1
    return LPSize(N, form, M, variables, rows, nnz, BYTES_PER_NONZERO * nnz)
