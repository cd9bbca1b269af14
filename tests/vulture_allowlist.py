"""Names that vulture (dead-code finder) reports but that are used, each with the reason.

vulture reads this file as code: an attribute access here counts as a use. See
``tests/meta/test_architecture.py::test_no_dead_code``.
"""
from workbook.partII.params import TwoMassParameters
from workbook.partII.lp.verify import Verification
from workbook.viz.scenes.clips import Clip
from workbook.viz.explorers.explorer_partI import PartIExplorer
from workbook.viz.explorers.explorer_partII import PartIIExplorer
from workbook.viz.figures.response import ResponsePlot

# Jupyter display hooks: called by IPython when the object is the value of a cell.
Clip._repr_html_
PartIExplorer._ipython_display_
PartIIExplorer._ipython_display_
ResponsePlot._repr_png_

# Parameter of the data set: the rate of the real-time loop the profile is exported to
# (part of the validated parameter object, printed with the data set's provenance).
TwoMassParameters.T_realtime

# Field of the verification result meant for readers: the energy-based residual vibration
# amplitude at t_f (rad), part of the result's repr; no code of the package reads it.
Verification.residual_tf

# The grader process's import hooks (workbook.teaching.exercises.hidden): called by importlib.
from workbook.teaching.exercises.hidden import _SnapshotFinder, _SnapshotLoader
_SnapshotLoader.path_stats
_SnapshotLoader.get_data
_SnapshotFinder.find_spec

# Event functions of scipy.integrate.solve_ivp (workbook.teaching.peers): solve_ivp reads these attributes.
from workbook.teaching import peers
peers._stop_event(1).terminal
peers._stop_event(1).direction
