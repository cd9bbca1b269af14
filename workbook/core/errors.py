"""The package's errors: one base class, so a caller (and the command line) can catch them all.

* :class:`ParameterError` (a ``ValueError``): a value outside its allowed range,
  a wrong shape, an inconsistent combination of arguments, a bad parameter file.
* :class:`ParameterTypeError` (a ``TypeError``): an argument of the wrong type.
* :class:`SimulationError`: a simulation that cannot continue (non-finite
  states, chattering beyond its event budget).
* :class:`SolverError`: an optimisation that no solver could decide.
* :class:`NumericalError`: a numerical method (root finding) that met a
  non-finite value or did not converge.
"""
from __future__ import annotations

__all__ = ["WorkbookError", "ParameterError", "ParameterTypeError", "SimulationError", "SolverError",
           "NumericalError"]


class WorkbookError(Exception):
    """Base class of every error the workbook raises on purpose."""


class ParameterError(WorkbookError, ValueError):
    """A parameter value outside its allowed range (the message names it and the range)."""


class ParameterTypeError(WorkbookError, TypeError):
    """A parameter of the wrong type (the message names it and the expected type)."""


class SimulationError(WorkbookError, RuntimeError):
    """A simulation that could not be completed."""


class SolverError(WorkbookError, RuntimeError):
    """An optimisation problem that could not be decided (time limit, solver failure)."""


class NumericalError(WorkbookError, ArithmeticError):
    """A numerical method that met a non-finite value or did not converge (the message names what and where)."""
