"""Part II: rest-to-rest motion of a two-mass system with friction by linear programming.

R. Kased and T. Singh (University at Buffalo). One module at the top and three
sub-packages, one concept per module:

- :mod:`~workbook.partII.params`  the parameter set (Table I, our reading), the rest-to-rest target,
  the model-error scenario
- :mod:`workbook.partII.exact`  the exact stick-slip plant: friction law (2), plant (1), closed-form
  flows, events, the simulation and the fine-step reference
- :mod:`workbook.partII.lp`  the linear programme: design models, sensitivity states, the formulations,
  the LP specification, one LP, the minimum-time search, the verification on the exact plant, the
  profile's CSV, the mixed-integer benchmark
- :mod:`workbook.partII.experiments`  what is done with the profiles: the virtual testbed of the 25
  experiments, the feedback correction, stiffness sweeps and Table I readings, the creep margin

Everything public is importable from ``workbook.partII``; each object also has
its one home module in a sub-package (no module re-exports another's names).

Each name is imported from its home module when it is first used (:func:`~workbook.core.lazy.lazy_face`), so
``from workbook.partII import load_two_mass`` loads the parameters and the plant, not the LP.
"""
from ..core.lazy import lazy_face as _lazy_face

#: Home module -> its public names, as the import lines of an eager face would list them.
_EXPORTS = {
    ".params": ("TwoMassParameters", "load_two_mass", "perturbed_plant", "rest_target"),
    # the exact plant
    ".exact.friction": ("MODE_NAMES", "SLIP_NEG", "SLIP_POS", "STICK", "FrictionLaw", "RigidBound", "papwc_pulse",
                        "pwc_pulse_width", "rigid_body_min_time", "rigid_pulse_displacement"),
    ".exact.plant": ("TwoMassFriction",),
    ".exact.stickslip": ("Event", "StickSlipResult", "simulate_stickslip"),
    ".exact.timestepping": ("residual_vibration", "simulate_timestepping"),
    # the linear programme
    ".lp.formulation": ("LiftedLP", "lifted_lp"),
    ".lp.lpsize": ("SPARSE_BLOCK",),
    ".lp.continuous": ("ContinuousMinTime", "ConvergenceStudy", "continuous_convergence", "continuous_min_time"),
    ".lp.mip": ("ArcSolution", "MIPProblem", "MIPSolution", "analytic_min_time", "free_switching_min_time",
                "mip_feasible", "mip_min_time", "simulate_coulomb"),
    ".lp.model": ("DESIGNS", "DesignModel", "design_model", "discretize", "predict_states", "substep_matrices"),
    ".lp.profile_csv": ("decimate", "read_profile_csv", "write_profile_csv"),
    ".lp.search": ("MinTimeResult", "min_time"),
    ".lp.sensitivity": ("AugmentedModel", "augmented_model", "fc_sensitivity", "sensitivity_matrices_paper"),
    ".lp.solvers": ("DEFAULT_SOLVERS", "FAST_SOLVERS", "MISS_FEASIBLE", "MISS_INFEASIBLE", "LP_STATUSES", "LPResult",
                    "LPSpec", "installed_lp_solvers", "solve_lp", "solve_profile"),
    ".lp.verify": ("BetweenRow", "Verification", "between_row", "between_study", "pulse_summary", "verify_profile"),
    # the experiments
    ".experiments.feedback": ("PulseFeedback", "PulseLoop"),
    ".experiments.feedback_runs": ("CorrectedRun", "FeedbackStudy", "corrected_run", "feedback_experiments"),
    ".experiments.pulse_sizing": ("plan_pulse", "pulse_displacement", "pulse_stop", "resolution"),
    ".experiments.sweeps": ("StiffnessSweep", "TableSweepRow", "final_state_k_derivative", "stiffness_sweep",
                            "table_I_readings", "table_I_sweep"),
    ".experiments.testbed": ("ENCODER_RESOLUTION", "Experiments", "RunDraw", "RunPlant", "Variation", "VirtualRun",
                             "draw_run", "shared_stiffness", "virtual_experiments", "virtual_run"),
    ".experiments.testbed_study": ("PAPER_RESULTS", "ExportComparison", "compare_export", "paper_profiles",
                                   "reference_run", "BootstrapInterval", "SeedStudy", "SourceScatter",
                                   "bootstrap_statistics", "scatter_sources", "seed_study", "variance_split"),
}
#: The package's own modules and sub-packages (attributes too, imported when first asked for).
_SUBMODULES = frozenset({"params", "exact", "lp", "experiments"})

__all__ = ["TwoMassParameters", "load_two_mass", "perturbed_plant", "rest_target",
           "MODE_NAMES", "SLIP_NEG", "SLIP_POS", "STICK", "FrictionLaw", "RigidBound", "papwc_pulse",
           "pwc_pulse_width", "rigid_body_min_time", "rigid_pulse_displacement", "TwoMassFriction", "Event",
           "StickSlipResult", "simulate_stickslip", "residual_vibration", "simulate_timestepping",
           "SPARSE_BLOCK", "LiftedLP", "lifted_lp", "MIPProblem", "MIPSolution", "analytic_min_time",
           "mip_feasible", "mip_min_time", "simulate_coulomb", "ArcSolution", "free_switching_min_time",
           "ContinuousMinTime", "ConvergenceStudy", "continuous_convergence", "continuous_min_time", "DESIGNS", "DesignModel", "design_model",
           "discretize", "predict_states", "decimate", "read_profile_csv", "write_profile_csv", "MinTimeResult",
           "min_time", "AugmentedModel", "augmented_model", "fc_sensitivity", "sensitivity_matrices_paper",
           "DEFAULT_SOLVERS", "FAST_SOLVERS", "MISS_FEASIBLE", "MISS_INFEASIBLE", "LP_STATUSES", "LPResult", "LPSpec",
           "installed_lp_solvers", "solve_lp", "solve_profile", "Verification", "pulse_summary", "verify_profile",
           "substep_matrices", "BetweenRow", "between_row", "between_study",
           "PulseFeedback", "PulseLoop", "CorrectedRun", "FeedbackStudy", "corrected_run", "feedback_experiments",
           "plan_pulse", "pulse_displacement", "pulse_stop", "resolution", "StiffnessSweep", "TableSweepRow",
           "final_state_k_derivative", "stiffness_sweep", "table_I_readings", "table_I_sweep",
           "ENCODER_RESOLUTION", "Experiments", "RunDraw", "RunPlant", "Variation", "VirtualRun", "draw_run",
           "virtual_experiments", "virtual_run", "PAPER_RESULTS", "ExportComparison", "compare_export",
           "paper_profiles", "reference_run", "shared_stiffness", "BootstrapInterval", "SeedStudy", "SourceScatter",
           "bootstrap_statistics", "scatter_sources", "seed_study", "variance_split"]


__getattr__, __dir__ = _lazy_face(globals(), _EXPORTS, _SUBMODULES)
