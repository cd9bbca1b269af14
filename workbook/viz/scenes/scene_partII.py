"""Part II scene: two disks, the spring, a brake lit while mass 1 sticks (meshcat)."""
from __future__ import annotations

import math

import numpy as np

from .clips import REPEATS, Clip
from ...core.validate import check_positive
from .geometry import (hex_color, translation, text_label, setup_view, scene_args, new_recording, visibility_keyframes, LANE_COLORS, TURN_Y_TO_X)
from ..figures.style import COLORS
from ...core.errors import ParameterError


#: Colours of the scene besides disk 1's lane colour (:data:`LANE_COLORS`), one meaning each. The lit
#: brake has the colour of the explorer's stuck bands (``COLORS["region"]``): both mean "mass 1 stuck";
#: no disk, and nothing else in the scene, is drawn in it (CIELAB distance >= 20 to every other colour
#: of the scene, normal and simulated colour-blind vision: ``palette_distance``).
PARTII_SCENE_COLORS = {"disk 2": "#b0b0b0", "shaft (spring)": "#808080", "spoke": "#202020",
                       "brake pad": "#404040", "twist needle": COLORS["impulse_ii"],
                       "brake lit (mass 1 stuck)": COLORS["region"]}


def _rot_x(angle: float) -> np.ndarray:
    c, s_ = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s_], [s_, c]]
    return m


def partII_scene(results, labels=None, slowdown: float = 4.0, fps: int = 30,
                 name: str = "partII_disks", title: str | None = None) -> Clip:
    """Part II scene: two disks on a torsional spring, the brake on disk 1, stuck phases lit.

    One lane per result, side by side. Disk 1 (motor side, friction and
    brake act here) and disk 2 (load) turn about a common shaft by
    ``theta1`` and ``theta2``; a spoke on each disk shows its angle, the
    shaft between them is the spring and a needle above it shows the spring
    twist ``theta2 - theta1`` magnified 20 times. The brake pad under disk 1
    (dark grey) lights light blue, the colour of the explorer's stuck bands,
    while mass 1 is stuck (stick phases of the exact simulation). Disk 1 has
    its lane's colour (:data:`LANE_COLORS`: indigo, orange, green, grey),
    disk 2 is light grey; see :data:`PARTII_SCENE_COLORS`.

    Parameters
    ----------
    results : sequence of StickSlipResult or Verification
        One to four exact simulations (:func:`workbook.partII.simulate_stickslip`),
        or verifications of :func:`workbook.partII.verify_profile` (their ``sim``).
    labels : sequence of str, optional
        Lane labels (default ``"run 1"``, ...).
    slowdown : float
        Playing time per simulated time, > 0.
    fps : int
        Frames per second, 5 to 60.
    name : str
        File stem of the clip.
    title : str, optional
        Caption (default: a description with the labels, the shortest
        simulated time and ``slowdown``).

    Returns
    -------
    Clip
        The whole shortest simulation, played ``slowdown`` times slower.
    """
    from ...partII import StickSlipResult
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    sims = [getattr(r, "sim", r) for r in results]
    if not 1 <= len(sims) <= 4 or not all(isinstance(r, StickSlipResult) for r in sims):
        raise ParameterError("results must hold 1 to 4 StickSlipResult (or Verification) objects")
    labels, slowdown = scene_args(len(sims), labels, slowdown, fps)
    t_end = min(float(r.t_final) for r in sims)
    mc, rec, vis, anim, n_frames, tf = new_recording(t_end, slowdown, fps)
    g = mc.geometry
    c = {k: hex_color(v) for k, v in PARTII_SCENE_COLORS.items()}
    gap = 4.0
    setup_view(vis, (1.0, -2.0 - 2.5 * len(sims), 1.2))
    for k, (sim, label) in enumerate(zip(sims, labels)):
        lane = vis[f"lane{k}"]
        lane.set_transform(translation((k - (len(sims) - 1) / 2) * gap, 0.0, 0.0))
        col = LANE_COLORS[k]
        lane["shaft"].set_object(g.Cylinder(2.0, 0.05), g.MeshLambertMaterial(color=c["shaft (spring)"]))
        lane["shaft"].set_transform(TURN_Y_TO_X)
        for d, xpos, rad in ((1, -1.0, 0.9), (2, 1.0, 1.1)):
            disk = lane[f"disk{d}"]
            disk["body"].set_object(g.Cylinder(0.18, rad), g.MeshLambertMaterial(
                color=hex_color(col) if d == 1 else c["disk 2"]))
            disk["body"].set_transform(TURN_Y_TO_X)
            disk["spoke"].set_object(g.Box([0.2, 0.08, rad]), g.MeshLambertMaterial(color=c["spoke"]))
            disk["spoke"].set_transform(translation(0.0, 0.0, rad / 2))
            disk.set_transform(translation(xpos, 0, 0))
        lane["brake/pad"].set_object(g.Box([0.3, 0.4, 0.25]), g.MeshLambertMaterial(color=c["brake pad"]))
        lane["brake/pad"].set_transform(translation(-1.0, 0.0, -1.05))
        lane["brake/lit"].set_object(g.Box([0.34, 0.44, 0.29]), g.MeshBasicMaterial(color=c["brake lit (mass 1 stuck)"]))
        lane["brake/lit"].set_transform(translation(-1.0, 0.0, -1.05))
        lane["needle"].set_object(g.Box([0.04, 0.04, 0.8]), g.MeshLambertMaterial(color=c["twist needle"]))
        text_label(mc, lane["label"], label, 0.0, 0.0, 1.8, width=2.6, color=col)
        xs = sim.evaluate(tf)
        modes = sim.mode_at(tf)
        for f in range(n_frames + 1):
            with anim.at_frame(lane["disk1"], f) as fr:
                fr.set_transform(translation(-1.0, 0, 0) @ _rot_x(xs[0, f]))
            with anim.at_frame(lane["disk2"], f) as fr:
                fr.set_transform(translation(1.0, 0, 0) @ _rot_x(xs[1, f]))
            with anim.at_frame(lane["needle"], f) as fr:
                fr.set_transform(translation(0.0, 0, 0.55) @ _rot_x(20.0 * (xs[1, f] - xs[0, f]))
                                 @ translation(0, 0, 0.4))
        stuck = np.asarray(modes) == 0
        visibility_keyframes(anim, lane["brake/lit"], stuck, n_frames)
    vis.set_animation(anim, play=True, repetitions=REPEATS)
    title = title or ("Part II: two disks on a torsional spring, brake on disk 1 lit light blue while stuck ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def partII_clip(T: float = 0.005, t_after: float = 0.5) -> Clip:
    """The Part II clip: minimum-time nominal and robust profiles, exact stick-slip simulation.

    Parameters
    ----------
    T : float
        Sampling time of the LP (s), > 0 (default 5 ms, the real-time loop).
    t_after : float
        Simulated time after the profile ends (s), >= 0.

    Returns
    -------
    Clip
        Named ``partII_disks``: the shipped parameters, :func:`~workbook.partII.min_time`
        of both designs (20 s per LP) verified by :func:`~workbook.partII.verify_profile`.
    """
    from ...partII import min_time, verify_profile
    from ...partII import load_two_mass
    T = check_positive(T, "T")
    p = load_two_mass()
    runs, labels = [], []
    for design in ("nominal", "robust"):
        r = min_time(p, design=design, T=T, time_limit=20.0)
        runs.append(verify_profile(p, r.u, r.T, t_after=t_after))
        labels.append(f"{design}, {r.t_min:.3f} s")
    return partII_scene(runs, labels, name="partII_disks")

