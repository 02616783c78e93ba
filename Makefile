# piezoflag: the two setup commands of the README, plus helpers.
# Every target installs what it needs into .venv on first use.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench reproduce docs clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test,io,dev]"
	touch $(STAMP)

demo: $(STAMP)  ## main job: reproduce the paper's Fig. 2 (eta vs beta)
	$(BIN)/piezoflag figure 2 --out figures_out

# pytest-xdist: one test process per logical CPU (files kept whole on one
# process, so module fixtures are computed once); TEST_WORKERS=0 runs serially
TEST_WORKERS ?= logical

test: $(STAMP)  ## lint, types, the whole test suite (slow tests included) and the doctests
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/lint-imports
	$(BIN)/mypy
	$(BIN)/pytest -q -n $(TEST_WORKERS) --dist loadfile tests --doctest-modules src/piezoflag

BENCH_ARGS ?=

bench: $(STAMP)  ## benchmarks, on demand (never part of `make test`): PASS/FAIL per target of #13; BENCH_ARGS=--quick for the ~4 min subset
	$(BIN)/python benchmarks/run_all.py $(BENCH_ARGS)

DOCS_STAMP := $(VENV)/.installed-docs
SPHINXOPTS ?= -W --keep-going

$(DOCS_STAMP): pyproject.toml $(STAMP)
	$(BIN)/pip install --quiet -e ".[docs]"
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)  ## the documentation site, offline, warnings as errors -> docs/_build/html
	$(BIN)/sphinx-build -b html $(SPHINXOPTS) docs docs/_build/html

reproduce: $(STAMP)  ## every figure + claims report
	$(BIN)/piezoflag reproduce --out report

clean:
	rm -rf $(VENV) figures_out report .pytest_cache docs/_build docs/auto_examples
