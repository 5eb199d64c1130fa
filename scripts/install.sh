#!/usr/bin/env bash
# Installs the C library from target/dist (written by scripts/dist.sh) under a prefix:
#   PREFIX/include/capsule_lbm.h
#   PREFIX/lib/libcapsule_lbm.so.MAJOR.MINOR, with the links libcapsule_lbm.so.MAJOR (the
#     SONAME) and libcapsule_lbm.so; PREFIX/lib/libcapsule_lbm.a
#   PREFIX/lib/.debug/libcapsule_lbm.so.debug (split debug info; gdb finds it there)
#   PREFIX/lib/pkgconfig/capsule_lbm.pc          pkg-config --cflags --libs capsule_lbm
#   PREFIX/lib/cmake/capsule_lbm/capsule_lbmConfig.cmake and capsule_lbmConfigVersion.cmake:
#     find_package(capsule_lbm 1.1 REQUIRED), targets capsule_lbm::capsule_lbm (shared) and
#     capsule_lbm::capsule_lbm_static
# MAJOR.MINOR is the C ABI version (CAPSULE_ABI_VERSION in the header), the version that
# pkg-config and CMake report.
#
#   bash scripts/install.sh --prefix PREFIX
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: bash scripts/install.sh --prefix PREFIX" >&2; exit 2; }
[ $# -eq 2 ] && [ "$1" = --prefix ] && [ -n "$2" ] || usage
mkdir -p "$2"
prefix=$(cd "$2" && pwd)
dist=${CARGO_TARGET_DIR:-target}/dist
for f in libcapsule_lbm.so libcapsule_lbm.a debug/libcapsule_lbm.so.debug; do
  [ -f "$dist/$f" ] || { echo "install: $dist/$f does not exist; run bash scripts/dist.sh first" >&2; exit 1; }
done

abi=$(sed -n 's/^#define CAPSULE_ABI_VERSION \([0-9]*\)$/\1/p' include/capsule_lbm.h)
[ -n "$abi" ] || { echo "install: include/capsule_lbm.h has no '#define CAPSULE_ABI_VERSION N'" >&2; exit 1; }
major=$((abi >> 16))
version=$major.$((abi & 0xffff))
soname=$(readelf -d "$dist/libcapsule_lbm.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
if [ "$soname" != "libcapsule_lbm.so.$major" ]; then
  echo "install: $dist/libcapsule_lbm.so has SONAME '$soname', the header's ABI $version wants libcapsule_lbm.so.$major" >&2
  exit 1
fi

lib=$prefix/lib
mkdir -p "$prefix/include" "$lib/.debug" "$lib/pkgconfig" "$lib/cmake/capsule_lbm"
install -m 644 include/capsule_lbm.h "$prefix/include/"
install -m 755 "$dist/libcapsule_lbm.so" "$lib/libcapsule_lbm.so.$version"
ln -sfn "libcapsule_lbm.so.$version" "$lib/$soname"
ln -sfn "$soname" "$lib/libcapsule_lbm.so"
install -m 644 "$dist/libcapsule_lbm.a" "$lib/"
install -m 644 "$dist/debug/libcapsule_lbm.so.debug" "$lib/.debug/"

cat >"$lib/pkgconfig/capsule_lbm.pc" <<PC
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: capsule_lbm
Description: C ABI of capsule-lbm (lattice kinetic D3Q15 capsule simulation)
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -lcapsule_lbm
Libs.private: -lpthread -ldl -lm
PC

cat >"$lib/cmake/capsule_lbm/capsule_lbmConfig.cmake" <<'CMAKE'
# capsule_lbm: the C ABI of capsule-lbm (written by scripts/install.sh).
#   capsule_lbm::capsule_lbm         the shared library
#   capsule_lbm::capsule_lbm_static  the static library (links pthread, dl and m)
get_filename_component(_capsule_lbm_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET capsule_lbm::capsule_lbm)
  add_library(capsule_lbm::capsule_lbm SHARED IMPORTED)
  set_target_properties(capsule_lbm::capsule_lbm PROPERTIES
    IMPORTED_LOCATION "${_capsule_lbm_prefix}/lib/@LIBFILE@"
    IMPORTED_SONAME "@SONAME@"
    INTERFACE_INCLUDE_DIRECTORIES "${_capsule_lbm_prefix}/include")
  add_library(capsule_lbm::capsule_lbm_static STATIC IMPORTED)
  set_target_properties(capsule_lbm::capsule_lbm_static PROPERTIES
    IMPORTED_LOCATION "${_capsule_lbm_prefix}/lib/libcapsule_lbm.a"
    IMPORTED_LINK_INTERFACE_LANGUAGES "C"
    INTERFACE_INCLUDE_DIRECTORIES "${_capsule_lbm_prefix}/include"
    INTERFACE_LINK_LIBRARIES "pthread;dl;m")
endif()
set(capsule_lbm_INCLUDE_DIRS "${_capsule_lbm_prefix}/include")
set(capsule_lbm_LIBRARIES capsule_lbm::capsule_lbm)
unset(_capsule_lbm_prefix)
CMAKE
sed -i "s/@LIBFILE@/libcapsule_lbm.so.$version/; s/@SONAME@/$soname/" "$lib/cmake/capsule_lbm/capsule_lbmConfig.cmake"

# Compatible: the same ABI major and a minor at least the one asked for; 64-bit only.
cat >"$lib/cmake/capsule_lbm/capsule_lbmConfigVersion.cmake" <<CMAKE
set(PACKAGE_VERSION "$version")
if(NOT CMAKE_SIZEOF_VOID_P STREQUAL "8")
  set(PACKAGE_VERSION_UNSUITABLE TRUE)
  set(PACKAGE_VERSION "\${PACKAGE_VERSION} (64-bit)")
elseif(NOT PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
elseif(PACKAGE_FIND_VERSION_MAJOR STREQUAL "$major" AND NOT PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
  if(PACKAGE_FIND_VERSION VERSION_EQUAL PACKAGE_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
else()
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
endif()
CMAKE
echo "installed capsule_lbm $version under $prefix"
