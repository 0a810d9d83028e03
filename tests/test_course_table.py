"""The README's course table is generated from the notebooks (tools/course_table.py): this test
fails when the README differs, and checks the tool against the notebooks themselves."""
import json
import re
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import course_table  # noqa: E402

#: the course's notebooks, listed here independently of the tool's glob: NN_ or NNb_ (a split)
COURSE_NAME = re.compile(r"^\d\d[a-z]?_\w+\.ipynb$")


def _rows(text):
    return [line for line in text.splitlines() if line.startswith("| `")]


def test_readme_table_is_the_generated_one():
    assert course_table.current() == course_table.table(), \
        "README.md's course table differs from the notebooks: run python tools/course_table.py"


def test_one_row_per_notebook_in_course_order():
    names = sorted(p.name for p in (ROOT / "notebooks").iterdir() if COURSE_NAME.match(p.name))
    rows = _rows(course_table.current())
    assert [r.split("`")[1] for r in rows] == names


@pytest.mark.parametrize("path", course_table.notebooks(), ids=lambda p: p.name)
def test_each_row_says_what_its_notebook_says(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    row = next(r for r in _rows(course_table.current()) if r.startswith(f"| `{path.name}` |"))
    _, name, time, summary, exercises, _ = [c.strip() for c in re.split(r"(?<!\\)\|", row)]
    header = "".join(nb["cells"][0]["source"])
    assert f"**Time:** about {time.removesuffix(' min')} minutes" in header
    assert summary == nb["metadata"]["flexarm"]["summary"].replace("|", "\\|")
    headings = [line for c in nb["cells"] if c["cell_type"] == "markdown"
                for line in "".join(c["source"]).splitlines() if line.startswith("### Exercise ")]
    if not headings:
        assert exercises == "-"
    for line in headings:
        number = line.split()[2]
        title = line.split("): ", 1)[1].strip()
        assert f"{number} {title} (" in exercises, (number, title)


def _course(tmp_path, stems):
    """A copy of the course's notebooks in tmp_path/notebooks under the given names."""
    (tmp_path / "notebooks").mkdir()
    source = course_table.notebooks()
    for stem, src in zip(stems, source):
        shutil.copy(src, tmp_path / "notebooks" / f"{stem}.ipynb")
    return tmp_path


def test_a_split_notebook_gets_its_own_row_and_needs_a_summary(tmp_path):
    root = _course(tmp_path, ["04_first", "04b_second", "05_next"])
    (root / "notebooks" / "README.md").write_text("not a notebook")
    second = root / "notebooks" / "04b_second.ipynb"
    nb = json.loads(second.read_text())
    del nb["metadata"]["flexarm"]
    second.write_text(json.dumps(nb, indent=1))
    with pytest.raises(course_table.CourseTableError, match=r"04b_second.ipynb.*flexarm.summary"):
        course_table.table(root)
    course_table.set_summary(second, "the second half |  of a split notebook")
    rows = _rows(course_table.table(root))
    assert [r.split("`")[1] for r in rows] == ["04_first.ipynb", "04b_second.ipynb", "05_next.ipynb"]
    assert "the second half \\| of a split notebook" in rows[1]


def test_set_summary_changes_the_metadata_only(tmp_path):
    src = course_table.notebooks()[3]
    copy = tmp_path / src.name
    shutil.copy(src, copy)
    course_table.set_summary(copy, "something else")
    before, after = json.loads(src.read_text()), json.loads(copy.read_text())
    assert after["cells"] == before["cells"]
    assert after["metadata"]["flexarm"] == {"summary": "something else"}
    after["metadata"]["flexarm"] = before["metadata"]["flexarm"]
    assert after == before
    # written as nbformat writes a notebook: setting the same summary again is byte for byte a no-op
    course_table.set_summary(copy, before["metadata"]["flexarm"]["summary"])
    assert copy.read_bytes() == src.read_bytes()
    with pytest.raises(course_table.CourseTableError, match="summary is empty"):
        course_table.set_summary(copy, "   ")


def test_check_fails_on_a_readme_that_differs_and_write_repairs_it(tmp_path, monkeypatch, capsys):
    readme = tmp_path / "README.md"
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    readme.write_text(text.replace("| 85 min |", "| 80 min |", 1), encoding="utf-8")
    monkeypatch.setattr(course_table, "README", readme)
    assert course_table.main(["--check"]) == 1
    assert "-| `03_sliding_mode_control.ipynb` | 80 min" in capsys.readouterr().out
    assert course_table.write(readme) is True
    assert readme.read_text(encoding="utf-8") == text
    assert course_table.main(["--check"]) == 0
    readme.write_text("no markers here", encoding="utf-8")
    assert course_table.main(["--check"]) == 2
    assert "course:start" in capsys.readouterr().err
