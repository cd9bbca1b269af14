"""The widget explorers and their blitting helpers; their runs come from the science layers.

- :mod:`~workbook.viz.explorers.limits`           snapping axis limits (the blitting helper)
- :mod:`~workbook.viz.explorers.sliders`          a value checked against its control: refused, never clamped
- :mod:`~workbook.viz.explorers.explorer_figure`  the explorers' PNG figure and blitting steps
- :mod:`~workbook.viz.explorers.explorer_free_motion`  the free-motion explorer (notebook 01, Fig. 1)
- :mod:`~workbook.viz.explorers.explorer_partI`   the Part I explorer
- :mod:`~workbook.viz.explorers.explorer_partII`  the Part II explorer
- :mod:`~workbook.viz.explorers.lab_monitor`      the live view of a bench run (progress, status, plots)
"""
