//! Build script: gives `libcapsule_lbm.so` the SONAME `libcapsule_lbm.so.<ABI major>`, the
//! major number of `CAPSULE_ABI_VERSION` in `src/lib.rs`, so a host loads a library of the
//! ABI major it was built for. A host linked in the build tree (`-Ltarget/release`) loads it
//! by that name, so the profile directory gets the link `libcapsule_lbm.so.<major>` →
//! `libcapsule_lbm.so`; `scripts/install.sh` makes the same links in an install.

use std::path::{Path, PathBuf};

/// The ABI major number: `CAPSULE_ABI_VERSION >> 16`, read from the constant's definition.
fn abi_major(lib_rs: &str) -> Result<u32, String> {
    const DEF: &str = "pub const CAPSULE_ABI_VERSION: u32 = 0x";
    let line = lib_rs
        .lines()
        .find_map(|l| l.trim().strip_prefix(DEF))
        .ok_or_else(|| format!("src/lib.rs has no line `{DEF}…;`"))?;
    let hex: String = line.trim_end_matches(';').chars().filter(|c| *c != '_').collect();
    let version = u32::from_str_radix(&hex, 16).map_err(|e| format!("CAPSULE_ABI_VERSION 0x{hex}: {e}"))?;
    Ok(version >> 16)
}

fn main() {
    println!("cargo:rerun-if-changed=src/lib.rs");
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux") {
        return;
    }
    let lib_rs = Path::new(&std::env::var("CARGO_MANIFEST_DIR").unwrap()).join("src/lib.rs");
    let text = std::fs::read_to_string(&lib_rs).unwrap_or_else(|e| panic!("reading {}: {e}", lib_rs.display()));
    let major = abi_major(&text).unwrap_or_else(|e| panic!("ffi/build.rs: {e}"));
    let soname = format!("libcapsule_lbm.so.{major}");
    println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,{soname}");
    #[cfg(unix)]
    if let Some(dir) = profile_dir() {
        link_soname(&dir, &soname);
    }
}

/// The profile directory (`target/release`) from `OUT_DIR` (`<profile>/build/<package>/out`).
#[cfg(unix)]
fn profile_dir() -> Option<PathBuf> {
    let out = PathBuf::from(std::env::var_os("OUT_DIR")?);
    let dir = out.ancestors().nth(3)?;
    (out.parent()?.parent()?.file_name()? == "build").then(|| dir.to_path_buf())
}

/// `dir/soname` → `libcapsule_lbm.so`, replacing an older link; a failure only warns (the
/// library itself builds either way).
#[cfg(unix)]
fn link_soname(dir: &Path, soname: &str) {
    let link = dir.join(soname);
    if std::fs::read_link(&link).is_ok_and(|t| t == Path::new("libcapsule_lbm.so")) {
        return;
    }
    let _ = std::fs::remove_file(&link);
    if let Err(e) = std::os::unix::fs::symlink("libcapsule_lbm.so", &link) {
        println!("cargo:warning=linking {} -> libcapsule_lbm.so: {e}", link.display());
    }
}
