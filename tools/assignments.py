"""The graded edition of the course (nbgrader), built from the course notebooks themselves.

    python tools/assignments.py                 # out/assignments/release/NN_name/NN_name.ipynb
    python tools/assignments.py --autograde     # and grade two submissions (the check CI runs)

The notebooks in ``notebooks/`` stay the single source. For each of 01-07 this script writes an
nbgrader *source* notebook (the instructor's version, with nbgrader's cell metadata) into
``out/assignments/source/``, then runs ``nbgrader generate_assignment``, which writes the
*release* a student gets into ``out/assignments/release/``. The rules:

* every exercise's solution (its ``<details>`` block, and any cell tagged ``solution``) leaves
  the student's copy; outputs are cleared (nbgrader);
* an **implement and check** exercise becomes an answer cell (the stub the course shows, then
  the course's solution between ``### BEGIN SOLUTION`` and ``### END SOLUTION``, which the
  release drops) and an autograded, locked test cell that calls the exercise's checker from
  ``flexarm_lib.exercises``, prints its feedback and awards the points when it passes;
* a **derive**, **predict then run** or **explore** exercise gets a manually graded answer cell
  (the course's solution text in the instructor's version, "Your answer here." in the
  release). A prediction's answer cell comes right after the question, before the cell that
  reveals the result; the others take the place of the solution.

``--autograde`` then submits two copies of every assignment, the instructor's version (student
``instructor``) and the untouched release (student ``untouched``), runs ``nbgrader autograde``
and prints the autograded scores; ``tests/test_assignments.py`` checks them (full marks, zero)
and that the feedback in the graded notebooks is the checkers' own message.
"""
from __future__ import annotations

import copy
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from folding import EXERCISE  # the exercise heading, one pattern for the tools
from nbrules import course_notebooks

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "out" / "assignments"
NOTEBOOKS = [p for p in course_notebooks(ROOT / "notebooks") if not p.name.startswith("00")]
DETAILS = re.compile(r"<details>\s*<summary>.*?</summary>(.*?)</details>", re.S)
STUB = "# your code here"
CHECK = re.compile(r"^exercises\.(check_\w+)\((\w+)\)\s*$", re.M)
#: Points per exercise kind: an implement exercise is checked by the machine; the others are
#: read by the lecturer (a derivation is worth more than a prediction).
POINTS = {"implement and check": 3, "derive": 2, "predict then run": 1, "explore": 1}
TEXT_STUB = "Your answer here."


class AssignmentError(RuntimeError):
    """A notebook whose exercises do not follow the course's structure, said in one line."""


def _cell(kind: str, text: str, nbgrader: dict | None = None, cell_id: str | None = None, **meta) -> dict:
    cell = {"cell_type": kind, "id": cell_id or nbgrader["grade_id"].replace("_", "-"),
            "metadata": dict(meta), "source": text}
    if nbgrader is not None:
        cell["metadata"]["nbgrader"] = {"schema_version": 3, "task": False, **nbgrader}
    if kind == "code":
        cell.update(outputs=[], execution_count=None)
    return cell


def _exercises(cells: list[dict]) -> list[dict]:
    """The exercises in order: number, kind, the index of the cell holding the heading, and the
    text of the solution (the first <details> block after the heading)."""
    found, pending = [], []
    for i, cell in enumerate(cells):
        if cell["cell_type"] != "markdown":
            continue
        text = "".join(cell["source"])
        marks = sorted([(m.start(), "heading", m) for m in EXERCISE.finditer(text)]
                       + [(m.start(), "details", m) for m in DETAILS.finditer(text)], key=lambda t: t[0])
        for _, what, m in marks:
            if what == "heading":
                ex = {"number": f"{m.group(1)}.{m.group(2)}", "kind": m.group(3), "cell": i}
                found.append(ex)
                pending.append(ex)
            elif pending:
                pending.pop(0)["solution"] = m.group(1).strip()
    missing = [ex["number"] for ex in found if "solution" not in ex]
    if missing:
        raise AssignmentError(f"exercises without a <details> solution: {', '.join(missing)}")
    unknown = [ex["number"] for ex in found if ex["kind"] not in POINTS]
    if unknown:
        raise AssignmentError(f"exercises of an unknown kind: {', '.join(unknown)}")
    return found


def _implement_cells(stub: str, solution: str, number: str) -> list[dict]:
    """The answer cell and the autograded test cell of one implement-and-check exercise."""
    check = CHECK.search(stub)
    sol_check = CHECK.search(solution)
    if not check or not sol_check or check.group(1) != sol_check.group(1):
        raise AssignmentError(f"exercise {number}: the stub and the solution must end by calling the "
                              "same exercises.check_...(name)")
    checker, mine, theirs = check.group(1), check.group(2), sol_check.group(2)
    body = stub[:check.start()].rstrip()
    answer = re.sub(rf"\b{theirs}\b", mine, solution[:sol_check.start()].rstrip())
    gid = "ex" + number.replace(".", "_")
    return [
        _cell("code", f"{body}\n### BEGIN SOLUTION\n{answer}\n### END SOLUTION",
              {"grade": False, "solution": True, "locked": False, "grade_id": f"{gid}_answer"}),
        _cell("code", f"feedback = exercises.{checker}({mine})\nprint(feedback)\n"
                      "assert feedback.passed, feedback.message",
              {"grade": True, "solution": False, "locked": True, "grade_id": f"{gid}_check",
               "points": POINTS["implement and check"]}),
    ]


def _answer_cell(ex: dict) -> dict:
    gid = "ex" + ex["number"].replace(".", "_")
    text = f"**Your answer to exercise {ex['number']}:**\n\n### BEGIN SOLUTION\n{ex['solution']}\n### END SOLUTION"
    return _cell("markdown", text, {"grade": True, "solution": True, "locked": False,
                                     "grade_id": f"{gid}_answer", "points": POINTS[ex["kind"]]})


def source_notebook(nb: dict) -> dict:
    """The nbgrader source (instructor's version) of one course notebook."""
    nb = copy.deepcopy(nb)
    cells = nb["cells"]
    exercises = _exercises(cells)
    by_heading: dict[int, list[dict]] = {}
    for ex in exercises:
        by_heading.setdefault(ex["cell"], []).append(ex)
    queue = list(exercises)                       # the exercise each <details> block answers
    out: list[dict] = []
    i = 0
    while i < len(cells):
        cell = cells[i]
        text = "".join(cell["source"])
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and STUB in text:
            sol = next((j for j in range(i + 1, len(cells))
                        if "solution" in cells[j]["metadata"].get("tags", [])), None)
            heading = ([ex for ex in exercises if ex["cell"] < i] or [None])[-1]
            if sol is None or heading is None or heading["kind"] != "implement and check":
                raise AssignmentError(f"cell {i}: a stub without its implement exercise and solution cell")
            out += _implement_cells(text, "".join(cells[sol]["source"]), heading["number"])
            i += 1
            continue
        if cell["cell_type"] == "code":
            if "solution" not in tags:                       # a solution's computation leaves
                out.append(_cell("code", text, cell_id=cell["id"], **cell["metadata"]))
            i += 1
            continue
        pieces, last = [], 0
        for m in DETAILS.finditer(text):
            pieces.append(("text", text[last:m.start()]))
            pieces.append(("details", None))
            last = m.end()
        pieces.append(("text", text[last:]))
        for k, (what, piece) in enumerate(pieces):
            if what == "text":
                if piece.strip():
                    out.append(_cell("markdown", piece.strip() + "\n", cell_id=f"{cell['id']}-{k}" if k else cell["id"],
                                     **cell["metadata"]))
                continue
            ex = queue.pop(0)
            if ex["kind"] in ("derive", "explore"):
                out.append(_answer_cell(ex))
        for ex in by_heading.get(i, []):
            if ex["kind"] == "predict then run":
                out.append(_answer_cell(ex))
        i += 1
    nb["cells"] = out
    return nb


def _nbgrader(out: Path, *args: str) -> None:
    exe = Path(sys.executable).with_name("nbgrader")
    if not exe.exists():
        raise AssignmentError("nbgrader is not installed in this environment (make setup installs it)")
    # nbgrader runs the `alembic` command of its own environment to set up the gradebook
    env = {**os.environ, "PATH": f"{exe.parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    subprocess.run([str(exe), *args, "--log-level=WARN"], cwd=out, check=True, env=env)


def build(out: Path = OUT) -> Path:
    """Write the sources and generate the releases; return the course directory."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    (out / "nbgrader_config.py").write_text(
        "# written by tools/assignments.py\n"
        "c = get_config()  # noqa: F821\n"
        f"c.CourseDirectory.root = {str(out)!r}\n"
        "c.CourseDirectory.course_id = 'flexarm'\n"
        "c.ClearSolutions.code_stub = {'python': ''}\n"
        f"c.ClearSolutions.text_stub = {TEXT_STUB!r}\n"
        "c.ExecutePreprocessor.timeout = 900\n")
    for path in NOTEBOOKS:
        nb = source_notebook(json.loads(path.read_text(encoding="utf-8")))
        dst = out / "source" / path.stem / path.name
        dst.parent.mkdir(parents=True)
        dst.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        _nbgrader(out, "generate_assignment", path.stem, "--force")
    return out


def autograde(out: Path = OUT) -> dict[tuple[str, str], tuple[float, float]]:
    """Submit the instructor's version and the untouched release of each assignment, autograde
    them, and return (student, assignment) -> (autograded score, autograded maximum)."""
    import warnings

    from nbgrader.api import Gradebook

    for path in NOTEBOOKS:
        for student, origin in (("instructor", "source"), ("untouched", "release")):
            dst = out / "submitted" / student / path.stem
            dst.mkdir(parents=True, exist_ok=True)
            shutil.copy(out / origin / path.stem / path.name, dst / path.name)
    for path in NOTEBOOKS:
        _nbgrader(out, "autograde", path.stem, "--create", "--force")
    scores = {}
    with warnings.catch_warnings(), Gradebook(f"sqlite:///{out / 'gradebook.db'}") as gb:
        warnings.simplefilter("ignore")           # SQLAlchemy's notes on nbgrader's own queries
        for path in NOTEBOOKS:
            for student in ("instructor", "untouched"):
                sub = gb.find_submission(path.stem, student)
                scores[(student, path.stem)] = (sub.code_score, sub.max_code_score)
    return scores


def main(argv: list[str]) -> int:
    try:
        out = build()
        print(f"assignments: {len(NOTEBOOKS)} releases in {out / 'release'}")
        if "--autograde" in argv:
            for (student, name), (score, top) in sorted(autograde(out).items()):
                print(f"{name:32s} {student:10s} autograded {score:g} of {top:g}")
    except (AssignmentError, subprocess.CalledProcessError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
