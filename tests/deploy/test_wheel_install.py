"""A non-editable install works: build the wheel, install it into a fresh virtual environment,
load every parameter set and run one small simulation from a folder outside the checkout.

The fresh environment gets the wheel itself with ``--no-deps``; its third-party
dependencies are made visible from the test's own environment through a ``.pth``
line (so the test takes seconds, not a full download). That line adds the
dependencies' folder to ``sys.path`` only: the editable install of the checkout
lives in a ``.pth`` file *inside* that folder, which Python does not process for a
path added this way, so ``import workbook`` can only find the installed wheel
(asserted below).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import json, sys
import workbook
from workbook.core import DATASETS, load_parameters
from workbook.partI import DampedMass, ImpulseLaw, numerical_example, load_linear_axis, simulate_ideal
from workbook.partII import load_two_mass, simulate_stickslip
assert "site-packages" in workbook.__file__, workbook.__file__
out = {"file": workbook.__file__, "sets": {}}
for name in DATASETS:
    ps = load_parameters(name)
    assert ps.quantities, name
    for key, q in ps.quantities.items():
        assert q.unit and q.provenance, (name, key)
    out["sets"][name] = len(ps.quantities)
ex = numerical_example()
load_linear_axis()
p = load_two_mass()
r = simulate_ideal(DampedMass(10.0), ImpulseLaw(0.7, 20.0), [-0.3, 2.0], 1.0)
s = simulate_stickslip(p.plant(), [p.Umax] * 20 + [0.0] * 20, p.T)
out["impulses"] = r.n_events
out["theta1"] = float(s.final_state[0])
print(json.dumps(out))
"""


def test_wheel_installs_and_runs_outside_the_checkout(tmp_path):
    dist = tmp_path / "dist"
    b = subprocess.run([sys.executable, "-m", "build", "--wheel", "--outdir", str(dist), str(ROOT)],
                       capture_output=True, text=True, timeout=300)
    assert b.returncode == 0, b.stdout[-3000:] + b.stderr[-3000:]
    wheel = next(dist.glob("workbook-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    for stem in ("partI_numerical_example", "linear_axis", "two_mass"):
        assert f"workbook/data/{stem}.json" in names, names
    # no model solution in the student's package: no course kit file, no line that assigns an answer
    assert not [n for n in names if n.startswith("course/") or n.endswith("solutions.toml")], names
    with zipfile.ZipFile(wheel) as zf:
        assigning = [n for n in names if n.endswith(".py")
                     and re.search(r"^\s*answer_\d+_\d+\s*=\s*(?!None)", zf.read(n).decode(), re.M)]
    assert not assigning, f"model-solution code in the wheel: {assigning}"
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / ("Scripts" if os.name == "nt" else "bin") / "python"
    site = Path(subprocess.check_output([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                        text=True).strip())
    (site / "deps_of_the_test_environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    i = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                       capture_output=True, text=True, timeout=300)
    assert i.returncode == 0, i.stdout + i.stderr
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    r = subprocess.run([str(py), "-c", SCRIPT], cwd=outside, capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    import json
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert Path(out["file"]).resolve().is_relative_to(env_dir.resolve())
    source = {f.stem: sum(isinstance(v, dict) and "value" in v for v in json.loads(f.read_text()).values())
              for f in (ROOT / "workbook" / "data").glob("*.json")}
    assert out["sets"] == source          # every parameter of the checkout's files arrived
    assert out["impulses"] >= 1 and out["theta1"] > 0
