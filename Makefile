# robopath: these commands do all the set-up on a fresh machine (Python >= 3.11 and git):
#   make demo   # create .venv, install robopath (its base dependencies only), run the thesis
#               # reproduction on the bundled configs: tables, JSON/CSV and out/reproduce/index.html
#   make test   # create .venv, install robopath with its test extras, run the test suite
#   make notebook  # also install the notebook extra (JupyterLab, ipywidgets), open JupyterLab on notebooks/
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
BASE_STAMP := $(VENV)/.robopath-base-installed
STAMP  := $(VENV)/.robopath-installed
NOTEBOOK_STAMP := $(VENV)/.robopath-notebook-installed
OUT    ?= out/reproduce

.PHONY: demo test bench clean readme notebook

# The demo needs robopath's own dependencies only; the tests add the test extra.
$(BASE_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $(BASE_STAMP)

$(STAMP): $(BASE_STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

$(NOTEBOOK_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[notebook]'
	touch $(NOTEBOOK_STAMP)

# As root (a container), JupyterLab refuses to start without --allow-root. One BLAS thread in
# the kernels: the notebooks' plans are small, and threads cost more than they give there.
notebook: $(NOTEBOOK_STAMP)
	OPENBLAS_NUM_THREADS=1 $(BIN)/jupyter lab notebooks $(if $(filter 0,$(shell id -u)),--allow-root)

demo: $(BASE_STAMP)
	$(BIN)/robopath reproduce --out $(OUT)

# Two test workers on two cores (pytest-xdist), a file per worker at a time (its module
# fixtures are computed once): the suite in about half the time of one process.
test: $(STAMP)
	bash .ci/install-browser.sh
	$(BIN)/python -m pytest -n auto --dist loadfile

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_robot.py
	$(BIN)/python benchmarks/bench_optimizers.py
	$(BIN)/python benchmarks/bench_arms.py
	$(BIN)/python benchmarks/bench_clearance.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_long_paths.py
	$(BIN)/python benchmarks/bench_scale.py
	$(BIN)/python benchmarks/bench_figures.py
	$(BIN)/python benchmarks/bench_startup.py
	$(BIN)/python -m pip install --quiet -e '.[notebook]'
	$(BIN)/python benchmarks/bench_explorer.py

clean:
	rm -rf $(VENV) out build *.egg-info

readme: $(STAMP)
	$(BIN)/python scripts/update_readme.py
