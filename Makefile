# airtank — quick start: `make demo` and `make test` (each sets up .venv on first use).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint typecheck venv clean bench dist docs

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/airtank run examples/demo.toml --out demo-out
	@echo "report written to demo-out/report.html (results in demo-out/results.json)"

test: $(STAMP)
	$(BIN)/ruff check src tests $(wildcard benchmarks)
	$(BIN)/mypy src/airtank
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check src tests $(wildcard benchmarks)

bench: $(STAMP)
	$(BIN)/pip install -q -e '.[bench]'
	$(BIN)/python benchmarks/run.py

dist: $(STAMP)
	$(BIN)/python -m build --no-isolation --outdir dist .
	@echo "sdist and wheel in dist/ (the wheel carries examples/ as airtank/examples)"

clean:
	rm -rf $(VENV) demo-out build dist *.egg-info src/*.egg-info
docs: $(STAMP) ; $(BIN)/mkdocs build --strict  # the documentation site into site/ (mkdocs.yml)
