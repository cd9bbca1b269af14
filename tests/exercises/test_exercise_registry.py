"""Graders live in the teaching layer only: the science layers and the ``lp`` command register none.

In a fresh interpreter, importing :mod:`workbook.partI` and :mod:`workbook.partII`
and running ``python -m workbook lp`` leave the registry module
(``workbook.teaching.exercises.grading``) unimported; importing
:mod:`workbook.teaching.exercises` registers every exercise, exactly the ids of
the notebooks (the list below, as before the graders moved into the sub-package).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

#: Every exercise id of the notebooks.
IDS = ["1.1", "1.2", "1.3", "1.4", "2.1", "2.2", "2.3", "2.4", "3.1", "3.2", "3.3", "3.4", "3.5", "4.1", "4.2",
       "4.3", "5.1", "5.2", "5.3", "5.4", "6.1", "6.2", "6.3", "7.1", "7.2", "7.3", "8.1", "8.2", "8.3", "8.4",
       "9.1", "9.2", "9.3", "9.4", "10.1", "10.2", "10.3", "10.4", "10.5", "11.1", "11.2", "11.3", "11.4", "11.5",
       "12.1", "12.2", "12.3", "12.4", "13.1", "13.2", "13.3", "13.4", "14.1", "14.2", "14.3", "15.1", "15.2",
       "15.3", "16.1", "16.2", "16.3"]

_REPORT = textwrap.dedent("""
    import json, sys
    print(json.dumps(sorted(m for m in sys.modules if m.startswith("workbook.teaching"))))
""")


def _run(code: str) -> list[str]:
    """Run ``code`` and then :data:`_REPORT` in a fresh interpreter; the workbook.teaching modules it loaded."""
    r = subprocess.run([sys.executable, "-c", code + _REPORT], capture_output=True, text=True, timeout=600,
                       env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_science_layers_register_no_exercise():
    loaded = _run("import workbook.partI, workbook.partII\n")
    assert loaded == [], loaded


@pytest.mark.slow
def test_the_lp_command_registers_no_exercise(tmp_path):
    out = tmp_path / "p.csv"
    loaded = _run(textwrap.dedent(f"""
        import runpy, sys
        sys.argv = ["workbook", "lp", "--T", "0.005", "--out", {str(out)!r}]     # python -m workbook lp ...
        try:
            runpy.run_module("workbook", run_name="__main__", alter_sys=True)
        except SystemExit as exc:
            assert exc.code in (0, None), exc.code
    """))
    assert out.is_file() and out.stat().st_size > 0
    assert not [m for m in loaded if m.startswith("workbook.teaching.exercises")], loaded


@pytest.mark.slow
def test_importing_the_exercises_registers_every_one():
    r = subprocess.run([sys.executable, "-c", textwrap.dedent("""
        import json
        import workbook.teaching.exercises
        from workbook.teaching.exercises.grading import EXERCISES
        print(json.dumps(sorted(EXERCISES)))
    """)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout.strip().splitlines()[-1]) == sorted(IDS)


def test_every_checker_is_defined_in_the_exercises_package():
    from workbook.teaching.exercises import load_checkers
    registry = load_checkers()
    assert sorted(registry) == sorted(IDS)
    outside = {i: e.checker.__module__ for i, e in registry.items()
               if not e.checker.__module__.startswith("workbook.teaching.exercises.")}
    assert not outside, outside

