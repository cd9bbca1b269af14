"""A book with failing notebooks: every page is written, each failure is named (page, index, summary, exit code).

One small book of made-up notebooks is built once through the command line
(``python -m workbook book``, with ``NOTEBOOK_DIR`` pointed at them): a good
one that sleeps past a tiny "still running" threshold, one whose second code
cell raises and one whose kernel dies. All three run at once, so the build
takes a few seconds.
"""
import asyncio
import contextlib
import io
import json
import re
import time

import nbformat
import pytest

from workbook.teaching import book
from workbook.teaching.cli import main

V4 = nbformat.v4
NOTEBOOKS = {
    "01_good": [V4.new_markdown_cell("# A good notebook"), V4.new_code_cell("print('good output', 6 * 7)"),
                V4.new_code_cell("import time\ntime.sleep(2)\nprint('slept')")],
    "02_bad": [V4.new_markdown_cell("# A bad notebook"), V4.new_code_cell("print('ran before the error')"),
               V4.new_code_cell("x = 41\nraise ValueError(f'boom {x + 1}')"),
               V4.new_code_cell("print('never printed')")],
    "03_dies": [V4.new_markdown_cell("# A dying kernel"), V4.new_code_cell("import os\nos._exit(1)")],
}
#: Recorded times of a previous build: 01_good "usually" takes 1 s, so after 2 s it is reported.
OLD_TIMES = {"01_good.ipynb": 1.0, "02_bad.ipynb": 30.0, "03_dies.ipynb": 30.0}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    src = tmp_path_factory.mktemp("notebooks")
    for stem, cells in NOTEBOOKS.items():
        nbformat.write(V4.new_notebook(cells=cells), src / f"{stem}.ipynb")
    out = tmp_path_factory.mktemp("site")
    (out / ".book-times.json").write_text(json.dumps(OLD_TIMES), encoding="utf-8")
    stdout, stderr = io.StringIO(), io.StringIO()
    with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        mp.setattr(book, "NOTEBOOK_DIR", src)
        mp.setattr(book, "SLOW_MIN_S", 1.0)        # 01_good: max(2 x 1 s, 1 s) = 2 s; the others 60 s
        mp.setattr(book, "SLOW_REPEAT_S", 0.5)
        code = main(["book", "--out", str(out), "--workers", "3", "--timeout", "30"])
    return out, code, stdout.getvalue(), stderr.getvalue()


def _banner(text: str) -> str:
    m = re.search(r'<div role="alert".*?</div>', text, flags=re.S)
    return m.group(0) if m else ""


def test_cli_exits_1_and_names_every_failed_notebook(built):
    out, code, stdout, stderr = built
    assert code == 1
    assert stderr.strip() == ("book: 2 of 3 notebooks failed: 02_bad (ValueError: boom 42), "
                              "03_dies (kernel died)")
    assert "FAILED 02_bad: cell 3 (x = 41): ValueError: boom 42" in stdout          # the summary
    assert "FAILED 03_dies: cell 2 (import os): kernel died" in stdout
    assert "wrote 3 pages (2 of them failed) and index.html to" in stdout


def test_good_pages_are_complete(built):
    out = built[0]
    text = (out / "01_good.html").read_text(encoding="utf-8")
    assert "good output 42" in text and "slept" in text and not _banner(text) and "Traceback" not in text
    assert 'href="index.html"' in text and 'href="02_bad.html"' in text


def test_failed_page_names_the_cell_and_the_error(built):
    text = (built[0] / "02_bad.html").read_text(encoding="utf-8")
    banner = _banner(text)
    assert "boom 42" in banner and "ValueError" in banner
    assert "Cell 3 (<code>x = 41</code>)" in banner                    # its position in the notebook
    assert "Cell In[2], line 2" in banner                              # the prompt number shown on the page
    assert "\x1b" not in text and "In[3]" not in text                  # no colour codes, no set-up cell count
    assert text.count("ran before the error") == 2                     # source and output of the cell that ran
    assert text.count("never printed") == 1                            # only the source of the cell after it
    assert 'href="index.html"' in text and 'href="01_good.html"' in text   # navigation as on any page
    died = _banner((built[0] / "03_dies.html").read_text(encoding="utf-8"))
    assert "kernel died" in died and "Cell 2 (<code>import os</code>)" in died


def test_index_lists_every_page_and_marks_the_failed_ones(built):
    index = (built[0] / "index.html").read_text(encoding="utf-8")
    items = re.findall(r"<li>(.*?)</li>", index)
    assert [re.search(r'href="([^"]+)"', it).group(1) for it in items] == [f"{s}.html" for s in NOTEBOOKS]
    assert items[0] == '<a href="01_good.html">A good notebook</a>'
    assert items[1] == '<a href="02_bad.html">A bad notebook</a> <strong>(failed: ValueError: boom 42)</strong>'
    assert items[2] == '<a href="03_dies.html">A dying kernel</a> <strong>(failed: kernel died)</strong>'


def test_no_temporary_file_and_times_only_of_notebooks_that_ran(built):
    out = built[0]
    assert sorted(p.name for p in out.iterdir()) == [".book-times.json", *[f"{s}.html" for s in NOTEBOOKS],
                                                     "index.html", "mathjax"]
    times = json.loads((out / ".book-times.json").read_text(encoding="utf-8"))
    assert times["02_bad.ipynb"] == times["03_dies.ipynb"] == 30.0       # a failed run is not a usual time
    assert times["01_good.ipynb"] > 2


def test_progress_names_running_notebooks_and_a_slow_one(built):
    stdout = built[2]
    assert re.search(r"running 01_good \.\.\. +\[running: 01_good, 02_bad, 03_dies; 0 of 3 done\]", stdout)
    assert re.search(r"FAILED  02_bad after \d+\.\d s: ValueError: boom 42 +\[[^\]]*\d of 3 done\]", stdout)
    assert re.search(r"done    01_good in \d+\.\d s +\[[^\]]*\d of 3 done\]", stdout)
    slow = re.findall(r"still running: (\w+) after (\d+) s \(usually 1 s\)", stdout)
    assert len(slow) >= 2 and {name for name, _ in slow} == {"01_good"}     # repeated every SLOW_REPEAT_S
    seconds = [int(sec) for _, sec in slow]
    assert 2 <= seconds[0] <= 3 and seconds == sorted(seconds)


def test_watch_without_a_recorded_time_and_it_ends_with_the_runs(monkeypatch):
    lines = []
    monkeypatch.setattr(book, "SLOW_UNKNOWN_S", 0.2)
    monkeypatch.setattr(book, "SLOW_REPEAT_S", 10.0)
    progress = book._Progress(1, {}, lines.append)
    progress.running["x.ipynb"] = time.perf_counter() - 1.0    # started 1 s ago

    async def run():
        watch = asyncio.ensure_future(progress.watch(tick=0.05))
        await asyncio.sleep(0.3)
        watch.cancel()
        await asyncio.gather(watch, return_exceptions=True)
        return watch.cancelled()

    assert asyncio.run(run())
    assert lines == ["still running: x after 1 s"]
    # nothing to run: the watch is cancelled at once (it never keeps the build alive)
    done = asyncio.run(asyncio.wait_for(book._execute_all([], 10, 10, 1, book._Progress(0, {}, print)), 5))
    assert done == []


def test_reasons_of_a_time_limit():
    from nbclient.exceptions import CellTimeoutError
    nb = V4.new_notebook(cells=[V4.new_code_cell("setup"), V4.new_code_cell("\n  import time\ntime.sleep(9)")])
    f = book._failure(CellTimeoutError("A cell timed out"), nb, 1, [4], cell_timeout=10, notebook_timeout=900)
    assert (f.reason, f.cell, f.source) == ("cell time limit 10 s", 5, "import time")
    f = book._failure(book.NotebookTimeout("x did not finish"), nb, None, [], cell_timeout=10, notebook_timeout=900)
    assert (f.reason, f.cell, f.source) == ("notebook time limit 900 s", None, "")
