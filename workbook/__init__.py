"""Companion package of the workbook *Motion control under friction and damping uncertainty*.

Layers (each may import only the layers above it in this list):

- :mod:`workbook.core`      plant interface, result base, sampled loop, validation, errors,
                            the one parameter loader (package data in ``workbook/data``)
- :mod:`workbook.partI`     impulse-based discrete feedback (Ruderman & Iwasaki, IECON 2014)
- :mod:`workbook.partII`    rest-to-rest LP design with friction (Kased & Singh)
- :mod:`workbook.viz`       figures, meshcat clips and scenes, widget explorers
- :mod:`workbook.teaching`  exercise checkers and grading (``teaching.exercises``), static book, benchmark,
                            command line

Part I and Part II never import each other; both import only the core.
"""
__version__ = "0.1.0"


def _show_errors_briefly_in_notebooks() -> None:
    """Inside IPython/Jupyter, show the package's errors as their one-line message and the cell line."""
    import sys
    if "IPython" in sys.modules:
        from .core.notebook_errors import install
        install()


_show_errors_briefly_in_notebooks()
