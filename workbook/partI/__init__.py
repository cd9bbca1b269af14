"""Part I: impulse-based discrete feedback control of motion with damping uncertainty.

M. Ruderman and M. Iwasaki, IECON 2014. Modules, one concept each:

- :mod:`~workbook.partI.plant`       the damped unit mass, eqs. (1)-(2); a random D(t), the plants of 3.5
- :mod:`~workbook.partI.rules`       design rules (6), (12), (15), (17) and our cycle map
- :mod:`~workbook.partI.ideal`       the law (3), its exact hybrid simulation, the ratios of its stops
- :mod:`~workbook.partI.controller`  the law as a sampled controller
- :mod:`~workbook.partI.example`     the numerical example of Sec. III (Fig. 6), and runs like it (the explorer's)
- :mod:`~workbook.partI.linear_axis` the case study of Sec. IV: the virtual linear axis, the pulse-modulated law,
  seeded runs
- :mod:`~workbook.partI.pulses`, :mod:`~workbook.partI.sampling`  equal-area pulses, sampling rate (notebook 06)
- :mod:`~workbook.partI.noise`, :mod:`~workbook.partI.detection`  sensor noise, remedies, detector statistics
- :mod:`~workbook.partI.frf`         FRF identification of the nominal model (Fig. 8, notebook 07)
- :mod:`~workbook.partI.baselines`, :mod:`~workbook.partI.comparison`, :mod:`~workbook.partI.baseline_study`
  PD, PID, bang-bang, sliding mode; metrics (``ControlMetrics``), tuning, comparison rows; the baseline
  study (the baselines tuned per plant against the impulse law)
- :mod:`~workbook.partI.study_settings`  the settings of the studies (notebooks 06, 07; ``partI_studies``)

The names below are the layer's face; each is imported from its home module when it is first used
(:func:`~workbook.core.lazy.lazy_face`), so ``from workbook.partI import DampedMass`` does not load the FRF fit's scipy.
"""
from ..core.lazy import lazy_face as _lazy_face

#: Home module -> its public names, as the import lines of an eager face would list them.
_EXPORTS = {
    ".linear_axis": ("AxisParameters", "AxisRun", "LinearAxis", "PulseModulatedController", "case_runs",
                     "controlled_run", "crossing_velocity", "draw_runs", "free_motion", "identify_coulomb",
                     "load_linear_axis", "rank_runs"),
    ".controller": ("SampledImpulseController",),
    ".example": ("NumericalExample", "example_run", "format_table", "numerical_example", "run_numerical_example",
                 "summary_table"),
    ".ideal": ("HybridResult", "Impulse", "ImpulseLaw", "simulate_ideal", "stop_ratios"),
    ".plant": ("DampedMass", "PiecewiseConstantDamping", "design_plants", "random_damping", "sinusoidal_damping"),
    ".baselines": ("BangBangController", "PDController", "PIDController", "SlidingModeController"),
    ".comparison": ("ComparisonRow", "ControlMetrics", "control_metrics"),
    ".frf": ("NominalModel", "estimate_frf", "fit_first_order", "frf_experiment", "random_binary_signal"),
    ".noise": ("MeasuredController",),
    ".pulses": ("PulseModulator", "max_sample_time", "orbit_ratio", "pulse_heights"),
    ".study_settings": ("load_study_settings",),
    ".rules": ("beta_for_cycle_ratio", "beta_interval", "beta_min", "cycle_map_with_threshold", "cycle_ratio",
               "jump_control_i", "reach_ratio", "velocity_ratio"),
}
#: The package's own modules and sub-packages (attributes too, imported when first asked for).
_SUBMODULES = frozenset({"baseline_study", "baselines", "comparison", "controller", "detection", "example", "frf",
                         "ideal", "linear_axis", "noise", "plant", "pulses", "rules", "sampling", "study_settings"})

__all__ = ["DampedMass", "PiecewiseConstantDamping", "sinusoidal_damping", "random_damping", "design_plants",
           "velocity_ratio",
           "jump_control_i", "reach_ratio", "beta_min", "cycle_ratio", "beta_for_cycle_ratio", "beta_interval",
           "cycle_map_with_threshold", "ImpulseLaw", "Impulse", "HybridResult", "simulate_ideal", "stop_ratios",
           "SampledImpulseController", "NumericalExample", "numerical_example", "example_run",
           "run_numerical_example", "summary_table", "format_table", "AxisParameters",
           "load_linear_axis", "LinearAxis", "identify_coulomb", "crossing_velocity",
           "PulseModulatedController", "AxisRun", "draw_runs", "free_motion", "controlled_run",
           "case_runs", "rank_runs", "PulseModulator", "pulse_heights", "orbit_ratio", "max_sample_time",
           "MeasuredController", "NominalModel", "random_binary_signal", "estimate_frf", "fit_first_order",
           "frf_experiment", "PDController", "PIDController", "BangBangController", "SlidingModeController",
           "ControlMetrics", "ComparisonRow", "control_metrics", "load_study_settings"]


__getattr__, __dir__ = _lazy_face(globals(), _EXPORTS, _SUBMODULES)
