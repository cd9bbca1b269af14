"""Writers that keep every promise: atomic, ordinary permissions, no link, no leftovers, pairs kept together.

The fault table of ``workbook.core.files`` and its users (profile CSV + sidecar, the reproduce JSON, the
course kit, the book's MathJax copy, the command line's checks before any computation).
"""
from __future__ import annotations

import errno
import hashlib
import json
import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from workbook.core import files
from workbook.core.errors import ParameterError
from workbook.core.files import (atomic_path, atomic_write, check_output_dir, check_output_path, current_umask,
                                 remove_stale_temporaries)
from workbook.partII import read_profile_csv, write_profile_csv
from workbook.partII.lp.profile_csv import sidecar_path
from workbook.teaching.cli import main

REPO = Path(__file__).resolve().parents[3]


def _mode(p) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


@pytest.fixture
def umask():
    """Set the process umask for a test and restore it after."""
    old = os.umask(0o022)
    os.umask(old)
    yield lambda m: os.umask(m)
    os.umask(old)


def _profile(path, n=40, design="nominal"):
    u = np.abs(np.sin(np.arange(n) * 0.1)) * 3.8e-3
    return write_profile_csv(path, u, 1e-3, design=design, u_bounds=(0.0, 3.8e-3))


# -- permissions --------------------------------------------------------------------------------

def test_umask_is_read_without_changing_it(umask):
    umask(0o027)
    assert current_umask() == 0o027
    assert os.umask(0o027) == 0o027          # unchanged by the read


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600), (0o002, 0o664)])
def test_new_files_get_the_umask_permissions(tmp_path, umask, mask, mode):
    umask(mask)
    atomic_write(tmp_path / "a.json", "{}")
    with atomic_path(tmp_path / "fig.png") as tmp:           # the figures' writer (savefig to a path)
        tmp.write_bytes(b"png")
    _profile(tmp_path / "p.csv")
    for name in ("a.json", "fig.png", "p.csv", "p.csv.json"):
        assert _mode(tmp_path / name) == mode, name


def test_a_replaced_file_keeps_its_mode(tmp_path, umask):
    umask(0o022)
    f = tmp_path / "x.csv"
    f.write_text("old")
    os.chmod(f, 0o640)
    atomic_write(f, "new")
    assert f.read_text() == "new" and _mode(f) == 0o640


# -- targets refused before anything is written --------------------------------------------------

def test_a_symbolic_link_is_refused_and_its_target_untouched(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    victim = outside / "important.txt"
    victim.write_text("keep me")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "x.json").symlink_to(victim)
    for write in (lambda p: atomic_write(p, "new"), check_output_path, lambda p: _profile(p)):
        with pytest.raises(ParameterError, match="symbolic link"):
            write(folder / "x.json")
    assert victim.read_text() == "keep me" and (folder / "x.json").is_symlink()


def test_fifo_folder_and_read_only_targets_are_refused(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(ParameterError, match="not a regular file"):
        atomic_write(fifo, "x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)                     # still a FIFO
    (tmp_path / "d.csv").mkdir()
    with pytest.raises(ParameterError, match="is a folder"):
        check_output_path(tmp_path / "d.csv")
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ParameterError, match="is an existing file"):
        check_output_dir(tmp_path / "afile")
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_errors_name_the_target_not_the_temporary_file(tmp_path, monkeypatch):
    def full(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(files.tempfile, "mkstemp", full)
    with pytest.raises(OSError) as exc:
        atomic_write(tmp_path / "report.json", "[]")
    assert exc.value.filename == str(tmp_path / "report.json") and exc.value.errno == errno.EROFS


# -- the command line checks every output before it computes -------------------------------------

def _no_solve(monkeypatch):
    import workbook.partII as p2

    def boom(*a, **k):
        raise AssertionError("the solve started before the output was checked")

    monkeypatch.setattr(p2, "min_time", boom)


@pytest.mark.parametrize("make, needle", [
    (lambda d: os.mkfifo(d / "p.csv"), "not a regular file"),
    (lambda d: (d / "p.csv.json").mkdir(), "sidecar of --out .* is a folder"),
    (lambda d: (d / "p.csv").symlink_to(d / "elsewhere.csv"), "symbolic link"),
    (lambda d: (d / "p.csv.json").symlink_to("/dev/null"), "symbolic link"),
])
def test_lp_refuses_a_bad_target_before_the_solve(tmp_path, monkeypatch, capsys, make, needle):
    _no_solve(monkeypatch)
    make(tmp_path)
    assert main(["lp", "--T", "0.005", "--out", str(tmp_path / "p.csv")]) == 1
    err = capsys.readouterr().err
    assert __import__("re").search(needle, err) and "Traceback" not in err, err


def test_reproduce_json_into_a_read_only_folder_fails_before_computing(tmp_path, monkeypatch, capsys):
    import pathlib

    import workbook.teaching.reproduce as rep

    def refuse(self, data):                 # as a read-only mount refuses (the tests may run as root)
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(pathlib.Path, "write_bytes", refuse)
    monkeypatch.setattr(rep, "report", lambda **k: pytest.fail("computed before checking --json"))
    assert main(["reproduce", "--json", str(tmp_path / "r.json")]) == 1
    err = capsys.readouterr().err
    assert "--json" in err and "not writable: Permission denied" in err and ".wbtmp" not in err


def test_figures_refuse_a_fifo_in_the_output_folder_before_drawing(tmp_path, monkeypatch, capsys):
    import workbook.viz.figures.export as ex
    key = next(iter(ex.registry()))
    os.mkfifo(tmp_path / f"{key}.png")
    monkeypatch.setattr(ex, "export", lambda *a, **k: pytest.fail("drew before checking the targets"))
    assert main(["figures", "--out", str(tmp_path), "--only", key]) == 1
    assert "not a regular file" in capsys.readouterr().err


# -- no temporary file left after a kill ---------------------------------------------------------

_SLOW_WRITER = textwrap.dedent("""
    import sys, time
    from workbook.core.files import atomic_path
    with atomic_path(sys.argv[1]) as tmp:
        with open(tmp, "w") as fh:
            fh.write("half of the new cont")
            fh.flush()
            print(tmp, flush=True)
            time.sleep(60)          # killed here
            fh.write("ent")
""")


def test_sigkill_leaves_the_old_file_and_the_next_write_removes_the_temporary(tmp_path):
    target = tmp_path / "figure.svg"
    target.write_text("old figure")
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_WRITER, str(target)], stdout=subprocess.PIPE,
                            text=True, cwd=REPO)
    tmp = Path(proc.stdout.readline().strip())
    assert tmp.exists() and tmp.name.startswith(".figure.svg.") and f".{proc.pid}." in tmp.name
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert target.read_text() == "old figure"
    assert tmp.exists()                          # a kill runs no clean-up ...
    atomic_write(tmp_path / "other.json", "{}")    # ... the next write into the folder does
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure.svg", "other.json"]


def test_a_live_writers_temporary_is_not_removed(tmp_path):
    live = tmp_path / f".x.csv.{os.getppid()}.abcdefgh.wbtmp.csv"     # the test runner's parent: alive
    live.write_text("in progress")
    dead = tmp_path / ".x.csv.999999999.abcdefgh.wbtmp.csv"            # above the largest pid
    dead.write_text("left by a killed run")
    foreign = tmp_path / ".x.csv.999999999.notours"                    # not our pattern
    foreign.write_text("someone else's")
    assert remove_stale_temporaries(tmp_path) == [dead]
    assert live.exists() and foreign.exists() and not dead.exists()


# -- the profile and its sidecar: one unit ---------------------------------------------------------

_RACER = textwrap.dedent("""
    import sys, time
    import numpy as np
    import workbook.core.files as files
    from workbook.partII import write_profile_csv
    publish = files._publish
    def slow(tmp, target):                      # widen the window between the two renames
        publish(tmp, target)
        time.sleep(0.004)
    files._publish = slow
    path, k = sys.argv[1], int(sys.argv[2])
    for i in range(25):
        u = np.full(30 + k, 1e-3 * (1 + k))
        write_profile_csv(path, u, 1e-3 * (1 + k), design=("nominal", "robust")[k], u_bounds=(0.0, 3.8e-3))
""")


@pytest.mark.slow
def test_concurrent_writers_never_mix_a_csv_with_the_other_sidecar(tmp_path):
    path = tmp_path / "p.csv"
    procs = [subprocess.Popen([sys.executable, "-c", _RACER, str(path), str(k)], cwd=REPO) for k in (0, 1)]
    seen = 0
    while any(p.poll() is None for p in procs):    # a reader all along: every pair it sees is consistent
        if path.exists():
            t, u, T = read_profile_csv(path)
            assert len(u) in (30, 31) and T == pytest.approx(1e-3 * (len(u) - 29))
            seen += 1
    assert all(p.returncode == 0 for p in procs)
    read_profile_csv(path)
    assert seen > 0 and sorted(p.name for p in tmp_path.iterdir()) == ["p.csv", "p.csv.json"]


def _edit_sidecar(path, rehash=False, **changes):
    side = sidecar_path(path)
    meta = json.loads(side.read_text())
    meta.update(changes)
    if rehash:                                  # a consistent edit: the checksum recomputed
        body = {k: v for k, v in meta.items() if k != "fields_sha256"}
        meta["fields_sha256"] = hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"))
                                               .encode()).hexdigest()
    side.write_text(json.dumps(meta))


@pytest.mark.parametrize("changes", [{"T_s": 0.002}, {"design": "robust"}, {"u_max_Nm": 1.0}, {"rows": 39}])
def test_an_edited_sidecar_field_is_detected(tmp_path, changes):
    p = _profile(tmp_path / "p.csv")
    _edit_sidecar(p, **changes)
    with pytest.raises(ParameterError, match="changed after writing"):
        read_profile_csv(p)


@pytest.mark.parametrize("changes, needle", [
    ({"T_s": "0.001"}, "'T_s' must be a finite number > 0"),
    ({"rows": "40"}, "'rows' must be an integer"),
    ({"u_min_Nm": None}, "'u_min_Nm' must be a finite number"),
    ({"design": ["nominal"]}, "'design' must be a non-empty string"),
    ({"sha256": 5}, "'sha256' must be 64 hexadecimal digits"),
    ({"t_f_s": 9.0}, "'t_f_s' must be rows \\* T_s"),
    ({"T_s": 0.002, "t_f_s": 0.08}, "time grid steps"),
    ({"format": 1}, "format 1, expected 2"),
])
def test_a_sidecar_of_wrong_types_or_meaning_is_a_clear_error(tmp_path, changes, needle):
    p = _profile(tmp_path / "p.csv")
    _edit_sidecar(p, rehash=True, **changes)
    with pytest.raises(ParameterError, match=needle):
        read_profile_csv(p)


def test_a_sidecar_with_a_duplicate_key_is_damaged(tmp_path):
    p = _profile(tmp_path / "p.csv")
    side = sidecar_path(p)
    side.write_text(side.read_text().replace('"rows"', '"rows": 1, "rows"', 1))
    with pytest.raises(ParameterError, match="damaged"):
        read_profile_csv(p)


def test_a_failed_profile_write_leaves_both_old_files(tmp_path, monkeypatch):
    p = _profile(tmp_path / "p.csv")
    before = p.read_bytes(), sidecar_path(p).read_bytes()
    calls = []
    publish = files._publish

    def second_rename_fails(tmp, target):
        calls.append(target)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        publish(tmp, target)

    monkeypatch.setattr(files, "_publish", second_rename_fails)
    with pytest.raises(OSError, match="No space"):
        _profile(p, n=80, design="robust")
    assert calls[0] == sidecar_path(p)                     # the sidecar goes first ...
    with pytest.raises(ParameterError, match="does not match its sidecar"):
        read_profile_csv(p)                                # ... so a half-published pair is detected
    assert p.read_bytes() == before[0]
    assert [x.name for x in tmp_path.iterdir() if ".wbtmp" in x.name] == []


# -- the course kit ------------------------------------------------------------------------------------

@pytest.mark.slow
def test_course_build_is_atomic_and_refuses_links(tmp_path, monkeypatch, umask):
    from workbook.teaching import course
    umask(0o022)
    stem = "01_free_motion_phase_plane"
    built = course.build_sources(tmp_path, [stem])
    (path,) = built["written"]
    good = path.read_bytes()
    json.loads(good)
    assert _mode(path) == 0o644
    import workbook.core.files as f

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(f.os, "replace", full)
    with pytest.raises(OSError, match="No space"):
        course.build_sources(tmp_path, [stem])
    monkeypatch.undo()
    assert path.read_bytes() == good                       # the old source notebook is intact
    assert [x.name for x in path.parent.iterdir()] == [path.name]
    outside = tmp_path.parent / f"{tmp_path.name}-outside.ipynb"
    outside.write_text("not yours")
    path.unlink()
    path.symlink_to(outside)
    with pytest.raises(ParameterError, match="symbolic link"):
        course.build_sources(tmp_path, [stem])
    assert outside.read_text() == "not yours"


# -- the book's MathJax copy -------------------------------------------------------------------------

def test_mathjax_copy_replaces_a_damaged_file_of_equal_size(tmp_path):
    from workbook.teaching.book_html import install_mathjax
    n = install_mathjax(tmp_path)
    assert n > 0 and install_mathjax(tmp_path) == 0                # nothing to do the second time
    f = next(p for p in sorted((tmp_path / "mathjax").rglob("*.js")) if p.stat().st_size > 100)
    good = f.read_bytes()
    f.write_bytes(b"X" * len(good))                                # damaged, same size
    assert install_mathjax(tmp_path) == 1 and f.read_bytes() == good
