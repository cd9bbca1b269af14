"""The live view of a bench run: drawn before the first sample, follows the run, stays legible."""
from __future__ import annotations

import numpy as np
import pytest

from workbook.core.errors import ParameterError
from workbook.lab import ProfilePlayback, run, two_mass_bench
from workbook.viz.explorers.lab_monitor import LiveRunView
from workbook.viz.figures.legibility import check_figure

PNG = b"\x89PNG\r\n\x1a\n"


def _png_pixels(data: bytes) -> np.ndarray:
    import io

    import matplotlib.image as mpimg
    return mpimg.imread(io.BytesIO(data))


@pytest.fixture(scope="module")
def design():
    from workbook.partII import load_two_mass, min_time
    p = load_two_mass()
    return p, min_time(p, T=0.005)


def test_drawn_on_first_display_then_follows_the_run(design):
    p, d = design
    view = LiveRunView(duration=1.2, ylim=(-0.1, 1.2), ulim=(-0.0002, 1.05 * p.Umax))
    first = view.image.value
    assert first[:8] == PNG and np.ptp(_png_pixels(first)) > 0          # axes and labels, before any sample
    lab = run(two_mass_bench(p), ProfilePlayback(d.u, d.T, tail=0.3), d.T, 1.2, monitor=view, monitor_every=0.0)
    assert view.draws >= 1 and view.full_draws == 0                     # fixed limits: only the curves redrawn
    assert np.array_equal(view.data_shown, lab.y)                        # the last plot is the whole run
    assert view.progress.value == 1.0 and lab.stop_reason in view.status.value
    assert view.image.value != first
    assert check_figure(view.fig, display_width_px=640) == []


def test_limits_that_follow_the_data_and_bad_limits(design):
    p, d = design
    view = LiveRunView()
    lab = run(two_mass_bench(p), ProfilePlayback(d.u, d.T), d.T, 0.5, monitor=view, monitor_every=0.0)
    lo, hi = view.ax_y.get_ylim()
    assert lo <= lab.y.min() and lab.y.max() <= hi and view.full_draws >= 1
    with pytest.raises(ParameterError, match="ylim"):
        LiveRunView(ylim=(1.0, 0.0))
    with pytest.raises(ParameterError, match="not both"):
        LiveRunView(duration=1.0, window=0.5)
