"""Tidy executed notebooks in place, so that re-executing one changes only what it shows.

``make notebooks`` runs this after nbconvert. It removes what changes at every run and tells a
reader nothing: the ``execution`` timestamps that nbconvert writes into each cell's metadata,
and the split of one cell's printed text into several stream outputs (print and flush timing).

Usage: ``python tools/tidy_notebooks.py notebooks/*.ipynb`` (``--check`` only reports).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def tidy(nb: dict) -> dict:
    """Return ``nb`` without execution timestamps and with consecutive stream outputs joined."""
    for cell in nb.get("cells", []):
        cell.get("metadata", {}).pop("execution", None)
        if cell.get("cell_type") != "code":
            continue
        joined = []
        for out in cell.get("outputs", []):
            prev = joined[-1] if joined else None
            if (out.get("output_type") == "stream" and prev is not None
                    and prev.get("output_type") == "stream" and prev.get("name") == out.get("name")):
                prev["text"] = "".join(prev["text"]) + "".join(out["text"])
                continue
            joined.append(out)
        for out in joined:
            if out.get("output_type") == "stream" and isinstance(out.get("text"), str):
                out["text"] = out["text"].splitlines(keepends=True)
        cell["outputs"] = joined
    return nb


def main(argv: list[str]) -> int:
    check = "--check" in argv
    paths = [Path(a) for a in argv if a != "--check"]
    untidy = []
    for path in paths:
        text = path.read_text(encoding="utf-8")
        new = json.dumps(tidy(json.loads(text)), indent=1, ensure_ascii=False) + "\n"
        if new != text:
            untidy.append(str(path))
            if not check:
                path.write_text(new, encoding="utf-8")
    if check and untidy:
        print("not tidy (run python tools/tidy_notebooks.py on them):", ", ".join(untidy))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
