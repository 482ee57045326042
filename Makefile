# railride: `make paper` reproduces the reference paper into out/paper/, `make test` runs
# every check. Both create .venv/ on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the lowest declared versions (constraints/minimum.txt), in a venv of their own
VENV_MIN := .venv-min
STAMP_MIN := $(VENV_MIN)/.installed

.PHONY: install bytecode lock paper test test-min test-py sdist-check browser lint bench docs clean

# `$(INSTALL) VENV ARGS...`: pip's install ARGS into the venv VENV, done by uv (installed
# into VENV from PyPI first), which takes seconds where pip takes minutes, with the
# packages compiled to bytecode as pip does; by pip where uv cannot be installed or fails
INSTALL = sh -c 'v=$$0; \
  if "$$v/bin/python" -m pip install --quiet --disable-pip-version-check uv >/dev/null 2>&1; \
  then "$$v/bin/python" -m uv pip install --quiet --compile-bytecode \
    --python "$$v/bin/python" "$$@" && exit 0; echo "uv failed: pip instead" >&2; fi; \
  "$$v/bin/python" -m pip install --quiet --upgrade pip && \
  exec "$$v/bin/python" -m pip install --quiet "$$@"'

install: $(STAMP)

$(STAMP): pyproject.toml constraints/locked.txt
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(INSTALL) $(VENV) -c constraints/locked.txt -e ".[test,fast,docs,app]"
	$(BIN)/python -m compileall -q src/railride
	@touch $(STAMP)

# railride's modules compiled to bytecode (__pycache__/), as pip does for an installed
# package but not for an editable one: where PYTHONDONTWRITEBYTECODE is set, every command
# would otherwise compile them anew (0.1-0.2 s of each start-up); stale files are redone
bytecode: $(STAMP)
	$(BIN)/python -m compileall -q src/railride

# constraints/locked.txt anew from the newest versions that pyproject.toml allows
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -e ".[test,fast,docs,app]"
	{ echo "# Versions that make install uses (pip -c): reproducible installs. make lock regenerates it"; \
	  echo "# from the newest versions pyproject.toml allows; constraints/minimum.txt holds the floors."; \
	  .venv-lock/bin/python -m pip freeze --exclude-editable | grep -v '^railride'; } > constraints/locked.txt
	rm -rf .venv-lock

paper: $(STAMP) bytecode
	$(BIN)/railride paper --out out/paper

lint: $(STAMP)
	$(BIN)/ruff check src tests bench
	$(BIN)/mypy src

test: lint bytecode
	$(BIN)/python -m pytest -q -n 2

$(STAMP_MIN): pyproject.toml constraints/minimum.txt
	@test -x $(VENV_MIN)/bin/python || $(PYTHON) -m venv $(VENV_MIN)
	$(INSTALL) $(VENV_MIN) -c constraints/minimum.txt -e ".[test]"
	@touch $(STAMP_MIN)

# the whole suite at the declared floors; deprecation warnings of the old versions are
# theirs, not railride's
test-min: $(STAMP_MIN)
	$(VENV_MIN)/bin/python -m compileall -q src/railride
	$(VENV_MIN)/bin/python -m pytest -q -n 2 -p no:cacheprovider -W ignore::DeprecationWarning

# Debian's Chromium for the browser tests of railride app (Playwright drives it; no browser
# is downloaded)
browser:
	command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)

# the whole suite on the other Python versions this machine has (PYTHONS), each in a venv
# of its own (.venv-3.12, ...) with the locked versions, in two processes (pytest-xdist);
# a version it does not have is skipped
PYTHONS ?= 3.12 3.13
test-py:
	@for v in $(PYTHONS); do \
	  py=""; \
	  if python$$v -c "" 2>/dev/null; then py=python$$v; \
	  else for c in $$(pyenv root 2>/dev/null)/versions/$$v*/bin/python$$v /usr/bin/python$$v; do \
	    if [ -x "$$c" ]; then py=$$c; break; fi; done; fi; \
	  if [ -z "$$py" ]; then echo "test-py: no Python $$v here, skipped"; continue; fi; \
	  echo "test-py: Python $$v ($$py)"; \
	  test -x .venv-$$v/bin/python || "$$py" -m venv .venv-$$v || exit 1; \
	  if [ ! -f .venv-$$v/.installed ] || [ pyproject.toml -nt .venv-$$v/.installed ] \
	     || [ constraints/locked.txt -nt .venv-$$v/.installed ]; then \
	    $(INSTALL) .venv-$$v -c constraints/locked.txt -e ".[test,fast]" \
	    && touch .venv-$$v/.installed || exit 1; fi; \
	  .venv-$$v/bin/python -m compileall -q src/railride || exit 1; \
	  .venv-$$v/bin/python -m pytest -q -n 2 -p no:cacheprovider || exit 1; \
	done

# the source distribution holds the tests and their data: build it, unpack it and run a
# part of its tests against its own sources
sdist-check: $(STAMP)
	rm -rf out/sdist && mkdir -p out/sdist
	$(BIN)/python -m build --sdist --outdir out/sdist . > out/sdist.log 2>&1 || { cat out/sdist.log; exit 1; }
	tar xzf out/sdist/railride-*.tar.gz -C out/sdist
	cd out/sdist/railride-*/ && PYTHONPATH=src ../../../$(BIN)/python -c \
	  "import railride, pathlib; assert pathlib.Path(railride.__file__).resolve().is_relative_to(pathlib.Path('src').resolve()), railride.__file__"
	cd out/sdist/railride-*/ && PYTHONPATH=src ../../../$(BIN)/python -m pytest -q -p no:cacheprovider \
	  tests/test_reproduction.py tests/test_vehicle.py tests/test_iso8041_annex_b.py tests/test_track_spectra.py

# the documentation site into site/ (open site/index.html); the gallery's scripts run
# during the build, and a failing one, a broken link or a docstring griffe cannot read
# fails it
docs: $(STAMP)
	rm -rf site
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: $(STAMP) bytecode
	$(BIN)/python bench/bench_machine.py
	$(BIN)/python bench/bench_startup.py
	$(BIN)/python bench/bench_paper.py
	$(BIN)/python bench/bench_figures.py
	$(BIN)/python bench/bench_sweep.py
	$(BIN)/python bench/bench_sweep_scaling.py
	$(BIN)/python bench/bench_band.py
	$(BIN)/python bench/bench_rms.py
	$(BIN)/python bench/bench_rms_paths.py
	$(BIN)/python bench/bench_studies.py
	$(BIN)/python bench/bench_control.py
	$(BIN)/python bench/bench_app.py
	$(BIN)/python bench/bench_machine.py

clean:
	rm -rf out site .pytest_cache .mypy_cache .ruff_cache .venv-min .venv-3.*
