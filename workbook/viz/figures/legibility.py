"""What "legible as shown" means for a figure, per export style, and the check of a drawn figure.

A figure is legible where it is seen: a notebook shows the inline PNG, a paper
prints the exported file in one column, a projector shows the slide page. Each
style of :data:`~workbook.viz.figures.style.STYLES` has a :class:`DisplayModel`
in :data:`LIMITS`: how large the figure appears there and the smallest text,
marker and line that stay readable at that size. :func:`check_figure` draws the
figure and names, in plain words, every

- text smaller than the limit as shown (tick labels counted only where
  matplotlib draws them: inside the view);
- legend entry whose handle cannot be seen (no visible line, marker too
  small, fully transparent);
- legend or inset axes whose box covers plotted data;
- title, axis label, tick label or offset text of one axes drawn over one of
  another axes (more than a pixel each way; twin axes, which share one box,
  are one panel), e.g. an x label over the title of the panel below;
- text cut by the edge of the page (``bbox="standard"``: the slides).

*Data* are what a reader reads values from: lines in data coordinates (their
vertices, the segments between them densified every pixel, steps as drawn),
markers, scatter offsets, error bars and other unfilled collections
(``vlines``, contour lines), and bars. Not data: filled regions
(``fill_between``, spans, filled contours), images, and reference lines that
span the whole axes (``axhline``/``axvline``): a legend over a band or a
reference line hides a part of something that stays readable around it, a
legend over a curve hides values. Lines and markers are clipped to their axes,
as matplotlib draws them. Data of 3-D axes are not tested for overlap (their
projection is not a plain transform).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import matplotlib
import numpy as np
from matplotlib.axis import Axis
from matplotlib.collections import Collection, PathCollection
from matplotlib.container import BarContainer
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Annotation, Text

from ...core.errors import ParameterError

__all__ = ["DisplayModel", "LIMITS", "check_figure", "smallest_text"]


@dataclass(frozen=True)
class DisplayModel:
    """How a figure of one export style is seen, and the smallest sizes legible there.

    Parameters
    ----------
    units : {"px", "pt"}
        Unit of every size below: screen pixels as shown, or printed points.
    width : float
        Width the figure is shown at (in ``units``).
    fill : bool
        True: the figure is always scaled to ``width`` (a projected page);
        False: shown at its natural size, scaled down only if wider.
    bbox : {"tight", "standard"}
        The area drawn: the tight bounding box of the artists (with the
        ``savefig.pad_inches`` pad) or the whole figure.
    min_text : float
        Smallest legible text (font size as shown, in ``units``).
    min_marker : float
        Smallest visible marker of a legend handle (diameter as shown).
    min_line : float
        Thinnest visible line of a legend handle (width as shown).
    """

    units: str
    width: float
    fill: bool
    bbox: str
    min_text: float
    min_marker: float
    min_line: float


#: Display model of each export style.
#:
#: - ``notebook``: JupyterLab shows the inline PNG (``savefig`` with ``bbox="tight"`` at the
#:   figure's dpi) at its natural size, scaled down to an output area about 1000 px wide.
#:   10 px is the smallest text a student reads without zooming at the usual viewing
#:   distance (browser body text is 14-16 px, footnotes 11-12 px); markers under 4 px and
#:   lines under 0.5 px vanish in the anti-aliased PNG.
#: - ``paper``: the export is printed at its size, one journal column (3.5 in = 252 pt) at
#:   most: a wider export is scaled down to the column. 6 pt is the floor of lettering at
#:   final size that journals' author guides name (they ask for 6-8 pt): below it,
#:   subscripts, primes and minus signs blur in print and when the PDF is read at page
#:   width on a screen. A 1.5 pt marker (about 0.5 mm) and a 0.25 pt line still print.
#: - ``slides``: the whole 16:9 page (``bbox="standard"``) is projected 1280 px wide, the
#:   width of a common beamer or of a slide window. 18 px there is about 10 pt of the
#:   10 in page, the smallest text readable from the back of a classroom (slide guides
#:   ask for 18 pt of a 10 in slide for body text; 10 pt is kept for labels only); markers
#:   need 6 px and lines 1 px to survive projection.
LIMITS = {
    "notebook": DisplayModel("px", 1000.0, False, "tight", 10.0, 4.0, 0.5),
    "paper": DisplayModel("pt", 3.5 * 72, False, "tight", 6.0, 1.5, 0.25),
    "slides": DisplayModel("px", 1280.0, True, "standard", 18.0, 6.0, 1.0),
}

_POINT_MARKER = 0.5      # matplotlib draws "." as a circle of half the marker size


def _model(style: str, display_width_px) -> tuple[DisplayModel, float | None]:
    if style not in LIMITS:
        raise ParameterError(f"style must be one of {sorted(LIMITS)}, got {style!r}")
    if display_width_px is None:
        return LIMITS[style], None
    if isinstance(display_width_px, bool) or not isinstance(display_width_px, (int, float)) \
            or not 10 <= display_width_px <= 10000:
        raise ParameterError(f"display_width_px must be a number in [10, 10000] or None, got {display_width_px!r}")
    return LIMITS["notebook"], float(display_width_px)


def _renderer(fig):
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _drawn_area(fig, renderer, model: DisplayModel):
    """The drawn area in display pixels and its width in inches."""
    if model.bbox == "standard":
        return fig.bbox, fig.get_size_inches()[0]
    pad = matplotlib.rcParams["savefig.pad_inches"]
    tight = fig.get_tightbbox(renderer).padded(pad)
    return tight.transformed(fig.dpi_scale_trans), tight.width


def _factor(fig, width_in: float, model: DisplayModel, shown_px) -> float:
    """Size as shown (in the model's units) of one point of the figure."""
    if shown_px is not None:
        return shown_px / (72.0 * width_in)
    natural = width_in * (fig.dpi if model.units == "px" else 72.0)
    shown = model.width if model.fill else min(natural, model.width)
    return shown / (72.0 * width_in)


def _axes_name(ax) -> str:
    if ax is None:
        return "the figure"
    name = ax.get_title() or ax.get_title("left") or ax.get_ylabel() or ax.get_xlabel() or ax.get_label()
    name = " ".join(str(name).split())
    return f"axes '{name[:50]}'" if name else "an untitled axes"


def _drawn_texts(fig, renderer, area):
    """``[(text, role, axes)]`` of every visible, non-empty text matplotlib draws in ``area``."""
    out, seen = [], set()

    def keep(t: Text) -> bool:
        if not t.get_text().strip():
            return False
        if isinstance(t, Annotation) and not t._check_xy(renderer):   # matplotlib skips it (xy outside)
            return False
        ext = t.get_window_extent(renderer)
        if not ext.overlaps(area):
            return False
        return not (t.get_clip_on() and t.get_clip_box() is not None and not ext.overlaps(t.get_clip_box()))

    def walk(art, role, ax):
        if id(art) in seen or not art.get_visible():
            return
        seen.add(id(art))
        if isinstance(art, Axis):
            name = art.axis_name
            walk(art.label, f"{name}-axis label", ax)
            walk(art.offsetText, f"{name}-axis offset text", ax)
            for tick in art._update_ticks():          # the ticks matplotlib draws: inside the view
                walk(tick.label1, f"{name} tick label", ax)
                walk(tick.label2, f"{name} tick label", ax)
            return
        if isinstance(art, matplotlib.axes.Axes):
            ax = art
        if isinstance(art, Legend):
            role = "legend text"
        if isinstance(art, Text):
            if keep(art):
                titles = (ax.title, ax._left_title, ax._right_title) if ax is not None else ()
                out.append((art, "title" if any(art is t for t in titles) else role, ax))
            return
        for child in art.get_children():
            if isinstance(child, Axis) and isinstance(art, matplotlib.axes.Axes) and not art.axison:
                continue
            walk(child, role, ax)

    walk(fig, "text", None)
    return out


def _sizes(fig, style, display_width_px):
    model, shown = _model(style, display_width_px)
    renderer = _renderer(fig)
    area, width_in = _drawn_area(fig, renderer, model)
    factor = _factor(fig, width_in, model, shown)
    texts = [(t.get_fontsize() * factor, t, role, ax) for t, role, ax in _drawn_texts(fig, renderer, area)]
    return model, renderer, factor, texts


def smallest_text(fig, style: str = "notebook", display_width_px=None) -> tuple[float, str]:
    """The smallest text of ``fig`` as shown, and which text it is.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (drawn here).
    style : {"notebook", "paper", "slides"}
        Display model of :data:`LIMITS`.
    display_width_px : float, optional
        The figure is shown at this width (px) instead (e.g. an explorer's
        image in a fixed-width widget); sizes are then px.

    Returns
    -------
    size : float
        Font size as shown: px for notebook and slides (or a given
        ``display_width_px``), pt for paper; ``inf`` if no text is drawn.
    text : str
        Its role, string and axes, e.g. ``"x tick label '0.5' of axes 'Fig. 3'"``.

    Raises
    ------
    ParameterError
        For an unknown style or a bad ``display_width_px``.
    """
    _, _, _, texts = _sizes(fig, style, display_width_px)
    if not texts:
        return math.inf, ""
    size, t, role, ax = min(texts, key=lambda r: r[0])
    return float(size), f"{role} {t.get_text()[:40]!r} of {_axes_name(ax)}"


def _line_visible(h: Line2D, factor: float, model: DisplayModel) -> tuple[bool, str]:
    if h.get_alpha() == 0 or matplotlib.colors.to_rgba(h.get_color())[3] == 0:
        return False, "fully transparent"
    has_line = h.get_linestyle() not in ("None", "none", " ", "") and h.get_linewidth() * factor >= model.min_line
    marker = h.get_marker()
    size = h.get_markersize() * factor * (_POINT_MARKER if marker == "." else 1.0)
    faces = [h.get_markerfacecolor(), h.get_markeredgecolor()]
    painted = any(c is not None and matplotlib.colors.to_rgba(c)[3] > 0 for c in faces if not
                  (isinstance(c, str) and c.lower() == "none"))
    has_marker = marker not in (None, "None", "none", " ", "", ",") and painted and size >= model.min_marker
    if has_line or has_marker:
        return True, ""
    return False, (f"line width {h.get_linewidth() * factor:.2g} {model.units}, "
                   f"marker {marker!r} of {size:.2g} {model.units} (< {model.min_marker:g} {model.units})")


def _handle_problem(h, factor: float, model: DisplayModel) -> str:
    """Why the legend handle ``h`` cannot be seen ("" if it can)."""
    if isinstance(h, Line2D):
        return _line_visible(h, factor, model)[1]
    if h.get_alpha() == 0:
        return "fully transparent"
    if isinstance(h, Patch):
        face = h.get_facecolor()[3] > 0 and h.get_fill()
        edge = h.get_edgecolor()[3] > 0 and h.get_linewidth() * factor >= model.min_line
        return "" if face or edge else "no fill and no visible edge"
    if isinstance(h, Collection):
        face = any(c[3] > 0 for c in h.get_facecolor())
        edge = any(c[3] > 0 for c in h.get_edgecolor()) and max(np.atleast_1d(h.get_linewidth()), default=0) \
            * factor >= model.min_line
        return "" if face or edge else "no visible face or line"
    return ""


def _densify(xy: np.ndarray, step: float = 1.0) -> np.ndarray:
    """Points along the polyline ``xy`` (display px) at most ``step`` apart (NaN breaks it)."""
    if len(xy) < 2:
        return xy[np.isfinite(xy).all(axis=1)]
    a, b = xy[:-1], xy[1:]
    ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
    a, b = a[ok], b[ok]
    n = np.clip(np.ceil(np.hypot(*(b - a).T) / step).astype(int), 1, 5000)
    idx = np.repeat(np.arange(len(a)), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    pts = a[idx] + frac[:, None] * (b[idx] - a[idx])
    return np.vstack([pts, b[-1:]]) if len(b) else xy[np.isfinite(xy).all(axis=1)]


def _line_points(line: Line2D, ax) -> np.ndarray:
    if not line.get_transform().contains_branch(ax.transData):
        return np.empty((0, 2))                       # axhline / axvline: a reference across the axes
    xy = line.get_xydata()
    draw = line.get_drawstyle()
    if draw and draw != "default" and len(xy) > 1:
        from matplotlib.cbook import STEP_LOOKUP_MAP
        xy = np.column_stack(STEP_LOOKUP_MAP[draw](xy[:, 0], xy[:, 1]))
    pts = line.get_transform().transform(np.asarray(xy, dtype=float))
    if line.get_linestyle() not in ("None", "none", " ", ""):
        return _densify(pts)
    return pts[np.isfinite(pts).all(axis=1)] if line.get_marker() not in (None, "None", "none", "") else \
        np.empty((0, 2))


def _collection_points(c: Collection) -> np.ndarray:
    if isinstance(c, PathCollection):                 # scatter: the marker positions
        return c.get_offset_transform().transform(c.get_offsets())
    faces = c.get_facecolor()
    if len(faces) and np.asarray(faces)[:, 3].max() > 0:
        return np.empty((0, 2))                       # filled region: a background, not data
    tr = c.get_transform()
    parts = [_densify(tr.transform(p.vertices)) for p in c.get_paths() if len(p.vertices)]
    return np.vstack(parts) if parts else np.empty((0, 2))


def _data(ax):
    """``[(name, points (display px), rectangles)]`` of the data artists of ``ax``."""
    out = []
    if ax.name == "3d":
        return out
    clip = ax.bbox
    for line in ax.lines:
        if line.get_visible() and line.get_alpha() != 0:
            pts = _line_points(line, ax)
            if line.get_clip_on():
                pts = pts[(pts[:, 0] >= clip.x0) & (pts[:, 0] <= clip.x1) & (pts[:, 1] >= clip.y0)
                          & (pts[:, 1] <= clip.y1)]
            out.append((line.get_label(), pts, []))
    for c in ax.collections:
        if c.get_visible() and c.get_alpha() != 0:
            pts = _collection_points(c)
            pts = pts[(pts[:, 0] >= clip.x0) & (pts[:, 0] <= clip.x1) & (pts[:, 1] >= clip.y0) & (pts[:, 1] <= clip.y1)]
            out.append((c.get_label(), pts, []))
    for cont in ax.containers:
        if isinstance(cont, BarContainer):
            out.append((cont.get_label(), np.empty((0, 2)), [p.get_window_extent() for p in cont.patches
                                                            if p.get_visible()]))
    return out


def _covered(box, ax) -> list[str]:
    """Names (with counts) of the data of ``ax`` inside ``box`` (display px, shrunk by 1 px)."""
    x0, y0, x1, y1 = box.x0 + 1, box.y0 + 1, box.x1 - 1, box.y1 - 1
    hits, unlabelled = [], 0
    for name, pts, rects in _data(ax):
        inside = int(((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)).sum()) \
            if len(pts) else 0
        inside += sum(1 for r in rects if min(r.x1, x1) > max(r.x0, x0) and min(r.y1, y1) > max(r.y0, y0))
        if inside and name and not name.startswith("_"):
            hits.append(f"{name[:40]!r} ({inside} {'points' if len(pts) else 'bars'})")
        elif inside:
            unlabelled += 1
    if unlabelled:
        hits.append(f"{unlabelled} unlabelled artist{'s' if unlabelled > 1 else ''}")
    return hits


def _all_axes(fig):
    out = []

    def add(ax):
        if ax not in out:
            out.append(ax)
            for child in ax.child_axes:
                add(child)
    for ax in fig.axes:
        add(ax)
    return out


def _insets(axes):
    """``{inset: parent}``: child axes and axes lying inside another axes."""
    out = {}
    for ax in axes:
        for child in ax.child_axes:
            out[child] = ax
    for a in axes:
        for b in axes:
            if a is not b and a not in out and b not in out and a.get_visible() \
                    and b.bbox.contains(a.bbox.x0, a.bbox.y0) and b.bbox.contains(a.bbox.x1, a.bbox.y1) \
                    and a.bbox.width * a.bbox.height < b.bbox.width * b.bbox.height:
                out[a] = b
    return out


def check_figure(fig, style: str = "notebook", display_width_px=None) -> list[str]:
    """Every legibility problem of ``fig`` as shown in ``style``, in plain words.

    Draws the figure (with the rcParams in force, so call it where the
    figure is shown or exported, e.g. inside
    :func:`~workbook.viz.figures.style.use_style`) and reports texts under
    the style's minimum, legend entries whose handle cannot be seen,
    legends or inset axes whose box covers data (see the module docstring
    for what counts as data), and texts of one axes' frame drawn over those
    of another axes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, at the size it is shown or exported at.
    style : {"notebook", "paper", "slides"}
        Display model of :data:`LIMITS`.
    display_width_px : float, optional
        The figure is shown at exactly this width (px), e.g. an explorer's
        image in a fixed-width widget; the notebook's limits apply (px).

    Returns
    -------
    list of str
        One sentence per problem; empty when the figure is legible.

    Raises
    ------
    ParameterError
        For an unknown style or a bad ``display_width_px``.
    """
    model, renderer, factor, texts = _sizes(fig, style, display_width_px)
    axes = [a for a in _all_axes(fig) if a.get_visible()]
    problems = _cut_by_page(fig, model, renderer, texts) if display_width_px is None else []
    problems += _small_texts(model, texts)
    problems += _legend_problems(fig, axes, model, renderer, factor)
    problems += _inset_problems(axes, renderer)
    problems += _text_collisions(texts, renderer)
    return problems


#: Texts that belong to the frame of an axes (title, labels, ticks) and may collide with another axes'.
_FRAME_ROLES = ("title", "x-axis label", "y-axis label", "x tick label", "y tick label", "x-axis offset text",
                "y-axis offset text")


def _text_collisions(texts, renderer) -> list[str]:
    """Frame texts (:data:`_FRAME_ROLES`) of one axes drawn over those of another, twins excepted.

    Two texts collide when their boxes intersect by more than 1 px in both
    directions; twin axes (``twinx``/``twiny``: the same box) are one panel.
    """
    frame = [(t, role, ax, t.get_window_extent(renderer)) for _, t, role, ax in texts
             if role in _FRAME_ROLES and ax is not None]
    out = []
    for i, (t, role, ax, box) in enumerate(frame):
        for u, role_u, ax_u, box_u in frame[i + 1:]:
            if ax_u is ax or ax_u.bbox.bounds == ax.bbox.bounds:      # same axes, or its twin
                continue
            w = min(box.x1, box_u.x1) - max(box.x0, box_u.x0)
            h = min(box.y1, box_u.y1) - max(box.y0, box_u.y0)
            if w > 1.0 and h > 1.0:                                   # more than a pixel each way
                out.append(f"{role} {t.get_text()[:30]!r} of {_axes_name(ax)} overlaps {role_u} "
                           f"{u.get_text()[:30]!r} of {_axes_name(ax_u)}")
    return out


def _cut_by_page(fig, model, renderer, texts) -> list[str]:
    """Texts running off a page of fixed size (slides: ``bbox = "standard"``)."""
    if model.bbox != "standard":
        return []
    page, out = fig.bbox, []
    for _, t, role, ax in texts:
        ext = t.get_window_extent(renderer)
        if ext.x0 < page.x0 - 0.5 or ext.x1 > page.x1 + 0.5 or ext.y0 < page.y0 - 0.5 or ext.y1 > page.y1 + 0.5:
            out.append(f"{role} {t.get_text()[:30]!r} of {_axes_name(ax)} is cut by the edge of the page")
    return out


def _small_texts(model, texts) -> list[str]:
    """Texts under the style's minimum, grouped by role, axes and size."""
    u, small = model.units, {}
    for size, t, role, ax in texts:
        if size < model.min_text - 1e-9:
            small.setdefault((role, _axes_name(ax), round(size, 1)), []).append(t.get_text())
    out = []
    for (role, name, size), strings in small.items():
        shown = ", ".join(repr(s[:30]) for s in strings[:3]) + (f" and {len(strings) - 3} more"
                                                               if len(strings) > 3 else "")
        out.append(f"{role} {shown} of {name} is {size:g} {u} as shown (minimum {model.min_text:g} {u})")
    return out


def _legend_problems(fig, axes, model, renderer, factor) -> list[str]:
    """Legend entries without a visible handle; legends whose box covers data."""
    legends = [(leg, a) for a in axes if (leg := a.get_legend()) is not None and leg.get_visible()]
    legends += [(leg, None) for leg in fig.legends if leg.get_visible()]
    out = []
    for leg, owner in legends:
        where = f"legend of {_axes_name(owner)}"
        for h, t in zip(leg.legend_handles, leg.get_texts()):
            why = _handle_problem(h, factor, model) if h is not None else "no handle"
            if why:
                out.append(f"{where}: entry {t.get_text()!r} has no visible handle ({why})")
        box = leg.get_window_extent(renderer)
        for target in axes:
            hits = _covered(box, target) if target.bbox.overlaps(box) else []
            if hits:
                out.append(f"{where} covers data of {_axes_name(target)}: {', '.join(hits)}")
    return out


def _inset_problems(axes, renderer) -> list[str]:
    """Inset axes whose box covers data of another axes."""
    out = []
    for inset, parent in _insets(axes).items():
        box = inset.get_tightbbox(renderer)
        own = {inset, *inset.child_axes}
        for target in axes:
            hits = _covered(box, target) if target not in own and target.bbox.overlaps(box) else []
            if hits:
                out.append(f"inset {_axes_name(inset)} in {_axes_name(parent)} covers data of "
                           f"{_axes_name(target)}: {', '.join(hits)}")
    return out
