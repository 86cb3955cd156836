# Two entry points: `make study` reproduces every figure, `make test` runs the test suite.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
CORES  ?= $(shell nproc)
STAMP  := $(VENV)/.installed

.PHONY: study test test-all bench clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]' -c constraints.txt
	touch $(STAMP)

study: $(STAMP)
	$(BIN)/snakemake --cores $(CORES)

# one pytest worker per core, whole test modules to a worker, one solver thread each (tests/conftest.py)
TEST_WORKERS ?= $(CORES)
PYTEST := $(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile

test: $(STAMP)
	$(PYTEST)

test-all: $(STAMP)
	$(PYTEST) -m ''

bench: $(STAMP)
	$(BIN)/python -m solver bench

clean:
	rm -rf results .snakemake
