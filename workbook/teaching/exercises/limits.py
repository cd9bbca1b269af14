"""A student's answer as plain data, taken under a time and a memory limit: what every checker grades.

A checker never runs a student's code in the notebook's process. :func:`freeze`
turns an answer into plain data before it is graded: numbers, strings,
booleans, ``None``, lists, tuples, dicts and numeric NumPy arrays are copied
(an answer of more than :data:`MAX_VALUES` numbers becomes a :class:`TooLarge`
placeholder, which every checker refuses); any other object is converted in a
child process (``fork``) under :data:`TIME_LIMIT_S` and :data:`MEMORY_LIMIT_BYTES`,
so that its ``__float__`` or ``__iter__`` cannot hang, exhaust the memory or
end the kernel. A function answer is called there on the argument tuples its
checker uses and becomes an :class:`AnswerFunction`: the values it returned, or
what went wrong on each tuple (it raised, returned something that is not one
number, called ``sys.exit``, did not return in time, ran out of memory).

:func:`to_json` and :func:`from_json` carry frozen answers to the fresh grader
process of the hidden tests (:mod:`workbook.teaching.exercises.hidden`). On a
system without ``fork`` the conversion runs in a thread (time limit only).
"""
from __future__ import annotations

import base64
import inspect
import json
import math
import os
import select
import threading
import time
import types
import warnings
from numbers import Real

import numpy as np

__all__ = ["TIME_LIMIT_S", "MEMORY_LIMIT_BYTES", "MAX_VALUES", "Opaque", "TooLarge", "AnswerFunction", "freeze",
           "to_json", "from_json"]

#: Seconds a student's function (all the tuples of one check together) or object conversion may take.
TIME_LIMIT_S = 10.0
#: Memory a student's function may allocate on top of what the notebook's process holds (bytes).
MEMORY_LIMIT_BYTES = 1 << 30
#: The most numbers an answer may hold (no exercise asks for more than a few hundred).
MAX_VALUES = 100_000
_SCALARS = (type(None), bool, int, float, complex, str)


class Opaque:
    """An answer object that is not plain data (shown by its type; every checker refuses it).

    Parameters
    ----------
    kind : str
        What it was, e.g. ``"a Widget object"``.
    """

    def __init__(self, kind: str):
        self.kind = str(kind)

    def __repr__(self) -> str:
        return f"<{self.kind}>"


class TooLarge(Opaque):
    """An answer of more than :data:`MAX_VALUES` numbers (not copied; every checker refuses it).

    Parameters
    ----------
    kind : str
        What it was, e.g. ``"a float64 array of shape (1000000,)"``.
    """


class AnswerFunction:
    """A student's function as its checker sees it: what it returned on the argument tuples it was called with.

    Parameters
    ----------
    name : str
        The function's name.
    signature : str or None
        Its signature as text (``None`` if it has none to read).
    binds : bool or None
        Whether it takes the exercise's number of positional arguments (``None``: no signature to read).
    values : dict
        ``{argument tuple: float or str}``: the number it returned, or what went wrong (a sentence).
    """

    def __init__(self, name: str, signature, binds, values: dict):
        self.name, self.signature, self.binds = str(name), signature, binds
        self.values = {tuple(float(a) for a in k): v for k, v in values.items()}
        self.__name__ = self.name

    def __call__(self, *args):
        key = tuple(float(a) for a in args)
        if key not in self.values:
            raise LookupError(f"{self.name} was not called with {key} when the answer was taken")
        value = self.values[key]
        if isinstance(value, str):
            raise ArithmeticError(value)
        return value

    def failure(self, *args) -> str | None:
        """What went wrong on ``args`` (a sentence), or ``None`` if the function returned one number there.

        Parameters
        ----------
        *args : float
            One argument tuple.

        Returns
        -------
        str or None
        """
        value = self.values.get(tuple(float(a) for a in args), "was not called on these arguments")
        return value if isinstance(value, str) else None

    def __repr__(self) -> str:
        return f"<function {self.name}>"


def _count(x, budget: list) -> None:
    budget[0] -= 1
    if budget[0] < 0:
        raise OverflowError


def _plain(x, budget: list, lenient: bool):
    """A plain-data copy of ``x``; with ``lenient`` False, ``ValueError`` at the first object that is not plain."""
    t = type(x)
    if t in _SCALARS or (isinstance(x, np.generic) and t.__module__ == "numpy" and x.dtype.kind in "biufcU"):
        _count(x, budget)
        return x.item() if isinstance(x, np.generic) else x
    if t is np.ndarray or (lenient and isinstance(x, np.ndarray)):
        return _plain_array(x, budget, lenient)
    if t in (list, tuple, dict) or (lenient and isinstance(x, (list, tuple, dict))):
        return _plain_container(x, budget, lenient)
    if not lenient:
        raise ValueError(t.__name__)
    if isinstance(x, Real) and not isinstance(x, bool):
        _count(x, budget)
        return float(x)
    return Opaque(f"a {t.__name__} object")


def _plain_array(x, budget: list, lenient: bool):
    if x.dtype.kind not in "biufc":
        return _plain(x.tolist(), budget, lenient) if x.size <= budget[0] else _too_large(x)
    if x.size > budget[0]:
        return _too_large(x)
    budget[0] -= x.size
    return np.array(x, dtype=x.dtype, copy=True)


def _plain_container(x, budget: list, lenient: bool):
    if len(x) > budget[0]:
        raise OverflowError
    if isinstance(x, dict):
        return {_plain(k, budget, lenient): _plain(v, budget, lenient) for k, v in x.items()}
    items = [_plain(v, budget, lenient) for v in x]
    return tuple(items) if isinstance(x, tuple) else items


def _too_large(x) -> TooLarge:
    return TooLarge(f"a {x.dtype} array of shape {x.shape}" if isinstance(x, np.ndarray) else "more than "
                    f"{MAX_VALUES} values")


def _child_pipe(task, seconds: float, memory: int):
    """Run ``task(write)`` in a forked child; yield the lines it wrote, then ``("end", reason or None)``."""
    r, w = os.pipe()
    with warnings.catch_warnings():                 # a kernel has threads; the child runs only the task
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:                                    # the child: never returns
        code = 0
        try:
            os.close(r)
            _limit_memory(memory)
            import sys
            sys.stdout = sys.stderr = open(os.devnull, "w")
            task(lambda item: _write_all(w, (json.dumps(item) + "\n").encode()))
        except BaseException:                       # the task reports its own failures; anything left: end
            code = 1
        os._exit(code)
    os.close(w)
    buf, lines, deadline, reason = b"", [], time.monotonic() + seconds, None
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([r], [], [], left)[0]:
                reason = f"did not return within the time limit of {seconds:g} s"
                break
            chunk = os.read(r, 1 << 16)
            if not chunk:
                break
            buf += chunk
            *done, buf = buf.split(b"\n")
            lines += [json.loads(d) for d in done]
    finally:
        os.close(r)
        status = _reap(pid) if reason is None else None
        if status is None:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
    if reason is None and status:
        reason = (f"ended the Python process (exit code {os.WEXITSTATUS(status)})" if os.WIFEXITED(status)
                  else f"crashed the Python process (signal {os.WTERMSIG(status)})")
    return lines, reason


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _reap(pid: int):
    """The child's wait status once it has ended (it ends right after its last line), or ``None``."""
    for _ in range(400):
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        time.sleep(0.005)
    return None


def _limit_memory(memory: int) -> None:
    try:
        import resource
        with open("/proc/self/statm") as f:
            held = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        resource.setrlimit(resource.RLIMIT_AS, (held + memory, resource.getrlimit(resource.RLIMIT_AS)[1]))
    except (ImportError, OSError, ValueError):      # not Linux: only the time limit applies
        pass


def _thread_pipe(task, seconds: float):
    """Without ``fork``: ``task`` in a daemon thread, the same lines and end reason (no memory limit)."""
    lines: list = []
    thread = threading.Thread(target=lambda: _swallow(task, lines.append), daemon=True)
    thread.start()
    thread.join(seconds)
    return list(lines), (f"did not return within the time limit of {seconds:g} s" if thread.is_alive() else None)


def _swallow(task, write) -> None:
    try:
        task(write)
    except BaseException:                           # a thread must not end the kernel either
        pass


def _run(task, seconds: float, memory: int):
    if hasattr(os, "fork"):
        return _child_pipe(task, seconds, memory)
    return _thread_pipe(task, seconds)


def _what_went_wrong(exc: BaseException) -> str:
    if isinstance(exc, SystemExit):
        return f"called sys.exit({exc.code!r})"
    if isinstance(exc, MemoryError):
        return f"ran out of memory (the limit is what the notebook holds plus {MEMORY_LIMIT_BYTES / 2**30:g} GiB)"
    return f"raised {type(exc).__name__}: {exc}"[:200]


def _returned(value) -> float | str:
    """One returned value as a float, or what is wrong with it (a sentence)."""
    from .grading import parse_number
    v = parse_number(value)
    if v is not None:
        return v
    if isinstance(value, (bool, np.bool_)):
        return f"returned {value} (a bool), not a number"
    try:
        shape = np.shape(value)
    except Exception:                               # a ragged or odd object: described by its type
        shape = None
    if isinstance(value, (list, tuple, np.ndarray)) and shape:
        kind = "an array" if isinstance(value, np.ndarray) else f"a {type(value).__name__}"
        return f"returned {kind} of shape {shape}, not one number"
    if isinstance(value, Real) and not math.isfinite(float(value)):
        return f"returned {float(value)}, not a finite number"
    return f"returned {type(value).__name__} {str(value)[:40]!r}, not one number"


def _call_task(f, cases):
    arity = len(cases[0]) if cases else 0

    def task(write):
        try:
            sig = inspect.signature(f)
            try:
                sig.bind(*range(arity))
                binds = True
            except TypeError:
                binds = False
            write(["signature", str(sig), binds])
        except (TypeError, ValueError):
            write(["signature", None, None])
        for args in cases:
            try:
                out = _returned(f(*args))
            except BaseException as exc:            # everything, SystemExit and KeyboardInterrupt included
                out = _what_went_wrong(exc)
            write(["value", list(args), out])
    return task


def _freeze_function(f, cases, seconds: float, memory: int) -> AnswerFunction:
    name = f.__name__ if isinstance(f, types.FunctionType) else f"a callable {type(f).__name__}"
    if not cases:                                   # the exercise does not ask for a function: nothing to call
        return AnswerFunction(name, None, None, {})
    lines, reason = _run(_call_task(f, list(cases)), seconds, memory)
    signature, binds, values = None, None, {}
    for item in lines:
        if item[0] == "signature":
            signature, binds = item[1], item[2]
        else:
            values[tuple(item[1])] = item[2]
    for args in cases:
        values.setdefault(tuple(args), reason or "did not return")
    return AnswerFunction(name, signature, binds, values)


def freeze(answer, cases=(), seconds: float | None = None, memory: int | None = None):
    """``answer`` as plain data (or an :class:`AnswerFunction`), with no code of the student's left to run.

    Parameters
    ----------
    answer : object
        The student's answer.
    cases : sequence of tuple
        The argument tuples a function answer is called with (its checker's and the hidden test's).
    seconds : float, optional
        Time limit of the conversion or of all calls of a function, > 0 (default :data:`TIME_LIMIT_S`).
    memory : int, optional
        Memory limit on top of what the process holds (bytes, where the system lets one be set; default
        :data:`MEMORY_LIMIT_BYTES`).

    Returns
    -------
    object
        A copy of plain data, an :class:`AnswerFunction`, or an :class:`Opaque` or :class:`TooLarge` placeholder.
    """
    seconds = TIME_LIMIT_S if seconds is None else seconds
    memory = MEMORY_LIMIT_BYTES if memory is None else memory
    if isinstance(answer, (AnswerFunction, Opaque)):
        return answer
    if callable(answer) and not isinstance(answer, (type, np.ndarray)):
        return _freeze_function(answer, cases, seconds, memory)
    try:
        return _plain(answer, [MAX_VALUES], lenient=False)
    except OverflowError:
        return TooLarge(f"more than {MAX_VALUES} values")
    except ValueError:                              # an object of the student's: converted in the child
        pass

    def task(write):
        try:
            write(["ok", to_json(_plain(answer, [MAX_VALUES], lenient=True))])
        except OverflowError:
            write(["ok", to_json(TooLarge(f"more than {MAX_VALUES} values"))])
        except BaseException as exc:                # its conversion failed: refused as what it is
            write(["ok", to_json(Opaque(f"a {type(answer).__name__} object that {_what_went_wrong(exc)}"))])
    lines, reason = _run(task, seconds, memory)
    if lines:
        return from_json(lines[-1][1])
    return Opaque(f"a {type(answer).__name__} object that {reason or 'could not be read'}")


def to_json(x):
    """A frozen answer (:func:`freeze`) as JSON-compatible data (tagged lists for tuples, arrays, placeholders).

    Parameters
    ----------
    x : object
        A frozen answer.

    Returns
    -------
    object
    """
    if isinstance(x, np.ndarray):
        return {"ndarray": base64.b64encode(np.ascontiguousarray(x).tobytes()).decode(), "dtype": x.dtype.str,
                "shape": list(x.shape)}
    if isinstance(x, complex):
        return {"complex": [x.real, x.imag]}
    if isinstance(x, tuple):
        return {"tuple": [to_json(v) for v in x]}
    if isinstance(x, list):
        return [to_json(v) for v in x]
    if isinstance(x, dict):
        return {"dict": [[to_json(k), to_json(v)] for k, v in x.items()]}
    if isinstance(x, AnswerFunction):
        return {"function": [x.name, x.signature, x.binds, [[list(k), v] for k, v in x.values.items()]]}
    if isinstance(x, Opaque):
        return {"too large" if isinstance(x, TooLarge) else "opaque": x.kind}
    return x


def from_json(x):
    """The frozen answer that :func:`to_json` wrote.

    Parameters
    ----------
    x : object
        JSON-compatible data from :func:`to_json`.

    Returns
    -------
    object
    """
    if isinstance(x, list):
        return [from_json(v) for v in x]
    if not isinstance(x, dict):
        return x
    (tag, v), = x.items() if len(x) == 1 else [("ndarray", x)]
    if tag == "ndarray":
        return np.frombuffer(base64.b64decode(v["ndarray"]), dtype=np.dtype(v["dtype"])).reshape(v["shape"]).copy()
    if tag == "function":
        return AnswerFunction(v[0], v[1], v[2], {tuple(k): val for k, val in v[3]})
    return {"complex": lambda: complex(*v), "tuple": lambda: tuple(from_json(e) for e in v),
            "dict": lambda: {from_json(k): from_json(e) for k, e in v}, "opaque": lambda: Opaque(v),
            "too large": lambda: TooLarge(v)}[tag]()
