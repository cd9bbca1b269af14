"""Lazy package faces: a package's public names, imported from their home modules on first use.

A layer's ``__init__`` lists its public names by home module (``_EXPORTS``,
written like the import lines of an eager face) and calls :func:`lazy_face`,
which makes the module's ``__getattr__`` and ``__dir__`` (PEP 562). ``from
workbook.partII import load_two_mass`` then imports the parameters and the
plant only, not the LP, the MILP or the experiments; every name still has one
home module, and ``__all__``, ``dir()``, ``help()`` and ``import *`` work as
with eager imports. ``tests/meta/test_architecture.py`` reads the
``_EXPORTS`` tables, so the face's imports count in the layer rules.
"""
from __future__ import annotations

from importlib import import_module

__all__ = ["lazy_face"]


def lazy_face(namespace: dict, exports: dict, submodules=frozenset()):
    """The ``__getattr__`` and ``__dir__`` of a package whose names are imported when first asked for.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()`` (its ``__name__`` and, if any, ``__all__``);
        a name, once imported, is kept there.
    exports : dict
        Home module (relative, e.g. ``".lp.search"``) -> the public names it holds.
    submodules : collection of str
        The package's own modules and sub-packages, attributes too (imported when asked for).

    Returns
    -------
    tuple
        ``(__getattr__, __dir__)``, to be bound to those names in the package.

    Raises
    ------
    ValueError
        If a name is listed under two home modules, or ``__all__`` and ``exports`` disagree.
    """
    package = namespace["__name__"]
    home = {}
    for module, names in exports.items():
        for name in names:
            if name in home:
                raise ValueError(f"{package}: {name!r} listed under {home[name]!r} and {module!r}")
            home[name] = module
    public = namespace.get("__all__")
    if public is not None and sorted(public) != sorted(home):
        raise ValueError(f"{package}: __all__ and the exports differ by {sorted(set(public) ^ set(home))}")
    submodules = frozenset(submodules)

    def __getattr__(name: str):
        """A public name of the package, imported from its home module when first asked for (PEP 562).

        Raises
        ------
        AttributeError
            If the package has no such public name or module.
        """
        if name in home:
            value = getattr(import_module(home[name], package), name)
        elif name in submodules:
            value = import_module(f".{name}", package)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        namespace[name] = value
        return value

    def __dir__() -> list:
        """The package's names: what it holds now, its public names and its modules (sorted)."""
        return sorted(set(namespace) | set(home) | submodules)

    return __getattr__, __dir__
