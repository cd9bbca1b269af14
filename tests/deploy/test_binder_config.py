"""The repo2docker configuration (Binder, JupyterHub images) takes its pins from environment.txt."""
from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _pins(path: Path) -> dict[str, str]:
    """``{name: version}`` of the ``name==version`` lines of a requirements file, following ``-r``."""
    out = {}
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith(("-r ", "--requirement ")):
            out.update(_pins((path.parent / line.split(None, 1)[1]).resolve()))
            continue
        m = re.fullmatch(r"([A-Za-z0-9_.\-]+)==([A-Za-z0-9_.\-]+)", line)
        assert m, f"{path.name}: not a pinned requirement: {line!r}"
        out[m.group(1).lower()] = m.group(2)
    return out


def test_binder_requirements_are_the_pins_of_environment_txt():
    binder = _pins(ROOT / "binder" / "requirements.txt")
    env = _pins(ROOT / "environment.txt")
    assert binder == env and len(env) > 10
    # the runtime dependencies of the package are all pinned there
    deps = re.findall(r'^\s*"([A-Za-z0-9_.\-]+)', (ROOT / "pyproject.toml").read_text().split("dependencies = [")[1]
                      .split("]")[0], re.M)
    assert {d.lower() for d in deps} <= set(env), set(d.lower() for d in deps) - set(env)


def test_runtime_and_postbuild():
    runtime = (ROOT / "binder" / "runtime.txt").read_text().strip()
    assert runtime == "python-3.11"
    assert 'requires-python = ">=3.11"' in (ROOT / "pyproject.toml").read_text()
    post = ROOT / "binder" / "postBuild"
    text = post.read_text()
    assert post.stat().st_mode & 0o111, "postBuild must be executable"
    assert "pip install --no-deps ." in text and "jupyter/overrides.json" in text
    overrides = json.loads((ROOT / "jupyter" / "overrides.json").read_text())
    assert overrides["@jupyterlab/apputils-extension:notification"]["fetchNews"] == "false"
