"""The package's shape, checked from its source: layers, no import cycles, module size, complexity, lint.

The layers (README, "Architecture") and what each may import:

=============  =========================================
layer          may import
=============  =========================================
core           core
partI          core, partI
partII         core, partII
lab            core, partI, partII, lab
viz            core, partI, partII, lab, viz
teaching       everything
=============  =========================================

Imports inside functions count as well (a lazy import is still a dependency).
The one allowed exception is the plot hand-off of ``TimeResponse.plot``
(core -> viz.figures.response, in the style of python-control's ``TimeResponseData.plot``).
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "workbook"
ALLOWED = {"core": {"core"}, "partI": {"core", "partI"}, "partII": {"core", "partII"},
           "lab": {"core", "partI", "partII", "lab"},
           "viz": {"core", "partI", "partII", "lab", "viz"},
           "teaching": {"core", "partI", "partII", "lab", "viz", "teaching"},
           "": {"core", "partI", "partII", "lab", "viz", "teaching", ""}}
#: (importing module, imported module): allowed upward edges, with the reason.
EXCEPTIONS = {("workbook.core.result", "workbook.viz.figures.response"):
              "TimeResponse.plot hands off to the plot module (lazy import inside the method)"}
MAX_LINES = 400          # lines of code, docstrings and comments not counted
MAX_COMPLEXITY = 20


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = p.relative_to(PKG.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def _is_package(name: str, mods: dict) -> bool:
    return mods[name].name == "__init__.py"


def _imports(name: str, path: Path, mods: dict) -> set[str]:
    """Workbook modules imported anywhere in ``path`` (resolved to module names)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    base = name.split(".") if _is_package(name, mods) else name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "workbook":
                    found.add(a.name if a.name in mods else a.name.rsplit(".", 1)[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                target = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "workbook":
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                found.add(sub if sub in mods else target)
    found |= _lazy_face_imports(tree, base)
    found.discard(name)
    return {m for m in found if m in mods}


def _lazy_face_imports(tree: ast.Module, base: list[str]) -> set[str]:
    """Modules a lazy package face imports on first use: the keys of its ``_EXPORTS`` table (relative
    module names) and the names of its ``_SUBMODULES`` (see ``workbook/partII/__init__.py``)."""
    found = set()
    for node in tree.body:
        target = node.targets[0].id if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name) else ""
        if target == "_EXPORTS" and isinstance(node.value, ast.Dict):
            relative = [k.value for k in node.value.keys if isinstance(k, ast.Constant)]
        elif target == "_SUBMODULES":
            relative = ["." + c.value for c in ast.walk(node.value)
                        if isinstance(c, ast.Constant) and isinstance(c.value, str)]
        else:
            continue
        for rel in relative:
            level = len(rel) - len(rel.lstrip("."))
            found.add(".".join(base[:len(base) - level + 1] + [rel.lstrip(".")]))
    return found


def _layer(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else ""


@pytest.fixture(scope="module")
def graph():
    mods = _modules()
    return {n: _imports(n, p, mods) for n, p in mods.items()}


def test_layers_point_one_way(graph):
    bad = []
    for src, targets in graph.items():
        for dst in targets:
            if (src, dst) in EXCEPTIONS:
                continue
            if _layer(dst) not in ALLOWED[_layer(src)]:
                bad.append(f"{src} -> {dst}")
    assert not bad, "imports against the layer order:\n  " + "\n  ".join(bad)


def test_no_part_imports_the_other(graph):
    bad = [f"{s} -> {d}" for s, ts in graph.items() for d in ts
           if {_layer(s), _layer(d)} == {"partI", "partII"}]
    assert not bad, bad


def test_no_import_cycles(graph):
    """Tarjan's strongly connected components over every import edge (lazy ones included)."""
    edges = {s: {d for d in ts if (s, d) not in EXCEPTIONS} for s, ts in graph.items()}
    index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(sorted(comp))

    sys.setrecursionlimit(max(1000, 10 * len(edges)))
    for v in edges:
        if v not in index:
            visit(v)
    assert not sccs, f"import cycles: {sccs}"


def test_graph_sees_known_edges(graph):
    """The parser resolves relative imports (guards against a test that checks nothing)."""
    assert "workbook.core.validate" in graph["workbook.partII.params"]
    assert "workbook.partII" in graph["workbook.viz.figures.figs_partII"] or any(
        d.startswith("workbook.partII.") for d in graph["workbook.viz.figures.figs_partII"])
    assert "workbook.teaching.cli" in graph["workbook.__main__"]
    assert {"workbook.partII.lp.search", "workbook.partII.exact"} <= graph["workbook.partII"]   # a lazy face


def code_lines(source: str) -> int:
    """Lines of code: not blank, not a comment, not inside a docstring (module, class or function)."""
    tree = ast.parse(source)
    doc = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                    and isinstance(first.value.value, str):
                doc.update(range(first.lineno, first.end_lineno + 1))
    return sum(1 for i, ln in enumerate(source.splitlines(), 1)
               if i not in doc and ln.strip() and not ln.strip().startswith("#"))


def test_code_lines_counts_code_only():
    src = '''"""Module doc,
two lines."""
import math  # a comment after code counts


def f(x):
    """Doc."""
    # a comment
    return math.sqrt(x)
'''
    assert code_lines(src) == 3


def test_modules_are_short():
    """One concept per module; about 400 lines of code (docstrings and comments not counted) is the limit."""
    long = {str(p.relative_to(PKG.parent)): n for p in PKG.rglob("*.py")
            if (n := code_lines(p.read_text(encoding="utf-8"))) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines of code: {long}"


def test_no_function_above_complexity_20():
    from radon.complexity import cc_visit
    bad = []
    for p in PKG.rglob("*.py"):
        for block in cc_visit(p.read_text(encoding="utf-8")):
            items = [block] + list(getattr(block, "methods", []))
            for b in items:
                if b.complexity > MAX_COMPLEXITY:
                    bad.append(f"{p.relative_to(PKG.parent)}:{b.lineno} {b.name} ({b.complexity})")
    assert not bad, "functions above cyclomatic complexity 20:\n  " + "\n  ".join(bad)


def test_no_reexport_shims():
    """One import path per public object: a module (not a package face) lists in ``__all__`` only what it defines.

    A name imported from another workbook module and listed in ``__all__`` is a re-export shim (a second
    path); the sub-package ``__init__`` faces are the one allowed exception.
    """
    bad = []
    for p in sorted(PKG.rglob("*.py")):
        if p.name == "__init__.py":
            continue
        tree = ast.parse(p.read_text(encoding="utf-8"))
        imported, listed = set(), []
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("workbook")):
                imported |= {a.asname or a.name for a in node.names}
            elif isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
                listed = list(ast.literal_eval(node.value))
        bad += [f"{p.relative_to(PKG.parent)}: {name}" for name in listed if name in imported]
    assert not bad, "re-exported from another module (import it from its home instead):\n  " + "\n  ".join(bad)


def test_pyflakes_clean():
    r = subprocess.run([sys.executable, "-m", "pyflakes", str(PKG), str(PKG.parent / "tests")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and not r.stdout.strip(), r.stdout + r.stderr


def test_no_dead_code(tmp_path):
    """vulture over the package, with the notebooks' code and the tests as users of it.

    Names that are used in ways vulture cannot see (Jupyter display hooks, fields of
    result objects meant for readers) are listed with their reason in
    ``tests/vulture_allowlist.py``.
    """
    import json
    nb_dir = PKG.parent / "notebooks"
    for nb in nb_dir.glob("*.ipynb"):
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        code = "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        code = "\n".join(ln[:len(ln) - len(ln.lstrip())] + "pass" if ln.lstrip().startswith(("%", "!")) else ln
                         for ln in code.splitlines())      # a magic becomes `pass` (it may be an if's body)
        (tmp_path / f"nb_{nb.stem}.py").write_text(code, encoding="utf-8")
    tests = PKG.parent / "tests"
    r = subprocess.run([sys.executable, "-m", "vulture", str(PKG), str(tests), str(tmp_path),
                        "--min-confidence", "60", "--ignore-decorators", "@exercise,@register"],
                       capture_output=True, text=True, cwd=PKG.parent)
    assert "invalid syntax" not in r.stdout + r.stderr, r.stdout + r.stderr
    ours = [ln for ln in r.stdout.splitlines() if ln.startswith(("workbook/", str(PKG)))]
    assert not ours, "dead code (or add it, with the reason, to tests/vulture_allowlist.py):\n  " + \
        "\n  ".join(ours)


def test_every_module_is_documented_in_its_layer():
    """The README's architecture table and each subpackage's docstring name every module.

    A sub-package of a layer (``teaching/exercises``) is named in its layer's row, each of its
    modules as ``sub.module`` in that row and as ``workbook.<layer>.<sub>.<module>`` in the
    sub-package's docstring.
    """
    import re
    readme = (PKG.parent / "README.md").read_text(encoding="utf-8")
    missing = []
    for layer in ("core", "partI", "partII", "lab", "viz", "teaching"):
        row = next(ln for ln in readme.splitlines() if ln.startswith(f"| `workbook.{layer}` |"))
        init = (PKG / layer / "__init__.py").read_text(encoding="utf-8")
        for p in sorted((PKG / layer).glob("*.py")):
            if p.stem == "__init__":
                continue
            if f"`{p.stem}`" not in row:
                missing.append(f"README row {layer}: {p.stem}")
            if layer in ("partI", "partII", "lab", "viz") and not re.search(rf"workbook\.{layer}\.{p.stem}`", init):
                missing.append(f"workbook/{layer}/__init__.py docstring: {p.stem}")
        for sub in sorted(d for d in (PKG / layer).iterdir() if (d / "__init__.py").is_file()):
            if f"`{sub.name}`" not in row:
                missing.append(f"README row {layer}: {sub.name}")
            sub_init = (sub / "__init__.py").read_text(encoding="utf-8")
            for p in sorted(sub.glob("*.py")):
                if p.stem == "__init__":
                    continue
                if f"`{sub.name}.{p.stem}`" not in row:
                    missing.append(f"README row {layer}: {sub.name}.{p.stem}")
                if not re.search(rf"workbook\.{layer}\.{sub.name}\.{p.stem}`", sub_init):
                    missing.append(f"workbook/{layer}/{sub.name}/__init__.py docstring: {p.stem}")
    assert not missing, missing


def test_the_documentation_check_sees_the_exercise_modules():
    """Guard: the sub-package walk of the test above finds the checker modules."""
    subs = [d.name for d in (PKG / "teaching").iterdir() if (d / "__init__.py").is_file()]
    assert "exercises" in subs
    assert {p.stem for p in (PKG / "teaching" / "exercises").glob("*.py")} >= {"grading", "partI_basics",
                                                                                 "partII_lp"}
