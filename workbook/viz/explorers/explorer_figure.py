"""The explorers' figure: shown as a PNG in a notebook, moving artists included; blitting steps.

Both explorers draw on an Agg figure without pyplot (no interactive backend,
no ``ipympl``). A plain :class:`matplotlib.figure.Figure` outside pyplot has
no PNG display unless the inline backend happens to be active, and then shows
as ``<Figure size ...>``; a normal full draw also leaves out the *animated*
artists that the Part I explorer moves by blitting. :func:`explorer_figure`
makes a figure that fixes both: it displays as ``image/png``
(``_repr_png_``) and draws its animated artists in every full draw
(``savefig``, display) except while an explorer caches its background.

Its canvas keeps every text it has rasterised (string, font, colour, angle)
and pastes the pixels when the same text is drawn again, on a whole pixel:
matplotlib lays out and renders text glyph by glyph, about 1.5 ms per tick
label, most of the time an axis takes to redraw when its limits change.

The blitting steps of the Part I explorer (:mod:`workbook.viz.explorers.explorer_partI`):
:func:`freeze_layout` (first full draw, layout frozen, axis labels pinned),
:func:`panel_cells` (one grid cell per panel), :func:`redraw_cells` (only the
panels whose limits changed) and :func:`render_png` (paste the background,
draw the moving artists, encode: :func:`encode_png`, unfiltered rows and the
fastest deflate; Pillow's encoder was most of the cost of an update).
"""
from __future__ import annotations

import collections
import io
import math
import struct
import zlib

import numpy as np

__all__ = ["encode_png", "explorer_figure", "freeze_layout", "panel_cells", "pin_axis_labels",
           "redraw_cells", "render_png"]

#: Rasterised texts kept per canvas (oldest dropped first); a few kB each.
TEXTS_KEPT = 2000

_FIGURE_CLASS = None


def _figure_class():
    """``(ExplorerFigure, ExplorerCanvas)``, defined on first use (``matplotlib.figure`` costs ~0.2 s to import)."""
    global _FIGURE_CLASS
    if _FIGURE_CLASS is None:
        from matplotlib.figure import Figure

        class ExplorerFigure(Figure):
            """An Agg figure of an explorer that displays as PNG and draws its moving artists.

            ``blitting`` is True while the explorer caches its background: then,
            as in any matplotlib draw, the animated artists are left out. A full
            ``canvas.draw()`` draws them over the rest, in z-order; while saving
            (``savefig``, display in a notebook) matplotlib's axes draw them
            themselves, so they are not drawn a second time.
            """

            blitting = False

            def draw(self, renderer):
                super().draw(renderer)
                if self.blitting or self.canvas.is_saving():   # saving: the axes drew them already
                    return
                for ax in self.axes:
                    moving = [a for a in ax.get_children() if a.get_animated() and a.get_visible()]
                    for artist in sorted(moving, key=lambda a: a.get_zorder()):
                        artist.draw(renderer)

            def _repr_png_(self) -> bytes:
                """The figure as PNG bytes, for IPython's display (``image/png``)."""
                buf = io.BytesIO()
                self.canvas.print_png(buf)
                return buf.getvalue()

        ExplorerFigure.__module__ = __name__
        _FIGURE_CLASS = ExplorerFigure, _canvas_class()
    return _FIGURE_CLASS


def _canvas_class():
    """The Agg canvas class of the explorers, whose renderer keeps rasterised texts."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg

    class TextCachingRenderer(RendererAgg):
        """An Agg renderer that rasterises each distinct text once and pastes it afterwards.

        A text is rendered on a transparent scratch canvas at a whole pixel,
        cropped and kept under (string, font, angle, colour, antialiasing);
        every draw of it, the first included, pastes those pixels at the
        nearest whole pixel, so a text looks the same wherever it comes from.
        """

        def __init__(self, width, height, dpi):
            super().__init__(width, height, dpi)
            self._texts = collections.OrderedDict()

        def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
            key = (s, hash(prop), float(angle), ismath, tuple(gc.get_rgb()), gc.get_alpha(),
                   gc.get_antialiased(), self.dpi)
            hit = self._texts.get(key)
            if hit is None:
                hit = self._texts[key] = self._rasterise(gc, s, prop, angle, ismath, mtext)
                if len(self._texts) > TEXTS_KEPT:
                    self._texts.popitem(last=False)
            image, dx, dy = hit
            if image is None:
                return
            paste = self.new_gc()
            paste.copy_properties(gc)
            paste.set_alpha(1.0)        # the text's own alpha is in the pixels already
            # draw_image takes the lower-left corner (y up) and the rows from the bottom
            self.draw_image(paste, round(x) + dx, self.height - (round(y) + dy + image.shape[0]),
                            image[::-1])
            paste.restore()

        def _rasterise(self, gc, s, prop, angle, ismath, mtext):
            """``(RGBA pixels, dx, dy)``: the text drawn at a whole pixel, cropped; offsets y down."""
            w, h, _ = self.get_text_width_height_descent(s, prop, ismath)
            r = int(math.ceil(math.hypot(w, h))) + 4
            scratch = RendererAgg(2 * r, 2 * r, self.dpi)
            pen = scratch.new_gc()
            pen.copy_properties(gc)
            pen.set_clip_rectangle(None)
            pen.set_clip_path(None)
            RendererAgg.draw_text(scratch, pen, r, r, s, prop, angle, ismath=ismath, mtext=mtext)
            pen.restore()
            pixels = np.asarray(scratch.buffer_rgba())
            rows, cols = np.flatnonzero(pixels[..., 3].any(axis=1)), np.flatnonzero(pixels[..., 3].any(axis=0))
            if not rows.size:
                return None, 0, 0
            crop = pixels[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1].copy()
            return crop, int(cols[0]) - r, int(rows[0]) - r

    class ExplorerCanvas(FigureCanvasAgg):
        """The Agg canvas of an explorer figure: its renderer is a ``TextCachingRenderer``."""

        def get_renderer(self):
            w, h = self.get_width_height(physical=True)
            key = w, h, self.figure.dpi
            if getattr(self, "_lastKey", None) != key:
                self.renderer = TextCachingRenderer(w, h, self.figure.dpi)
                self._lastKey = key
            return self.renderer

    ExplorerCanvas.__module__ = TextCachingRenderer.__module__ = __name__
    return ExplorerCanvas


def explorer_figure(figsize: tuple[float, float], dpi: float):
    """A new explorer figure with its Agg canvas and the constrained layout.

    Parameters
    ----------
    figsize : (float, float)
        Width and height (inch).
    dpi : float
        Resolution (pixels per inch).

    Returns
    -------
    matplotlib.figure.Figure
        An ``ExplorerFigure`` (see the module docstring).
    """
    figure_class, canvas_class = _figure_class()
    fig = figure_class(figsize=figsize, dpi=dpi, layout="constrained")
    canvas_class(fig)
    return fig


def pin_axis_labels(axes) -> None:
    """Fix every axis label where the last draw put it (``set_label_coords``).

    Matplotlib otherwise re-measures all tick labels on every draw to place
    the axis labels (about 4 ms per axis): with the layout frozen the labels
    may as well stay put.

    Parameters
    ----------
    axes : iterable of matplotlib.axes.Axes
    """
    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            anchor = axis.label.get_transform().transform(axis.label.get_position())
            axis.set_label_coords(*ax.transAxes.inverted().transform(anchor))


def freeze_layout(fig, axes) -> None:
    """Draw the figure without its moving artists, freeze the layout, pin the axis labels.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        An :func:`explorer_figure`.
    axes : iterable of matplotlib.axes.Axes
        The axes whose labels are pinned.
    """
    fig.blitting = True    # the background leaves the moving artists out
    try:
        fig.canvas.draw()
        fig.set_layout_engine("none")  # no re-layout per update
        fig.canvas.draw()
    finally:
        fig.blitting = False
    pin_axis_labels(axes)


def panel_cells(fig, axes: dict, rows) -> dict:
    """Split a figure of rows of panels into one cell per panel, halfway between their tight boxes.

    A panel is redrawn inside its cell only (:func:`redraw_cells`), so its
    tick labels may grow (new limits) without leaving stale pixels behind.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Drawn at least once (the tight boxes need a renderer).
    axes : dict of str to matplotlib.axes.Axes
        The panels by name.
    rows : sequence of sequence of str
        The names of the panels of each row, top row first, left to right.

    Returns
    -------
    dict of str to matplotlib.transforms.Bbox
        Each panel's cell in display coordinates (pixels).
    """
    from matplotlib.transforms import Bbox
    r = fig.canvas.get_renderer()
    tb = {k: a.get_tightbbox(r) for k, a in axes.items()}
    W, H = fig.bbox.width, fig.bbox.height
    # horizontal cuts between the rows, then vertical cuts between the panels of each row
    cuts = [H] + [(min(tb[k].y0 for k in upper) + max(tb[k].y1 for k in lower)) / 2
                  for upper, lower in zip(rows[:-1], rows[1:])] + [0.0]
    cells = {}
    for row, top, bottom in zip(rows, cuts[:-1], cuts[1:]):
        xs = [0.0] + [(tb[a].x1 + tb[b].x0) / 2 for a, b in zip(row[:-1], row[1:])] + [W]
        for name, left, right in zip(row, xs[:-1], xs[1:]):
            cells[name] = Bbox([[left, bottom], [right, top]])
    return cells


def redraw_cells(fig, cells: dict, axes: dict, names) -> None:
    """Clear the grid cells of the panels ``names`` and draw their axes again (no moving artists).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    cells : dict of str to matplotlib.transforms.Bbox
        Each panel's cell in display coordinates (pixels).
    axes : dict of str to matplotlib.axes.Axes
        The panels by name.
    names : iterable of str
        Panels to redraw.
    """
    from matplotlib.patches import Rectangle
    r = fig.canvas.get_renderer()
    for k in names:
        box = cells[k]
        blank = Rectangle((box.x0, box.y0), box.width, box.height, transform=None,
                          facecolor=fig.get_facecolor(), edgecolor="none")
        blank.set_figure(fig)
        blank.draw(r)
        axes[k].draw(r)


def encode_png(rgba) -> bytes:
    """PNG bytes of an RGBA canvas buffer: rows unfiltered, deflate at its fastest level.

    About three times as fast as Pillow's encoder on an explorer figure
    (Pillow filters every row, which is most of its time) for a file about as
    small: the figure is mostly flat colour, which deflate packs well
    unfiltered. The alpha channel is kept: dropping it would cost a strided
    copy, more than deflating it (it is constant).

    Parameters
    ----------
    rgba : ndarray, shape (height, width, 4), uint8
        The pixels (``canvas.buffer_rgba()``).

    Returns
    -------
    bytes
        A PNG image (8-bit RGBA).
    """
    h, w = rgba.shape[:2]
    raw = np.empty((h, 1 + 4 * w), np.uint8)        # each row: filter byte 0 (none), then R G B A ...
    raw[:, 0] = 0
    raw[:, 1:] = rgba.reshape(h, 4 * w)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)   # 8 bits, RGBA, deflate, adaptive filters, no interlace
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw.data, 1))
            + chunk(b"IEND", b""))


def render_png(fig, background, artists) -> bytes:
    """Paste ``background``, draw the moving ``artists`` over it, encode the canvas as PNG.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    background : BufferRegion
        A cached region of the whole figure (``canvas.copy_from_bbox``).
    artists : iterable of (Axes, Artist)
        The moving artists and their axes, in drawing order.

    Returns
    -------
    bytes
        The PNG image (:func:`encode_png`).
    """
    canvas = fig.canvas
    canvas.restore_region(background)
    for ax, artist in artists:
        ax.draw_artist(artist)
    return encode_png(np.asarray(canvas.buffer_rgba()))
