"""The nbgrader course kit end to end, on one Part I and one Part II notebook (06 and 15).

Running every notebook with exercises through autograde three times would take
several minutes; notebooks 06 (about 6 s) and 15 (about 16 s) are the fastest
of the exercise notebooks of each part and cover the three kinds of checker
(number, count or tuple, design run). The sources are generated here (with
``workbook.teaching.course.build_sources``, as ``python -m workbook course
--build`` does), not committed; ``generate_assignment`` makes the student
release and ``autograde`` grades three submissions of each: the source itself
(full marks), the untouched release (zero, and it must run through) and a
partial one (one exercise right, one wrong: exactly that exercise's points).
"""
from __future__ import annotations

import copy
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbgrader", reason="nbgrader is pinned in course/requirements.txt")

from workbook.teaching.course import COURSE_DIR, assignment_name, build_sources, load_solutions  # noqa: E402
from workbook.teaching.exercises import load_checkers  # noqa: E402

NOTEBOOKS = {"06_sampling_pulses_noise": ("6.1", {"6.2": "answer_6_2 = 57   # every impulse, not control (i)"}),
             "15_feedback_and_mip": ("15.2", {"15.1": "answer_15_1 = (0.005, -0.00328)   # wrong sign"})}
STUB = "# YOUR CODE HERE (replace None above by your answer)"
REGISTRY = load_checkers()
SOLUTIONS = load_solutions()
#: The grade cells named by autograde's "Attribute 'checksum' ... has changed!" warnings, per notebook.
CHECKSUM_WARNINGS: dict = {}


def _nbgrader(course: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg", WORKBOOK_ANIMATION_MODE="static",
               PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    r = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return r


def _hidden_regions(text: str) -> str:
    """The code between ``### BEGIN HIDDEN TESTS`` and ``### END HIDDEN TESTS`` (every region, joined)."""
    parts = text.split("### BEGIN HIDDEN TESTS")[1:]
    return "\n".join(p.split("### END HIDDEN TESTS")[0] for p in parts)


def _fill(release, answers: dict):
    nb = copy.deepcopy(release)
    for cell in nb.cells:
        gid = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        ex = gid.replace("answer_", "").replace("_", ".")
        if gid.startswith("answer_") and ex in answers:
            assert STUB in cell.source
            cell.source = cell.source.replace(STUB, answers[ex])
    return nb


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    root = tmp_path_factory.mktemp("course")
    warnings_seen = CHECKSUM_WARNINGS
    shutil.copy(COURSE_DIR / "nbgrader_config.py", root)
    built = build_sources(root, list(NOTEBOOKS))
    assert not built["problems"], built["problems"]
    for stem, (right, wrong) in NOTEBOOKS.items():
        a = assignment_name(stem)
        _nbgrader(root, "generate_assignment", a, "--force")
        source = nbformat.read(root / "source" / a / f"{stem}.ipynb", as_version=4)
        release = nbformat.read(root / "release" / a / f"{stem}.ipynb", as_version=4)
        subs = {"source": source, "empty": release,
                "partial": _fill(release, {right: SOLUTIONS[right].code, **wrong})}
        for student, nb in subs.items():
            path = root / "submitted" / student / a / f"{stem}.ipynb"
            path.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(nb, path)
        logs = _nbgrader(root, "autograde", a, "--create", "--force")
        warnings_seen[stem] = re.findall(r"Attribute 'checksum' for cell (\S+) has changed", logs.stdout + logs.stderr)
    from nbgrader.api import Gradebook
    scores = {}
    with Gradebook("sqlite:///" + str(root / "gradebook.db")) as gb:
        for stem in NOTEBOOKS:
            for student in ("source", "empty", "partial"):
                sub = gb.find_submission(assignment_name(stem), student)
                scores[stem, student] = (sub.score, sub.max_score)
    return root, scores


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_source_and_release_cells(course, stem):
    root, _ = course
    a = assignment_name(stem)
    source = nbformat.read(root / "source" / a / f"{stem}.ipynb", as_version=4)
    release = nbformat.read(root / "release" / a / f"{stem}.ipynb", as_version=4)
    ids = sorted(e.id for e in REGISTRY.values() if e.notebook == stem)
    for version, nb in (("source", source), ("release", release)):
        meta = [c.metadata.get("nbgrader", {}) for c in nb.cells]
        answers = [m["grade_id"] for m in meta if m.get("solution")]
        tests = {m["grade_id"]: m["points"] for m in meta if m.get("grade")}
        assert sorted(answers) == sorted(f"answer_{i.replace('.', '_')}" for i in ids), version
        assert tests == {f"test_{i.replace('.', '_')}": REGISTRY[i].points for i in ids}, version
    text = "\n".join(c.source for c in release.cells)
    assert "BEGIN SOLUTION" not in text and "NotImplementedError" not in text and "assert check(" not in text
    for i in ids:
        v = REGISTRY[i].variable
        assert f"{v} = None" in text and SOLUTIONS[i].code.rstrip().splitlines()[-1] not in text
        src = "\n".join(c.source for c in source.cells)
        assert f"### BEGIN SOLUTION\n{SOLUTIONS[i].code.rstrip()}\n### END SOLUTION" in src
        assert f"hidden_test({i!r}, {v}" in src and "check(" not in _hidden_regions(src)


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_source_autogrades_to_full_marks(course, stem):
    score, max_score = course[1][stem, "source"]
    total = sum(e.points for e in REGISTRY.values() if e.notebook == stem)
    assert max_score == total and score == total


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_release_runs_through_and_scores_zero(course, stem):
    root, scores = course
    assert scores[stem, "empty"][0] == 0
    nb = nbformat.read(root / "autograded" / "empty" / assignment_name(stem) / f"{stem}.ipynb", as_version=4)
    for cell in nb.cells:
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if errors:      # only the hidden tests may fail, with the assertion of the verdict
            assert cell.metadata.get("nbgrader", {}).get("grade") and errors[0]["ename"] == "HiddenTestFailure", \
                f"{stem}: {errors[0]['ename']}: {errors[0]['evalue']}"
    ran = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in ran), "the release did not run top to bottom"


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_partial_submission_gets_exactly_the_right_exercises_points(course, stem):
    right = NOTEBOOKS[stem][0]
    assert course[1][stem, "partial"][0] == REGISTRY[right].points


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_release_hides_every_reveal_cell(course, stem):
    """The notebook's reveal cells (tagged, after their exercises): markdown left out, code run under %%capture."""
    from workbook.teaching.course import REVEAL_TAG
    root, _ = course
    a = assignment_name(stem)
    committed = nbformat.read(Path(__file__).resolve().parents[2] / "notebooks" / f"{stem}.ipynb", as_version=4)
    reveal = [c.source for c in committed.cells if REVEAL_TAG in c.metadata.get("tags", [])]
    assert reveal, f"{stem} has no reveal cell: pick a notebook of the kit test that has one"
    for version in ("source", "release"):
        nb = nbformat.read(root / version / a / f"{stem}.ipynb", as_version=4)
        shown = [c for c in nb.cells if REVEAL_TAG in c.metadata.get("tags", [])]
        assert all(c.cell_type == "code" and c.source.startswith("%%capture\n") for c in shown), version
        assert not {c.source for c in nb.cells} & set(reveal), version
    ran = nbformat.read(root / "autograded" / "empty" / a / f"{stem}.ipynb", as_version=4)
    assert all(not c.get("outputs") for c in ran.cells if REVEAL_TAG in c.metadata.get("tags", []))


def test_variants_each_student_graded_with_their_own_numbers(tmp_path):
    """Variants on: alice's correct 1.4 scores for alice and not for bob, who got other numbers.

    The release holds the locked variant cell; the autograder, running in each submission's folder,
    finds the student and so the same variant.
    """
    from workbook.teaching.exercises.variants import clear_variant, parameters, use_variant
    stem, a = "01_free_motion_phase_plane", "nb01"
    shutil.copy(COURSE_DIR / "nbgrader_config.py", tmp_path)
    built = build_sources(tmp_path, [stem], variants=True)
    assert not built["problems"], built["problems"]
    _nbgrader(tmp_path, "generate_assignment", a, "--force")
    release = nbformat.read(tmp_path / "release" / a / f"{stem}.ipynb", as_version=4)
    assert [c for c in release.cells if "variant = use_variant()" in c.source]
    use_variant("alice")
    q = parameters("1.4")
    clear_variant()
    alice_answer = (f"from workbook.partI import DampedMass\n"
                    f"lo, hi = DampedMass(27.5, 20.0, 35.0).equilibrium_set([{q['x0']!r}, {q['v0']!r}])\n"
                    f"answer_1_4 = hi - lo")
    for student in ("alice", "bob"):
        path = tmp_path / "submitted" / student / a / f"{stem}.ipynb"
        path.parent.mkdir(parents=True)
        nbformat.write(_fill(release, {"1.4": alice_answer}), path)
    _nbgrader(tmp_path, "autograde", a, "--create", "--force")
    from nbgrader.api import Gradebook
    with Gradebook("sqlite:///" + str(tmp_path / "gradebook.db")) as gb:
        score = {s: gb.find_grade("test_1_4", stem, a, s).score for s in ("alice", "bob")}
    assert score == {"alice": REGISTRY["1.4"].points, "bob": 0}, score


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_checksum_warnings_name_only_hidden_test_cells(course, stem):
    """nbgrader warns "checksum ... has changed" for every cell with hidden tests (jupyter/nbgrader#1961:
    it stores the checksum before it clears the hidden tests, then restores the cell anyway). Those are
    expected, one per test cell and submission; a warning on any other cell would mean a changed cell."""
    ids = sorted(f"test_{e.id.replace('.', '_')}" for e in REGISTRY.values() if e.notebook == stem)
    seen = CHECKSUM_WARNINGS[stem]
    assert seen and set(seen) <= set(ids), seen


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_the_graded_release_shows_no_answer_anywhere(course, stem):
    """The release as the autograder ran it: no output and no markdown, above or below, holds an answer."""
    from answer_leaks import find_leaks, markdown_text, output_texts
    root, _ = course
    nb = nbformat.read(root / "autograded" / "empty" / assignment_name(stem) / f"{stem}.ipynb", as_version=4)
    texts = [markdown_text(c.source) for c in nb.cells if c.cell_type == "markdown"]
    texts += [t for c in nb.cells if c.cell_type == "code" for t in output_texts(c.get("outputs", []))]
    leaks = {e.id: find_leaks(e.id, texts) for e in REGISTRY.values() if e.notebook == stem}
    assert not {k: v for k, v in leaks.items() if v}, leaks
