"""The guides under docs/ (the README's "Where to read on"): the site publishes every one, the
README links every one, and the Python the library guide shows runs as written."""
import re
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md"))
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _python_blocks(path):
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


def test_every_guide_is_a_page_of_the_site_and_linked_from_the_readme():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text(encoding="utf-8"))
    files = [entry["file"] for entry in toc["chapters"]]
    assert {"library", "extending", "limits", "teaching", "maintaining"} <= {p.stem for p in PAGES}
    for page in PAGES:
        assert f"docs/{page.stem}" in files, f"{page.name} is not in book/_toc.yml"
        assert f"](docs/{page.name})" in README, f"the README does not link {page.name}"
        assert page.read_text(encoding="utf-8").startswith("# "), f"{page.name} has no title"


def test_links_between_pages_and_images_resolve():
    for page in PAGES + [ROOT / "README.md"]:
        for target in re.findall(r"\]\(([^)#\s]+)\)", page.read_text(encoding="utf-8")):
            if not re.match(r"https?://", target):
                assert (page.parent / target).exists(), f"{page.name}: {target} does not exist"


def test_the_readme_is_short():
    """About 150 lines, in which the layout is reached before line 130 (it was at line 532)."""
    lines = README.splitlines()
    assert len(lines) <= 170, f"README.md has {len(lines)} lines: move detail to a page in docs/"
    assert next(i for i, line in enumerate(lines) if line == "## Layout") < 130


def test_the_library_guide_runs_as_written():
    blocks = _python_blocks(ROOT / "docs" / "library.md")
    assert len(blocks) == 1, "the guide shows one batch"
    namespace = {}
    exec(blocks[0], namespace)
    steps = namespace["steps"]
    # the grid the block asks for: 3 Taylor orders x guard or not x 3 deltas
    assert steps["est_overshoot"].shape == (3, 2, 3)
    assert np.all(np.isfinite(steps["est_overshoot"]))
    # the guard holds the estimate at a step: never a larger overshoot than without it
    guarded, free = steps.sel(jump_threshold=0.05), steps.sel(jump_threshold=None)
    assert np.all(guarded["est_overshoot"] <= free["est_overshoot"] * (1 + 1e-9) + 1e-12)

