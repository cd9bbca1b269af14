"""Export of LP profiles to a real-time loop: decimation and CSV with an integrity sidecar.

The CSV stays a plain two-column file ``t_s,u_Nm`` (one row per held sample,
``t_s`` its start time), readable by any CSV reader. Next to it,
``<name>.csv.json`` records what a reader needs to detect a damaged or wrong
file: the number of rows, the hold time, the SHA-256 of the CSV bytes, the
design, the input bounds and the final time, and a SHA-256 of these fields
themselves (``fields_sha256``), so that an edited ``T_s``, ``design`` or bound is
detected. :func:`read_profile_csv` rejects a file that is truncated,
non-finite, non-uniform in time, outside the input bounds, of another design
than asked for, or whose sidecar is edited, incomplete or holds a field of the
wrong type.

The pair is published as one unit (:func:`workbook.core.files.atomic_paths`):
both files are written completely to temporary files, then renamed, the
sidecar first, while the folder's exclusive lock is held; the reader holds the
shared lock while it reads both. Two concurrent writers of the same name
therefore leave one writer's CSV with that writer's sidecar. A kill between the
two renames (a window of microseconds) leaves a new sidecar with the old CSV,
which the reader rejects (its hash does not match).
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import re
from pathlib import Path

import numpy as np

from ...core.errors import ParameterError, ParameterTypeError
from ...core.files import atomic_paths, check_output_path, folder_lock
from ...core.validate import check_finite_array, check_int, check_positive

__all__ = ["decimate", "profile_csv_text", "write_profile_csv", "read_profile_csv", "sidecar_path",
           "check_profile_output"]

#: Version of the sidecar's fields (2: with ``fields_sha256``; a version-1 sidecar is refused).
SIDECAR_FORMAT = 2


def decimate(u, M: int) -> np.ndarray:
    """Every ``M``-th sample of a profile (``u[0], u[M], ...``), each to be held ``M T``.

    This is the paper's export to the 5 ms real-time loop (``M = 5`` at
    ``T = 1 ms``). The plant then receives a different input: simulate it.

    Parameters
    ----------
    u : array_like
        Profile samples (N m), finite, 1-D, not empty.
    M : int
        Decimation factor, ``1 <= M <= len(u)``.

    Returns
    -------
    ndarray
        ``u[::M]`` (a copy).
    """
    u = check_finite_array(u, "u")
    if u.ndim != 1 or len(u) == 0:
        raise ParameterError(f"u must be a non-empty 1-D profile, got shape {u.shape}")
    M = check_int(M, "M", 1)
    if M > len(u):
        raise ParameterError(f"M must be <= len(u) = {len(u)} (else one sample is held for the whole "
                             f"profile and longer), got {M}")
    return u[::M].copy()


def profile_csv_text(u, T: float) -> str:
    """The CSV text of a profile: header ``t_s,u_Nm``, one row per held sample.

    Parameters
    ----------
    u : array_like
        Profile samples (N m), finite, 1-D, not empty.
    T : float
        Hold time of each sample (s), > 0.

    Returns
    -------
    str
        The CSV (``t_s`` rounded to 12 decimals, ``u`` as ``repr`` of the float).
    """
    u = check_finite_array(u, "u")
    if u.ndim != 1 or len(u) == 0:
        raise ParameterError(f"u must be a non-empty 1-D profile, got shape {u.shape}")
    T = check_positive(T, "T")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t_s", "u_Nm"])
    for i, uk in enumerate(u):
        w.writerow([repr(round(i * T, 12)), repr(float(uk))])
    return buf.getvalue()


def sidecar_path(path) -> Path:
    """The integrity sidecar of a profile CSV: ``<path>.json``.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    Path
    """
    p = Path(path)
    return p.with_name(p.name + ".json")


def check_profile_output(path, option: str | None = None) -> Path:
    """Check, before the solve, that a profile and its sidecar can be written at ``path``.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    option : str, optional
        The command-line option that named it (for the message).

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        If the CSV or its sidecar ``<path>.json`` is a folder, a symbolic link,
        a FIFO, a device, a socket or read-only, or the folder is missing or not
        writable (:func:`workbook.core.files.check_output_path`).
    """
    p = check_output_path(path, option)
    check_output_path(sidecar_path(p), f"the sidecar of {option}" if option else None)
    return p


def _fields_hash(meta: dict) -> str:
    body = {k: v for k, v in meta.items() if k != "fields_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode("utf-8")).hexdigest()


def write_profile_csv(path, u, T: float, design: str = "unspecified", u_bounds=None) -> Path | str:
    """Write a profile as CSV plus its integrity sidecar, both atomically.

    Parameters
    ----------
    path : str or Path
        Output file (replaced atomically), or ``"-"`` to return the CSV text
        instead (no sidecar).
    u : array_like
        Profile samples (N m), finite.
    T : float
        Hold time of each sample (s), > 0.
    design : str
        What the profile is (e.g. ``"nominal"``, ``"robust"``), recorded in the sidecar.
    u_bounds : (float, float), optional
        Input bounds (N m) the profile respects, recorded and checked on
        reading; default the profile's own minimum and maximum.

    Returns
    -------
    Path or str
        The CSV file written, or the CSV text for ``path == "-"``.
    """
    text = profile_csv_text(u, T)
    if not isinstance(design, str) or not design:
        raise ParameterTypeError(f"design must be a non-empty str, got {design!r}")
    u = np.asarray(u, dtype=float)
    lo, hi = ((float(u.min()), float(u.max())) if u_bounds is None else
              (float(b) for b in check_finite_array(u_bounds, "u_bounds (N m)", shape=(2,))))
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= u.min() and u.max() <= hi):
        raise ParameterError(f"u_bounds must be finite and contain the profile [{u.min()}, {u.max()}] N m, "
                             f"got [{lo}, {hi}]")
    if str(path) == "-":          # the same checks as for a file: the text is what the file would hold
        return text
    p = check_profile_output(path)
    data = text.encode("utf-8")
    meta = {"format": SIDECAR_FORMAT, "rows": int(len(u)), "T_s": float(T), "t_f_s": float(len(u) * T),
            "design": design, "u_min_Nm": lo, "u_max_Nm": hi, "sha256": hashlib.sha256(data).hexdigest()}
    meta["fields_sha256"] = _fields_hash(meta)
    with atomic_paths(sidecar_path(p), p) as (tmp_side, tmp_csv):     # renamed together, sidecar first
        for tmp, content in ((tmp_csv, data), (tmp_side, (json.dumps(meta, indent=1) + "\n").encode("utf-8"))):
            with open(tmp, "wb") as fh:
                fh.write(content)
                fh.flush()
                os.fsync(fh.fileno())
    return p


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        raise ValueError("duplicate key")
    return dict(pairs)


def _real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _validate_sidecar(p: Path, side: Path, meta: dict) -> dict:
    """The sidecar's fields, each checked for type and meaning (the message names the field)."""
    def bad(field, want):
        return ParameterError(f"profile {p.name}: sidecar {side.name} field {field!r} must be {want}, "
                              f"got {meta.get(field)!r}")

    if meta.get("format") != SIDECAR_FORMAT:
        raise ParameterError(f"profile {p.name}: sidecar {side.name} is of format {meta.get('format')!r}, "
                             f"expected {SIDECAR_FORMAT} (write the profile again)")
    if not isinstance(meta.get("fields_sha256"), str) or meta["fields_sha256"] != _fields_hash(meta):
        raise ParameterError(f"profile {p.name}: sidecar {side.name} was changed after writing (its fields do "
                             "not match their checksum fields_sha256)")
    rows = meta["rows"]
    if not isinstance(rows, int) or isinstance(rows, bool) or rows < 1:
        raise bad("rows", "an integer >= 1")
    if not _real(meta["T_s"]) or meta["T_s"] <= 0:
        raise bad("T_s", "a finite number > 0 (s)")
    if not _real(meta.get("t_f_s")) or not math.isclose(meta["t_f_s"], rows * meta["T_s"], rel_tol=1e-9):
        raise bad("t_f_s", f"rows * T_s = {rows * meta['T_s']!r} s")
    if not isinstance(meta["design"], str) or not meta["design"]:
        raise bad("design", "a non-empty string")
    for field in ("u_min_Nm", "u_max_Nm"):
        if not _real(meta[field]):
            raise bad(field, "a finite number (N m)")
    if meta["u_min_Nm"] > meta["u_max_Nm"]:
        raise bad("u_min_Nm", f"<= u_max_Nm = {meta['u_max_Nm']!r}")
    if not isinstance(meta["sha256"], str) or not re.fullmatch(r"[0-9a-f]{64}", meta["sha256"]):
        raise bad("sha256", "64 hexadecimal digits")
    return meta


def _read_pair(p: Path) -> tuple[bytes, dict | None, Path]:
    """The CSV bytes and the sidecar's text, read under the folder's shared lock (a consistent pair)."""
    side = sidecar_path(p)
    with folder_lock(p.parent, shared=True):
        data = p.read_bytes()
        try:
            side_text = side.read_text(encoding="utf-8") if side.is_file() else None
        except (OSError, UnicodeDecodeError):
            raise ParameterError(f"profile {p.name}: sidecar {side.name} cannot be read") from None
    return data, side_text, side


def _read_sidecar(p: Path, side: Path, text: str | None) -> dict:
    if text is None:
        raise ParameterError(f"profile {p.name}: its sidecar {side.name} is missing (cannot check that the "
                             "file is complete; pass check=False to read a plain CSV)")
    try:
        meta = json.loads(text, object_pairs_hook=_no_duplicates)
        needed = ("rows", "T_s", "sha256", "design", "u_min_Nm", "u_max_Nm")
        if not isinstance(meta, dict) or any(k not in meta for k in needed):
            raise ValueError
    except (ValueError, RecursionError):
        raise ParameterError(f"profile {p.name}: sidecar {side.name} is damaged") from None
    return _validate_sidecar(p, side, meta)


def _parse(p: Path, data: bytes) -> np.ndarray:
    rows = list(csv.reader(io.StringIO(data.decode("utf-8", errors="replace"))))
    if not rows or rows[0] != ["t_s", "u_Nm"]:
        raise ParameterError(f"profile {p.name} must start with the header 't_s,u_Nm'")
    try:
        arr = np.array([[float(a), float(b)] for a, b in rows[1:]], dtype=float).reshape(-1, 2)
    except ValueError:
        raise ParameterError(f"profile {p.name}: every row must be two numbers 't_s,u_Nm' "
                             "(a truncated or edited file?)") from None
    if len(arr) < 1:
        raise ParameterError(f"profile {p.name} has no rows")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"profile {p.name} holds non-finite values")
    return arr


def _check_against(p: Path, arr: np.ndarray, meta: dict, data: bytes, design) -> None:
    if hashlib.sha256(data).hexdigest() != meta["sha256"]:
        raise ParameterError(f"profile {p.name} does not match its sidecar ({len(arr)} rows read, "
                             f"{meta['rows']} written): truncated or changed after writing")
    if design is not None and meta["design"] != design:
        raise ParameterError(f"profile {p.name} is a {meta['design']!r} profile, not {design!r}")
    u = arr[:, 1]
    if u.min() < meta["u_min_Nm"] or u.max() > meta["u_max_Nm"]:
        raise ParameterError(f"profile {p.name}: inputs outside [{meta['u_min_Nm']}, {meta['u_max_Nm']}] N m")


def read_profile_csv(path, design: str | None = None, check: bool = True) -> tuple[np.ndarray, np.ndarray, float]:
    """Read a profile written by :func:`write_profile_csv`, and check that it is complete and right.

    Parameters
    ----------
    path : str or Path
        The CSV file (header ``t_s,u_Nm``).
    design : str, optional
        Require this design (as recorded in the sidecar).
    check : bool
        Check against the sidecar (default). ``False`` reads a plain CSV of
        the same format (uniform time grid still required).

    Returns
    -------
    t : ndarray
        Start times of the samples (s).
    u : ndarray
        Samples (N m).
    T : float
        Hold time (s); for a single row without sidecar, ``nan``.

    Raises
    ------
    ParameterError
        If the file is missing, truncated or changed (sidecar hash and row
        count), lacks the header, holds a row that is not two finite numbers,
        is not uniform in time, lies outside the recorded input bounds, or is
        of another design than ``design``.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"profile file {str(path)!r} not found")
    data, side_text, side = _read_pair(p) if check else (p.read_bytes(), None, None)
    arr = _parse(p, data)
    t = arr[:, 0]
    T = float("nan")
    if check:
        meta = _read_sidecar(p, side, side_text)
        _check_against(p, arr, meta, data, design)
        T = float(meta["T_s"])
        if len(t) > 1 and not math.isclose(float(t[1] - t[0]), T, rel_tol=1e-6, abs_tol=1e-12):
            raise ParameterError(f"profile {p.name}: its time grid steps {float(t[1] - t[0])!r} s, its sidecar "
                                 f"says T_s = {T!r} s")
    elif design is not None:
        raise ParameterError("design can only be checked with check=True (it is recorded in the sidecar)")
    if len(t) > 1:
        T_grid = float(t[1] - t[0])
        if not np.allclose(t, T_grid * np.arange(len(t)), rtol=0, atol=1e-9 + 1e-9 * abs(T_grid) * len(t)):
            raise ParameterError(f"profile {p.name} is not uniform in time (t_s must be 0, T, 2T, ...)")
        T = T_grid if math.isnan(T) else T
    return t, arr[:, 1], T
