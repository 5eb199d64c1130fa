#!/usr/bin/env bash
# Builds the files that ship, portable and stripped, into target/dist:
#   libcapsule_lbm.so, libcapsule_lbm.a   the C library (glibc >= 2.17; SONAME libcapsule_lbm.so.<ABI major>)
#   libcapsule_lbm_fmu.so                 the FMU's binary (glibc >= 2.17)
#   debug/NAME.debug                      the debug info split off each of them (gdb finds it
#                                         through the .gnu_debuglink section, beside the file or in .debug/)
# then packages the FMU (target/fmu/capsule_lbm.fmu) with that binary. scripts/install.sh
# installs the C library from target/dist.
#
#   bash scripts/dist.sh              cargo build --release --workspace, linked for glibc 2.17
#                                     (scripts/zig-env.sh), then the above
#   bash scripts/dist.sh --prebuilt   the above from target/release as it is (tests/run_all.sh
#                                     builds it once with scripts/zig-env.sh sourced)
#
# The release profile keeps its line tables (backtraces, perf, cargo bench); only the copies
# that ship are stripped. A binary that needs a glibc newer than 2.17 is refused.
set -euo pipefail
cd "$(dirname "$0")/.."
prebuilt=false
case "${1:-}" in
  --prebuilt) prebuilt=true ;;
  "") ;;
  *) echo "usage: bash scripts/dist.sh [--prebuilt]" >&2; exit 2 ;;
esac
target=${CARGO_TARGET_DIR:-target}
release=$target/release
dist=$target/dist
if ! $prebuilt; then
  . scripts/zig-env.sh
  cargo build --release --workspace
fi

# The newest GLIBC_x.y symbol version FILE needs (its dynamic symbol table).
newest_glibc() { objdump -T "$1" | grep -o 'GLIBC_[0-9.]*' | sed 's/GLIBC_//' | sort -uV | tail -1; }

# ship SRC: writes $dist/NAME stripped and $dist/debug/NAME.debug (the debug info), linked.
ship() {
  local src=$1 name
  name=$(basename "$1")
  [ -f "$src" ] || { echo "dist: $src does not exist (cargo build --release --workspace)" >&2; exit 1; }
  objcopy --only-keep-debug "$src" "$dist/debug/$name.debug"
  objcopy --strip-all --add-gnu-debuglink="$dist/debug/$name.debug" "$src" "$dist/$name"
}

rm -rf "$dist"
mkdir -p "$dist/debug"
for so in libcapsule_lbm.so libcapsule_lbm_fmu.so; do
  v=$(newest_glibc "$release/$so")
  if [ "$(printf '%s\n2.17\n' "$v" | sort -V | tail -1)" != 2.17 ]; then
    echo "dist: $release/$so needs GLIBC_$v (> 2.17): build it with scripts/zig-env.sh sourced (bash scripts/dist.sh without --prebuilt)" >&2
    exit 1
  fi
  ship "$release/$so"
done
# The static library: its objects without debug sections (the linking host picks the glibc).
objcopy --strip-debug "$release/libcapsule_lbm.a" "$dist/libcapsule_lbm.a"
"$release/fmu-pack" --prebuilt
ls -l "$dist" "$dist/debug"
