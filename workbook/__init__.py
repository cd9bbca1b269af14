"""Companion package of the workbook *Motion control under friction and damping uncertainty*.

Modules (one concept each):

- :mod:`workbook.plants`    plant interface and the plants (Part I: ``DampedMass``)
- :mod:`workbook.impulse`   impulse-based discrete feedback: design rules, exact and sampled law
- :mod:`workbook.simulate`  one sampled-data simulator for every plant and controller
- :mod:`workbook.examples`  the paper's parameter sets (numerical example), loaded from ``data/``
- :mod:`workbook.figures`   every figure of the notebooks, as functions returning a Figure
- :mod:`workbook.bench`     performance figures (``python -m workbook bench``)
"""
__version__ = "0.1.0"
