"""The default clips of the notebooks and their export (``python -m workbook animations``)."""
from __future__ import annotations

from pathlib import Path

from ...core.validate import check_names
from .scene_linear_axis import linear_axis_clip
from .scene_partI import partI_clip
from .scene_partII import partII_clip


#: Default clips exported by ``python -m workbook animations``: name -> factory.
CLIPS = {"partI_rail_ideal": lambda: partI_clip("ideal"),
         "partI_rail_sampled": lambda: partI_clip("sampled"),
         "partII_disks": partII_clip,
         "linear_axis": linear_axis_clip}


def export_clips(out, names=None, verbose: bool = True) -> list[Path]:
    """Write every default clip (or those in ``names``) to ``out/<name>.html``.

    Parameters
    ----------
    out : str or Path
        Output folder (created if needed).
    names : sequence of str, optional
        Clip names, keys of :data:`CLIPS` (default: all).
    verbose : bool
        Print one line per clip (name and title).

    Returns
    -------
    list of Path
        The files written, in the order of ``names``.
    """
    names = list(CLIPS) if names is None else check_names(names, CLIPS, "names")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for n in names:
        clip = CLIPS[n]()
        paths.append(clip.save(out / f"{n}.html"))
        if verbose:
            print(f"{n}: {clip.title}")
    return paths
