"""The students' self-study edition (tools/student_edition.py): what a class launch opens."""
import json
import re
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import student_edition  # noqa: E402


@pytest.fixture(scope="module")
def edition(tmp_path_factory):
    return student_edition.build(tmp_path_factory.mktemp("edition") / "student")


def test_no_output_anywhere_and_solutions_folded(edition):
    for path in student_edition.NOTEBOOKS:
        course = json.loads(path.read_text())["cells"]
        cells = json.loads((edition / path.name).read_text())["cells"]
        assert [c["source"] for c in cells] == [c["source"] for c in course]     # nothing dropped
        solutions = 0
        for cell in cells:
            if cell["cell_type"] != "code":
                continue
            assert cell["outputs"] == [] and cell["execution_count"] is None
            if "solution" in cell["metadata"].get("tags", []):
                assert cell["metadata"]["jupyter"] == {"source_hidden": True, "outputs_hidden": True}
                solutions += 1
        text = "".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
        folded = len(re.findall(r"<details>", text))
        if not path.name.startswith("00"):
            assert solutions + folded > 0


def test_an_earlier_edition_is_replaced_but_nothing_else(tmp_path):
    other = tmp_path / "student"
    other.mkdir()
    (other / "mine.ipynb").write_text("{}")
    with pytest.raises(SystemExit, match="not overwritten"):
        student_edition.build(other)
    assert (other / "mine.ipynb").exists()


def test_the_edition_runs_from_its_own_folder(edition):
    """A student's first notebook runs top to bottom where the edition lies (no path into the
    repository's notebooks/ folder)."""
    path = edition / student_edition.NOTEBOOKS[1].name
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(edition)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert errors == []
    assert any(o.get("output_type") == "stream" for c in nb.cells if c.cell_type == "code" for o in c.outputs)
