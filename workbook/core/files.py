"""Atomic file output: nothing the workbook writes is ever left half-written.

Every file is written to a temporary file in the target folder and renamed into
place (``os.replace``, atomic on POSIX and Windows within one file system). The
guarantees, for every writer of the package (profiles and their sidecars,
figures, clips, the book, the reproduce JSON, the course kit):

* **All or nothing.** If the write fails (full disk, Ctrl-C, an exception in
  the writer), the temporary file is removed and an existing file of that name
  is left untouched.
* **No temporary file left after a kill.** A ``SIGKILL`` cannot run any clean-up,
  so temporary files are recognisable: ``.<name>.<pid>.<random>.wbtmp<suffix>``.
  The next write into that folder (by any process of the workbook) removes
  those whose process ``<pid>`` is no longer alive (POSIX; on other systems
  they are left and can be deleted by hand). ``O_TMPFILE`` is not used: the
  figure writers need a path they can open by name. (A writer in another PID
  namespace, e.g. another container sharing the folder, looks dead: its
  temporary may be removed, and its write then fails without touching the
  target.)
* **Ordinary permissions.** A new file gets ``0o666 & ~umask`` (``0644`` under
  the usual umask ``022``), as a file made by ``open()``; a replaced file keeps
  its mode.
* **Never through a link, never onto something that is not a file.** A target
  that is a symbolic link is refused (the workbook neither writes through a link
  to a file elsewhere nor replaces the link); a folder, a FIFO, a device or a
  socket is refused; so is a read-only file.
* **Checked before the work.** :func:`check_output_path` (a file) and
  :func:`check_output_dir` (a folder) check a target, and that its folder is
  writable, before a long computation starts; the command line calls them first.
* **Pairs published together.** :func:`atomic_paths` writes several files and
  renames them under an exclusive lock of their folder (``flock``; POSIX), and
  :func:`folder_lock` lets a reader hold the shared lock while it reads them:
  two concurrent writers of the same pair (a profile and its sidecar) never
  leave one's file with the other's.
"""
from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
import tempfile
import threading
from pathlib import Path

from .errors import ParameterError, ParameterTypeError

__all__ = ["atomic_path", "atomic_paths", "atomic_write", "check_output_path", "check_output_paths",
           "check_output_dir", "folder_lock",
           "new_file_mode", "current_umask", "remove_stale_temporaries", "TEMP_TAG"]

#: The tag of every temporary file of the workbook: ``.<name>.<pid>.<random>.wbtmp<suffix>``.
TEMP_TAG = ".wbtmp"
_TEMP_RE = re.compile(r"^\..*\.(\d+)\.[A-Za-z0-9_]{8}\.wbtmp(\.[^/]*)?$")
_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process's umask, read without changing it where the system allows (``/proc/self/status``).

    Returns
    -------
    int
        The umask (e.g. ``0o022``).
    """
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    with _UMASK_LOCK:                    # fallback: set and restore (other threads may see 0o022 briefly)
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def new_file_mode() -> int:
    """The mode ``open()`` would give a new file.

    Returns
    -------
    int
        ``0o666 & ~umask`` (e.g. ``0o644`` under umask 022).
    """
    return 0o666 & ~current_umask()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:                      # e.g. EPERM: it exists, owned by someone else
        return True
    return True


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete the workbook's temporary files in ``folder`` whose writing process is dead.

    Parameters
    ----------
    folder : str or Path
        The folder to clean (not recursive).

    Returns
    -------
    list of Path
        The files removed (none on systems other than POSIX).
    """
    removed = []
    if os.name != "posix":               # os.kill(pid, 0) would not be a harmless probe there
        return removed
    with contextlib.suppress(OSError):
        with os.scandir(folder) as it:
            for entry in it:
                m = _TEMP_RE.match(entry.name)
                if not m or int(m.group(1)) == os.getpid() or _alive(int(m.group(1))):
                    continue
                with contextlib.suppress(OSError):
                    if entry.is_file(follow_symlinks=False):
                        os.unlink(entry.path)
                        removed.append(Path(entry.path))
    return removed


def _clean_once(folder: Path) -> None:
    remove_stale_temporaries(folder)      # one scandir: cheap next to writing a file


def _target(path, option: str | None = None) -> Path:
    """``path`` as a Path, refused (with the reason) unless a regular file may be created or replaced there."""
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(f"path must be a str or Path, got {type(path).__name__}")
    target = Path(path)
    name = f"{option} {str(path)!r}" if option else repr(str(target))
    if not target.name or target.name in (".", ".."):
        raise ParameterError(f"{name} is not a file name")
    folder = target.parent
    if not folder.is_dir():
        raise ParameterError(f"folder {str(folder)!r} of {name} does not exist")
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise ParameterError(f"{name} cannot be inspected: {exc.strerror}") from None
    if stat.S_ISLNK(st.st_mode):
        raise ParameterError(f"{name} is a symbolic link (to {os.readlink(target)!r}); the workbook neither "
                             "writes through a link nor replaces it: remove the link or give another name")
    if stat.S_ISDIR(st.st_mode):
        raise ParameterError(f"{name} is a folder; give a file name")
    if not stat.S_ISREG(st.st_mode):
        raise ParameterError(f"{name} is not a regular file (a FIFO, a device or a socket); give a file name")
    if not os.access(target, os.W_OK):
        raise ParameterError(f"{name} is read-only; it is not replaced")
    return target


def _probe(folder: Path, label: str) -> None:
    probe = folder / f".workbook-write-test.{os.getpid()}.{secrets.token_hex(4)}{TEMP_TAG}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        with contextlib.suppress(OSError):
            probe.unlink()
        raise ParameterError(f"{label} is not writable: {exc.strerror}") from None


def check_output_path(path, option: str | None = None) -> Path:
    """Check, before any work, that a file can be written at ``path`` by :func:`atomic_path`.

    Parameters
    ----------
    path : str or Path
        The file to create or replace.
    option : str, optional
        The command-line option that named it (for the message, e.g. ``"--out"``).

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        If its folder does not exist or is not writable, or ``path`` is a
        folder, a symbolic link, a FIFO, a device, a socket or a read-only file.
    """
    target = _target(path, option)
    _clean_once(target.parent)
    _probe(target.parent, f"{option} {str(path)!r}" if option else f"folder of {str(path)!r}")
    return target


def check_output_paths(paths, option: str | None = None) -> list[Path]:
    """:func:`check_output_path` for many files (one writability probe per folder).

    Parameters
    ----------
    paths : iterable of str or Path
        The files to create or replace.
    option : str, optional
        The command-line option that named their folder (for the message).

    Returns
    -------
    list of Path
    """
    targets = [_target(p, option) for p in paths]
    for folder in dict.fromkeys(t.parent for t in targets):
        _clean_once(folder)
        _probe(folder, f"{option} {str(folder)!r}" if option else f"folder {str(folder)!r}")
    return targets


def check_output_dir(path, option: str | None = None, create: bool = True) -> Path:
    """Check, before any work, that files can be written into the folder ``path`` (made if missing).

    Parameters
    ----------
    path : str or Path
        The output folder.
    option : str, optional
        The command-line option that named it (for the message).
    create : bool
        Create the folder (and its parents) if missing.

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        If ``path`` exists and is not a folder, or the folder cannot be made or written.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(f"path must be a str or Path, got {type(path).__name__}")
    p = Path(path)
    label = f"{option} {str(path)!r}" if option else repr(str(path))
    if p.exists() and not p.is_dir():
        raise ParameterError(f"{label} is an existing file; give a folder")
    if create:
        try:
            p.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParameterError(f"{label} cannot be made: {exc.strerror}") from None
    elif not p.is_dir():
        raise ParameterError(f"{label} does not exist")
    _clean_once(p)
    _probe(p, label)
    return p


def _fsync(path, directory: bool = False) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _temporary(target: Path, suffix: str | None) -> Path:
    suffix = target.suffix if suffix is None else suffix
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:100]}.{os.getpid()}.", suffix=TEMP_TAG + suffix,
                                   dir=target.parent)
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(target)) from None    # name the target, not the temporary
    os.close(fd)
    return Path(tmp)


def _publish(tmp: Path, target: Path) -> None:
    """Give ``tmp`` the mode of the file it replaces (or a new file's) and rename it to ``target``."""
    try:
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            mode = new_file_mode()
        os.chmod(tmp, mode)
        _fsync(tmp)
        os.replace(tmp, target)
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(target)) from None


@contextlib.contextmanager
def folder_lock(folder, shared: bool = False):
    """Hold the folder's ``flock`` (exclusive, or shared for a reader) for the block.

    Without ``fcntl`` (not POSIX), on a file system that refuses ``flock`` or for a folder that
    cannot be opened for reading, the block runs without a lock.

    Parameters
    ----------
    folder : str or Path
        The folder.
    shared : bool
        A shared (reader's) lock instead of an exclusive one.

    Yields
    ------
    None
    """
    try:
        import fcntl
    except ImportError:                  # pragma: no cover - not POSIX
        yield
        return
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:                      # a folder we may write but not read: no lock
        yield
        return
    try:
        with contextlib.suppress(OSError):       # a file system without flock (ENOLCK): no lock
            fcntl.flock(fd, fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)                     # releases the lock


@contextlib.contextmanager
def atomic_paths(*paths, suffixes=None):
    """Temporary paths next to each of ``paths``; all renamed into place together when the block succeeds.

    The renames happen in the order of ``paths`` while the folder's exclusive
    :func:`folder_lock` is held, so a reader holding the shared lock sees all
    old or all new files. All ``paths`` must be in one folder.

    Parameters
    ----------
    *paths : str or Path
        The files to create or replace (see :func:`atomic_path` for what is refused).
    suffixes : sequence of str, optional
        Suffix of each temporary file (default: that of its target).

    Yields
    ------
    list of Path
        Where to write, one per target. On any exception they are all deleted
        and the existing files are left as they were.
    """
    targets = [_target(p) for p in paths]
    folders = {os.path.abspath(t.parent) for t in targets}
    if len(folders) != 1:
        raise ParameterError(f"files published together must share a folder, got {sorted(folders)}")
    if len({t.name for t in targets}) != len(targets):
        raise ParameterError(f"files published together must differ, got {[str(t) for t in targets]}")
    _clean_once(targets[0].parent)
    suffixes = [None] * len(targets) if suffixes is None else list(suffixes)
    tmps: list[Path] = []
    try:
        for t, s in zip(targets, suffixes):
            tmps.append(_temporary(t, s))
        yield list(tmps)
        with folder_lock(targets[0].parent):
            for t in targets:            # the world may have changed while the block ran
                _target(t)
            for tmp, t in zip(tmps, targets):
                _publish(tmp, t)
        _fsync(targets[0].parent, directory=True)
    except BaseException:
        for tmp in tmps:
            with contextlib.suppress(OSError):
                tmp.unlink()
        raise


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """A temporary path next to ``path``; renamed to ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or Path
        The file to create or replace. Its folder must exist; it must not be a
        folder, a symbolic link, a FIFO, a device, a socket or a read-only file.
    suffix : str, optional
        Suffix of the temporary file (default: that of ``path``, so that writers
        that infer the format from the name, such as ``savefig``, still work).

    Yields
    ------
    Path
        Where to write. On any exception (including ``KeyboardInterrupt``) it is
        deleted and the exception propagates. On success the file gets the mode
        of the file it replaces, or ``0o666 & ~umask``.
    """
    with atomic_paths(path, suffixes=[suffix]) as (tmp,):
        yield tmp


def atomic_write(path, data) -> Path:
    """Write ``data`` (str as UTF-8, or bytes) to ``path`` atomically.

    Parameters
    ----------
    path : str or Path
        Target file; its folder must exist (see :func:`atomic_path`).
    data : str or bytes
        Content.

    Returns
    -------
    Path
        The written file.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if not isinstance(data, (bytes, bytearray)):
        raise ParameterTypeError(f"data must be str or bytes, got {type(data).__name__}")
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)
