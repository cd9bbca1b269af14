"""No answer before it is asked: find an exercise's answer in what a notebook shows above the exercise.

``conftest.py`` calls :func:`find_leaks` from its nbval hook when it reaches an
exercise's answer cell (the cell that sets ``answer_N_M = None``), with the
text of every output the notebook has shown so far and the markdown above the
cell. Every number in that text (decimal, scientific, with a Unicode minus)
that lies near the model answer is handed to the exercise's own checker; if
the checker grades it *correct*, the answer was on the page before the
question. An answer of several numbers is searched as a run of as many
consecutive numbers in one output (a printed array or a table row).

Not covered: True/False predictions and function answers (no number to find),
numbers shown only inside images or widgets (nbval does not record them).
"""
from __future__ import annotations

import re

import numpy as np

from exercise_support import REGISTRY, model_answer

_NUMBER = re.compile(r"[-\u2212]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+\u2212]?\d+)?")
_ANSWER_CELL = re.compile(r"^(answer_\d+_\d+)\s*=\s*None\b", re.M)


def answer_variable(source: str) -> str | None:
    """The answer variable a code cell sets to ``None`` (an exercise's answer cell), or ``None``."""
    m = _ANSWER_CELL.search(source)
    return m.group(1) if m else None


def exercise_of(variable: str) -> str | None:
    """The registered exercise whose answer variable is ``variable``."""
    return next((eid for eid, ex in REGISTRY.items() if ex.variable == variable), None)


def numbers_in(text: str) -> list[float]:
    """Every number written in ``text``, in order."""
    out = []
    for tok in _NUMBER.findall(text):
        try:
            out.append(float(tok.replace("\u2212", "-")))
        except ValueError:
            continue
    return out


def output_texts(outputs) -> list[str]:
    """The text a student reads in a cell's outputs (streams, text/plain, text/html, text/markdown)."""
    texts = []
    for o in outputs or []:
        if o.get("output_type") == "stream":
            texts.append(o.get("text", ""))
        data = o.get("data", {})
        for mime in ("text/plain", "text/html", "text/markdown", "text/latex"):
            if mime in data:
                v = data[mime]
                texts.append("".join(v) if isinstance(v, list) else str(v))
    return texts


def _near(values, model, rel: float = 0.2) -> bool:
    scale = max(float(np.max(np.abs(model))), 1e-300)
    return bool(np.max(np.abs(np.abs(values) - np.abs(model))) <= rel * scale)


def find_leaks(exercise_id: str, texts) -> list[str]:
    """The numbers (or runs of numbers) in ``texts`` that the checker of ``exercise_id`` grades correct.

    Parameters
    ----------
    exercise_id : str
        A registered exercise.
    texts : sequence of str
        What the student has seen before the exercise's answer cell.

    Returns
    -------
    list of str
        Each leak as ``"<values> in: <excerpt>"``; empty if none.
    """
    model = model_answer(exercise_id)
    if isinstance(model, (bool, np.bool_, str, dict)) or callable(model):
        return []
    try:
        ref = np.asarray(model, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return []
    checker = REGISTRY[exercise_id].checker
    leaks, tried = [], set()
    for text in texts:
        nums = numbers_in(text)
        n = ref.size
        for i in range(len(nums) - n + 1):
            window = np.array(nums[i:i + n])
            if not _near(window, ref):
                continue
            for candidate in {tuple(window), tuple(-window)}:
                if candidate in tried:
                    continue
                tried.add(candidate)
                answer = float(candidate[0]) if n == 1 else list(candidate)
                if ref.size == 1 and float(ref[0]).is_integer():
                    answer = int(round(answer))
                if checker(answer).status == "correct":
                    at = text.find(f"{abs(window[0]):g}"[:4])
                    excerpt = text[max(0, at - 60):at + 60].replace("\n", " ")
                    leaks.append(f"{list(candidate)} in: ...{excerpt}...")
    return leaks
