"""Static HTML book: execute every notebook and publish it without a server or a network.

``python -m workbook book --out site/`` runs each notebook of ``notebooks/``
top to bottom on a fresh kernel (nbclient; two at a time by default, each
within a time limit), converts it to HTML (nbconvert, images embedded as data
URIs with alt texts, meshcat clips as self-contained iframes, MathJax served
from the site itself: see :mod:`~workbook.teaching.book_html`) and writes an
``index.html`` listing the pages in notebook order (the order of their numeric
file-name prefixes) with their titles (first heading of each notebook). Each
page gets a small navigation bar (index, previous, next). Progress is printed
per notebook; every page is written atomically.

The kernels run with ``WORKBOOK_ANIMATION_MODE=static`` (no meshcat server,
clips embedded) and the inline matplotlib backend. Widget sliders need a live
kernel: the page shows a note in their place, and every explorer notebook also
shows its figure as a plain image.
"""
from __future__ import annotations

import asyncio
import html
import json
import os
import re
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import ParameterError, WorkbookError
from ..core.files import atomic_write
from .book_html import KERNEL_SETUP, html_exporter, install_mathjax, prepare_notebook

__all__ = ["NOTEBOOK_DIR", "Page", "NotebookTimeout", "notebook_title", "list_notebooks", "execute_notebooks",
           "build_book"]

#: The notebooks folder of the repository.
NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"


@dataclass(frozen=True)
class Page:
    """One page of the book: source notebook, output file name, title, build time (s).

    Attributes
    ----------
    source : Path
        The executed notebook.
    href : str
        File name of the page in the output folder (``<stem>.html``).
    title : str
        Title shown in the index and the navigation bar.
    seconds : float
        Time to read and execute the notebook (s).
    images : int
        Number of images on the page (each with an alt text).
    """

    source: Path
    href: str
    title: str
    seconds: float
    images: int = 0


class NotebookTimeout(WorkbookError):
    """A notebook of the book did not finish within its time limit (its kernel is shut down)."""


def notebook_title(nb) -> str:
    """Title of a notebook: text of its first Markdown heading.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A notebook read with :func:`nbformat.read`.

    Returns
    -------
    str
        The heading text; empty if no Markdown cell has a heading (the
        caller then uses the file name).
    """
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            m = re.search(r"^\s*#{1,6}\s+(.+?)\s*$", cell.source, flags=re.M)
            if m:
                return m.group(1).strip()
    return ""


def list_notebooks(folder=None) -> list[Path]:
    """Notebooks of ``folder`` (default :data:`NOTEBOOK_DIR`) in notebook order.

    Parameters
    ----------
    folder : str or Path, optional
        Folder to list (default :data:`NOTEBOOK_DIR`).

    Returns
    -------
    list of Path
        ``*.ipynb`` files not starting with ``.``, sorted by their leading
        number (names without one last), then by name.

    Raises
    ------
    ParameterError
        If ``folder`` is not an existing directory.
    """
    folder = Path(folder) if folder is not None else NOTEBOOK_DIR
    if not folder.is_dir():
        raise ParameterError(f"folder must be an existing directory, got {folder}")

    def key(p: Path):
        m = re.match(r"(\d+)", p.name)
        return (int(m.group(1)) if m else 10 ** 9, p.name)

    return sorted((p for p in folder.glob("*.ipynb") if not p.name.startswith(".")), key=key)


_NAV = """<nav style="font-family:sans-serif;font-size:14px;padding:6px 12px;background:#eef3f8;
border-bottom:1px solid #c9d6e3" aria-label="book"><a href="index.html">&#8962; Index</a>{prev}{next}</nav>"""

_ENV = {"WORKBOOK_ANIMATION_MODE": "static", "MPLBACKEND": "module://matplotlib_inline.backend_inline",
        "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
_TIMES = ".book-times.json"
#: Cells with this tag are left out of the book (as in Jupyter Book), e.g. the Colab set-up cell.
REMOVE_TAG = "remove-cell"   # seconds per notebook of the last build: longest first next time


def _nav(pages: list, i: int) -> str:
    prev = (f' &nbsp;|&nbsp; <a href="{pages[i - 1][0]}">&larr; {html.escape(pages[i - 1][1])}</a>'
            if i > 0 else "")
    nxt = (f' &nbsp;|&nbsp; <a href="{pages[i + 1][0]}">{html.escape(pages[i + 1][1])} &rarr;</a>'
           if i + 1 < len(pages) else "")
    return _NAV.format(prev=prev, next=nxt)


async def _execute_one(path: Path, cell_timeout: int, notebook_timeout: float, slots, log):
    import nbformat
    from nbclient import NotebookClient
    from traitlets.config import Config
    async with slots:
        t0 = time.perf_counter()
        log(f"  running {path.name} ...")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")        # cells without ids (nbformat normalises them)
            nb = nbformat.read(path, as_version=4)
        nb.cells = [c for c in nb.cells if REMOVE_TAG not in c.metadata.get("tags", [])]
        nb.cells.insert(0, nbformat.v4.new_code_cell(KERNEL_SETUP))
        # Unix sockets, not TCP: a port picked for the kernel can be taken by another kernel first.
        with tempfile.TemporaryDirectory(prefix="workbook-book-") as sockets:
            config = Config({"KernelManager": {"transport": "ipc", "ip": str(Path(sockets) / "kernel")}})
            client = NotebookClient(nb, timeout=cell_timeout, kernel_name="python3", config=config,
                                    resources={"metadata": {"path": str(path.parent)}})
            run = asyncio.ensure_future(client.async_execute())
            try:
                done, _ = await asyncio.wait({run}, timeout=notebook_timeout)
            finally:               # timed out, or this task cancelled: stop the run (its kernel shuts down;
                if not run.done():  # nbclient turns the cancellation into DeadKernelError after cleanup)
                    run.cancel()
                    await asyncio.gather(run, return_exceptions=True)
            if not done:
                raise NotebookTimeout(f"{path.name} did not finish within {notebook_timeout:g} s")
            run.result()
        del nb.cells[0]
        for cell in nb.cells:                       # number the cells as if the setup had not run
            for item in [cell, *cell.get("outputs", [])]:
                if item.get("execution_count"):
                    item["execution_count"] -= 1
        sec = time.perf_counter() - t0
        log(f"  done    {path.name} in {sec:.1f} s")
        return nb, sec


async def _execute_all(paths, cell_timeout, notebook_timeout, workers, log):
    slots = asyncio.Semaphore(workers)
    tasks = [asyncio.ensure_future(_execute_one(p, cell_timeout, notebook_timeout, slots, log)) for p in paths]
    try:
        return await asyncio.gather(*tasks)
    finally:                                        # a failure stops the others (their kernels shut down)
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)


def execute_notebooks(paths, cell_timeout: int = 300, notebook_timeout: float = 900, workers: int = 2,
                      order=None, log=print) -> list:
    """Execute notebooks on fresh kernels, ``workers`` at a time, as the book runs them.

    Parameters
    ----------
    paths : sequence of Path
        The notebooks.
    cell_timeout : int
        Time limit per cell (s).
    notebook_timeout : float
        Time limit per notebook (s); its kernel is shut down when it is exceeded.
    workers : int
        Notebooks executed at the same time (each on its own kernel process).
    order : dict, optional
        ``{file name: expected seconds}``: the longest start first (better
        balance); unknown notebooks start in the given order, before the known ones.
    log : callable
        Called with one progress line per start and end of a notebook.

    Returns
    -------
    list of tuple
        ``(notebook, seconds)`` per path, in the order of ``paths``.

    Raises
    ------
    NotebookTimeout
        If a notebook exceeds ``notebook_timeout``.
    nbclient.exceptions.CellExecutionError
        If a cell raises (or exceeds ``cell_timeout``).
    """
    order = order or {}
    ranked = sorted(range(len(paths)), key=lambda i: -order.get(Path(paths[i]).name, float("inf")))
    saved = {k: os.environ.get(k) for k in _ENV}
    os.environ.update(_ENV)                         # the kernels inherit the environment
    try:
        done = asyncio.run(_execute_all([Path(paths[i]) for i in ranked], cell_timeout, notebook_timeout,
                                        workers, log))
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    result = [None] * len(paths)
    for i, r in zip(ranked, done):
        result[i] = r
    return result


def _check_args(paths, timeout, notebook_timeout, workers):
    for name, v, lo, hi in (("timeout", timeout, 10, 3600), ("notebook_timeout", notebook_timeout, 10, 36000),
                            ("workers", workers, 1, 16)):
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ParameterError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
    if not paths:
        raise ParameterError("notebooks must name at least one notebook")
    for p in paths:
        if not p.is_file() or p.suffix != ".ipynb":
            raise ParameterError(f"notebooks must be existing .ipynb files, got {p}")


def _read_times(out: Path) -> dict:
    try:
        return {k: float(v) for k, v in json.loads((out / _TIMES).read_text(encoding="utf-8")).items()}
    except (OSError, ValueError, AttributeError, TypeError):
        return {}


def build_book(out, notebooks=None, timeout: int = 300, book_title: str | None = None,
               verbose: bool = True, workers: int = 2, notebook_timeout: int = 900) -> list[Page]:
    """Execute notebooks and write the static, offline HTML site to ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created; existing pages are overwritten, each atomically).
    notebooks : sequence of path, optional
        Notebooks to include, in this order (default: every notebook of
        :data:`NOTEBOOK_DIR`, see :func:`list_notebooks`).
    timeout : int
        Time limit per cell (s), 10 to 3600.
    book_title : str, optional
        Title of the index page.
    verbose : bool
        Print progress: one line when a notebook starts and ends (with its
        time), one per page written, the total time.
    workers : int
        Notebooks executed at the same time, 1 to 16.
    notebook_timeout : int
        Time limit per notebook (s), 10 to 36000.

    Returns
    -------
    list of Page
        In index order.

    Raises
    ------
    ParameterError
        For a missing notebook or a bad ``timeout``, ``notebook_timeout`` or ``workers``.
    NotebookTimeout
        If a notebook exceeds ``notebook_timeout``.
    nbclient.exceptions.CellExecutionError
        If a notebook fails: a book with a broken page is not written silently.
    WorkbookError
        If MathJax is not installed and cannot be (see :func:`~workbook.teaching.book_html.install_mathjax`).
    """
    paths = list_notebooks() if notebooks is None else [Path(p) for p in notebooks]
    _check_args(paths, timeout, notebook_timeout, workers)
    log = (lambda s: print(s, flush=True)) if verbose else (lambda s: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    install_mathjax(out)                            # before the long part: a missing MathJax fails fast
    log(f"executing {len(paths)} notebooks, {workers} at a time")
    executed = execute_notebooks(paths, timeout, notebook_timeout, workers, _read_times(out), log)
    exporter = html_exporter()
    titles = [notebook_title(nb) or p.stem for p, (nb, _) in zip(paths, executed)]
    links = [(p.stem + ".html", t) for p, t in zip(paths, titles)]
    pages = []
    for i, (p, (nb, sec)) in enumerate(zip(paths, executed)):
        n_img = prepare_notebook(nb, titles[i])
        body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"name": titles[i]}})
        body = re.sub(r"(<body[^>]*>)", lambda m: m.group(1) + _nav(links, i), body, count=1)
        atomic_write(out / links[i][0], body)
        pages.append(Page(p, links[i][0], titles[i], sec, n_img))
        log(f"{links[i][0]}: {titles[i]} ({sec:.1f} s, {n_img} images)")
    book_title = book_title or "Motion control under friction and damping uncertainty"
    items = "\n".join(f'<li><a href="{html.escape(pg.href)}">{html.escape(pg.title)}</a></li>'
                      for pg in pages)
    atomic_write(out / "index.html", _INDEX.format(title=html.escape(book_title), items=items))
    atomic_write(out / _TIMES, json.dumps({**_read_times(out), **{pg.source.name: round(pg.seconds, 2)
                                                                   for pg in pages}}, indent=1))
    log(f"book: {len(pages)} pages in {time.perf_counter() - t_start:.1f} s "
        f"(notebooks {sum(pg.seconds for pg in pages):.1f} s of kernel time, {workers} workers)")
    return pages


_INDEX = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body {{ font-family: sans-serif; max-width: 46em; margin: 2em auto; line-height: 1.5; }}
li {{ margin: 0.3em 0; }}</style></head>
<body><h1>{title}</h1>
<p>An interactive workbook, executed and published as static pages that need no network
(figures and 3-D clips embedded, equations typeset by a copy of MathJax in this folder;
the widget sliders need a running Jupyter kernel).</p>
<ol>
{items}
</ol></body></html>
"""
