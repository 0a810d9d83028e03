"""Alt text for the notebooks' figures, applied when the course is published.

The texts live in ``book/alt_text.yml``, keyed by notebook (file stem) and cell id; the notebooks
are not edited. :func:`apply` copies a text into a notebook's cell metadata as myst-nb reads it
(``mystnb: image: alt:``) and into each PNG output's metadata (for the slide decks). Loaded as a
Sphinx extension (``book/_config.yml``, ``sphinx.local_extensions``), it does so for every
notebook page while the site is read, and stops the build when a figure has no text.
"""
from __future__ import annotations

import copy
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "book" / "alt_text.yml"
IMAGE_TYPES = ("image/png", "image/jpeg", "image/svg+xml")


def load_table(path: Path = TABLE) -> dict[str, dict[str, str]]:
    """notebook stem -> cell id -> alt text (whitespace folded)."""
    import yaml

    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    return {stem: {str(cell): " ".join(str(text).split()) for cell, text in (cells or {}).items()}
            for stem, cells in raw.items()}


def figure_cells(nb: dict) -> dict[str, int]:
    """cell id -> number of image outputs, for every cell of the notebook that shows one."""
    found = {}
    for cell in nb.get("cells", []):
        n = sum(any(t in out.get("data", {}) for t in IMAGE_TYPES) for out in cell.get("outputs", []))
        if n:
            found[cell.get("id", "")] = n
    return found


def problems(nb: dict, stem: str, table: dict | None = None) -> list[str]:
    """What keeps the notebook's figures from having alt text: a figure without an entry, an
    entry for a cell that shows no figure (stale), an empty text."""
    table = load_table() if table is None else table
    texts = table.get(stem, {})
    cells = figure_cells(nb)
    out = [f"{stem}: cell {cid or '(no id)'} shows a figure but book/alt_text.yml has no text for it"
           for cid in cells if cid not in texts]
    out += [f"{stem}: book/alt_text.yml has a text for cell {cid}, which shows no figure"
            for cid in texts if cid not in cells]
    out += [f"{stem}: the alt text of cell {cid} is empty" for cid, t in texts.items() if not t.strip()]
    return out


def apply(nb: dict, stem: str, table: dict | None = None) -> dict:
    """A copy of the notebook with every figure's alt text in its cell and output metadata."""
    table = load_table() if table is None else table
    texts = table.get(stem, {})
    nb = copy.deepcopy(nb)
    for cell in nb.get("cells", []):
        text = texts.get(cell.get("id", ""))
        if text is None:
            continue
        meta = cell.setdefault("metadata", {})
        meta.setdefault("mystnb", {}).setdefault("image", {})["alt"] = text
        for out in cell.get("outputs", []):
            for mime in IMAGE_TYPES:
                if mime in out.get("data", {}):
                    out.setdefault("metadata", {}).setdefault(mime, {})["alt"] = text
    return nb


# ------------------------------------------------------------------------- Sphinx extension
def _source_read(app, docname: str, source: list[str]) -> None:
    path = Path(app.env.doc2path(docname))
    if path.suffix != ".ipynb":
        return
    from sphinx.errors import ExtensionError

    nb = json.loads(source[0])
    table = app.env.flexarm_alt_table
    missing = problems(nb, path.stem, table)
    if missing:
        raise ExtensionError("; ".join(missing))
    source[0] = json.dumps(apply(nb, path.stem, table), ensure_ascii=False)


def setup(app):
    def _load(app_, env, *args):
        env.flexarm_alt_table = load_table()
    app.connect("env-before-read-docs", _load)
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": False, "parallel_write_safe": True}
