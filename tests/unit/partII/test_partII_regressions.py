"""Regressions found while building the animations on Part II results."""
import numpy as np

from workbook import partII as lp
from workbook.partII import load_two_mass


def test_verify_5ms_profile_any_horizon():
    """The 5 ms minimum-time profile once crashed the event search (brentq without
    a sign change after re-evaluating a grid point exactly) for t_after = 0.3 s."""
    p = load_two_mass()
    r = lp.min_time(p, "nominal", T=5e-3)
    for t_after in (0.2, 0.3, 0.5):
        v = lp.verify_profile(p, r.u, 5e-3, t_after=t_after)
        assert np.max(np.abs(v.final_error)) < 1e-6
