"""Binder and Colab: the README's links and the notebooks' set-up cell agree with pyproject.toml.

What can be checked without the services: the links' form, the set-up cell
doing nothing outside Colab (it runs under nbval and in JupyterLab like any
cell) and, with a stand-in ``google.colab`` module, calling ``%pip`` with the
repository's address. A real Binder build and a real Colab session are not
reachable from here.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import types
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from IPython.core.inputtransformer2 import TransformerManager

from notebook_checks import NOTEBOOKS, ROOT
from workbook.core.errors import ParameterError
from workbook.teaching.hosting import CELL_TAG, apply, colab_cell_source, load_hosting


def test_readme_and_notebooks_in_step_with_pyproject():
    assert apply(ROOT, check=True) == []


def test_every_notebook_has_the_setup_cell_as_its_first_code_cell():
    host = load_hosting(ROOT)
    for path in NOTEBOOKS:
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        code = [c for c in cells if c["cell_type"] == "code"]
        assert CELL_TAG in code[0]["metadata"]["tags"], path.name
        assert code[0]["metadata"].get("jupyter", {}).get("source_hidden") is True, path.name   # collapsed
        assert "".join(code[0]["source"]) == colab_cell_source(host), path.name
        assert sum(CELL_TAG in c.get("metadata", {}).get("tags", []) for c in cells) == 1, path.name


def test_readme_links_open_each_notebook():
    host = load_hosting(ROOT)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("<!-- hosting:begin -->")[1].split("<!-- hosting:end -->")[0]
    for path in NOTEBOOKS:
        rel = f"notebooks/{path.name}"
        binder = urlparse(host.binder(rel))
        assert binder.netloc == "mybinder.org" and binder.path == f"/v2/gh/{host.owner}/{host.name}/{host.branch}"
        assert unquote(binder.query) == f"labpath={rel}"
        colab = urlparse(host.colab(rel))
        assert colab.path == f"/github/{host.owner}/{host.name}/blob/{host.branch}/{rel}"
        assert host.binder(rel) in block and host.colab(rel) in block, path.name
    assert "https://mybinder.org/badge_logo.svg" in block


def _run_cell(source: str, colab: bool) -> list:
    """Execute the cell as IPython would, with ``get_ipython`` recording line magics."""
    calls = []
    shell = types.SimpleNamespace(run_line_magic=lambda name, line, *a: calls.append((name, line)))
    code = TransformerManager().transform_cell(source)
    saved = sys.modules.pop("google.colab", None)
    if colab:
        sys.modules["google.colab"] = types.ModuleType("google.colab")
    try:
        exec(compile(code, "<colab-setup>", "exec"), {"get_ipython": lambda: shell})
    finally:
        sys.modules.pop("google.colab", None)
        if saved is not None:
            sys.modules["google.colab"] = saved
    return calls


def test_setup_cell_does_nothing_outside_colab():
    assert _run_cell(colab_cell_source(load_hosting(ROOT)), colab=False) == []


def test_setup_cell_installs_the_package_on_colab():
    host = load_hosting(ROOT)
    calls = _run_cell(colab_cell_source(host), colab=True)
    assert calls == [("pip", f'install --quiet "workbook @ git+{host.url}@{host.branch}"')]


def _copy_repo(tmp_path: Path) -> Path:
    root = tmp_path / "repo"
    (root / "notebooks").mkdir(parents=True)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, root / name)
    for path in NOTEBOOKS[:2]:
        shutil.copy(path, root / "notebooks" / path.name)
    return root


def test_changing_the_address_rewrites_links_and_cells(tmp_path):
    root = _copy_repo(tmp_path)
    py = root / "pyproject.toml"
    old = load_hosting(root)
    py.write_text(py.read_text(encoding="utf-8").replace(old.url, "https://github.com/some-lab/flex-book"),
                  encoding="utf-8")
    assert len(apply(root, check=True)) == 3          # README and both notebooks
    assert len(apply(root)) == 3 and apply(root, check=True) == []
    text = (root / "README.md").read_text(encoding="utf-8")
    assert "mybinder.org/v2/gh/some-lab/flex-book/main" in text and old.owner not in text.split("hosting:begin")[1].split("hosting:end")[0]
    cell = json.loads((root / "notebooks" / NOTEBOOKS[0].name).read_text(encoding="utf-8"))["cells"][1]
    assert "git+https://github.com/some-lab/flex-book@main" in "".join(cell["source"])


@pytest.mark.parametrize("value", ["", "http://github.com/a/b", "https://gitlab.com/a/b",
                                   "https://github.com/a", "https://github.com/a/b/c", 42])
def test_invalid_address_is_refused(tmp_path, value):
    root = _copy_repo(tmp_path)
    py = root / "pyproject.toml"
    text = py.read_text(encoding="utf-8").replace(f'"{load_hosting(ROOT).url}"', json.dumps(value))
    py.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError, match="repository must be"):
        load_hosting(root)


@pytest.mark.slow
def test_cli_check_reports_out_of_step_and_exits_1(tmp_path):
    root = _copy_repo(tmp_path)
    nb = root / "notebooks" / NOTEBOOKS[0].name
    cells = json.loads(nb.read_text(encoding="utf-8"))
    cells["cells"] = [c for c in cells["cells"] if CELL_TAG not in c.get("metadata", {}).get("tags", [])]
    nb.write_text(json.dumps(cells), encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "workbook", "hosting", "--check", "--root", str(root)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1 and f"out of step: notebooks/{nb.name}" in run.stdout
    run = subprocess.run([sys.executable, "-m", "workbook", "hosting", "--root", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1 and "is not the workbook's repository" in run.stderr
