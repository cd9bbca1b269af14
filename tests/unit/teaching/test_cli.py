"""Command line: help, figure export, bad arguments give a message and non-zero exit."""
import subprocess
import sys

import pytest

from workbook.teaching.cli import main


def test_help_lists_commands(capsys):
    out = subprocess.run([sys.executable, "-m", "workbook", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    for cmd in ("figures", "bench"):
        assert cmd in out.stdout


@pytest.mark.slow
def test_figures_export(tmp_path):
    rc = main(["figures", "--out", str(tmp_path), "--format", "png,svg",
               "--only", "partI_fig01,partI_fig06"])
    assert rc == 0
    for key in ("partI_fig01", "partI_fig06"):
        for fmt in ("png", "svg"):
            p = tmp_path / f"{key}.{fmt}"
            assert p.exists() and p.stat().st_size > 5000


def test_figures_bad_format(tmp_path, capsys):
    assert main(["figures", "--out", str(tmp_path), "--format", "jpg"]) == 1
    assert "format must be one of" in capsys.readouterr().err
    assert main(["figures", "--out", str(tmp_path), "--only", "nope"]) == 1


@pytest.mark.slow
def test_every_registered_figure_has_labelled_axes():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from workbook.viz.figures.export import registry
    for key, (func, caption) in registry().items():
        if not key.startswith("partI"):
            continue
        fig = func().figure
        for ax in fig.axes:
            if ax.get_label() == "<colorbar>" or not ax.has_data():
                continue
            assert ax.get_xlabel() or ax.get_ylabel(), key
        plt.close(fig)
