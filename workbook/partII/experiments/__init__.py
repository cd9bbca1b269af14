"""What Part II does with its profiles: the virtual testbed of the 25 experiments, the feedback correction, the stiffness sweeps and Table I readings, and the creep margin.

- :mod:`~workbook.partII.experiments.testbed`        the seeded virtual testbed of the 25 experiments (Figs. 3-8)
- :mod:`~workbook.partII.experiments.testbed_study`  the paper's profiles on the testbed, the 5 ms export question
- :mod:`~workbook.partII.experiments.pulse_sizing`   PWC/PAPWC pulse sizing of the correction
- :mod:`~workbook.partII.experiments.feedback`       equal-area pulses at measured stops of mass 1 (joining Part I)
- :mod:`~workbook.partII.experiments.feedback_runs`  the correction on the virtual testbed
- :mod:`~workbook.partII.experiments.sweeps`         stiffness sweeps, the readings of Table I
- :mod:`~workbook.partII.experiments.creep_margin`   braking and the creep margin: velocity deficit, eps rule and cap
"""
