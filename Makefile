# railride: `make paper` reproduces the reference paper into out/paper/, `make test` runs
# every check. Both create .venv/ on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the lowest declared versions (constraints/minimum.txt), in a venv of their own
VENV_MIN := .venv-min
STAMP_MIN := $(VENV_MIN)/.installed

.PHONY: install lock paper test test-min lint bench docs clean

install: $(STAMP)

$(STAMP): pyproject.toml constraints/locked.txt
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints/locked.txt -e ".[test,fast,docs]"
	@touch $(STAMP)

# constraints/locked.txt anew from the newest versions that pyproject.toml allows
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -e ".[test,fast]"
	{ echo "# Versions that make install uses (pip -c): reproducible installs. make lock regenerates it"; \
	  echo "# from the newest versions pyproject.toml allows; constraints/minimum.txt holds the floors."; \
	  .venv-lock/bin/python -m pip freeze --exclude-editable | grep -v '^railride'; } > constraints/locked.txt
	rm -rf .venv-lock

paper: $(STAMP)
	$(BIN)/railride paper --out out/paper

lint: $(STAMP)
	$(BIN)/ruff check src tests bench
	$(BIN)/mypy src

test: lint
	$(BIN)/python -m pytest -q

$(STAMP_MIN): pyproject.toml constraints/minimum.txt
	@test -x $(VENV_MIN)/bin/python || $(PYTHON) -m venv $(VENV_MIN)
	$(VENV_MIN)/bin/python -m pip install --quiet --upgrade pip
	$(VENV_MIN)/bin/python -m pip install --quiet -c constraints/minimum.txt -e ".[test]"
	@touch $(STAMP_MIN)

# the whole suite at the declared floors; deprecation warnings of the old versions are
# theirs, not railride's
test-min: $(STAMP_MIN)
	$(VENV_MIN)/bin/python -m pytest -q -p no:cacheprovider -W ignore::DeprecationWarning

# the documentation site into site/ (open site/index.html); the gallery's scripts run
# during the build, and a failing one, a broken link or a docstring griffe cannot read
# fails it
docs: $(STAMP)
	rm -rf site
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: $(STAMP)
	$(BIN)/python bench/bench_paper.py
	$(BIN)/python bench/bench_sweep.py
	$(BIN)/python bench/bench_sweep_scaling.py
	$(BIN)/python bench/bench_band.py

clean:
	rm -rf out .pytest_cache .mypy_cache .ruff_cache .venv-min
