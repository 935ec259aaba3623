# Each target creates .venv and installs what it needs on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test test-fast bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

## run the built-in le-demo case (thesis U1, Lees-Edwards shear) into runs/le-demo/
run: $(STAMP)
	$(VENV)/bin/granflow run le-demo --out runs/le-demo --force

## the whole test suite (unit, reference cross-checks and physics validation)
test: $(STAMP)
	$(PY) -m pytest -q

## unit tests only (skips the slow physics validation)
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

## speed: collisions per second, memory per particle, N-scaling (prints a table, writes JSON)
bench: $(STAMP)
	$(PY) benchmarks/run_benchmarks.py

clean:
	rm -rf $(VENV) runs .pytest_cache
	find src -name '__pycache__' -type d -prune -exec rm -rf {} +
