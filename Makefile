# The two commands of the README start from a bare clone: they make .venv, install the
# package with its test extras, build the FMUs, then run the paper study or the tests.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: venv build test paper quick bench clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "Python 3.11 or newer is needed")'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	@touch $@

build: venv
	$(BIN)/cranewear build

test: build
	$(BIN)/python -m pytest -q

paper: build
	$(BIN)/cranewear run studies/paper.toml --overwrite

quick: build
	$(BIN)/cranewear run studies/quick.toml --overwrite

bench: build
	$(BIN)/python benchmarks/master_overhead.py
	$(BIN)/python benchmarks/components.py

clean:
	rm -rf fmus/build results
