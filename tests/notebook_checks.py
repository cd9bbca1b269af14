"""What a student must see in an executed notebook: the checks, shared by nbval and the browser test.

A notebook is executed twice per test run, both times as a student gets it
(matplotlib's inline backend, no ``MPLBACKEND``; clips static unless a test
switches them live):

* by **nbval** (``notebooks/conftest.py`` applies :func:`check_cell` to every
  cell's outputs: a drawing cell shows a PNG, no figure shows as text, no
  traceback on stderr; images inside widgets travel over comms, which nbval
  does not record, so widget cells are left to the browser);
* in **JupyterLab**, by ``tests/student_view/test_browser.py``, which applies
  :func:`check_cell` to each cell's outputs from JupyterLab's own model and
  counts the images rendered in that cell's DOM (widget images included), so
  a notebook there must also show :func:`expected_images` images and
  :data:`EXPECTED_CLIPS` 3-D clips.

``matplotlib.use('Agg')`` in a notebook, a plain ``Figure`` without a PNG
display, or a cell whose figure is lost (pyplot's interactive mode switched
off by an ``rc_context`` around the first figure) fail both.
"""
from __future__ import annotations

import base64
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

#: Minimum number of PNG images each notebook must show after "Run All"
#: (cell outputs plus images inside widgets: the explorers).
EXPECTED_IMAGES = {
    "00_start_here": 0,
    "01_free_motion_phase_plane": 2,        # Fig. 1, explorer image
    "02_position_zero_crossing_alpha": 3,   # Figs. 2, 4, 3
    "03_velocity_zero_crossing_beta": 5,    # Fig. 5, regimes, threshold effect, ideal vs sampled, region
    "04_numerical_example": 1,              # Fig. 6
    "05_linear_axis_case_study": 3,         # free motion, ranked runs from -0.6 and -0.2 mm
    "06_sampling_pulses_noise": 5,
    "07_frf_and_robust_baselines": 2,
    "08_two_mass_friction_model": 3,        # friction law, stick-slip, PWC
    "09_lp_constraint_buildup": 1,          # rigid-body bound vs Umax (coast floor)
    "10_minimum_time_bisection": 5,         # miss, profile, profiles, two verifications
    "11_robust_sensitivity_states": 2,      # robust profile, stiffness sweep
    "12_explorer_partI": 2,                 # explorer image, explorer.figure
    "13_explorer_partII": 2,                # explorer image, explorer2.figure
    "14_virtual_experiments": 7,
    "15_feedback_and_mip": 4,
    "16_creep_margin_and_braking": 4,
    "17_lab_bench": 4,                      # LP playback, impulse law, timing histogram, live view image
}

#: Number of 3-D clips (meshcat iframes) each notebook shows.
EXPECTED_CLIPS = {"05_linear_axis_case_study": 1, "12_explorer_partI": 2, "13_explorer_partII": 1}

#: A code line that draws: a figure function of ``workbook.viz``, pyplot, an
#: explorer's figure, an explorer (a last line ``explorer``, ``explorer2``, ...: the
#: explorers of notebooks 01, 12 and 13) or an ``interact`` widget (no notebook uses one:
#: its output widget is cleared and drawn again while "Run All" goes on).
_DRAWS = re.compile(r"\bplt\.\w+\(|\bfig\d+\w*\(|\bplot_\w+\(|\bthreshold_effect\(|\bdesign_region\("
                    r"|\.figure\s*;?\s*$|\binteract\(|^\s*explorer\w*\s*$|\bax\.\w+\(")
_AS_TEXT = ("<Figure size", "<matplotlib.")
_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
_WIDGET = "application/vnd.jupyter.widget-view+json"


def _text(source) -> str:
    return "".join(source) if isinstance(source, list) else (source or "")


def draws(source) -> bool:
    """Whether a code cell draws (so must show at least one image).

    Parameters
    ----------
    source : str or list of str
        The cell's source.

    Returns
    -------
    bool
    """
    lines = [ln.split("#", 1)[0] for ln in _text(source).splitlines() if not ln.lstrip().startswith("%")]
    return any(_DRAWS.search(ln) for ln in lines)


def _quiet(source: str) -> bool:
    """Whether the cell ends with ``;`` (IPython then shows no result of its last line)."""
    lines = [ln.split("#", 1)[0].rstrip() for ln in source.splitlines()]
    lines = [ln for ln in lines if ln]
    return bool(lines) and lines[-1].endswith(";")


def is_png(b64) -> bool:
    """Whether a base64 string (or list of lines) decodes to a PNG file."""
    try:
        return base64.b64decode(_text(b64))[:8] == _PNG_MAGIC
    except (ValueError, TypeError):
        return False


def check_cell(source, outputs, dom_images=None) -> dict:
    """Check one executed code cell: ``{"images", "clips", "widgets", "problems"}``.

    Parameters
    ----------
    source : str or list of str
        The cell's source.
    outputs : list of dict
        Its outputs in nbformat's JSON form.
    dom_images : int, optional
        Images rendered in the cell's output area in a browser (widget images
        included). Without it (nbval) a cell that shows a widget is not
        required to show an image: the widget's images are not in its outputs.

    Returns
    -------
    dict
        ``images`` (PNG outputs, or ``dom_images`` when given), ``clips``
        (3-D clips shown), ``widgets`` (widget views shown) and ``problems``
        (one line each).
    """
    src = _text(source)
    problems, pngs, clips, widgets = [], 0, 0, 0
    for out in outputs:
        kind = out.get("output_type")
        if kind == "execute_result" and _quiet(src):
            continue    # IPython hides it in JupyterLab; nbval's kernel, without history, shows it
        if kind == "error":
            if "NBVAL_RAISES_EXCEPTION" not in src:
                problems.append(f"{out.get('ename')}: {out.get('evalue')}")
            continue
        data = out.get("data", {})
        text = _text(out.get("text", "") if kind == "stream" else data.get("text/plain", ""))
        if kind == "stream" and out.get("name") == "stderr" and "Traceback" in text:
            problems.append(f"traceback on stderr: {text[-300:]}")
        if "image/png" in data:
            if is_png(data["image/png"]):
                pngs += 1
            else:
                problems.append("image/png output that is not a PNG")
        elif any(s in text for s in _AS_TEXT):
            problems.append(f"a figure shown as text: {text.strip()[:80]!r}")
        widgets += _WIDGET in data
        clips += _text(data.get("text/html", "")).count('class="workbook-meshcat"')
    images = pngs if dom_images is None else dom_images
    if draws(src) and images == 0 and not (dom_images is None and widgets):
        problems.append(f"draws but shows no image: {src.strip()[:80]!r}")
    return {"images": images, "clips": clips, "widgets": widgets, "problems": problems}


def expected_images(path: Path) -> int:
    """The notebook's entry in :data:`EXPECTED_IMAGES`, else its number of drawing cells."""
    if path.stem in EXPECTED_IMAGES:
        return EXPECTED_IMAGES[path.stem]
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    return sum(draws(c["source"]) for c in cells if c["cell_type"] == "code")
