"""The static book works with no network: a headless Chromium that may reach only 127.0.0.1 and file://.

A book of two notebooks (01: equations, a figure and the free-motion
explorer; 12: the Part I explorer, its figure and 3-D clips) is built, served on 127.0.0.1 and opened in
Chromium (Debian's, driven by Playwright) with every other request aborted. On
every page the equations must be typeset by MathJax (its output elements
present, no ``$$`` left in the text), every image must load and carry an alt
text, every clip must draw its scene, and no request may fail or be aborted.
Each explorer shows, in place of its widget, its initial figure (the same
pixels as a new explorer's image) with a note that its sliders need a kernel.
Without Chromium the test is skipped with a hint, except on CI, where it fails.
"""
import functools
import http.server
import re
import threading

import pytest

from browser_support import need_browser
from workbook.teaching.book import build_book, list_notebooks

PREFIXES = ("01_", "12_")


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    need_browser()
    nbs = [p for p in list_notebooks() if p.name.startswith(PREFIXES)]
    assert len(nbs) == len(PREFIXES)
    out = tmp_path_factory.mktemp("offline_site")
    pages = build_book(out, notebooks=nbs, timeout=120, verbose=False)
    handler = functools.partial(_QuietHandler, directory=str(out))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield out, pages, f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def _open_offline(browser, url):
    """A page at ``url`` with every request outside 127.0.0.1 / file:// / data: / about: aborted."""
    ctx = browser.new_context()
    blocked, failed, errors = [], [], []

    def route(r):
        u = r.request.url
        if re.match(r"(https?://127\.0\.0\.1[:/]|file:|data:|about:|blob:)", u):
            r.continue_()
        else:
            blocked.append(u)
            r.abort()

    ctx.route("**/*", route)
    page = ctx.new_page()
    page.on("requestfailed", lambda req: failed.append(req.url))
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(url, wait_until="load", timeout=120_000)
    return ctx, page, blocked, failed, errors


def test_pages_work_offline(site, browser):
    out, pages, base = site
    assert (out / "mathjax" / "tex-svg-full.js").is_file()
    for pg in pages:
        html = (out / pg.href).read_text(encoding="utf-8")
        assert not re.search(r"<script[^>]+src=\"https?:", html), f"{pg.href} loads a script from the network"
        ctx, page, blocked, failed, errors = _open_offline(browser, f"{base}/{pg.href}")
        try:
            if pg.href.startswith("01_"):
                page.wait_for_selector("mjx-container svg", state="attached", timeout=60_000)
                page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise"
                                       " && document.querySelectorAll('mjx-container').length > 2", timeout=60_000)
                page.evaluate("() => MathJax.startup.promise")
                assert page.locator("mjx-container[display='true']").count() >= 1   # display equations
                text = page.evaluate("() => Array.from(document.querySelectorAll('.jp-RenderedMarkdown'))"
                                     ".map(e => e.innerText).join('\\n')")
                assert "$$" not in text and "\\frac" not in text, "raw TeX left on the page"
            imgs = page.evaluate("() => Array.from(document.images).map(i => [i.complete && i.naturalWidth > 0, i.alt])")
            assert len(imgs) == pg.images >= 1
            for loaded, alt in imgs:
                assert loaded and alt and alt.strip() != "Figure", (pg.href, alt)
            _check_explorer_images(page, pg.href)
            if pg.href.startswith("12_"):
                assert "wb-widget-note" in html and "VBox(children" not in html   # widget: a note, not a repr
                frames = page.locator("iframe")
                assert frames.count() >= 1
                for i in range(frames.count()):
                    frames.nth(i).content_frame.locator("canvas").first.wait_for(state="attached", timeout=60_000)
            page.wait_for_timeout(500)
            assert not blocked, f"{pg.href} needed the network: {blocked[:5]}"
            assert not failed, f"{pg.href}: failed requests {failed[:5]}"
            assert not errors, f"{pg.href}: page errors {errors[:3]}"
        finally:
            ctx.close()


def _initial_explorer(href: str):
    """A new explorer of the page's notebook, built here (its image is what the page must show)."""
    from workbook.viz import FreeMotionExplorer, PartIExplorer
    return (FreeMotionExplorer if href.startswith("01_") else PartIExplorer)()


def _check_explorer_images(page, href) -> None:
    """The explorer's widget shows as its initial figure (loaded, at its width), then the kernel note."""
    import base64
    import io

    import numpy as np
    from PIL import Image
    shown = page.evaluate("""() => Array.from(document.querySelectorAll('.wb-widget-note')).map(n => {
        const img = n.closest('.jp-OutputArea').querySelectorAll('img');
        const i = img[img.length - 1];
        return {note: n.innerText, loaded: !!i && i.complete && i.naturalWidth > 0,
                width: i ? i.getAttribute('width') : null, alt: i ? i.alt : '', src: i ? i.src : ''};
    })""")
    assert len(shown) == 1, f"{href}: {len(shown)} widget notes, expected one (one explorer)"
    im = shown[0]
    assert "sliders need a running Jupyter kernel" in im["note"], im["note"]
    assert im["loaded"] and "initial state" in im["alt"], (href, im["alt"])
    explorer = _initial_explorer(href)
    assert f"{im['width']}px" == explorer.image.layout.width
    assert im["src"].startswith("data:image/png;base64,")
    page_pixels = np.asarray(Image.open(io.BytesIO(base64.b64decode(im["src"].split(",", 1)[1]))).convert("RGB"))
    new_pixels = np.asarray(Image.open(io.BytesIO(explorer.image.value)).convert("RGB"))
    assert np.array_equal(page_pixels, new_pixels), f"{href}: the page's explorer image is not its initial figure"


def test_index_works_offline(site, browser):
    out, pages, base = site
    ctx, page, blocked, failed, errors = _open_offline(browser, f"{base}/index.html")
    try:
        links = page.evaluate("() => Array.from(document.querySelectorAll('li a')).map(a => a.getAttribute('href'))")
        assert links == [p.href for p in pages]
        assert not blocked and not failed and not errors
    finally:
        ctx.close()
