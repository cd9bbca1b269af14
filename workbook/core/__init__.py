"""Shared core of both papers: plant interface, result base, sampled loop, validation, errors, parameter loading,
the printed checks of the notebooks.

The core imports nothing else of the package; Part I (:mod:`workbook.partI`)
and Part II (:mod:`workbook.partII`) build on it and never import each other.

The names below are the layer's face; each is imported from its home module when it is first used
(:func:`~workbook.core.lazy.lazy_face`), so importing :mod:`workbook.core.errors` (as the command line
does before it knows which command runs) does not load numpy.
"""
from .lazy import lazy_face as _lazy_face

#: Home module -> its public names, as the import lines of an eager face would list them.
_EXPORTS = {
    ".claims": ("ClaimError", "claim", "claim_within"),
    ".errors": ("NumericalError", "ParameterError", "ParameterTypeError", "SimulationError", "SolverError",
                "WorkbookError"),
    ".params": ("DATASETS", "ParameterSet", "Quantity", "load_parameters"),
    ".plant": ("Plant",),
    ".result": ("TimeResponse",),
    ".sampled": ("SampledResult", "simulate_sampled"),
}

_SUBMODULES = frozenset({"claims", "errors", "files", "lazy", "notebook_errors", "params", "plant", "result",
                         "roots", "sampled", "units", "validate"})

__all__ = ["WorkbookError", "ParameterError", "ParameterTypeError", "SimulationError", "SolverError",
           "NumericalError", "DATASETS", "ParameterSet", "Quantity", "load_parameters", "Plant", "TimeResponse",
           "SampledResult", "simulate_sampled", "ClaimError", "claim", "claim_within"]


__getattr__, __dir__ = _lazy_face(globals(), _EXPORTS, _SUBMODULES)
