"""Static HTML book: every index link resolves and every page carries its title."""
import html
import re
from pathlib import Path

import nbformat
import pytest

from workbook.teaching.book import NOTEBOOK_DIR, build_book, list_notebooks, notebook_title


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """A book of two notebooks (the full build is ``python -m workbook book``)."""
    nbs = [p for p in list_notebooks() if p.name.startswith(("00_", "12_"))]
    assert nbs, "notebooks 00 and 12 are expected in notebooks/"
    out = tmp_path_factory.mktemp("site")
    pages = build_book(out, notebooks=nbs, timeout=120, verbose=False)
    return out, pages


def test_notebook_order_is_numeric():
    names = [p.name for p in list_notebooks()]
    nums = [int(re.match(r"\d+", n).group()) for n in names if re.match(r"\d+", n)]
    assert nums == sorted(nums)


def test_index_links_resolve_and_pages_have_titles(site):
    out, pages = site
    index = (out / "index.html").read_text(encoding="utf-8")
    links = re.findall(r'<li><a href="([^"]+)">([^<]+)</a>', index)
    assert [h for h, _ in links] == [p.href for p in pages]
    for href, title in links:
        page = out / href
        assert page.is_file(), f"index link {href} does not resolve"
        text = page.read_text(encoding="utf-8")
        t = html.unescape(title)
        assert f"<title>{html.escape(t, quote=False)}</title>" in text or f"<title>{title}</title>" in text
        assert 'href="index.html"' in text  # navigation back to the index
        nb = nbformat.read(next(p.source for p in pages if p.href == href), 4)
        assert notebook_title(nb) == t


def test_pages_embed_figures_and_clips(site):
    out, pages = site
    text = (out / next(p.href for p in pages if p.href.startswith("12_"))).read_text(encoding="utf-8")
    assert "data:image/png;base64," in text  # the explorer's figure
    assert "srcdoc=" in text and "MeshCat.Viewer" in text  # the meshcat clip, self-contained
    assert "Traceback" not in text


def test_bad_input():
    with pytest.raises(ValueError, match="timeout"):
        build_book("unused", notebooks=[NOTEBOOK_DIR / "00_start_here.ipynb"], timeout=1)
    with pytest.raises(ValueError, match="notebooks"):
        build_book("unused", notebooks=[Path("missing.ipynb")])


def test_pages_need_no_cdn_and_every_image_has_alt(site):
    out, pages = site
    for pg in pages:
        text = (out / pg.href).read_text(encoding="utf-8")
        assert not re.search(r'<script[^>]+src="https?:', text), pg.href      # require.js, widgets, MathJax
        assert 'src="mathjax/tex-svg-full.js"' in text
        alts = re.findall(r'<img [^>]*?alt="([^"]*)"', text, flags=re.S)
        assert len(alts) == text.count("<img ") == pg.images
        assert all(a.strip() for a in alts)
    assert (out / "mathjax" / "tex-svg-full.js").is_file()


def test_progress_per_notebook_and_total(tmp_path, capsys):
    nb = [p for p in list_notebooks() if p.name.startswith("00_")]
    build_book(tmp_path, notebooks=nb, timeout=60, verbose=True, workers=1)
    out = capsys.readouterr().out
    assert "running 00_" in out and re.search(r"done +00_\S+ in \d+\.\d s", out)
    assert re.search(r"book: 1 pages in \d+\.\d s", out)
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".") and p.name != ".book-times.json"]


def test_notebook_timeout_stops_the_kernel(tmp_path):
    import time
    from workbook.teaching.book import BookBuildError
    slow = tmp_path / "slow.ipynb"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import time\ntime.sleep(60)")])
    nbformat.write(nb, slow)
    old = tmp_path / "site"
    old.mkdir()
    (old / "slow.html").write_text("old page")
    t0 = time.perf_counter()
    with pytest.raises(BookBuildError, match=r"1 of 1 notebooks failed: slow \(notebook time limit 10 s\)") as err:
        build_book(old, notebooks=[slow], timeout=60, notebook_timeout=10, verbose=False)
    assert time.perf_counter() - t0 < 40                          # not the 60 s of the cell
    assert [pg.failed for pg in err.value.pages] == ["notebook time limit 10 s"]
    text = (old / "slow.html").read_text(encoding="utf-8")        # replaced by a page that says so
    assert "This notebook failed to build" in text and "Cell 1 (<code>import time</code>)" in text


def test_bad_workers_and_notebook_timeout():
    nb = [NOTEBOOK_DIR / "00_start_here.ipynb"]
    with pytest.raises(ValueError, match="workers"):
        build_book("unused", notebooks=nb, workers=0)
    with pytest.raises(ValueError, match="notebook_timeout"):
        build_book("unused", notebooks=nb, notebook_timeout=True)
