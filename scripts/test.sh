#!/usr/bin/env bash
# The whole test suite: Rust (unit, doc, integration, CLI), then the Python package in a fresh
# venv, then a smoke run of every criterion bench. Run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test --workspace"
cargo test --workspace

echo "== python: venv + pip install .[test] + pytest"
PY=${PYTHON:-python3}
"$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q ".[test]"
# every optional test dependency is installed and the CLI built: a skipped test fails
HOMOG_TEST_NO_SKIP=1 .venv/bin/python -m pytest -q tests/python

echo "== cargo test --workspace --benches (each bench once, as a smoke test)"
cargo test --workspace --benches

echo "== browser test of homog serve (scripts/browser_test.sh)"
./scripts/browser_test.sh
