#!/usr/bin/env bash
# The files that ship and their install, after `bash scripts/dist.sh` (tests/run_all.sh runs
# it with --prebuilt after its build):
#  - glibc: the C library, the FMU's binary and the binary inside target/fmu/capsule_lbm.fmu
#    need no GLIBC_ version above 2.17 (objdump -T) and every strong undefined symbol has a
#    version; a host linked with the static library for glibc 2.17 (zig cc) needs none either.
#  - stripped: no .symtab or .debug_* section in the shipped .so files, no .debug_info in the
#    .a; the split-off .debug files hold .debug_info and match the .gnu_debuglink CRC; sizes.
#  - SONAME libcapsule_lbm.so.<ABI major of the header>.
#  - install (scripts/install.sh --prefix): a C host built with `pkg-config --cflags --libs
#    capsule_lbm` and a CMake project using find_package(capsule_lbm) (shared and static
#    targets) build and run the short shear run, checked against the CLI; find_package refuses
#    a newer ABI.
#  - the Python wheel in target/wheels is manylinux2014 (auditwheel show), when one is there.
# Ends with "packaging: N passed, M failed"; exits non-zero if any check failed.
set -uo pipefail
cd "$(dirname "$0")/../.."
T=${CARGO_TARGET_DIR:-target}
DIST=$T/dist
OUT=$(mkdir -p "$T/packaging" && cd "$T/packaging" && pwd)
PREFIX=$OUT/prefix
PYTHON=${PYTHON:-python3}
rm -rf "$OUT"
mkdir -p "$OUT"
. tests/check.sh
. scripts/zig-env.sh
ZIGCC=$CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_LINKER
ABI=$(sed -n 's/^#define CAPSULE_ABI_VERSION \([0-9]*\)$/\1/p' include/capsule_lbm.h)
MAJOR=$((ABI >> 16))

glibc_at_most_2_17() { # FILE: prints the newest GLIBC_ version FILE needs; fails above 2.17
  local v
  v=$(objdump -T "$1" | grep -o 'GLIBC_[0-9.]*' | sort -uV | tail -1)
  echo "$1 needs $v"
  [ -n "$v" ] && [ "$(printf '%s\nGLIBC_2.17\n' "$v" | sort -V | tail -1)" = GLIBC_2.17 ]
}
undefined_are_versioned() { # FILE: fails on a strong undefined dynamic symbol with no version
  local bad
  bad=$(objdump -T "$1" | grep '\*UND\*' | grep -v '^[0-9a-f]*  w ' | grep -v ' (GLIBC_\| (GCC_' || true)
  [ -z "$bad" ] || { echo "unversioned undefined symbols in $1:"; echo "$bad"; return 1; }
}
stripped() { # FILE: `file` says stripped and no .symtab or .debug_* section is left
  file "$1" | grep -q ', stripped' || { file "$1"; return 1; }
  ! readelf -SW "$1" | grep -E '\.symtab|\.debug_'
}
debuglink_matches() { # FILE DEBUG: DEBUG has .debug_info, and FILE's .gnu_debuglink names it with its CRC
  readelf -SW "$2" | grep -q '\.debug_info' || { echo "$2 has no .debug_info"; return 1; }
  objcopy --dump-section .gnu_debuglink="$OUT/link.bin" "$1" /dev/null 2>/dev/null || objcopy -O binary --only-section=.gnu_debuglink "$1" "$OUT/link.bin"
  "$PYTHON" - "$OUT/link.bin" "$2" <<'PY'
import os, struct, sys, zlib
raw = open(sys.argv[1], "rb").read()
name = raw[: raw.index(b"\0")].decode()
crc = struct.unpack("<I", raw[-4:])[0]
want = zlib.crc32(open(sys.argv[2], "rb").read())
print(f"debuglink {name} crc {crc:08x}; {sys.argv[2]} crc {want:08x}")
sys.exit(0 if name == os.path.basename(sys.argv[2]) and crc == want else 1)
PY
}
shear_run() { # NAME BINARY [ENV...]: runs the short shear run, checks it against the CLI's
  local name=$1 bin=$2
  shift 2
  env "$@" "$bin" "$SCENE" 0.5 0.1 >"$OUT/$name.csv" && "$PYTHON" tests/c/check_shear.py "$OUT/$name.csv" "$OUT/cli.csv"
}
SCENE='{"scene":"shear","radius":4,"domain":[24,16,24],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":2,"threads":2}'
echo "$SCENE" >"$OUT/shear.json"
check cli-reference "$T/release/capsule-lbm" run "$OUT/shear.json" --time 0.5 --interval 0.1 --csv "$OUT/cli.csv" --quiet

# Portable: glibc <= 2.17.
mkdir -p "$OUT/fmu"
check fmu-unzip "$PYTHON" -c "import zipfile,sys; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])" "$T/fmu/capsule_lbm.fmu" "$OUT/fmu"
FMU_SO=$OUT/fmu/binaries/linux64/capsule_lbm.so
for so in "$DIST/libcapsule_lbm.so" "$DIST/libcapsule_lbm_fmu.so" "$FMU_SO"; do
  n=$(basename "$so")
  check "glibc-2.17-$n" glibc_at_most_2_17 "$so"
  check "versioned-undefined-$n" undefined_are_versioned "$so"
done
check fmu-ships-the-dist-binary cmp "$FMU_SO" "$DIST/libcapsule_lbm_fmu.so"
# zig cc links no unwinder into a C program unless asked (-lunwind: its own); gcc adds libgcc_s.
check static-link-glibc-2.17 "$ZIGCC" -std=c99 -Iinclude examples/c/minimal.c "$DIST/libcapsule_lbm.a" -lunwind -lpthread -ldl -lm -o "$OUT/minimal_static_217"
check static-host-glibc-2.17 glibc_at_most_2_17 "$OUT/minimal_static_217"
check run-static-host-glibc-2.17 shear_run minimal_static_217 "$OUT/minimal_static_217"

# Stripped, with the debug info split off; sizes before (target/release) and after.
for n in libcapsule_lbm.so libcapsule_lbm_fmu.so; do
  check "stripped-$n" stripped "$DIST/$n"
  check "debuglink-$n" debuglink_matches "$DIST/$n" "$DIST/debug/$n.debug"
  # A stripped library is at most a quarter of the unstripped one and under 8 MB.
  check "size-$n" sh -c "a=\$(stat -c %s $T/release/$n); b=\$(stat -c %s $DIST/$n); echo \"$n: \$a -> \$b bytes\"; [ \$((4 * b)) -le \$a ] && [ \$b -lt 8000000 ]"
done
check static-lib-no-debug-info sh -c "! readelf -SW $DIST/libcapsule_lbm.a | grep -q '\.debug_info'"
check size-libcapsule_lbm.a sh -c "a=\$(stat -c %s $T/release/libcapsule_lbm.a); b=\$(stat -c %s $DIST/libcapsule_lbm.a); echo \"libcapsule_lbm.a: \$a -> \$b bytes\"; [ \$((2 * b)) -le \$a ]"

# SONAME.
check soname sh -c "readelf -d $DIST/libcapsule_lbm.so | grep -F '(SONAME)' | grep -qF '[libcapsule_lbm.so.$MAJOR]'"

# Install, then hosts through pkg-config and CMake.
check install bash scripts/install.sh --prefix "$PREFIX"
check install-links sh -c "[ \"\$(readlink $PREFIX/lib/libcapsule_lbm.so)\" = libcapsule_lbm.so.$MAJOR ] && [ \"\$(readlink $PREFIX/lib/libcapsule_lbm.so.$MAJOR)\" = libcapsule_lbm.so.$MAJOR.$((ABI & 0xffff)) ]"
export PKG_CONFIG_PATH=$PREFIX/lib/pkgconfig
check pkg-config-version sh -c "[ \"\$(pkg-config --modversion capsule_lbm)\" = $MAJOR.$((ABI & 0xffff)) ]"
check gcc-pkg-config sh -c "gcc -std=c99 -Wall -Wextra -Werror -pedantic examples/c/minimal.c \$(pkg-config --cflags --libs capsule_lbm) -o '$OUT/minimal_pc'"
check pkg-config-host-uses-the-install sh -c "LD_LIBRARY_PATH='$PREFIX/lib' ldd '$OUT/minimal_pc' | grep -qF 'libcapsule_lbm.so.$MAJOR => $PREFIX/lib/libcapsule_lbm.so.$MAJOR'"
check run-pkg-config-host shear_run minimal_pc "$OUT/minimal_pc" LD_LIBRARY_PATH="$PREFIX/lib"
check cmake-configure cmake -S tests/packaging/cmake -B "$OUT/cmake" -DCMAKE_PREFIX_PATH="$PREFIX" -DCAPSULE_LBM_VERSION="$MAJOR.$((ABI & 0xffff))"
check cmake-build cmake --build "$OUT/cmake"
check cmake-host-uses-the-install sh -c "ldd '$OUT/cmake/minimal_shared' | grep -qF 'libcapsule_lbm.so.$MAJOR => $PREFIX/lib/libcapsule_lbm.so.$MAJOR'"
check run-cmake-shared shear_run cmake_shared "$OUT/cmake/minimal_shared"
check run-cmake-static shear_run cmake_static "$OUT/cmake/minimal_static"
check cmake-refuses-newer-abi sh -c "! cmake -S tests/packaging/cmake -B '$OUT/cmake-newer' -DCMAKE_PREFIX_PATH='$PREFIX' -DCAPSULE_LBM_VERSION=$MAJOR.$(((ABI & 0xffff) + 1))"
check cmake-refuses-other-major sh -c "! cmake -S tests/packaging/cmake -B '$OUT/cmake-major' -DCMAKE_PREFIX_PATH='$PREFIX' -DCAPSULE_LBM_VERSION=$((MAJOR + 1)).0"

# The Python wheel.
wheels=("$T"/wheels/capsule_lbm-*.whl)
if [ -f "${wheels[0]}" ]; then
  check wheel-manylinux2014 sh -c "'$PYTHON' -m auditwheel show '${wheels[0]}' | tee /dev/stderr | grep -q 'manylinux_2_17_x86_64'"
fi
finish packaging
