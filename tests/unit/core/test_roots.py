"""Root finding on a bracket (workbook.core.roots.bracketed_root): Brent's method and the bisection.

The expectations are analytic roots (sqrt(2), pi/2, 0.3), a bisection sequence
worked out by hand, scipy's brentq called directly, and the error contract of
the module (which error, naming what).
"""
from __future__ import annotations

import math

import pytest
from scipy.optimize import brentq

from workbook.core.errors import NumericalError, ParameterError, ParameterTypeError
from workbook.core.roots import bracketed_root


def recording(f):
    """``f`` that records where it was evaluated (in ``.xs``)."""
    def g(x):
        g.xs.append(x)
        return f(x)
    g.xs = []
    return g


@pytest.mark.parametrize("f, lo, hi, root", [(lambda x: x * x - 2.0, 1.0, 2.0, math.sqrt(2.0)),
                                             (math.cos, 0.0, 3.0, math.pi / 2),
                                             (lambda x: 3.0 - math.exp(x), -1.0, 4.0, math.log(3.0))],
                         ids=["x^2-2", "cos", "3-exp"])
@pytest.mark.parametrize("xtol", [1e-3, 1e-9, 1e-12])
def test_bisection_agrees_with_the_analytic_root_to_xtol(f, lo, hi, root, xtol):
    r = bracketed_root(f, lo, hi, what="test root", xtol=xtol, maxiter=60, method="bisection")
    assert root - 1e-15 <= r <= root + xtol + 1e-15          # the upper end of a bracket of width <= xtol
    assert (f(r) > 0) == (f(hi) > 0)                          # on the side of hi's sign


def test_bisection_follows_the_hand_computed_halvings():
    # f(x) = x - 0.3 on [0, 1], xtol 0.1: [0, 1] -> m 0.5 (f > 0) -> [0, 0.5] -> m 0.25 (f < 0) -> [0.25, 0.5]
    # -> m 0.375 (f > 0) -> [0.25, 0.375], width 0.125 -> m 0.3125 (f > 0) -> [0.25, 0.3125], width 0.0625 <= 0.1
    f = recording(lambda x: x - 0.3)
    r = bracketed_root(f, 0.0, 1.0, what="x - 0.3", xtol=0.1, method="bisection")
    assert f.xs == [0.0, 1.0, 0.5, 0.25, 0.375, 0.3125]
    assert r == 0.3125                                        # the upper end, not the lower 0.25 nor a midpoint
    g = recording(lambda x: 0.3 - x)                          # decreasing: same halvings, same upper end
    assert bracketed_root(g, 0.0, 1.0, what="0.3 - x", xtol=0.1, method="bisection") == 0.3125
    assert g.xs == f.xs


def test_bisection_exact_zeros_and_adjacent_doubles():
    f = recording(lambda x: x - 0.5)
    assert bracketed_root(f, 0.0, 1.0, what="t", xtol=1e-12, method="bisection") == 0.5
    assert f.xs == [0.0, 1.0, 0.5]                            # a midpoint where f is 0 is returned at once
    assert bracketed_root(lambda x: x, 0.0, 1.0, what="t", method="bisection") == 0.0        # zero at an end
    assert bracketed_root(lambda x: x - 1.0, 0.0, 1.0, what="t", method="bisection") == 1.0
    r = bracketed_root(lambda x: x * x - 2.0, 1.0, 2.0, what="t", xtol=0.0, maxiter=200, method="bisection")
    below = math.nextafter(r, 0.0)                            # xtol 0: down to two adjacent doubles
    assert below * below - 2.0 < 0.0 < r * r - 2.0


def test_bisection_maxiter_is_respected():
    # [1, 2] to xtol 1e-12 takes exactly 40 halvings (2**-40 <= 1e-12 < 2**-39), one evaluation each
    f = recording(lambda x: x * x - 2.0)
    bracketed_root(f, 1.0, 2.0, what="sqrt 2", xtol=1e-12, maxiter=40, method="bisection")
    assert len(f.xs) == 2 + 40
    with pytest.raises(NumericalError, match=r"^sqrt 2: the bisection did not reach xtol.*maxiter = 39"):
        bracketed_root(f, 1.0, 2.0, what="sqrt 2", xtol=1e-12, maxiter=39, method="bisection")
    with pytest.raises(ParameterError, match="maxiter"):
        bracketed_root(f, 1.0, 2.0, what="sqrt 2", maxiter=-1, method="bisection")
    with pytest.raises(ParameterTypeError, match="maxiter"):
        bracketed_root(f, 1.0, 2.0, what="sqrt 2", maxiter=40.0, method="bisection")


@pytest.mark.parametrize("method", ["brent", "bisection"])
def test_both_methods_check_the_bracket_the_same_way(method):
    with pytest.raises(ParameterError, match=r"^the root: no root in \[0, 1\]"):
        bracketed_root(lambda x: x + 1.0, 0.0, 1.0, what="the root", method=method)
    with pytest.raises(ParameterError, match=r"^the root: the bracket must satisfy lo < hi"):
        bracketed_root(lambda x: x, 1.0, 1.0, what="the root", method=method)
    with pytest.raises(NumericalError, match=r"^the root: the function is nan at x = 1"):
        bracketed_root(lambda x: math.nan if x == 1.0 else x, -1.0, 1.0, what="the root", method=method)
    with pytest.raises(NumericalError, match=r"^the root: the function is inf at x = 0\.\d+ \(bracket \[0, 1\]\)"):
        bracketed_root(lambda x: math.inf if 0.1 < x < 0.9 else x - 0.5, 0.0, 1.0, what="the root",
                       method=method)                             # met during the search, around the root


def test_bisection_refuses_what_it_cannot_halve():
    with pytest.raises(ParameterError, match="finite bracket width"):
        bracketed_root(lambda x: x, -1e308, 1e308, what="t", method="bisection")
    with pytest.raises(ParameterError, match="xtol"):
        bracketed_root(lambda x: x - 0.3, 0.0, 1.0, what="t", xtol=-1.0, method="bisection")
    with pytest.raises(ParameterError, match="method"):
        bracketed_root(lambda x: x - 0.3, 0.0, 1.0, what="t", method="secant")
    with pytest.raises(ParameterTypeError, match="method"):
        bracketed_root(lambda x: x - 0.3, 0.0, 1.0, what="t", method=None)


def test_brent_is_still_the_default_and_scipys():
    def f(x):
        return math.cos(x) - x
    assert bracketed_root(f, 0.0, 1.0, what="t") == brentq(f, 0.0, 1.0, xtol=2e-12, rtol=8.9e-16, maxiter=200)
    r = bracketed_root(f, 0.0, 1.0, what="t", xtol=1e-12, method="bisection")
    assert abs(r - bracketed_root(f, 0.0, 1.0, what="t")) <= 1e-12 + 4e-16
    with pytest.raises(NumericalError, match="Brent's method did not converge"):
        bracketed_root(f, 0.0, 1.0, what="t", xtol=1e-15, maxiter=2)
