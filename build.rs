//! Build script: records the git commit of the build (`git rev-parse HEAD`, or "unknown"
//! outside a git checkout) as `CAPSULE_LBM_GIT_COMMIT`, written into every trace's `/scene`.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=CAPSULE_LBM_GIT_COMMIT={commit}");
    println!("cargo:rerun-if-changed=build.rs");
    // Rebuild when HEAD moves (a commit, a checkout: the reflog grows); these paths also work
    // in a worktree. Only files that exist are named: cargo counts a missing one as changed
    // on every build, which would rebuild the core in each cargo call (a checkout may have
    // no packed-refs, or only a packed branch ref).
    let refs = git(&["symbolic-ref", "-q", "HEAD"]);
    let paths = ["HEAD", "logs/HEAD", "packed-refs"].into_iter().map(str::to_string).chain(refs);
    for p in paths {
        if let Some(path) = git(&["rev-parse", "--git-path", &p]).filter(|p| std::path::Path::new(p).exists()) {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
