"""Per-student variants: two students' correct answers differ, each is correct for its student only.

The model solutions of the course kit read the active variant (``parameters``), so running them
under a student's variant gives that student's correct answer; the autograder finds the same
variant from the submission's folder.
"""
from __future__ import annotations

import pytest

from exercise_support import REGISTRY, SOLUTIONS, notebook_imports
from workbook.teaching.exercises import check
from workbook.teaching.exercises.variants import VARIED, clear_variant, parameters, student_id, use_variant

STUDENTS = ("alice", "bob")


@pytest.fixture(autouse=True)
def _no_variant_left():
    clear_variant()
    yield
    clear_variant()


def _answer(eid: str, student: str):
    """The model solution's answer under ``student``'s variant (run afresh: it reads the variant)."""
    use_variant(student)
    ns: dict = {}
    exec("\n".join(notebook_imports(REGISTRY[eid].notebook)), ns)
    exec(SOLUTIONS[eid].code, ns)
    return ns[REGISTRY[eid].variable]


def test_three_notebooks_of_both_parts_vary():
    notebooks = {REGISTRY[eid].notebook[:2] for eid in VARIED}
    assert len(notebooks) >= 3 and notebooks & {"01", "02", "03"} and notebooks & {"08", "14", "15", "16"}


@pytest.mark.parametrize("eid", sorted(VARIED))
def test_each_students_answer_is_correct_for_them_and_wrong_for_the_other(eid):
    answers = {s: _answer(eid, s) for s in STUDENTS}
    assert answers["alice"] != pytest.approx(answers["bob"], rel=0.01), "the two variants must differ"
    for student in STUDENTS:
        other = next(s for s in STUDENTS if s != student)
        use_variant(student)
        assert check(eid, answers[student], show=False).status == "correct", (eid, student)
        assert check(eid, answers[other], show=False).status != "correct", (eid, student, other)


def test_without_a_variant_the_defaults_hold():
    for eid, spec in VARIED.items():
        assert parameters(eid) == {k: v[0] for k, v in spec.items()}


def test_a_variant_is_the_same_for_the_same_student_and_stays_in_range():
    a, b = use_variant("alice"), use_variant("alice")
    assert a == b and a.seed != use_variant("bob").seed
    for eid, spec in VARIED.items():
        for name, (_, lo, hi, _unit) in spec.items():
            assert lo * (1 - 0.05) <= a.values[eid][name] <= hi * (1 + 0.05) or \
                hi * (1 - 0.05) <= a.values[eid][name] <= lo * (1 + 0.05), (eid, name)
    assert "alice" in repr(a) and "<table>" in a._repr_html_()


def test_the_autograder_finds_the_student_from_the_submission_folder(tmp_path, monkeypatch):
    folder = tmp_path / "course" / "autograded" / "carol" / "nb01"
    folder.mkdir(parents=True)
    monkeypatch.setenv("JUPYTERHUB_USER", "someone-else")
    assert student_id(folder) == "carol"
    assert student_id(tmp_path) == "someone-else"


def test_bad_student_and_exercise_are_clear_errors():
    from workbook.core.errors import ParameterError
    with pytest.raises(ParameterError, match="student"):
        use_variant("  ")
    with pytest.raises(ParameterError, match="exercise_id"):
        parameters("9.9")
