"""The registry of exportable figures: each is registered under the paper figure it reproduces."""
from __future__ import annotations

from typing import Callable
from ...core.errors import ParameterError

__all__ = ["register", "REGISTRY"]

#: ``{key: (function, caption)}`` in registration order; filled by the figure modules.
REGISTRY: dict[str, tuple[Callable, str]] = {}


def register(key: str, caption: str):
    """Decorator: register a figure function (callable without arguments) under ``key``.

    Parameters
    ----------
    key : str
        File stem of the export, e.g. ``"partI_fig06"``; unique.
    caption : str
        One line shown by the exporter (and used as alt text).

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.
    """
    def deco(func):
        if key in REGISTRY:
            raise ParameterError(f"figure key {key!r} registered twice")
        REGISTRY[key] = (func, caption)
        return func
    return deco
