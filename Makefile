# The MAARCO digital twin. `make demo` runs the main job, `make test` the test suite; each sets
# up .venv first when needed (tools/setup.sh, idempotent).
VENV := .venv
PY := $(VENV)/bin/python
export AMENT_PREFIX_PATH := $(CURDIR)/$(VENV)
export PYTHONUNBUFFERED := 1

.PHONY: setup demo test lint typecheck unit system native bench clean

setup:
	@bash tools/setup.sh

demo: setup
	$(VENV)/bin/maarco run sink-yaw-surge

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: setup
	$(VENV)/bin/mypy

test: setup lint typecheck
	$(PY) -m pytest -m "not slow" -n 2

unit: setup
	$(PY) -m pytest -m unit -n 2 -q

system: setup
	$(PY) -m pytest -m system -n 2 -q

native: setup
	$(PY) -m pytest -m slow

bench: setup
	$(PY) tools/benchmark.py

clean:
	rm -rf build runs
