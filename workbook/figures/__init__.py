"""Figures of the workbook: one style, one registry, one exporter.

Every figure of a notebook comes from a function in this package, so that
``python -m workbook figures --out DIR`` can export it for slides. A figure
function computes nothing itself beyond what it plots: it takes result objects
of the simulators (or computes them with the documented defaults when called
without arguments), accepts an optional ``ax`` (or ``axes``) and returns the
:class:`matplotlib.figure.Figure`.

Figures that the exporter writes are registered with :func:`register` under
the paper figure they reproduce, e.g. ``partI_fig06``; the file is named after
that key.

Sub-modules: :mod:`workbook.figures.partI` (impulse paper),
:mod:`workbook.figures.case_study` (its linear-axis case study, virtual),
:mod:`workbook.figures.partII` (LP paper).
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import matplotlib

from .._checks import check_names

__all__ = ["STYLE", "COLORS", "register", "registry", "new_figure", "export"]

#: rcParams of every workbook figure (slide-friendly sizes, grid on).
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

#: Colour roles shared by all figures.
COLORS = {
    "main": "#1f4e79", "second": "#c55a11", "third": "#548235", "muted": "#7f7f7f",
    "impulse_i": "#c00000", "impulse_ii": "#7030a0", "region": "#9dc3e6",
}

_REGISTRY: dict[str, tuple[Callable, str]] = {}


def register(key: str, caption: str):
    """Decorator: register a figure function (called without arguments) under ``key``."""
    def deco(func):
        if key in _REGISTRY:
            raise ValueError(f"figure key {key!r} registered twice")
        _REGISTRY[key] = (func, caption)
        return func
    return deco


def registry() -> dict[str, tuple[Callable, str]]:
    """All registered figures ``{key: (function, caption)}``, in registration order."""
    from . import case_study, partI, partII  # noqa: F401  (they register their figures)
    return dict(_REGISTRY)


def new_figure(nrows: int = 1, ncols: int = 1, ax=None, **kw):
    """Return ``(fig, axes)`` in the workbook style; reuse ``ax`` if given."""
    import matplotlib.pyplot as plt
    if ax is not None:
        return ax.figure, ax
    with matplotlib.rc_context(STYLE):
        fig, axes = plt.subplots(nrows, ncols, **kw)
    return fig, axes


def export(out: str | Path, formats=("png",), keys=None, verbose: bool = True) -> list[Path]:
    """Write registered figures to ``out`` as ``<key>.<format>``; return the paths."""
    import matplotlib.pyplot as plt
    formats = check_names(formats, ("png", "pdf", "svg"), "format")
    reg = registry()
    keys = list(reg) if keys is None else check_names(keys, reg, "figure keys")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    with matplotlib.rc_context(STYLE):
        for key in keys:
            func, caption = reg[key]
            fig = func()
            for fmt in formats:
                p = out / f"{key}.{fmt}"
                fig.savefig(p, metadata=None if fmt == "png" else {})
                paths.append(p)
            plt.close(fig)
            if verbose:
                print(f"{key}: {caption}")
    return paths
