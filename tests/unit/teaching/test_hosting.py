"""Binder and Colab: the README's links and the notebooks' set-up cell agree with pyproject.toml.

What can be checked without the services: the links' form, the set-up cell
doing nothing outside Colab (it runs under nbval and in JupyterLab like any
cell) and, with a stand-in ``google.colab`` module, calling ``%pip`` with the
repository's address at its release tag (never a branch), and ``hosting --check``
failing on the placeholder address. A real Binder build and a real Colab
session are not reachable from here.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
import types
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from IPython.core.inputtransformer2 import TransformerManager

from notebook_checks import NOTEBOOKS, ROOT
from workbook.core.errors import ParameterError
from workbook.teaching.hosting import CELL_TAG, apply, colab_cell_source, load_hosting, publish_problems

#: The release tag the links and the install must name: "v" + [project] version (read here directly).
TAG = "v" + tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
COMMIT = "0123456789abcdef0123456789abcdef01234567"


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
        assert binder.netloc == "mybinder.org" and binder.path == f"/v2/gh/{host.owner}/{host.name}/{TAG}"
        assert unquote(binder.query) == f"labpath={rel}"
        colab = urlparse(host.colab(rel))
        assert colab.path == f"/github/{host.owner}/{host.name}/blob/{TAG}/{rel}"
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
    assert calls == [("pip", f'install --quiet "workbook @ git+{host.url}@{TAG}"')]
    assert host.ref == TAG and "@main" not in colab_cell_source(host)


def _copy_repo(tmp_path: Path) -> Path:
    root = tmp_path / "repo"
    (root / "notebooks").mkdir(parents=True)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, root / name)
    for path in NOTEBOOKS[:2]:
        shutil.copy(path, root / "notebooks" / path.name)
    return root


def _set_hosting(root: Path, lines: str) -> None:
    """Replace the [tool.workbook.hosting] table of the copy's pyproject.toml (the table is the file's last)."""
    py = root / "pyproject.toml"
    text = py.read_text(encoding="utf-8")
    head, table = text.split("[tool.workbook.hosting]\n")
    rest = table.split("\n[", 1)[1] if "\n[" in table else ""
    py.write_text(head + "[tool.workbook.hosting]\n" + lines + ("\n[" + rest if rest else ""), encoding="utf-8")


def test_changing_the_address_rewrites_links_and_cells(tmp_path):
    root = _copy_repo(tmp_path)
    py = root / "pyproject.toml"
    old = load_hosting(root)
    py.write_text(py.read_text(encoding="utf-8").replace(old.url, "https://github.com/some-lab/flex-book"),
                  encoding="utf-8")
    assert len(apply(root, check=True)) == 3          # README and both notebooks
    assert len(apply(root)) == 3 and apply(root, check=True) == []
    text = (root / "README.md").read_text(encoding="utf-8")
    assert f"mybinder.org/v2/gh/some-lab/flex-book/{TAG}" in text and old.owner not in text.split("hosting:begin")[1].split("hosting:end")[0]
    cell = json.loads((root / "notebooks" / NOTEBOOKS[0].name).read_text(encoding="utf-8"))["cells"][1]
    assert f"git+https://github.com/some-lab/flex-book@{TAG}" in "".join(cell["source"])


def test_a_new_version_puts_links_and_cells_out_of_step_until_rewritten(tmp_path):
    root = _copy_repo(tmp_path)
    py = root / "pyproject.toml"
    version = TAG[1:]
    py.write_text(py.read_text(encoding="utf-8").replace(f'version = "{version}"', 'version = "9.8.7"', 1),
                  encoding="utf-8")
    assert load_hosting(root).ref == "v9.8.7"
    assert len(apply(root, check=True)) == 3
    apply(root)
    cell = json.loads((root / "notebooks" / NOTEBOOKS[1].name).read_text(encoding="utf-8"))["cells"][1]
    assert "".join(cell["source"]).endswith('motion-control-workbook@v9.8.7"\n')
    assert "/blob/v9.8.7/notebooks/" in (root / "README.md").read_text(encoding="utf-8")


def test_a_commit_ref_pins_links_and_install(tmp_path):
    root = _copy_repo(tmp_path)
    _set_hosting(root, f'repository = "https://github.com/some-lab/flex-book"\nref = "{COMMIT}"\n')
    host = load_hosting(root)
    assert host.is_commit and not host.placeholder
    assert host.pip_spec == f"workbook @ git+https://github.com/some-lab/flex-book@{COMMIT}"
    assert host.binder() == f"https://mybinder.org/v2/gh/some-lab/flex-book/{COMMIT}"
    assert f"commit {COMMIT}" in colab_cell_source(host)


@pytest.mark.parametrize("ref", ["main", "master", "develop", "latest", "v1", "0123abc", "release/1.0", COMMIT.upper(), 7])
def test_a_branch_or_a_short_hash_is_refused(tmp_path, ref):
    root = _copy_repo(tmp_path)
    _set_hosting(root, f'repository = "https://github.com/some-lab/flex-book"\nref = {json.dumps(ref)}\n')
    with pytest.raises(ParameterError, match="ref must be a release tag"):
        load_hosting(root)


@pytest.mark.parametrize("ref", ["v0.2.0", "1.2.3", "v2.0.0rc1", "v1.0.0.post1", "2026.12"])
def test_release_tags_are_accepted(tmp_path, ref):
    root = _copy_repo(tmp_path)
    _set_hosting(root, f'repository = "https://github.com/some-lab/flex-book"\nref = "{ref}"\n')
    assert load_hosting(root).ref == ref


def test_a_branch_key_is_refused(tmp_path):
    root = _copy_repo(tmp_path)
    _set_hosting(root, 'repository = "https://github.com/some-lab/flex-book"\nbranch = "main"\n')
    with pytest.raises(ParameterError, match="branch 'main' is not used: a branch moves"):
        load_hosting(root)


def test_placeholder_is_a_publishing_problem_and_a_real_address_is_not(tmp_path):
    assert load_hosting(ROOT).owner == "YOUR-ORG"          # this checkout is not published
    problems = publish_problems(load_hosting(ROOT))
    assert len(problems) == 1 and "placeholder" in problems[0]
    assert f"git tag {TAG}" in problems[0] and "python -m workbook hosting" in problems[0]
    root = _copy_repo(tmp_path)
    _set_hosting(root, 'repository = "https://github.com/some-lab/flex-book"\n')
    assert publish_problems(load_hosting(root)) == []


def test_rewrite_changes_only_the_setup_cell_and_keeps_key_order(tmp_path):
    """A notebook whose JSON keys are not sorted is in step; rewriting it changes only the set-up cell."""
    root = _copy_repo(tmp_path)
    nb_path = root / "notebooks" / NOTEBOOKS[0].name
    nb = json.loads(nb_path.read_text(encoding="utf-8"))
    shuffled = dict(reversed(list(nb.items())), cells=[dict(reversed(list(c.items()))) for c in nb["cells"]])
    nb_path.write_text(json.dumps(shuffled, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    assert nb_path not in apply(root, check=True)            # key order does not matter
    _set_hosting(root, 'repository = "https://github.com/some-lab/flex-book"\n')
    assert nb_path in apply(root)
    after = json.loads(nb_path.read_text(encoding="utf-8"))
    assert list(after) == list(shuffled)                     # top-level key order kept

    def without_setup(d):
        return dict(d, cells=[c for c in d["cells"] if CELL_TAG not in c.get("metadata", {}).get("tags", [])])

    assert json.dumps(without_setup(after)) == json.dumps(without_setup(shuffled))   # same cells, same key order
    assert "some-lab/flex-book" in "".join(after["cells"][1]["source"])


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


def _hosting(root: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "workbook", "hosting", "--root", str(root), *args],
                          capture_output=True, text=True, timeout=60)


@pytest.mark.slow
def test_cli_check_fails_on_the_placeholder_and_says_how_to_publish(tmp_path):
    root = _copy_repo(tmp_path)                  # this checkout's placeholder address
    run = _hosting(root)                          # the README block of the two copied notebooks; says so too
    assert run.returncode == 0 and "updated: README.md" in run.stdout and "placeholder" in run.stdout
    run = _hosting(root, "--check")               # in step, and still failing
    assert run.returncode == 1 and "in step" in run.stdout
    assert "not published" in run.stderr and "YOUR-ORG/motion-control-workbook is a placeholder" in run.stderr
    assert "To publish:" in run.stderr and f"git tag {TAG}" in run.stderr
    run = _hosting(root, "--check", "--allow-placeholder")     # before publishing: in step, placeholder noted
    assert run.returncode == 0 and "note:" in run.stdout and "placeholder" in run.stdout
    run = _hosting(root, "--allow-placeholder")
    assert run.returncode == 1 and "only goes with --check" in run.stderr


@pytest.mark.slow
def test_cli_check_passes_once_published(tmp_path):
    root = _copy_repo(tmp_path)
    _set_hosting(root, 'repository = "https://github.com/some-lab/flex-book"\n')
    assert _hosting(root, "--check").returncode == 1            # links and cells still name the placeholder
    assert _hosting(root).returncode == 0
    run = _hosting(root, "--check")
    assert run.returncode == 0 and "placeholder" not in run.stdout + run.stderr
    assert f"https://github.com/some-lab/flex-book at {TAG}" in run.stdout
