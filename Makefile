# MAPS Console: the two quick-start commands (make run, make test) and their helpers.
# Everything installs into .venv/ from the pinned set in requirements.lock.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
ARGS ?=

WEB := web
WEB_STAMP := $(WEB)/node_modules/.installed
CHROMIUM ?= /usr/bin/chromium

.PHONY: run test test-faults types lint typecheck pytest browser bench experiment clean protos

# The league's message definitions (server/league/proto/*.proto, written from the published names
# and field numbers) compiled by the protoc of grpcio-tools; the generated modules are not in git.
PROTO_DIR := server/league/proto
PROTOS := $(wildcard $(PROTO_DIR)/*.proto)
PROTO_STAMP := $(PROTO_DIR)/.generated

$(STAMP): requirements.lock requirements-ray.lock pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock -r requirements-ray.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

$(PROTO_STAMP): $(PROTOS) $(STAMP)
	$(PY) -m grpc_tools.protoc -I . --python_out=. --pyi_out=. $(PROTOS)
	touch $(PROTO_STAMP)

protos: $(PROTO_STAMP)

# The dashboard's front-end packages (pinned by web/package-lock.json), built into web/dist.
$(WEB_STAMP): $(WEB)/package.json $(WEB)/package-lock.json
	cd $(WEB) && npm ci --no-audit --no-fund --loglevel=error
	touch $(WEB_STAMP)

## Start the console on the built-in simulator at http://127.0.0.1:8000
run: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP) types
	cd $(WEB) && npm run --silent build
	$(VENV)/bin/maps-console serve $(ARGS)

## Install what the tests need, then lint, type-check and run every test
test: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP) browser types lint typecheck pytest

## The dashboard's TypeScript types (web/src/wire.gen.ts), generated from server/console/schemas.py
types: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP)
	$(PY) -m server.console.typegen

## The whole fault battery at full counts; prints one table (docs/reliability.md)
test-faults: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP)
	cd $(WEB) && npm run --silent build
	MAPS_FAULTS=full $(VENV)/bin/pytest -m faults -p no:cacheprovider $(ARGS)

# The browser tests drive Debian's Chromium (Playwright never downloads a browser of its own).
browser:
	@test -x $(CHROMIUM) || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; }

lint: $(STAMP) $(PROTO_STAMP)
	$(VENV)/bin/ruff check server tests
	$(VENV)/bin/ruff format --check server tests

typecheck: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP) types
	$(VENV)/bin/mypy
	cd $(WEB) && npm run --silent typecheck

pytest: $(STAMP) $(PROTO_STAMP) $(WEB_STAMP) types
	cd $(WEB) && npm run --silent build
	$(VENV)/bin/pytest $(ARGS)

## Every benchmark, as JSON
bench: $(STAMP) $(PROTO_STAMP)
	$(VENV)/bin/maps-console bench all --json

## Regenerate docs/experiments.md (the paper's Tables 1 and 2)
experiment: $(STAMP) $(PROTO_STAMP)
	$(PY) -m server.benchmarks.experiment

clean:
	rm -rf $(VENV) $(PROTO_STAMP) $(PROTO_DIR)/*_pb2.py $(PROTO_DIR)/*_pb2.pyi .pytest_cache .mypy_cache .ruff_cache $(WEB)/node_modules $(WEB)/dist
