"""Fold the answer of every "predict then run" exercise until the student asks for it.

    python tools/folding.py notebooks/[0-9][0-9]*_*.ipynb           # writes the metadata
    python tools/folding.py --check notebooks/[0-9][0-9]*_*.ipynb   # fails if a notebook differs

A predict exercise is found by its heading (``### Exercise N.M (predict then run)``); its answer
is the first code cell after the heading: the cell whose output the student is asked to
predict. The notebooks are stored executed (nbval checks those outputs), so that output is
folded, not removed, in each place a student meets it:

* JupyterLab: ``metadata.jupyter.outputs_hidden`` (a click on the collapsed bar, or running the
  cell, shows it);
* the site: the ``hide-output`` tag (myst-nb prints a closed "Show code cell output" toggle,
  which paper does not print, so the handout does not give the answer away either);
* the decks: ``tools/slides.py`` puts the cell on a sub-slide of its own (the next key press).

Only cell metadata changes; sources and outputs are untouched (nbval is unaffected).
"""
from __future__ import annotations

import re
import sys

import nbrules

EXERCISE = re.compile(r"^#+\s*Exercise (\d+)\.(\d+) \(([a-z ]+)\)", re.M)
TAG = "hide-output"


def predict_answers(cells: list[dict]) -> dict[int, str]:
    """Index of each predict exercise's answer cell -> the exercise number ("3.3")."""
    found = {}
    for i, cell in enumerate(cells):
        if cell["cell_type"] != "markdown":
            continue
        for m in EXERCISE.finditer("".join(cell["source"])):
            if m.group(3) != "predict then run":
                continue
            answer = next((j for j in range(i + 1, len(cells)) if cells[j]["cell_type"] == "code"), None)
            if answer is None:
                raise SystemExit(f"exercise {m.group(1)}.{m.group(2)}: no code cell after it to fold")
            found[answer] = f"{m.group(1)}.{m.group(2)}"
    return found


def apply(nb: dict) -> dict:
    cells = nb["cells"]
    answers = predict_answers(cells)
    for i, cell in enumerate(cells):
        if cell["cell_type"] != "code":
            continue
        meta = cell.setdefault("metadata", {})
        tags = [t for t in meta.get("tags", []) if t != TAG]
        jupyter = {k: v for k, v in meta.get("jupyter", {}).items() if k != "outputs_hidden"}
        if i in answers:
            tags.append(TAG)
            jupyter["outputs_hidden"] = True
        for key, value in (("tags", tags), ("jupyter", jupyter)):
            if value:
                meta[key] = value
            else:
                meta.pop(key, None)
    return nb


def main(argv: list[str]) -> int:
    return nbrules.run(argv, apply, "predict answers not folded as the rules say (run tools/folding.py)")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
