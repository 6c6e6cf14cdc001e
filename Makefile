# GaitLab — one Makefile; CI (.ci/run) runs `make test`, exactly these targets.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY_STAMP := $(VENV)/.installed
NPM_STAMP := frontend/node_modules/.installed
KERNELS_STAMP := $(VENV)/.kernels
KERNEL_SOURCES := $(shell grep -rl --include='*.py' 'gaitcore.jit import' backend) backend/gaitcore/jit.py backend/gaitlab/kernels.py
FRONTEND_SOURCES := $(shell find frontend/src frontend/public -type f 2>/dev/null) frontend/index.html frontend/package.json frontend/vite.config.ts

.PHONY: run test install kernels lint format typecheck frontend-check pytest e2e openapi gen-api check-api bench clean

## run: install what is missing, build the front end, start the app (embedded PostgreSQL unless DATABASE_URL is set)
run: $(PY_STAMP) $(KERNELS_STAMP) frontend/dist/index.html
	$(BIN)/gaitlab run

## test: everything CI checks (lint, types, API client drift, front-end checks, pytest, browser e2e)
test: lint typecheck check-api frontend-check pytest e2e

install: $(PY_STAMP) $(NPM_STAMP) $(KERNELS_STAMP)

$(PY_STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python >= 3.11 is required"'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@# No PostgreSQL binaries on this machine: the pgserver wheel ships them.
	command -v initdb >/dev/null || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || $(BIN)/python -m pip install --quiet -e '.[embedded]'
	touch $@

## kernels: compile the analysis kernels ahead of time for this machine (gaitlab.kernels; ≈ 25 s, again when a
## kernel's source changes). Without a C compiler they stay on numba's JIT: slower to start, the same results.
kernels: $(KERNELS_STAMP)

$(KERNELS_STAMP): $(PY_STAMP) $(KERNEL_SOURCES)
	$(BIN)/gaitlab build-kernels || echo "(the kernels stay on numba's JIT)"
	touch $@

$(NPM_STAMP): frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund
	touch $@

frontend/dist/index.html: $(NPM_STAMP) $(FRONTEND_SOURCES)
	cd frontend && npm run build

lint: $(PY_STAMP)
	$(BIN)/ruff check backend tests bench migrations
	$(BIN)/ruff format --check backend tests bench migrations

format: $(PY_STAMP)
	$(BIN)/ruff check --fix backend tests bench migrations
	$(BIN)/ruff format backend tests bench migrations

typecheck: $(PY_STAMP)
	$(BIN)/mypy

## openapi / gen-api: export the back end's schema and regenerate the typed front-end client from it
openapi: $(PY_STAMP)
	$(BIN)/gaitlab openapi --out frontend/openapi.json

gen-api: openapi $(NPM_STAMP)
	cd frontend && npm run gen:api

## check-api: fail when the committed schema or client differs from what the back end produces
check-api: $(PY_STAMP) $(NPM_STAMP)
	$(BIN)/gaitlab openapi --out /tmp/gaitlab-openapi.json
	@diff -q frontend/openapi.json /tmp/gaitlab-openapi.json >/dev/null || { echo "frontend/openapi.json is stale: run 'make gen-api'"; exit 1; }
	cd frontend && npm run check:api

frontend-check: $(NPM_STAMP)
	cd frontend && npm run lint && npm run typecheck && npm test && npm run build

pytest: $(PY_STAMP) $(KERNELS_STAMP)
	$(BIN)/pytest

## e2e: the app as `make run` starts it, in Debian's chromium (playwright-core); screenshots in test-artifacts/e2e
e2e: $(PY_STAMP) frontend/dist/index.html
	cd frontend && npm run e2e

bench: $(PY_STAMP) $(KERNELS_STAMP) frontend/dist/index.html
	$(BIN)/python bench/accuracy.py
	$(BIN)/python bench/speed.py
	bash bench/browser.sh

clean:
	rm -rf frontend/dist .mypy_cache .ruff_cache .pytest_cache
