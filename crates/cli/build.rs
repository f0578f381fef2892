//! Gives the build its git commit as `SUPERTWIST_GIT_HASH` (the ULog `ver_sw`, see
//! `src/ulog/mod.rs`), unless the variable is already set in the build's environment. Outside a
//! git checkout, or without git, nothing is set and `ver_sw` falls back to the crate version.
//! The build script reruns when the checked-out commit moves.

use std::path::Path;
use std::process::Command;

/// Output of `git <args>` in the crate's directory, trimmed, if git ran and succeeded.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=SUPERTWIST_GIT_HASH");
    if std::env::var_os("SUPERTWIST_GIT_HASH").is_some() {
        return;
    }
    let Some(hash) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    if hash.len() != 40 || !hash.bytes().all(|b| b.is_ascii_hexdigit()) {
        return;
    }
    println!("cargo:rustc-env=SUPERTWIST_GIT_HASH={hash}");
    // Rerun when HEAD moves: HEAD itself (a checkout), the branch it names (a commit), and the
    // packed refs.
    if let (Some(dir), Some(common)) = (
        git(&["rev-parse", "--absolute-git-dir"]),
        git(&["rev-parse", "--path-format=absolute", "--git-common-dir"]),
    ) {
        println!(
            "cargo:rerun-if-changed={}",
            Path::new(&dir).join("HEAD").display()
        );
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!(
                "cargo:rerun-if-changed={}",
                Path::new(&common).join(branch).display()
            );
        }
        println!(
            "cargo:rerun-if-changed={}",
            Path::new(&common).join("packed-refs").display()
        );
    }
}
