"""Right on every machine: the numerics under other OpenBLAS kernels and BLAS thread counts.

numpy's and scipy's OpenBLAS choose their kernels by CPU; ``OPENBLAS_CORETYPE``
forces another machine's (see ``tests/blas_kernels.py``). In subprocesses, this
file runs

* the reproduce report under this machine's kernel and two others, each with one
  and with two BLAS threads, and compares every report with this machine's
  default key by key within each key's precision
  (``python -m workbook reproduce --compare``);
* the numerical unit tests and the notebooks that compute, under nbval with the
  suite's cell checks: under the first other kernel with one BLAS thread, under
  the second with two.

Each subprocess reports the kernel it ran, and the test checks it is the one
asked for (a forced kernel the CPU cannot run would crash, and one OpenBLAS
does not know would silently fall back). On a CPU with fewer than two other
usable kernels (not x86-64, or not Linux) the file is skipped with the reason.
Deselect it with ``-m "not kernels"`` for a quick loop.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from blas_kernels import other_kernels

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.kernels

#: The unit tests whose results are numbers computed with BLAS/LAPACK (simulators, LPs, fits, studies).
NUMERIC_TESTS = ("unit/core/test_core.py", "unit/partI/test_partI_impulse.py", "unit/partI/test_partI_extra.py",
                 "unit/partI/test_linear_axis.py", "unit/partII/test_partII_lp.py", "unit/partII/test_partII_sim.py",
                 "unit/partII/test_partII_margin.py", "unit/partII/test_partII_regressions.py",
                 "unit/partII/test_partII_testbed.py", "unit/teaching/test_reproduce.py")
#: The notebooks that compute (simulations, LPs, studies), run under nbval.
COMPUTING_NOTEBOOKS = ("03", "04", "06", "07", "10", "11", "14", "15", "16")


@pytest.fixture(scope="module")
def kernels():
    native, others = other_kernels(2)
    if len(others) < 2:
        pytest.skip(f"this CPU offers {len(others)} OpenBLAS kernel(s) besides its own ({native}); two are needed")
    return native, others


def _lower_priority():
    """Run the repeated numerics at a lower priority (nice 10): the tests running beside them (the hub,
    the browser) have time limits, these runs have none that matter."""
    os.nice(10)


def _env(coretype: str | None, threads: int) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "PYTEST_XDIST_WORKER")}
    if coretype:
        env["OPENBLAS_CORETYPE"] = coretype
    env.update(OPENBLAS_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads), PYTHONHASHSEED="0")
    return env


def _reproduce(path: Path, coretype: str | None, threads: int) -> str:
    """Write the reproduce report under a kernel; return the kernel the process reported."""
    code = ("import sys; sys.path.insert(0, 'tests'); import blas_kernels; "
            "from workbook.teaching.cli import main; print('BLAS kernel:', blas_kernels.corename()); "
            f"sys.exit(main(['reproduce', '--json', {str(path)!r}]))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=_env(coretype, threads), capture_output=True,
                       text=True, timeout=900, preexec_fn=_lower_priority)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout.split("BLAS kernel:", 1)[1].split()[0]


def test_reproduce_reports_agree_across_kernels_and_threads(kernels, tmp_path):
    from workbook.teaching.reproduce import compare, read_json
    native, others = kernels
    base = tmp_path / "native-2.json"
    assert _reproduce(base, None, 2) == native
    reference = read_json(base)
    runs = [(None, native, 1)] + [(c, name, t) for c, name in others for t in (1, 2)]
    problems, spread = {}, {}
    for coretype, name, threads in runs:
        out = tmp_path / f"{name}-{threads}.json"
        assert _reproduce(out, coretype, threads) == name, f"OPENBLAS_CORETYPE={coretype} was not applied"
        records = read_json(out)
        problems[f"{name}, {threads} thread(s)"] = compare(reference, records)
        for a, b in zip(reference, records):
            rel = abs(a.ours - b.ours) / max(abs(a.ours), abs(b.ours), 1e-300)
            spread[a.key] = max(spread.get(a.key, 0.0), rel)
    # the largest difference of each key from this machine's default, for the record (pytest -s shows it)
    print(json.dumps({k: f"{v:.1e}" for k, v in sorted(spread.items(), key=lambda kv: -kv[1])}, indent=1))
    assert not any(problems.values()), problems


@pytest.mark.parametrize("which, threads", [(0, 1), (1, 2)])
def test_numerical_tests_and_notebooks_under_another_kernel(kernels, which, threads):
    """The numerical unit tests and the computing notebooks pass under another machine's kernel."""
    native, others = kernels
    coretype, name = others[which]
    notebooks = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "notebooks").glob("*.ipynb")
                       if p.name[:2] in COMPUTING_NOTEBOOKS)
    assert len(notebooks) == len(COMPUTING_NOTEBOOKS)
    env = _env(coretype, threads)
    env.pop("MPLBACKEND", None)                  # the notebooks run with the inline backend, as in JupyterLab
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", "--nbval-lax",
           "--nbval-current-env", "-m", "not kernels", *[f"tests/{t}" for t in NUMERIC_TESTS], *notebooks]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3000,
                       preexec_fn=_lower_priority)
    tail = "\n".join(r.stdout.splitlines()[-25:])
    assert f"BLAS kernel: {name}" in r.stdout, f"OPENBLAS_CORETYPE={coretype} was not applied:\n{tail}"
    assert r.returncode == 0, f"under OPENBLAS_CORETYPE={coretype}, {threads} thread(s):\n{tail}\n{r.stderr[-2000:]}"
