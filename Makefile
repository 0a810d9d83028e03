# The course's commands. Only Python 3.11 and make are needed: every target creates the
# virtual environment in .venv when it is missing or out of date, with the exact versions of
# requirements.lock (the same outputs every semester). requirements.txt keeps the ranges, for
# people who install into their own environment; `make test-oldest` tests their lower bounds.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LAB_PORT ?= 8888
APP_PORT ?= 8866
export MPLBACKEND := Agg
# nbval on the notebooks against their stored outputs (every environment runs the same check)
NBVAL_COMMON = -q --nbval --nbval-current-env -p no:cacheprovider notebooks
NBVAL_ARGS = $(NBVAL_COMMON) --nbval-sanitize-with tests/nbval_sanitize.cfg
# the course notebooks: NN_name and the second part NNb_name of a split one (tools/nbrules.py's
# NOTEBOOK_GLOB, which tests/test_course_structure.py holds equal to this)
NOTEBOOK_GLOB := [0-9][0-9]*_*.ipynb

.PHONY: setup lab test unit lint nbval notebooks bench app clean lock lock-course test-oldest site slides handout \
	test-binder test-install assignments test-assignments

setup: $(STAMP)

LAB_SETTINGS := $(VENV)/share/jupyter/lab/settings/overrides.json

VOILA_TEMPLATE := $(VENV)/share/jupyter/voila/templates/flexarm

## tools/install.sh is the one installation, binder/postBuild runs it too: here the lock's exact
## versions, the library linked (editable) to this clone, the course's Lab settings
## ($(LAB_SETTINGS)), its Voila template ($(VOILA_TEMPLATE)) and the trusted explorer page.
$(STAMP): tools/install.sh requirements.lock pyproject.toml config/jupyterlab-overrides.json $(wildcard app/templates/flexarm/*)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	bash tools/install.sh $(BIN)/python --lock requirements.lock --editable
	touch $(STAMP)

## Open the course in JupyterLab on localhost (works as root too, as on CI machines): the whole
## repository is reachable (README, data/, app/), and the course opens on its first notebook.
## The news feed and update check are off (config/jupyterlab-overrides.json): the course is offline.
LAB_FLAGS = --ip=127.0.0.1 --no-browser --allow-root --ServerApp.root_dir=. \
	--LabApp.default_url=/lab/tree/notebooks/00_the_paper.ipynb

lab: $(STAMP)
	MPLBACKEND= $(BIN)/jupyter lab --port=$(LAB_PORT) $(LAB_FLAGS)

## The delta/frequency explorer as a standalone page (Voila) on localhost, for a lecture.
## voila.json (read from this folder) preheats a kernel, so the page shows at once and again after
## each reload, and selects the template of app/templates/flexarm, which fetches nothing from outside.
app: $(STAMP)
	MPLBACKEND= $(BIN)/voila app/explorer.ipynb --port=$(APP_PORT)

## Publishing, offline (tools/publish.py; JavaScript from book/package-lock.json via npm ci):
## the static course site, one reveal.js deck per notebook, and a PDF per notebook.
## `make site REPO_URL=https://github.com/OWNER/REPO HUB_URL=https://hub.example.edu` adds
## Binder and JupyterHub (nbgitpuller) launch buttons to every notebook page.
site: $(STAMP)
	$(BIN)/python tools/publish.py site

slides: $(STAMP)
	$(BIN)/python tools/publish.py slides

handout: $(STAMP)
	$(BIN)/python tools/publish.py handout

## The graded edition (nbgrader, tools/assignments.py): the instructor's sources and the students'
## releases of notebooks 01-07 in out/assignments/. test-assignments also grades two submissions
## of each (the solutions: full marks; the untouched release: zero), which runs every notebook twice.
assignments: $(STAMP)
	$(BIN)/python tools/assignments.py

test-assignments: $(STAMP)
	FLEXARM_AUTOGRADE=1 $(BIN)/python -m pytest -q tests/test_assignments.py

## What repo2docker (BinderHub, a JupyterHub image) does with binder/, in a fresh environment
## .venv-binder: the course lock (binder/requirements.txt), then postBuild's `pip install .`; the
## environment must hold exactly that lock plus the library, which must load every parameter set
## and run every scenario from outside the repository (tools/check_install.py); then nbval there
## (pytest and nbval added at the development lock's versions for the test only).
BINDER := .venv-binder
test-binder:
	rm -rf $(BINDER) && $(PYTHON) -m venv $(BINDER)
	$(BINDER)/bin/python -m pip install --quiet --upgrade pip
	cd binder && ../$(BINDER)/bin/python -m pip install --quiet -r requirements.txt
	PATH=$(CURDIR)/$(BINDER)/bin:$$PATH bash binder/postBuild
	tmp=$$(mktemp -d) && cd $$tmp && $(CURDIR)/$(BINDER)/bin/python $(CURDIR)/tools/check_install.py \
		$(CURDIR) --lock $(CURDIR)/binder/requirements.txt; rc=$$?; rm -rf $$tmp; exit $$rc
	$(BINDER)/bin/python -m pip install --quiet -c requirements.lock pytest nbval
	$(BINDER)/bin/python -m pytest $(NBVAL_ARGS)

## `pip install .` alone (not editable; its dependencies at the lock's versions) into a fresh
## environment .venv-install, as a hub administrator adds the library to an existing image;
## then, from a temporary folder outside the repository, every parameter set and scenario.
INSTALL := .venv-install
test-install:
	rm -rf $(INSTALL) && $(PYTHON) -m venv $(INSTALL)
	$(INSTALL)/bin/python -m pip install --quiet --upgrade pip
	$(INSTALL)/bin/python -m pip install --quiet -c requirements.lock .
	tmp=$$(mktemp -d) && cd $$tmp && $(CURDIR)/$(INSTALL)/bin/python $(CURDIR)/tools/check_install.py \
		$(CURDIR); rc=$$?; rm -rf $$tmp; exit $$rc

## Refresh the course lock binder/requirements.txt from requirements.lock (after `make lock`):
## the student's packages and what they need, at the development lock's versions.
COURSE_PACKAGES := numpy scipy control matplotlib ipywidgets ipykernel jupyterlab jupyterlab-rise voila nbgitpuller
lock-course:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -c requirements.lock $(COURSE_PACKAGES)
	{ grep '^#' binder/requirements.txt; .venv-lock/bin/python -m pip freeze; } > .venv-lock/course.txt
	mv .venv-lock/course.txt binder/requirements.txt && rm -rf .venv-lock

## Every test: the lint (ruff, configured in pyproject.toml), the library's docstring examples
## (doctests), library unit and property tests, then the notebooks against their stored outputs.
test: $(STAMP)
	$(BIN)/ruff check --quiet .
	$(BIN)/python -m pytest -q --doctest-modules flexarm_lib
	$(BIN)/python -m pytest tests -q
	$(BIN)/python -m pytest $(NBVAL_ARGS)

unit: $(STAMP)
	$(BIN)/python -m pytest -q --doctest-modules flexarm_lib
	$(BIN)/python -m pytest tests -q

lint: $(STAMP)
	$(BIN)/ruff check .

nbval: $(STAMP)
	$(BIN)/python -m pytest $(NBVAL_ARGS)

## Re-execute every notebook in place (after a library change), top to bottom.
## No widget state is stored: an explorer shows a still and a "run the notebook" line until run.
## tools/tidy_notebooks.py then drops the execution timestamps (diff noise), tools/folding.py
## folds the answers of predict exercises, tools/slides.py writes the slide metadata.
notebooks: $(STAMP)
	cd notebooks && for nb in *.ipynb; do \
		../$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
		--ExecutePreprocessor.store_widget_state=False "$$nb" || exit 1; done
	$(BIN)/python tools/tidy_notebooks.py notebooks/*.ipynb
	$(BIN)/python tools/folding.py notebooks/$(NOTEBOOK_GLOB)
	$(BIN)/python tools/slides.py notebooks/$(NOTEBOOK_GLOB)

## Speed ratios against baselines (see benchmarks/bench.py; --full for all 1024 single runs).
bench: $(STAMP)
	$(BIN)/python benchmarks/bench.py $(BENCH_ARGS)

clean:
	rm -rf $(VENV) $(OLDEST) $(BINDER) $(INSTALL) build out .pytest_cache book/node_modules

## Refresh requirements.lock: a fresh environment from the ranges of requirements.txt, frozen.
## Run it on purpose (a new semester), re-run `make test`, and commit the lock with the outputs.
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -r requirements.txt
	{ echo "# Exact versions of the course environment (make setup installs these). Refresh with"; \
	  echo "# 'make lock' (from the ranges in requirements.txt), then 'make test'. Python 3.11."; \
	  .venv-lock/bin/python -m pip freeze --exclude-editable; } > requirements.lock
	rm -rf .venv-lock

## The oldest environment requirements.txt allows (every lower bound), built afresh in
## .venv-oldest: the library tests and nbval on the notebooks (the browser test needs the
## current Playwright and is left to `make test`).
OLDEST := .venv-oldest
test-oldest:
	rm -rf $(OLDEST) && $(PYTHON) -m venv $(OLDEST)
	$(OLDEST)/bin/python -m pip install --quiet --upgrade pip
	$(PYTHON) tools/lower_bounds.py requirements.txt > $(OLDEST)/oldest.txt
	$(OLDEST)/bin/python -m pip install --quiet -r $(OLDEST)/oldest.txt
	$(OLDEST)/bin/python -m pip install --quiet --no-deps -e .
	$(OLDEST)/bin/python -m pip list --format=freeze | grep -i -E "^($$(sed 's/==.*//' $(OLDEST)/oldest.txt | paste -sd'|'))=="
	$(OLDEST)/bin/python -m pytest tests -q --deselect tests/test_browser.py --deselect tests/test_publish.py
	$(OLDEST)/bin/python -m pytest $(NBVAL_ARGS)
