# Two entry points for a fresh machine: `make run` (main job) and `make test` (the suite).
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin

.PHONY: run demo test bench lint clean-cache

$(BIN)/tetherlift: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[test,learn,viz]'
	touch $@

run: $(BIN)/tetherlift
	$(BIN)/tetherlift run paper-sim-4uav --out results/paper-sim-4uav

demo: $(BIN)/tetherlift
	$(BIN)/tetherlift demo

test: $(BIN)/tetherlift
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

bench: $(BIN)/tetherlift
	$(BIN)/tetherlift bench sim
	$(BIN)/tetherlift bench flight
	$(BIN)/tetherlift bench loop
	$(BIN)/tetherlift bench env

lint: $(BIN)/tetherlift
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# numba's on-disk cache does not notice edits to a kernel defined in another module than the
# kernel that inlines it (numba issue #1833): clear it after editing kernels.
clean-cache:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete
