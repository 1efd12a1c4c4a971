# pedalpath: two commands do all the set-up on a fresh clone (only python3 and pip needed).
#   make demo      creates .venv, installs pedalpath with every extra, runs `pedalpath demo`
#   make test      the same set-up, then ruff and the pytest suite less the slow tests
#                  (those marked `slow`)
#   make test-all  `make test`, then mypy on src/ (66 s on a cold cache) and the slow tests
#                  (a fresh minimal install, long suites)
#   make docs      the same set-up, then the Sphinx site into docs/_build/html
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-all bench lint typecheck clean venv docs

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# uv (from PyPI, into the venv) downloads in parallel: ~35 s on a fresh clone where pip took
# 75-115 s; pip does the install where uv cannot be had.  Byte-compiled at install (and src/
# after it): with PYTHONDONTWRITEBYTECODE set, as on this project's machines, an uncompiled
# venv costs every new process ~3.5 s more to import scipy, matplotlib, numba and distributed.
# Every extra (server, sweep) is installed: the suite tests every face
$(STAMP): pyproject.toml | $(BIN)/python
	( $(BIN)/python -m pip install --quiet uv \
	  && $(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python \
	     -e '.[all,dev,docs]' ) \
	|| $(BIN)/python -m pip install --quiet -e '.[all,dev,docs]'
	$(BIN)/python -m compileall -q src
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/pedalpath demo

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

typecheck: $(STAMP)
	$(BIN)/mypy src

# the suite runs in parallel, one worker per core (pytest-xdist); the tests marked slow
# (pyproject.toml, [tool.pytest.ini_options] markers) are left to test-all
test: lint
	$(BIN)/python -m pytest -n auto --dist worksteal -m "not slow"

# after test (once, also in `make test test-all`): the type check and only the slow tests
test-all: test typecheck
	$(BIN)/python -m pytest -n auto --dist worksteal -m slow

# the Sphinx site into docs/_build/html (warnings are errors)
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

bench: $(STAMP)
	$(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python -e '.[all,dev,bench]' \
	|| $(BIN)/python -m pip install --quiet -e '.[all,dev,bench]'
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) report build src/*.egg-info .pytest_cache .mypy_cache .ruff_cache docs/_build docs/auto_examples docs/gen_modules docs/api/generated
