"""Suite-wide check: the test run must not leave processes behind.

At the end of the session every process started by this pytest process (its
descendants: kernels of nbval, meshcat servers, JupyterLab, browsers) must be
gone. Leftovers are listed and the session fails.
"""
import os
import time
from pathlib import Path


def _children(pid: int) -> list[tuple[int, str]]:
    """Descendants of ``pid`` from /proc (Linux); empty elsewhere."""
    procs = {}
    for d in Path("/proc").glob("[0-9]*"):
        try:
            stat = (d / "stat").read_text()
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
            state = stat.rsplit(")", 1)[1].split()[0]
        except (OSError, ValueError, IndexError):
            continue
        if state != "Z":
            procs[int(d.name)] = (ppid, cmd)
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c, (pp, cmd) in procs.items():
            if pp == p:
                out.append((c, cmd))
                todo.append(c)
    return out


def pytest_sessionfinish(session, exitstatus):
    if not Path("/proc/self").exists():
        return
    deadline = time.time() + 10  # kernels need a moment to exit after shutdown
    left = _children(os.getpid())
    while left and time.time() < deadline:
        time.sleep(0.25)
        left = _children(os.getpid())
    if left:
        print("\nprocesses left behind by the test run:")
        for pid, cmd in left:
            print(f"  {pid}: {cmd[:160]}")
        session.exitstatus = 1
