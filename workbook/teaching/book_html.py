"""HTML of the static book: an offline page template, alt texts, widget notes and the MathJax copy.

The pages need no network: MathJax 3 (SVG output, so no web fonts) is copied
from ``workbook/teaching/assets`` (``npm ci`` there installs the version
pinned by its ``package-lock.json``) into the ``mathjax/`` folder of the site;
require.js, the widget manager and mermaid, which nbconvert loads from CDNs,
are left out. A saved widget view cannot move without a kernel, so it is
replaced by the images it shows (the explorers' figures as the cell that
displayed them left them, recorded while the notebook runs, see
:func:`record_widget_images`) and a one-line note that its controls need a
running kernel. Every image gets an alt text: the titles of its matplotlib figure (recorded by
the kernel while the notebook runs, see :data:`KERNEL_SETUP`) or else the last
sentence of the Markdown cell above it.
"""
from __future__ import annotations

import filecmp
import re
import shutil
import subprocess
from pathlib import Path

from ..core.errors import WorkbookError
from ..core.files import atomic_write

__all__ = ["ASSETS", "KERNEL_SETUP", "TEMPLATE", "widget_images", "record_widget_images", "prepare_notebook",
           "html_exporter", "install_mathjax"]

#: The folder with ``package.json`` / ``package-lock.json`` of the browser assets.
ASSETS = Path(__file__).resolve().parent / "assets"

_MATHJAX_FILES = ("tex-svg-full.js", "a11y", "ui", "sre", "input", "output/svg")

#: Code run on each kernel before the notebook's first cell (and removed from the page): the
#: inline backend then stores each figure's titles as the ``alt`` metadata of its PNG.
KERNEL_SETUP = '''\
import matplotlib_inline.backend_inline as _wb_inline
def _wb_alt(fig, _orig=getattr(_wb_inline, "_fetch_figure_metadata", lambda fig: None)):
    md = dict(_orig(fig) or {})
    parts = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    parts += [a.get_title() for a in fig.axes if a.get_title()]
    if not parts:
        parts = [f"{a.get_ylabel()} against {a.get_xlabel()}" for a in fig.axes if a.get_xlabel() and a.get_ylabel()]
    if parts:
        md["alt"] = "Figure: " + "; ".join(dict.fromkeys(p.replace(chr(10), " ") for p in parts))
    return md
if hasattr(_wb_inline, "_fetch_figure_metadata"):   # a private hook: without it, the fallback alt text
    _wb_inline._fetch_figure_metadata = _wb_alt
del _wb_alt, _wb_inline
'''

_NOTE = '<p class="wb-widget-note" style="font-style:italic;color:#444">{}</p>'
#: In place of a widget without images: its controls need a kernel.
_WIDGET_NOTE = _NOTE.format("Interactive controls (sliders, buttons) appear here when the notebook runs in "
                            "JupyterLab or Binder; they can be operated with the keyboard (Tab to a control, "
                            "arrow keys to change it).")
#: Below the images of a widget (an explorer): they show its initial state.
_WIDGET_IMAGE_NOTE = _NOTE.format("The figure above is the initial state; its sliders need a running Jupyter "
                                  "kernel (JupyterLab or Binder).")
_WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
#: Output metadata key under which :func:`record_widget_images` keeps a widget view's images.
_RECORDED = "workbook_widget_images"

#: nbconvert template: the lab template without CDN scripts, with local MathJax and alt texts.
TEMPLATE = r"""{%- extends 'index.html.j2' -%}
{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}
{% block jupyter_widgets %}{% endblock jupyter_widgets %}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}
<script>
window.MathJax = {
  tex: {inlineMath: [['$', '$'], ['\\(', '\\)']], displayMath: [['$$', '$$'], ['\\[', '\\]']],
        processEscapes: true, processEnvironments: true, tags: 'ams'},
  svg: {fontCache: 'global'},
  options: {menuOptions: {settings: {assistiveMml: true}}}
};
</script>
<script defer src="mathjax/tex-svg-full.js"></script>
{%- endblock html_head_js_mathjax -%}
{% block data_png scoped %}
<div class="jp-RenderedImage jp-OutputArea-output {{ extra_class }}">
<img src="data:image/png;base64,{{ output.data['image/png'] | escape_html }}"
alt="{{ ((output | get_metadata('alt', 'image/png')) or 'Figure') | escape_html }}"
{%- set width=output | get_metadata('width', 'image/png') -%}
{%- if width is not none %} width="{{ width | escape_html }}"{%- endif %}
{%- set height=output | get_metadata('height', 'image/png') -%}
{%- if height is not none %} height="{{ height | escape_html }}"{%- endif %}>
</div>
{%- endblock data_png %}
"""


def _last_sentence(markdown: str) -> str:
    text = re.sub(r"```.*?```", " ", markdown, flags=re.S)
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", text)         # links and images: their text
    text = re.sub(r"\$\$.*?\$\$", " (equation) ", text, flags=re.S)
    text = re.sub(r"[#*_`>$\\]", "", text)
    text = " ".join(text.split())
    sentences = [s.strip() for s in re.split(r"(?<=[.!?:])\s+", text) if len(s.strip()) > 3]
    return sentences[-1] if sentences else ""


def widget_images(model_id: str, state: dict, buffers: dict) -> list[dict]:
    """The PNG images a widget view shows: its ``Image`` widgets, depth first through ``children``.

    Parameters
    ----------
    model_id : str
        The widget model of the view (``model_id`` of its ``widget-view+json`` output).
    state : dict
        Widget states by model id, as the kernel sent them (nbclient's ``widget_state``).
    buffers : dict
        Binary values by model id, then by path (nbclient's ``widget_buffers``:
        ``{"data": base64, "encoding": "base64", "path": [...]}``).

    Returns
    -------
    list of dict
        ``{"png": base64 str, "width": int or None}`` per image in view order;
        ``width`` is the image's CSS width in pixels when its layout sets one.
    """
    found, todo, seen = [], [model_id], set()
    while todo:
        mid = todo.pop(0)
        if mid in seen or mid not in state:
            continue
        seen.add(mid)
        st = state[mid]
        if st.get("_model_name") == "ImageModel" and st.get("format") == "png":
            value = buffers.get(mid, {}).get(("value",))
            if value and value.get("encoding") == "base64" and value.get("data"):
                layout = state.get(str(st.get("layout", "")).removeprefix("IPY_MODEL_"), {})
                width = re.fullmatch(r"(\d+)px", str(layout.get("width") or ""))
                found.append({"png": value["data"], "width": int(width.group(1)) if width else None})
        todo[:0] = [str(c).removeprefix("IPY_MODEL_") for c in st.get("children", [])]
    return found


def record_widget_images(cell, state: dict, buffers: dict) -> None:
    """Keep, in each widget view output of ``cell``, the images the view shows now (in place).

    Called when the cell has run (nbclient's ``on_cell_executed``: its outputs are in): the images
    are those the view showed first, before later cells move its sliders.
    :func:`prepare_notebook` puts them on the page in place of the view.

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A cell that has just run.
    state, buffers : dict
        The widget states and binary values so far (see :func:`widget_images`).
    """
    for out in cell.get("outputs", []):
        view = out.get("data", {}).get(_WIDGET_VIEW)
        if view and _RECORDED not in out.get("metadata", {}):
            images = widget_images(view.get("model_id", ""), state, buffers)
            out.setdefault("metadata", {})[_RECORDED] = images


def _static_outputs(out) -> list:
    """A widget view output as the page shows it: its recorded images, then a note; other outputs as they are."""
    if _WIDGET_VIEW not in out.get("data", {}):
        return [out]
    images = out.get("metadata", {}).get(_RECORDED) or []
    shown = [{"output_type": "display_data", "data": {"image/png": im["png"]},
              "metadata": {"workbook_initial_state": True,
                           **({"width": im["width"]} if im.get("width") else {})}} for im in images]
    return shown + [{"output_type": "display_data", "data": {"text/html": _WIDGET_IMAGE_NOTE if shown else _WIDGET_NOTE},
                     "metadata": {}}]


def prepare_notebook(nb, title: str) -> int:
    """Make an executed notebook ready for the offline page (in place).

    Removes the saved widget state and replaces each widget view by the
    images it showed when its cell had run (recorded by
    :func:`record_widget_images`: an explorer's initial figure) and a note
    (a static page cannot move a slider), and gives every PNG output without
    an ``alt`` text the last sentence of the Markdown cell above (or the
    page title).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The executed notebook.
    title : str
        Page title, the last fallback of an alt text.

    Returns
    -------
    int
        Number of images on the page.
    """
    import nbformat
    nb.metadata.pop("widgets", None)
    context, n = title, 0
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            context = _last_sentence(cell.source) or context
            continue
        if "outputs" not in cell:
            continue
        cell.outputs = [nbformat.from_dict(o) for out in cell.outputs for o in _static_outputs(out)]
        for out in cell.outputs:
            if "image/png" not in out.get("data", {}):
                continue
            n += 1
            md = out.setdefault("metadata", {})
            initial = md.pop("workbook_initial_state", False)
            if not md.get("alt") and not md.get("image/png", {}).get("alt"):
                kind = " (the initial state of an interactive figure)" if initial else ""
                md["alt"] = f"Figure {n} of '{title}'{kind}: {context}"
    return n


def html_exporter():
    """The nbconvert exporter of the book's pages (lab look, :data:`TEMPLATE`).

    Returns
    -------
    nbconvert.HTMLExporter
    """
    import jinja2
    from nbconvert import HTMLExporter
    return HTMLExporter(template_name="lab", template_file="workbook_offline.html.j2",
                        extra_loaders=[jinja2.DictLoader({"workbook_offline.html.j2": TEMPLATE})])


def _mathjax_source() -> Path:
    src = ASSETS / "node_modules" / "mathjax" / "es5"
    if (src / "tex-svg-full.js").is_file():
        return src
    npm = shutil.which("npm")
    if npm is None:
        raise WorkbookError(f"MathJax is not installed: run `npm ci` in {ASSETS} (needs node and npm)")
    print(f"installing MathJax: npm ci in {ASSETS}", flush=True)
    r = subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--ignore-scripts"], cwd=ASSETS,
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0 or not (src / "tex-svg-full.js").is_file():
        raise WorkbookError(f"`npm ci` in {ASSETS} failed: {(r.stderr or r.stdout).strip()[-400:]}")
    return src


def install_mathjax(out) -> int:
    """Copy MathJax (SVG output, with its accessibility and menu components) to ``out/mathjax``.

    Files already there with the same size are kept; the others are written
    atomically.

    Parameters
    ----------
    out : str or Path
        The site folder.

    Returns
    -------
    int
        Number of files written.

    Raises
    ------
    WorkbookError
        If MathJax is not installed and ``npm ci`` cannot install it.
    """
    src = _mathjax_source()
    dest = Path(out) / "mathjax"
    written = 0
    for name in _MATHJAX_FILES:
        root = src / name
        for f in [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file()):
            target = dest / f.relative_to(src)
            if target.is_file() and filecmp.cmp(target, f, shallow=False):   # same content, not just size
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(target, f.read_bytes())
            written += 1
    return written
