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

echo "== C ABI hosts: gcc/g++ against include/capsule_lbm.h, shared and static, valgrind"
PYTHON=.venv/bin/python bash tests/c/run.sh

echo "== FMU: cargo fmu, then fmpy and a C host on the official FMI headers (tests/python/test_fmu.py)"
cargo fmu
.venv/bin/python -m pytest -q tests/python/test_fmu.py

echo "== MCAP traces: CLI binary, then the Python mcap reader tests"
cargo build --release
.venv/bin/python -m pytest -q tests/python/test_trace.py
