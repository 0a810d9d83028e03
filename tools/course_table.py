"""The README's course table, generated from the notebooks (one row per notebook).

    python tools/course_table.py            # writes the table between the README's markers
    python tools/course_table.py --check    # exit 1, with a diff, when the README's table differs
    python tools/course_table.py --summary notebooks/04b_x.ipynb "what it teaches"
                                            # sets a notebook's one-line summary (metadata only)

Each row comes from the notebook itself: the file name, the time its opening cell states
("**Time:** about N minutes"), the one-line summary in its metadata (``flexarm.summary``, set
with ``--summary``: the cells and outputs are left as they are) and its exercise headings
("### Exercise N.M (kind): title"). Every ``notebooks/NN*_*.ipynb`` is a row, so the second half
of a split notebook (``04b_*.ipynb``) has one as soon as it exists (and a summary).
``tests/test_course_table.py`` fails when the README's table is not this one.
"""
from __future__ import annotations

import difflib
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from nbrules import NOTEBOOK_GLOB  # noqa: E402  (the course's one glob of its notebooks)

README = ROOT / "README.md"
START, END = "<!-- course:start -->", "<!-- course:end -->"
TIME = re.compile(r"\*\*Time:\*\* about (\d+) minutes")
EXERCISE = re.compile(r"^### Exercise (\d+\.\d+) \(([^)]*)\):\s*(.+?)\s*$", re.M)
#: an exercise's kind as the table writes it
KINDS = {"implement and check": "implement, checked", "predict then run": "predict"}
HEADER = ["| notebook | time | what it teaches | exercises |", "|---|---|---|---|"]


class CourseTableError(RuntimeError):
    """A notebook the table cannot describe, or a README without the markers; said in one line."""


def notebooks(root: Path = ROOT) -> list[Path]:
    """The course's notebooks, in course order (``04_`` before ``04b_`` before ``05_``)."""
    return sorted((root / "notebooks").glob(NOTEBOOK_GLOB))


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def row(path: Path) -> str:
    """One notebook's row: file, stated time, summary, exercises (``-`` when there are none)."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    cells = nb["cells"]
    time = TIME.search("".join(cells[0]["source"])) if cells else None
    if time is None:
        raise CourseTableError(f"{path.name}: its opening cell states no '**Time:** about N minutes'")
    summary = nb.get("metadata", {}).get("flexarm", {}).get("summary", "").strip()
    if not summary:
        raise CourseTableError(f"{path.name}: no one-line summary in its metadata (flexarm.summary); "
                               f"set one with: python tools/course_table.py --summary {path.as_posix()} \"...\"")
    exercises = [f"{num} {title} ({KINDS.get(kind, kind)})"
                 for c in cells if c["cell_type"] == "markdown"
                 for num, kind, title in EXERCISE.findall("".join(c["source"]))]
    return (f"| `{path.name}` | {time.group(1)} min | {_cell(summary)} | "
            f"{_cell(', '.join(exercises)) if exercises else '-'} |")


def table(root: Path = ROOT) -> str:
    """The whole table, header included, one row per notebook of :func:`notebooks`."""
    paths = notebooks(root)
    if not paths:
        raise CourseTableError(f"no notebook matches notebooks/{NOTEBOOK_GLOB}")
    return "\n".join(HEADER + [row(p) for p in paths])


def _split(text: str) -> tuple[str, str, str]:
    if text.count(START) != 1 or text.count(END) != 1 or text.index(START) > text.index(END):
        raise CourseTableError(f"README.md must hold the markers {START} and {END} once each, in that order")
    head, rest = text.split(START)
    body, tail = rest.split(END)
    return head, body, tail


def current(readme: Path | None = None) -> str:
    """The table as the README has it now (between the markers)."""
    return _split((readme or README).read_text(encoding="utf-8"))[1].strip("\n")


def write(readme: Path | None = None, root: Path = ROOT) -> bool:
    """Write the table into the README; True when it changed."""
    readme = readme or README
    text = readme.read_text(encoding="utf-8")
    head, _, tail = _split(text)
    new = f"{head}{START}\n{table(root)}\n{END}{tail}"
    if new != text:
        readme.write_text(new, encoding="utf-8")
    return new != text


def set_summary(path: Path, summary: str) -> None:
    """Set ``metadata.flexarm.summary`` of one notebook, leaving every cell and output as it is
    (the file is written as nbformat writes it: one-space indent, sorted keys)."""
    summary = " ".join(summary.split())
    if not summary:
        raise CourseTableError("the summary is empty: give one line saying what the notebook teaches")
    nb = json.loads(path.read_text(encoding="utf-8"))
    nb.setdefault("metadata", {}).setdefault("flexarm", {})["summary"] = summary
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False, sort_keys=True) + "\n", encoding="utf-8")


def main(argv: list[str]) -> int:
    try:
        if argv[:1] == ["--summary"] and len(argv) == 3:
            set_summary(Path(argv[1]), argv[2])
            return 0
        if argv == ["--check"]:
            have, want = current(), table()
            if have == want:
                return 0
            sys.stdout.writelines(difflib.unified_diff(
                (have + "\n").splitlines(True), (want + "\n").splitlines(True),
                "README.md (course table)", "from the notebooks"))
            print("README.md's course table differs from the notebooks: run python tools/course_table.py",
                  file=sys.stderr)
            return 1
        if argv == []:
            print("README.md: course table " + ("updated" if write() else "unchanged"))
            return 0
    except (CourseTableError, OSError, json.JSONDecodeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("usage: python tools/course_table.py [--check | --summary NOTEBOOK TEXT]", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
