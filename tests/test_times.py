"""Honest times: each notebook's header states the course's estimate of the time it takes, and
the 100-minute limit; a notebook over it says how to split it.

The estimate: about 80 words of markdown a minute, 1.5 minutes per code cell a student runs
(the hidden solution cells excluded), and per exercise derive 10, predict 5, implement 15,
explore 10 minutes; rounded to 5 minutes."""
import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from nbrules import course_notebooks  # noqa: E402

NOTEBOOKS = course_notebooks(ROOT / "notebooks")
KINDS = {"derive": 10, "predict": 5, "implement": 15, "explore": 10}
LIMIT = 100


def estimate(path: Path) -> tuple[int, int, int, int]:
    """(reading, code, exercises, total) minutes, the total rounded to 5."""
    cells = json.loads(path.read_text())["cells"]
    words = sum(len("".join(c["source"]).split()) for c in cells if c["cell_type"] == "markdown")
    code = sum(1 for c in cells if c["cell_type"] == "code" and "solution" not in c["metadata"].get("tags", []))
    exercises = 0
    for c in cells:
        if c["cell_type"] == "markdown":
            for m in re.finditer(r"### Exercise \d+\.\d+ \(([^)]*)\)", "".join(c["source"])):
                exercises += next(v for k, v in KINDS.items() if k in m.group(1))
    total = words / 80 + 1.5 * code + exercises
    return round(words / 80), round(1.5 * code), exercises, 5 * round(total / 5)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_header_states_the_estimate_and_the_limit(path):
    header = "".join(json.loads(path.read_text())["cells"][0]["source"])
    m = re.search(r"\*\*Time:\*\* about (\d+) minutes", header)
    assert m, "the opening cell states a time"
    *_, total = estimate(path)
    assert abs(int(m.group(1)) - total) <= 5, f"header says {m.group(1)}, the estimate is {total}"
    assert f"{LIMIT} minutes" in header, "the header names the course's limit"
    if total > LIMIT:
        assert "two sittings" in header, "a notebook over the limit says where to split it"


def test_the_estimate_can_fail():
    fake = {"cells": [{"cell_type": "markdown", "metadata": {}, "source": ["word " * 8000]},
                      {"cell_type": "code", "metadata": {}, "source": ["1"], "outputs": []}]}
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "99_x.ipynb"
        p.write_text(json.dumps(fake))
        assert estimate(p) == (100, 2, 0, 100)


def test_readme_course_table_gives_the_same_times():
    readme = (ROOT / "README.md").read_text()
    for path in NOTEBOOKS:
        m = re.search(rf"\| `{path.name}` \| (\d+) min \|", readme)
        assert m, path.name
        assert int(m.group(1)) == estimate(path)[3], path.name
