"""Binder and Colab: the README's links and each notebook's set-up cell, made from one setting.

The repository's public address is written in one place, ``pyproject.toml``::

    [tool.workbook.hosting]
    repository = "https://github.com/<owner>/<name>"
    # ref = "v0.1.0"    # default: "v" + [project] version; or a full 40-hex commit

From it, ``python -m workbook hosting`` writes

* the block between ``<!-- hosting:begin -->`` and ``<!-- hosting:end -->`` in
  the README: the Binder badge and one Binder and one Colab link per notebook;
* the set-up cell of every notebook (the first code cell, tagged
  :data:`CELL_TAG`, and ``remove-cell`` so that the book leaves it out): on
  Colab it installs the package from the repository, anywhere else it does
  nothing.

Links and install name a release tag or a commit (``ref``), never a branch: a
branch moves, so a notebook opened today would install tomorrow's package. By
default the ref is the release tag ``v<version>`` of ``[project] version``, so a
new version leaves the README and the notebooks out of step until the command
runs again.

``python -m workbook hosting --check`` lists what is out of step and writes
nothing (``tests/unit/teaching/test_hosting.py`` calls :func:`apply` with
``check=True``), and fails while the address is a placeholder (:func:`publish_problems`),
saying how to publish. This is a maintainer's tool: it reads and writes the
checkout, not the installed package.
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

__all__ = ["CELL_TAG", "PLACEHOLDER_OWNERS", "Hosting", "apply", "colab_cell_source", "load_hosting",
           "publish_problems", "readme_block"]

#: Tag of the set-up cell in every notebook.
CELL_TAG = "colab-setup"
#: Repository owners that stand for "not published yet" (compared without case).
PLACEHOLDER_OWNERS = ("YOUR-ORG", "YOUR-NAME", "YOUR-USERNAME", "OWNER")
_BEGIN, _END = "<!-- hosting:begin -->", "<!-- hosting:end -->"
_REPO = re.compile(r"^https://github\.com/([A-Za-z0-9][A-Za-z0-9-]{0,38})/([A-Za-z0-9._-]{1,100})$")
_COMMIT = re.compile(r"^[0-9a-f]{40}$")
_TAG = re.compile(r"^v?\d+(\.\d+){1,3}([.-]?(a|b|rc|post|dev)\d*)?$")


@dataclass(frozen=True)
class Hosting:
    """Where the public repository lives, and which fixed state of it the links and the install use.

    Attributes
    ----------
    owner, name : str
        GitHub owner and repository name.
    ref : str
        A release tag (``v0.1.0``) or a full commit hash: what the links open and the Colab cell installs.
    """

    owner: str
    name: str
    ref: str

    @property
    def url(self) -> str:
        """The repository's web address."""
        return f"https://github.com/{self.owner}/{self.name}"

    @property
    def placeholder(self) -> bool:
        """True while the owner is one of :data:`PLACEHOLDER_OWNERS` (the workbook is not published)."""
        return self.owner.upper() in PLACEHOLDER_OWNERS

    @property
    def is_commit(self) -> bool:
        """True if :attr:`ref` is a commit hash, False for a release tag."""
        return bool(_COMMIT.match(self.ref))

    def binder(self, notebook: str | None = None) -> str:
        """The mybinder.org address that builds the repository at :attr:`ref` and opens JupyterLab.

        Parameters
        ----------
        notebook : str, optional
            Path of a notebook in the repository to open (default: none, the file browser).

        Returns
        -------
        str
        """
        base = f"https://mybinder.org/v2/gh/{self.owner}/{self.name}/{quote(self.ref, safe='')}"
        return base if notebook is None else f"{base}?labpath={quote(notebook, safe='')}"

    def colab(self, notebook: str) -> str:
        """The Colab address that opens a notebook of the repository at :attr:`ref` from GitHub.

        Parameters
        ----------
        notebook : str
            Path of the notebook in the repository, e.g. ``notebooks/01_....ipynb``.

        Returns
        -------
        str
        """
        return f"https://colab.research.google.com/github/{self.owner}/{self.name}/blob/{self.ref}/{notebook}"

    @property
    def pip_spec(self) -> str:
        """The ``pip install`` argument of the package at :attr:`ref`."""
        return f"workbook @ git+{self.url}@{self.ref}"


def load_hosting(root) -> Hosting:
    """Read ``[tool.workbook.hosting]`` (and ``[project] version``) of ``root/pyproject.toml``.

    Parameters
    ----------
    root : str or Path
        The repository's folder.

    Returns
    -------
    Hosting
        With ``ref`` from the table, else ``"v" + [project] version``.

    Raises
    ------
    ParameterError
        If the table is missing, the address is not ``https://github.com/<owner>/<name>``, the table
        names a ``branch`` (a moving target), or ``ref`` is neither a release tag like ``v0.1.0`` nor a
        full 40-hex commit hash.
    """
    path = Path(root) / "pyproject.toml"
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        table = data["tool"]["workbook"]["hosting"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"{path}: no readable [tool.workbook.hosting] table ({exc})") from None
    m = _REPO.match(str(table.get("repository", "")))
    if not m:
        raise ParameterError(f"{path}: [tool.workbook.hosting] repository must be "
                             f"https://github.com/<owner>/<name>, got {table.get('repository')!r}")
    if "branch" in table:
        raise ParameterError(f"{path}: [tool.workbook.hosting] branch {table['branch']!r} is not used: a branch "
                             "moves, so the Colab install would drift; remove it and set ref to a release tag "
                             "(default v<[project] version>) or a 40-hex commit")
    ref = table.get("ref")
    if ref is None:
        version = data.get("project", {}).get("version")
        if not isinstance(version, str):
            raise ParameterError(f"{path}: no ref under [tool.workbook.hosting] and no [project] version "
                                 "to make the release tag from")
        ref = f"v{version}"
    if not isinstance(ref, str) or not (_TAG.match(ref) or _COMMIT.match(ref)):
        raise ParameterError(f"{path}: [tool.workbook.hosting] ref must be a release tag like 'v0.1.0' or a "
                             f"full 40-hex commit hash (never a branch), got {ref!r}")
    return Hosting(m.group(1), m.group(2).removesuffix(".git"), ref)


def publish_problems(host: Hosting) -> list[str]:
    """What keeps the links and the Colab install from working, each with the way to fix it.

    Parameters
    ----------
    host : Hosting
        The configuration (:func:`load_hosting`).

    Returns
    -------
    list of str
        Empty once the address is a real one; else one message saying how to publish.
    """
    if not host.placeholder:
        return []
    pin = (f"push commit {host.ref} to it" if host.is_commit else
           f"commit, tag that commit {host.ref} and push the tag (git tag {host.ref} && git push origin {host.ref})")
    return [f"the repository address {host.url} is a placeholder: the README's Binder and Colab links and "
            "the notebooks' Colab install lead nowhere. To publish:\n"
            "  1. set repository = \"https://github.com/<owner>/<name>\" under [tool.workbook.hosting] in "
            "pyproject.toml (optional: ref = \"<40-hex commit>\" instead of the release tag "
            f"v<[project] version>, now {host.ref});\n"
            "  2. python -m workbook hosting   (rewrites the README block and every notebook's set-up cell);\n"
            f"  3. {pin};\n"
            "  4. python -m workbook hosting --check   (passes once the address is real and all is in step)."]


def colab_cell_source(host: Hosting) -> str:
    """Source of the set-up cell: installs the package at its tag or commit on Colab, does nothing elsewhere.

    Parameters
    ----------
    host : Hosting
        Where the package is installed from.

    Returns
    -------
    str
        Cell source (IPython syntax: ``%pip`` inside an ``if``).
    """
    what = "commit" if host.is_commit else "release"
    return (f"# Colab only: install the workbook package, {what} {host.ref} (does nothing on JupyterLab, "
            "JupyterHub or Binder).\n"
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

    A notebook is in step when its set-up cell is the one :func:`colab_cell_source` makes, in its
    place; the order of the keys in its JSON does not matter. A notebook out of step is written back
    with only that cell changed (``json`` with one-space indent, keys in their order).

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
        nb = json.loads(path.read_text(encoding="utf-8"))
        new = _with_setup_cell(nb, source)
        if new != nb:
            changed.append(path)
            if not check:
                atomic_write(path, json.dumps(new, indent=1, ensure_ascii=False) + "\n")
    return changed
