# MAPS Console: the two quick-start commands (make run, make test) and their helpers.
# Everything installs into .venv/ from the pinned set in requirements.lock.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
ARGS ?=

.PHONY: run test lint typecheck pytest bench experiment clean

$(STAMP): requirements.lock pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

## Start the console on the built-in simulator at http://127.0.0.1:8000
run: $(STAMP)
	$(VENV)/bin/maps-console serve $(ARGS)

## Install what the tests need, then lint, type-check and run every test
test: $(STAMP) lint typecheck pytest

lint: $(STAMP)
	$(VENV)/bin/ruff check server benchmarks tests
	$(VENV)/bin/ruff format --check server benchmarks tests

typecheck: $(STAMP)
	$(VENV)/bin/mypy

pytest: $(STAMP)
	$(VENV)/bin/pytest $(ARGS)

## Every benchmark, as JSON
bench: $(STAMP)
	$(VENV)/bin/maps-console bench all --json

## Regenerate docs/experiments.md (the paper's Tables 1 and 2)
experiment: $(STAMP)
	$(PY) -m benchmarks.experiment

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
