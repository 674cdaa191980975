# The MAARCO digital twin. `make demo` runs the main job, `make test` the test suite; each sets
# up .venv first when needed (tools/setup.sh, idempotent).
VENV := .venv
PY := $(VENV)/bin/python
export AMENT_PREFIX_PATH := $(CURDIR)/$(VENV)
export PYTHONUNBUFFERED := 1

.PHONY: setup kernels configs demo test lint typecheck unit system native bench clean

setup:
	@bash tools/setup.sh

# The batch simulator's Numba kernels compiled once into their cache (about a minute; then a second
# to load): before the tests, so that no two test processes compile them at once. Not on the demo's path.
kernels: setup
	@$(PY) -c "from maarco_twin.batch import compile_kernels; compile_kernels()"

# The nodes' typed configs (SimConfig, ControllerConfig) written again from their parameter tables.
configs: setup
	$(PY) tools/generate_configs.py

demo: setup
	$(VENV)/bin/maarco run sink-yaw-surge

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: setup
	$(VENV)/bin/mypy

test: kernels lint typecheck
	$(PY) -m pytest -m "not slow" -n 3

unit: kernels
	$(PY) -m pytest -m unit -n 2 -q

system: kernels
	$(PY) -m pytest -m system -n 2 -q

native: setup
	$(PY) -m pytest -m slow

# `make bench BASE=<commit>`: this checkout against the base, in interleaved pairs (tools/ab_benchmark.py)
bench: kernels
ifdef BASE
	$(PY) tools/ab_benchmark.py $(BASE)
else
	$(PY) tools/benchmark.py
endif

clean:
	rm -rf build runs
