"""Slide metadata for the course notebooks (``slideshow.slide_type``), from their structure.

    python tools/slides.py notebooks/[0-9][0-9]*_*.ipynb           # writes the metadata
    python tools/slides.py --check notebooks/[0-9][0-9]*_*.ipynb   # fails if a notebook differs

One rule set, so every deck has the same shape and a lecturer can still edit a cell's type by
hand in JupyterLab (Property Inspector) afterwards:

* the opening cell (title, prerequisites, objectives, time) is the title slide;
* each ``##`` section starts a slide (also when a cell opens with the previous exercise's
  solution), each exercise a sub-slide;
* a markdown cell with a display equation (a derivation) is a sub-slide of its section;
* a code cell that draws a figure is a sub-slide (one figure per slide); other outputs follow
  on the slide they belong to;
* the answer of a "predict then run" exercise (tools/folding.py) is a sub-slide of its own, so
  the class predicts before the next key press shows it;
* verdicts (``**Verdict``) become speaker notes; solutions (``<details>``), the students' stubs
  and the hidden solution cells are skipped; the set-up cell (imports, the model) is a sub-slide
  right after the title slide, so that in RISE the lecturer runs it first and every later code
  cell shown finds what it needs (tests/test_course_structure.py checks that statically);
* "Key takeaways" is the last slide.

Only cell metadata changes; sources and outputs are untouched (nbval is unaffected).
"""
from __future__ import annotations

import re
import sys

import nbrules
from folding import predict_answers


def slide_type(cell: dict, index_of_first_code: int, i: int, answers=()) -> str:
    src = "".join(cell["source"]).lstrip()
    tags = cell.get("metadata", {}).get("tags", [])
    if cell["cell_type"] == "markdown":
        if src.startswith("<details>"):                # a solution; what follows it may be a section
            src = re.sub(r"<details>.*?</details>", "", src, flags=re.S).strip()
            if not src:
                return "skip"
        if i == 0 or re.search(r"^#{1,2} ", src, re.M):
            return "slide"
        if src.startswith("### Exercise"):
            return "subslide"
        if "**Verdict" in src:
            return "notes"
        if "$$" in src:
            return "subslide"
        return "-"
    if i == index_of_first_code:                     # the set-up: RISE shows it after the title
        return "subslide"                             # slide, so the lecturer runs it first
    if "solution" in tags or "# your code here" in src:
        return "skip"
    images = any("image/png" in o.get("data", {}) for o in cell.get("outputs", []))
    return "subslide" if images or i in answers else "-"


def apply(nb: dict) -> dict:
    cells = nb["cells"]
    first_code = next((i for i, c in enumerate(cells) if c["cell_type"] == "code"), -1)
    answers = predict_answers(cells)
    for i, cell in enumerate(cells):
        cell.setdefault("metadata", {})["slideshow"] = {"slide_type": slide_type(cell, first_code, i, answers)}
    return nb


def main(argv: list[str]) -> int:
    return nbrules.run(argv, apply, "slide metadata differs from the rules (run tools/slides.py)")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
