"""Figure functions return what they drew (python-control's ControlPlot style) and accept ``ax=``."""
from __future__ import annotations

import inspect

import matplotlib
import matplotlib.pyplot as plt
import pytest

from workbook.partI import DampedMass, ImpulseLaw, simulate_ideal
from workbook.viz import plots_partI
from workbook.viz.export import registry
from workbook.viz.style import FigurePlot


def test_plot_into_a_given_axes_returns_only_its_own_artists():
    fig, (a, b) = plt.subplots(1, 2)
    before = a.plot([0, 1], [0, 1])                      # the user's own line, not the function's
    res = simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), [-0.3, 2.0], 1.0)
    plot = plots_partI.plot_phase(res, ax=a, color="C3")
    assert isinstance(plot, FigurePlot) and plot.figure is fig and plot.axes == [a]
    assert before[0] not in plot.artists and plot.artists
    assert all(art.axes is a for art in plot.artists)   # nothing drawn into the other axes
    line = next(x for x in plot.artists if isinstance(x, matplotlib.lines.Line2D))
    line.set_linewidth(3.0)                             # restyle what the function drew
    assert line.get_linewidth() == 3.0 and not b.lines
    plt.close(fig)


def test_every_public_figure_function_accepts_ax():
    import importlib
    for name in ("figs_partI", "figs_axis", "figs_partI_extra", "figs_partII", "figs_testbed", "figs_margin",
                 "plots_partI"):
        mod = importlib.import_module(f"workbook.viz.{name}")
        for fname in mod.__all__:
            f = getattr(mod, fname)
            if callable(f) and (fname.startswith(("plot_", "fig")) or fname in ("design_region", "threshold_effect")):
                params = inspect.signature(f).parameters
                assert "ax" in params or "axes" in params, f"{name}.{fname}"


def test_registered_figures_return_plots():
    keys = list(registry())
    assert len(keys) >= 25
    plot = registry()["partI_fig01"][0]()
    assert isinstance(plot, FigurePlot) and plot.artists and repr(plot).startswith("<FigurePlot")
    plt.close(plot.figure)


@pytest.mark.parametrize("name", ["plot_phase", "plot_time_response", "plot_impulses", "plot_free_motion",
                                  "plot_design_region", "plot_jump_map"])
def test_plot_helpers_take_ax(name):
    params = inspect.signature(getattr(plots_partI, name)).parameters
    assert "ax" in params or "axes" in params


def test_multi_panel_figures_draw_into_given_axes_and_refuse_a_wrong_count():
    from workbook.core.errors import ParameterError
    from workbook.viz.style import new_figure
    res = simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), [-0.3, 2.0], 1.0)
    fig, axes = plt.subplots(2, 1)
    plot = plots_partI.plot_time_response(res, axes=axes)
    assert plot.figure is fig and all(a.lines for a in axes)
    assert new_figure(2, 1, ax=tuple(axes)) == (fig, tuple(axes))
    with pytest.raises(ParameterError, match="axes must be 2 axes for this figure, got 1"):
        new_figure(2, 1, ax=[axes[0]])
    plt.close(fig)
