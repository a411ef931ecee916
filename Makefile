# legdyn: the habits as targets. Every target sets up .venv first if needed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: setup derive build test test-fast bench accuracy lint format check-generated contract studies demo mutate clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

derive: setup            ## regenerate generated/ from derive/ and templates/
	$(PY) -m derive

build: setup             ## compile (or fetch from the cache) every C backend module
	$(PY) -m generated.c

test: setup              ## every test (finite differences, backends, physics, C, regeneration)
	$(PY) -m pytest -n auto --dist loadfile

test-fast: setup         ## the inner loop (<= 60 s): every model and backend, no slow lane
	$(PY) -m pytest -q -m "not slow"

bench: build             ## side-by-side figures vs Pinocchio, lambdify, CasADi: out/bench.{json,md}
	$(PY) bench/run.py --out out
	$(PY) -m pytest bench --benchmark-enable -s --benchmark-columns=min,median,mean,rounds

accuracy: setup          ## max error of every function vs 50-digit mpmath, in units of eps
	$(PY) -m derive.accuracy

lint: setup
	$(PY) -m ruff check .
	$(PY) -m ruff format --check derive studies tests bench

format: setup
	$(PY) -m ruff format derive studies tests bench
	$(PY) -m ruff check --fix .

check-generated: setup   ## fail if generated/ differs from a fresh derivation
	$(PY) -m derive --check --no-cache

mutate: setup            ## plant tests/mutation's physics edits, re-derive, report which test catches each (slow; before a release)
	$(PY) -m tests.mutation.run

contract: setup          ## the public-API contract of DESIGN.md
	$(PY) ../shared/tools/check_contract.py

studies: build           ## run the studies; figures and tables under out/
	$(PY) -m studies.hexapod_gait
	$(PY) -m studies.unicycle_planning
	$(PY) -m studies.tripod_contact
	$(PY) -m studies.quadruped_walk
	$(PY) -m studies.solo12_squat
	$(PY) -m studies.monte_carlo --workers 2

demo: derive studies     ## the main job: derive, build, run the studies

clean:
	rm -rf out .pytest_cache .ruff_cache
