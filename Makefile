# Makefile for balking (GNU make >= 4.3). Run `make help` for the targets.
#
# The pinned research environment lives in environment.txt (regenerate with
# `make lock`); the library itself is installed editable, without deps, on top.

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:
MAKEFLAGS += --no-builtin-rules
.SUFFIXES:

PYTHON ?= python3
VENV ?= .venv
PYTEST_ARGS ?=
TEST_JOBS ?= 2

# Direct dependencies of the research environment; `make lock` resolves them
# (latest compatible versions) and freezes the full closure into environment.txt.
DIRECT_DEPS := numba numpy scipy pandas matplotlib seaborn jupyter papermill gymnasium pettingzoo \
               nbval pytest pytest-xdist hypothesis nbstripout ipykernel tqdm psutil dask distributed ciw

# Reproducibility for every recipe (and the processes they start).
export SOURCE_DATE_EPOCH := 0
export PYTHONHASHSEED := 0

VENV_PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed

# Runs kept by balking.store.cache.remembered: `make figures` fills it, `make test` reads it, so
# that nbval re-executes the notebooks without simulating again (git ignores .cache/).
RUNS_CACHE := $(CURDIR)/.cache/runs

.PHONY: help venv test bench lock clean distclean

help: ## Show this help (targets and one-line descriptions)
	@awk 'BEGIN { FS = ":[^#]*## " } /^[A-Za-z0-9_.\/-]+:.*## / { printf "  %-10s %s\n", $$1, $$2 }' $(MAKEFILE_LIST)

venv: $(VENV_STAMP) ## Build .venv/ from environment.txt + editable balking (no-op when up to date)

# A PYTHON given on the command line or in the environment must be the interpreter the
# venv was built with; if it is not (or no venv works), the venv is rebuilt with it.
ifneq ($(filter command line environment,$(origin PYTHON)),)
PYTHON_PATH := import os, sys; print(os.path.realpath(getattr(sys, "_base_executable", sys.executable)))
ifneq ($(shell $(PYTHON) -c '$(PYTHON_PATH)' 2>/dev/null),$(shell $(VENV_PY) -c '$(PYTHON_PATH)' 2>/dev/null))
$(VENV_STAMP): FORCE
endif
endif

# Real file target: rebuilt only when environment.txt or pyproject.toml change (or PYTHON,
# above). PYTHON is tried first; the stamp is removed next and touched last, so a failed
# build never looks done.
PYTHON_OK := import sys, importlib.util as u; sys.exit( \
  "it lacks the venv or ensurepip module" if not (u.find_spec("venv") and u.find_spec("ensurepip")) \
  else "it is Python " + sys.version.split()[0] if sys.version_info < (3, 11) else 0)

$(VENV_STAMP): environment.txt pyproject.toml
	@why=$$($(PYTHON) -c '$(PYTHON_OK)' 2>&1 | head -n 1) || { \
	  echo "venv: PYTHON=$(PYTHON) does not run a Python 3.11 or later with venv" \
	       "($${why:-no message}); give one, e.g. make PYTHON=python3.11 venv" >&2; exit 1; }
	@rm -f $@
	$(PYTHON) -m venv --clear $(VENV)
	$(VENV_PY) -m pip install --upgrade pip
	$(VENV_PY) -m pip install -r environment.txt
	$(VENV_PY) -m pip install --no-deps -e .
	touch $@

.PHONY: FORCE
FORCE:

test: venv ## Run the test suite, then nbval on notebooks/ (extra pytest args: make test PYTEST_ARGS='-m "not slow"')
	@out=$$(mktemp -d); trap 'rm -rf "$$out"' EXIT; \
	export BALKING_OUTPUT="$$out" BALKING_CACHE="$(RUNS_CACHE)"; \
	$(VENV_PY) -m pytest -n $(TEST_JOBS) --dist loadscope --no-loadscope-reorder \
	  $(PYTEST_ARGS) tests notebooks \
	  --nbval --nbval-current-env \
	  --nbval-sanitize-with tests/nbval_sanitize.cfg

bench: venv ## Run the benchmarks (benchmarks/bench.py, then the environments' benchmarks/env_bench.py)
	$(VENV_PY) benchmarks/bench.py
	$(VENV_PY) benchmarks/env_bench.py

lock: ## Regenerate environment.txt: fresh scratch venv, pip install DIRECT_DEPS, pip freeze
	@tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	echo "lock: resolving in scratch venv $$tmp/venv"; \
	$(PYTHON) -m venv "$$tmp/venv"; \
	"$$tmp/venv/bin/python" -m pip install --quiet --upgrade pip; \
	"$$tmp/venv/bin/python" -m pip install --quiet $(DIRECT_DEPS); \
	pyver=$$("$$tmp/venv/bin/python" -c 'import platform as p; print(p.python_implementation(), p.python_version(), p.system(), p.machine())'); \
	{ \
	  echo "# environment.txt: fully pinned (direct + transitive) environment for balking, resolved by pip on $$pyver."; \
	  echo "# Regenerate with \`make lock\` (scratch venv, pip install of DIRECT_DEPS from the Makefile, pip freeze --exclude-editable); do not edit by hand."; \
	  echo "# Direct deps: $(DIRECT_DEPS)"; \
	  "$$tmp/venv/bin/python" -m pip freeze --exclude-editable \
	    | grep -viE '^(pip|setuptools|wheel|balking)==' \
	    | awk -F'==' '{ print tolower($$1) "\t" $$0 }' | LC_ALL=C sort -t "$$(printf '\t')" -k1,1 | cut -f2-; \
	} > "$$tmp/environment.txt"; \
	mv "$$tmp/environment.txt" environment.txt; \
	echo "lock: wrote environment.txt ($$(grep -vc '^#' environment.txt) pins)"

clean: ## Remove caches (__pycache__, .pytest_cache, numba *.nbi/*.nbc, .cache/runs); keeps .venv, data/, figures/
	find . \( -path './$(VENV)' -o -path ./.git -o -path ./data -o -path ./figures \) -prune \
	  -o -type d \( -name __pycache__ -o -name .pytest_cache \) -prune -exec rm -rf {} + \
	  -o -type f \( -name '*.nbi' -o -name '*.nbc' -o -name '*.pyc' \) -exec rm -f {} +
	rm -rf $(RUNS_CACHE)

distclean: clean ## clean, and also remove the virtualenv (.venv/)
	rm -rf $(VENV)

# --- figures ---
# Every notebooks/NN_*.ipynb is executed by papermill at its default parameters and
# rewritten in place with its outputs (the committed notebooks are nbval's references),
# stripped of volatile metadata, by tools/make_figures.py: its figures and tables go to a
# fresh folder beside its stamp and are moved into figures/ and data/ only when every cell
# succeeded. A notebook's stamp depends on the notebook and the package, and records the
# files the run wrote with their sha256; before deciding what to run, `make figures`
# deletes the stamps whose files are missing or changed, so their notebooks run again.
# Both the stamp and the rewritten notebook get the time the run started, so the rewrite
# does not make the notebook look changed, while a package file edited during the run
# does. SIGTERM or SIGINT stop papermill and its kernel (the recipe execs the script).
# Force a rerun with `rm -rf notebooks/.stamps`.
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
NOTEBOOK_STAMPS := $(patsubst notebooks/%.ipynb,notebooks/.stamps/%,$(NOTEBOOKS))
PACKAGE_SOURCES := $(shell find balking -name "*.py" -not -path "*/__pycache__/*")

FIGURE_JOBS ?= 2

.PHONY: figures executed-notebooks readme explore

# The explorer is stored without outputs: JupyterLab saves it through the pre-save hook of
# tools/jupyter_explore_config.py, which empties them, and git's clean filter for it
# (.gitattributes; set here in .git/config) strips those of a save made any other way.
JUPYTER_ARGS ?=
EXPLORER_FILTER := "$(abspath $(VENV_PY))" -m nbstripout --keep-id

explore: venv ## Open notebooks/explore.ipynb in JupyterLab, saved without outputs (as root: make explore JUPYTER_ARGS=--allow-root)
	@if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then \
	  git config filter.explorer-outputs.clean '$(EXPLORER_FILTER)'; \
	  echo "explore: git compares notebooks/explore.ipynb without its outputs" \
	       "(filter.explorer-outputs in .git/config)"; fi
	$(VENV)/bin/jupyter lab --config=tools/jupyter_explore_config.py $(JUPYTER_ARGS) \
	  notebooks/explore.ipynb

figures: venv ## Execute the notebooks (notebooks/NN_*.ipynb) whose source, package or outputs changed, writing figures/ and data/
	@$(VENV_PY) tools/make_figures.py check $(NOTEBOOK_STAMPS)
	@$(MAKE) --no-print-directory -j$(FIGURE_JOBS) --output-sync=target executed-notebooks
	@$(MAKE) --no-print-directory readme

readme: venv ## Rewrite the computed tables of the README, docs/claims.md and docs/learning.md from data/ (only if they changed)
	@$(VENV_PY) tools/readme.py

# Two notebooks at a time: each spends much of its run in one thread (kernel start,
# plotting), so a second one fills the other core.
executed-notebooks: $(NOTEBOOK_STAMPS)

notebooks/.stamps/%: notebooks/%.ipynb $(PACKAGE_SOURCES) | $(VENV_STAMP)
	@BALKING_CACHE="$(RUNS_CACHE)" exec $(VENV_PY) tools/make_figures.py run $< $@
