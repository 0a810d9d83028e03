"""The students' self-study edition of the course: the notebooks with no output, solutions folded.

    python tools/student_edition.py            # student/NN_name.ipynb (what a class launch opens)
    python tools/student_edition.py OUT_DIR

``notebooks/`` is the instructor's copy: executed, every output stored (nbval checks them), so a
prediction's answer or a solution's numbers are on the page before a student has thought. This
edition is the same notebooks with every output cleared: a student runs each cell and meets each
result in order. The solutions stay, folded: the ``<details>`` blocks are closed until clicked,
and the cells tagged ``solution`` have their source and output collapsed in JupyterLab
(``jupyter.source_hidden``, ``jupyter.outputs_hidden``). The graded edition, with no solution at
all, is ``tools/assignments.py``. binder/postBuild writes this edition into ``student/``, and the
launch links open it.
"""
from __future__ import annotations

import copy
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from nbrules import course_notebooks  # noqa: E402

NOTEBOOKS = course_notebooks(ROOT / "notebooks")
README = """# The course, students' edition

These notebooks are the course with no output: run each cell (Shift+Enter) from the top, and
predict before you run. Solutions are folded: click "Solution" to open one, or the collapsed
bar of a hidden cell. Start with `00_the_paper.ipynb`. The library is `flexarm_lib` (see the
repository's README); the instructor's executed copy is in `notebooks/`.
"""


def student_notebook(nb: dict) -> dict:
    """One notebook of the edition: outputs cleared, solution cells folded."""
    nb = copy.deepcopy(nb)
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        cell["outputs"], cell["execution_count"] = [], None
        meta = cell.setdefault("metadata", {})
        if "solution" in meta.get("tags", []):
            meta.setdefault("jupyter", {}).update(source_hidden=True, outputs_hidden=True)
    return nb


def build(out: Path = ROOT / "student") -> Path:
    """Write the edition into ``out`` (replacing an earlier one) and return it."""
    if out.exists() and not (out / "README.md").exists():
        raise SystemExit(f"{out} exists and is not a students' edition: not overwritten")
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    (out / "README.md").write_text(README, encoding="utf-8")
    for path in NOTEBOOKS:
        nb = student_notebook(json.loads(path.read_text(encoding="utf-8")))
        (out / path.name).write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return out


if __name__ == "__main__":
    out = build(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "student")
    print(f"students' edition: {len(NOTEBOOKS)} notebooks in {out}")
