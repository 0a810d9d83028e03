"""The environment is reproducible: requirements.lock pins every package exactly, the pins of the
direct dependencies lie inside the ranges of requirements.txt, and those ranges have the lower
bounds that `make test-oldest` installs. The course lock binder/requirements.txt (the student
image) is the part of requirements.lock the course packages need, at the same versions."""
import re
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


# --------------------------------------------------------------------------- the course lock
#: what a student uses (issue 21): the course lock holds these and what they need, nothing else
COURSE = ["numpy", "scipy", "control", "matplotlib", "ipywidgets", "ipykernel", "jupyterlab",
          "jupyterlab-rise", "voila", "nbgitpuller"]
#: what only the development lock has: tests, site, browser, lint
DEV_ONLY = ["pytest", "nbval", "hypothesis", "ruff", "playwright", "jupyter-book", "sphinx"]


def _norm(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins(name):
    pins = {}
    for line in _lines(name):
        req = Requirement(line)
        (spec,) = req.specifier
        assert spec.operator == "==", f"{name}: {line}: a lock pins exact versions"
        pins[_norm(req.name)] = spec.version
    return pins


def test_course_lock_is_exact_and_a_subset_of_the_development_lock_at_the_same_versions():
    assert [l for l in _lines("binder/requirements.txt") if l.startswith("-")] == [], \
        "the course lock includes no other file (it used to pull in the whole development lock)"
    course, dev = _pins("binder/requirements.txt"), _pins("requirements.lock")
    assert set(course) - set(dev) == set(), "in the course lock but not in requirements.lock"
    assert {n: v for n, v in course.items() if dev[n] != v} == {}, "versions differ between the locks"
    assert [n for n in COURSE if _norm(n) not in course] == []
    assert [n for n in DEV_ONLY if _norm(n) in course] == [], "development tools in the student image"


def _closure(roots):
    """Every distribution the roots need, from the installed packages' metadata (markers
    evaluated for this Python; a requirement's extras followed)."""
    from importlib.metadata import requires
    todo, seen = [(r, "") for r in roots], set()
    while todo:
        name, extra = todo.pop()
        if (_norm(name), extra) in seen:
            continue
        seen.add((_norm(name), extra))
        for line in requires(name) or []:
            req = Requirement(line)
            marker = str(req.marker or "")
            if ("extra" in marker) != bool(extra) or (req.marker and not req.marker.evaluate({"extra": extra})):
                continue
            todo += [(req.name, "")] + [(req.name, e) for e in req.extras]
    return {name for name, _ in seen}


def test_course_lock_is_exactly_what_the_course_packages_need():
    """The course lock is complete (nothing a student's package needs is missing: the image
    would pull an unpinned version) and holds nothing else, by the installed metadata."""
    if Path(sys.prefix).name != ".venv":
        pytest.skip(f"needs the development environment .venv, where every locked package is installed ({sys.prefix})")
    assert _closure(COURSE) == set(_pins("binder/requirements.txt"))


def test_development_lock_has_nbgitpuller_in_range():
    assert "nbgitpuller" in _pins("requirements.lock")
    assert any(Requirement(l).name == "nbgitpuller" for l in _lines("requirements.txt"))
