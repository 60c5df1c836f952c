# sonarq — every task a developer or CI runs. `make help` lists them.
SHELL := /bin/bash
.DEFAULT_GOAL := help
PYTHON ?= python3
VENV ?= .venv
VENV_ABS := $(abspath $(VENV))
PY := $(VENV_ABS)/bin/python
PY_DEPS := "maturin>=1.16,<2" pytest hypothesis numpy gymnasium mcap mcap-protobuf-support protobuf mypy ruff "matplotlib>=3.5" pillow pygame
WHEEL_DIR := target/wheels
# `make test` builds the wheel in the dev profile, reusing the test build's optimised
# dependencies; `pip install .` and the benchmarks use release.
WHEEL_PROFILE ?= dev

.PHONY: help
help: ## List the targets
	@grep -hE '^[a-zA-Z_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*?## "}; {printf "  \033[36m%-14s\033[0m %s\n", $$1, $$2}'

.PHONY: test
test: lint rust-test py-test py-lint ## The one test command: lint, Rust tests, wheel + pytest, stubs

.PHONY: lint
lint: ## rustfmt check, clippy with -D warnings, rustdoc with -D warnings
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --locked -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked

.PHONY: rust-test
rust-test: ## Rust unit, integration and doc tests (default members: no Python needed)
	cargo test --locked

$(VENV_ABS)/.deps: pyproject.toml
	$(PYTHON) -m venv $(VENV_ABS)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet $(PY_DEPS)
	touch $@

.PHONY: venv
venv: $(VENV_ABS)/.deps ## Create .venv with the Python build and test tools

.PHONY: wheel
wheel: venv ## Build the wheel with maturin (WHEEL_PROFILE=dev|release) and install it into .venv
	rm -rf $(WHEEL_DIR)
	$(VENV_ABS)/bin/maturin build --profile $(WHEEL_PROFILE) --locked --quiet --interpreter $(PY) --out $(WHEEL_DIR)
	$(PY) -m pip install --quiet --force-reinstall --no-deps $(WHEEL_DIR)/*.whl

.PHONY: py-test
py-test: wheel ## pytest against the installed wheel
	$(PY) -m pytest -q

.PHONY: py-lint
py-lint: venv ## ruff, and mypy's stubtest of the hand-written stubs against the wheel
	$(VENV_ABS)/bin/ruff check python benches experiments
	$(VENV_ABS)/bin/ruff format --check python benches experiments
	$(PY) -m mypy.stubtest sonarq._sonarq

.PHONY: results
results: ## Run experiments/ (release wheel) and write docs/RESULTS.md + docs/results/*.png
	$(MAKE) wheel WHEEL_PROFILE=release
	$(PY) experiments/make_results.py

.PHONY: bench
bench: ## Criterion benchmarks (release; no HTML plots: criterion's plotters backend needs system fonts the bundled ab_glyph build does not register)
	cargo bench --locked -- --noplot

.PHONY: bench-py
bench-py: ## Python steps/s: Env, Gymnasium, VecEnv, train, against CartPole-v1
	$(MAKE) wheel WHEEL_PROFILE=release
	$(PY) benches/python_step.py

# `make bench-compare`: sonarq against IR-SIM, irsim-x and a NumPy learning step, in own venvs (never
# part of `make test`: it takes minutes).
COMPARE_VENV ?= .venv-compare
COMPARE_VENV_ABS := $(abspath $(COMPARE_VENV))
COMPARE_PY := $(COMPARE_VENV_ABS)/bin/python
COMPARE_DEPS := "ir-sim==2.12.0" numpy gymnasium "maturin>=1.16,<2"
COMPARE_WHEEL_DIR := target/wheels-compare

$(COMPARE_VENV_ABS)/.deps:
	$(PYTHON) -m venv $(COMPARE_VENV_ABS)
	$(COMPARE_PY) -m pip install --quiet --upgrade pip
	$(COMPARE_PY) -m pip install --quiet $(COMPARE_DEPS)
	touch $@

# irsim-x (C++/pybind11 sdist, built here: needs a C++17 compiler) in a second venv, since its
# module is also named `irsim`. If it does not build, the venv is removed and compare.py
# falls back to irsim-x's stored figure (issue 17), labelled as such.
COMPARE_X_VENV ?= .venv-compare-x
COMPARE_X_VENV_ABS := $(abspath $(COMPARE_X_VENV))
COMPARE_X_PY := $(COMPARE_X_VENV_ABS)/bin/python
COMPARE_X_DEPS := "irsim-x==1.1.4" numpy

$(COMPARE_X_VENV_ABS)/.deps:
	$(PYTHON) -m venv $(COMPARE_X_VENV_ABS)
	$(COMPARE_X_PY) -m pip install --quiet --upgrade pip
	if $(COMPARE_X_PY) -m pip install --quiet $(COMPARE_X_DEPS); then touch $@; else \
	  echo "irsim-x did not build: benches/compare.py uses its stored figure"; rm -rf $(COMPARE_X_VENV_ABS); fi

.PHONY: bench-compare
bench-compare: $(COMPARE_VENV_ABS)/.deps $(COMPARE_X_VENV_ABS)/.deps ## sonarq vs IR-SIM, irsim-x and NumPy (own venvs): writes benches/RESULTS.md
	rm -rf $(COMPARE_WHEEL_DIR)
	$(COMPARE_VENV_ABS)/bin/maturin build --release --locked --quiet --interpreter $(COMPARE_PY) --out $(COMPARE_WHEEL_DIR)
	$(COMPARE_PY) -m pip install --quiet --force-reinstall --no-deps $(COMPARE_WHEEL_DIR)/*.whl
	cargo build --release --locked --example agent_throughput
	IRSIMX_PYTHON=$(COMPARE_X_PY) $(COMPARE_PY) benches/compare.py

.PHONY: fmt
fmt: ## Format the Rust and Python code
	cargo fmt --all
	$(VENV_ABS)/bin/ruff format python benches experiments
