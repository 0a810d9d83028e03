# The course's commands. Only Python 3.11 and make are needed: every target creates the
# virtual environment in .venv from requirements.txt when it is missing or out of date.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LAB_PORT ?= 8888
APP_PORT ?= 8866
export MPLBACKEND := Agg

.PHONY: setup lab test unit nbval notebooks bench app clean

setup: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

## Open the course in JupyterLab on localhost (works as root too, as on CI machines).
lab: $(STAMP)
	MPLBACKEND= $(BIN)/jupyter lab --ip=127.0.0.1 --port=$(LAB_PORT) --no-browser --allow-root \
		--ServerApp.root_dir=notebooks

## The delta/frequency explorer as a standalone page (Voila) on localhost, for a lecture.
app: $(STAMP)
	MPLBACKEND= $(BIN)/voila app/explorer.ipynb --port=$(APP_PORT) --no-browser --Voila.ip=127.0.0.1

## Every test: library unit and property tests, then the notebooks against their stored outputs.
test: $(STAMP)
	$(BIN)/python -m pytest tests -q
	$(BIN)/python -m pytest -q --nbval --nbval-current-env \
		--nbval-sanitize-with tests/nbval_sanitize.cfg -p no:cacheprovider notebooks

unit: $(STAMP)
	$(BIN)/python -m pytest tests -q

nbval: $(STAMP)
	$(BIN)/python -m pytest -q --nbval --nbval-current-env \
		--nbval-sanitize-with tests/nbval_sanitize.cfg -p no:cacheprovider notebooks

## Re-execute every notebook in place (after a library change), top to bottom.
notebooks: $(STAMP)
	cd notebooks && for nb in *.ipynb; do \
		../$(BIN)/jupyter nbconvert --to notebook --execute --inplace "$$nb" || exit 1; done

## Speed ratios against baselines (see benchmarks/bench.py; --full for all 1024 single runs).
bench: $(STAMP)
	$(BIN)/python benchmarks/bench.py $(BENCH_ARGS)

clean:
	rm -rf $(VENV) out .pytest_cache
