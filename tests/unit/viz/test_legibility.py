"""The legibility check: figures built to break one rule are caught, a clean one passes.

Every expected size is computed here from the display model (the PNG's width
as IPython writes it, the style's display width), not copied from an output.
"""
from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from workbook.core.errors import ParameterError  # noqa: E402
from workbook.viz.figures.legibility import LIMITS, check_figure, smallest_text  # noqa: E402


def _png_width(fig) -> int:
    """Width (px) of the inline PNG: what IPython's inline backend writes (tight box, figure dpi)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi, bbox_inches="tight")
    return Image.open(io.BytesIO(buf.getvalue())).size[0]


def _clean(size: float = 10.0):
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
    x = np.linspace(0, 1, 50)
    ax.plot(x, x ** 2, label="x squared")
    ax.set_xlabel("x (m)", fontsize=size)
    ax.set_ylabel("y (m²)", fontsize=size)
    ax.tick_params(labelsize=size)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=size)
    return fig, ax


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_a_clean_figure_passes_every_style():
    fig, _ = _clean()
    assert check_figure(fig) == []
    slide_pt = LIMITS["slides"].min_text * 10 * 72 / LIMITS["slides"].width     # the limit on a 10 in page
    fig, _ = _clean(1.05 * slide_pt)
    fig.set_size_inches(10, 5.625)
    fig.set_layout_engine("constrained")                  # as the export lays out a slide: legend on the page
    assert check_figure(fig, "slides") == []
    fig, _ = _clean(0.95 * slide_pt)
    fig.set_size_inches(10, 5.625)
    fig.set_layout_engine("constrained")
    assert len(check_figure(fig, "slides")) == 5          # x and y labels, x and y tick labels, legend


def test_a_six_point_tick_label_is_caught_at_its_shown_size():
    fig, ax = _clean()
    ax.tick_params(axis="x", labelsize=6)
    expected = 6 * fig.dpi / 72 * min(1.0, LIMITS["notebook"].width / _png_width(fig))
    size, what = smallest_text(fig)
    assert size == pytest.approx(expected, rel=0.02)
    assert what.startswith("x tick label")
    problems = check_figure(fig)
    assert len(problems) == 1 and problems[0].startswith("x tick label") and f"{expected:.1f} px" in problems[0]


def test_a_figure_wider_than_the_output_area_is_scaled_down():
    fig, ax = plt.subplots(figsize=(14, 3), dpi=100)
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("time t (s)")
    width = _png_width(fig)
    assert width > LIMITS["notebook"].width
    expected = 10 * fig.dpi / 72 * LIMITS["notebook"].width / width      # tick labels: rcParams 10 pt
    assert smallest_text(fig)[0] == pytest.approx(expected, rel=0.02)
    assert smallest_text(fig, display_width_px=500)[0] == pytest.approx(expected * 500 / 1000, rel=0.02)
    assert any("minimum 10 px" in p for p in check_figure(fig, display_width_px=500))


def test_paper_sizes_are_points_and_slides_are_the_projected_page():
    fig, ax = _clean()
    ax.tick_params(labelsize=5)
    fig.set_size_inches(2.5, 2.0)
    printed = _png_width(fig) / fig.dpi * 72                                  # pt, legend right of the axes
    expected = 5.0 * min(1.0, LIMITS["paper"].width / printed)               # a wider export fills the column
    assert smallest_text(fig, "paper")[0] == pytest.approx(expected, rel=0.02)
    assert any(f"{expected:.2g} pt as shown (minimum 6 pt)" in p for p in check_figure(fig, "paper"))
    fig.set_size_inches(10.0, 5.625)
    expected = 5 * LIMITS["slides"].width / (10.0 * 72)                        # 10 in page at 1280 px
    assert smallest_text(fig, "slides")[0] == pytest.approx(expected)


def test_tick_labels_outside_the_view_are_not_counted():
    fig, ax = _clean()
    ax.set_xlim(0, 1)
    ax.set_xticks([0.0, 0.5, 1.0, 3.0], ["zero", "half", "one", "three"])
    ax.set_xlim(0, 1)
    texts = [p for p in check_figure(fig, display_width_px=150)]
    assert texts and not any("three" in p for p in texts) and any("half" in p for p in texts)


@pytest.mark.parametrize("covers", [True, False])
def test_a_legend_over_a_line_is_caught(covers):
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
    x = np.linspace(0, 1, 11)
    ax.plot(x, x, label="diagonal")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(loc="center" if covers else "upper left", fontsize=10)
    fig.canvas.draw()
    box = ax.get_legend().get_window_extent()
    # independent expectation: does the diagonal (display coordinates) cross the legend's box?
    s = np.linspace(0, 1, 10001)
    pts = ax.transData.transform(np.column_stack([s, s]))
    crosses = bool(((pts[:, 0] > box.x0 + 1) & (pts[:, 0] < box.x1 - 1)
                    & (pts[:, 1] > box.y0 + 1) & (pts[:, 1] < box.y1 - 1)).any())
    assert crosses is covers
    hits = [p for p in check_figure(fig) if "covers data" in p and "'diagonal'" in p]
    assert bool(hits) is crosses


def test_a_legend_over_a_filled_band_or_a_reference_line_is_not_an_overlap():
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
    ax.plot([0, 0.1], [0, 0.1], label="short line")
    ax.axvspan(0.3, 0.7, alpha=0.3, label="band")
    ax.axhline(0.5, color="k", label="reference")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(loc="center", fontsize=10)
    assert check_figure(fig) == []


@pytest.mark.parametrize("style", ["notebook", "slides"])
def test_an_invisible_marker_handle_is_caught(style):
    fig, ax = plt.subplots(figsize=(10, 5.625), dpi=100)
    limit = LIMITS[style].min_marker
    px_per_pt = (fig.dpi / 72) if style == "notebook" else LIMITS[style].width / (10 * 72)
    if style == "notebook":
        px_per_pt *= min(1.0, LIMITS["notebook"].width / _png_width(fig))
    tiny, fine = 0.8 * limit / px_per_pt, 1.25 * limit / px_per_pt       # marker sizes (pt) around the limit
    ax.plot([0.1], [0.9], "o", ms=tiny, label="tiny marker")
    ax.plot([0.2], [0.9], "o", ms=fine, label="fine marker")
    ax.plot([0.3], [0.9], "-", lw=2, alpha=0.0, label="transparent line")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    for t in ax.get_xticklabels() + ax.get_yticklabels():
        t.set_fontsize(20)
    ax.tick_params(labelsize=20)
    ax.legend(loc="lower right", fontsize=20)
    problems = check_figure(fig, style)
    assert any("'tiny marker' has no visible handle" in p for p in problems)
    assert any("'transparent line' has no visible handle" in p for p in problems)
    assert not any("fine marker" in p for p in problems), problems


def test_an_inset_over_data_is_caught_and_one_over_an_empty_corner_is_not():
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
    x = np.linspace(0, 1, 200)
    ax.plot(x, 0.2 + 0.1 * np.sin(6 * x), label="curve")                # stays in y in [0.1, 0.3]
    ax.set_ylim(0, 1)
    over = ax.inset_axes([0.1, 0.05, 0.3, 0.3])
    over.plot([0, 1], [0, 1])
    over.tick_params(labelsize=10)
    assert any(p.startswith("inset") and "covers data" in p and "'curve'" in p for p in check_figure(fig))
    over.remove()
    free = ax.inset_axes([0.55, 0.6, 0.3, 0.3])                          # above the curve, labels too
    free.plot([0, 1], [0, 1])
    free.tick_params(labelsize=10)
    assert not any("covers" in p for p in check_figure(fig))


def test_bad_arguments_name_the_parameter():
    fig, _ = _clean()
    with pytest.raises(ParameterError, match="style must be one of"):
        check_figure(fig, "poster")
    with pytest.raises(ParameterError, match=r"display_width_px must be a number in \[10, 10000\]"):
        smallest_text(fig, display_width_px=0)


def test_a_text_cut_by_the_slide_edge_is_caught():
    fig, _ = _clean(20)
    fig.set_size_inches(10, 5.625)
    note = fig.text(0.9, 0.02, "a note that runs off the page", fontsize=20)
    for x in (0.9, 0.05):
        note.set_x(x)
        fig.canvas.draw()
        cut = bool(note.get_window_extent().x1 > fig.bbox.x1)           # independent: past the page's right edge
        assert any("'a note that runs off the page'" in p and "cut by the edge of the page" in p
                   for p in check_figure(fig, "slides")) is cut
    assert cut is False


def _overlap(a, b) -> tuple[float, float]:
    """Width and height (px) of the intersection of two drawn texts' boxes (negative: a gap)."""
    ea, eb = a.get_window_extent(), b.get_window_extent()
    return min(ea.x1, eb.x1) - max(ea.x0, eb.x0), min(ea.y1, eb.y1) - max(ea.y0, eb.y0)


def _stacked(gap: float):
    """Two panels on a 500 px square figure, ``gap`` px between them."""
    fig = plt.figure(figsize=(5, 5), dpi=100)
    top = fig.add_axes((0.15, 0.55, 0.8, 0.35))
    low = fig.add_axes((0.15, 0.1, 0.8, 0.45 - gap / 500))
    for ax in (top, low):
        ax.plot([0, 1], [0, 1])
        ax.tick_params(labelsize=10)
    top.set_xlabel("time (s)", fontsize=10)
    low.set_title("lower panel", fontsize=10)
    fig.canvas.draw()
    return fig, top, low


def test_an_x_label_over_the_title_of_the_panel_below_is_caught_and_a_spaced_one_is_not():
    fig, top, low = _stacked(40)                          # room for the tick labels and x label, not the title
    w, h = _overlap(top.xaxis.label, low.title)
    assert w > 1 and h > 1                                # independent: the two boxes intersect
    problems = [p for p in check_figure(fig) if "overlaps" in p]
    assert any("x-axis label 'time (s)'" in p and "title 'lower panel'" in p for p in problems), problems
    plt.close(fig)
    fig, top, low = _stacked(100)
    assert _overlap(top.xaxis.label, low.title)[1] < 0    # independent: a vertical gap between them
    assert check_figure(fig) == []


def test_long_titles_of_side_by_side_panels_running_into_each_other_are_caught():
    fig, (left, right) = plt.subplots(1, 2, figsize=(5, 3), dpi=100)
    for ax, name in ((left, "left"), (right, "right")):
        ax.plot([0, 1], [0, 1])
        ax.tick_params(labelsize=10)
        ax.set_title(f"a rather long title of the {name} panel", fontsize=10)
    fig.canvas.draw()
    w, h = _overlap(left.title, right.title)
    assert w > 1 and h > 1
    problems = [p for p in check_figure(fig) if "overlaps" in p]
    assert len(problems) == 1 and "'a rather long title of the lef" in problems[0] \
        and "'a rather long title of the rig" in problems[0], problems
    left.set_title("left", fontsize=10)
    right.set_title("right", fontsize=10)
    assert check_figure(fig) == []


def test_texts_of_twin_axes_are_not_collisions():
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
    twin = ax.twinx()
    ax.plot([0, 1], [0, 1])
    twin.plot([0, 1], [1, 0], color="C1")
    for a, name in ((ax, "position"), (twin, "speed")):
        a.tick_params(labelsize=10)
        a.set_title(f"{name} over time", fontsize=10)         # both titles at the same place
    fig.canvas.draw()
    w, h = _overlap(ax.title, twin.title)
    assert w > 1 and h > 1                                # they do overlap, but on one panel
    assert not any("overlaps" in p for p in check_figure(fig))
