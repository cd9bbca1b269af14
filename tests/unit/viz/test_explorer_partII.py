"""The Part II explorer (notebook 13) and its 3-D scene: what is drawn agrees with the simulation.

Expected values are computed here from the simulation itself (its modes on a
fine grid, a fresh full draw of the figure, the legibility checker), never
copied from an output.
"""
import io

import numpy as np
import pytest
from PIL import Image


def _png_pixels(png) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


@pytest.fixture(scope="module")
def partII():
    from workbook.viz import PartIIExplorer
    return PartIIExplorer()


def _bands(ax):
    """The stuck bands drawn in ``ax``: sorted ``(start, end)`` of the paths of its one band collection."""
    coll = [c for c in ax.collections if c.get_gid() == "stuck"]
    assert len(coll) == 1
    return sorted((float(p.vertices[:, 0].min()), float(p.vertices[:, 0].max())) for p in coll[0].get_paths())


def test_partII_stuck_bands_and_info_line_agree(partII):
    """Bands where the simulation's mode is "stuck" on a fine grid, counted as the info line counts them."""
    from workbook.partII.exact.friction import STICK
    ex = partII
    import re
    for k_err, f_err in ((0.0, 0.0), (0.0, 20.0), (30.0, 10.0)):     # the last: a band across t_f
        ex.controls["k_err"].value, ex.controls["f_err"].value = k_err, f_err
        sim, t_f = ex.verification.sim, ex.verification.t_f
        t = np.linspace(0.0, sim.t_final, 40001)
        stuck = np.asarray(sim.mode_at(t)) == STICK
        near_edge = np.zeros_like(stuck)
        for ax in ex.figure.axes[1:]:                       # the response and the twist panels
            spans = _bands(ax)
            inside = np.zeros_like(stuck)
            for a, b in spans:
                inside |= (t >= a) & (t <= b)
                near_edge |= (np.abs(t - a) < 3 * t[1]) | (np.abs(t - b) < 3 * t[1])
            assert np.array_equal(inside[~near_edge], stuck[~near_edge])
        assert f"mass 1 stuck (blue bands): {len(spans)} " in ex.status.value
        n_before = sum(1 for a, _ in spans if a < t_f)
        assert f"({n_before} before t_f" in ex.status.value
        # time stuck before t_f, from the grid (the line rounds to 1 ms)
        shown = float(re.search(r"before t_f, (\d+) ms before t_f", ex.status.value).group(1))
        assert abs(shown - 1e3 * t_f * stuck[t < t_f].mean()) <= 1.0
        held = re.search(r"held from t = ([\d.]+) s to the end", ex.status.value)
        assert (held is not None) == bool(stuck[-1])              # stuck at the end of the simulation
        if held:
            start = t[len(t) - np.argmin(stuck[::-1])]            # first point of the last stuck run
            assert abs(float(held.group(1)) - start) <= 1e-3
        # the widget's image shows them: band colour (region at alpha 0.5 on white) mid-band, mid-height
        from matplotlib.colors import to_rgb
        from workbook.viz.figures.style import COLORS
        band_rgb = 255 * (0.5 * np.array(to_rgb(COLORS["region"])) + 0.5)
        img = _png_pixels(ex.image.value)
        ax = ex.figure.axes[1]
        for a, b in spans:
            x, y = ax.transData.transform(((a + b) / 2, 0.0))
            _, y = ax.transAxes.transform((0.0, 0.93))      # near the top: above the curves
            assert np.abs(img[int(img.shape[0] - y), int(x)] - band_rgb).max() <= 3
    assert len(ex.stuck) >= 1     # at least the final rest, held by friction
    ex.controls["k_err"].value, ex.controls["f_err"].value = 0.0, 0.0


def test_partII_blitted_image_matches_a_fresh_draw(partII):
    """The widget's image (pasted background + moving artists) is what a full draw of the figure gives."""
    ex = partII
    for name, value in (("k_err", 25.0), ("f_err", -30.0), ("k_err", -30.0), ("f_err", 0.0), ("k_err", 0.0)):
        ex.controls[name].value = value
        widget = _png_pixels(ex.image.value)
        assert np.array_equal(widget, _png_pixels(ex.figure._repr_png_()))
        buf = io.BytesIO()
        ex.figure.savefig(buf, format="png", dpi=ex.figure.dpi)    # what an inline display draws
        assert np.array_equal(widget, _png_pixels(buf.getvalue()))


def _drawn_texts(fig) -> list:
    """The texts a draw shows: legend entries, titles, axis labels, tick labels inside the view."""
    texts = [t for leg in fig.legends for t in leg.get_texts()]
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            span = hi - lo
            texts += [tick.label1 for tick in axis.get_major_ticks()
                      if lo - 1e-9 * span <= tick.get_loc() <= hi + 1e-9 * span]
    return [t for t in texts if t.get_visible() and t.get_text().strip()]


def test_partII_figure_is_legible_as_shown(partII):
    """At the image's fixed width: no text under 10 px, no legend over data, every entry a handle, units."""
    from workbook.viz.figures.legibility import check_figure, smallest_text
    ex = partII
    fig = ex.figure
    shown = float(ex.image.layout.width.removesuffix("px"))
    assert shown == fig.get_figwidth() * fig.dpi                # the image is shown at its own size
    for k_err, f_err in ((0.0, 0.0), (-30.0, -30.0), (30.0, 30.0)):
        ex.controls["k_err"].value, ex.controls["f_err"].value = k_err, f_err
        assert check_figure(fig, display_width_px=shown) == []
        size, _ = smallest_text(fig, display_width_px=shown)
        assert size >= 10.0
        r = fig.canvas.get_renderer()
        texts = _drawn_texts(fig)
        boxes = [t.get_window_extent(r) for t in texts]
        for i, b in enumerate(boxes):                            # inside the figure, no two texts overlap
            assert fig.bbox.x0 <= b.x0 and b.x1 <= fig.bbox.x1 and fig.bbox.y0 <= b.y0 and b.y1 <= fig.bbox.y1
            for j in range(i):
                assert not b.overlaps(boxes[j]), (texts[i].get_text(), texts[j].get_text())
    for ax in fig.axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert label.endswith(")") and "(" in label           # a unit on every axis
    ex.controls["k_err"].value, ex.controls["f_err"].value = 0.0, 0.0


def test_partII_progress_shows_the_search_while_it_runs(partII, monkeypatch):
    """The status line says what is solved before the first LP and names each LP; the bar counts up."""
    import workbook.partII as p2
    ex = partII
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves
    seen, first = [], []
    real = p2.min_time

    def recording(*args, progress=None, **kw):
        first.append((ex.status.value, ex.progress.value, ex.progress.bar_style))

        def tick(line):
            for _ in range(12):      # pretend the search needs more solves than the estimate
                progress(line)
                seen.append((ex.progress.value, ex.progress.max, ex.status.value))
        return real(*args, progress=tick, **kw)

    monkeypatch.setattr(p2, "min_time", recording)
    ex.controls["design"].value = "robust"
    assert first == [("<b>solving the robust LP for T = 5 ms …</b>", 0, "info")]
    assert seen and all(v < m for v, m, _ in seen)                 # running: never shown as finished
    assert [v for v, _, _ in seen] == list(range(1, len(seen) + 1))   # counts up, one per LP
    assert all(f"LP {v}: N = " in s for v, _, s in seen)           # each LP named in the status line
    assert seen[-1][0] > ex.PROGRESS_ESTIMATE                      # the estimate was exceeded
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves and ex.progress.bar_style == "success"
    assert ex.profile.design == "robust" and ex.figure.axes[0].get_title() == "robust profile, T = 5 ms"
    ex.controls["design"].value = "nominal"                        # cached: full at once
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves


def test_partII_no_profile_leaves_an_empty_figure():
    """A search that finds no profile within its budget shows none: no curves, no bands, the title says so."""
    from workbook.viz import PartIIExplorer
    ex = PartIIExplorer(budget=1e-9)
    assert ex.profile is None and ex.verification is None and ex.stuck == []
    fig = ex.figure
    assert all(len(line.get_xdata()) == 0 for ax in fig.axes for line in ax.lines if line.get_gid() != "tf")
    assert all(not line.get_visible() for ax in fig.axes for line in ax.lines if line.get_gid() == "tf")
    assert all(_bands(ax) == [] for ax in fig.axes[1:])
    assert fig.axes[0].get_title() == "nominal, T = 5 ms: no profile"
    assert np.array_equal(_png_pixels(ex.image.value), _png_pixels(fig._repr_png_()))


def _colors(obj):
    """Every ``color`` value inside a lowered meshcat command."""
    if isinstance(obj, dict):
        return [v for k, v in obj.items() if k == "color"] + [c for v in obj.values() for c in _colors(v)]
    if isinstance(obj, (list, tuple)):
        return [c for v in obj for c in _colors(v)]
    return []


def test_partII_scene_brake_colour_means_only_stuck():
    """The lit brake is drawn in its own colour: far (CIELAB >= 20, every kind of vision) from the rest."""
    from workbook.partII import load_two_mass, simulate_stickslip
    from workbook.viz.figures.style import palette_distance
    from workbook.viz.scenes.geometry import LANE_COLORS, hex_color
    from workbook.viz.scenes.scene_partII import PARTII_SCENE_COLORS, partII_scene
    brake = PARTII_SCENE_COLORS["brake lit (mass 1 stuck)"]
    others = {k: v for k, v in PARTII_SCENE_COLORS.items() if v != brake}
    others.update({f"disk 1, lane {i}": c for i, c in enumerate(LANE_COLORS)})
    assert len(others) == len(PARTII_SCENE_COLORS) - 1 + len(LANE_COLORS)
    for role, colour in others.items():
        for kind, (dist, _, _) in palette_distance({"brake": brake, role: colour}).items():
            assert dist >= 20, (role, kind, dist)
    # the scene draws the lit brake in that colour, and nothing else in it
    p = load_two_mass()
    sims = [simulate_stickslip(p.plant(), np.full(40, 0.9 * p.Umax) * s, p.T, t_final=0.4) for s in (1.0, 0.5)]
    clip = partII_scene(sims, fps=5, slowdown=1.0)
    lit = [c for path, _, low in clip.recorder.commands for c in _colors(low) if path[-2:] == ("brake", "lit")]
    rest = [c for path, _, low in clip.recorder.commands for c in _colors(low) if path[-2:] != ("brake", "lit")]
    assert lit and set(lit) == {hex_color(brake)} and hex_color(brake) not in rest
