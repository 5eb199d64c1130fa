#!/usr/bin/env bash
# The side-by-side benchmark against lbmpy (a benchmark, not a test):
#   bash examples/peer/run.sh [ROUNDS [STEPS]]     (default 5 rounds of 100 steps)
# Installs lbmpy, pystencils and matplotlib from PyPI into target/peer-venv, builds our side
# (examples/peer/ours.rs, release), and runs examples/peer/bench.py, which writes
# docs/data/peer_bench.{csv,json} and docs/peer_bench.png. Needs gcc (pystencils compiles the
# generated kernels with it, with OpenMP). About 10 minutes on 2 cores at the defaults.
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v gcc >/dev/null || { apt-get update -qq && apt-get install -y -qq gcc; }
venv=target/peer-venv
[ -x $venv/bin/python ] || python3 -m venv $venv
$venv/bin/python -m pip install -q --upgrade pip
$venv/bin/python -m pip install -q "lbmpy==2.0" "pystencils==2.0" matplotlib
cargo build --release --example peer_ours
$venv/bin/python examples/peer/bench.py "$@"
