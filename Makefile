# fastbowl: `make demo` runs the main job on the built-in bowler, `make test` runs the whole suite.
# Both create .venv and install everything from the package registries on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/fastbowl simulate --bowler felton2014 --mode angle --out demo-output/angle --plot
	$(BIN)/fastbowl simulate --bowler felton2014 --mode torque --out demo-output/torque --plot

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) demo-output .pytest_cache
