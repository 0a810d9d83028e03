"""Print requirements.txt with every range replaced by its lower bound (``numpy>=2.0,<3`` ->
``numpy==2.0``): the oldest environment the ranges promise, which ``make test-oldest`` builds
and tests. Usage: python tools/lower_bounds.py requirements.txt"""
import re
import sys


def lower_bounds(text: str) -> list[str]:
    pins = []
    for line in text.splitlines():
        spec = line.split("#", 1)[0].strip()
        if not spec:
            continue
        m = re.fullmatch(r"([A-Za-z0-9_.\-\[\]]+)\s*>=\s*([^,\s]+)(\s*,\s*<\s*[^,\s]+)?", spec)
        if not m:
            raise SystemExit(f"requirements.txt: {spec!r} has no lower bound 'name>=x,<y'")
        pins.append(f"{m.group(1)}=={m.group(2)}")
    return pins


if __name__ == "__main__":
    print("\n".join(lower_bounds(open(sys.argv[1]).read())))
