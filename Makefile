# Two entry points for a fresh machine: `make run` (main job) and `make test` (the suite).
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin

.PHONY: run demo test docs results bench lint clean-cache

$(BIN)/tetherlift: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[test,learn,viz,docs,vehicles]'
	touch $@

run: $(BIN)/tetherlift
	$(BIN)/tetherlift run paper-sim-4uav --out results/paper-sim-4uav

demo: $(BIN)/tetherlift
	$(BIN)/tetherlift demo

test: $(BIN)/tetherlift docs
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

# The documentation site in site/: strict (a broken link or reference fails), and any warning
# at all (mkdocstrings' docstring parser logs its own) fails it too.
docs: $(BIN)/tetherlift
	@log=$$(NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict 2>&1); status=$$?; \
	  if [ $$status -ne 0 ] || echo "$$log" | grep -qv '^INFO'; then echo "$$log"; exit 1; fi

# The docs' results pages (docs/results/), each from the commands it names: long (the fault
# campaign takes about half an hour on two cores); `tools/results.py NAME` writes one page.
results: $(BIN)/tetherlift
	$(BIN)/python tools/results.py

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
