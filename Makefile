# sonarq — every task a developer or CI runs. `make help` lists them.
SHELL := /bin/bash
.DEFAULT_GOAL := help
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: help
help: ## List the targets
	@grep -hE '^[a-zA-Z_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*?## "}; {printf "  \033[36m%-14s\033[0m %s\n", $$1, $$2}'

.PHONY: test
test: lint rust-test ## The one test command: lint, then every Rust test

.PHONY: lint
lint: ## rustfmt check and clippy with -D warnings
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --locked -- -D warnings

.PHONY: rust-test
rust-test: ## Rust unit, integration and doc tests (default members: no Python needed)
	cargo test --locked

.PHONY: bench
bench: ## Criterion benchmarks (release)
	cargo bench --locked

.PHONY: fmt
fmt: ## Format the Rust code
	cargo fmt --all
