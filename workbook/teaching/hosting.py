"""Binder and Colab: the README's links and each notebook's set-up cell, made from one setting.

The repository's public address is written in one place, ``pyproject.toml``::

    [tool.workbook.hosting]
    repository = "https://github.com/<owner>/<name>"
    branch = "main"

From it, ``python -m workbook hosting`` writes

* the block between ``<!-- hosting:begin -->`` and ``<!-- hosting:end -->`` in
  the README: the Binder badge and one Binder and one Colab link per notebook;
* the set-up cell of every notebook (the first code cell, tagged
  :data:`CELL_TAG`, and ``remove-cell`` so that the book leaves it out): on
  Colab it installs the package from the repository, anywhere else it does
  nothing.

``python -m workbook hosting --check`` lists what is out of step and writes
nothing (``tests/unit/teaching/test_hosting.py`` runs it). This is a maintainer's tool: it
reads and writes the checkout, not the installed package.
"""
from __future__ import annotations

import json
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from ..core.errors import ParameterError
from ..core.files import atomic_write
from .book import REMOVE_TAG, list_notebooks, notebook_title

__all__ = ["CELL_TAG", "Hosting", "apply", "colab_cell_source", "load_hosting", "readme_block"]

#: Tag of the set-up cell in every notebook.
CELL_TAG = "colab-setup"
_BEGIN, _END = "<!-- hosting:begin -->", "<!-- hosting:end -->"
_REPO = re.compile(r"^https://github\.com/([A-Za-z0-9][A-Za-z0-9-]{0,38})/([A-Za-z0-9._-]{1,100})$")
_BRANCH = re.compile(r"^[A-Za-z0-9._/-]{1,100}$")


@dataclass(frozen=True)
class Hosting:
    """Where the public repository lives.

    Attributes
    ----------
    owner, name : str
        GitHub owner and repository name.
    branch : str
        Branch the links and the Colab install point at.
    """

    owner: str
    name: str
    branch: str = "main"

    @property
    def url(self) -> str:
        """The repository's web address."""
        return f"https://github.com/{self.owner}/{self.name}"

    def binder(self, notebook: str | None = None) -> str:
        """The mybinder.org address that builds the repository and opens JupyterLab.

        Parameters
        ----------
        notebook : str, optional
            Path of a notebook in the repository to open (default: none, the file browser).

        Returns
        -------
        str
        """
        base = f"https://mybinder.org/v2/gh/{self.owner}/{self.name}/{quote(self.branch, safe='')}"
        return base if notebook is None else f"{base}?labpath={quote(notebook, safe='')}"

    def colab(self, notebook: str) -> str:
        """The Colab address that opens a notebook of the repository from GitHub.

        Parameters
        ----------
        notebook : str
            Path of the notebook in the repository, e.g. ``notebooks/01_....ipynb``.

        Returns
        -------
        str
        """
        return f"https://colab.research.google.com/github/{self.owner}/{self.name}/blob/{self.branch}/{notebook}"

    @property
    def pip_spec(self) -> str:
        """The ``pip install`` argument of the package at :attr:`branch`."""
        return f"workbook @ git+{self.url}@{self.branch}"


def load_hosting(root) -> Hosting:
    """Read ``[tool.workbook.hosting]`` of ``root/pyproject.toml``.

    Parameters
    ----------
    root : str or Path
        The repository's folder.

    Returns
    -------
    Hosting

    Raises
    ------
    ParameterError
        If the table is missing or the address is not ``https://github.com/<owner>/<name>``.
    """
    path = Path(root) / "pyproject.toml"
    try:
        table = tomllib.loads(path.read_text(encoding="utf-8"))["tool"]["workbook"]["hosting"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"{path}: no readable [tool.workbook.hosting] table ({exc})") from None
    m = _REPO.match(str(table.get("repository", "")))
    if not m:
        raise ParameterError(f"{path}: [tool.workbook.hosting] repository must be "
                             f"https://github.com/<owner>/<name>, got {table.get('repository')!r}")
    branch = str(table.get("branch", "main"))
    if not _BRANCH.match(branch):
        raise ParameterError(f"{path}: [tool.workbook.hosting] branch {branch!r} is not a branch name")
    return Hosting(m.group(1), m.group(2).removesuffix(".git"), branch)


def colab_cell_source(host: Hosting) -> str:
    """Source of the set-up cell: installs the package on Colab, does nothing elsewhere.

    Parameters
    ----------
    host : Hosting
        Where the package is installed from.

    Returns
    -------
    str
        Cell source (IPython syntax: ``%pip`` inside an ``if``).
    """
    return ("# Colab only: install the workbook package (does nothing on JupyterLab, JupyterHub or Binder).\n"
            "import sys\n"
            "if \"google.colab\" in sys.modules:\n"
            f"    %pip install --quiet \"{host.pip_spec}\"\n")


def readme_block(root, host: Hosting) -> str:
    """The README's block: the Binder badge, and a Binder and a Colab link per notebook.

    Parameters
    ----------
    root : str or Path
        The repository's folder (its ``notebooks/`` are listed).
    host : Hosting
        Where the links point.

    Returns
    -------
    str
        Markdown, from ``<!-- hosting:begin -->`` to ``<!-- hosting:end -->``.
    """
    root = Path(root)
    lines = [_BEGIN,
             f"[![Binder](https://mybinder.org/badge_logo.svg)]({host.binder('notebooks/00_start_here.ipynb')})",
             "",
             "| notebook | Binder | Colab |",
             "|---|---|---|"]
    import nbformat
    for path in list_notebooks(root / "notebooks"):
        rel = f"notebooks/{path.name}"
        title = notebook_title(nbformat.read(path, as_version=4)).replace("|", "\\|")
        lines.append(f"| {title} | [launch]({host.binder(rel)}) | [open]({host.colab(rel)}) |")
    lines.append(_END)
    return "\n".join(lines)


def _with_setup_cell(nb: dict, source: str) -> dict:
    """``nb`` with its set-up cell (tagged :data:`CELL_TAG`) holding ``source``, after the title.

    The cell's input is collapsed (``jupyter.source_hidden``): outside Colab it does nothing, and a
    student in JupyterLab sees one collapsed line instead of an installation address.
    """
    cells = [c for c in nb["cells"] if CELL_TAG not in c.get("metadata", {}).get("tags", [])]
    cell = {"cell_type": "code", "execution_count": None, "id": "colab-setup",
            "metadata": {"jupyter": {"source_hidden": True}, "tags": [CELL_TAG, REMOVE_TAG]}, "outputs": [],
            "source": source.splitlines(keepends=True)}
    at = 1 if cells and cells[0]["cell_type"] == "markdown" else 0
    return dict(nb, cells=cells[:at] + [cell] + cells[at:])


def apply(root, check: bool = False) -> list[Path]:
    """Bring the README block and every notebook's set-up cell in step with ``pyproject.toml``.

    Parameters
    ----------
    root : str or Path
        The repository's folder.
    check : bool
        Only report what is out of step; write nothing.

    Returns
    -------
    list of Path
        The files that were (or, with ``check``, would be) changed.

    Raises
    ------
    ParameterError
        If the configuration is invalid or the README has no hosting block.
    """
    import nbformat
    root = Path(root)
    host = load_hosting(root)
    changed = []
    readme = root / "README.md"
    text = readme.read_text(encoding="utf-8")
    if text.count(_BEGIN) != 1 or text.count(_END) != 1:
        raise ParameterError(f"{readme}: needs exactly one {_BEGIN} ... {_END} block")
    head, rest = text.split(_BEGIN)
    new_text = head + readme_block(root, host) + rest.split(_END, 1)[1]
    if new_text != text:
        changed.append(readme)
        if not check:
            atomic_write(readme, new_text)
    source = colab_cell_source(host)
    for path in list_notebooks(root / "notebooks"):
        raw = path.read_text(encoding="utf-8")
        new = nbformat.writes(nbformat.from_dict(_with_setup_cell(json.loads(raw), source))) + "\n"
        if new != raw:
            changed.append(path)
            if not check:
                atomic_write(path, new)
    return changed
