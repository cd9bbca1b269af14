"""Every figure a notebook shows, checked for legibility as JupyterLab shows it (nbval run).

The notebooks draw many figures of their own (pyplot code in the cells) besides
the registered ones, so the check has to happen where the figure exists: in
the notebook's kernel, at the moment IPython turns the figure into the PNG
the student sees. :func:`install` (root ``conftest.py``, once per pytest
process) writes an IPython start-up file into a scratch ``IPYTHONDIR`` and
points the kernels that nbval starts at it. In the kernel, the start-up file
wraps IPython's ``image/png`` formatter of ``matplotlib.figure.Figure`` (as
soon as matplotlib is imported): each figure shown goes through
:func:`workbook.viz.figures.legibility.check_figure` (notebook style: natural
size at the figure's dpi, scaled down to the output area) before it is
encoded, and the problems are appended as one JSON line to a log.
:func:`new_problems` reads the lines a cell added; the nbval hook fails the
cell with them.

Widget images (the explorers) are not ``Figure`` displays; their tests check
their figures at their displayed width.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

#: Environment variable naming the log the kernels append to.
LOG_VARIABLE = "WORKBOOK_LEGIBILITY_LOG"

_STARTUP = '''\
# Written by the workbook's test suite (tests/figure_legibility.py): check every figure shown.
def _workbook_legibility():
    import json, os, sys
    log = os.environ.get("{var}")
    ip = get_ipython()
    if not log or ip is None:
        return

    def wrap(*_args):
        if "matplotlib.figure" not in sys.modules:
            return
        from matplotlib.figure import Figure
        fmt = ip.display_formatter.formatters["image/png"]
        try:
            original = fmt.lookup_by_type(Figure)
        except KeyError:
            return
        if getattr(original, "_workbook_checked", False):
            return

        def checked(fig, *a, **kw):
            try:
                from workbook.viz.figures.legibility import check_figure
                problems = check_figure(fig)
            except Exception as exc:  # the check must not hide the figure; it fails the cell instead
                problems = [f"legibility check failed: {{type(exc).__name__}}: {{exc}}"]
            title = next((ax.get_title() for ax in fig.axes if ax.get_title()), "")
            with open(log, "a", encoding="utf-8") as f:
                f.write(json.dumps({{"figure": title, "problems": problems}}) + "\\n")
            return original(fig, *a, **kw)

        checked._workbook_checked = True
        fmt.for_type(Figure, checked)

    ip.events.register("pre_run_cell", wrap)
    ip.events.register("post_execute", wrap)


_workbook_legibility()
del _workbook_legibility
'''


def install(scratch: Path) -> Path:
    """Make the kernels started from now on check their figures; return the log they write.

    Parameters
    ----------
    scratch : Path
        An empty folder of this pytest process (the IPython profile and the log go there).

    Returns
    -------
    Path
        The log (JSON lines), created empty.
    """
    startup = scratch / "ipython" / "profile_default" / "startup"
    startup.mkdir(parents=True, exist_ok=True)
    (startup / "00-workbook-legibility.py").write_text(_STARTUP.format(var=LOG_VARIABLE), encoding="utf-8")
    log = scratch / "legibility.jsonl"
    log.write_text("", encoding="utf-8")
    os.environ["IPYTHONDIR"] = str(scratch / "ipython")
    os.environ[LOG_VARIABLE] = str(log)
    return log


def new_problems(log: Path, offset: int) -> tuple[list[str], int, int]:
    """The problems the kernels logged after byte ``offset``.

    Parameters
    ----------
    log : Path
        The log of :func:`install`.
    offset : int
        Where the previous read ended.

    Returns
    -------
    problems : list of str
        Each prefixed with the figure's first title (if any).
    figures : int
        How many figures were checked.
    offset : int
        Where this read ended.
    """
    with open(log, "rb") as f:
        f.seek(offset)
        data = f.read()
    problems, figures = [], 0
    for line in data.decode("utf-8").splitlines():
        entry = json.loads(line)
        figures += 1
        where = f"figure {entry['figure']!r}: " if entry["figure"] else "figure: "
        problems += [where + p for p in entry["problems"]]
    return problems, figures, offset + len(data)
