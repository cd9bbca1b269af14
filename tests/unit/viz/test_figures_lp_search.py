"""The LP build-up and search figures of notebooks 09 and 10: what they draw, their units, their registration."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from workbook.partII import load_two_mass, rigid_body_min_time  # noqa: E402
from workbook.viz.figures.export import FIGURE_NOTEBOOKS, registry  # noqa: E402
from workbook.viz.figures.figs_partII import plot_coast_floor, plot_miss_vs_tf  # noqa: E402
from workbook.viz.figures.style import FigurePlot  # noqa: E402


def test_coast_floor_draws_the_bound_falling_onto_the_floor():
    p = load_two_mass().replace(x_f=0.05, T=0.005)
    J = p.J1 + p.J2
    fig, ax = plt.subplots()
    plot = plot_coast_floor(J, p.fc, p.x_f, p.Umax, ax=ax)
    assert isinstance(plot, FigurePlot) and plot.figure is fig and plot.axes == [ax]
    assert ax.get_xscale() == "log"
    assert ax.get_xlabel() == "torque bound Umax (mN m)" and ax.get_ylabel() == "minimum time t_min (s)"
    bound, floor, umax = ax.lines
    U = np.asarray(bound.get_xdata()) * 1e-3
    assert np.allclose(bound.get_ydata(), [rigid_body_min_time(J, u, p.fc, p.x_f).t_min for u in U])
    assert np.allclose(floor.get_ydata(), np.sqrt(2 * p.x_f * J / p.fc))
    assert np.allclose(umax.get_xdata(), p.Umax * 1e3)
    plt.close(fig)


class _LP:
    def __init__(self, N, T, miss):
        self.N, self.T, self.miss = N, T, miss


def test_miss_vs_tf_draws_feasible_lps_at_the_floor_and_marks_t_min():
    lps = [_LP(700, 1e-3, 2e-2), _LP(710, 1e-3, 3e-3), _LP(721, 1e-3, 0.0)]
    plot = plot_miss_vs_tf(lps, t_min=0.721, floor=1e-12)
    ax = plot.axes[0]
    assert ax.get_yscale() == "log"
    assert ax.get_xlabel() == "final time t_f = N T (s)" and "(scaled, -)" in ax.get_ylabel()
    line, t_min = ax.lines
    assert np.allclose(line.get_xdata(), [0.7, 0.71, 0.721]) and line.get_ydata()[-1] == 1e-12
    assert np.allclose(t_min.get_xdata(), 0.721) and t_min.get_label() == "t_min = 0.721 s"
    plt.close(plot.figure)


@pytest.mark.parametrize("key, notebook", [("partII_coast_floor", "09"), ("partII_miss_vs_tf", "10")])
def test_the_inline_figures_of_notebooks_09_and_10_are_registered(key, notebook):
    assert FIGURE_NOTEBOOKS[key] == notebook
    plot = registry()[key][0]()
    assert isinstance(plot, FigurePlot) and plot.artists
    plt.close(plot.figure)
