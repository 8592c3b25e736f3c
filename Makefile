# Two set-up commands: `make report` and `make test`. Both create .venv when missing and
# install the project; a second run reinstalls nothing while pyproject.toml is unchanged.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= build/report

.PHONY: report test test-all lint bench stability clean install

install: $(STAMP)

$(STAMP): pyproject.toml tools/ensure_system.sh
	@PYTHON=$(PYTHON) bash tools/ensure_system.sh
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip >/dev/null
	$(PY) -m pip install -q -e '.[test,distributed]'
	@touch $(STAMP)

report: $(STAMP)
	$(PY) -m verification all --out $(OUT)
	@echo "report written: $(OUT)/index.html (and $(OUT)/summary.md)"

test: lint
	$(PY) -m pytest

test-all: $(STAMP)
	$(PY) -m pytest -m ''

lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m mypy

bench: $(STAMP)
	$(PY) -m verification bench --out build/bench

stability: $(STAMP)
	$(PY) -m verification stability

clean:
	rm -rf build .pytest_cache
