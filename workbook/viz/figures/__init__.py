"""The exportable figures: one style, one registry, the export command, and the figures of both Parts.

- :mod:`~workbook.viz.figures.style`               the one style: palette, sizes, new_figure
- :mod:`~workbook.viz.figures.registry`            the registry of exportable figures
- :mod:`~workbook.viz.figures.export`              export of every registered figure (the figures command)
- :mod:`~workbook.viz.figures.legibility`          legible as shown: the limits of each style and the check
- :mod:`~workbook.viz.figures.response`            the generic time-response plot
- :mod:`~workbook.viz.figures.figs_partI`          the Part I phase-plane figures: plot functions (phase plane, time
  response, impulses, free motion, design region, jump map) and the registered Figs. 1-6 and our additions
- :mod:`~workbook.viz.figures.figs_linear_axis`    the figures of the linear-axis case study (notebook 05)
- :mod:`~workbook.viz.figures.figs_partI_studies`  the figures of the Part I studies (notebooks 06, 07): pulses, orbit
  ratio, sampling, detector, noise, FRF, Pareto
- :mod:`~workbook.viz.figures.figs_partII`         the registered figures of Part II
- :mod:`~workbook.viz.figures.figs_testbed`        the figures of the 25 virtual experiments
- :mod:`~workbook.viz.figures.figs_creep_margin`   the figures of notebook 16: braking and the creep margin
- :mod:`~workbook.viz.figures.figs_lab`            the figures of a bench run (notebook 17): run against simulation, timing
"""
