"""How the package's errors show in a notebook: the message and the cell line, not the package's insides.

A :class:`~workbook.core.errors.WorkbookError` raised in a notebook cell says
what failed and with which inputs in its one-line message; the frames inside
the package in between only hide it from a student. :func:`install` (called
when :mod:`workbook` is imported inside IPython or Jupyter) registers an IPython
handler that shows, for these errors only::

    ParameterError: noise threshold (...) for rate_per_s = 1e+09, ...: no root in [...]
      raised in workbook.partI.detection.noise_threshold, called from line 3 of the cell:
        s = detection.noise_threshold(1e9, 1e-3, 1e-4)
      (%tb shows the full traceback)

Every other exception keeps IPython's usual traceback, ``%tb`` still shows the
full one, and the cell still fails (Run All stops there, nbval and nbclient see
an error). Set the environment variable ``WORKBOOK_FULL_TRACEBACKS=1`` before
the import to keep full tracebacks for the package's errors too.
"""
from __future__ import annotations

import os
import sys
import traceback
from pathlib import Path

from .errors import WorkbookError

__all__ = ["short_traceback", "install"]

_PACKAGE_DIR = str(Path(__file__).resolve().parents[1])


def short_traceback(etype: type, value: BaseException, tb) -> list[str]:
    """The lines shown for a package error: message, where it was raised, the calling line of user code.

    Parameters
    ----------
    etype : type
        The exception class.
    value : BaseException
        The exception.
    tb : traceback
        Its traceback.

    Returns
    -------
    list of str
    """
    frames = traceback.extract_tb(tb)
    lines = [f"{etype.__name__}: {value}"]
    inside = [f for f in frames if str(Path(f.filename).resolve()).startswith(_PACKAGE_DIR)]
    outside = [f for f in frames if f not in inside]
    if inside:       # the package function the cell called (the outermost frame inside the package)
        mod = Path(inside[0].filename).resolve().relative_to(Path(_PACKAGE_DIR).parent).with_suffix("")
        lines.append(f"  raised in {'.'.join(mod.parts)}.{inside[0].name}"
                     + (f", called from line {outside[-1].lineno} of the cell:" if outside else ""))
        if outside and outside[-1].line:
            lines.append(f"    {outside[-1].line.strip()}")
    lines.append("  (%tb shows the full traceback)")
    return lines


def _handler(shell, etype, value, tb, **_ipython_options):   # IPython also passes tb_offset
    # IPython's run_code discards what a custom handler returns: show it here, as an error output
    # (ipykernel's _showtraceback sends it to the front end like any traceback).
    stb = short_traceback(etype, value, tb)
    shell._showtraceback(etype, value, stb)
    return stb


def install(shell=None) -> bool:
    """Show package errors in short form in this IPython session (a no-op outside IPython).

    Parameters
    ----------
    shell : IPython.core.interactiveshell.InteractiveShell, optional
        The shell (default: the running one, if any).

    Returns
    -------
    bool
        Whether a handler was installed.
    """
    if os.environ.get("WORKBOOK_FULL_TRACEBACKS", "") not in ("", "0"):
        return False
    if shell is None:
        ipython = sys.modules.get("IPython")
        get = getattr(ipython, "get_ipython", None)
        shell = get() if get else None
    if shell is None or not hasattr(shell, "set_custom_exc"):
        return False
    shell.set_custom_exc((WorkbookError,), _handler)
    return True
