"""Visualisation layer: figure style, registry and export, meshcat server and clips, scenes, explorers.

It may import the core and both papers' subpackages; nothing below it imports it
(except the plot hand-off of :meth:`workbook.core.result.TimeResponse.plot`).

- :mod:`~workbook.viz.style`, :mod:`~workbook.viz.registry`, :mod:`~workbook.viz.export`: one
  style, the registry of exportable figures, ``python -m workbook figures``
- :mod:`~workbook.viz.response`: the generic time-response plot of any result
- :mod:`~workbook.viz.plots_partI`, :mod:`~workbook.viz.figs_partI`, :mod:`~workbook.viz.figs_axis`,
  :mod:`~workbook.viz.figs_partI_extra`, :mod:`~workbook.viz.figs_partI_studies`, :mod:`~workbook.viz.figs_partII`,
  :mod:`~workbook.viz.figs_testbed`, :mod:`~workbook.viz.figs_margin`:
  the figures of the notebooks
- :mod:`~workbook.viz.meshcat_server`, :mod:`~workbook.viz.clips`, :mod:`~workbook.viz.geometry`:
  the one meshcat server, recorded clips and how they are shown, scene helpers
- :mod:`~workbook.viz.scene_partI`, :mod:`~workbook.viz.scene_partII`, :mod:`~workbook.viz.scene_axis`,
  :mod:`~workbook.viz.clip_registry`: the 3-D scenes and the default clips
- :mod:`~workbook.viz.limits`, :mod:`~workbook.viz.explorer_figure`,
  :mod:`~workbook.viz.explorer_partI`, :mod:`~workbook.viz.explorer_partII`: the widget explorers and
  their blitting helpers (snapping limits, the PNG figure); their runs come from the science layers
"""
from .clip_registry import CLIPS, export_clips
from .clips import MODES, Clip, display_mode, show
from .explorer_partI import PartIExplorer
from .explorer_partII import PartIIExplorer
from .meshcat_server import ENV_VAR, MeshcatServer, get_server, server_processes, shutdown_server
from .response import ResponsePlot, plot_response
from .scene_axis import linear_axis_clip, linear_axis_scene
from .scene_partI import partI_clip, partI_scene
from .scene_partII import partII_clip, partII_scene
from .style import COLORS, STYLE, new_figure

__all__ = ["CLIPS", "export_clips", "Clip", "display_mode", "show", "PartIExplorer", "PartIIExplorer",
           "MODES", "ENV_VAR", "MeshcatServer", "get_server", "server_processes", "shutdown_server", "ResponsePlot", "plot_response",
           "linear_axis_clip", "linear_axis_scene", "partI_clip", "partI_scene", "partII_clip",
           "partII_scene", "COLORS", "STYLE", "new_figure"]
