"""The explorers' figure: shown as a PNG in a notebook, moving artists included; blitting steps.

Both explorers draw on an Agg figure without pyplot (no interactive backend,
no ``ipympl``). A plain :class:`matplotlib.figure.Figure` outside pyplot has
no PNG display unless the inline backend happens to be active, and then shows
as ``<Figure size ...>``; a normal full draw also leaves out the *animated*
artists that the Part I explorer moves by blitting. :func:`explorer_figure`
makes a figure that fixes both: it displays as ``image/png``
(``_repr_png_``) and draws its animated artists in every full draw
(``savefig``, display) except while an explorer caches its background.

The blitting steps of the Part I explorer (:mod:`workbook.viz.explorers.explorer_partI`):
:func:`freeze_layout` (first full draw, layout frozen, axis labels pinned),
:func:`panel_cells` (one grid cell per panel), :func:`redraw_cells` (only the
panels whose limits changed) and :func:`render_png` (paste the background,
draw the moving artists, encode).
"""
from __future__ import annotations

import io

import numpy as np

__all__ = ["explorer_figure", "freeze_layout", "panel_cells", "pin_axis_labels", "redraw_cells",
           "render_png"]

_FIGURE_CLASS = None


def _figure_class():
    """The class ``ExplorerFigure``, defined on first use (``matplotlib.figure`` costs ~0.2 s to import)."""
    global _FIGURE_CLASS
    if _FIGURE_CLASS is None:
        from matplotlib.figure import Figure

        class ExplorerFigure(Figure):
            """An Agg figure of an explorer that displays as PNG and draws its moving artists.

            ``blitting`` is True while the explorer caches its background: then,
            as in any matplotlib draw, the animated artists are left out. At any
            other time (``savefig``, display in a notebook, a full
            ``canvas.draw()``) they are drawn over the rest, in z-order.
            """

            blitting = False

            def draw(self, renderer):
                super().draw(renderer)
                if self.blitting:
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
        _FIGURE_CLASS = ExplorerFigure
    return _FIGURE_CLASS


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
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig = _figure_class()(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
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
    """Split a figure of two rows of two panels into one cell per panel, halfway between their tight boxes.

    A panel is redrawn inside its cell only (:func:`redraw_cells`), so its
    tick labels may grow (new limits) without leaving stale pixels behind.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Drawn at least once (the tight boxes need a renderer).
    axes : dict of str to matplotlib.axes.Axes
        The panels by name.
    rows : ((str, str), (str, str))
        Names of the top-left, top-right and of the bottom-left, bottom-right panels.

    Returns
    -------
    dict of str to matplotlib.transforms.Bbox
        Each panel's cell in display coordinates (pixels).
    """
    from matplotlib.transforms import Bbox
    r = fig.canvas.get_renderer()
    tb = {k: a.get_tightbbox(r) for k, a in axes.items()}
    (tl, tr), (bl, br) = rows
    W, H = fig.bbox.width, fig.bbox.height
    mid_top = (tb[tl].x1 + tb[tr].x0) / 2
    mid_bottom = (tb[bl].x1 + tb[br].x0) / 2
    mid_y = (min(tb[tl].y0, tb[tr].y0) + max(tb[bl].y1, tb[br].y1)) / 2
    return {tl: Bbox([[0, mid_y], [mid_top, H]]), tr: Bbox([[mid_top, mid_y], [W, H]]),
            bl: Bbox([[0, 0], [mid_bottom, mid_y]]), br: Bbox([[mid_bottom, 0], [W, mid_y]])}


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
        The PNG image.
    """
    from PIL import Image
    canvas = fig.canvas
    canvas.restore_region(background)
    for ax, artist in artists:
        ax.draw_artist(artist)
    buf = io.BytesIO()
    Image.fromarray(np.asarray(canvas.buffer_rgba())).save(buf, format="png", compress_level=1)
    return buf.getvalue()
