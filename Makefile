# Quick start (README): `make demo` and `make test`. Each creates .venv and installs into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test lint bench clean mutate planted

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# After installing, the warm-up compiles the engine's numba kernels into numba's on-disk cache
# (about 5 s once), so that the first sweep or search loads them instead of compiling them.
WARM_UP := $(BIN)/python -c "from mountopt.batch.compiled import warm_up; warm_up()"

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e .
	$(WARM_UP)
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	$(WARM_UP)
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/mountopt analyze problems/lathe.toml
	$(BIN)/mountopt solve problems/lathe-select.toml

test: $(VENV)/.installed-test
	$(BIN)/ruff check mountopt tests benchmarks
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/python -m pytest -q -n auto --dist loadgroup

bench: $(VENV)/.installed-test
	$(BIN)/python benchmarks/bench_analysis.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache

# Mutation testing (not in CI: about 15 s per mutant here). FILES= limits it to some modules,
# e.g. `make mutate FILES=mountopt/dynamics/static.py`; see tests/README.md.
FILES ?=
mutate: $(VENV)/.installed-test
	$(BIN)/python tests/mutation/mutate.py $(FILES)

# The planted bugs of issue 19, each applied to a copy of the tree: the suite must catch all.
planted: $(VENV)/.installed-test
	$(BIN)/python tests/mutation/planted.py
