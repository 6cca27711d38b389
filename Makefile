# The two commands: `make verify` (the main job) and `make test` (the whole suite); `make check`
# is the contributor's loop: lint and the tests not marked slow (tests/conftest.py).
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: verify test check bench style lint warm clean browser

# Re-install only when the pinned dependencies change: a second run installs nothing.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

# Headless Chromium for the report's browser check (Debian's package), installed only when
# missing: a second run does nothing.
browser:
	@command -v chromium >/dev/null 2>&1 || (apt-get update && apt-get install -y chromium)

verify: $(STAMP) browser
	$(BIN)/python -m verify all --out reports

style: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

lint: style
	$(BIN)/mypy core
	$(BIN)/mypy verify controllers

# The kernel compiles (numba's cache of a fresh clone is empty) beside the type checks, on the
# other core, instead of inside the first tests that call it.
warm: $(STAMP)
	$(BIN)/python -m core.warm

test: browser
	$(MAKE) -j2 lint warm
	HYPOTHESIS_PROFILE=ci $(BIN)/python -m pytest

check: style
	HYPOTHESIS_PROFILE=ci $(BIN)/python -m pytest -q -m "not slow"

bench: $(STAMP)
	$(BIN)/python -m verify bench --out reports

clean:
	rm -rf $(VENV) reports/*.json reports/*.sqlite reports/*.npz reports/*.html reports/report.md \
		reports/*.png reports/figures
