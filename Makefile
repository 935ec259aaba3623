# Each target creates .venv and installs what it needs on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint test-fast test-nojit test-floors bench docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

DOCS_STAMP := $(VENV)/.installed-docs

$(DOCS_STAMP): pyproject.toml $(STAMP)
	$(PY) -m pip install --quiet -e ".[docs]"
	touch $(DOCS_STAMP)

## run the built-in le-demo case (thesis U1, Lees-Edwards shear) into runs/le-demo/
run: $(STAMP)
	$(VENV)/bin/granflow run le-demo --out runs/le-demo --force

## everything CI runs: lint, type check, the whole test suite in one process per core (unit,
## reference cross-checks, physics validation), the unit tier again with numba off (kernel
## logic as Python), and the built wheel at the dependency floors (test-floors)
test: lint $(STAMP)
	$(PY) -m pytest -q -n auto --dist loadfile
	$(MAKE) test-nojit
	$(MAKE) test-floors

## ruff (style, bugs, docstrings) and mypy (types), as configured in pyproject.toml
lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/mypy

## the unit tier with NUMBA_DISABLE_JIT=1: the kernels run as plain Python, so coverage and
## tracebacks reach their logic
test-nojit: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -n auto --dist loadfile -m "not slow" -p no:cacheprovider tests/unit

FLOORS := .venv-floors
FPY := $(FLOORS)/bin/python
FLOORS_ENV := NUMBA_CACHE_DIR=$(CURDIR)/$(FLOORS)/numba-cache NUMBA_NUM_THREADS=1 PYTHONPATH=
FLOORS_TESTS := tests/analysis/test_signals.py tests/analysis/test_steinhardt.py \
  tests/unit/test_cli_help.py tests/unit/test_theory.py tests/unit/test_collisions.py \
  tests/analysis/test_profiles.py tests/unit/test_config.py
# the two Steinhardt tests that grow a sheared packing first (minutes of compiling) are left out
FLOORS_SKIP := not test_z_region_and_series and not test_fluid_global_q6_small_local_q6_large

## the built wheel (not an editable install) in a fresh venv with every runtime dependency at the
## floor pyproject.toml gives it: its files, the console script, a tiny run of a built-in case
## (h5py, figures, report), a GSD export, and the tests of the code that leans on the floors
test-floors: $(STAMP)
	rm -rf $(FLOORS) dist
	$(PY) -m build --wheel --outdir dist . > /dev/null
	$(PY) tests/floors/check_wheel.py dist/granflow-*.whl
	$(VENV)/bin/uv venv --quiet --python $(PY) $(FLOORS)
	$(PY) tests/floors/constraints.py > $(FLOORS)/floors.txt
	$(VENV)/bin/uv pip install --quiet --python $(FPY) -c $(FLOORS)/floors.txt dist/granflow-*.whl \
	  "pytest>=7.4" "hypothesis>=6.0"
	$(FPY) tests/floors/constraints.py --check
	cd $(FLOORS) && $(FLOORS_ENV) bin/granflow --version && $(FLOORS_ENV) bin/python -m granflow --help > /dev/null
	cd $(FLOORS) && $(FLOORS_ENV) bin/granflow -q run le-demo --out run --set particles.N=400 \
	  --set run.equilibrate_time=0.5 --set run.time=1.0
	cd $(FLOORS) && test -s run/run.h5 && test -s run/report.html && $(FLOORS_ENV) bin/granflow -q export run --format gsd
	$(FLOORS_ENV) $(FPY) -m pytest -q -p no:cacheprovider -m "not slow" -k "$(FLOORS_SKIP)" $(FLOORS_TESTS)

## unit tests only (skips the slow physics validation)
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

## speed: collisions per second, memory per particle, N-scaling (prints a table, writes JSON)
bench: $(STAMP)
	$(PY) benchmarks/run_benchmarks.py

## the documentation site (topic pages, executed tutorials, API reference) into
## docs/_build/html (open docs/_build/html/index.html); the tutorials' outputs are cached, so a
## rebuild re-runs only the notebooks that changed (GRANFLOW_DOCS_EXECUTE=off: do not run them)
docs: $(DOCS_STAMP)
	$(VENV)/bin/sphinx-build -b html docs docs/_build/html

clean:
	rm -rf $(VENV) $(FLOORS) dist runs .pytest_cache docs/_build docs/api
	find src -name '__pycache__' -type d -prune -exec rm -rf {} +
