"""Teaching and tooling layer: the exercises (the sub-package :mod:`workbook.teaching.exercises`:
every checker, the grading and the one front end ``check``), the nbgrader kit, the static book,
the benchmark, the Binder/Colab links (``hosting``), the command line.

It sits on top: it may import every other layer, and nothing imports it.
"""
