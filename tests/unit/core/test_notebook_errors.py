"""A package error in a notebook cell shows as its one-line message and the cell line; the cell still fails."""
from __future__ import annotations

import nbclient
import nbformat
import pytest

from workbook.core.errors import ParameterError
from workbook.core.notebook_errors import install, short_traceback

CALL = "s = detection.noise_threshold(1e9, 1e-3, 1e-4)"


def _run(cells, allow_errors=True):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    nbclient.NotebookClient(nb, allow_errors=allow_errors, timeout=60, kernel_name="python3").execute()
    return nb


def _errors(nb):
    return [o for c in nb.cells for o in c.outputs if o.output_type == "error"]


@pytest.mark.slow
def test_package_error_is_short_and_names_the_cell_line(monkeypatch):
    monkeypatch.delenv("WORKBOOK_FULL_TRACEBACKS", raising=False)      # the kernel inherits the environment
    nb = _run(["from workbook.partI import detection\nx = 1\n" + CALL, "1 / 0"])
    short, other = _errors(nb)
    assert short.ename == "ParameterError" and "no root in" in short.evalue
    assert len(short.traceback) == 4, short.traceback
    assert short.traceback[0].startswith("ParameterError: noise threshold")
    assert "workbook.partI.detection.noise_threshold" in short.traceback[1] and "line 3" in short.traceback[1]
    assert short.traceback[2].strip() == CALL
    assert "scipy" not in "\n".join(short.traceback)
    # other exceptions keep IPython's full traceback
    assert other.ename == "ZeroDivisionError" and len("\n".join(other.traceback)) > 100


@pytest.mark.slow
def test_the_cell_still_fails_and_full_tracebacks_can_be_kept(monkeypatch):
    monkeypatch.delenv("WORKBOOK_FULL_TRACEBACKS", raising=False)
    with pytest.raises(nbclient.exceptions.CellExecutionError, match="ParameterError"):
        _run(["from workbook.partI import detection\n" + CALL, "print('not reached')"], allow_errors=False)
    monkeypatch.setenv("WORKBOOK_FULL_TRACEBACKS", "1")
    nb = _run(["from workbook.partI import detection\n" + CALL])
    (err,) = _errors(nb)
    assert err.ename == "ParameterError" and len(err.traceback) > 4        # IPython's own traceback


def test_short_traceback_outside_a_kernel():
    from workbook.partI import detection
    try:
        detection.noise_threshold(1e9, 1e-3, 1e-4)
    except ParameterError as exc:
        lines = short_traceback(type(exc), exc, exc.__traceback__)
    assert lines[0].startswith("ParameterError: ") and "noise_threshold" in lines[1]
    assert install(shell=None) is False          # no IPython shell in a test process: nothing installed
