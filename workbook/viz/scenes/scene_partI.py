"""Part I scene: masses on rails, impulses flashing (meshcat)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.result import TimeResponse
from .clips import REPEATS, Clip
from ...core.validate import check_positive
from .geometry import (hex_color, translation, text_label, setup_view, segment_material, polyline, show_at, scene_args, new_recording, visibility_keyframes, LANE_COLORS)
from ..figures.style import COLORS


#: Height of the scene's text labels (scene units): about 20 px in a clip 420 px high.
LABEL_HEIGHT = 0.75


def _partI_path(result, t_end: float, n: int = 2000):
    """Dense (t, x, v) of a two-state result up to ``t_end``, with both sides of every impulse jump."""
    if len(result.state_names) != 2:
        raise ParameterError("result must come from a two-state plant (x, v) such as DampedMass")
    t, xv = result.dense(n, t_end)
    return t, xv, result.events


@dataclass(frozen=True)
class _Scale:
    """Scene scale of one Part I clip: scene units per metre and per m/s, phase-plane height."""

    x_max: float           # largest |x| of any result (m)
    v_max: float           # largest |v| of any result (m/s)
    sx: float              # scene units per metre
    sv: float              # scene units per m/s (phase plane height)
    z0: float = 2.6        # height of the phase plane's v = 0 axis
    y: float = 0.0         # the lane's plane


def _scene_inputs(results, labels, t_end, slowdown, fps):
    """Validated ``(results, labels, t_end, slowdown)`` of :func:`partI_scene`."""
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if not 1 <= len(results) <= 4:
        raise ParameterError(f"results must hold 1 to 4 results, got {len(results)}")
    labels, slowdown = scene_args(len(results), labels, slowdown, fps)
    for r in results:
        if not isinstance(r, TimeResponse):
            raise ParameterTypeError(f"results must be simulation results (TimeResponse), got {type(r).__name__}")
    t_sim = min(r.t_final for r in results)
    if t_end is None:
        last = [e.t for r in results for e in r.events]
        t_end = min(t_sim, (max(last) if last else t_sim) + 0.1)
    t_end = check_positive(t_end, "t_end")
    if t_end > t_sim + 1e-12:
        raise ParameterError(f"t_end must be <= the simulated time {t_sim} s, got {t_end}")
    return results, labels, t_end, slowdown


def _lane_objects(mc, lane, label: str, col: str, sc: _Scale) -> None:
    """Rail, target mark, block, halo, phase-plane axes, labels and phase point of one lane."""
    g = mc.geometry
    y, z0, sx, x_max = sc.y, sc.z0, sc.sx, sc.x_max
    lane["rail"].set_object(g.Box([2 * sx * x_max + 1.0, 0.25, 0.08]),
                            g.MeshLambertMaterial(color=0x9a9a9a))
    lane["rail"].set_transform(translation(0, y, -0.04))
    lane["target"].set_object(g.Box([0.04, 0.4, 0.1]), g.MeshLambertMaterial(color=0x000000))
    lane["target"].set_transform(translation(0, y, 0.0))
    lane["block"].set_object(g.Box([0.5, 0.4, 0.35]), g.MeshLambertMaterial(color=hex_color(col)))
    lane["halo"].set_object(g.Sphere(0.45), g.MeshBasicMaterial(color=0xffd700, transparent=True,
                                                               opacity=0.45))
    # phase plane axes and label
    lane["phase/x_axis"].set_object(g.Line(g.PointsGeometry(np.array(
        [[-sx * x_max - 0.3, sx * x_max + 0.3], [y, y], [z0, z0]], dtype=np.float32)),
        segment_material(mc, "#000000", 1)))
    lane["phase/v_axis"].set_object(g.Line(g.PointsGeometry(np.array(
        [[0, 0], [y, y], [z0 - 2.1, z0 + 2.1]], dtype=np.float32)),
        segment_material(mc, "#000000", 1)))
    # labels fitted to their text, outside the phase plane (the path starts at its top left corner):
    # the lane above its left half, x at the right end of the x axis, ẋ above the v axis
    text_label(mc, lane["label"], label, -0.55 * sx * x_max, y, z0 + 2.6, color=col, height=LABEL_HEIGHT)
    text_label(mc, lane["label_x"], "x", sx * x_max + 0.7, y, z0, height=LABEL_HEIGHT)
    text_label(mc, lane["label_v"], "ẋ", 0.0, y, z0 + 2.1 + 0.6 * LABEL_HEIGHT, height=LABEL_HEIGHT)
    lane["phase/point"].set_object(g.Sphere(0.09), g.MeshLambertMaterial(color=hex_color(col)))


def _phase_path(mc, anim, lane, t, xv, t_frames, n_frames: int, col: str, sc: _Scale) -> None:
    """The phase path, revealed piece by piece (a new piece every ``n_frames // 80`` frames)."""
    step = max(1, n_frames // 80)
    for j, f0 in enumerate(range(0, n_frames, step)):
        f1 = min(f0 + step, n_frames)
        sel = (t >= t_frames[f0]) & (t <= t_frames[f1])
        if np.count_nonzero(sel) < 2:
            continue
        pts = np.vstack([sc.sx * xv[0, sel], np.full(np.count_nonzero(sel), sc.y), sc.z0 + sc.sv * xv[1, sel]])
        seg = lane[f"phase/path/{j:03d}"]
        polyline(mc, seg, pts, col, 2.0)
        show_at(anim, seg, f0 + 1, None, n_frames)


def _impulse_arrows(mc, anim, lane, events, t_end: float, t_frames, n_frames: int, fps: int,
                    sc: _Scale) -> list:
    """Arrows along the rail, one per impulse up to ``t_end``, each shown for a few frames.

    Returns the ``(first, end)`` frames of every flash (for the halo).
    """
    g = mc.geometry
    flash = max(3, int(round(0.25 * fps)))
    halo_frames = []
    for j, e in enumerate(ev for ev in events if ev.t <= t_end):
        f_on = int(np.searchsorted(t_frames, e.t))
        c = COLORS["impulse_i"] if e.control == "i" else COLORS["impulse_ii"]
        length = min(3.0, 0.4 + 0.6 * math.sqrt(abs(e.weight) / sc.v_max * 20))
        arrow = lane[f"impulses/{j:03d}"]
        sgn = 1.0 if e.weight > 0 else -1.0
        # a cylinder is built along y: rotate it onto the x axis
        rot = mc.transformations.rotation_matrix(-sgn * math.pi / 2, [0, 0, 1])
        arrow["shaft"].set_object(g.Cylinder(length, 0.06), g.MeshLambertMaterial(color=hex_color(c)))
        arrow["shaft"].set_transform(translation(sgn * length / 2, 0, 0) @ rot)
        arrow["head"].set_object(g.Cylinder(0.3, radiusTop=0.0, radiusBottom=0.16),
                                 g.MeshLambertMaterial(color=hex_color(c)))
        arrow["head"].set_transform(translation(sgn * (length + 0.15), 0, 0) @ rot)
        arrow.set_transform(translation(sc.sx * e.x, sc.y, 0.45))
        show_at(anim, arrow, f_on, f_on + flash, n_frames)
        halo_frames.append((f_on, f_on + flash))
    return halo_frames


def _follow(anim, lane, t, xv, t_frames, n_frames: int, halo_frames, sc: _Scale) -> None:
    """Keyframes: block, halo and phase point follow the trajectory; the halo lit during flashes."""
    xf = np.interp(t_frames, t, xv[0])
    vf = np.interp(t_frames, t, xv[1])
    for f in range(n_frames + 1):
        with anim.at_frame(lane["block"], f) as fr:
            fr.set_transform(translation(sc.sx * xf[f], sc.y, 0.2))
        with anim.at_frame(lane["halo"], f) as fr:
            fr.set_transform(translation(sc.sx * xf[f], sc.y, 0.2))
        with anim.at_frame(lane["phase/point"], f) as fr:
            fr.set_transform(translation(sc.sx * xf[f], sc.y, sc.z0 + sc.sv * vf[f]))
    on = np.zeros(n_frames + 2, dtype=bool)
    for a, b in halo_frames:
        on[a:b] = True
    visibility_keyframes(anim, lane["halo"], on, n_frames)


def partI_scene(results, labels=None, t_end: float | None = None, slowdown: float = 8.0,
                fps: int = 30, name: str = "partI_rail", title: str | None = None) -> Clip:
    """Part I scene: masses on rails, impulses as arrows, phase points tracing their paths.

    One lane per result, side by side (front to back). In each lane a block
    slides on a rail (position ``x``, scaled); at the moment an impulse acts
    an arrow along the rail flashes (black: control (i) at ``x = 0``, purple:
    control (ii) at a stop; length grows with the weight) and a halo lights
    up around the block. Above the rail, in the same vertical plane, the
    phase point ``(x, v)`` moves and its path is drawn as it goes; its
    horizontal coordinate is the block's position.

    Parameters
    ----------
    results : sequence of HybridResult or SampledResult
        One to four results of :func:`workbook.partI.simulate_ideal` or
        :func:`workbook.core.sampled.simulate_sampled` (a two-state plant).
    labels : sequence of str, optional
        Lane labels (default ``"run 1"``, ...).
    t_end : float, optional
        Simulated time shown (s), > 0; default: up to 0.1 s after the last
        impulse of any result, at most the simulated time.
    slowdown : float
        Playing time per simulated time, > 0 (8: 1 s simulated plays in 8 s).
    fps : int
        Frames per second of the animation, 5 to 60.
    name : str
        File stem of the clip.
    title : str, optional
        Caption (default: a description with the labels, ``t_end`` and ``slowdown``).

    Returns
    -------
    Clip
        Recorded scene; it plays ``n_frames / fps`` s with
        ``n_frames = max(2, ceil(t_end slowdown fps))``.

    Raises
    ------
    ParameterTypeError
        For a result that is not a :class:`~workbook.core.result.TimeResponse`.
    ParameterError
        For 0 or more than 4 results, a result of a plant without exactly two
        states, ``t_end`` beyond the shortest simulation, or bad ``labels``,
        ``slowdown`` or ``fps``.
    """
    results, labels, t_end, slowdown = _scene_inputs(results, labels, t_end, slowdown, fps)
    mc, rec, vis, anim, n_frames, t_frames = new_recording(t_end, slowdown, fps)
    paths = [_partI_path(r, t_end) for r in results]
    x_max = max(float(np.max(np.abs(p[1][0]))) for p in paths) or 1.0
    v_max = max(float(np.max(np.abs(p[1][1]))) for p in paths) or 1.0
    sc = _Scale(x_max=x_max, v_max=v_max, sx=3.5 / x_max, sv=2.0 / v_max)
    lane_gap = 2 * 3.5 + 2.5
    cxs = [(i - (len(results) - 1) / 2) * lane_gap for i in range(len(results))]
    setup_view(vis, (0.0, -2.5 - 3.0 * len(results), 1.5))

    for k, ((t, xv, events), label, cx) in enumerate(zip(paths, labels, cxs)):
        lane = vis[f"lane{k}"]
        lane.set_transform(translation(cx, 0.0, -1.4))
        col = LANE_COLORS[k]
        _lane_objects(mc, lane, label, col, sc)
        _phase_path(mc, anim, lane, t, xv, t_frames, n_frames, col, sc)
        halo_frames = _impulse_arrows(mc, anim, lane, events, t_end, t_frames, n_frames, fps, sc)
        _follow(anim, lane, t, xv, t_frames, n_frames, halo_frames, sc)
    vis.set_animation(anim, play=True, repetitions=REPEATS)
    title = title or ("Part I: mass on a rail under impulse-based feedback, phase plane above ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def partI_clip(kind: str = "ideal") -> Clip:
    """The Part I clip of the notebooks: numerical example, alpha = 0.9 and 0.6 side by side.

    Parameters
    ----------
    kind : {"ideal", "sampled"}
        ``"ideal"``: exact hybrid simulation (:func:`workbook.partI.simulate_ideal`);
        ``"sampled"``: the 10 kHz sampled law (:func:`workbook.core.sampled.simulate_sampled`).

    Returns
    -------
    Clip
        Named ``partI_rail_<kind>``, played 8 (ideal) or 40 (sampled) times slower.
    """
    from ...partI import numerical_example
    from ...partI import SampledImpulseController, simulate_ideal
    from ...core.sampled import simulate_sampled
    if kind not in ("ideal", "sampled"):
        raise ParameterError(f"kind must be 'ideal' or 'sampled', got {kind!r}")
    ex = numerical_example()
    results = []
    for a in ex.alphas:
        if kind == "ideal":
            results.append(simulate_ideal(ex.plant, ex.law(a, "ideal"), ex.x0, ex.t_final))
        else:
            ctrl = SampledImpulseController(ex.law(a, "sampled"), ex.dt)
            results.append(simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt))
    # the sampled law settles within about 0.03 s (orbits around x = 0), so slow it down more
    return partI_scene(results, [f"α = {a:g}" for a in ex.alphas],
                       slowdown=8.0 if kind == "ideal" else 40.0, name=f"partI_rail_{kind}")

