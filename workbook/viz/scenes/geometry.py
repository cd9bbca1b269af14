"""Small meshcat helpers shared by the scenes: transforms, labels, lines, keyframes."""
from __future__ import annotations

import io
import math
import struct

import numpy as np

from ...core.validate import check_positive
from .clips import Recorder
from .meshcat_server import import_meshcat
from ..figures.style import COLORS
from ...core.errors import ParameterError

__all__ = ["hex_color", "translation", "label_texture", "text_label", "setup_view", "segment_material", "polyline", "show_at", "scene_args", "new_recording", "visibility_keyframes", "LANE_COLORS", "TURN_Y_TO_X"]


def hex_color(color: str) -> int:
    """The integer ``0xRRGGBB`` of a colour ``"#rrggbb"`` (meshcat's colour format).

    Parameters
    ----------
    color : str
        Hex colour, with or without the leading ``#``.

    Returns
    -------
    int
    """
    return int(color.lstrip("#"), 16)


#: Colours of the lanes of a scene, in order.
LANE_COLORS = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["muted"])
#: Rotation by 90 deg about z: meshcat's cylinders (axis y) lie along x.
TURN_Y_TO_X = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def translation(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    """Homogeneous 4x4 transform that translates by ``(x, y, z)`` (scene units).

    Parameters
    ----------
    x, y, z : float
        Offsets along the scene axes.

    Returns
    -------
    ndarray, shape (4, 4)
    """
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def label_texture(mc, text: str, color: str = "#000000", tight: bool = False):
    """A PNG texture with ``text`` (rendered by matplotlib, no fonts needed in the browser).

    Parameters
    ----------
    mc : module
        The meshcat module (:func:`~workbook.viz.scenes.meshcat_server.import_meshcat`).
    text : str
        The text, at 30 pt and 96 dpi.
    color : str
        Text colour.
    tight : bool
        False: the text centred on a white 4 x 1 inch image. True: the image
        is the text's own box plus a margin of a fifth of its height, on a
        transparent background (a label that fills its plane and hides
        nothing behind it).

    Returns
    -------
    texture : meshcat.geometry.ImageTexture
    aspect : float
        Width over height of the image.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(4, 1), dpi=96)
    FigureCanvasAgg(fig)
    fig.text(0.5, 0.5, text, ha="center", va="center", fontsize=30, color=color)
    buf = io.BytesIO()
    if tight:
        fig.savefig(buf, format="png", transparent=True, bbox_inches="tight", pad_inches=0.06)
    else:
        fig.savefig(buf, format="png", facecolor="white")
    png = buf.getvalue()
    w, h = struct.unpack(">II", png[16:24])          # the IHDR chunk: width, height
    return mc.geometry.ImageTexture(image=mc.geometry.PngImage(png)), w / h


def text_label(mc, vis, text: str, x: float, y: float, z: float, width: float = 2.0, color="#000000",
               height: float | None = None):
    """Put a flat box textured with ``text`` (:func:`label_texture`) at ``vis``, centred at ``(x, y, z)``.

    Parameters
    ----------
    mc : module
        The meshcat module.
    vis : meshcat.Visualizer
        The scene node to hold the label (its object and transform are set).
    text : str
        The label.
    x, y, z : float
        Centre (scene units).
    width : float
        Without ``height``: width of the box (scene units), its height is
        ``width / 4``, the text centred on white.
    color : str
        Text colour.
    height : float, optional
        Height of the text's box (scene units, margins included): the box
        fits the text (its width follows the text), transparent around the
        letters; ``width`` is then ignored.
    """
    texture, aspect = label_texture(mc, text, color, tight=height is not None)
    if height is None:
        mat = mc.geometry.MeshBasicMaterial(map=texture)
        size = [width, 0.02, width / 4]
    else:
        # front faces only: through the transparent front the back face would show the text mirrored
        mat = mc.geometry.MeshBasicMaterial(map=texture, transparent=True, side=0)
        size = [check_positive(height, "height") * aspect, 0.02, height]
    vis.set_object(mc.geometry.Box(size), mat)
    vis.set_transform(translation(x, y, z))


def setup_view(vis, camera_position):
    """Hide grid and axes, set a white-to-blue-grey background and place the camera.

    Parameters
    ----------
    vis : meshcat.Visualizer
        The scene.
    camera_position : sequence of float
        Camera position ``(x, y, z)`` in world coordinates (z up).
    """
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.92, 0.94, 0.97])
    # the camera's frame is y-up (rotated +90 deg about x): world (x, y, z) -> (x, z, -y)
    x, y, z = camera_position
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(x), float(z), float(-y)])


def segment_material(mc, color: str, width: float = 2.0):
    """A line material of ``color`` and ``width``.

    Parameters
    ----------
    mc : module
        The meshcat module.
    color : str
        Hex colour ``"#rrggbb"``.
    width : float
        Line width (pixels; browsers may draw 1).

    Returns
    -------
    meshcat.geometry.LineBasicMaterial
    """
    return mc.geometry.LineBasicMaterial(color=hex_color(color), linewidth=width)


def polyline(mc, vis, pts: np.ndarray, color: str, width: float = 2.0):
    """Set the object of ``vis`` to a line through ``pts``.

    Parameters
    ----------
    mc : module
        The meshcat module.
    vis : meshcat.Visualizer
        The scene node to hold the line.
    pts : array_like, shape (3, n)
        Points (scene units), stored as float32.
    color : str
        Hex colour ``"#rrggbb"``.
    width : float
        Line width (see :func:`segment_material`).
    """
    vis.set_object(mc.geometry.Line(mc.geometry.PointsGeometry(np.asarray(pts, dtype=np.float32)),
                                    segment_material(mc, color, width)))


def show_at(anim, vis_path, frame_on: int, frame_off: int | None, last: int):
    """Animate ``visible``: hidden before ``frame_on``, shown until ``frame_off``.

    Every track gets a key at ``last``: meshcat loops each object's clip over
    its own duration, so all clips must end at the same frame.

    Parameters
    ----------
    anim : meshcat.animation.Animation
        The animation to add keyframes to.
    vis_path : meshcat.Visualizer
        The scene node to show and hide.
    frame_on : int
        First frame shown.
    frame_off : int or None
        First frame hidden again (None: shown to the end).
    last : int
        Last frame of the animation.
    """
    frame_off = last + 1 if frame_off is None else frame_off
    keys = {0: frame_on <= 0 < frame_off, last: frame_on <= last < frame_off}
    if 0 < frame_on <= last:
        keys[frame_on] = frame_on < frame_off
    if 0 < frame_off <= last:
        keys[frame_off] = False
    for f in sorted(keys):
        with anim.at_frame(vis_path, f) as fr:
            fr.set_property("visible", "boolean", bool(keys[f]))



def scene_args(n_results: int, labels, slowdown: float, fps: int):
    """Validated ``(labels, slowdown)`` of a scene with ``n_results`` lanes (1 to 4).

    Parameters
    ----------
    n_results : int
        Number of lanes.
    labels : sequence of str or None
        One label per lane; None gives ``"run 1"``, ``"run 2"``, ...
    slowdown : float
        Playing time per simulated time, > 0.
    fps : int
        Frames per second, an integer in [5, 60] (only checked here).

    Returns
    -------
    labels : list of str
    slowdown : float

    Raises
    ------
    ParameterError
        For a wrong number of labels, a bad ``fps`` or a ``slowdown`` <= 0.
    """
    labels = list(labels) if labels is not None else [f"run {i + 1}" for i in range(n_results)]
    if len(labels) != n_results:
        raise ParameterError(f"labels must have one entry per result ({n_results}), got {len(labels)}")
    if isinstance(fps, bool) or not isinstance(fps, int) or not 5 <= fps <= 60:
        raise ParameterError(f"fps must be an integer in [5, 60], got {fps!r}")
    return labels, check_positive(slowdown, "slowdown")


def new_recording(t_end: float, slowdown: float, fps: int):
    """Everything a scene records into: meshcat, a recorder, a visualizer, an animation, the frames.

    Parameters
    ----------
    t_end : float
        Simulated time shown (s).
    slowdown : float
        Playing time per simulated time.
    fps : int
        Frames per second of the animation.

    Returns
    -------
    mc : module
        The meshcat module.
    rec : Recorder
        Records the commands (no server).
    vis : meshcat.Visualizer
        Writes into ``rec``.
    anim : meshcat.animation.Animation
        Empty, at ``fps``.
    n_frames : int
        ``max(2, ceil(t_end slowdown fps))``.
    t_frames : ndarray, shape (n_frames + 1,)
        Simulated time of every frame (s), from 0 to ``t_end``.
    """
    mc = import_meshcat()
    rec = Recorder()
    vis = mc.visualizer.Visualizer(window=rec)
    anim = mc.animation.Animation(default_framerate=fps)
    n_frames = max(2, int(math.ceil(t_end * slowdown * fps)))
    return mc, rec, vis, anim, n_frames, np.linspace(0.0, t_end, n_frames + 1)


def visibility_keyframes(anim, node, on, n_frames: int) -> None:
    """Keyframe the ``visible`` property of ``node``: at frame 0, wherever ``on`` changes, and at the last frame.

    Parameters
    ----------
    anim : meshcat.animation.Animation
        The animation to add keyframes to.
    node : meshcat.Visualizer
        The scene node to show and hide.
    on : sequence of bool
        Visibility per frame, at least ``n_frames + 1`` entries.
    n_frames : int
        Last frame.
    """
    with anim.at_frame(node, 0) as fr:
        fr.set_property("visible", "boolean", bool(on[0]))
    for f in range(1, n_frames + 1):
        if on[f] != on[f - 1] or f == n_frames:
            with anim.at_frame(node, f) as fr:
                fr.set_property("visible", "boolean", bool(on[f]))

