"""Which OpenBLAS kernel numpy runs, and which other kernels this CPU can run (for tests/meta/test_blas_kernels.py).

numpy's and scipy's wheels ship OpenBLAS built with DYNAMIC_ARCH: it picks its
kernels by CPU at import, and the environment variable ``OPENBLAS_CORETYPE``
forces another set, which emulates another machine's arithmetic (summation
order, fused multiply-adds, blocking) on this one. ``OPENBLAS_NUM_THREADS``
sets the number of BLAS threads.

Run as a script, it prints the kernel in use: ``python tests/blas_kernels.py``.
"""
from __future__ import annotations

import ctypes
import os
import re
import subprocess
import sys

#: Kernels tried as "other machines", in order of preference (each needs the CPU flag named; "pni" is SSE3).
CANDIDATES = (("Prescott", "pni"), ("Haswell", "avx2"), ("Sandybridge", "avx"), ("Nehalem", "sse4_2"))


def corename() -> str:
    """Name of the kernel set numpy's OpenBLAS runs in this process (``"unknown"`` if it cannot be read)."""
    __import__("numpy")                   # loads OpenBLAS
    try:
        maps = open("/proc/self/maps", encoding="utf-8").read()
    except OSError:
        return "unknown"
    for lib in sorted(set(re.findall(r"(\S*openblas\S*\.so\S*)", maps))):
        handle = ctypes.CDLL(lib)
        for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename64_",
                     "openblas_get_corename"):
            fn = getattr(handle, name, None)
            if fn is not None:
                fn.restype = ctypes.c_char_p
                return fn().decode()
    return "unknown"


def _cpu_flags() -> set:
    try:
        text = open("/proc/cpuinfo", encoding="utf-8").read()
    except OSError:
        return set()
    m = re.search(r"^flags\s*:(.*)$", text, re.M)
    return set(m.group(1).split()) if m else set()


def _probe(env: dict) -> str | None:
    """The kernel a fresh interpreter runs under ``env`` (None if it crashes, e.g. an unsupported instruction)."""
    code = ("import numpy as np; a = np.arange(400.0).reshape(20, 20); np.linalg.solve(a @ a.T + np.eye(20), a); "
            f"import sys; sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r}); "
            "import blas_kernels; print(blas_kernels.corename())")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    return r.stdout.strip() if r.returncode == 0 else None


def other_kernels(n: int = 2) -> tuple[str, list[tuple[str, str]]]:
    """This machine's kernel and ``n`` other kernels it can run, each as ``(OPENBLAS_CORETYPE, reported name)``.

    A candidate counts if the CPU has its feature, a probe runs under it, and the
    kernel it reports differs from this machine's and from those chosen before.
    """
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
    native = _probe(env) or "unknown"
    flags, chosen, seen = _cpu_flags(), [], {native}
    for name, flag in CANDIDATES:
        if len(chosen) == n:
            break
        if flag not in flags:
            continue
        got = _probe(dict(env, OPENBLAS_CORETYPE=name))
        if got and got not in seen and got != "unknown":
            chosen.append((name, got))
            seen.add(got)
    return native, chosen


if __name__ == "__main__":
    print(corename())
