#!/usr/bin/env bash
# The browser test of `homog serve` (tests/browser/test_serve.py): installs what it needs —
# Debian's chromium through apt when /usr/bin/chromium is missing and apt is usable, Playwright
# for Python and pytest into .venv-browser (Playwright never downloads a browser here: the test
# points it at the system Chromium) — builds `homog` in the test profile (target/debug/homog,
# the binary `cargo test --workspace` links for the CLI's tests) and runs the test. Where no
# browser can be installed it skips loudly: a line starting `SKIPPED browser test:` and the
# reason. Run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."

skip() {
    echo "SKIPPED browser test: $*"
    exit 0
}

CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$CHROMIUM" ]; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        echo "== browser test: apt-get install chromium"
        export DEBIAN_FRONTEND=noninteractive
        apt-get install -y -q chromium >/dev/null 2>&1 \
            || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1; } \
            || skip "apt-get install chromium failed"
    else
        skip "$CHROMIUM is missing and apt-get is not usable here (not root or no apt)"
    fi
fi
[ -x "$CHROMIUM" ] || skip "$CHROMIUM is still missing after apt-get install chromium"

echo "== browser test: venv with playwright and pytest"
PY=${PYTHON:-python3}
[ -x .venv-browser/bin/python ] || "$PY" -m venv .venv-browser \
    || skip "cannot create a Python venv ($PY -m venv)"
.venv-browser/bin/python -m pip install -q playwright pytest \
    || skip "pip install playwright pytest failed"

# `cargo test --workspace --no-run` links target/debug/homog with the features the workspace's
# tests unify (a no-op after `cargo test --workspace`); `cargo build -p homog-cli` resolves other
# features for homog-core and its dependencies and rebuilds them (minutes)
echo "== browser test: cargo test --workspace --no-run (target/debug/homog)"
cargo test -q --workspace --no-run

echo "== browser test: pytest tests/browser"
start=$(date +%s)
CHROMIUM="$CHROMIUM" HOMOG_BIN="$PWD/target/debug/homog" \
    .venv-browser/bin/python -m pytest -q tests/browser
echo "browser test: $(( $(date +%s) - start )) s"
