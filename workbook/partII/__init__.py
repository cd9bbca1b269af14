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
"""
from .params import TwoMassParameters, load_two_mass, perturbed_plant, rest_target

# the exact plant
from .exact.friction import (MODE_NAMES, SLIP_NEG, SLIP_POS, STICK, FrictionLaw, RigidBound, papwc_pulse,
                             pwc_pulse_width, rigid_body_min_time, rigid_pulse_displacement)
from .exact.plant import TwoMassFriction
from .exact.stickslip import Event, StickSlipResult, simulate_stickslip
from .exact.timestepping import residual_vibration, simulate_timestepping

# the linear programme
from .lp.formulation import LiftedLP, lifted_lp
from .lp.lpsize import SPARSE_BLOCK
from .lp.continuous import ContinuousMinTime, ConvergenceStudy, continuous_convergence, continuous_min_time
from .lp.mip import (ArcSolution, MIPProblem, MIPSolution, analytic_min_time, free_switching_min_time, mip_feasible,
                     mip_min_time, simulate_coulomb)
from .lp.model import DESIGNS, DesignModel, design_model, discretize, predict_states, substep_matrices
from .lp.profile_csv import decimate, read_profile_csv, write_profile_csv
from .lp.search import MinTimeResult, min_time
from .lp.sensitivity import AugmentedModel, augmented_model, fc_sensitivity, sensitivity_matrices_paper
from .lp.solvers import (DEFAULT_SOLVERS, FAST_SOLVERS, MISS_FEASIBLE, MISS_INFEASIBLE, LP_STATUSES, LPResult, LPSpec,
                         installed_lp_solvers, solve_lp, solve_profile)
from .lp.verify import BetweenRow, Verification, between_row, between_study, pulse_summary, verify_profile

# the experiments
from .experiments.feedback import PulseFeedback, PulseLoop
from .experiments.feedback_runs import CorrectedRun, FeedbackStudy, corrected_run, feedback_experiments
from .experiments.pulse_sizing import plan_pulse, pulse_displacement, pulse_stop, resolution
from .experiments.sweeps import (StiffnessSweep, TableSweepRow, final_state_k_derivative, stiffness_sweep,
                                 table_I_readings, table_I_sweep)
from .experiments.testbed import (ENCODER_RESOLUTION, Experiments, RunDraw, RunPlant, Variation, VirtualRun,
                                  draw_run, shared_stiffness, virtual_experiments, virtual_run)
from .experiments.testbed_study import PAPER_RESULTS, ExportComparison, compare_export, paper_profiles, reference_run
from .experiments.testbed_study import (BootstrapInterval, SeedStudy, SourceScatter, bootstrap_statistics,
                                        scatter_sources, seed_study, variance_split)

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
