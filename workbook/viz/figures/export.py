"""Export registered figures for slides and papers (``python -m workbook figures``).

Every figure is drawn in an export style of :data:`~workbook.viz.figures.style.STYLES`
(``notebook``, ``paper`` or ``slides``) and written as PNG, PDF and/or SVG.
The files are byte-reproducible (no creation dates, no software tag, a fixed
SVG hash salt) and written atomically: each is saved to a temporary file in the
output folder and renamed into place, so an interrupted export leaves every
existing file as it was and no partial file behind. Arguments are checked
before any figure is drawn.
"""
from __future__ import annotations

import contextlib
import re
from pathlib import Path
from typing import Callable

import matplotlib

from ...core.errors import ParameterError
from ...core.files import atomic_path
from ...core.validate import check_names
from . import figs_creep_margin, figs_lab, figs_linear_axis, figs_partI, figs_partI_studies, figs_partII, figs_testbed  # they register figures
from .registry import REGISTRY
from .style import STYLES, use_style

del figs_creep_margin, figs_lab, figs_linear_axis, figs_partI, figs_partI_studies, figs_partII, figs_testbed  # (only the registrations are needed; keeps pyflakes quiet)

__all__ = ["FORMATS", "FIGURE_NOTEBOOKS", "THUMBNAILS", "registry", "check_export", "drawn", "export",
           "export_notebook", "export_thumbnails", "figure_table"]

#: File formats of an export.
FORMATS = ("png", "pdf", "svg")

#: The notebook (file-name prefix) that shows each registered figure.
FIGURE_NOTEBOOKS = {
    "partI_fig01": "01", "partI_fig02": "02", "partI_fig03": "02", "partI_fig04": "02",
    "partI_fig05": "03", "partI_design_region": "03", "partI_threshold": "03", "partI_regimes": "03",
    "partI_ideal_vs_sampled": "03", "partI_fig06": "04",
    "partI_fig09_virtual": "05", "partI_fig10_11_virtual": "05", "partI_pulse_width": "06",
    "partI_sampling_rate": "06", "partI_noise_detector": "06", "partI_fig08_virtual": "07",
    "partII_friction_law": "08", "partII_stickslip": "08", "partII_pwc": "08", "partII_coast_floor": "09",
    "partII_fig02a": "10", "partII_miss_vs_tf": "10", "partII_verification": "10", "partII_verification_5ms": "10",
    "partII_fig02b": "11", "partII_stiffness_sweep": "11", "partII_tableI_sweep": "11",
    "partII_fig03": "14", "partII_fig04": "14", "partII_fig05": "14", "partII_fig06": "14",
    "partII_fig07_08": "14", "partII_braking": "16", "partII_creep_tradeoff": "16", "lab_lp_playback": "17",
}

#: Folder of the README's thumbnails, relative to the repository root.
THUMBNAILS = "docs/img/figures"

# Byte-reproducible output: no dates, no software/version tag.
_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
             "svg": {"Date": None, "Creator": None}}
_RC = {"svg.hashsalt": "workbook", "pdf.compression": 6, "svg.fonttype": "path"}


def registry() -> dict[str, tuple[Callable, str]]:
    """All registered figures.

    Returns
    -------
    dict
        ``{key: (function, caption)}``, in registration order.
    """
    return dict(REGISTRY)


def check_export(formats=("png",), keys=None, style: str = "notebook", dpi=None):
    """Check the arguments of :func:`export` (done before any figure is drawn).

    Parameters
    ----------
    formats, keys, style, dpi
        As in :func:`export`.

    Returns
    -------
    tuple
        ``(formats, keys, style, dpi)``: lists, with ``keys`` resolved to all
        registered keys when ``None``.

    Raises
    ------
    ParameterError
        For no format, an unknown format, key or style, or a bad ``dpi``.
    """
    if isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    formats = check_names(formats, FORMATS, "format")
    if not formats:
        raise ParameterError(f"format names no format; give some of {list(FORMATS)}")
    reg = registry()
    keys = list(reg) if keys is None else check_names(keys, reg, "figure keys")
    if not keys:
        raise ParameterError("figure keys names no figure")
    if style not in STYLES:
        raise ParameterError(f"style must be one of {list(STYLES)}, got {style!r}")
    if dpi is not None and (isinstance(dpi, bool) or not isinstance(dpi, (int, float))
                            or not 10 <= dpi <= 2400):
        raise ParameterError(f"dpi must be a number in [10, 2400], got {dpi!r}")
    return formats, keys, style, dpi


def _fit(fig, style: str):
    """Resize ``fig`` for the style: paper keeps the aspect ratio at column width, slides are 16:9.

    Titles wrap at the page edge; slides are laid out by matplotlib's
    constrained layout (fitting legends outside the axes on the page). A paper figure whose drawn area (tight box:
    legends right of the axes, long labels) is wider than the column is
    narrowed until it fits, so it is printed at its size, not scaled down.
    """
    if style == "notebook":
        return
    width, height = STYLES[style]["figure.figsize"]
    if style == "paper":
        w, h = fig.get_size_inches()
        height = width * h / w
    fig.set_size_inches(width, height)
    for ax in fig.axes:
        for title in (ax.title, ax._left_title, ax._right_title):
            title.set_wrap(True)
    if style == "slides":
        fig.set_layout_engine("constrained")               # makes room for outside legends and wrapped titles
        return
    if _legend_below_figure(fig):                          # a column has no room beside the axes
        fig.set_layout_engine("constrained")
    pad = 2 * STYLES[style]["savefig.pad_inches"]
    for _ in range(4):                                     # the legend's width does not shrink with the figure
        fig.canvas.draw()
        drawn = fig.get_tightbbox(fig.canvas.get_renderer()).width + pad
        if drawn <= width * 1.005:
            break
        fig.set_size_inches(fig.get_size_inches()[0] - (drawn - width), height)


def _legend_below_figure(fig) -> bool:
    """Move the legend right of its axes (:func:`~workbook.viz.figures.style.legend_outside`) below the figure.

    Beside the axes it would leave them a fraction of the 3.5 in column
    (the paper export narrows the figure until it fits). The legends of a
    panel and its twin become one; figures with such legends on several
    panels keep them (their panels are then narrowed).

    Returns
    -------
    bool
        True if a legend was moved.
    """
    outside = []
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None and leg.get_visible():
            x0 = leg.get_bbox_to_anchor().transformed(ax.transAxes.inverted()).x0
            if x0 >= 1.0:
                outside.append((ax, leg))
    if not outside or len({ax.bbox.bounds for ax, _ in outside}) != 1:    # one panel (or it and its twin)
        return False
    handles, labels, titles = [], [], []
    for _, leg in outside:
        handles += leg.legend_handles
        labels += [t.get_text() for t in leg.get_texts()]
        titles.append(leg.get_title().get_text())
        leg.remove()
    two = len(labels) > 3 and max(len(x) for x in labels) <= 24            # two columns when they fit
    fig.legend(handles, labels, title=" / ".join(t for t in titles if t) or None, loc="outside lower center",
               ncol=2 if two else 1, frameon=False)
    return True


@contextlib.contextmanager
def drawn(key: str, style: str = "notebook"):
    """The registered figure ``key`` as :func:`export` draws it for ``style``, closed on exit.

    Within the block the style's rcParams (and the export's) are in force,
    as when the export saves the figure.

    Parameters
    ----------
    key : str
        A registered figure key.
    style : {"notebook", "paper", "slides"}
        Export style.

    Yields
    ------
    matplotlib.figure.Figure
        The figure, resized for the style.

    Raises
    ------
    ParameterError
        For an unknown key or style.
    """
    import matplotlib.pyplot as plt
    _, (key,), style, _ = check_export(keys=[key], style=style)
    with use_style(style), matplotlib.rc_context(_RC):
        fig = registry()[key][0]().figure
        try:
            _fit(fig, style)
            yield fig
        finally:
            plt.close(fig)


def export(out: str | Path, formats=("png",), keys=None, style: str = "notebook", dpi=None,
           verbose: bool = True) -> list[Path]:
    """Write registered figures to ``out`` as ``<key>.<format>``.

    Parameters
    ----------
    out : str or Path
        Output folder (created if needed).
    formats : sequence of {"png", "pdf", "svg"} or str
        File formats (a comma-separated string is accepted).
    keys : sequence of str, optional
        Figure keys (default: all registered).
    style : {"notebook", "paper", "slides"}
        Export style (:data:`~workbook.viz.figures.style.STYLES`): sizes, fonts and line widths.
    dpi : float, optional
        Resolution of PNG files (default: the style's ``savefig.dpi``).
    verbose : bool
        Print one line per figure.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ParameterError
        For bad arguments, before any figure is drawn.
    """
    formats, keys, style, dpi = check_export(formats, keys, style, dpi)
    reg = registry()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for key in keys:
        with drawn(key, style) as fig:
            for fmt in formats:
                p = out / f"{key}.{fmt}"
                with atomic_path(p) as tmp:
                    fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
                paths.append(p)
        if verbose:
            print(f"{key}: {reg[key][1]}", flush=True)
    return paths


def export_notebook(notebook: str, out: str | Path = "figures", formats=("png", "pdf"),
                    style: str = "paper", dpi=None, verbose: bool = True) -> list[Path]:
    """Export the registered figures that one notebook shows (one call from inside it).

    Parameters
    ----------
    notebook : str
        Its file-name prefix, e.g. ``"10"`` or ``"10_minimum_time_bisection"``.
    out, formats, style, dpi, verbose
        As in :func:`export`.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ParameterError
        If no registered figure belongs to ``notebook``.
    """
    m = re.match(r"\d+", str(notebook))
    if not m:
        raise ParameterError(f"notebook must start with its number, e.g. '10', got {notebook!r}")
    keys = [k for k in registry() if FIGURE_NOTEBOOKS.get(k) == m.group()]
    if not keys:
        known = sorted(set(FIGURE_NOTEBOOKS.values()))
        raise ParameterError(f"no registered figure belongs to notebook {notebook!r}; those with figures: {known}")
    return export(out, formats=formats, keys=keys, style=style, dpi=dpi, verbose=verbose)


def export_thumbnails(out: str | Path = THUMBNAILS, keys=None, width: int = 320, colors: int = 96,
                      verbose: bool = True) -> list[Path]:
    """Write a small PNG of each registered figure, as the notebook shows it, for the README's table.

    The notebook-style figure is rendered at its dpi (tight box), scaled to
    ``width`` (Lanczos), reduced to a palette of ``colors`` colours and saved
    optimised; the bytes are reproducible.

    Parameters
    ----------
    out : str or Path
        Output folder (created if needed); relative paths are taken from the
        current folder (default :data:`THUMBNAILS`).
    keys : sequence of str, optional
        Figure keys (default: all registered).
    width : int
        Width of each thumbnail (px), in [64, 1024].
    colors : int
        Palette size, in [16, 256].
    verbose : bool
        Print one line per thumbnail with its size.

    Returns
    -------
    list of Path
        The files written, ``<key>.png``.

    Raises
    ------
    ParameterError
        For an unknown key or a width or palette size out of range.
    """
    import io

    from PIL import Image
    _, keys, _, _ = check_export(keys=keys)
    for name, value, lo, hi in (("width", width, 64, 1024), ("colors", colors, 16, 256)):
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise ParameterError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for key in keys:
        buf = io.BytesIO()
        with drawn(key, "notebook") as fig:
            fig.savefig(buf, format="png", dpi=fig.dpi, metadata=_METADATA["png"])
        img = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
        img = img.resize((width, max(1, round(img.height * width / img.width))), Image.Resampling.LANCZOS)
        img = img.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        p = out / f"{key}.png"
        with atomic_path(p) as tmp:
            img.save(tmp, format="png", optimize=True)
        paths.append(p)
        if verbose:
            print(f"{p}: {p.stat().st_size / 1024:.0f} KB", flush=True)
    return paths


def _paper_figure(key: str, caption: str) -> str:
    eq = re.match(r"Eqs?\. \(\d+\)", caption)
    if eq:
        return f"Part {re.match(r'part(I+)_', key).group(1)} {eq.group()}"
    m = re.match(r"part(I+)_fig(\d+)([a-z]?)(?:_(\d+))?(_virtual)?$", key)
    if not m:
        return "ours"
    part, a, sub, b, virtual = m.groups()
    label = f"Fig. {int(a)}{f'({sub})' if sub else ''}" if not b else f"Figs. {int(a)}-{int(b)}"
    return f"Part {part} {label}{' (virtual testbed)' if virtual or part == 'II' and int(a) > 2 else ''}"


def figure_table(notebooks: dict | None = None, fmt: str = "png", thumbnails: str = THUMBNAILS) -> str:
    """Markdown table of the registered figures: paper figure, file, notebook, caption, thumbnail.

    Parameters
    ----------
    notebooks : dict, optional
        ``{prefix: file name}`` of the notebooks (default: the ``notebooks/``
        folder of the repository, when present).
    fmt : str
        Extension shown in the file column.
    thumbnails : str
        Folder of the thumbnails (:func:`export_thumbnails`) relative to the
        README: each row shows ``<thumbnails>/<key>.png``, linked to the file.

    Returns
    -------
    str
        One row per registered figure, in notebook order.
    """
    if notebooks is None:
        folder = Path(__file__).resolve().parents[3] / "notebooks"
        notebooks = {p.name[:2]: p.name for p in sorted(folder.glob("[0-9][0-9]_*.ipynb"))}
    rows = ["| Paper figure | File | Notebook | Caption | Thumbnail |", "| --- | --- | --- | --- | --- |"]
    reg = registry()
    for key in sorted(reg, key=lambda k: (FIGURE_NOTEBOOKS.get(k, "99"), list(reg).index(k))):
        caption, nb = reg[key][1], FIGURE_NOTEBOOKS.get(key, "")
        nb_text = f"`{notebooks.get(nb, nb)}`" if nb else "-"
        thumb = f"{thumbnails}/{key}.png"
        rows.append(f"| {_paper_figure(key, caption)} | `{key}.{fmt}` | {nb_text} | {caption.replace('|', '/')} "
                    f"| [![{key}]({thumb})]({thumb}) |")
    return "\n".join(rows)

