"""One style for every figure: rcParams, colour roles, export styles and a figure factory.

The colour roles are chosen to stay apart for readers with a colour-vision
deficiency: :func:`palette_distance` simulates protanopia, deuteranopia and
tritanopia (Machado, Oliveira and Fernandes 2009, severity 1) and returns the
smallest CIELAB distance between two roles; ``tests/unit/viz/test_figures_export.py``
keeps it at 20 or more (the former palette reached 11 under deuteranopia).
"""
from __future__ import annotations

import contextlib
import itertools

import matplotlib
import numpy as np

from ...core.errors import ParameterError

__all__ = ["STYLE", "STYLES", "COLORS", "new_figure", "use_style", "active_style", "legend_outside",
           "simulate_cvd", "palette_distance"]

#: rcParams of every workbook figure as the notebooks show it (grid on, medium sizes).
STYLE = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 10,
    "axes.titlesize": 10,
    "legend.fontsize": 8,
    "lines.linewidth": 1.4,
}

#: Export styles of ``python -m workbook figures --style``: ``notebook`` (as shown in the
#: notebooks), ``paper`` (one journal column, 3.5 in wide, small fonts) and ``slides``
#: (16:9, large fonts, thick lines). ``figure.figsize`` is the size every figure is set to
#: on export: paper keeps each figure's aspect ratio at this width (tight bounding box),
#: slides use it as is (the page is exactly 16:9, the layout tightened to fit). The sizes
#: meet :data:`~workbook.viz.figures.legibility.LIMITS` as shown: every text of the paper
#: style is 6 pt or more (``"small"`` = 0.83 x 7.5 pt), of the slides 10.1 pt or more.
STYLES = {
    "notebook": dict(STYLE),
    "paper": {**STYLE, "figure.figsize": (3.5, 2.3), "font.size": 7.5, "axes.titlesize": 7,
              "axes.labelsize": 7, "xtick.labelsize": 6.5, "ytick.labelsize": 6.5, "legend.fontsize": 6.5,
              "lines.linewidth": 1.0, "lines.markersize": 3, "axes.linewidth": 0.6,
              "grid.linewidth": 0.4, "savefig.dpi": 300, "savefig.pad_inches": 0.02},
    "slides": {**STYLE, "figure.figsize": (10.0, 5.625), "font.size": 16, "axes.titlesize": 16,
               "axes.labelsize": 16, "xtick.labelsize": 14, "ytick.labelsize": 14, "legend.fontsize": 12,
               "lines.linewidth": 2.8, "lines.markersize": 8, "axes.linewidth": 1.2,
               "grid.linewidth": 0.8, "savefig.dpi": 150, "savefig.bbox": "standard"},
}

#: Colour roles shared by all figures (Okabe-Ito and Tol colours, checked by :func:`palette_distance`).
COLORS = {
    "main": "#332288", "second": "#e69f00", "third": "#117733", "muted": "#7f7f7f",
    "impulse_i": "#000000", "impulse_ii": "#aa4499", "region": "#88ccee",
}

_ACTIVE = [STYLE]

# Machado et al. (2009), severity 1.0, acting on linear RGB.
_CVD = {
    "protanopia": ((0.152286, 1.052583, -0.204868), (0.114503, 0.786281, 0.099216),
                   (-0.003882, -0.048116, 1.051998)),
    "deuteranopia": ((0.367322, 0.860646, -0.227968), (0.280085, 0.672501, 0.047413),
                     (-0.011820, 0.042940, 0.968881)),
    "tritanopia": ((1.255528, -0.076749, -0.178779), (-0.078411, 0.930809, 0.147602),
                   (0.004733, 0.691367, 0.303900)),
}


@contextlib.contextmanager
def use_style(name: str):
    """Within the block, :func:`new_figure` draws in the export style ``name``.

    Parameters
    ----------
    name : {"notebook", "paper", "slides"}
        A key of :data:`STYLES`.

    Yields
    ------
    dict
        The rcParams of the style.
    """
    if name not in STYLES:
        raise ParameterError(f"style must be one of {sorted(STYLES)}, got {name!r}")
    _ACTIVE.append(STYLES[name])
    try:
        with matplotlib.rc_context(STYLES[name]):
            yield STYLES[name]
    finally:
        _ACTIVE.pop()


def active_style() -> dict:
    """The rcParams :func:`new_figure` uses now (:data:`STYLE` outside :func:`use_style`).

    Returns
    -------
    dict
    """
    return _ACTIVE[-1]


def new_figure(nrows: int = 1, ncols: int = 1, ax=None, **kw):
    """A figure and its axes in the workbook style (or the export style in force).

    Parameters
    ----------
    nrows, ncols : int
        Grid of sub-plots.
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        Draw into these axes instead (a sequence of ``nrows * ncols`` axes
        when the figure has several panels): their figure is returned with them.
    **kw
        Passed to :func:`matplotlib.pyplot.subplots`.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes or ndarray of Axes
        ``ax`` itself when given.

    Raises
    ------
    ParameterError
        If ``ax`` is a sequence of another length than ``nrows * ncols``.
    """
    import matplotlib.pyplot as plt
    if ax is not None:
        if nrows * ncols == 1:
            return ax.figure, ax
        panels = list(ax)
        if len(panels) != nrows * ncols:
            raise ParameterError(f"axes must be {nrows * ncols} axes for this figure, got {len(panels)}")
        return panels[0].figure, ax
    # Resolve the backend outside the style context: IPython's inline backend switches
    # interactive mode on when it loads; loaded inside the rc_context, that switch is undone
    # on exit and every later figure of the notebook stays hidden.
    plt.draw_if_interactive()
    with matplotlib.rc_context(active_style()):
        fig, axes = plt.subplots(nrows, ncols, **kw)
    return fig, axes


def legend_outside(ax, **kw):
    """A legend right of the axes, top-aligned: for axes whose data leave no free corner.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes whose labelled artists the legend lists.
    **kw
        Passed to :meth:`matplotlib.axes.Axes.legend` (e.g. ``handles``).

    Returns
    -------
    matplotlib.legend.Legend
    """
    return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kw)


def _linear(rgb):
    rgb = np.asarray(rgb, dtype=float)
    return np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)


def _lab(linear_rgb):
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                    [0.0193, 0.1192, 0.9505]]) @ np.clip(linear_rgb, 0.0, 1.0)
    xyz = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def simulate_cvd(color: str, kind: str | None) -> np.ndarray:
    """CIELAB coordinates of ``color`` as seen with a colour-vision deficiency.

    Parameters
    ----------
    color : str
        A matplotlib colour (e.g. ``"#332288"``).
    kind : {None, "protanopia", "deuteranopia", "tritanopia"}
        ``None`` for normal vision; otherwise the Machado et al. (2009)
        simulation at full severity.

    Returns
    -------
    ndarray, shape (3,)
        ``L*, a*, b*`` (D65 white).
    """
    if kind is not None and kind not in _CVD:
        raise ParameterError(f"kind must be None or one of {sorted(_CVD)}, got {kind!r}")
    lin = _linear(matplotlib.colors.to_rgb(color))
    if kind is not None:
        lin = np.asarray(_CVD[kind]) @ lin
    return _lab(lin)


def palette_distance(colors=None) -> dict:
    """Smallest CIELAB distance (Delta E 1976) between two colour roles, per kind of vision.

    Parameters
    ----------
    colors : dict, optional
        ``{role: colour}`` (default :data:`COLORS`).

    Returns
    -------
    dict
        ``{kind: (distance, role_a, role_b)}`` for ``"normal"`` and each
        simulated deficiency.
    """
    colors = COLORS if colors is None else colors
    out = {}
    for kind in (None, *_CVD):
        lab = {role: simulate_cvd(c, kind) for role, c in colors.items()}
        out[kind or "normal"] = min((float(np.linalg.norm(lab[a] - lab[b])), a, b)
                                    for a, b in itertools.combinations(lab, 2))
    return out


class FigurePlot:
    """What a figure function drew: the figure, its axes and the artists it added.

    In python-control's ``ControlPlot`` style: figure functions return this
    object instead of a bare figure, so a caller can restyle the lines or
    markers they drew (``plot.artists``) or save the figure (``plot.savefig``).
    In a notebook it shows the figure once: a figure made with pyplot is shown
    by the inline backend at the end of the cell; any other figure (e.g.
    drawn into an ``Agg`` canvas) is shown as a PNG here.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure.
    axes : list of Axes
        The axes the function drew into.
    artists : list of Artist
        Lines, collections, patches, texts and images the function added, in
        drawing order.
    """

    def __init__(self, figure, axes, artists):
        self.figure = figure
        self.axes = list(axes)
        self.artists = list(artists)

    def savefig(self, *args, **kwargs):
        """Save the figure (``Figure.savefig``).

        Parameters
        ----------
        *args, **kwargs
            Passed to :meth:`matplotlib.figure.Figure.savefig`.

        Returns
        -------
        None
        """
        return self.figure.savefig(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<FigurePlot: {len(self.axes)} axes, {len(self.artists)} artists>"

    def _ipython_display_(self):
        import io

        import matplotlib.pyplot as plt
        from IPython.display import Image, display
        number = getattr(self.figure, "number", None)
        if number is not None and plt.fignum_exists(number) and "inline" in matplotlib.get_backend():
            return                      # the inline backend shows the figure at the end of the cell
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png")
        display(Image(buf.getvalue()))


def _children(axes) -> list:
    return [c for ax in axes for c in (list(ax.lines) + list(ax.collections) + list(ax.patches)
                                       + list(ax.texts) + list(ax.images))]


def figure_function(func):
    """Decorator: make a figure function return a :class:`FigurePlot`.

    The wrapped function may return a figure or a :class:`FigurePlot` (of a
    helper it called); the artists it added are those present after the call
    that were not there before (all of them for a new figure).

    Parameters
    ----------
    func : callable
        A figure function taking ``ax=`` or ``axes=``.

    Returns
    -------
    callable
        The wrapped function.
    """
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        given = kwargs.get("ax", None)
        given = kwargs.get("axes", None) if given is None else given
        before_axes = list(np.ravel([given])) if given is not None else []
        known = {id(a) for a in _children([a.figure for a in before_axes][0].axes)} if before_axes else set()
        out = func(*args, **kwargs)
        fig = out.figure if isinstance(out, FigurePlot) else out
        axes = before_axes or list(fig.axes)
        new = [a for a in _children(fig.axes) if id(a) not in known]
        return FigurePlot(fig, axes, new)
    return wrapper
