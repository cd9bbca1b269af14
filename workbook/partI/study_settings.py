"""Settings of the Part I studies (notebooks 06 and 07): the ``partI_studies`` parameter set.

Every number of the sampling, pulse, noise, FRF and baseline studies that is
not in the paper lives in ``workbook/data/partI_studies.json`` with its unit
and the reason for it; :func:`load_study_settings` reads it with the
package's one parameter loader (:func:`~workbook.core.load_parameters`).
"""
from __future__ import annotations

from ..core.params import ParameterSet, load_parameters

__all__ = ["STUDY_FIELDS", "load_study_settings"]

#: Entries the studies need.
STUDY_FIELDS = ("u_max_mass", "pulse_dampings", "pulse_widths", "sampling_rates", "noise_sigmas",
                "noise_seeds", "remedies", "comparison_t_final", "tuning_budget", "tuning_seed", "tuning_refine",
                "axis_runs", "axis_substeps", "frf_record", "frf_segment", "frf_discard", "frf_band", "frf_bit_time",
                "frf_amplitudes", "frf_bias_amplitudes", "frf_seed", "frf_substeps", "wear_reversal_fraction",
                "wear_fine_steps")


def load_study_settings(source=None) -> ParameterSet:
    """Load the settings of the Part I studies (the ``partI_studies`` parameter set).

    Parameters
    ----------
    source : str or Path, optional
        A data-set name or JSON file; default the shipped ``partI_studies``.

    Returns
    -------
    ParameterSet
        Values with units and provenance (``.value(name)``, ``.describe()``).
    """
    if source is None:
        source = "partI_studies"
    return load_parameters(source, required=STUDY_FIELDS)
