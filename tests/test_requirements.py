"""The environment is reproducible: requirements.lock pins every package exactly, the pins of the
direct dependencies lie inside the ranges of requirements.txt, and those ranges have the lower
bounds that `make test-oldest` installs."""
import sys
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from lower_bounds import lower_bounds  # noqa: E402


def _lines(name):
    return [l.split("#", 1)[0].strip() for l in (ROOT / name).read_text().splitlines()
            if l.split("#", 1)[0].strip()]


def test_every_range_is_bounded_both_ways():
    for line in _lines("requirements.txt"):
        req = Requirement(line)
        ops = {s.operator for s in req.specifier}
        assert ops == {">=", "<"}, f"{line}: a range needs a tested lower and an upper bound"


def test_lock_pins_everything_exactly_and_agrees_with_the_ranges():
    pins = {}
    for line in _lines("requirements.lock"):
        req = Requirement(line)
        (spec,) = req.specifier
        assert spec.operator == "==", f"{line}: the lock pins exact versions"
        pins[req.name.lower().replace("_", "-")] = Version(spec.version)
    for line in _lines("requirements.txt"):
        req = Requirement(line)
        name = req.name.lower().replace("_", "-")
        assert name in pins, f"{req.name} is in requirements.txt but not locked"
        assert req.specifier.contains(pins[name]), f"locked {name}=={pins[name]} is outside {line}"
    assert "flexarm-lib" not in pins, "the editable project is not locked"


def test_lower_bounds_are_the_ranges_lower_ends():
    pins = lower_bounds((ROOT / "requirements.txt").read_text())
    assert len(pins) == len(_lines("requirements.txt"))
    for pin, line in zip(pins, _lines("requirements.txt")):
        req = Requirement(line)
        lower = next(s.version for s in req.specifier if s.operator == ">=")
        assert pin == f"{req.name}=={lower}"
    with pytest.raises(SystemExit, match="no lower bound"):
        lower_bounds("numpy\n")


def test_this_environment_is_the_locked_one_or_says_why():
    """In `make setup`'s environment the installed versions are the locked ones (a fresh clone,
    CI and a class launch get the same outputs); in another environment this is skipped."""
    pins = {Requirement(l).name.lower(): Requirement(l).specifier for l in _lines("requirements.lock")}
    from importlib.metadata import version
    if Path(sys.prefix).name != ".venv":
        pytest.skip(f"not the course environment .venv ({sys.prefix}); make test-oldest is another")
    for name in ("numpy", "scipy", "control", "matplotlib", "ipywidgets", "jupyterlab", "nbval"):
        assert pins[name].contains(version(name)), f"{name} {version(name)} is not the locked version"
