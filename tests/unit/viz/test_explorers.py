"""Widget explorers, headless: the blitted image equals a fresh full draw; bad input."""
import io

import numpy as np
import pytest
from PIL import Image

from workbook.viz import PartIExplorer
from workbook.viz.explorers.limits import sticky_limits as _sticky_limits


def _pixels(explorer):
    return np.asarray(Image.open(io.BytesIO(explorer.image.value))).astype(int)


def test_partI_blitted_image_matches_a_fresh_draw():
    """After many slider moves (limits, region, markers redrawn piecewise) the
    image is pixel-identical to that of a new explorer at the same settings."""
    ex = PartIExplorer()
    for change in (dict(x=-0.9), dict(v=-25.0), dict(D=(10.0, 60.0)), dict(beta=70.0),
                   dict(alpha=0.6), dict(x_deadband=1e-2), dict(x=-0.3), dict(v=20.0),
                   dict(D=(20.0, 35.0)), dict(beta=20.0), dict(alpha=0.9), dict(x_deadband=1e-4)):
        ex.set(**change)
    fresh = PartIExplorer()
    assert np.array_equal(_pixels(ex), _pixels(fresh))
    ex.set(alpha=0.6)
    assert not np.array_equal(_pixels(ex), _pixels(fresh))       # a change does show


@pytest.mark.slow
def test_partI_reused_backgrounds_match_drawing_anew():
    """Moving a slider back pastes the background kept for those limits: the image
    is the same as that of an explorer that keeps none and draws every time."""
    ex, ref = PartIExplorer(), PartIExplorer()
    ref.BACKGROUNDS_KEPT = 0
    path = [dict(beta=70.0), dict(beta=20.0), dict(beta=70.0), dict(beta=20.0),  # every panel rescaled
            dict(D=(15.0, 40.0)), dict(beta=70.0)]                              # another region
    for change in path:
        ex.set(**change)
        ref.set(**change)
        assert np.array_equal(_pixels(ex), _pixels(ref)), change
    assert len(ex._base_cache) < len(path) and not ref._base_cache   # some moves were pastes
    for x in np.linspace(-0.95, 0.95, 12):               # many limit settings: only the newest kept
        ex.set(x=float(round(x, 2)))
    assert len(ex._base_cache) == PartIExplorer.BACKGROUNDS_KEPT


def test_partI_impulse_count_follows_the_simulation():
    ex = PartIExplorer(alpha=0.6)
    n = ex.result.n_events
    assert f"impulses:</b> {n} " in ex.info.value


def test_sticky_limits_round_and_keep():
    lim = _sticky_limits([-0.31, 0.02])
    assert lim[0] <= -0.31 and lim[1] >= 0.02
    assert all(abs(v / 0.05 - round(v / 0.05)) < 1e-9 for v in lim)      # round values
    assert _sticky_limits([-0.2, 0.0], lim) == lim                        # still fits: kept
    assert _sticky_limits([-0.01, 0.01], lim) != lim                      # too small: new


def test_partI_explorer_bad_input():
    with pytest.raises(ValueError, match="alpha"):
        PartIExplorer(alpha=1.2)
    with pytest.raises(ValueError, match="D_range"):
        PartIExplorer(D_range=(30.0, 20.0))
    with pytest.raises(ValueError, match="parameters must be among"):
        PartIExplorer().set(gamma=1.0)


def _png_pixels(png) -> np.ndarray:
    if isinstance(png, str):          # IPython's formatters may give base64 text
        import base64
        png = base64.b64decode(png)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


@pytest.mark.slow
def test_partI_figure_displays_as_png_with_the_moving_artists():
    """``explorer.figure`` in a notebook: an image (not ``<Figure size ...>``), the same as the widget's.

    Checked with IPython's own display formatter, without the inline backend
    (no pyplot in the kernel: the figure's ``_repr_png_``) and with it (the
    inline backend registers a PNG printer for every ``Figure``, which makes
    a full draw: the moving artists must be in it).
    """
    from IPython.core.interactiveshell import InteractiveShell
    from IPython.core.pylabtools import select_figure_formats
    ex = PartIExplorer()
    ex.set(alpha=0.6)
    widget = _pixels(ex)[..., :3]
    assert np.array_equal(_png_pixels(ex.figure._repr_png_()), widget)
    buf = io.BytesIO()
    ex.figure.savefig(buf, format="png")                       # saved: the same picture
    saved = _png_pixels(buf.getvalue())                         # (text rasterised a little differently)
    assert saved.shape == widget.shape and (np.abs(saved - widget).sum(axis=2) > 60).mean() < 0.02
    shell = InteractiveShell.instance()
    try:
        data, _ = shell.display_formatter.format(ex.figure)
        assert np.array_equal(_png_pixels(data["image/png"]), widget)
        select_figure_formats(shell, {"png"})                   # what the inline backend does
        data, _ = shell.display_formatter.format(ex.figure)
        inline = _png_pixels(data["image/png"])                 # cropped to the tight bounding box
        assert abs(inline.shape[0] - widget.shape[0]) < 40 and abs(inline.shape[1] - widget.shape[1]) < 40
        from matplotlib.colors import to_rgb
        from workbook.viz.figures.style import COLORS
        trajectory = np.round(255 * np.array(to_rgb(COLORS["main"])))   # the moving lines' colour
        assert (np.abs(inline - trajectory).sum(axis=2) < 40).sum() > 500
    finally:
        InteractiveShell.clear_instance()
    # displaying or saving the figure leaves the blitted updates intact
    ex.set(alpha=0.9)
    assert np.array_equal(_pixels(ex), _pixels(PartIExplorer(alpha=0.9)))


@pytest.fixture(scope="module")
def partII():
    from workbook.viz import PartIIExplorer
    return PartIIExplorer()


def test_partII_stuck_bands_and_info_line_agree(partII):
    ex = partII
    for f_err in (0.0, 20.0):
        ex.controls["f_err"].value = f_err
        bands = [p for p in ex.figure.axes[1].patches if p.get_gid() == "stuck"]
        assert len(bands) == len(ex.stuck) == len(ex.verification.sim.stuck_intervals())
        assert f"mass 1 stuck (blue bands): {len(ex.stuck)} " in ex.status.value
        n_before = sum(1 for a, _ in ex.stuck if a < ex.verification.t_f)
        assert f"({n_before} before t_f" in ex.status.value
    assert len(ex.stuck) >= 1     # at least the final rest, held by friction, is a red band
    png = ex.figure._repr_png_()
    assert _png_pixels(png).shape[:2] == _png_pixels(ex.image.value).shape[:2]


def test_partII_progress_ends_full_after_a_redesign(partII, monkeypatch):
    """The bar counts the LP solves while a search runs and is full when it ends."""
    import workbook.partII as p2
    ex = partII
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves
    seen = []
    real = p2.min_time

    def recording(*args, progress=None, **kw):
        def tick(line):
            for _ in range(12):      # pretend the search needs more solves than the estimate
                progress(line)
                seen.append((ex.progress.value, ex.progress.max))
        return real(*args, progress=tick, **kw)

    monkeypatch.setattr(p2, "min_time", recording)
    ex.controls["design"].value = "robust"
    assert seen and all(v < m for v, m in seen)                 # running: never shown as finished
    assert [v for v, _ in seen] == sorted(v for v, _ in seen)   # counts up
    assert seen[-1][0] > ex.PROGRESS_ESTIMATE                   # the estimate was exceeded
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves and ex.progress.bar_style == "success"
    assert ex.profile.design == "robust"
    ex.controls["design"].value = "nominal"                     # cached: full at once
    assert ex.progress.value == ex.progress.max == ex.profile.n_solves


@pytest.mark.parametrize("exercise, answer, allowed", [
    ("1.1", 20.0 / 0.3, {"01", "1"}),
    ("3.1", True, {"03", "50", "0.65"}),
    ("3.2", None, {"03"}),
    ("4.2", 5, {"03", "2", "1"}),
    ("5.1", None, {"05", "0.6", "3"}),
])
def test_exercise_hints_point_without_giving_the_answer(exercise, answer, allowed, capsys):
    """A hint names a notebook and cell or equation; it holds no number beyond the exercise's own
    data (never the answer or an interval around it) and no code call with arguments."""
    import re

    from workbook.teaching.exercises.grading import EXERCISES   # importing the package registers every checker
    wrong = {"3.2": lambda r: 0.6, "3.1": not answer}.get(exercise, -1)
    v = EXERCISES[exercise].checker(wrong)
    assert not v and v.status == "wrong", v
    hint = v.message
    assert "notebook" in hint.lower()
    numbers = set(re.findall(r"\d+(?:\.\d+)?", hint))
    assert numbers <= allowed, f"hint {exercise} gives numbers {sorted(numbers - allowed)}: {hint}"
    if isinstance(answer, float):
        assert not any(abs(float(x) - answer) < 0.05 * abs(answer) for x in numbers)
    assert not re.search(r"\w\([^)]+\)", hint), f"hint {exercise} gives code: {hint}"


def test_values_off_a_slider_are_refused_not_clamped():
    """beta = 200 used to show 80 on its slider while 200 was simulated; alpha = 1.5 became 0.99."""
    import pytest
    from workbook.core.errors import ParameterError
    from workbook.viz import PartIExplorer
    with pytest.raises(ParameterError, match=r"beta must lie on its slider, in \[1, 80\]"):
        PartIExplorer(beta=200.0)
    e = PartIExplorer()
    with pytest.raises(ParameterError, match=r"alpha must lie on its slider, in \[0.51, 0.99\]"):
        e.set(alpha=1.5)
    assert e.sliders["alpha"].value == 0.9                 # unchanged


def test_explorer_and_its_exercises_use_one_model_error_scenario():
    """Exercise 13.x grades the picture the student sees: the explorer's plant is the checker's plant."""
    from workbook.partII import load_two_mass, perturbed_plant
    from workbook.viz import PartIIExplorer
    from workbook.teaching.exercises import partII_lp
    ex = PartIIExplorer()
    ex.controls["T"].value = 0.005
    ex.controls["k_err"].value = 20
    ex.controls["f_err"].value = 1
    ref = partII_lp._explorer_run("nominal", k_err=20, f_err=1)
    assert ex.verification.residual_after == ref.residual_after
    np.testing.assert_array_equal(ex.verification.final_error, ref.final_error)
    pl = perturbed_plant(load_two_mass(), k_err=0.2, f_err=0.01)
    assert pl.k == pytest.approx(1.2 * load_two_mass().k, rel=1e-15)
