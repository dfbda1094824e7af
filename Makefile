# One virtual environment in .venv; every target installs into it if needed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install example test docs validation derive bench bench-allocation clean

install: $(STAMP)

# Runs a command with a line every 8 s while it works: venv's ensurepip and pip's install steps print
# nothing for up to a minute outside a terminal. Ctrl-C stops the command.
HEARTBEAT = sh -c '"$$@" & job=$$!; t=0; trap "kill $$job; exit 130" INT TERM; \
	while kill -0 $$job 2>/dev/null; do sleep 2; t=$$((t + 2)); \
	[ $$((t % 8)) -eq 0 ] && kill -0 $$job 2>/dev/null && echo "  (still working: $$t s)"; done; wait $$job' heartbeat

# pip's own output shows what is downloaded and built (about two minutes on a fresh machine)
$(STAMP): pyproject.toml
	@echo "installing maglev_sym and its dependencies into $(VENV) (about two minutes the first time)"
	@echo "$(PYTHON) -m venv $(VENV)" && $(HEARTBEAT) $(PYTHON) -m venv $(VENV)
	@echo "$(PY) -m pip install --upgrade pip" && $(HEARTBEAT) $(PY) -m pip install --upgrade pip
	@echo "$(PY) -m pip install -e '.[test]'" && $(HEARTBEAT) $(PY) -m pip install -e '.[test]'
	touch $(STAMP)

# paper case 1 (docs/theory.md §4) on the bogie model with irregularities: HDF5 and PNG in out/
example: $(STAMP)
	$(VENV)/bin/maglev-sym run studies/paper_case1.toml -o out/paper_case1_bogie.h5 --png out/paper_case1_bogie.png

test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -q --durations=25

# the documentation site in site/, warnings as errors (mkdocs.yml: strict); the reference pages are
# generated from the code as it builds (docs/hooks.py)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict

# docs/validation.md from a pytest run of the checks docs/theory.md §9 lists
validation: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) docs/gen_validation.py

derive: $(STAMP)
	$(PY) -m derive

bench: $(STAMP)
	$(PY) -m bench

bench-allocation: $(STAMP)
	$(PY) -m bench.allocation


clean:
	rm -rf $(VENV) generated/*/build site
