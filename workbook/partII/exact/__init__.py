"""The exact stick-slip plant of Part II, eq. (1)-(2): friction law, plant, closed-form flows, events, simulation, and the fine-step reference.

- :mod:`~workbook.partII.exact.friction`      friction law (2) and its modes; PWC/PAPWC; the one rigid-body bound
- :mod:`~workbook.partII.exact.plant`         the two-mass plant, eq. (1)
- :mod:`~workbook.partII.exact.modal`         closed-form (modal) flow of each mode, decomposed once per plant
- :mod:`~workbook.partII.exact.flows`         the flows of a plant's modes, cached, and its event functionals
- :mod:`~workbook.partII.exact.crossing`      event location and extrema on the closed-form flows
- :mod:`~workbook.partII.exact.stickslip`     exact event-driven stick-slip simulation and its result (segments, events)
- :mod:`~workbook.partII.exact.timestepping`  fine time stepping and the residual vibration: independent checks
"""
