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

# The pipeline on the built-in bowler: its matched delivery (the product of `fastbowl match`),
# a technique optimisation (chapter 9.2.1) on a demo budget of DEMO_EVALUATIONS simulations --
# one search, labelled "NOT converged ... fixed budget" in its output and report; the study's
# default, --evaluations auto, restarts until converged (up to 24000, ~10 min on 2 cores) --,
# the optimum simulated, and one report comparing them.
DEMO_EVALUATIONS ?= 2000

demo: $(STAMP)
	@echo "== 1/4 the matched delivery (fastbowl simulate)"
	$(BIN)/fastbowl simulate --bowler felton2014 --mode torque --out demo-output/matched --plot
	@echo "== 2/4 technique optimisation on a demo budget of $(DEMO_EVALUATIONS) simulations, not run to convergence (fastbowl optimise technique)"
	$(BIN)/fastbowl optimise technique --bowler felton2014 --out demo-output/technique \
		--evaluations $(DEMO_EVALUATIONS) --seed 1 --plot
	@echo "== 3/4 the optimised delivery (fastbowl simulate)"
	$(BIN)/fastbowl simulate --bowler demo-output/technique/bowler.toml --mode torque \
		--out demo-output/optimised --plot
	@echo "== 4/4 the report (fastbowl report)"
	$(BIN)/fastbowl report demo-output/matched demo-output/technique demo-output/optimised \
		--out demo-output/report.html
	@echo "report: $(CURDIR)/demo-output/report.html"

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) demo-output .pytest_cache
