# Two entry points for a fresh machine: `make demo` (main job) and `make test` (the suite).
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin

.PHONY: demo test bench lint

$(BIN)/tetherlift: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

demo: $(BIN)/tetherlift
	$(BIN)/tetherlift demo

test: $(BIN)/tetherlift
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

bench: $(BIN)/tetherlift
	$(BIN)/tetherlift bench sim
	$(BIN)/tetherlift bench flight

lint: $(BIN)/tetherlift
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
