"""Widget explorers, headless: the blitted image equals a fresh full draw; bad input."""
import io
import math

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
    """Moving a slider back pastes the background kept for those limits (and the kept region
    and run): the image is the same as that of an explorer that keeps none and draws every time."""
    ex, ref = PartIExplorer(), PartIExplorer()
    ref.BACKGROUNDS_KEPT = ref.REGIONS_KEPT = ref.RUNS_KEPT = 0
    path = [dict(beta=70.0), dict(beta=20.0), dict(beta=70.0), dict(beta=20.0),  # every panel rescaled
            dict(D=(15.0, 40.0)), dict(beta=70.0), dict(D=(20.0, 35.0)),          # another region, and back
            dict(kind="sampled"), dict(beta=20.0), dict(kind="exact"), dict(kind="sampled")]   # kept runs
    for change in path:
        ex.set(**change)
        ref.set(**change)
        assert np.array_equal(_pixels(ex), _pixels(ref)), change
    assert len(ex._base_cache) < len(path) and not ref._base_cache   # some moves were pastes
    assert len(ex._region_cache) == 2 and not ref._region_cache and not ref._runs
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


def test_partI_blitted_image_matches_a_fresh_draw_sampled_and_kept_regions():
    """The new paths: kept runs and region pixels pasted, sampled runs, dead band and threshold moves."""
    ex = PartIExplorer()
    for change in (dict(D=(10.0, 60.0)), dict(kind="sampled"), dict(v_stop=0.01), dict(D=(20.0, 35.0)),
                   dict(x_deadband=1e-2), dict(beta=60.0), dict(D=(10.0, 60.0)), dict(kind="exact"),
                   dict(D=(20.0, 35.0)), dict(kind="sampled"), dict(beta=20.0), dict(x_deadband=1e-4)):
        ex.set(**change)
    fresh = PartIExplorer(v_stop=0.01, kind="sampled")
    assert np.array_equal(_pixels(ex), _pixels(fresh))


def _default(name):
    """The explorer's default value of a slider, from its signature."""
    import inspect
    p = inspect.signature(PartIExplorer).parameters
    return {"alpha": p["alpha"].default, "beta": p["beta"].default, "D": tuple(p["D_range"].default),
            "x": p["x0"].default[0], "v": p["x0"].default[1], "v_stop": p["v_stop"].default,
            "x_deadband": p["x_deadband"].default, "kind": p["kind"].default}[name]


def _slider_steps(ex):
    """One keyboard step of every control from its current value, both ways (each end of the D range)."""
    steps = []
    for name, s in ex.sliders.items():
        if name == "kind":
            steps += [("kind", v) for v in s.options if v != s.value]
        elif name == "D":
            lo, hi = s.value
            steps += [("D", (lo - s.step, hi)), ("D", (lo + s.step, hi)), ("D", (lo, hi - s.step)),
                      ("D", (lo, hi + s.step))]
        elif hasattr(s, "base"):         # a log slider steps its exponent
            e = math.log10(s.value)
            steps += [(name, 10 ** round(e + d, 6)) for d in (-s.step, s.step)]
        else:
            steps += [(name, round(s.value + d, 6)) for d in (-s.step, s.step)]
    return steps


def test_partI_every_control_step_changes_the_image():
    """A single step of any slider (its ``step``) changes the PNG: a control never moves invisibly.

    The dead band and the threshold are drawn (shaded band of the log panel,
    values in the panel titles), so their steps show even where the
    trajectory does not change. Moving back gives the default image again.
    """
    ex = PartIExplorer()
    default = ex.image.value
    steps = _slider_steps(ex)
    assert {name for name, _ in steps} == set(ex.sliders)
    for name, value in steps:
        ex.set(**{name: value})
        assert ex.image.value != default, f"one step of {name} to {value} left the image unchanged"
        ex.set(**{name: _default(name)})
        assert ex.image.value == default, f"{name} moved back: the image differs from the default's"


def _assigned_terminations():
    """Every termination word the simulators' sources assign or default to (read from the code)."""
    import re
    from pathlib import Path

    import workbook
    root = Path(workbook.__file__).parent
    words = set()
    for rel in ("partI/ideal.py", "partI/controller.py", "core/sampled.py"):
        src = (root / rel).read_text(encoding="utf-8")
        words |= set(re.findall(r"termination\s*(?::\s*str\s*)?=\s*\"(\w+)\"", src))
        words |= set(re.findall(r"\"termination\",\s*\"(\w+)\"", src))
    return words


def test_partI_every_termination_word_is_explained():
    """Every word the simulators can return has a plain-words explanation, shown next to it in the info line."""
    from workbook.partI import ImpulseLaw, example_run, simulate_ideal, sinusoidal_damping
    from workbook.partI.ideal import TERMINATIONS
    from workbook.viz.explorers.explorer_partI import termination_text
    words = _assigned_terminations()
    assert {"t_final", "settled", "stalled", "max_impulses"} <= words
    assert words == set(TERMINATIONS) and all(len(TERMINATIONS[w]) > 40 for w in words)
    ex = PartIExplorer()
    seen = {}
    for change in (dict(), dict(x_deadband=1e-2), dict(kind="sampled")):
        ex.set(**change)
        word = ex.result.termination
        seen[word] = ex.info.value
        assert f"termination:</b> {word}: {TERMINATIONS[word]}" in ex.info.value
    assert set(seen) == {"stalled", "settled", "t_final"}          # the default design stalls
    last = example_run(0.9, 20.0, 20.0, 35.0, (-0.3, 20.0), 0.05, 1e-4).events[-1]
    assert last.control == "ii" and abs(last.v_after) <= 0.05       # what "stalled" says happened
    assert f"x = {last.x:.2e} m" in seen["stalled"] and f"|ẋ| = {abs(last.v_after):.1e} m/s" in seen["stalled"]
    capped = simulate_ideal(sinusoidal_damping(20.0, 35.0, 1.0), ImpulseLaw(0.9, 20.0, 0.05, max_impulses=3),
                            (-0.3, 20.0), 1.0)
    assert capped.termination == "max_impulses"
    assert termination_text(capped, 0.05, 0.0).startswith(f"max_impulses: {TERMINATIONS['max_impulses']}")


@pytest.mark.slow
def test_partI_image_is_legible_as_shown():
    """Every text >= 10 px at the image's displayed width, no legend over data, every handle visible.

    Checked with :func:`workbook.viz.figures.legibility.check_figure` and,
    independently, from the font sizes: ``pt * dpi / 72 * shown / figure width``.
    """
    import matplotlib.text
    from workbook.viz.figures.legibility import check_figure
    ex = PartIExplorer()
    assert ex.image.layout.width == f"{ex.WIDTH_PX}px"
    for change in (dict(), dict(beta=80.0, D=(30.0, 30.0)), dict(D=(5.0, 60.0), beta=70.0),
                   dict(D=(1.0, 80.0), beta=1.0), dict(kind="sampled", x=0.9, v=-30.0)):
        ex.set(**change)
        assert check_figure(ex.figure, display_width_px=ex.WIDTH_PX) == [], change
        fig = ex.figure
        scale = fig.dpi / 72 * ex.WIDTH_PX / fig.bbox.width
        sizes = [t.get_fontsize() * scale for t in fig.findobj(matplotlib.text.Text)
                 if t.get_visible() and t.get_text().strip()]
        assert min(sizes) >= 10.0, change
    ex.set(alpha=0.6)                       # checking drew the figure: the blitted update still is a full draw
    assert np.array_equal(_png_pixels(ex.figure._repr_png_()), _pixels(ex)[..., :3])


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
