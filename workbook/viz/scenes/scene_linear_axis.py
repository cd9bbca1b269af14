"""Part I case-study scene: the virtual linear axis with its backlash (meshcat)."""
from __future__ import annotations


import numpy as np

from .clips import REPEATS, Clip
from .geometry import (hex_color, translation, text_label, setup_view, scene_args, new_recording, visibility_keyframes, LANE_COLORS, TURN_Y_TO_X)
from ..figures.style import COLORS
from ...core.errors import ParameterError


def linear_axis_scene(results, labels=None, slowdown: float = 10.0, fps: int = 30,
                      gap_magnification: float = 25.0, name: str = "linear_axis",
                      title: str | None = None) -> Clip:
    """Linear-axis scene: motor, ball screw, nut (motor side) and carriage (load), pulses lit.

    One lane per result. Positions are magnified 1000x (1 mm of travel is one
    scene unit). The nut on the screw marks the motor side ``x_m`` (what the
    encoder sees); the carriage is drawn at ``x_m - g (x_m - x_l)``, i.e. the
    backlash gap between motor and load side magnified ``g`` times more. A
    post marks ``x = 0``; the block on the motor turns red (green) while a
    negative (positive) pulse is applied.

    Parameters
    ----------
    results : sequence of SampledResult
        One to four sampled runs of :class:`workbook.partI.LinearAxis`
        (:func:`workbook.partI.controlled_run`).
    labels : sequence of str, optional
        Lane labels (default ``"run 1"``, ...).
    slowdown : float
        Playing time per simulated time, > 0.
    fps : int
        Frames per second, 5 to 60.
    gap_magnification : float
        Extra magnification of ``x_m - x_l``, >= 1.
    name : str
        File stem of the clip.
    title : str, optional
        Caption (default: a description with the labels, the shortest
        simulated time and ``slowdown``).

    Returns
    -------
    Clip
        The whole shortest run, played ``slowdown`` times slower.
    """
    from ...partI import LinearAxis
    from ...core.sampled import SampledResult
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if not 1 <= len(results) <= 4 or not all(isinstance(r, SampledResult) and isinstance(r.plant, LinearAxis)
                                             for r in results):
        raise ParameterError("results must hold 1 to 4 SampledResult objects of a LinearAxis")
    labels, slowdown = scene_args(len(results), labels, slowdown, fps)
    gap_magnification = float(gap_magnification)
    if not gap_magnification >= 1:
        raise ParameterError(f"gap_magnification must be >= 1, got {gap_magnification}")
    t_end = min(float(r.t[-1]) for r in results)
    mc, rec, vis, anim, n_frames, tf = new_recording(t_end, slowdown, fps)
    g = mc.geometry
    lane_gap = 1.6
    setup_view(vis, (0.0, -1.6 - 0.6 * len(results), 0.8))
    for k, (res, label) in enumerate(zip(results, labels)):
        lane = vis[f"lane{k}"]
        lane.set_transform(translation(0.0, 0.0, -(k - (len(results) - 1) / 2) * lane_gap))
        col = LANE_COLORS[k]
        lane["screw"].set_object(g.Cylinder(3.0, 0.03), g.MeshLambertMaterial(color=0x909090))
        lane["screw"].set_transform(translation(0.2, 0, 0) @ TURN_Y_TO_X)
        lane["motor"].set_object(g.Box([0.35, 0.35, 0.35]), g.MeshLambertMaterial(color=0x404040))
        lane["motor"].set_transform(translation(-1.5, 0, 0))
        for sign, color in (("neg", COLORS["impulse_i"]), ("pos", COLORS["third"])):
            lane[f"pulse_{sign}"].set_object(g.Box([0.39, 0.39, 0.39]), g.MeshBasicMaterial(color=hex_color(color)))
            lane[f"pulse_{sign}"].set_transform(translation(-1.5, 0, 0))
        lane["zero"].set_object(g.Box([0.01, 0.01, 0.6]), g.MeshLambertMaterial(color=0x000000))
        lane["zero"].set_transform(translation(0, -0.3, 0.1))
        lane["nut"].set_object(g.Box([0.06, 0.12, 0.12]), g.MeshLambertMaterial(color=0x202020))
        lane["carriage"].set_object(g.Box([0.3, 0.3, 0.12]), g.MeshLambertMaterial(color=hex_color(col)))
        text_label(mc, lane["label"], label, 0.2, 0.0, 0.45, width=1.6, color=col)
        x_m = np.interp(tf, res.t, res.x[0])
        x_l = np.interp(tf, res.t, res.x[2])
        for f in range(n_frames + 1):
            with anim.at_frame(lane["nut"], f) as fr:
                fr.set_transform(translation(x_m[f], 0, 0))
            with anim.at_frame(lane["carriage"], f) as fr:
                fr.set_transform(translation(x_m[f] - gap_magnification * (x_m[f] - x_l[f]), 0, 0.13))
        # a pulse is lit in every frame whose interval contains a non-zero input sample
        idx = np.searchsorted(res.t[:-1], tf, side="right") - 1
        for sign, test in (("neg", res.u < 0), ("pos", res.u > 0)):
            c = np.concatenate([[0], np.cumsum(test)])
            lo, hi = idx, np.r_[idx[1:], len(res.u) - 1] + 1
            on = (c[np.minimum(hi, len(res.u))] - c[np.maximum(lo, 0)]) > 0
            visibility_keyframes(anim, lane[f"pulse_{sign}"], on, n_frames)
    vis.set_animation(anim, play=True, repetitions=REPEATS)
    title = title or ("Linear axis (virtual): nut = motor side, carriage = load side drawn with the backlash gap "
                      f"magnified {gap_magnification:g}x; motor block lit during pulses ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def linear_axis_clip(x0: float = -0.6, n_runs: int = 10, seed: int = 0) -> Clip:
    """The case-study clip: best and worst of ``n_runs`` seeded runs of the virtual axis from ``x0`` (mm).

    Parameters
    ----------
    x0 : float
        Motor-side start position (mm).
    n_runs : int
        Number of seeded runs (:func:`workbook.partI.case_runs`), >= 1.
    seed : int
        Seed of the runs.

    Returns
    -------
    Clip
        Named ``linear_axis``, ranked by :func:`workbook.partI.rank_runs`; the
        title states a gap magnification of 25x (the default of :func:`linear_axis_scene`).
    """
    from ...partI import case_runs, load_linear_axis, rank_runs
    p = load_linear_axis()
    ranked = rank_runs(case_runs(p, x0, n=n_runs, seed=seed))
    results, labels = [], []
    for which in ("best", "worst"):
        _, res, _ = ranked[which]
        results.append(res)
        labels.append(f"{which}: {res.n_events} impulses")
    return linear_axis_scene(results, labels, name="linear_axis",
                             title=f"Linear axis (virtual testbed) from x = {x0:g} mm: best and worst of "
                                   f"{n_runs} seeded runs; nut = motor side, carriage = load side with the "
                                   "backlash gap magnified 25x, motor block lit during pulses")


