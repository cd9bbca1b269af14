"""Visualisation layer: figures, 3-D clips and explorers, in three sub-packages.

It may import the core and both papers' subpackages; nothing below it imports it
(except the plot hand-off of :meth:`workbook.core.result.TimeResponse.plot`).

- :mod:`workbook.viz.figures`  one style, the registry of exportable figures, ``python -m workbook figures``,
  the generic time-response plot and the figures of both Parts
- :mod:`workbook.viz.scenes`  the one meshcat server, recorded clips and how they are shown, the 3-D
  scenes and the default clips
- :mod:`workbook.viz.explorers`  the widget explorers and their blitting helpers (snapping limits, the
  PNG figure); their runs come from the science layers

The names below are the layer's face; each object has its one home module.
"""
from .scenes.clip_registry import CLIPS, export_clips
from .scenes.clips import MODES, Clip, display_mode, show
from .explorers.explorer_free_motion import FreeMotionExplorer
from .explorers.explorer_partI import PartIExplorer
from .explorers.explorer_partII import PartIIExplorer
from .scenes.meshcat_server import ENV_VAR, MeshcatServer, get_server, server_processes, shutdown_server
from .figures.response import ResponsePlot, plot_response
from .scenes.scene_linear_axis import linear_axis_clip, linear_axis_scene
from .scenes.scene_partI import partI_clip, partI_scene
from .scenes.scene_partII import partII_clip, partII_scene
from .figures.style import COLORS, STYLE, new_figure

__all__ = ["CLIPS", "export_clips", "Clip", "display_mode", "show", "FreeMotionExplorer", "PartIExplorer",
           "PartIIExplorer", "MODES", "ENV_VAR", "MeshcatServer", "get_server", "server_processes", "shutdown_server", "ResponsePlot", "plot_response",
           "linear_axis_clip", "linear_axis_scene", "partI_clip", "partI_scene", "partII_clip",
           "partII_scene", "COLORS", "STYLE", "new_figure"]
