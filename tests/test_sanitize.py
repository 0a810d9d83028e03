"""The nbval sanitize files: what `make test-oldest` masks, and what it still checks.

Runs with a quantised encoder are one realisation of the rounding (notebook 07): their digits
hold on the lock file's builds only, so under the lower bounds of requirements.txt the output of
a cell is masked from the line ``fl.QUANTISED_NOTE`` on. These tests pin that mask to the
library's note (so neither can drift) and check that the claims made on those runs stay outside
it, i.e. are compared in every environment.
"""
import json
import pathlib
import re

from nbval.plugin import get_sanitize_patterns

import flexarm_lib as fl

TESTS = pathlib.Path(__file__).parent
NOTEBOOKS = TESTS.parent / "notebooks"


def _patterns(*names):
    return [p for name in names for p in get_sanitize_patterns((TESTS / name).read_text())]


def _sanitize(text, patterns):
    for regex, replace in patterns:          # as nbval applies them
        text = re.sub(regex, replace, text)
    return text


def _stream_texts(path):
    for cell in json.loads(path.read_text())["cells"]:
        text = "".join("".join(o.get("text", "")) for o in cell.get("outputs", [])
                       if o.get("output_type") == "stream")
        if text:
            yield text


def test_builds_mask_starts_at_the_note():
    patterns = _patterns("nbval_sanitize_builds.cfg")
    assert len(patterns) == 1
    text = "ideal 1.108\n" + fl.QUANTISED_NOTE + "\nrig 1.529\nrig 2.124\n"
    masked = _sanitize(text, patterns)
    assert masked.startswith("ideal 1.108\n")
    assert "1.529" not in masked and "2.124" not in masked
    assert _sanitize("ideal 1.108\nrig 1.529\n", patterns) == "ideal 1.108\nrig 1.529\n"


def test_base_file_masks_no_number():
    """The file every environment uses leaves the printed numbers alone."""
    patterns = _patterns("nbval_sanitize.cfg")
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for text in _stream_texts(path):
            assert re.findall(r"\d+\.\d+", _sanitize(text, patterns)) == re.findall(r"\d+\.\d+", text)


def test_claims_on_quantised_runs_are_checked_everywhere():
    """Under the lower bounds the claims cell of notebook 07 keeps its claims, and only cells that
    print the note lose anything."""
    base = _patterns("nbval_sanitize.cfg")
    patterns = base + _patterns("nbval_sanitize_builds.cfg")
    kept = []
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for text in _stream_texts(path):
            masked = _sanitize(text, patterns)
            assert masked == _sanitize(text, base) or fl.QUANTISED_NOTE in text
            kept.append(masked)
    kept = "\n".join(kept)
    for claim in ("all eight cases meet both targets: True", "largest ratio below 2: True",
                  "closest case, seeds 1-3: within 2x of the ideal: True | below SMC: True"):
        assert claim in kept
