# pedalpath: two commands do all the set-up on a fresh clone (only python3 and pip needed).
#   make demo   creates .venv, installs pedalpath, runs `pedalpath demo` on the shipped examples
#   make test   the same set-up, then ruff, mypy on src/ and the whole pytest suite
#   make docs   the same set-up, then the Sphinx site into docs/_build/html
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint typecheck clean venv docs

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[dev,docs]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/pedalpath demo

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

typecheck: $(STAMP)
	$(BIN)/mypy src

# the suite runs in parallel, one worker per core (pytest-xdist)
test: lint typecheck
	$(BIN)/python -m pytest -n auto --dist worksteal

# the Sphinx site into docs/_build/html (warnings are errors)
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) report build src/*.egg-info .pytest_cache .mypy_cache .ruff_cache docs/_build docs/auto_examples docs/gen_modules docs/api/generated
