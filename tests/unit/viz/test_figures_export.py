"""Figure export for slides and papers: styles, reproducible bytes, atomic files, clear errors."""
import errno
import filecmp
import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from workbook.core.errors import ParameterError  # noqa: E402
from workbook.teaching.book import list_notebooks  # noqa: E402
from workbook.teaching.cli import main  # noqa: E402
from workbook.viz.figures import export as ex  # noqa: E402
from workbook.viz.figures.legibility import check_figure  # noqa: E402
from workbook.viz.figures.style import COLORS, STYLES, palette_distance  # noqa: E402

FAST = ["partI_fig01", "partI_fig04", "partII_friction_law"]


def test_every_figure_belongs_to_an_existing_notebook():
    prefixes = {p.name[:2] for p in list_notebooks()}
    reg = ex.registry()
    assert set(ex.FIGURE_NOTEBOOKS) == set(reg)              # no unmapped or stale key
    assert set(ex.FIGURE_NOTEBOOKS.values()) <= prefixes
    for key in ("partII_friction_law", "partII_stickslip", "partII_verification", "partII_stiffness_sweep",
                "partII_pwc", "partII_tableI_sweep"):
        assert key in reg                                     # Part II's central figures are exportable


ROOT = Path(__file__).resolve().parents[3]


def test_figure_table_lists_every_figure():
    table = ex.figure_table()
    lines = table.splitlines()
    assert lines[0].startswith("| Paper figure | File | Notebook |") and lines[0].endswith("| Thumbnail |")
    assert len(lines) == 2 + len(ex.registry())
    assert "| Part I Fig. 6 | `partI_fig06.png` | `04_" in table
    readme = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(readme) if line.startswith("| Paper figure"))
    end = readme.index("", start)
    assert readme[start:end] == lines                            # the README shows what --list prints


def test_every_figure_has_a_small_thumbnail():
    from PIL import Image
    for key in ex.registry():
        thumb = f"{ex.THUMBNAILS}/{key}.png"
        assert f"[![{key}]({thumb})]({thumb})" in ex.figure_table()
        path = ROOT / thumb
        assert path.is_file(), f"{thumb} missing: run python -m workbook figures --thumbnails {ex.THUMBNAILS}"
        assert path.stat().st_size < 60 * 1024, thumb
        assert Image.open(path).size[0] == 320


def test_thumbnails_are_written_small_and_reproducible(tmp_path):
    from PIL import Image
    (a,) = ex.export_thumbnails(tmp_path / "a", keys=FAST[:1], verbose=False)
    (b,) = ex.export_thumbnails(tmp_path / "b", keys=FAST[:1], verbose=False)
    assert a.read_bytes() == b.read_bytes() and a.stat().st_size < 60 * 1024
    assert Image.open(a).size[0] == 320
    with pytest.raises(ParameterError, match=r"width must be an integer in \[64, 1024\]"):
        ex.export_thumbnails(tmp_path, keys=FAST[:1], width=10)


@pytest.mark.slow
@pytest.mark.parametrize("key", list(ex.registry()))
def test_every_figure_is_legible_in_every_style(key):
    """Drawn as the export draws it, in each style: no text under the limit, no hidden handle, no covered data."""
    for style in STYLES:
        with ex.drawn(key, style) as fig:
            problems = check_figure(fig, style)
            labels = [lab for ax in fig.axes for lab in (ax.get_xlabel(), ax.get_ylabel()) if lab]
        assert problems == [], f"{key} ({style}):\n" + "\n".join(problems)
        for lab in labels:                                        # units on every axis: "name (unit)"
            assert re.search(r"\(.+\)", lab), f"{key}: axis label {lab!r} has no unit"


@pytest.mark.slow
def test_exports_are_byte_reproducible(tmp_path):
    a = ex.export(tmp_path / "a", formats=("png", "pdf", "svg"), keys=FAST[:2], style="paper", verbose=False)
    b = ex.export(tmp_path / "b", formats=("png", "pdf", "svg"), keys=FAST[:2], style="paper", verbose=False)
    assert len(a) == 6
    for x, y in zip(a, b):
        assert filecmp.cmp(x, y, shallow=False), x.name
    for p in a:
        data = p.read_bytes()
        assert b"CreationDate" not in data and b"<dc:date>" not in data and b"Software" not in data


def test_styles_set_size_and_dpi(tmp_path):
    from PIL import Image
    (paper,) = ex.export(tmp_path, keys=FAST[:1], style="paper", dpi=200, verbose=False)
    w, _ = Image.open(paper).size
    assert 0.7 * 3.5 * 200 < w <= 3.5 * 200 * 1.05            # one column, at the dpi asked for
    (slide,) = ex.export(tmp_path / "s", keys=FAST[:1], style="slides", verbose=False)
    w, h = Image.open(slide).size
    assert abs(w / h - 16 / 9) < 0.01                          # the whole 16:9 page
    assert STYLES["slides"]["font.size"] > 2 * STYLES["paper"]["font.size"]


def test_export_notebook_is_one_call(tmp_path):
    paths = ex.export_notebook("08", out=tmp_path, formats=("png",), verbose=False)
    assert sorted(p.stem for p in paths) == sorted(k for k, nb in ex.FIGURE_NOTEBOOKS.items() if nb == "08")
    with pytest.raises(ParameterError, match="no registered figure"):
        ex.export_notebook("00", out=tmp_path)


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), OSError(errno.ENOSPC, "No space left on device")])
def test_interrupted_export_leaves_old_files_and_no_partial_file(tmp_path, monkeypatch, exc):
    old = {f"{k}.png": f"old {k}".encode() for k in FAST}
    for name, data in old.items():
        (tmp_path / name).write_bytes(data)
    from matplotlib.figure import Figure
    real, calls = Figure.savefig, []

    def savefig(self, fname, *a, **kw):
        calls.append(fname)
        if len(calls) == 2:
            real(self, fname, *a, **kw)   # a partial file exists when the failure strikes
            raise exc
        return real(self, fname, *a, **kw)

    monkeypatch.setattr(Figure, "savefig", savefig)
    with pytest.raises(type(exc)):
        ex.export(tmp_path, keys=FAST, verbose=False)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(old)                                  # no temporary file left
    assert (tmp_path / f"{FAST[0]}.png").read_bytes() != old[f"{FAST[0]}.png"]   # the first was replaced
    for k in FAST[1:]:
        assert (tmp_path / f"{k}.png").read_bytes() == old[f"{k}.png"]           # the others intact


@pytest.mark.parametrize("argv, needle", [
    (["--format", ","], "--format holds no name"),
    (["--format", "jpg"], "format must be one of"),
    (["--style", "poster"], "style must be one of"),
    (["--only", "nope"], "figure keys must be one of"),
])
def test_bad_arguments_fail_before_any_work(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.setattr(ex, "export", lambda *a, **k: pytest.fail("export ran"))
    assert main(["figures", "--out", str(tmp_path / "out"), *argv]) == 1
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_list_prints_the_table(capsys):
    assert main(["figures", "--list"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("| Paper figure |") and "partII_tableI_sweep" in out


def test_palette_is_colour_blind_safe():
    """Machado et al. (2009) simulations: every pair of colour roles stays >= 20 Delta E apart."""
    d = palette_distance()
    assert set(d) == {"normal", "protanopia", "deuteranopia", "tritanopia"}
    for kind, (dist, a, b) in d.items():
        assert dist >= 20, f"{kind}: {a} and {b} only {dist:.1f} apart"
    old = {"main": "#1f4e79", "second": "#c55a11", "third": "#548235", "muted": "#7f7f7f",
           "impulse_i": "#c00000", "impulse_ii": "#7030a0", "region": "#9dc3e6"}
    assert palette_distance(old)["deuteranopia"][0] < 12      # the check sees the former problem
    assert len(set(COLORS.values())) == len(COLORS)


def test_paper_panels_keep_their_width():
    """A legend beside a panel would leave it a sliver of the 3.5 in column (Table I sweep: 0.17 in); it goes below."""
    from workbook.viz.figures import export
    from workbook.viz.figures.registry import REGISTRY
    narrow = {}
    for key in REGISTRY:
        with export.drawn(key, "paper") as fig:
            width = fig.get_size_inches()[0]
            panels = [ax.get_position().width * width for ax in fig.axes if ax.get_visible()]
            if min(panels) < 1.0:
                narrow[key] = round(min(panels), 2)
    assert not narrow, f"panels under 1 in wide in the paper style: {narrow}"
