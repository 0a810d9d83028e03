#!/usr/bin/env bash
# The course's installation, in one place: `make setup` and binder/postBuild both run it, so a
# laptop's .venv and a class image (BinderHub, repo2docker, a JupyterHub) get the same steps.
#
#   bash tools/install.sh PYTHON [--lock FILE] [--editable] [--student-edition]
#
# PYTHON is the interpreter of the environment to install into (.venv/bin/python, or `python`
# on a repo2docker image). In that order:
#   --lock FILE        pip itself upgraded, then the exact versions of FILE (make setup:
#                      requirements.lock; repo2docker has installed binder/requirements.txt already)
#   the library        `pip install --no-deps .`; with --editable linked to this clone (make setup)
#                      instead: a hub that mounts a persistent home over the image's home hides an
#                      editable install's source, and the package carries its data (flexarm_lib/data)
#   the course's settings, into that environment's prefix: JupyterLab's overrides (no news feed,
#                      no update check: config/jupyterlab-overrides.json), the offline Voila
#                      template (app/templates/flexarm), and the explorer page trusted
#   --student-edition  the students' edition in student/ (tools/student_edition.py: no outputs,
#                      solutions folded), what a class's launch link opens (binder/postBuild)
# Run it from anywhere: it works in the repository it belongs to.
set -euo pipefail
if [ $# -lt 1 ] || [[ "$1" == -* ]]; then
  echo "usage: bash tools/install.sh PYTHON [--lock FILE] [--editable] [--student-edition]" >&2
  exit 2
fi
python=$1; shift
lock="" editable="" student=""
while [ $# -gt 0 ]; do
  case "$1" in
    --lock) [ $# -ge 2 ] || { echo "install.sh: --lock needs a file" >&2; exit 2; }; lock=$2; shift 2 ;;
    --editable) editable="-e"; shift ;;
    --student-edition) student=1; shift ;;
    *) echo "install.sh: unknown option $1 (--lock FILE, --editable, --student-edition)" >&2; exit 2 ;;
  esac
done
# paths given relative to where it was called from, made absolute before the cd below
case "$python" in */*) python=$(cd "$(dirname "$python")" && pwd)/$(basename "$python") ;; esac
if [ -n "$lock" ]; then
  lock=$(cd "$(dirname "$lock")" && pwd)/$(basename "$lock")
fi
cd "$(dirname "$0")/.."
if [ -n "$lock" ]; then
  "$python" -m pip install --quiet --upgrade pip
  "$python" -m pip install --quiet -r "$lock"
fi
"$python" -m pip install --quiet --no-deps $editable .
prefix=$("$python" -c "import sys; print(sys.prefix)")
mkdir -p "$prefix/share/jupyter/lab/settings" "$prefix/share/jupyter/voila/templates"
cp config/jupyterlab-overrides.json "$prefix/share/jupyter/lab/settings/overrides.json"
rm -rf "$prefix/share/jupyter/voila/templates/flexarm"
cp -r app/templates/flexarm "$prefix/share/jupyter/voila/templates/flexarm"
"$python" -m jupyter trust app/explorer.ipynb
if [ -n "$student" ]; then
  "$python" tools/student_edition.py
fi
