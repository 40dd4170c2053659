# fdd developer commands. `make demo` and `make test` work on a fresh clone with Python 3.11.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: install test lint format bench demo fault-figures clean

install: $(STAMP)

# Reinstall only when the project's dependencies change; otherwise this is instant.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[dev,dask]'
	touch $(STAMP)

# pytest exits 5 when it collected no test: a suite that runs nothing is a failure.
test: install
	@$(BIN)/python -m pytest; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest ran no test" >&2; exit 1; fi; exit $$rc

lint: install
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: install
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: install
	$(BIN)/python benchmarks/run.py

fault-figures: install
	$(BIN)/python scripts/fault_figures.py docs/figures

demo: install
	$(BIN)/fdd simulate --campaign configs/campaigns/demo.yaml --out demo/raw
	$(BIN)/fdd info demo/raw
	$(BIN)/fdd features --data demo/raw --out demo/features/windows.parquet
	$(BIN)/fdd train --data demo/raw --features demo/features/windows.parquet --folds 3 --trials 3 --exp demo --artifacts demo/artifacts
	$(BIN)/fdd preview --fault imu_drift --duration 60 --out demo/preview.png

clean:
	rm -rf demo data artifacts reports .pytest_cache .ruff_cache
