"""The free-motion explorer of notebook 01, headless: complete first image, what it draws, legible text, bad input."""
import io

import numpy as np
import pytest
from PIL import Image

from workbook.core.errors import ParameterError
from workbook.viz import FreeMotionExplorer


def _pixels(png) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def test_the_first_image_is_complete_before_display():
    """The constructor sets the image: a PNG of the whole figure with every trajectory drawn."""
    from matplotlib.colors import to_rgb
    import matplotlib
    ex = FreeMotionExplorer()
    shown = _pixels(ex.image.value)
    assert shown.shape[1::-1] == tuple(ex.figure.canvas.get_width_height())
    displayed = _pixels(ex.figure._repr_png_())          # what the figure displays as: the same picture
    assert displayed.shape == shown.shape and (np.abs(displayed - shown).sum(axis=2) > 60).mean() < 0.01
    cmap = matplotlib.colormaps["viridis"]
    for i in (0, 3, 6):                                                  # first, middle, last trajectory
        colour = np.round(255 * np.array(to_rgb(cmap(i / 6))))
        assert (np.abs(shown - colour).sum(axis=2) < 30).sum() > 100, i


def test_it_draws_the_lines_and_the_set_of_the_sliders():
    """After slider moves the figure holds the free-motion lines of the new range and start (eq. (14))."""
    ex = FreeMotionExplorer()
    ex.set(D_range=(10.0, 60.0), x0=-0.5, v0=12.5)
    lines = [ln for ln in ex.figure.axes[0].lines if len(ln.get_xdata()) > 2]
    assert len(lines) == 7
    x0, v0 = -0.5, 12.5
    rest = sorted(x0 + v0 / D for D in np.linspace(10.0, 60.0, 7))
    assert sorted(ln.get_xdata()[-1] for ln in lines) == pytest.approx(rest)
    for ln in lines:                                          # a straight line of slope -D through the start
        x, v = ln.get_xdata(), ln.get_ydata()
        slope = (v[-1] - v[0]) / (x[-1] - x[0])
        assert v == pytest.approx(v0 + slope * (x - x0))
        assert v[-1] == pytest.approx(0.0, abs=1e-9)
    ex_line = next(ln for ln in ex.figure.axes[0].lines if "E_x" in (ln.get_label() or ""))
    assert list(ex_line.get_xdata()) == pytest.approx([x0 + v0 / 60.0, x0 + v0 / 10.0])


def test_moving_back_gives_the_image_of_a_new_explorer():
    """Blitted over cached backgrounds, an image depends on the sliders only: pixel for pixel."""
    ex = FreeMotionExplorer()
    for change in (dict(D_range=(1.0, 100.0)), dict(x0=-1.0), dict(v0=40.0), dict(D_range=(50.0, 50.0)),
                   dict(x0=-0.3), dict(v0=20.0), dict(D_range=(20.0, 35.0))):
        ex.set(**change)
    fresh = FreeMotionExplorer()
    assert np.array_equal(_pixels(ex.image.value), _pixels(fresh.image.value))
    other = FreeMotionExplorer(D_range=(2.0, 90.0), x0=-0.01, v0=0.5)   # the layout does not depend on the start
    other.set(D_range=(20.0, 35.0), x0=-0.3, v0=20.0)
    assert np.array_equal(_pixels(other.image.value), _pixels(fresh.image.value))
    ex.set(v0=10.0)
    assert not np.array_equal(_pixels(ex.image.value), _pixels(fresh.image.value))   # a change does show


def test_the_image_is_the_figure_drawn_in_full():
    """The blitted image (background + moving artists in z-order) is what a full draw of the figure gives."""
    ex = FreeMotionExplorer()
    for change in (dict(D_range=(10.0, 60.0)), dict(x0=-0.75), dict(v0=3.5)):
        ex.set(**change)
        ex.figure.canvas.draw()
        full = np.asarray(ex.figure.canvas.buffer_rgba())[..., :3].astype(int)
        assert np.array_equal(_pixels(ex.image.value), full), change


def test_it_shows_what_plot_free_motion_draws():
    """Lines, E_x and legend labels after moves equal those of a fresh Fig. 1 at the same setting."""
    from matplotlib.figure import Figure

    from workbook.partI import DampedMass
    from workbook.viz.figures.figs_partI import plot_free_motion
    ex = FreeMotionExplorer()
    for D_range, x0, v0 in (((10.0, 60.0), -0.5, 12.5), ((50.5, 55.0), -0.01, 0.5), ((1.0, 1.0), -1.0, 40.0)):
        ex.set(D_range=D_range, x0=x0, v0=v0)
        ax = Figure().add_subplot()
        plot_free_motion(DampedMass(D_range[0], *D_range), [x0, v0], ax=ax)
        mine = ex.figure.axes[0]
        assert len(mine.lines) == len(ax.lines)
        for a, b in zip(mine.lines, ax.lines):
            assert a.get_label() == b.get_label()
            assert a.get_color() == b.get_color()
            for u, w in ((a.get_xdata(), b.get_xdata()), (a.get_ydata(), b.get_ydata())):
                assert np.asarray(u, float) == pytest.approx(np.asarray(w, float), rel=1e-12, abs=1e-12)
        assert [t.get_text() for t in mine.get_legend().get_texts()] == \
            [t.get_text() for t in ax.get_legend().get_texts()]


def test_every_keyboard_step_changes_the_image():
    """One step of any slider, also where the axes span most (x: 41 m, a step 0.01 m), changes the image."""
    ex = FreeMotionExplorer()
    starts = (dict(D_range=(1.0, 1.0), x0=-1.0, v0=40.0), dict(D_range=(99.5, 100.0), x0=-0.02, v0=0.5),
              dict(D_range=(1.0, 100.0), x0=-0.5, v0=39.5), dict(D_range=(20.0, 35.0), x0=-0.3, v0=20.0))
    for start in starts:
        for name, slider in ex.sliders.items():
            ends = [(start[name][0] + d, start[name][1]) for d in (-slider.step, slider.step)] + \
                   [(start[name][0], start[name][1] + d) for d in (-slider.step, slider.step)] \
                if name == "D_range" else [start[name] - slider.step, start[name] + slider.step]
            for end in ends:
                vals = end if name == "D_range" else (end,)
                if not all(slider.min <= v <= slider.max for v in vals) or (name == "D_range" and end[0] > end[1]):
                    continue
                ex.set(**start)
                before = _pixels(ex.image.value)
                ex.set(**{name: end})
                assert not np.array_equal(_pixels(ex.image.value), before), (start, name, end)


def test_text_is_at_least_10_px_as_shown():
    """Every text's height as shown: pt * dpi / 72 * shown width / figure width (px), also with the widest labels."""
    from workbook.viz.figures.legibility import check_figure
    ex = FreeMotionExplorer()
    fig = ex.figure
    shown_width = float(ex.image.layout.width.removesuffix("px"))
    scale = fig.dpi / 72 * shown_width / fig.canvas.get_width_height()[0]
    ax = fig.axes[0]
    texts = ([ax.xaxis.label, ax.yaxis.label] + ax.get_xticklabels() + ax.get_yticklabels()
             + ax.get_legend().get_texts())
    texts = [t for t in texts if t.get_visible() and t.get_text()]
    assert len(texts) > 10
    smallest = min(t.get_fontsize() * scale for t in texts)
    assert smallest >= 10, f"smallest text {smallest:.1f} px as shown"
    for setting in (dict(), dict(D_range=(50.5, 99.5), x0=-0.01, v0=0.5), dict(D_range=(1.0, 1.5), x0=-1.0, v0=40.0)):
        ex.set(**setting)
        assert check_figure(fig, display_width_px=shown_width) == [], setting
        renderer = fig.canvas.get_renderer()
        for box in (ax.get_legend().get_window_extent(renderer), ax.get_tightbbox(renderer)):
            assert 0 <= box.x0 and box.x1 <= fig.bbox.x1 and 0 <= box.y0 and box.y1 <= fig.bbox.y1, setting


def test_sliders_update_on_release_and_hold_the_exercise_answer():
    """Exercise 1.1: free motion from (-0.3 m, 20 m/s) stops at 0 for D = 20 / 0.3: on the D slider."""
    ex = FreeMotionExplorer()
    assert all(not s.continuous_update for s in ex.sliders.values())
    d = ex.sliders["D_range"]
    assert d.min <= 20.0 / 0.3 <= d.max
    assert ex.widget.children[-1] is ex.image


def test_values_off_a_slider_are_refused_not_clamped():
    with pytest.raises(ParameterError, match=r"D_range must lie on its slider, in \[1, 100\]"):
        FreeMotionExplorer(D_range=(0.5, 35.0))
    with pytest.raises(ParameterError, match=r"x0 must lie on its slider, in \[-1, -0.01\]"):
        FreeMotionExplorer(x0=0.2)
    ex = FreeMotionExplorer()
    before = ex.image.value
    for bad, needle in ((dict(v0=45.0), r"v0 must lie on its slider, in \[0.5, 40\]"),
                        (dict(v0=float("nan")), "v0 must be a finite number"),
                        (dict(D_range=(30.0, 20.0)), "D_min <= D_max"),
                        (dict(x0=-0.5, gamma=1.0), "parameters must be among"),
                        (dict(x0=-0.5, v0=99.0), "v0 must lie on its slider")):
        with pytest.raises(ParameterError, match=needle):
            ex.set(**bad)
    assert ex.sliders["x0"].value == -0.3 and ex.image.value == before     # nothing moved


def test_it_displays_its_widget(monkeypatch):
    import IPython.display
    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda obj: shown.append(obj))
    ex = FreeMotionExplorer()
    ex._ipython_display_()
    assert shown == [ex.widget]
    assert "workbook-explorer-free-motion" in ex.widget._dom_classes
