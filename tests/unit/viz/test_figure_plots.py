"""Figure functions return what they drew (python-control's ControlPlot style) and accept ``ax=``."""
from __future__ import annotations

import inspect

import matplotlib
import matplotlib.pyplot as plt
import pytest

from workbook.partI import DampedMass, ImpulseLaw, simulate_ideal
from workbook.viz.figures import figs_partI
from workbook.viz.figures.export import registry
from workbook.viz.figures.style import FigurePlot


def test_plot_into_a_given_axes_returns_only_its_own_artists():
    fig, (a, b) = plt.subplots(1, 2)
    before = a.plot([0, 1], [0, 1])                      # the user's own line, not the function's
    res = simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), [-0.3, 2.0], 1.0)
    plot = figs_partI.plot_phase(res, ax=a, color="C3")
    assert isinstance(plot, FigurePlot) and plot.figure is fig and plot.axes == [a]
    assert before[0] not in plot.artists and plot.artists
    assert all(art.axes is a for art in plot.artists)   # nothing drawn into the other axes
    line = next(x for x in plot.artists if isinstance(x, matplotlib.lines.Line2D))
    line.set_linewidth(3.0)                             # restyle what the function drew
    assert line.get_linewidth() == 3.0 and not b.lines
    plt.close(fig)


def test_every_public_figure_function_accepts_ax():
    import importlib
    for name in ("figs_partI", "figs_linear_axis", "figs_partI_studies", "figs_partII", "figs_testbed",
                 "figs_creep_margin"):
        mod = importlib.import_module(f"workbook.viz.figures.{name}")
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
    params = inspect.signature(getattr(figs_partI, name)).parameters
    assert "ax" in params or "axes" in params


def test_multi_panel_figures_draw_into_given_axes_and_refuse_a_wrong_count():
    from workbook.core.errors import ParameterError
    from workbook.viz.figures.style import new_figure
    res = simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), [-0.3, 2.0], 1.0)
    fig, axes = plt.subplots(2, 1)
    plot = figs_partI.plot_time_response(res, axes=axes)
    assert plot.figure is fig and all(a.lines for a in axes)
    assert new_figure(2, 1, ax=tuple(axes)) == (fig, tuple(axes))
    with pytest.raises(ParameterError, match="axes must be 2 axes for this figure, got 1"):
        new_figure(2, 1, ax=[axes[0]])
    plt.close(fig)


def test_regimes_draws_one_phase_plane_per_run_with_its_jumps():
    from workbook.viz.figures.figs_partI import plot_regimes
    runs = {f"beta = {b:g} 1/s": simulate_ideal(DampedMass(30.0), ImpulseLaw(0.75, b, v_stop=1e-6, x_deadband=1e-3),
                                                [-0.3, 0.0], 2.0) for b in (8.0, 20.0)}
    fig, axes = plt.subplots(1, 2)
    plot = plot_regimes(runs, axes=axes)
    assert plot.figure is fig and plot.axes == list(axes)
    for ax, (name, res) in zip(axes, runs.items()):
        assert ax.get_title() == f"{name}:\n{res.count('ii')} kicks (ii), {res.count('i')} jumps (i)"
        assert ax.get_xlabel() == "position x (m)" and ax.get_ylabel() == "velocity ẋ (m/s)"
        jumps = sum(len(c.get_segments()) for c in ax.collections)
        assert jumps == len(res.events)                       # one vertical segment per impulse
    legend = {t.get_text() for t in axes[-1].get_legend().get_texts()}       # one legend, right of the last panel
    assert legend == {"jump of control (i)", "kick of control (ii)"} and axes[0].get_legend() is None
    assert runs["beta = 8 1/s"].count("i") == 0 < runs["beta = 20 1/s"].count("i")   # creeping vs crossing
    plt.close(fig)


def test_ideal_vs_sampled_titles_carry_the_measured_ratio_and_the_rate():
    from workbook.viz.figures.figs_partI import fig_ideal_vs_sampled
    plot = fig_ideal_vs_sampled()
    left, right = plot.axes
    assert "grows by ρ = 2.4 per cycle" in left.get_title()    # the notebook's design: rho = 0.8 * 3
    assert right.get_title().startswith("sampled law, 10 kHz:") and right.get_xlim() == (0.0, 0.1)
    assert all(ax.get_xlabel() == "time t (s)" and ax.get_ylabel() == "position x (m)" for ax in plot.axes)
    plt.close(plot.figure)


def test_stiffness_models_draws_each_profile_on_each_model_on_a_log_scale():
    import numpy as np
    from workbook.partII.experiments.sweeps import StiffnessSweep
    from workbook.viz.figures.figs_partII import plot_stiffness_models
    e = np.array([-0.1, 0.0, 0.1])
    sweeps = {m: StiffnessSweep(e, {"nominal": np.array([1e-2, 0.0, 1e-2]), "robust": np.array([1e-3, 0.0, 1e-3])},
                                {}, m) for m in ("exact", "slip+")}
    plot = plot_stiffness_models(sweeps, floor=1e-9)
    ax = plot.axes[0]
    assert ax.get_yscale() == "log" and "(%)" in ax.get_xlabel() and "(rad)" in ax.get_ylabel()
    labels = [line.get_label() for line in ax.lines]
    assert labels == ["nominal, exact stick-slip plant", "nominal, linear slip+ model",
                      "robust, exact stick-slip plant", "robust, linear slip+ model"]
    assert [line.get_linestyle() for line in ax.lines] == ["-", "--", "-", "--"]
    assert all(line.get_ydata()[1] == 1e-9 for line in ax.lines)        # a zero residual drawn at the floor
    assert list(ax.lines[0].get_xdata()) == [-10.0, 0.0, 10.0]
    plt.close(plot.figure)
