"""Shared core of both papers: plant interface, result base, sampled loop, validation, errors, parameter loading,
the printed checks of the notebooks.

The core imports nothing else of the package; Part I (:mod:`workbook.partI`)
and Part II (:mod:`workbook.partII`) build on it and never import each other.
"""
from .claims import ClaimError, claim, claim_within
from .errors import NumericalError, ParameterError, ParameterTypeError, SimulationError, SolverError, WorkbookError
from .params import DATASETS, ParameterSet, Quantity, load_parameters
from .plant import Plant
from .result import TimeResponse
from .sampled import SampledResult, simulate_sampled

__all__ = ["WorkbookError", "ParameterError", "ParameterTypeError", "SimulationError", "SolverError",
           "NumericalError", "DATASETS", "ParameterSet", "Quantity", "load_parameters", "Plant", "TimeResponse",
           "SampledResult", "simulate_sampled", "ClaimError", "claim", "claim_within"]
