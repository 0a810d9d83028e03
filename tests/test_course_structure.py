"""Every notebook of the course is a lesson: an opening cell (prerequisites, objectives, time),
numbered exercises of several kinds each followed by a solution in a <details> block, and a
closing takeaways cell. A new notebook cannot skip any of it: this test reads every notebook in
notebooks/."""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from nbrules import NOTEBOOK_GLOB, course_notebooks  # noqa: E402

NOTEBOOKS = course_notebooks(ROOT / "notebooks")
KINDS = ("derive", "predict then run", "implement and check", "explore")
EXERCISE = re.compile(r"^#+\s*Exercise (\d+)\.(\d+) \(([a-z ]+)\)", re.M)


def cells(path):
    return json.loads(path.read_text(encoding="utf-8"))["cells"]


def source(cell):
    return "".join(cell["source"])


def _first_part(path):
    """The first part of a split notebook's second part (04b_x -> 04_...), None for a first part."""
    if path.name[2] == "_":
        return None
    return next(p for p in NOTEBOOKS if p.name.startswith(path.name[:2] + "_"))


def test_the_course_has_its_notebooks():
    names = [p.name[:2] for p in NOTEBOOKS if p.name[2] == "_"]
    assert names == [f"{i:02d}" for i in range(len(names))], names
    assert len(names) >= 7
    # a notebook split in two: NN_name (first part) and NNb_name right after it (the guide)
    for i, path in enumerate(NOTEBOOKS):
        if path.name[2] != "_":
            assert re.fullmatch(r"\d\db_[a-z0-9_]+\.ipynb", path.name), path.name
            assert NOTEBOOKS[i - 1].name.startswith(path.name[:2] + "_"), path.name


def test_the_notebook_glob_finds_second_parts(tmp_path):
    for name in ("04_a.ipynb", "04b_b.ipynb", "05_c.ipynb", "10_d.ipynb", "explorer.ipynb", "4_x.ipynb",
                 "04_a.md"):
        (tmp_path / name).write_text("{}")
    assert [p.name for p in course_notebooks(tmp_path)] == ["04_a.ipynb", "04b_b.ipynb", "05_c.ipynb", "10_d.ipynb"]


def test_one_notebook_glob_for_tools_tests_and_makefile():
    """tools/nbrules.py's NOTEBOOK_GLOB is the only glob of the course notebooks: the Makefile
    defines the same one, and no tool or test keeps the old one that misses the NNb_ parts."""
    make = (ROOT / "Makefile").read_text(encoding="utf-8")
    assert re.search(r"^NOTEBOOK_GLOB\s*:?=\s*(\S+)\s*$", make, re.M).group(1) == NOTEBOOK_GLOB
    old = "[0-9][0-9]" + "_*.ipynb"                  # built here so this file does not match itself
    files = [ROOT / "Makefile", *(ROOT / "tools").glob("*.py"), *(ROOT / "tests").glob("*.py")]
    assert [p.name for p in files if old in p.read_text(encoding="utf-8")] == []
    # and no second copy of the glob: only nbrules.py defines it
    copies = [p.name for p in files if p.suffix == ".py" and f'"{NOTEBOOK_GLOB}"' in p.read_text(encoding="utf-8")]
    assert copies == ["nbrules.py"], copies


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_opening_cell(path):
    first = next(c for c in cells(path) if c["cell_type"] == "markdown")
    text = source(first)
    assert text.startswith("# "), "the first markdown cell carries the title"
    assert "**Prerequisites:**" in text
    assert "**After this notebook you can**" in text
    objectives = re.findall(r"^\d+\. ", text.split("**After this notebook you can**")[1], re.M)
    assert 3 <= len(objectives) <= 5, f"{len(objectives)} objectives"
    assert re.search(r"\*\*Time:\*\* about \d+ minutes", text)
    if not path.name.startswith("00"):
        assert "00_the_paper.ipynb" in text, "link the paper's notebook"
    first = _first_part(path)
    if first is not None:
        prerequisites = text.split("**Prerequisites:**")[1].split("\n\n")[0]
        assert f"({first.name})" in prerequisites, "a second part lists its first part as a prerequisite"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_takeaways_at_the_end(path):
    md = [source(c) for c in cells(path) if c["cell_type"] == "markdown"]
    assert any("## Key takeaways" in m for m in md[-2:]), "a 'Key takeaways' cell closes the notebook"


def _exercise_headings(path):
    """The markdown of the notebook in order (code cells stand as a marker between them) and its
    exercise headings."""
    text = "\n".join(source(c) if c["cell_type"] == "markdown" else "<code cell>" for c in cells(path))
    return text, list(EXERCISE.finditer(text))


@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if not p.name.startswith("00")],
                         ids=lambda p: p.name)
def test_exercises_numbered_with_solutions(path):
    number = int(path.name[:2])
    text, found = _exercise_headings(path)
    assert found, "every part has exercises"
    assert all(int(m.group(1)) == number for m in found), [m.group(0) for m in found]
    # the numbering runs on across the parts of a split notebook (4.1-4.3 in 04, 4.4-4.5 in 04b),
    # and the parts together have at least four exercises of three kinds
    parts = [p for p in NOTEBOOKS if p.name[:2] == path.name[:2]]
    before = sum(len(_exercise_headings(p)[1]) for p in parts[:parts.index(path)])
    assert [int(m.group(2)) for m in found] == list(range(before + 1, before + len(found) + 1)), \
        "numbered 1, 2, 3, ... in order"
    everything = [m for p in parts for m in _exercise_headings(p)[1]]
    assert len(everything) >= 4, f"{len(everything)} exercises"
    kinds = {m.group(3) for m in everything}
    assert kinds <= set(KINDS), kinds - set(KINDS)
    assert len(kinds) >= 3, f"only {kinds}"
    # each exercise is followed, before the next one, by a <details> solution
    ends = [m.start() for m in found[1:]] + [len(text)]
    for m, end in zip(found, ends):
        assert re.search(r"<details>\s*<summary>Solution</summary>", text[m.end():end]), \
            f"{m.group(0)} has no <details> solution before the next exercise"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_solution_code_is_the_code_that_runs(path):
    """Code shown in a <details> solution is run, verbatim, by a code cell after it (nbval then
    checks its output), so the solution a student reads cannot drift from the checked one."""
    cs = cells(path)
    for i, c in enumerate(cs):
        if c["cell_type"] != "markdown" or "<details>" not in source(c):
            continue
        for block in re.findall(r"```python\n(.*?)```", source(c), re.S):
            later = [source(d) for d in cs[i + 1:i + 3] if d["cell_type"] == "code"]
            assert any(block.strip() in code for code in later), \
                f"{path.name} cell {i}: the solution code is not run by the next code cell"


@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if not p.name.startswith("00")],
                         ids=lambda p: p.name)
def test_student_stubs_run_and_say_not_yet_implemented(path):
    """Each implement-and-check exercise leaves a stub that runs (no NotImplementedError, so
    nbval passes) and whose stored checker output says 'Not yet implemented'."""
    cs = cells(path)
    for c in cs:
        if c["cell_type"] == "code":
            assert "NotImplementedError" not in source(c)
    stubs = [c for c in cs if c["cell_type"] == "code" and "exercises.check_" in source(c)
             and "solution" not in json.dumps(c["metadata"])]
    solved = [c for c in cs if c["cell_type"] == "code" and "exercises.check_" in source(c)
              and "solution" in c["metadata"].get("tags", [])]
    assert len(stubs) == len(solved), "every stub has a solution cell that runs its checker"
    for c in stubs:
        text = json.dumps(c["outputs"])
        assert "Not yet implemented" in text
    for c in solved:
        assert "Correct." in json.dumps(c["outputs"])
        assert c["metadata"].get("jupyter", {}).get("source_hidden") is True


def test_no_file_points_to_shared():
    """A user's clone has no shared folder beside it (the team's notes live there): no tracked
    file may point to it (CI's own script may). The path is built here so this file does not
    match itself."""
    needle = "/".join(["..", "shared"])
    out = subprocess.run(["git", "grep", "-l", "-I", needle, "--", ".", ":!.ci"],
                         cwd=ROOT, capture_output=True, text=True)
    if out.returncode not in (0, 1):
        pytest.skip("not a git checkout")
    assert out.stdout.split() == []


def test_every_module_declares_its_public_names():
    """__all__ in each module lists exactly the public functions, classes and constants it defines."""
    import ast
    import importlib
    lib = Path(__file__).resolve().parents[1] / "flexarm_lib"
    for path in sorted(lib.glob("*.py")):
        if path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text())
        defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))
                   and not n.name.startswith("_")}
        module = importlib.import_module(f"flexarm_lib.{path.stem}")
        assert hasattr(module, "__all__"), path.name
        assert all(hasattr(module, n) for n in module.__all__), path.name
        if path.stem != "__main__":
            assert defined <= set(module.__all__), (path.name, defined - set(module.__all__))


def _markdown_lines(path):
    for i, cell in enumerate(cells(path)):
        if cell["cell_type"] == "markdown":
            yield i, source(cell).split("\n")


def math_faults(path):
    """Two ways a formula turns into raw TeX on the site, the slides and the PDFs (markdown reads
    it before MathJax does): a line inside inline math that begins with '+ ', '- ' or '* ' (a list
    item), and a display block '$$' glued to the line above (it stays inside the paragraph)."""
    found = []
    for i, lines in _markdown_lines(path):
        dollars = 0
        for j, line in enumerate(lines):
            if dollars % 2 == 1 and re.match(r"\s*[-+*] ", line):
                found.append(f"cell {i} line {j + 1}: starts a list item inside inline math")
            above = lines[j - 1].strip() if j else ""
            if line.strip().startswith("$$") and above and not above.endswith("$$"):
                found.append(f"cell {i} line {j + 1}: display math with no blank line above")
            dollars += line.replace("$$", "").count("$")
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_math_survives_markdown(path):
    assert math_faults(path) == []


def test_math_rules_find_the_faults():
    """The rule above, on the two faults it is there for (so that it can fail)."""
    import tempfile
    bad = {"cells": [{"cell_type": "markdown", "metadata": {}, "source":
                      "text $a\n+ b$ and\nthen\n$$x$$\n"}]}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "99_bad.ipynb"
        path.write_text(json.dumps(bad))
        found = math_faults(path)
    assert len(found) == 2 and "line 2: starts a list item" in found[0] and "line 4: display" in found[1]


def test_notebooks_are_tidy():
    """Stored notebooks carry no execution timestamps (make notebooks runs tools/tidy_notebooks.py)."""
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "tidy_notebooks.py"), "--check",
                          *map(str, NOTEBOOKS), str(ROOT / "app" / "explorer.ipynb")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout


def _predict_answers(path):
    """(exercise, answer cell) of every predict exercise, found here by its heading: the answer is
    the first code cell after the heading."""
    cs = cells(path)
    for i, cell in enumerate(cs):
        if cell["cell_type"] == "markdown":
            for m in EXERCISE.finditer(source(cell)):
                if m.group(3) == "predict then run":
                    yield f"{m.group(1)}.{m.group(2)}", next(c for c in cs[i + 1:] if c["cell_type"] == "code")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_predict_answers_are_folded(path):
    """A student predicts before the answer shows: its output is folded in JupyterLab, on the
    site (hide-output) and in the deck (a sub-slide of its own); the output is still stored, so
    nbval checks it."""
    for number, cell in _predict_answers(path):
        meta = cell["metadata"]
        assert cell["outputs"], number
        assert meta.get("jupyter", {}).get("outputs_hidden") is True, f"{number}: open in JupyterLab"
        assert "hide-output" in meta.get("tags", []), f"{number}: open on the site and in the handout"
        assert meta.get("slideshow", {}).get("slide_type") == "subslide", f"{number}: on the question's slide"


def test_course_has_predict_exercises():
    assert sum(1 for p in NOTEBOOKS for _ in _predict_answers(p)) >= 7


@pytest.mark.parametrize("tool", ["folding.py", "slides.py"])
def test_notebook_metadata_follows_the_rules(tool):
    """The folding and slide metadata are what the tools' rules give (make notebooks writes them):
    a hand edit or a new cell without them fails here."""
    out = subprocess.run([sys.executable, str(ROOT / "tools" / tool), "--check", *map(str, NOTEBOOKS)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("tool,key", [("folding.py", "jupyter"), ("slides.py", "slideshow")])
def test_metadata_check_finds_a_hand_edit(tmp_path, tool, key):
    nb = json.loads(NOTEBOOKS[3].read_text(encoding="utf-8"))
    answers = [c for c in nb["cells"] if c["metadata"].get("jupyter", {}).get("outputs_hidden")]
    answers[0]["metadata"].pop(key)
    path = tmp_path / NOTEBOOKS[3].name
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    check = [sys.executable, str(ROOT / "tools" / tool), "--check", str(path)]
    assert subprocess.run(check, capture_output=True).returncode == 1
    subprocess.run([sys.executable, str(ROOT / "tools" / tool), str(path)], check=True)
    assert subprocess.run(check, capture_output=True).returncode == 0
    assert json.loads(path.read_text(encoding="utf-8")) == json.loads(NOTEBOOKS[3].read_text(encoding="utf-8"))


def _names(src):
    """(names a cell defines, names it reads) from its Python source (magics dropped)."""
    import ast
    tree = ast.parse("\n".join(ln for ln in src.splitlines() if not ln.lstrip().startswith(("%", "!"))))
    defined, read = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            (defined if isinstance(node.ctx, (ast.Store, ast.Del)) else read).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            defined |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, ast.arg):
            defined.add(node.arg)
    return defined, read


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_live_slideshow_needs_no_skipped_cell(path):
    """RISE runs only the cells it shows: no code cell shown in the slideshow may read a name that
    only a skipped cell (a solution, a stub) defines, or the lecturer meets a NameError."""
    shown_defs, skipped_defs, missing = set(), set(), []
    for i, cell in enumerate(cells(path)):
        if cell["cell_type"] != "code":
            continue
        defined, read = _names(source(cell))
        if cell["metadata"]["slideshow"]["slide_type"] == "skip":
            skipped_defs |= defined
            continue
        missing += [f"cell {i}: {n}" for n in sorted((read - defined - shown_defs) & skipped_defs)]
        shown_defs |= defined
    assert missing == []


def test_set_up_cell_comes_right_after_the_title():
    for path in NOTEBOOKS:
        cs = cells(path)
        first = next(c for c in cs if c["cell_type"] == "code")
        assert first["metadata"]["slideshow"]["slide_type"] == "subslide", path.name
        assert cs.index(first) == 1, path.name


def test_live_slideshow_check_finds_a_missing_set_up(tmp_path):
    code = lambda src, kind: {"cell_type": "code", "metadata": {"slideshow": {"slide_type": kind}},  # noqa: E731
                              "source": src, "outputs": [], "execution_count": None}
    path = tmp_path / "99_x.ipynb"
    path.write_text(json.dumps({"cells": [code("import numpy as np\nx = np.pi", "skip"),
                                          code("print(x, np.e)", "-")]}))
    with pytest.raises(AssertionError, match="cell 1: np"):
        test_live_slideshow_needs_no_skipped_cell(path)


def test_the_book_lists_every_notebook_in_order():
    """The site's table of contents (book/_toc.yml) has every course notebook, in course order."""
    import yaml
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text(encoding="utf-8"))
    listed = [ch["file"] for ch in toc["chapters"] if ch["file"].startswith("notebooks/")]
    assert listed == [f"notebooks/{p.stem}" for p in NOTEBOOKS]
