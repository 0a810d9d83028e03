"""The verdict scoreboard has one source (flexarm_lib.scoreboard): the README's table and
notebook 00's are that source's, and this test fails when either differs."""
import json
import pathlib
import re

import flexarm_lib as fl

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _readme_block() -> str:
    text = (ROOT / "README.md").read_text()
    return re.search(r"<!-- site: scoreboard -->\n(.*?)\n<!-- site: end scoreboard -->", text,
                     re.S).group(1)


def test_readme_scoreboard_is_the_library_one():
    assert _readme_block().strip() == fl.scoreboard.markdown().strip()


def test_notebook_00_displays_the_library_scoreboard():
    cells = json.loads((ROOT / "notebooks" / "00_the_paper.ipynb").read_text())["cells"]
    code = [c for c in cells if c["cell_type"] == "code" and "scoreboard.markdown" in "".join(c["source"])]
    assert len(code) == 1, "notebook 00 shows the scoreboard from fl.scoreboard, in one cell"
    shown = "".join("".join(o.get("data", {}).get("text/markdown", ""))
                    for o in code[0].get("outputs", []))
    assert shown.strip() == fl.scoreboard.markdown(links=True).strip()
    # no second, hand-written copy of the table in the markdown
    for c in cells:
        if c["cell_type"] == "markdown":
            assert "| claim" not in "".join(c["source"])


def test_every_notebook_with_a_verdict_is_on_the_scoreboard():
    named = {nb for _, _, places in fl.scoreboard.ROWS for nb, _ in places}
    assert {"02", "03", "04", "05", "06", "07"} <= named
    for nb in named:
        assert (ROOT / "notebooks" / f"{fl.scoreboard.NOTEBOOKS[nb]}.ipynb").exists()


def test_every_place_names_a_section_of_that_notebook():
    """A row's "04b, section 4.7" is a section heading of that notebook (a split or a renumbering
    that leaves a row pointing at the wrong part fails here)."""
    for claim, _, places in fl.scoreboard.ROWS:
        for nb, section in places:
            number = section.removeprefix("section").strip()
            cells = json.loads((ROOT / "notebooks" / f"{fl.scoreboard.NOTEBOOKS[nb]}.ipynb").read_text())["cells"]
            text = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
            assert not number or re.search(rf"^#+ {re.escape(number)} ", text, re.M), (claim, nb, section)
