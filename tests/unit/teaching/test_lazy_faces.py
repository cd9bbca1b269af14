"""The lazy package faces ``workbook.core``, ``workbook.partI``, ``workbook.partII`` and ``workbook.viz`` (PEP 562).

A face (:func:`workbook.core.lazy.lazy_face`) imports a name's home module only when the name is first
asked for. What
is checked: a fresh process that takes one name loads neither the LP search nor
the heavy libraries; every public name is the object of its home module (the
module that defines it, not a re-export); ``dir()``, ``from ... import *`` and
the modules as attributes behave as with eager imports; an unknown name is an
``AttributeError`` with Python's usual message.
"""
from __future__ import annotations

import importlib
import inspect
import json
import pkgutil
import subprocess
import sys

import pytest

FACES = ("workbook.core", "workbook.partI", "workbook.partII", "workbook.viz")


def _fresh_modules(code: str, wanted: tuple[str, ...]) -> list[str]:
    """Which of ``wanted`` are in ``sys.modules`` after ``code`` ran in a fresh interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps([m for m in {list(wanted)!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_one_name_of_partII_loads_only_what_it_needs():
    heavy = ("workbook.partII.lp.search", "workbook.partII.lp", "workbook.partII.experiments", "cvxpy", "control",
             "scipy.optimize", "scipy.linalg", "matplotlib")
    loaded = _fresh_modules("from workbook.partII import load_two_mass\nload_two_mass().plant()",
                            heavy + ("workbook.partII.params", "workbook.partII.exact.plant"))
    assert loaded == ["workbook.partII.params", "workbook.partII.exact.plant"]


@pytest.mark.slow
def test_one_explorer_of_viz_loads_neither_the_scenes_nor_the_other_explorers():
    loaded = _fresh_modules("from workbook.viz import PartIExplorer",
                            ("workbook.viz.explorers.explorer_partI", "workbook.viz.scenes",
                             "workbook.viz.explorers.explorer_partII", "workbook.partII", "cvxpy", "meshcat"))
    assert loaded == ["workbook.viz.explorers.explorer_partI"]


@pytest.mark.parametrize("face_name", FACES)
def test_every_public_name_is_the_object_of_its_home_module(face_name):
    face = importlib.import_module(face_name)
    assert len(set(face.__all__)) == len(face.__all__)
    homes = {name: module for module, names in face._EXPORTS.items() for name in names}
    assert set(homes) == set(face.__all__)
    for name in face.__all__:
        home = importlib.import_module(homes[name], face_name)
        obj = getattr(face, name)
        assert obj is getattr(home, name), name
        if inspect.isfunction(obj) or inspect.isclass(obj):     # the table names where it is defined
            assert obj.__module__ == home.__name__, (name, obj.__module__, home.__name__)


@pytest.mark.parametrize("face_name", FACES)
def test_dir_lists_every_public_name_and_module(face_name):
    face = importlib.import_module(face_name)
    modules = {m.name for m in pkgutil.iter_modules(face.__path__)}
    assert face._SUBMODULES == modules                     # the face's list is the folder's
    assert set(face.__all__) | modules <= set(dir(face))
    assert dir(face) == face.__dir__()                    # dir() asks the module's hook (PEP 562)
    assert not set(face.__all__) & modules                 # no name hides a module


@pytest.mark.parametrize("face_name", FACES)
def test_star_import_gives_exactly_all(face_name):
    namespace: dict = {}
    exec(f"from {face_name} import *", namespace)
    face = importlib.import_module(face_name)
    assert set(namespace) - {"__builtins__"} == set(face.__all__)
    assert all(namespace[n] is getattr(face, n) for n in face.__all__)


@pytest.mark.parametrize("face_name", FACES)
def test_modules_are_attributes_of_the_face(face_name):
    face = importlib.import_module(face_name)
    for name in face._SUBMODULES:
        assert getattr(face, name) is sys.modules[f"{face_name}.{name}"]


@pytest.mark.parametrize("face_name", FACES)
def test_an_unknown_name_is_an_attribute_error(face_name):
    face = importlib.import_module(face_name)
    with pytest.raises(AttributeError, match=rf"^module '{face_name}' has no attribute 'no_such_name'$"):
        face.no_such_name
    with pytest.raises(AttributeError, match="no_such_name"):
        face.__getattr__("no_such_name")                  # the hook itself, as Python calls it
    assert not hasattr(face, "_private_name")
    with pytest.raises(ImportError, match="cannot import name 'no_such_name'"):
        exec(f"from {face_name} import no_such_name", {})


def test_a_face_table_with_a_name_twice_or_unlike_all_is_refused():
    """:func:`~workbook.core.lazy.lazy_face` checks its table when the package is imported."""
    from workbook.core.lazy import lazy_face
    with pytest.raises(ValueError, match="'f' listed under '.a' and '.b'"):
        lazy_face({"__name__": "pkg"}, {".a": ("f",), ".b": ("f",)})
    with pytest.raises(ValueError, match=r"__all__ and the exports differ by \['g'\]"):
        lazy_face({"__name__": "pkg", "__all__": ["f", "g"]}, {".a": ("f",)})
    getattr_, dir_ = lazy_face({"__name__": "pkg", "__all__": ["f"], "x": 1}, {".a": ("f",)}, {"a"})
    assert dir_() == ["__all__", "__name__", "a", "f", "x"]
