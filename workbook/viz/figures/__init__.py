"""The exportable figures: one style, one registry, the export command, and the figures of both Parts.

- :mod:`~workbook.viz.figures.style`               the one style: palette, sizes, new_figure
- :mod:`~workbook.viz.figures.registry`            the registry of exportable figures
- :mod:`~workbook.viz.figures.export`              export of every registered figure (the figures command)
- :mod:`~workbook.viz.figures.response`            the generic time-response plot
- :mod:`~workbook.viz.figures.plots_partI`         Part I plot functions (phase plane, time response, impulses, jump map)
- :mod:`~workbook.viz.figures.figs_partI`          the registered figures of Part I, Figs. 1-6 and our additions
- :mod:`~workbook.viz.figures.figs_linear_axis`    the figures of the linear-axis case study (notebook 05)
- :mod:`~workbook.viz.figures.figs_partI_extra`    the figures of notebook 06: pulses, sampling, noise
- :mod:`~workbook.viz.figures.figs_partI_studies`  notebook 07's FRF and robust-baseline plots
- :mod:`~workbook.viz.figures.figs_partII`         the registered figures of Part II
- :mod:`~workbook.viz.figures.figs_testbed`        the figures of the 25 virtual experiments
- :mod:`~workbook.viz.figures.figs_creep_margin`   the figures of notebook 16: braking and the creep margin
"""
