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

import re
import warnings
from pathlib import Path
from typing import Callable

import matplotlib

from ...core.errors import ParameterError
from ...core.files import atomic_path
from ...core.validate import check_names
from . import figs_creep_margin, figs_linear_axis, figs_partI, figs_partI_studies, figs_partII, figs_testbed  # they register figures
from .registry import REGISTRY
from .style import STYLES, use_style

del figs_creep_margin, figs_linear_axis, figs_partI, figs_partI_studies, figs_partII, figs_testbed  # (only the registrations are needed; keeps pyflakes quiet)

__all__ = ["FORMATS", "FIGURE_NOTEBOOKS", "registry", "check_export", "export", "export_notebook",
           "figure_table"]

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
    "partII_fig07_08": "14", "partII_braking": "16", "partII_creep_tradeoff": "16",
}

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
    """Resize ``fig`` for the style: paper keeps the aspect ratio at column width, slides are 16:9."""
    if style == "notebook":
        return
    width, height = STYLES[style]["figure.figsize"]
    if style == "paper":
        w, h = fig.get_size_inches()
        height = width * h / w
    fig.set_size_inches(width, height)
    if style == "slides":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)   # "not compatible with tight_layout" for odd axes
            fig.tight_layout()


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
    import matplotlib.pyplot as plt
    formats, keys, style, dpi = check_export(formats, keys, style, dpi)
    reg = registry()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    with use_style(style), matplotlib.rc_context(_RC):
        for key in keys:
            func, caption = reg[key]
            fig = func().figure
            try:
                _fit(fig, style)
                for fmt in formats:
                    p = out / f"{key}.{fmt}"
                    with atomic_path(p) as tmp:
                        fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
                    paths.append(p)
            finally:
                plt.close(fig)
            if verbose:
                print(f"{key}: {caption}", flush=True)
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


def figure_table(notebooks: dict | None = None, fmt: str = "png") -> str:
    """Markdown table of the registered figures: paper figure, file, notebook, caption.

    Parameters
    ----------
    notebooks : dict, optional
        ``{prefix: file name}`` of the notebooks (default: the ``notebooks/``
        folder of the repository, when present).
    fmt : str
        Extension shown in the file column.

    Returns
    -------
    str
        One row per registered figure, in notebook order.
    """
    if notebooks is None:
        folder = Path(__file__).resolve().parents[3] / "notebooks"
        notebooks = {p.name[:2]: p.name for p in sorted(folder.glob("[0-9][0-9]_*.ipynb"))}
    rows = ["| Paper figure | File | Notebook | Caption |", "| --- | --- | --- | --- |"]
    reg = registry()
    for key in sorted(reg, key=lambda k: (FIGURE_NOTEBOOKS.get(k, "99"), list(reg).index(k))):
        caption, nb = reg[key][1], FIGURE_NOTEBOOKS.get(key, "")
        nb_text = f"`{notebooks.get(nb, nb)}`" if nb else "-"
        rows.append(f"| {_paper_figure(key, caption)} | `{key}.{fmt}` | {nb_text} | {caption.replace('|', '/')} |")
    return "\n".join(rows)
