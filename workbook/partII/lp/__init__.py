"""The linear programme of Part II, eqs. (3)-(16): design models, the formulations, one LP, the minimum-time search, the verification of a profile on the exact plant, its export, and the mixed-integer benchmark.

- :mod:`~workbook.partII.lp.sensitivity`  sensitivity states w.r.t. k, eqs. (9)-(16)
- :mod:`~workbook.partII.lp.model`        ZOH design model, eqs. (3), (5)
- :mod:`~workbook.partII.lp.formulation`  the lifted form (4)-(7) and the sparse form
- :mod:`~workbook.partII.lp.lpsize`       the size of an LP before it is built (a budget)
- :mod:`~workbook.partII.lp.solvers`      the validated LP specification and one LP, decided by its final-state miss
- :mod:`~workbook.partII.lp.conic`        the sparse LP in Clarabel's standard form without cvxpy (the search's lean path)
- :mod:`~workbook.partII.lp.search`       minimum time on N (Sec. II-A)
- :mod:`~workbook.partII.lp.continuous`   the continuous-time minimum behind N·T: the smallest feasible T at fixed N, and its limit as T -> 0
- :mod:`~workbook.partII.lp.verify`       a profile on the exact plant
- :mod:`~workbook.partII.lp.profile_csv`  decimation and the CSV of a profile for a real-time loop
- :mod:`~workbook.partII.lp.mip`          mixed-integer benchmark (Driessen & Sadegh, example 1)
"""
