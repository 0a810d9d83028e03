"""The graded edition (tools/assignments.py, nbgrader): built from the course notebooks, with no
solution in the students' release, every implement exercise autograded by its checker.

The release is generated once per session (nbgrader generate_assignment, about 20 s). Grading
two submissions of every assignment runs each notebook twice (several minutes): that test runs
when FLEXARM_AUTOGRADE=1 (``make test-assignments``, which CI runs) and skips otherwise.
"""
import json
import os
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib import exercises

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import assignments  # noqa: E402

pytest.importorskip("nbgrader")
EXERCISE = re.compile(r"^#+\s*Exercise (\d+)\.(\d+) \(([a-z ]+)\)", re.M)


def _cells(path):
    return json.loads(Path(path).read_text(encoding="utf-8"))["cells"]


def _text(cell):
    return "".join(cell["source"])


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    out = tmp_path_factory.mktemp("assignments")
    assignments.build(out)
    return out


def _release(course, path):
    return _cells(course / "release" / path.stem / path.name)


def _solution_lines(path):
    """Every line of every solution of a course notebook (its <details> blocks and the cells
    tagged solution) that is long enough to be telling and appears nowhere else in it."""
    cells = _cells(path)
    solution, rest = [], []
    for cell in cells:
        text = _text(cell)
        if "solution" in cell["metadata"].get("tags", []):
            solution += text.splitlines()
            continue
        for m in re.finditer(r"<details>.*?</details>", text, re.S):
            solution += m.group(0).splitlines()
        rest += re.sub(r"<details>.*?</details>", "", text, flags=re.S).splitlines()
    rest = {line.strip() for line in rest}
    return {line.strip() for line in solution if len(line.strip()) >= 25 and line.strip() not in rest}


@pytest.mark.parametrize("path", assignments.NOTEBOOKS, ids=lambda p: p.stem)
def test_release_holds_no_line_of_any_solution(course, path):
    lines = _solution_lines(path)
    assert lines, "a course notebook with exercises has solutions"
    release = "\n".join(_text(c) for c in _release(course, path))
    leaked = [line for line in lines if line in release]
    assert leaked == []
    assert "<details" not in release
    assert all(c.get("outputs", []) == [] for c in _release(course, path) if c["cell_type"] == "code")


@pytest.mark.parametrize("path", assignments.NOTEBOOKS, ids=lambda p: p.stem)
def test_every_exercise_is_graded(course, path):
    """Each exercise of the course notebook, found here by its heading: an implement exercise
    has a locked autograded cell that calls a checker and awards points; the other kinds have a
    manually graded answer cell, stubbed in the release."""
    kinds = {f"{m.group(1)}_{m.group(2)}": m.group(3) for c in _cells(path) if c["cell_type"] == "markdown"
             for m in EXERCISE.finditer(_text(c))}
    graded = {c["metadata"]["nbgrader"]["grade_id"]: c for c in _release(course, path)
              if c["metadata"].get("nbgrader", {}).get("grade")}
    assert kinds
    for number, kind in kinds.items():
        if kind == "implement and check":
            cell = graded[f"ex{number}_check"]
            assert cell["cell_type"] == "code" and cell["metadata"]["nbgrader"]["locked"]
            assert re.search(r"exercises\.check_\w+\([A-Za-z_]\w*\)", _text(cell))
            assert cell["metadata"]["nbgrader"]["points"] > 0
        else:
            cell = graded[f"ex{number}_answer"]
            assert cell["cell_type"] == "markdown" and cell["metadata"]["nbgrader"]["solution"]
            assert assignments.TEXT_STUB in _text(cell)
    assert len(graded) == len(kinds)


def test_prediction_is_asked_before_the_answer_shows(course):
    """A predict exercise's answer cell comes before the code cell that reveals the result."""
    seen = 0
    for path in assignments.NOTEBOOKS:
        cells = _release(course, path)
        for i, cell in enumerate(cells):
            for m in EXERCISE.finditer(_text(cell)) if cell["cell_type"] == "markdown" else ():
                if m.group(3) == "predict then run":
                    gid = f"ex{m.group(1)}_{m.group(2)}_answer"
                    answer = next(j for j, c in enumerate(cells)
                                  if c["metadata"].get("nbgrader", {}).get("grade_id") == gid)
                    first_code = next(j for j in range(i + 1, len(cells)) if cells[j]["cell_type"] == "code")
                    assert i < answer < first_code
                    seen += 1
    assert seen >= 7


def test_a_stub_without_its_solution_is_refused():
    nb = {"cells": [{"cell_type": "markdown", "id": "a", "metadata": {},
                     "source": "### Exercise 9.1 (implement and check): x\n<details><summary>S</summary>y</details>"},
                    {"cell_type": "code", "id": "b", "metadata": {}, "outputs": [], "execution_count": None,
                     "source": "my_x = None  # your code here\nexercises.check_x(my_x)"}]}
    with pytest.raises(assignments.AssignmentError, match="stub without"):
        assignments.source_notebook(nb)


def _check_outputs(nb_path):
    """grade_id -> the text printed by each autograded cell of a graded notebook."""
    out = {}
    for cell in _cells(nb_path):
        meta = cell["metadata"].get("nbgrader", {})
        if meta.get("grade") and cell["cell_type"] == "code":
            out[meta["grade_id"]] = "".join("".join(o.get("text", "")) + "".join(o.get("traceback", []))
                                            for o in cell.get("outputs", []))
    return out


@pytest.mark.skipif(os.environ.get("FLEXARM_AUTOGRADE") != "1",
                    reason="runs every notebook twice (minutes): make test-assignments (CI) runs it")
def test_autograde_full_marks_for_the_solutions_zero_for_the_stubs(course):
    scores = assignments.autograde(course)
    for path in assignments.NOTEBOOKS:
        got, top = scores[("instructor", path.stem)]
        # a part of a split notebook may have no implement exercise (06b: one explore exercise,
        # graded by hand): then nothing is autograded
        implement = any(ex["kind"] == "implement and check" for ex in assignments._exercises(_cells(path)))
        assert (top > 0) == implement and got == top, path.stem
        assert scores[("untouched", path.stem)] == (0, top), path.stem
        release = {c["metadata"]["nbgrader"]["grade_id"]: _text(c) for c in _release(course, path)
                   if "nbgrader" in c["metadata"]}
        for student in ("instructor", "untouched"):
            printed = _check_outputs(course / "autograded" / student / path.stem / path.name)
            for gid, text in printed.items():
                if student == "instructor":
                    assert re.match(r"(Exercise [\d.]+: )?Correct\b", text), (path.stem, gid, text)
                    continue
                # the feedback the untouched stub gets is the checker's own message for that stub
                namespace = {"exercises": exercises, "np": np, "fl": fl}
                exec(release[gid.replace("_check", "_answer")], namespace)
                call = re.search(r"exercises\.(check_\w+)\(([A-Za-z_]\w*)\)", release[gid])
                expected = getattr(exercises, call.group(1))(namespace[call.group(2)])
                assert not expected.passed and str(expected) in text, (path.stem, gid)
