#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: installs what the tests need (a Python
# venv from PyPI, Debian packages with apt-get when missing), then the Rust tests in release
# profile, then the host tests.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
for tool in gcc g++ valgrind; do command -v "$tool" >/dev/null || need_apt+=("$tool"); done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "== installing ${need_apt[*]} with apt-get"
  apt-get update -qq && apt-get install -y -qq "${need_apt[@]}"
fi

echo "== Python test venv (.venv)"
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -r tests/requirements.txt

echo "== Rust tests (release)"
cargo test --release --workspace

echo "== Python module: build the wheel into .venv (maturin from PyPI as the build backend)"
# The C ABI comparison in tests/python reads target/release/libcapsule_lbm.so.
cargo build --release --lib
.venv/bin/python -m pip install -q .

echo "== Python tests"
.venv/bin/python -m pytest -q -rsx tests/python/test_python.py
