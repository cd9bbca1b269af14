"""The 3-D clips: the one meshcat server, recorded clips and how they are shown, geometry and the scenes.

- :mod:`~workbook.viz.scenes.meshcat_server`     the only owner of the meshcat server
- :mod:`~workbook.viz.scenes.clips`              recorded clips, live or static display
- :mod:`~workbook.viz.scenes.geometry`           scene geometry helpers
- :mod:`~workbook.viz.scenes.scene_partI`        the Part I scenes
- :mod:`~workbook.viz.scenes.scene_partII`       the Part II scenes
- :mod:`~workbook.viz.scenes.scene_linear_axis`  the linear-axis scene
- :mod:`~workbook.viz.scenes.clip_registry`      the default clips
"""
