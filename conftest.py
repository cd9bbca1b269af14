"""Suite-wide checks: no process left behind; every nbval cell shows what a student must see.

At the end of the session every process started by this pytest process (its
descendants: kernels of nbval, meshcat servers, JupyterLab, browsers) must be
gone. Leftovers are listed and the session fails. With pytest-xdist each
worker checks the processes it started.
"""
import os
import sys
import time
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")     # this process only: the notebooks' kernels keep the inline backend
sys.path.insert(0, str(Path(__file__).resolve().parent / "tests"))
from answer_leaks import answer_variable, exercise_of, find_leaks, markdown_text, output_texts  # noqa: E402
from notebook_checks import EXPECTED_CLIPS, check_cell  # noqa: E402
import figure_legibility  # noqa: E402

_LEGIBILITY = {}   # this process's scratch folder and log (figure_legibility.install), and the read offset


def _children(pid: int) -> list[tuple[int, str]]:
    """Descendants of ``pid`` from /proc (Linux); empty elsewhere."""
    procs = {}
    for d in Path("/proc").glob("[0-9]*"):
        try:
            stat = (d / "stat").read_text()
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
            state = stat.rsplit(")", 1)[1].split()[0]
        except (OSError, ValueError, IndexError):
            continue
        if state != "Z":
            procs[int(d.name)] = (ppid, cmd)
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c, (pp, cmd) in procs.items():
            if pp == p:
                out.append((c, cmd))
                todo.append(c)
    return out


#: Test groups of the time summary: path prefix -> group (the first match counts). The folders of
#: tests/ match the package: unit/<layer>, exercises, student_view (what a student sees: nbval checks,
#: the claims of the notebooks, JupyterLab in a browser, the offline book), deploy, meta.
_GROUPS = (("notebooks/", "notebooks under nbval"), ("tests/student_view/test_browser", "browser (JupyterLab, Chromium)"),
           ("tests/student_view/test_explorer_latency", "explorer latency (JupyterLab, Chromium)"),
           ("tests/unit/teaching/test_book", "book (offline site)"), ("tests/deploy/test_nbgrader", "nbgrader course kit"),
           ("tests/deploy/test_hub", "JupyterHub, 3 users"), ("tests/deploy/test_wheel", "wheel install"),
           ("tests/meta/test_blas_kernels", "other BLAS kernels and thread counts"),
           ("tests/unit/test_properties", "property-based"), ("tests/exercises/", "exercise checkers"),
           ("tests/", "unit and integration"))
_GROUP_TIMES: dict = {}

#: Markers by path (the first matching prefix counts); ``python3 dev.py test --fast`` deselects all of them
#: (the exercise checkers too: they run model solutions) and the tests marked ``slow`` in their files (each
#: starts a kernel, a server or a subprocess, or takes > 3 s).
_MARKS = (("notebooks/", "notebooks"), ("tests/student_view/test_browser", "browser"),
          ("tests/student_view/test_explorer_latency", "browser"),
          ("tests/student_view/test_book_offline", "browser"), ("tests/deploy/", "deploy"),
          ("tests/unit/teaching/test_book", "deploy"), ("tests/meta/test_blas_kernels", "kernels"),
          ("tests/exercises/", "exercises"))


def pytest_configure(config):
    """Kernels started by this process check every figure they show (tests/figure_legibility.py)."""
    import tempfile
    scratch = Path(tempfile.mkdtemp(prefix="workbook-legibility-"))
    _LEGIBILITY.update(scratch=scratch, log=figure_legibility.install(scratch), offset=0)


def pytest_unconfigure(config):
    import shutil
    if "scratch" in _LEGIBILITY:
        shutil.rmtree(_LEGIBILITY["scratch"], ignore_errors=True)


def pytest_collection_modifyitems(config, items):
    for item in items:
        mark = next((m for prefix, m in _MARKS if item.nodeid.startswith(prefix)), None)
        if mark:
            item.add_marker(mark)


def pytest_runtest_logreport(report):
    group = next(g for prefix, g in _GROUPS if report.nodeid.startswith(prefix) or prefix == "tests/")
    _GROUP_TIMES[group] = _GROUP_TIMES.get(group, 0.0) + report.duration   # setup + call + teardown


def pytest_terminal_summary(terminalreporter):
    """How long each group of tests took (wall time of its setup, calls and teardowns)."""
    tr = terminalreporter
    workers = getattr(tr.config.option, "numprocesses", None) or 0
    tr.section("time per test group" + (f" (summed over {workers} workers running at once)" if workers else ""))
    for group, seconds in sorted(_GROUP_TIMES.items(), key=lambda kv: -kv[1]):
        tr.write_line(f"{seconds:7.1f} s  {group}")
    tr.write_line(f"{sum(_GROUP_TIMES.values()):7.1f} s  in all")
    from blas_kernels import corename      # tests/blas_kernels.py: which machine's arithmetic this run had
    tr.write_line(f"BLAS kernel: {corename()} ({os.environ.get('OPENBLAS_NUM_THREADS', 'default')} thread(s))")


def _xdist_controller(config) -> bool:
    """Whether this process only hands tests to pytest-xdist workers (each checks its own processes)."""
    return getattr(config.option, "numprocesses", None) not in (None, 0) and not hasattr(config, "workerinput")


def pytest_sessionfinish(session, exitstatus):
    if not Path("/proc/self").exists() or _xdist_controller(session.config):
        return
    deadline = time.time() + 10  # kernels need a moment to exit after shutdown
    left = _children(os.getpid())
    while left and time.time() < deadline:
        time.sleep(0.25)
        left = _children(os.getpid())
    if left:
        print("\nprocesses left behind by the test run:")
        for pid, cmd in left:
            print(f"  {pid}: {cmd[:160]}")
        session.exitstatus = 1


# -- nbval, as a student sees the notebooks -------------------------------------------------
# nbval runs each notebook in a fresh kernel with matplotlib's inline backend (the test
# command sets no MPLBACKEND), as JupyterLab does. After each cell, notebook_checks.check_cell
# looks at what nbval received: a drawing cell must show a PNG (cells that show a widget
# excepted: the widget's images travel over comms, which nbval does not record; the browser
# test counts them), no figure may show as text, no traceback on stderr. After a notebook's
# last cell its number of 3-D clips must be notebook_checks.EXPECTED_CLIPS's. At each exercise's
# answer cell, nothing shown so far (outputs of the cells above, markdown above) may hold the answer
# (tests/answer_leaks.py). Every figure a cell shows must be legible as JupyterLab shows it
# (tests/figure_legibility.py: checked in the kernel by workbook.viz.figures.legibility).


def _check_no_answer_above(item, notebook) -> None:
    """Fail the answer cell of an exercise if its answer was shown above it (see tests/answer_leaks.py)."""
    variable = answer_variable(item.cell.source)
    eid = exercise_of(variable) if variable else None
    if eid is None:
        return
    markdown, code_seen = [], 0
    for cell in notebook.nb.cells:
        if cell.cell_type == "code":
            if code_seen == item.cell_num:
                break
            code_seen += 1
        elif cell.cell_type == "markdown":
            markdown.append(markdown_text(cell.source))
    leaks = find_leaks(eid, markdown + getattr(notebook, "workbook_texts", []))
    if leaks:
        pytest.fail(f"the answer of exercise {eid} is shown above it: " + "; ".join(leaks[:3]), pytrace=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    result = yield
    outputs = getattr(item, "test_outputs", None)
    if outputs is None or not hasattr(item, "cell"):      # not an nbval cell
        return result
    rep = check_cell(item.cell.source, outputs)
    notebook = item.parent
    illegible, _, _LEGIBILITY["offset"] = figure_legibility.new_problems(_LEGIBILITY["log"], _LEGIBILITY["offset"])
    _check_no_answer_above(item, notebook)
    notebook.workbook_texts = getattr(notebook, "workbook_texts", []) + output_texts(outputs)
    notebook.workbook_clips = getattr(notebook, "workbook_clips", 0) + rep["clips"]
    assert not rep["problems"], f"cell {item.cell_num}: " + "; ".join(rep["problems"])
    assert not illegible, f"cell {item.cell_num} shows a figure that is hard to read: " + "; ".join(illegible)
    code_cells = sum(c.cell_type == "code" for c in notebook.nb.cells)
    if item.cell_num == code_cells - 1:
        stem = Path(str(notebook.fspath)).stem
        want = EXPECTED_CLIPS.get(stem, 0)
        assert notebook.workbook_clips == want, f"{stem} shows {notebook.workbook_clips} 3-D clips, expected {want}"
    return result
