#!/usr/bin/env bash
# Instructions per domain node (NX NY NZ) and step of our fluid step, counted by callgrind
# (exact, unlike times on a shared machine):
#   bash examples/peer/instructions.sh [CASE [PRECISION [NXxNYxNZ]]]
# defaults: periodic f64 48x24x48, 1 thread. Two runs (2 and 12 timed steps) are differenced,
# so set-up and warm-up cancel. Needs valgrind; about 30 s.
set -euo pipefail
cd "$(dirname "$0")/../.."
case=${1:-periodic} precision=${2:-f64} domain=${3:-48x24x48}
cargo build -q --release --example peer_ours
bin=target/release/examples/peer_ours
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" fluid "$case" "$precision" 1 "$1" "$domain" 2>&1 |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
a=$(count 2)
b=$(count 12)
nodes=$(echo "$domain" | tr 'x' '*' | bc)
echo "$case $precision $domain: $(echo "scale=1; ($b - $a) / 10 / $nodes" | bc) instructions per domain node and step"
