"""Every sub-command is listed; every package error becomes one line on stderr and a non-zero exit."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from workbook.teaching.cli import build_parser, main

COMMANDS = ("figures", "animations", "lp", "emulate", "export-c", "book", "reproduce", "course", "bench", "hosting")


def test_help_lists_every_subcommand_with_one_line():
    out = subprocess.run([sys.executable, "-m", "workbook", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == set(COMMANDS)                  # the parser is the one source
    for cmd in COMMANDS:
        assert cmd in out.stdout
        assert sub.choices[cmd].description is None or sub.choices[cmd].description
    assert all(a.help for a in sub._choices_actions)           # one line each


@pytest.mark.parametrize("argv, needle", [
    (["figures", "--out", "{tmp}", "--format", ","], "--format holds no name"),
    (["figures", "--out", "{file}"], "is an existing file"),
    (["animations", "--out", "{file}"], "is an existing file"),
    (["book", "--out", "{file}"], "is an existing file"),
    (["lp", "--out", "{tmp}"], "is a folder"),
    (["lp", "--out", "{tmp}/no/such/folder/x.csv"], "does not exist"),
    (["lp", "--params", "{tmp}/none.json", "--out", "{tmp}/x.csv"], "not found"),
    (["figures", "--out", "{tmp}", "--only", "nope"], "figure keys must be one of"),
    (["export-c", "--out", "{file}"], "is an existing file"),
    (["export-c", "--out", "{tmp}", "--T", "-1"], "--T must be > 0"),
    (["export-c", "--out", "{tmp}", "--what", "impulse", "--T", "0.005"], "apply to the profile"),
])
def test_errors_are_one_line_and_exit_1(tmp_path, capsys, argv, needle):
    f = tmp_path / "afile"
    f.write_text("x")
    argv = [a.format(tmp=tmp_path, file=f) for a in argv]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_unwritable_output_folder_is_a_clear_error(tmp_path, capsys, monkeypatch):
    """The folder is probed before any work; a refused write (as on a read-only mount) is reported."""
    import pathlib

    def refuse(self, data):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(pathlib.Path, "write_bytes", refuse)
    assert main(["figures", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "not writable: Permission denied" in err and "wrote" not in err


def test_bad_argument_types_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["lp", "--T", "-1", "--out", "x.csv"])
    assert exc.value.code == 2
    assert "must be a finite number > 0" in capsys.readouterr().err


@pytest.mark.slow
def test_closed_pipe_is_one_line_without_traceback():
    """``python -m workbook figures --list | head -0``: the reader is gone before the first write."""
    proc = subprocess.Popen([sys.executable, "-m", "workbook", "figures", "--list"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()                       # the reader closes at once, before any output
    err = proc.stderr.read().decode()
    rc = proc.wait(timeout=120)
    assert rc == 1, (rc, err)
    assert "Traceback" not in err and "Exception ignored" not in err, err


@pytest.mark.slow
def test_ctrl_c_during_a_search_exits_130_with_one_line(tmp_path):
    """SIGINT while the minimum-time search runs: exit 130, "interrupted", no traceback, no file."""
    out = tmp_path / "profile.csv"
    proc = subprocess.Popen([sys.executable, "-m", "workbook", "lp", "--T", "0.0001", "--out", str(out),
                             "--verbose"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # as from a shell: a test runner's worker may ignore SIGINT, and children inherit that
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    line = ""
    while "N =" not in line and time.monotonic() < deadline:  # --verbose: a line per LP solved
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, line, err)
    assert err.strip().splitlines()[-1] == "interrupted" and "Traceback" not in err, err
    assert not out.exists() and not list(tmp_path.iterdir())      # no file, no temporary file left
