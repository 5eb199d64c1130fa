# Sourced (`. scripts/zig-env.sh`): links every Rust artifact of this shell's cargo calls for
# glibc 2.17, so the libraries, the FMU binary and the Python extension load on any x86_64
# Linux with glibc >= 2.17 (RHEL/CentOS 7 and later, Ubuntu 14.04 and later).
#
# It installs, once, zig (PyPI `ziglang`) and `cargo-zigbuild` into target/zig-venv, writes
# target/tools/zigcc-x86_64-linux-gnu.2.17 (zig cc with zig's glibc 2.17 stubs, through
# cargo-zigbuild's argument filter) and exports it as the host target's linker. Only the link
# changes: the Rust code and the C code of the dependencies are compiled as before, and the
# linker resolves their libc symbols to the oldest versions. Cargo fingerprints the linker, so
# the first build after a native one rebuilds everything; tests/run_all.sh sets it before its
# first cargo call (a fresh clone builds once).
_capsule_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
_capsule_venv=$_capsule_root/target/zig-venv
_capsule_zigcc=$_capsule_root/target/tools/zigcc-x86_64-linux-gnu.2.17
if ! [ -x "$_capsule_venv/bin/cargo-zigbuild" ] || ! "$_capsule_venv/bin/python" -m ziglang version >/dev/null 2>&1; then
  echo "== zig-env: installing ziglang and cargo-zigbuild into $_capsule_venv"
  python3 -m venv "$_capsule_venv"
  "$_capsule_venv/bin/python" -m pip install -q --disable-pip-version-check ziglang==0.17.1 cargo-zigbuild==0.24.1
fi
mkdir -p "$(dirname "$_capsule_zigcc")"
cat >"$_capsule_zigcc.tmp" <<WRAPPER
#!/bin/sh
# zig cc for x86_64-linux-gnu with glibc 2.17 symbol versions (written by scripts/zig-env.sh).
export CARGO_ZIGBUILD_ZIG_COMMAND='$_capsule_venv/bin/python'
export CARGO_ZIGBUILD_ZIG_COMMAND_ARGS='-m ziglang'
export CARGO_ZIGBUILD_ZIG_VERSION='$("$_capsule_venv/bin/python" -m ziglang version)'
# A binary that links libpython (the Python crate's own test binary, which embeds the
# interpreter) needs the glibc that interpreter was built against, so it is linked natively;
# nothing that ships links libpython (an extension module takes its symbols from the host).
for arg in "\$@"; do
  case "\$arg" in -lpython*|*/libpython*) exec cc "\$@" ;; esac
done
exec '$_capsule_venv/bin/cargo-zigbuild' zig cc -- -g -fno-sanitize=all -target x86_64-linux-gnu.2.17 "\$@"
WRAPPER
chmod +x "$_capsule_zigcc.tmp"
# Rewritten only when it changes: cargo fingerprints the linker's path, not its contents.
if cmp -s "$_capsule_zigcc.tmp" "$_capsule_zigcc"; then rm "$_capsule_zigcc.tmp"; else mv "$_capsule_zigcc.tmp" "$_capsule_zigcc"; fi
export CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_LINKER=$_capsule_zigcc
unset _capsule_root _capsule_venv _capsule_zigcc
