"""No answer before it is asked: find an exercise's answer in what a notebook shows above the exercise.

``conftest.py`` calls :func:`find_leaks` from its nbval hook when it reaches an
exercise's answer cell (the cell that sets ``answer_N_M = None``), with the
text of every output the notebook has shown so far and the markdown above the
cell. Every number in that text (decimal, scientific, with a Unicode minus)
that lies near the model answer is handed to the exercise's own checker; if
the checker grades it *correct*, the answer was on the page before the
question. An answer of several numbers is searched as a run of as many
consecutive numbers in one output (a printed array or a table row).

Not searched, and why:

* True/False predictions and function answers: no number to find;
* design exercises (``kind == "design"``): they have a set of right answers, and
  the worked settings of a notebook may lie in it without giving the design away;
* counts below 10: every page shows section, equation and exercise numbers;
* headings, and HTML that carries a script (the 3-D clips' JavaScript);
* numbers shown only inside images or widgets (nbval does not record them).
"""
from __future__ import annotations

import re

import numpy as np

from exercise_support import REGISTRY, model_answer

#: Numbers that are another quantity, though within an exercise's "correct" band: ``{exercise: regex}``
#: matched right after the number. 7.2 (d in 1/s, correct within 5 %): notebook 07 prints PD and PID
#: crossover frequencies in rad/s of about the same size.
COINCIDENCES = {"7.2": r"\s*(rad/s|deg)"}
#: References to figures, equations, sections, notebooks and exercises: numbers that are names, not values.
_REFERENCE = re.compile(r"(Figs?\.|[Ee]qs?\.|[Ss]ection|[Nn]otebook|Exercise|Table)\s*\(?\d+(\.\d+)?\)?")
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
    """The text a student reads in a cell's outputs (streams, text/plain, text/html without scripts, ...)."""
    texts = []
    for o in outputs or []:
        if o.get("output_type") == "stream":
            t = o.get("text", "")
            texts.append("".join(t) if isinstance(t, list) else t)
        data = o.get("data", {})
        for mime in ("text/plain", "text/html", "text/markdown", "text/latex"):
            if mime in data:
                v = data[mime]
                v = "".join(v) if isinstance(v, list) else str(v)
                if not (mime == "text/html" and "<script" in v):
                    texts.append(v)
    return texts


def markdown_text(source: str) -> str:
    """A markdown cell's text without its headings."""
    return "\n".join(line for line in source.splitlines() if not line.lstrip().startswith("#"))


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
    if REGISTRY[exercise_id].kind == "design":
        return []
    model = model_answer(exercise_id)
    if isinstance(model, (bool, np.bool_, str, dict)) or callable(model):
        return []
    try:
        ref = np.asarray(model, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return []
    if ref.size == 1 and float(ref[0]).is_integer() and abs(ref[0]) < 10:
        return []
    checker = REGISTRY[exercise_id].checker
    leaks, tried = [], set()
    for text in texts:
        text = _REFERENCE.sub(" ", text)
        if exercise_id in COINCIDENCES:
            text = re.sub(_NUMBER.pattern + "(?=" + COINCIDENCES[exercise_id] + ")", "", text)
        nums = numbers_in(text)
        n = ref.size
        for i in range(len(nums) - n + 1):
            window = np.array(nums[i:i + n])
            if not _near(window, ref):
                continue
            candidate = tuple(float(x) for x in window)
            if candidate in tried:
                continue
            tried.add(candidate)
            answer = candidate[0] if n == 1 else list(candidate)
            if ref.size == 1 and float(ref[0]).is_integer():
                answer = int(round(answer))
            if checker(answer).status == "correct":
                at = text.find(f"{abs(window[0]):g}"[:4])
                excerpt = text[max(0, at - 60):at + 60].replace("\n", " ")
                leaks.append(f"{list(candidate)} in: ...{excerpt}...")
    return leaks
