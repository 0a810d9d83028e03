"""One installation (tools/install.sh) for `make setup` and binder/postBuild: neither repeats
its steps, and the script runs them in order for each (checked with a stand-in interpreter that
records what it is asked to do; `make test-binder` runs the real thing in a fresh environment)."""
import os
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tools" / "install.sh"


def _recipe(target):
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    return re.search(rf"^{re.escape(target)}:[^\n]*\n((?:\t[^\n]*\n)+)", text, re.M).group(1)


def test_setup_and_postbuild_call_the_script_and_repeat_none_of_it():
    setup = _recipe("$(STAMP)")
    post = (ROOT / "binder" / "postBuild").read_text(encoding="utf-8")
    assert "bash tools/install.sh $(BIN)/python --lock requirements.lock --editable" in setup
    assert "bash tools/install.sh python --student-edition" in post
    for text in (setup, post):
        for step in ("pip install", "jupyter trust", "overrides.json", "templates/flexarm", "student_edition"):
            assert step not in text, f"{step!r} is repeated outside tools/install.sh"
    assert "tools/install.sh" in (ROOT / "Makefile").read_text().split("$(STAMP):", 1)[1].split("\n")[0], \
        "a change to the script reruns make setup"


def _run(tmp_path, *args):
    """The script with a stand-in interpreter: it logs each call and answers sys.prefix."""
    prefix, log = tmp_path / "prefix", tmp_path / "calls.log"
    fake = tmp_path / "bin" / "python"
    fake.parent.mkdir()
    fake.write_text(f'#!/bin/sh\nif [ "$1" = "-c" ]; then echo "{prefix}"; exit 0; fi\n'
                    f'echo "$(pwd) $*" >> "{log}"\n')
    fake.chmod(0o755)
    done = subprocess.run(["bash", str(SCRIPT), str(fake), *args], capture_output=True, text=True,
                          cwd=tmp_path, env={**os.environ, "PATH": "/usr/bin:/bin"})
    calls = log.read_text().splitlines() if log.exists() else []
    return done, [c.removeprefix(f"{ROOT} ") for c in calls], prefix


def test_make_setup_steps(tmp_path):
    lock = tmp_path / "some.lock"
    lock.write_text("")
    done, calls, prefix = _run(tmp_path, "--lock", "some.lock", "--editable")
    assert done.returncode == 0, done.stderr
    assert calls == ["-m pip install --quiet --upgrade pip", f"-m pip install --quiet -r {lock}",
                     "-m pip install --quiet --no-deps -e .", "-m jupyter trust app/explorer.ipynb"]
    settings = prefix / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
    assert settings.read_bytes() == (ROOT / "config" / "jupyterlab-overrides.json").read_bytes()
    template = prefix / "share" / "jupyter" / "voila" / "templates" / "flexarm"
    assert sorted(p.name for p in template.iterdir()) == sorted(
        p.name for p in (ROOT / "app" / "templates" / "flexarm").iterdir())


def test_postbuild_steps(tmp_path):
    done, calls, prefix = _run(tmp_path, "--student-edition")
    assert done.returncode == 0, done.stderr
    assert calls == ["-m pip install --quiet --no-deps .", "-m jupyter trust app/explorer.ipynb",
                     "tools/student_edition.py"]
    assert (prefix / "share" / "jupyter" / "voila" / "templates" / "flexarm").is_dir()


def test_bad_arguments_are_refused_in_one_line(tmp_path):
    for args, says in (((), "usage"), (("--editable",), "usage"), (("python", "--lock"), "--lock needs a file"),
                       (("python", "--fast"), "unknown option --fast")):
        done = subprocess.run(["bash", str(SCRIPT), *args], capture_output=True, text=True, cwd=tmp_path)
        assert done.returncode == 2 and says in done.stderr, (args, done.stderr)
