"""Nothing lost: an interrupted or failing write leaves the old file intact and no partial file."""
from __future__ import annotations

import errno

import pytest

from workbook.core.errors import ParameterError
from workbook.core.files import atomic_path, atomic_write


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize("exc", [OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt()])
def test_failed_write_keeps_the_old_file(tmp_path, exc):
    target = tmp_path / "x.csv"
    target.write_text("old content\n")
    with pytest.raises(type(exc)):
        with atomic_path(target) as tmp:
            tmp.write_text("new, half")      # part of the new content is on disk ...
            raise exc                        # ... when the disk fills up or Ctrl-C arrives
    assert target.read_text() == "old content\n"
    assert _leftovers(tmp_path) == []


def test_successful_write_replaces(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    assert atomic_write(target, b"new bytes") == target
    assert target.read_bytes() == b"new bytes" and _leftovers(tmp_path) == []
    with atomic_path(target) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path   # same folder: rename is atomic


def test_bad_targets(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        atomic_write(tmp_path / "no" / "x.csv", "a")
    with pytest.raises(ParameterError, match="is a folder"):
        atomic_write(tmp_path, "a")
    with pytest.raises(TypeError, match="data must be"):
        atomic_write(tmp_path / "x", 3.0)


# -- profile CSV: integrity sidecar, truncation, bounds, design -------------------------------

import json as _json

import numpy as _np

from workbook.partII import read_profile_csv, write_profile_csv
from workbook.partII.lp.profile_csv import sidecar_path


def _profile(tmp_path, n=7205):
    u = _np.abs(_np.sin(_np.arange(n) * 0.01)) * 3.8e-3
    u[::7] = 0.0                                       # zero rows, as a coasting LP profile has
    f = tmp_path / "x.csv"
    write_profile_csv(f, u, 1e-3, design="nominal", u_bounds=(0.0, 3.8e-3))
    return f, u


def test_profile_round_trip_and_sidecar(tmp_path):
    f, u = _profile(tmp_path)
    t, u2, T = read_profile_csv(f, design="nominal")
    assert _np.array_equal(u2, u) and T == 1e-3 and len(t) == len(u)
    meta = _json.loads(sidecar_path(f).read_text())
    assert meta["rows"] == len(u) and meta["design"] == "nominal"
    assert f.read_text().splitlines()[0] == "t_s,u_Nm"      # still a plain two-column CSV


@pytest.mark.parametrize("cut", [65536, 2271 * 24, -1])
def test_truncated_profile_is_rejected(tmp_path, cut):
    f, u = _profile(tmp_path)
    data = f.read_bytes()
    f.write_bytes(data[:cut])                           # e.g. the 65,536-byte file a full disk left
    with pytest.raises(ParameterError, match="truncated|two numbers"):
        read_profile_csv(f)


def test_truncated_at_a_zero_row_boundary_is_rejected(tmp_path):
    f, u = _profile(tmp_path)
    lines = f.read_text().splitlines(keepends=True)
    zero_row = next(i for i in range(len(lines) // 2, len(lines)) if lines[i].rstrip().endswith(",0.0"))
    f.write_text("".join(lines[:zero_row + 1]))        # ends cleanly, on a row with u = 0
    with pytest.raises(ParameterError, match="truncated"):
        read_profile_csv(f)


def test_wrong_design_bounds_time_grid(tmp_path):
    f, u = _profile(tmp_path, n=50)
    with pytest.raises(ParameterError, match="'nominal' profile, not 'robust'"):
        read_profile_csv(f, design="robust")
    g = tmp_path / "plain.csv"
    g.write_text("t_s,u_Nm\n0.0,1.0\n0.001,1.0\n0.003,1.0\n")
    with pytest.raises(ParameterError, match="not uniform in time"):
        read_profile_csv(g, check=False)
    with pytest.raises(ParameterError, match="sidecar .* is missing"):
        read_profile_csv(g)
    g.write_text("t_s,u_Nm\n0.0,nan\n")
    with pytest.raises(ParameterError, match="non-finite"):
        read_profile_csv(g, check=False)
    with pytest.raises(ParameterError, match="u_bounds must"):
        write_profile_csv(tmp_path / "y.csv", [0.0, 5e-3], 1e-3, u_bounds=(0.0, 3.8e-3))


def test_full_disk_during_profile_export_keeps_the_old_file(tmp_path, monkeypatch):
    f, u = _profile(tmp_path, n=100)
    before = f.read_bytes(), sidecar_path(f).read_bytes()
    import builtins
    real_open = builtins.open

    def open_full(file, mode="r", *a, **k):
        fh = real_open(file, mode, *a, **k)
        if "w" in mode and str(file).startswith(str(tmp_path / ".x.csv")):
            def write(data, _w=fh.write):              # the disk fills up after 4 KiB
                _w(data[:4096])
                raise OSError(errno.ENOSPC, "No space left on device")
            fh.write = write
        return fh

    monkeypatch.setattr(builtins, "open", open_full)
    with pytest.raises(OSError, match="No space"):
        write_profile_csv(f, _np.zeros(5000), 1e-3, design="robust")
    monkeypatch.setattr(builtins, "open", real_open)
    assert (f.read_bytes(), sidecar_path(f).read_bytes()) == before
    assert _leftovers(tmp_path) == []
    read_profile_csv(f, design="nominal")


def test_clip_export_failing_midway_keeps_the_old_clip(tmp_path, monkeypatch):
    from workbook.viz.scenes.clips import Clip, Recorder
    import workbook.core.files as files
    target = tmp_path / "clip.html"
    target.write_text("<html>old clip</html>")
    clip = Clip("clip", "a test clip", Recorder(), 1.0)
    monkeypatch.setattr(Clip, "html", lambda self: "<html>" + "x" * 100000 + "</html>")

    def full_disk(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "replace", full_disk)
    with pytest.raises(OSError, match="No space"):
        clip.save(target)
    assert target.read_text() == "<html>old clip</html>" and _leftovers(tmp_path) == []
