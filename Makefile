# fastbowl: `make demo` runs the main job on the built-in bowler, `make test` runs the whole suite.
# Both create .venv and install everything from the package registries on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench venv lock clean

# The lock: exact versions and SHA-256 hashes of every dependency (extras test and opensim) for
# CPython 3.11 on Linux x86-64 (glibc >= 2.28), resolved from pyproject.toml's ranges. `make venv`
# installs exactly it (--require-hashes), then fastbowl itself editable without dependencies; on
# another Python or platform it falls back to pyproject's ranges and says so. `make lock`
# refreshes it (docs/simulator.md "How far two installs may differ": why the versions are pinned).
LOCK := requirements.lock
LOCK_TOOL := uv==0.13.15

$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip
	@if $(BIN)/python -c 'import sys, platform; sys.exit(not (sys.version_info[:2] == (3, 11) and sys.platform == "linux" and platform.machine() == "x86_64"))'; then \
		echo "$(BIN)/python -m pip install --require-hashes -r $(LOCK)"; \
		$(BIN)/python -m pip install --require-hashes -r $(LOCK) && \
		$(BIN)/python -m pip install --no-deps -e .; \
	else \
		echo "note: $(LOCK) is for CPython 3.11 on Linux x86-64; installing from pyproject.toml's ranges instead"; \
		$(BIN)/python -m pip install -e '.[test]'; \
	fi
	$(BIN)/fastbowl --version
	touch $(STAMP)

venv: $(STAMP)

# Refresh the lock from PyPI (a throwaway venv holds the resolver); commit the result.
lock:
	rm -rf $(VENV)-lock
	$(PYTHON) -m venv $(VENV)-lock
	$(VENV)-lock/bin/python -m pip install --quiet '$(LOCK_TOOL)'
	$(VENV)-lock/bin/uv pip compile pyproject.toml --extra test --extra opensim --generate-hashes \
		--python-version 3.11 --python-platform x86_64-manylinux_2_28 \
		--custom-compile-command 'make lock' --upgrade -o $(LOCK)
	rm -rf $(VENV)-lock

# The pipeline on the built-in bowler: its matched delivery (the product of `fastbowl match`),
# a technique optimisation (chapter 9.2.1) on a demo budget of DEMO_EVALUATIONS simulations --
# one search, labelled "NOT converged ... fixed budget" in its output and report; the study's
# default, --evaluations auto, restarts until converged (up to 40000, ~8.5 min on 2 cores) --,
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
	rm -rf $(VENV) $(VENV)-lock demo-output .pytest_cache
