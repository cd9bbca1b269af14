"""Every public function, class and method of the package has a numpydoc docstring.

The idea follows python-control's docstring test: walk every module, collect the
public objects, parse their docstrings with :mod:`numpydoc.docscrape` and compare
the documented parameters with the signature. One test lists all offenders at
once, one line each (``module.name: problem``).

What is checked
---------------
* Objects: in every module of ``workbook``, the names listed in ``__all__``
  (or, without ``__all__``, every name not starting with ``_``) that are
  functions or classes defined in that module; of each such class, the public
  methods, static and class methods and properties defined in its body.
* Every object has a docstring with a summary and numpydoc parses it without
  warnings or errors. A method that overrides a documented method may inherit
  its docstring (``inspect.getdoc``); functions and classes may not.
* A function or method with parameters (besides ``self``/``cls``) has a
  ``Parameters`` (or ``Other Parameters``) section naming exactly the
  parameters of its signature; ``*args``/``**kwargs`` may be written with or
  without the stars.
* A class with its own ``__init__`` documents the constructor's parameters
  under ``Parameters`` (or in the docstring of ``__init__``); a dataclass may
  document its fields under ``Attributes`` instead. ``Attributes`` must name
  existing attributes (fields, class attributes or ``self.<name>`` assignments).
* A function that returns something (a return annotation other than ``None``,
  or a ``return <value>`` in its own body) has a ``Returns`` section
  (a generator: ``Yields``).
* Properties need only a summary.
"""
from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
import textwrap
import types
import warnings

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import workbook

_SELF = {"self", "cls"}


# -- collecting ---------------------------------------------------------------------------

def _modules(package=workbook):
    """``(module name, module or None, import error)`` for every module of ``package``."""
    out = [(package.__name__, package, None)]
    errors = []
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".",
                                      onerror=errors.append):
        try:
            out.append((info.name, importlib.import_module(info.name), None))
        except Exception as exc:  # reported as an offender, not a crash of the test
            out.append((info.name, None, exc))
    out += [(name, None, "could not be walked") for name in errors]
    return out


def _public_objects(module):
    """``(name, object)`` of the public functions and classes defined in ``module``."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        obj = getattr(module, name, None)
        if (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == module.__name__:
            yield name, obj


def _class_members(cls):
    """``(name, kind, function)`` of the public members defined in the body of ``cls``."""
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, property):
            if member.fget is not None:
                yield name, "property", member.fget
        elif isinstance(member, staticmethod):
            yield name, "static", member.__func__
        elif isinstance(member, classmethod):
            yield name, "class", member.__func__
        elif inspect.isfunction(member):
            yield name, "method", member


# -- reading signatures and source ------------------------------------------------------------

def _signature_names(func, drop_first: bool) -> list[tuple[str, inspect._ParameterKind]]:
    params = list(inspect.signature(func).parameters.values())
    if drop_first and params and params[0].name in _SELF:
        params = params[1:]
    return [(p.name, p.kind) for p in params]


def _function_tree(func):
    """The ``ast`` node of ``func``'s definition, or None if its source is not available."""
    try:
        src = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return None
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            return node
    return None


def _own_nodes(node):
    """Nodes of a function body, not descending into nested functions, lambdas and classes."""
    todo = list(node.body)
    while todo:
        n = todo.pop()
        yield n
        if not isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            todo.extend(ast.iter_child_nodes(n))


def _returns_value(func) -> bool:
    ann = inspect.signature(func).return_annotation
    if ann is not inspect.Signature.empty and ann not in (None, "None"):
        return True
    tree = _function_tree(func)
    if tree is None:
        return False
    for n in _own_nodes(tree):
        if isinstance(n, ast.Return) and n.value is not None and not (
                isinstance(n.value, ast.Constant) and n.value.value is None):
            return True
    return False


def _self_attributes(cls) -> set[str]:
    """Names assigned as ``self.<name> = ...`` anywhere in the body of ``cls``."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return set()
    out = set()
    for n in ast.walk(tree):
        targets = n.targets if isinstance(n, ast.Assign) else (
            [n.target] if isinstance(n, (ast.AnnAssign, ast.AugAssign)) else [])
        while targets:
            t = targets.pop()
            if isinstance(t, (ast.Tuple, ast.List)):
                targets.extend(t.elts)           # self.a, self.b = ...
            elif isinstance(t, ast.Starred):
                targets.append(t.value)
            elif isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name) and t.value.id == "self":
                out.add(t.attr)
    return out


# -- parsing docstrings ---------------------------------------------------------------------

def _parse(kind, obj, doc):
    """``(parsed docstring or None, problems)``; numpydoc warnings and errors are problems."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if kind == "class":
                parsed = ClassDoc(obj, doc=doc, config={"show_class_members": False})
            else:
                parsed = FunctionDoc(obj, doc=doc)
        except Exception as exc:
            return None, [f"numpydoc cannot parse the docstring: {exc}"]
    problems = [f"numpydoc warns: {w.message}" for w in caught]
    if not "".join(parsed["Summary"]).strip():
        problems.append("docstring has no summary line")
    return parsed, problems


def _documented(parsed, sections) -> list[str]:
    """Names documented in ``sections`` (``"a, b : float"`` names both; stars stripped)."""
    out = []
    for section in sections:
        for p in parsed[section]:
            out += [n.strip().lstrip("\\*")
                    for n in p.name.split(",") if n.strip()]
    return out


def _compare(sig, documented, where="Parameters") -> list[str]:
    names = [n for n, _ in sig]
    problems = []
    missing = [n for n in names if n not in documented]
    extra = [n for n in documented if n not in names]
    if names and not documented:
        problems.append(f"no {where} section (parameters: {', '.join(names)})")
    elif missing:
        problems.append(f"{where} omits {', '.join(missing)}")
    if extra:
        problems.append(f"{where} documents {', '.join(extra)}, not in the signature")
    return problems


def _own_doc(obj):
    """``obj``'s own docstring (not a base class's, not a dataclass's generated signature)."""
    doc = obj.__doc__ if isinstance(obj.__doc__, str) else None
    if doc and inspect.isclass(obj) and dataclasses.is_dataclass(obj) \
            and doc.startswith(obj.__name__ + "("):
        return None
    return inspect.cleandoc(doc) if doc and doc.strip() else None


def check_function(func, drop_first=False, inherit=False) -> list[str]:
    """Problems of a function's or method's docstring (empty if none)."""
    doc = inspect.getdoc(func) if inherit else _own_doc(func)
    if not doc:
        return ["no docstring"]
    parsed, problems = _parse("function", func, doc)
    if parsed is None:
        return problems
    problems += _compare(_signature_names(func, drop_first),
                         _documented(parsed, ("Parameters", "Other Parameters")))
    if inspect.isgeneratorfunction(func):
        if not parsed["Yields"]:
            problems.append("generator without a Yields section")
    elif _returns_value(func) and not parsed["Returns"]:
        problems.append("returns a value but has no Returns section")
    return problems


def check_property(func) -> list[str]:
    """Problems of a property's docstring: it needs a summary (inherited allowed)."""
    doc = inspect.getdoc(func)
    if not doc:
        return ["no docstring"]
    return _parse("function", func, doc)[1]


def check_class(cls) -> list[str]:
    """Problems of a class docstring, including its constructor's parameters."""
    doc = _own_doc(cls)
    if not doc:
        return ["no docstring"]
    parsed, problems = _parse("class", cls, doc)
    if parsed is None:
        return problems
    attributes = _documented(parsed, ("Attributes",))
    if "__init__" in vars(cls):
        sig = _signature_names(cls.__init__, drop_first=True)
        sections = ("Parameters", "Other Parameters")
        documented = _documented(parsed, sections)
        init_doc = _own_doc(cls.__init__)
        if not documented and init_doc:
            init_parsed, init_problems = _parse("function", cls.__init__, init_doc)
            problems += [f"__init__: {p}" for p in init_problems]
            documented = _documented(init_parsed, sections) if init_parsed else []
        if dataclasses.is_dataclass(cls):
            names = {n for n, _ in sig}
            documented = documented + [a for a in attributes if a in names and a not in documented]
        problems += _compare(sig, documented,
                             "Parameters/Attributes" if dataclasses.is_dataclass(cls) else "Parameters")
    known = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set()
    known |= set(dir(cls)) | _self_attributes(cls)
    unknown = [a for a in attributes if a not in known]
    if unknown:
        problems.append(f"Attributes documents {', '.join(unknown)}, not attributes of the class")
    return problems


def offenders(modules=None) -> list[str]:
    """``"module.name: problem"`` for every problem found in ``modules`` (default: the package)."""
    out = []
    for modname, module, error in (modules if modules is not None else _modules()):
        if module is None:
            out.append(f"{modname}: cannot be imported ({error})")
            continue
        for name, obj in _public_objects(module):
            where = f"{modname}.{name}"
            if inspect.isclass(obj):
                out += [f"{where}: {p}" for p in check_class(obj)]
                for mname, kind, func in _class_members(obj):
                    inherit = any(mname in vars(base) for base in obj.__mro__[1:])
                    if kind == "property":
                        problems = check_property(func)
                    else:
                        problems = check_function(func, drop_first=kind in ("method", "class"),
                                                  inherit=inherit)
                    out += [f"{where}.{mname}: {p}" for p in problems]
            else:
                out += [f"{where}: {p}" for p in check_function(obj)]
    return out


# -- the tests ------------------------------------------------------------------------------

def test_every_public_object_has_a_numpydoc_docstring():
    found = offenders()
    if found:
        pytest.fail(f"{len(found)} docstring problem(s):\n  " + "\n  ".join(found), pytrace=False)


# The checker itself, on small examples (so that a silent checker cannot pass the test above).

def _good(a, b=1, *args, **kwargs) -> float:
    """Add.

    Parameters
    ----------
    a, b : float
        Terms (m).
    *args, **kwargs
        Ignored.

    Returns
    -------
    float
    """
    return a + b


def _no_returns(a):
    """Half of ``a``.

    Parameters
    ----------
    a : float
        A value.
    """
    return a / 2


def _wrong_names(a, c):
    """Nothing.

    Parameters
    ----------
    a : float
        A value.
    b : float
        Not a parameter.
    """


def _bad_section(a):
    """Nothing.

    Parameter
    ---------
    a : float
        Misspelt section.
    """


def _nested_return(a):
    """Nothing returned here; the inner function returns.

    Parameters
    ----------
    a : float
        A value.
    """
    def inner():
        return a
    inner()


@dataclasses.dataclass
class _Fields:
    """Two fields.

    Attributes
    ----------
    x : float
        Position (m).
    w : float
        Not a field.
    """

    x: float
    y: float = 0.0


@pytest.mark.parametrize("func, expected", [
    (_good, []),
    (_no_returns, ["returns a value but has no Returns section"]),
    (_wrong_names, ["Parameters omits c", "Parameters documents b, not in the signature"]),
    (_nested_return, []),
])
def test_checker_on_functions(func, expected):
    assert check_function(func) == expected


def test_checker_reports_numpydoc_warnings_and_missing_docstrings():
    problems = check_function(_bad_section)
    assert any(p.startswith("numpydoc warns: Unknown section Parameter") for p in problems), problems
    assert check_function(lambda x: x) == ["no docstring"]


def test_checker_on_a_dataclass():
    assert check_class(_Fields) == ["Parameters/Attributes omits y",
                                    "Attributes documents w, not attributes of the class"]


class _Plain:
    """A class with a constructor.

    Parameters
    ----------
    a : float
        A value.

    Attributes
    ----------
    b, c : float
        Set in the constructor.
    """

    def __init__(self, a):
        self.b, self.c = a, 2 * a


class _Base:
    """A base class."""

    def run(self, x) -> float:
        """Twice ``x``.

        Parameters
        ----------
        x : float
            A value.

        Returns
        -------
        float
        """
        return 2 * x


class _Child(_Base):
    """A subclass: its override inherits the documented docstring; its property has none."""

    def run(self, x) -> float:
        return 2.0 * x

    @property
    def size(self):
        return 1

    def _private(self):
        return 0


def test_checker_on_classes_and_their_members():
    assert check_class(_Plain) == []
    mod = types.ModuleType(__name__)        # only the names of __all__ are collected
    mod.__all__ = ["Child"]
    mod.Child = _Child
    assert offenders([(__name__, mod, None)]) == [f"{__name__}.Child.size: no docstring"]
