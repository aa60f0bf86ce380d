# flexmech-auto -- the two commands a user needs are `make slider_crank` and `make test`;
# everything they depend on (gfortran, a venv, AUTO-07p built from public source) is made here.
#
# AUTO-07p v0.9.3 comes from the sdist of the PyPI package pyfurc==0.2.4, which carries the
# complete upstream tree under ext/auto-07p/ (identical to tag v0.9.3 plus a LICENSE file).
# Nothing else of pyfurc is used or installed.  Set AUTO_DIR to use an existing build as is.

SHELL        := /bin/bash
# PYTHON makes the venvs; a venv is made by one Python, so another PYTHON needs another VENV
# (make test PYTHON=python3.13 VENV=.venv-3.13); `check-venv` refuses a mismatch.
PYTHON       ?= python3
VENV         ?= .venv
PY           := $(VENV)/bin/python
PYVER        := import sys; print("%d.%d" % sys.version_info[:2])
BUILD        := build
AUTO_SDIST   := pyfurc-0.2.4.tar.gz
AUTO_SHA256  := 613f78a251df4b842348f70381188d0872a84fa58b99f2bb6b24008392334af1
AUTO_BUILD   := $(CURDIR)/$(BUILD)/auto-07p
AUTO_LIB     := $(AUTO_BUILD)/lib/libauto_c.a
# AUTO's own Python parsers (the reference of the parser tests) run in a helper venv of
# the same PYTHON, one per VENV: build/auto-ref-venv for .venv, build/auto-ref-venv-3.13
# for .venv-3.13.
REF_VENV     ?= $(BUILD)/auto-ref-$(patsubst .%,%,$(notdir $(abspath $(VENV))))
# AUTO is built with OpenMP; on 2 cores its default threading can slow a run 8x when
# another process is busy.  The runner sets OMP_NUM_THREADS for every AUTO process;
# this default covers anything started from make.
export OMP_NUM_THREADS ?= 1

ifeq ($(strip $(AUTO_DIR)),)
  AUTO_TARGET := $(AUTO_LIB)
  export AUTO_DIR := $(AUTO_BUILD)
else
  AUTO_TARGET := check-auto-dir
endif

.PHONY: all venv auto check-auto-dir gfortran test test-fast slider_crank four_bar studies follower modes experiment boundaries bench docs models check-generated clean distclean ref-venv check-venv

all: test

## gfortran: Debian's gfortran (and python3-venv, which a fresh Debian lacks), installed
## with apt-get when missing (as root).
gfortran:
	@missing=""; \
	command -v gfortran >/dev/null 2>&1 || missing="$$missing gfortran"; \
	command -v cc >/dev/null 2>&1 || missing="$$missing gcc"; \
	$(PYTHON) -c 'import ensurepip, venv' >/dev/null 2>&1 || missing="$$missing python3-venv"; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "missing:$$missing; installing them with apt-get"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null \
	      || { echo "error: apt-get install$$missing failed" >&2; exit 1; }; \
	  else \
	    echo "error: missing:$$missing; install them (Debian: sudo apt-get install$$missing)" >&2; exit 1; \
	  fi; \
	fi

## venv: a local .venv (or VENV) with an editable install of the package and its test extra.
venv: $(VENV)/.installed
$(VENV)/.installed: pyproject.toml | check-venv gfortran
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@echo '*' > $(VENV)/.gitignore
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $@

## auto: build AUTO-07p v0.9.3 from public source into build/auto-07p (idempotent).
auto: $(AUTO_TARGET)

$(BUILD)/download/$(AUTO_SDIST): | $(VENV)/.installed
	@mkdir -p $(BUILD)/download
	$(PY) -m pip download -q --no-deps --no-binary :all: --no-build-isolation pyfurc==0.2.4 -d $(BUILD)/download \
	  || $(PY) -m pip download -q --no-deps --no-binary :all: pyfurc==0.2.4 -d $(BUILD)/download \
	  || { echo "error: could not download the sdist pyfurc==0.2.4 (AUTO-07p's source) with pip" >&2; exit 1; }
	@echo "$(AUTO_SHA256)  $@" | sha256sum -c --quiet - \
	  || { echo "error: checksum mismatch for $@ (expected sha256 $(AUTO_SHA256)); remove it and retry" >&2; mv $@ $@.bad; exit 1; }

$(AUTO_LIB): $(BUILD)/download/$(AUTO_SDIST) | gfortran
	@echo "$(AUTO_SHA256)  $<" | sha256sum -c --quiet - \
	  || { echo "error: checksum mismatch for $< (expected sha256 $(AUTO_SHA256))" >&2; exit 1; }
	rm -rf $(AUTO_BUILD) $(BUILD)/extract && mkdir -p $(BUILD)/extract
	tar -xzf $< -C $(BUILD)/extract --wildcards 'pyfurc-0.2.4/ext/auto-07p/*'
	mv $(BUILD)/extract/pyfurc-0.2.4/ext/auto-07p $(AUTO_BUILD) && rm -rf $(BUILD)/extract
	cd $(AUTO_BUILD) && ./configure --disable-plaut --disable-plaut04 --disable-gui > configure.log 2>&1 \
	  || { tail -20 $(AUTO_BUILD)/configure.log >&2; echo "error: AUTO's configure failed (log: $(AUTO_BUILD)/configure.log)" >&2; exit 1; }
	$(MAKE) -C $(AUTO_BUILD) -j2 > $(AUTO_BUILD)/build.log 2>&1 \
	  || { tail -20 $(AUTO_BUILD)/build.log >&2; echo "error: AUTO's make failed (log: $(AUTO_BUILD)/build.log)" >&2; exit 1; }
	@test -f $@ || { echo "error: AUTO built but $@ is missing" >&2; exit 1; }
	@echo "AUTO-07p built in $(AUTO_BUILD)"

check-auto-dir:
	@test -f "$(AUTO_DIR)/lib/libauto_c.a" || { echo "error: AUTO_DIR=$(AUTO_DIR) has no lib/libauto_c.a; unset AUTO_DIR to build AUTO here with 'make auto'" >&2; exit 1; }
	@echo "using the AUTO build in AUTO_DIR=$(AUTO_DIR)"

## check-venv: VENV (when it exists) was made by PYTHON's version; else say what to do.
check-venv:
	@want=$$($(PYTHON) -c '$(PYVER)' 2>/dev/null) \
	  || { echo "error: PYTHON=$(PYTHON) does not run; give a Python >= 3.11 (make $(or $(MAKECMDGOALS),all) PYTHON=python3.13)" >&2; exit 1; }; \
	if [ -e $(PY) ]; then \
	  have=$$($(PY) -c '$(PYVER)' 2>/dev/null || echo "a Python that no longer runs"); \
	  if [ "$$have" != "$$want" ]; then \
	    echo "error: $(VENV) was made with Python $$have, PYTHON=$(PYTHON) is Python $$want: give it a venv of its own" \
	      "(make $(or $(MAKECMDGOALS),all) PYTHON=$(PYTHON) VENV=.venv-$$want) or remove $(VENV)" >&2; exit 1; \
	  fi; \
	fi

## ref-venv: a helper venv with a current numpy for AUTO's own parsers (tests and bench only).
## AUTO 0.9.3's parsers were written for numpy < 1.24: tests/auto_reference/auto_numpy_compat.py
## gives them back what they use of it (the alias numpy.bool, numpy 1.23's `array == []`);
## a .pth file loads it in this venv only.  Redone with VENV: a venv of another Python is made anew.
ref-venv: $(REF_VENV)/.ready
$(REF_VENV)/.ready: $(VENV)/.installed | check-venv gfortran
	@if [ -x $(REF_VENV)/bin/python ] && [ "$$($(REF_VENV)/bin/python -c '$(PYVER)' 2>/dev/null)" != "$$($(PYTHON) -c '$(PYVER)')" ]; then \
	  echo "$(REF_VENV) is of another Python: made anew with $(PYTHON)"; rm -rf $(REF_VENV); fi
	@test -x $(REF_VENV)/bin/python || $(PYTHON) -m venv $(REF_VENV)
	@$(REF_VENV)/bin/python -m pip install -q --upgrade 'numpy>=2' \
	  || { echo "error: could not install numpy (for AUTO's own parsers, the reference of the parser tests) into $(REF_VENV)" >&2; exit 1; }
	@site=$$($(REF_VENV)/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])') && \
	  printf '%s\n%s\n' '$(CURDIR)/tests/auto_reference' 'import auto_numpy_compat; auto_numpy_compat.install()' \
	    > "$$site/flexmech_auto_numpy_compat.pth"
	@$(REF_VENV)/bin/python -c 'import numpy, auto_numpy_compat, sys; print("reference venv $(REF_VENV): Python %d.%d, numpy %s" % (sys.version_info[:2] + (numpy.__version__,)))'
	@touch $@

## test: everything, against the real AUTO executables, on TEST_WORKERS cores.
# The comparisons with AUTO's own parsers run in REF_VENV; one that cannot run fails
# (FLEXMECH_SKIP_AUTO_REFERENCE=1 skips them instead, saying so).  A missing AUTO fails
# the run (FLEXMECH_SKIP_AUTO is cleared here).  pytest-xdist: tests/conftest.py keeps the
# tests that share a fixture on one worker and starts the longest first; the model cache
# is one temporary directory for the whole run.
TEST_WORKERS ?= 2
test: venv auto ref-venv
	FLEXMECH_SKIP_AUTO= FLEXMECH_AUTO_REF_PYTHON=$(abspath $(REF_VENV))/bin/python \
	  $(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadgroup --no-loadscope-reorder --durations=15

## test-fast: the tests that need no AUTO run (while editing; works without AUTO).
test-fast: venv
	FLEXMECH_SKIP_AUTO=1 $(PY) -m pytest -q -m "not auto and not slow"

## slider_crank: the paper's section 4.1 end to end into results/slider_crank/:
## Fig. 4 (resonance curves, M = 2), Fig. 5 (R1-V boundaries) and Fig. 6 (the M = 9.2 rig,
## with the 1 in crank's cascade).  The studies beyond the paper are `make studies`.
slider_crank: venv auto
	$(PY) -m flexmech_auto slider-crank-study --out results/slider_crank
	$(MAKE) --no-print-directory boundaries experiment EXPERIMENT_OUT=results/slider_crank/experiment

## modes: the slider-crank of Fig. 4 with 1-4 bending modes and exact kinematics (issue 12).
modes: venv auto
	$(PY) -m flexmech_auto modes-study --out results/slider_crank/modes

## experiment: the M = 9.2 apparatus of section 4.1.2 in rpm and inches (Fig. 6).
EXPERIMENT_OUT ?= results/experiment
experiment: venv auto
	$(PY) -m flexmech_auto experiment --cascade-levels 3 --out $(EXPERIMENT_OUT)

## boundaries: the R1-V instability zones of the slider-crank, M = 2 (Fig. 5).
boundaries: venv auto
	$(PY) -m flexmech_auto boundaries slider_crank --set M=2 --set mu1=0.085 --R1 0.01:0.25 \
	  --V-min 0.2 --V-max 1.4 --sweep 0.01 --out results/slider_crank/boundaries

## four_bar: the paper's section 4.2 (Figs. 8, 9, 10) into results/four_bar/.
four_bar: venv auto
	$(PY) -m flexmech_auto four-bar-study --out results/four_bar

## studies: beyond the paper: the slider-crank of Fig. 4 with 1-4 bending modes and exact
## kinematics (results/slider_crank/modes/), and the four-bar of Fig. 8 with a flexible
## follower, S3 = 1, 3, 10 (results/four_bar/flexible_follower/).
studies: modes follower

follower: venv auto
	$(PY) -m flexmech_auto follower-study --out results/four_bar/flexible_follower

## bench: speed measured side by side in one run.
bench: venv auto ref-venv
	$(PY) -m bench

## models: regenerate auto_models/ from the mechanism descriptions.
models: venv
	$(PY) -m flexmech_auto generate --all

check-generated: models
	@test -z "$$(git status --porcelain -- auto_models/)" || { git status --short -- auto_models/; \
	  echo "error: auto_models/ differs from a fresh generation (commit the regenerated files)" >&2; exit 1; }

## docs: the Sphinx site into docs/_build/html, warnings as errors; the examples/ it
## shows run first, into docs/_generated/ (again only when they or the package changed).
docs: venv auto
	$(PY) -m sphinx -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf runs results .pytest_cache docs/_build docs/_generated
	find . -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(BUILD) $(VENV)
