"""Static HTML book: execute every notebook and publish it without a server or a network.

``python -m workbook book --out site/`` runs each notebook of ``notebooks/``
top to bottom on a fresh kernel (nbclient; two at a time by default, each
within a time limit), converts it to HTML (nbconvert, images embedded as data
URIs with alt texts, meshcat clips as self-contained iframes, MathJax served
from the site itself: see :mod:`~workbook.teaching.book_html`) and writes an
``index.html`` listing the pages in notebook order (the order of their numeric
file-name prefixes) with their titles (first heading of each notebook). Each
page gets a small navigation bar (index, previous, next). Progress is printed
per notebook (with the notebooks running at the moment, and a note on one that
runs much longer than it did last time); every page is written atomically.

A notebook that fails (a cell raises, a time limit, a dead kernel) does not stop
the book: its page shows the outputs of the cells that ran and a box naming the
cell and the error, the index marks it, and :func:`build_book` raises
:class:`BookBuildError` once every page is written (the command exits with 1).

The kernels run with ``WORKBOOK_ANIMATION_MODE=static`` (no meshcat server,
clips embedded) and the inline matplotlib backend. Widget sliders need a live
kernel: in place of a widget the page shows the images it showed when its cell
had run (an explorer's initial figure) and a one-line note saying so.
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
from .book_html import KERNEL_SETUP, html_exporter, install_mathjax, prepare_notebook, record_widget_images

__all__ = ["NOTEBOOK_DIR", "Page", "NotebookFailure", "NotebookTimeout", "BookBuildError", "notebook_title",
           "list_notebooks", "execute_notebooks", "build_book"]

#: The notebooks folder of the repository.
NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"
#: A running notebook is reported once it exceeds ``max(SLOW_FACTOR * its last time, SLOW_MIN_S)``
#: (``SLOW_UNKNOWN_S`` without a recorded time), then again every ``SLOW_REPEAT_S`` (all in s).
SLOW_FACTOR, SLOW_MIN_S, SLOW_UNKNOWN_S, SLOW_REPEAT_S = 2.0, 60.0, 120.0, 60.0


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
    failed : str or None
        ``None``, or why the notebook failed (``NotebookFailure.reason``; its page shows the error).
    """

    source: Path
    href: str
    title: str
    seconds: float
    images: int = 0
    failed: str | None = None


@dataclass(frozen=True)
class NotebookFailure:
    """Why a notebook of the book did not run to its end.

    Attributes
    ----------
    reason : str
        One line: ``"ValueError: boom"``, ``"cell time limit 300 s"``, ``"kernel died"``, ...
    cell : int or None
        1-based position of the failing cell in the notebook file (``None``: before any cell ran).
    source : str
        First non-empty source line of that cell.
    detail : str
        The traceback or error message (ANSI colour codes removed).
    """

    reason: str
    cell: int | None
    source: str
    detail: str


class NotebookTimeout(WorkbookError):
    """A notebook of the book did not finish within its time limit (its kernel is shut down)."""


class BookBuildError(WorkbookError):
    """Notebooks of the book failed; raised after every page (failed ones included) is written.

    Parameters
    ----------
    pages : list of Page
        Every page of the book in index order (also the attribute ``pages``); failed ones have ``failed`` set.
    """

    def __init__(self, pages):
        self.pages = list(pages)
        bad = [pg for pg in self.pages if pg.failed]
        super().__init__(f"{len(bad)} of {len(self.pages)} notebooks failed: "
                         + ", ".join(f"{pg.source.stem} ({pg.failed})" for pg in bad))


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
_FAILED = """<div role="alert" style="font-family:sans-serif;margin:12px;padding:4px 16px;border:2px solid #b00020;
background:#fdeef0"><h2>This notebook failed to build</h2><p>{where}: <strong>{reason}</strong>. Below are the
outputs of the cells that ran before it.</p><pre style="white-space:pre-wrap">{detail}</pre></div>"""
_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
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


class _Progress:
    """The notebooks running now (with their start times), how many are done, and the slow-notebook watch."""

    def __init__(self, total: int, usual: dict, log):
        self.total, self.usual, self.log, self.done, self.running = total, usual, log, 0, {}

    def _state(self) -> str:
        names = ", ".join(sorted(Path(n).stem for n in self.running))
        return f"   [{'running: ' + names + '; ' if names else ''}{self.done} of {self.total} done]"

    def start(self, path: Path):
        self.running[path.name] = time.perf_counter()
        self.log(f"  running {path.stem} ...{self._state()}")

    def end(self, path: Path, sec: float, failure):
        del self.running[path.name]
        self.done += 1
        what = f"FAILED  {path.stem} after {sec:.1f} s: {failure.reason}" if failure else \
            f"done    {path.stem} in {sec:.1f} s"
        self.log(f"  {what}{self._state()}")

    async def watch(self, tick: float = 0.5):
        """Report each notebook that runs much longer than usual, until cancelled."""
        due = {}                                     # name -> elapsed time (s) of its next report
        while True:
            await asyncio.sleep(tick)
            for name, t0 in list(self.running.items()):
                usual, elapsed = self.usual.get(name), time.perf_counter() - t0
                first = max(SLOW_FACTOR * usual, SLOW_MIN_S) if usual else SLOW_UNKNOWN_S
                if elapsed >= due.setdefault(name, first):
                    self.log(f"still running: {Path(name).stem} after {elapsed:.0f} s"
                             + (f" (usually {usual:.0f} s)" if usual else ""))
                    due[name] = elapsed + SLOW_REPEAT_S


def _shift(text: str) -> str:
    """``In[n]`` of a traceback as ``In[n - 1]``: the numbers of the page, where the set-up cell does not count."""
    return re.sub(r"In\[(\d+)\](?=(?:\x1b\[[0-9;]*m)*, line \d)", lambda m: f"In[{int(m.group(1)) - 1}]", text)


def _failure(exc: Exception, nb, at, kept: list, cell_timeout, notebook_timeout) -> NotebookFailure:
    """Describe ``exc``, raised while cell ``at`` of ``nb`` ran (``kept``: file positions of its cells)."""
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
    if isinstance(exc, CellExecutionError):
        reason = exc.ename + (f": {exc.evalue}" if exc.evalue else "")
    else:
        reason = {CellTimeoutError: f"cell time limit {cell_timeout} s", DeadKernelError: "kernel died",
                  NotebookTimeout: f"notebook time limit {notebook_timeout:g} s"}.get(
                      type(exc), f"{type(exc).__name__}: {exc}")
    reason = (reason.strip().splitlines() or [""])[0]
    lines = [ln for ln in nb.cells[at].source.splitlines() if ln.strip()] if at else []
    return NotebookFailure(reason if len(reason) <= 120 else reason[:117] + "...", kept[at - 1] + 1 if at else None,
                           lines[0].strip() if lines else "", _shift(_ANSI.sub("", str(exc)).strip()))


async def _run(nb, path: Path, cell_timeout: int, notebook_timeout: float, at: list):
    from nbclient import NotebookClient
    from traitlets.config import Config
    # Unix sockets, not TCP: a port picked for the kernel can be taken by another kernel first.
    with tempfile.TemporaryDirectory(prefix="workbook-book-") as sockets:
        config = Config({"KernelManager": {"transport": "ipc", "ip": str(Path(sockets) / "kernel")}})
        # "immediate": a kernel stopped in a busy cell (a time limit) is killed, not left to print a traceback.
        # Each widget view keeps the images it shows once its cell has run (an explorer's initial figure).
        client = NotebookClient(nb, timeout=cell_timeout, kernel_name="python3", config=config,
                                resources={"metadata": {"path": str(path.parent)}}, shutdown_kernel="immediate",
                                on_cell_execute=lambda cell, cell_index: at.__setitem__(0, cell_index),
                                on_cell_executed=lambda cell, **_: record_widget_images(
                                    cell, client.widget_state, client.widget_buffers))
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


async def _execute_one(path: Path, cell_timeout: int, notebook_timeout: float, slots, progress: _Progress):
    import nbformat
    async with slots:
        t0 = time.perf_counter()
        progress.start(path)
        nb, kept, at, failure = nbformat.v4.new_notebook(), [], [None], None
        setup = nbformat.v4.new_code_cell(KERNEL_SETUP)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")        # cells without ids (nbformat normalises them)
                nb = nbformat.read(path, as_version=4)
            kept = [i for i, c in enumerate(nb.cells) if REMOVE_TAG not in c.metadata.get("tags", [])]
            nb.cells = [setup] + [nb.cells[i] for i in kept]
            await _run(nb, path, cell_timeout, notebook_timeout, at)
        except Exception as exc:                    # the page shows it; the other notebooks go on
            failure = _failure(exc, nb, at[0], kept, cell_timeout, notebook_timeout)
            for cell in nb.cells[(at[0] or 0) + 1:]:    # cells that did not run: no outputs of an old run
                if cell.cell_type == "code":
                    cell.outputs, cell.execution_count = [], None
        if nb.cells and nb.cells[0] is setup:
            del nb.cells[0]
        for cell in nb.cells:                       # number the cells as if the setup had not run
            for item in [cell, *cell.get("outputs", [])]:
                if item.get("execution_count"):
                    item["execution_count"] -= 1
                if item.get("output_type") == "error":  # only in the failed cell (errors are not allowed)
                    item["traceback"] = [_shift(t) for t in item["traceback"]]
        sec = time.perf_counter() - t0
        progress.end(path, sec, failure)
        return nb, sec, failure


def _quiet_stopped_kernels(loop, context) -> None:
    """Loop exception handler: drop nbclient's polls failing on a kernel we stopped, report the rest.

    A notebook stopped at its time limit has its kernel client and sockets
    removed while nbclient's background polls (``_async_poll_kernel_alive``,
    ``_async_poll_*``) still run; they then fail on an assertion or a closed
    ZMQ socket, and asyncio would print their tracebacks before the book's own
    clear line. Any other exception is reported as usual.
    """
    task, exc = context.get("future"), context.get("exception")
    coro = getattr(task, "get_coro", lambda: None)() if task is not None else None
    poll = getattr(coro, "__qualname__", "").rpartition(".")[2].startswith("_async_poll")
    closed = isinstance(exc, AssertionError) or any(c.__name__ == "ZMQError" for c in type(exc).__mro__)
    if poll and closed:
        return
    loop.default_exception_handler(context)


async def _execute_all(paths, cell_timeout, notebook_timeout, workers, progress):
    asyncio.get_running_loop().set_exception_handler(_quiet_stopped_kernels)
    slots = asyncio.Semaphore(workers)
    tasks = [asyncio.ensure_future(_execute_one(p, cell_timeout, notebook_timeout, slots, progress))
             for p in paths]
    watch = asyncio.ensure_future(progress.watch())
    try:
        return await asyncio.gather(*tasks)
    finally:                    # cancelled (Ctrl-C): the others stop too (their kernels shut down); the watch ends
        for t in [*tasks, watch]:
            t.cancel()
        await asyncio.gather(*tasks, watch, return_exceptions=True)


def execute_notebooks(paths, cell_timeout: int = 300, notebook_timeout: float = 900, workers: int = 2,
                      order=None, log=print) -> list:
    """Execute notebooks on fresh kernels, ``workers`` at a time, as the book runs them.

    A notebook that fails does not stop the others.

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
        A notebook running longer than ``max(SLOW_FACTOR * expected, SLOW_MIN_S)``
        (``SLOW_UNKNOWN_S`` if unknown) is reported, then every ``SLOW_REPEAT_S``.
    log : callable
        Called with one progress line per start and end of a notebook (each with
        the notebooks running and the count done) and per report of a slow one.

    Returns
    -------
    list of tuple
        ``(notebook, seconds, failure)`` per path, in the order of ``paths``:
        ``failure`` is ``None`` or a :class:`NotebookFailure` (the notebook then
        holds the outputs of the cells that ran; a cell raising, a cell time
        limit, ``notebook_timeout`` and a dead kernel all end up here).
    """
    order = order or {}
    ranked = sorted(range(len(paths)), key=lambda i: -order.get(Path(paths[i]).name, float("inf")))
    saved = {k: os.environ.get(k) for k in _ENV}
    os.environ.update(_ENV)                         # the kernels inherit the environment
    try:
        done = asyncio.run(_execute_all([Path(paths[i]) for i in ranked], cell_timeout, notebook_timeout,
                                        workers, _Progress(len(paths), order, log)))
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


def _page_html(exporter, nb, title: str, nav: str, failure) -> tuple[str, int]:
    n_img = prepare_notebook(nb, title)
    body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"name": title}})
    if failure:
        where = (f"Cell {failure.cell} (<code>{html.escape(failure.source)}</code>)" if failure.cell
                 else "Before its first cell")
        nav += _FAILED.format(where=where, reason=html.escape(failure.reason), detail=html.escape(failure.detail))
    return re.sub(r"(<body[^>]*>)", lambda m: m.group(1) + nav, body, count=1), n_img


def _index_items(pages: list) -> str:
    return "\n".join(f'<li><a href="{html.escape(pg.href)}">{html.escape(pg.title)}</a>'
                     + (f' <strong>(failed: {html.escape(pg.failed)})</strong>' if pg.failed else "") + "</li>"
                     for pg in pages)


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
        time), one when it runs much longer than last time (see
        :func:`execute_notebooks`), one per page written, the total time and
        the failed notebooks.
    workers : int
        Notebooks executed at the same time, 1 to 16.
    notebook_timeout : int
        Time limit per notebook (s), 10 to 36000.

    Returns
    -------
    list of Page
        In index order (when every notebook ran to its end).

    Raises
    ------
    ParameterError
        For a missing notebook or a bad ``timeout``, ``notebook_timeout`` or ``workers``.
    BookBuildError
        If notebooks failed (a cell raised, a time limit, a dead kernel), after
        every page is written: a failed notebook's page shows the outputs of the
        cells that ran and the failing cell with its error, the index marks it,
        and ``error.pages`` holds every page (the failed ones with ``failed`` set).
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
    titles = [notebook_title(nb) or p.stem for p, (nb, _, _) in zip(paths, executed)]
    links = [(p.stem + ".html", t) for p, t in zip(paths, titles)]
    pages = []
    for i, (p, (nb, sec, failure)) in enumerate(zip(paths, executed)):
        body, n_img = _page_html(exporter, nb, titles[i], _nav(links, i), failure)
        atomic_write(out / links[i][0], body)
        pages.append(Page(p, links[i][0], titles[i], sec, n_img, failure.reason if failure else None))
        log(f"{links[i][0]}: {titles[i]} ({sec:.1f} s, {n_img} images{', FAILED' if failure else ''})")
    book_title = book_title or "Motion control under friction and damping uncertainty"
    atomic_write(out / "index.html", _INDEX.format(title=html.escape(book_title), items=_index_items(pages)))
    atomic_write(out / _TIMES, json.dumps({**_read_times(out), **{pg.source.name: round(pg.seconds, 2)
                                                                   for pg in pages if not pg.failed}}, indent=1))
    log(f"book: {len(pages)} pages in {time.perf_counter() - t_start:.1f} s "
        f"(notebooks {sum(pg.seconds for pg in pages):.1f} s of kernel time, {workers} workers)")
    failed = [(pg, f) for pg, (_, _, f) in zip(pages, executed) if f]
    for pg, f in failed:
        log(f"FAILED {pg.source.stem}: " + (f"cell {f.cell} ({f.source}): " if f.cell else "") + f.reason)
    if failed:
        raise BookBuildError(pages)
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
