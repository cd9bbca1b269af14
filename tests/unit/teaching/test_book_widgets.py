"""The static book shows each widget as the images it showed first, with a note that its sliders need a kernel.

The conversion (:func:`widget_images`, :func:`prepare_notebook`) is checked on
widget states made here; one small notebook run on a real kernel, as the book
runs it, checks that the page shows an explorer's *initial* figure although a
later cell moves its slider.
"""
import base64
import io

import nbformat
import numpy as np
import pytest
from PIL import Image

from workbook.teaching.book_html import _WIDGET_IMAGE_NOTE, _WIDGET_NOTE, prepare_notebook, widget_images

VIEW = "application/vnd.jupyter.widget-view+json"


def _png(color, size=(8, 6)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, color).save(buf, format="png")
    return buf.getvalue()


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def _explorer_state(pngs, width="640px"):
    """Widget states and buffers of a VBox([HBox([slider]), Image, Image, ...]) as nbclient records them."""
    state = {"box": {"_model_name": "VBoxModel", "children": ["IPY_MODEL_row"] + [f"IPY_MODEL_img{i}" for i in
                                                                                      range(len(pngs))]},
             "row": {"_model_name": "HBoxModel", "children": ["IPY_MODEL_slider"]},
             "slider": {"_model_name": "FloatSliderModel", "value": 1.0, "layout": "IPY_MODEL_lay"},
             "lay": {"_model_name": "LayoutModel", "width": width}}
    buffers = {}
    for i, png in enumerate(pngs):
        state[f"img{i}"] = {"_model_name": "ImageModel", "format": "png", "layout": "IPY_MODEL_lay"}
        buffers[f"img{i}"] = {("value",): {"data": _b64(png), "encoding": "base64", "path": ["value"]}}
    return state, buffers


def test_images_are_found_in_view_order_with_their_width():
    red, blue = _png("red"), _png("blue")
    state, buffers = _explorer_state([red, blue])
    found = widget_images("box", state, buffers)
    assert [base64.b64decode(f["png"]) for f in found] == [red, blue]
    assert [f["width"] for f in found] == [640, 640]
    assert widget_images("row", state, buffers) == []                 # a view without images
    assert widget_images("missing", state, buffers) == []
    state["lay"]["width"] = "50%"                                     # not a width in pixels
    assert [f["width"] for f in widget_images("box", state, buffers)] == [None, None]
    state["row"]["children"].append("IPY_MODEL_box")                  # a cycle ends
    assert len(widget_images("box", state, buffers)) == 2
    state["img0"]["format"] = "jpeg"                                  # PNG only
    del buffers["img1"]                                               # no value yet
    assert widget_images("box", state, buffers) == []


def _executed(outputs, widgets=None):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("Move the sliders."),
                                         nbformat.v4.new_code_cell("explorer")])
    nb.cells[1].outputs = [nbformat.from_dict(o) for o in outputs]
    if widgets:
        nb.metadata["widgets"] = widgets
    return nb


def test_a_widget_view_becomes_its_images_and_a_note():
    red = _png("red")
    view = {"output_type": "display_data", "data": {VIEW: {"model_id": "box"}, "text/plain": "VBox(...)"},
            "metadata": {"workbook_widget_images": [{"png": _b64(red), "width": 640}]}}
    nb = _executed([view], widgets={"application/vnd.jupyter.widget-state+json": {"state": {}}})
    assert prepare_notebook(nb, "T") == 1
    assert "widgets" not in nb.metadata
    image, note = nb.cells[1].outputs
    assert base64.b64decode(image.data["image/png"]) == red
    assert image.metadata["width"] == 640 and "initial state" in image.metadata["alt"]
    assert "workbook_initial_state" not in image.metadata
    assert note.data == {"text/html": _WIDGET_IMAGE_NOTE} and "running Jupyter kernel" in _WIDGET_IMAGE_NOTE


def test_a_widget_without_images_becomes_the_note_only():
    nb = _executed([{"output_type": "display_data", "data": {VIEW: {"model_id": "box"}}, "metadata": {}}])
    assert prepare_notebook(nb, "T") == 0
    assert [o.data for o in nb.cells[1].outputs] == [{"text/html": _WIDGET_NOTE}]
    assert "figure they draw" not in _WIDGET_NOTE          # no such figure on the page


def _pixels(png) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


@pytest.mark.slow
def test_the_page_shows_the_explorer_as_it_was_first_shown(tmp_path):
    """Run on a kernel as the book runs it: a later cell moves the slider, the page keeps the first image."""
    from workbook.teaching.book import execute_notebooks
    from workbook.viz import FreeMotionExplorer
    path = tmp_path / "widgets.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("The explorer."),
        nbformat.v4.new_code_cell("from workbook.viz import FreeMotionExplorer\nexplorer = FreeMotionExplorer()\n"
                                  "explorer"),
        nbformat.v4.new_code_cell("explorer.set(v0=10.0);")]), path)
    (nb, _, failure), = execute_notebooks([path], cell_timeout=120, workers=1, log=lambda s: None)
    assert failure is None
    assert prepare_notebook(nb, "widgets") == 1
    image, note = nb.cells[1].outputs
    shown = _pixels(base64.b64decode(image.data["image/png"]))
    first, moved = FreeMotionExplorer(), FreeMotionExplorer()
    moved.set(v0=10.0)
    assert np.array_equal(shown, _pixels(first.image.value))
    assert not np.array_equal(shown, _pixels(moved.image.value))
    assert image.metadata["width"] == int(first.image.layout.width.removesuffix("px"))
    assert note.data["text/html"] == _WIDGET_IMAGE_NOTE
