"""Check a non-editable install of flexarm_lib (``pip install .``), as a hub's image has it.

    python tools/check_install.py REPO [--lock binder/requirements.txt]

Run with the environment's Python from a directory outside the repository (``make test-binder``
does so from a fresh temporary folder): the library must be imported from site-packages, not
from a ``flexarm_lib/`` folder in reach, carry the JSON files of REPO/data byte for byte, load
every parameter set and run every scenario of the paper. With ``--lock``, the environment must
hold exactly the packages of that lock at its versions, plus flexarm_lib (the student image
holds only the course lock). Exits 1 with one line per failure.
"""
from __future__ import annotations

import argparse
import math
import re
import sys
import sysconfig
from importlib import metadata
from pathlib import Path


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def check_environment(lock: Path) -> list[str]:
    """Differences between the installed distributions and the lock (pip's own tools aside)."""
    pinned = {}
    for line in lock.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = line.split("==")
            pinned[_norm(name)] = version.strip()
    installed = {_norm(d.metadata["Name"]): d.version for d in metadata.distributions()}
    for tool in ("pip", "setuptools", "wheel"):
        installed.pop(tool, None)
    problems = []
    if installed.pop("flexarm-lib", None) is None:
        problems.append("flexarm_lib is not installed")
    for name in sorted(set(pinned) | set(installed)):
        if name not in installed:
            problems.append(f"{name}=={pinned[name]} of {lock.name} is not installed")
        elif name not in pinned:
            problems.append(f"{name}=={installed[name]} is installed but not in {lock.name}")
        elif installed[name] != pinned[name]:
            problems.append(f"{name} is {installed[name]}, {lock.name} pins {pinned[name]}")
    return problems


def check_package(repo: Path) -> list[str]:
    import flexarm_lib as fl
    from flexarm_lib import parameters

    problems = []
    where = Path(fl.__file__).resolve()
    site_packages = Path(sysconfig.get_paths()["purelib"]).resolve()
    if where.parent != site_packages / "flexarm_lib":
        problems.append(f"flexarm_lib was imported from {where.parent}, not from the install in {site_packages}")
    dist = metadata.distribution("flexarm_lib")
    if (dist.read_text("direct_url.json") or "").find('"editable": true') >= 0:
        problems.append("flexarm_lib is an editable install (a hub's persistent home hides its source)")
    shipped = parameters.DATA_DIR
    if shipped != where.parent / "data":
        problems.append(f"the data are read from {shipped}, not from the package folder {where.parent / 'data'}")
    source = sorted(p.name for p in (repo / "data").glob("*.json"))
    copies = sorted(p.name for p in shipped.glob("*.json"))
    if copies != source:
        problems.append(f"the package ships {copies}, data/ has {source}")
    for name in set(copies) & set(source):
        if (shipped / name).read_bytes() != (repo / "data" / name).read_bytes():
            problems.append(f"the package's {name} differs from data/{name}")
    sets = fl.available_parameter_sets()
    if not sets:
        problems.append("no parameter set found")
    for name in sets:
        p = fl.load_parameters(name)
        if not (p.length > 0 and math.isfinite(p.omega1)):
            problems.append(f"parameter set {name} loaded as {p}")
    scenarios = fl.scenario_names()
    if sorted(scenarios) != ["fig3", "fig4", "fig5", "fig6"]:
        problems.append(f"scenarios {scenarios}, expected the paper's fig3 ... fig6")
    for name in scenarios:
        r = fl.run_scenario(name)
        tip = abs(r.tip).max()
        if not math.isfinite(tip) or tip > 1.0:
            problems.append(f"scenario {name}: the tip left the arm's reach ({tip} m)")
    print(f"flexarm_lib {dist.version} from {where.parent}: {len(sets)} parameter sets "
          f"({', '.join(sets)}), {len(scenarios)} scenarios run, data = {shipped}")
    return problems


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("repo", type=Path, help="the repository the package was installed from")
    ap.add_argument("--lock", type=Path, help="the environment must hold exactly this lock (+ flexarm_lib)")
    args = ap.parse_args(argv)
    problems = check_environment(args.lock) if args.lock else []
    problems += check_package(args.repo.resolve())
    for line in problems:
        print(f"error: {line}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
