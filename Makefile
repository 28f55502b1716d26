# Every target sets up what it needs: a fresh clone needs only Python 3.11 and make.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEMO := build/demo
HANDS := egg wing_screw water_bottle scissors

.PHONY: setup demo test lint typecheck unit bench examples docs reference-dat clean lock

LOCK := requirements/lock.txt
UV := uv==0.13.15

# The environment is installed from the lock: every dependency, direct and indirect, at the
# exact version and hash that the suite passed with (pyproject.toml's ranges are for users who
# `pip install` the package into an environment of their own).
$(STAMP): pyproject.toml $(LOCK)
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r $(LOCK)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	touch $(STAMP)

setup: $(STAMP)

# Refresh the lock: the newest releases inside pyproject.toml's ranges, for every platform, with
# hashes; then a fresh environment from it and the whole suite. Commit the lock only if it passes.
lock:
	$(PYTHON) -m venv $(VENV)-lock
	$(VENV)-lock/bin/python -m pip install --quiet --disable-pip-version-check '$(UV)'
	$(VENV)-lock/bin/uv pip compile pyproject.toml requirements/build.in --extra dev --universal \
	  --python-version 3.11 --generate-hashes --upgrade --custom-compile-command "make lock" -o $(LOCK)
	rm -rf $(VENV)-lock
	$(MAKE) test

# The main job on the shipped examples: each paper hand written, summarized, drawn and built
# into its fabrication package (parts to print, bill of materials, assembly sheet).
demo: $(STAMP)
	mkdir -p $(DEMO)
	for hand in $(HANDS); do \
	  $(BIN)/handloom example $$hand -o $(DEMO)/$$hand.json && \
	  $(BIN)/handloom show $(DEMO)/$$hand.json && \
	  $(BIN)/handloom graph $(DEMO)/$$hand.json -o $(DEMO)/$$hand.svg && \
	  $(BIN)/handloom build $(DEMO)/$$hand.json -o $(DEMO)/$$hand || exit 1; \
	done
	$(BIN)/handloom count
	@echo "demo files are in $(DEMO)/: open $(DEMO)/egg/assembly.md"

test: lint typecheck unit

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples/scripts
	$(BIN)/ruff format --check src tests benchmarks examples/scripts

typecheck: $(STAMP)
	$(BIN)/mypy
	$(BIN)/mypy --strict examples/scripts benchmarks

unit: $(STAMP)
	$(BIN)/pytest -n 2 --durations=30

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_grammar.py
	$(BIN)/python benchmarks/bench_build.py
	$(BIN)/python benchmarks/bench_shape.py
	$(BIN)/python benchmarks/bench_knit.py
	$(BIN)/python benchmarks/bench_studio.py
	$(BIN)/python benchmarks/bench_studio_browser.py
	$(BIN)/python benchmarks/bench_studio_simulate.py
	$(BIN)/python benchmarks/bench_sim.py
	$(BIN)/python benchmarks/bench_tasks.py
	$(BIN)/python benchmarks/bench_task_random.py

# Rewrite the shipped examples and the pictures in docs/ from the code that makes them.
examples: $(STAMP)
	for hand in $(HANDS); do $(BIN)/handloom example $$hand -o examples/$$hand.json || exit 1; done

docs: $(STAMP)
	HANDLOOM_UPDATE_DOCS=1 $(BIN)/pytest -q tests/test_docs.py tests/test_architecture.py tests/test_studio_browser.py tests/test_studio_browser_simulate.py tests/test_sim_docs.py

# The reference back end's DAT for our knitting programs (tests/data/reference_dat), made again
# after handloom's knitout changes: needs Node and KNITOUT_TO_DAT=/path/to/knitout-to-dat.js.
reference-dat: $(STAMP)
	cd tests && ../$(BIN)/python regenerate_reference_dat.py

clean:
	rm -rf $(VENV) $(VENV)-lock build .pytest_cache .mypy_cache .ruff_cache .hypothesis
