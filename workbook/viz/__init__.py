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

Each name is imported from its home module when it is first used (:func:`~workbook.core.lazy.lazy_face`), so
``from workbook.viz import PartIExplorer`` loads that explorer, not the 3-D scenes or the other explorers.
"""
from ..core.lazy import lazy_face as _lazy_face

#: Home module -> its public names, as the import lines of an eager face would list them.
_EXPORTS = {
    ".scenes.clip_registry": ("CLIPS", "export_clips"),
    ".scenes.clips": ("MODES", "Clip", "display_mode", "show"),
    ".explorers.explorer_free_motion": ("FreeMotionExplorer",),
    ".explorers.explorer_partI": ("PartIExplorer",),
    ".explorers.explorer_partII": ("PartIIExplorer",),
    ".scenes.meshcat_server": ("ENV_VAR", "MeshcatServer", "get_server", "server_processes", "shutdown_server"),
    ".figures.response": ("ResponsePlot", "plot_response"),
    ".scenes.scene_linear_axis": ("linear_axis_clip", "linear_axis_scene"),
    ".scenes.scene_partI": ("partI_clip", "partI_scene"),
    ".scenes.scene_partII": ("partII_clip", "partII_scene"),
    ".figures.style": ("COLORS", "STYLE", "new_figure"),
}
#: The package's own modules and sub-packages (attributes too, imported when first asked for).
_SUBMODULES = frozenset({"explorers", "figures", "scenes"})

__all__ = ["CLIPS", "export_clips", "Clip", "display_mode", "show", "FreeMotionExplorer", "PartIExplorer",
           "PartIIExplorer", "MODES", "ENV_VAR", "MeshcatServer", "get_server", "server_processes", "shutdown_server", "ResponsePlot", "plot_response",
           "linear_axis_clip", "linear_axis_scene", "partI_clip", "partI_scene", "partII_clip",
           "partII_scene", "COLORS", "STYLE", "new_figure"]


__getattr__, __dir__ = _lazy_face(globals(), _EXPORTS, _SUBMODULES)
