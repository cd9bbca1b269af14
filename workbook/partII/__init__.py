"""Part II: rest-to-rest motion of a two-mass system with friction by linear programming.

R. Kased and T. Singh (University at Buffalo). Modules, one concept each:

- :mod:`~workbook.partII.params`       the parameter set (Table I, our reading)
- :mod:`~workbook.partII.friction`     friction law (2) and its modes (slip+, slip-, stick); rigid-body PWC/PAPWC and the time bound
- :mod:`~workbook.partII.plant`        the two-mass plant, eq. (1)
- :mod:`~workbook.partII.modal`        closed-form (modal) flow of each mode, decomposed once per plant
- :mod:`~workbook.partII.flows`        the flows of a plant's modes, cached, and its event functionals
- :mod:`~workbook.partII.crossing`     event location and extrema on the closed-form flows
- :mod:`~workbook.partII.stickslip`    exact event-driven stick-slip simulation and its result (segments, events)
- :mod:`~workbook.partII.reference`    fine time stepping and energy: independent checks
- :mod:`~workbook.partII.sensitivity`  sensitivity states w.r.t. k, eqs. (9)-(16)
- :mod:`~workbook.partII.model`        ZOH design model, eqs. (3), (5)
- :mod:`~workbook.partII.formulation`  the lifted form (4)-(7) and the sparse form
- :mod:`~workbook.partII.lpsize`       the size of an LP before it is built (a budget)
- :mod:`~workbook.partII.solvers`      the validated LP specification (LPSpec) and one LP, decided by its final-state miss
- :mod:`~workbook.partII.search`       minimum time on N (Sec. II-A)
- :mod:`~workbook.partII.verify`       a profile on the exact plant
- :mod:`~workbook.partII.export`       decimation and CSV for a real-time loop
- :mod:`~workbook.partII.studies`      stiffness sweeps, the readings of Table I
- :mod:`~workbook.partII.testbed`      the seeded virtual testbed of the 25 experiments (Figs. 3-8): the assumed
  run-to-run variation, the draw of one run's plant, its simulation
- :mod:`~workbook.partII.testbed_study`  the paper's profiles on the testbed, the 5 ms export question
- :mod:`~workbook.partII.pulse_sizing` PWC/PAPWC pulse sizing of the correction
- :mod:`~workbook.partII.feedback`     equal-area pulses at measured stops of mass 1 (joining Part I)
- :mod:`~workbook.partII.feedback_runs`  the correction on the virtual testbed
- :mod:`~workbook.partII.mip`          mixed-integer benchmark (Driessen & Sadegh, example 1)
- :mod:`~workbook.partII.margin`       braking and the creep margin: velocity deficit, eps rule and cap
"""
from .export import decimate, read_profile_csv, write_profile_csv
from .formulation import SPARSE_BLOCK, LiftedLP, lifted_lp
from .friction import (MODE_NAMES, SLIP_NEG, SLIP_POS, STICK, FrictionLaw, RigidBound, papwc_pulse,
                       pwc_pulse_width, rigid_body_min_time, rigid_pulse_displacement)
from .model import DESIGNS, DesignModel, design_model, discretize, predict_states
from .params import TwoMassParameters, load_two_mass, perturbed_plant, rest_target
from .plant import TwoMassFriction
from .reference import residual_vibration, simulate_timestepping
from .search import MinTimeResult, min_time
from .sensitivity import AugmentedModel, augmented_model, fc_sensitivity, sensitivity_matrices_paper
from .solvers import (DEFAULT_SOLVERS, FAST_SOLVERS, MISS_FEASIBLE, MISS_INFEASIBLE, STATUSES, LPResult, LPSpec,
                      installed_lp_solvers, solve_lp, solve_profile)
from .stickslip import Event, StickSlipResult, simulate_stickslip
from .studies import (StiffnessSweep, TableSweepRow, final_state_k_derivative, stiffness_sweep,
                      table_I_readings, table_I_sweep)
from .verify import Verification, pulse_summary, verify_profile

__all__ = ["decimate", "read_profile_csv", "write_profile_csv", "SPARSE_BLOCK", "LiftedLP", "lifted_lp",
           "FrictionLaw", "RigidBound", "papwc_pulse", "pwc_pulse_width", "rigid_body_min_time",
           "rigid_pulse_displacement", "DESIGNS", "DesignModel", "design_model", "discretize",
           "predict_states", "MODE_NAMES", "SLIP_NEG", "SLIP_POS", "STICK", "TwoMassParameters",
           "perturbed_plant", "rest_target",
           "load_two_mass", "TwoMassFriction", "residual_vibration", "simulate_timestepping",
           "MinTimeResult", "min_time", "AugmentedModel", "augmented_model", "fc_sensitivity",
           "sensitivity_matrices_paper", "DEFAULT_SOLVERS", "FAST_SOLVERS", "MISS_FEASIBLE",
           "MISS_INFEASIBLE", "STATUSES", "LPResult", "LPSpec", "solve_lp", "installed_lp_solvers", "solve_profile",
           "Event",
           "StickSlipResult", "simulate_stickslip", "StiffnessSweep", "TableSweepRow",
           "final_state_k_derivative", "stiffness_sweep", "table_I_readings", "table_I_sweep",
           "Verification", "pulse_summary", "verify_profile"]

# Part II on the exact plant: virtual testbed (testbed, testbed_study), pulse correction (pulse_sizing,
# feedback, feedback_runs), mixed-integer benchmark (mip)
from .feedback import PulseFeedback, PulseLoop  # noqa: E402
from .feedback_runs import CorrectedRun, FeedbackStudy, corrected_run, feedback_experiments  # noqa: E402
from .mip import MIPProblem, MIPSolution, analytic_min_time, mip_feasible, mip_min_time, simulate_coulomb  # noqa: E402
from .pulse_sizing import plan_pulse, pulse_displacement, pulse_stop, resolution  # noqa: E402
from .testbed import (ENCODER_RESOLUTION, Experiments, RunDraw, RunPlant, Variation, VirtualRun,  # noqa: E402
                      draw_run, virtual_experiments, virtual_run)
from .testbed_study import PAPER_RESULTS, ExportComparison, compare_export, paper_profiles, reference_run  # noqa: E402

__all__ += ["PulseFeedback", "PulseLoop", "CorrectedRun", "FeedbackStudy", "corrected_run", "feedback_experiments",
            "MIPProblem", "MIPSolution", "analytic_min_time", "mip_feasible", "mip_min_time", "simulate_coulomb",
            "plan_pulse", "pulse_displacement", "pulse_stop", "resolution", "ENCODER_RESOLUTION", "Experiments",
            "RunDraw", "RunPlant", "Variation", "VirtualRun", "draw_run", "virtual_experiments", "virtual_run",
            "PAPER_RESULTS", "ExportComparison", "compare_export", "paper_profiles", "reference_run"]
