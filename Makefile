# The two commands of the README start from a bare clone: they make .venv, install the
# package with its test extras at the versions of requirements.lock, build the FMUs, then run
# the paper study or the tests.  `make lock` refreshes the lock from a fresh venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LOCK := requirements.lock
LOCK_VENV := build/lock-venv

.PHONY: venv build test paper quick bench clean lock floors

venv: $(STAMP)

$(STAMP): pyproject.toml $(LOCK)
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "Python 3.11 or newer is needed")'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --constraint $(LOCK) pip
	$(BIN)/python -m pip install --quiet --constraint $(LOCK) -e ".[test]"
	@touch $@

# The newest versions pyproject.toml admits, resolved in an empty venv and written as pins.
lock:
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "Python 3.11 or newer is needed")'
	rm -rf $(LOCK_VENV)
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(LOCK_VENV)/bin/python -m pip install --quiet ".[test]"
	{ echo "# Versions every README command installs (make venv: pip install --constraint $(LOCK))."; \
	  echo "# Made by make lock with $$($(LOCK_VENV)/bin/python --version) from pyproject.toml; do not edit."; \
	  $(LOCK_VENV)/bin/python -m pip freeze --all --exclude cranewear --exclude setuptools --exclude wheel; } > $(LOCK)
	rm -rf $(LOCK_VENV)

# The oldest versions pyproject.toml admits (every >= floor taken as ==), and the whole test
# suite on them: the floors are what an unpinned install may get.  Rebuilds the FMUs with the
# floors' CasADi; the next `make build` rebuilds them with the lock's.
FLOORS_VENV := build/floors-venv
floors:
	rm -rf $(FLOORS_VENV)
	$(PYTHON) -m venv $(FLOORS_VENV)
	$(PYTHON) -c 'import re, tomllib; p = tomllib.load(open("pyproject.toml", "rb"))["project"]; \
	  deps = p["dependencies"] + p["optional-dependencies"]["test"]; \
	  print("\n".join(re.sub(r"\[.*\]", "", d).replace(">=", "==") for d in deps))' > build/floors.txt
	$(FLOORS_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(FLOORS_VENV)/bin/python -m pip install --quiet --constraint build/floors.txt -e ".[test]"
	$(FLOORS_VENV)/bin/cranewear build
	$(FLOORS_VENV)/bin/python -m pytest -q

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
	$(BIN)/python benchmarks/boolean_connection.py

clean:
	rm -rf fmus/build results
