"""Tidy executed notebooks in place, so that re-executing one changes only what it shows.

``make notebooks`` runs this after nbconvert. It removes what changes at every run and tells a
reader nothing: the ``execution`` timestamps that nbconvert writes into each cell's metadata,
and the split of one cell's printed text into several stream outputs (print and flush timing).

Usage: ``python tools/tidy_notebooks.py notebooks/*.ipynb`` (``--check`` only reports).
"""
from __future__ import annotations

import sys

import nbrules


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
    return nbrules.run(argv, tidy, "not tidy (run python tools/tidy_notebooks.py on them)")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
