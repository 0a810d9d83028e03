"""The nbval sanitize file: what the notebook tests mask, and what they still check.

Runs with a quantised encoder are one realisation of the rounding (notebook 07): their digits
change with the NumPy/SciPy build and with the CPU, so the output of a cell is masked from the
line ``fl.QUANTISED_NOTE`` on. These tests pin that mask to the library's note (so neither can
drift), check that it touches no other number, and that the claims made on those runs stay
outside it, i.e. are compared.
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


def _quantised_mask():
    return [p for p in _patterns("nbval_sanitize.cfg") if "quantised" in p[0]]


def test_mask_starts_at_the_note():
    patterns = _quantised_mask()
    assert len(patterns) == 1
    text = "ideal 1.108\n" + fl.QUANTISED_NOTE + "\nrig 1.529\nrig 2.124\n"
    masked = _sanitize(text, patterns)
    assert masked.startswith("ideal 1.108\n")
    assert "1.529" not in masked and "2.124" not in masked
    assert _sanitize("ideal 1.108\nrig 1.529\n", patterns) == "ideal 1.108\nrig 1.529\n"


def test_mask_spares_every_other_number():
    """Outside a quantised run's output the file leaves the printed numbers alone."""
    patterns = _patterns("nbval_sanitize.cfg")
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for text in _stream_texts(path):
            if fl.QUANTISED_NOTE in text:
                text = text.split(fl.QUANTISED_NOTE)[0]
            assert re.findall(r"\d+\.\d+", _sanitize(text, patterns)) == re.findall(r"\d+\.\d+", text)


def test_claims_on_quantised_runs_are_checked_everywhere():
    """The claims cell of notebook 07 keeps its claims, and only cells that print the note lose
    anything."""
    patterns = _patterns("nbval_sanitize.cfg")
    base = [p for p in patterns if p not in _quantised_mask()]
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
