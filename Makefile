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

# Direct dependencies of the research environment; `make lock` resolves them
# (latest compatible versions) and freezes the full closure into environment.txt.
DIRECT_DEPS := numba numpy scipy pandas matplotlib seaborn jupyter papermill \
               nbval pytest hypothesis nbstripout ipykernel tqdm

# Reproducibility for every recipe (and the processes they start).
export SOURCE_DATE_EPOCH := 0
export PYTHONHASHSEED := 0

VENV_PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed

.PHONY: help venv test bench lock clean distclean

help: ## Show this help (targets and one-line descriptions)
	@awk 'BEGIN { FS = ":[^#]*## " } /^[A-Za-z0-9_.\/-]+:.*## / { printf "  %-10s %s\n", $$1, $$2 }' $(MAKEFILE_LIST)

venv: $(VENV_STAMP) ## Build .venv/ from environment.txt + editable balking (no-op when up to date)

# Real file target: rebuilt only when environment.txt or pyproject.toml change.
# The stamp is removed first and touched last, so a failed build never looks done.
$(VENV_STAMP): environment.txt pyproject.toml
	@rm -f $@
	$(PYTHON) -m venv $(VENV)
	$(VENV_PY) -m pip install --upgrade pip
	$(VENV_PY) -m pip install -r environment.txt
	$(VENV_PY) -m pip install --no-deps -e .
	touch $@

test: venv ## Run the test suite, then nbval on notebooks/ (extra pytest args: make test PYTEST_ARGS='-m "not slow"')
	@out=$$(mktemp -d); trap 'rm -rf "$$out"' EXIT; \
	export BALKING_OUTPUT="$$out" BALKING_PROGRESS=0; \
	$(VENV_PY) -m pytest $(PYTEST_ARGS) tests notebooks --nbval --nbval-current-env \
	  --nbval-sanitize-with tests/nbval_sanitize.cfg

bench: venv ## Run the benchmarks (benchmarks/bench.py)
	$(VENV_PY) benchmarks/bench.py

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

clean: ## Remove caches (__pycache__, .pytest_cache, numba *.nbi/*.nbc); keeps .venv, data/, figures/
	find . \( -path './$(VENV)' -o -path ./.git -o -path ./data -o -path ./figures \) -prune \
	  -o -type d \( -name __pycache__ -o -name .pytest_cache \) -prune -exec rm -rf {} + \
	  -o -type f \( -name '*.nbi' -o -name '*.nbc' -o -name '*.pyc' \) -exec rm -f {} +

distclean: clean ## clean, and also remove the virtualenv (.venv/)
	rm -rf $(VENV)

# --- figures ---
# Every notebooks/NN_*.ipynb is executed by papermill at its default parameters and
# rewritten in place with its outputs (the committed notebooks are nbval's references),
# then stripped of volatile metadata. papermill writes to a temporary file that replaces
# the notebook only when every cell succeeded. A notebook's stamp depends on the notebook
# and the package; after the rewrite, both the stamp and the rewritten notebook get the
# time the run started, so the rewrite does not make the notebook look changed, while a
# package file edited during the run does. Force a rerun with `rm -rf notebooks/.stamps`.
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
NOTEBOOK_STAMPS := $(patsubst notebooks/%.ipynb,notebooks/.stamps/%,$(NOTEBOOKS))
PACKAGE_SOURCES := $(wildcard balking/*.py)
NBSTRIPOUT_KEYS := metadata.papermill cell.metadata.papermill cell.metadata.execution

FIGURE_JOBS ?= 2

.PHONY: figures executed-notebooks readme

figures: venv ## Execute the notebooks that changed (notebooks/NN_*.ipynb), writing figures/ and data/
	@$(MAKE) --no-print-directory -j$(FIGURE_JOBS) --output-sync=target executed-notebooks
	@$(MAKE) --no-print-directory readme

readme: venv ## Rewrite the README's claims table from data/claims.csv
	$(VENV_PY) tools/readme.py

# Two notebooks at a time: each spends much of its run in one thread (kernel start,
# plotting), so a second one fills the other core.
executed-notebooks: $(NOTEBOOK_STAMPS)

notebooks/.stamps/%: notebooks/%.ipynb $(PACKAGE_SOURCES) | $(VENV_STAMP)
	@mkdir -p $(@D)
	@tmp=$$(mktemp --suffix=.ipynb $(@D)/$*.XXXXXX); \
	trap 'rm -f "$$tmp" "$$tmp.log" "$$tmp.start"' EXIT; \
	touch "$$tmp.start"; \
	echo "figures: executing $<"; \
	if ! BALKING_PROGRESS=0 $(VENV)/bin/papermill --no-progress-bar -k python3 \
	    --cwd notebooks $< "$$tmp" 2> "$$tmp.log"; then \
	  echo "figures: $< FAILED (the notebook is left unchanged); papermill said:" >&2; \
	  if grep -q PapermillExecutionError "$$tmp.log"; then \
	    sed -n '/^papermill.exceptions.PapermillExecutionError/,$$p' "$$tmp.log" >&2; \
	  else cat "$$tmp.log" >&2; fi; \
	  exit 1; \
	fi; \
	$(VENV)/bin/nbstripout --keep-output --keep-count --extra-keys "$(NBSTRIPOUT_KEYS)" "$$tmp"; \
	chmod --reference=$< "$$tmp"; \
	mv "$$tmp" $<; \
	touch -r "$$tmp.start" $< $@
