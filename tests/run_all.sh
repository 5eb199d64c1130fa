#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: installs what the tests need (a Python
# venv from PyPI, Debian packages with apt-get when missing), runs the Rust tests in release
# profile, builds the CLI, the C libraries, the FMU and the Python wheel, then the C/C++ host
# tests and the Python tests (fmpy, mcap, the module).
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

echo "== Build: CLI and C libraries, FMU (cargo fmu), Python wheel into .venv"
cargo build --release
cargo fmu
.venv/bin/python -m pip install -q .

echo "== C ABI hosts: gcc/g++ against include/capsule_lbm.h, shared and static, valgrind"
PYTHON=.venv/bin/python bash tests/c/run.sh

echo "== Python tests: FMU under fmpy, MCAP traces, the Python module"
.venv/bin/python -m pytest -q -rsx tests/python
