"""The command line shared by the tools that rewrite notebooks by rules (tidy_notebooks.py,
folding.py, slides.py): ``tool.py [--check] NOTEBOOK...``.

Each notebook is read, passed through the tool's ``apply(nb) -> nb``, and written back in
nbformat's layout (one-space indent, UTF-8) if it changed; with ``--check`` nothing is written and
the exit code is 1 when a notebook differs from what the rules give (the tests run that).

It also names the course's notebooks, once: :data:`NOTEBOOK_GLOB` (the tools, the tests and the
Makefile's ``NOTEBOOK_GLOB``, which ``tests/test_course_structure.py`` holds equal to it).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

#: The course notebooks in ``notebooks/``: ``NN_name.ipynb``, and the second part ``NNb_name.ipynb``
#: of a notebook split in two (the first part keeps ``NN_name``). Sorted by name, a second part
#: comes right after its first part (``_`` sorts before ``b``).
NOTEBOOK_GLOB = "[0-9][0-9]*_*.ipynb"


def course_notebooks(folder: Path) -> list[Path]:
    """The course notebooks of ``folder`` (the repository's ``notebooks/``), in course order."""
    return sorted(Path(folder).glob(NOTEBOOK_GLOB))


def run(argv: list[str], apply: Callable[[dict], dict], stale_message: str) -> int:
    check = "--check" in argv
    stale = []
    for path in (Path(a) for a in argv if a != "--check"):
        text = path.read_text(encoding="utf-8")
        new = json.dumps(apply(json.loads(text)), indent=1, ensure_ascii=False) + "\n"
        if new != text:
            stale.append(str(path))
            if not check:
                path.write_text(new, encoding="utf-8")
    if check and stale:
        print(f"{stale_message}:", ", ".join(stale))
        return 1
    return 0
