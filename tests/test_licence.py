"""The course says who may reuse it and how to cite it: LICENSE (BSD-3-Clause, the code),
LICENSE-content (CC BY 4.0, the text and figures), the licence in pyproject.toml, and a
CITATION.cff valid against the Citation File Format 1.2.0 schema that names the paper by the
title notebook 00 gives it.

tests/schemas/cff-1.2.0.schema.json is the schema published with CFF 1.2.0
(https://citation-file-format.github.io/1.2.0/schema.json, as shipped in cffconvert 2.0.0), an
independent source of what a valid file is.
"""
import json
import re
import tomllib
from pathlib import Path

import jsonschema
import yaml

ROOT = Path(__file__).resolve().parents[1]


def _cff():
    return yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


def _words(text):
    """Text with markdown emphasis and quotes dropped and whitespace folded."""
    return " ".join(re.sub(r'[*_"]', " ", text).split())


def _markdown_of_notebook_00():
    nb = json.loads((ROOT / "notebooks" / "00_the_paper.ipynb").read_text(encoding="utf-8"))
    return _words(" ".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"))


def test_citation_file_is_valid_cff_1_2_0():
    schema = json.loads((ROOT / "tests" / "schemas" / "cff-1.2.0.schema.json").read_text())
    data = _cff()
    assert data["cff-version"] == "1.2.0"
    validator = jsonschema.Draft7Validator(schema, format_checker=jsonschema.FormatChecker())
    errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(data)]
    assert errors == []
    # the schema is strict enough to catch a reference without authors (so the check can fail)
    broken = dict(data, references=[{"type": "article", "title": "x"}])
    assert not validator.is_valid(broken)


def test_citation_names_the_paper_as_the_notebooks_do_and_invents_nothing():
    refs = _cff()["references"]
    (paper,) = [r for r in refs if r["type"] == "article"]
    # the title as notebook 00 and the README give it
    assert _words(paper["title"]) in _markdown_of_notebook_00()
    assert _words(paper["title"]) in _words((ROOT / "README.md").read_text(encoding="utf-8"))
    assert "Letter to the Editor" in paper["notes"]
    # what the repository does not know is said to be unknown, not made up
    for field in ("journal", "year", "volume", "doi", "start", "end"):
        assert field not in paper, f"{field} is not known to the repository"
    assert [a.get("name", "") for a in paper["authors"]] == ["Unknown (not recorded in this repository)"]
    assert "authors are unknown" in (ROOT / "CITATION.cff").read_text()


def test_licences_in_files_and_in_pyproject_agree():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "BSD-3-Clause"
    assert set(project["license-files"]) == {"LICENSE", "LICENSE-content"}
    code = (ROOT / "LICENSE").read_text()
    assert code.startswith("BSD 3-Clause License") and "Neither the name of the copyright holder" in code
    content = (ROOT / "LICENSE-content").read_text()
    assert "Attribution 4.0 International" in content and "creativecommons.org/licenses/by/4.0" in content
    assert set(_cff()["license"]) == {"BSD-3-Clause", "CC-BY-4.0"}


def test_site_footer_states_both_licences():
    footer = yaml.safe_load((ROOT / "book" / "_config.yml").read_text())["html"]["extra_footer"]
    assert "BSD-3-Clause" in footer and "CC BY 4.0" in footer
