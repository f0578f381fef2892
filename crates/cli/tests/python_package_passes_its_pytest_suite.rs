//! The Python package (`python/`, the `supertwist` wheel) installs with `pip install ./python`
//! into a fresh venv and passes its pytest suite (`python/tests/`), which compares it with this
//! crate's `supertwist` binary: run metrics, log.csv, error messages, campaigns byte for byte
//! (local, sharded and on a local Ray cluster), the steppable API and the gymnasium envs.
//!
//! The venv (numpy, gymnasium, Ray, pandas, pytest, maturin; pinned) is made once under the
//! target directory (see `py/pyenv.rs`); the wheel is built by maturin in release, in the
//! workspace's target directory. Without Python, pip or network on the first run the test
//! fails; it never skips.

#[path = "py/pyenv.rs"]
mod pyenv;

use std::path::Path;
use std::process::Command;

/// The pinned packages of the Python package's tests (checked to install for Python 3.11).
const REQUIREMENTS: &[&str] = &[
    "maturin==1.16.0",
    "numpy==2.4.6",
    "gymnasium==1.4.0",
    "ray==2.61.0",
    "pandas==3.1.2",
    "pytest==9.2.0",
];

fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start {:?}: {e}", cmd.get_program()));
    let text = format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{text}",
        out.status
    );
    text
}

#[test]
fn python_package_passes_its_pytest_suite() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let venv = pyenv::venv_named("supertwist-pyvenv-package", REQUIREMENTS);
    let python = pyenv::bin(&venv, "python");
    // The README's install command, with the venv's maturin (no download per run).
    run(
        Command::new(&python)
            .args(["-m", "pip", "install", "--disable-pip-version-check", "-q"])
            .args([
                "--no-build-isolation",
                "--no-deps",
                "--force-reinstall",
                "./python",
            ])
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", path_with(&venv.join("bin")))
            .current_dir(&repo),
        "pip install ./python",
    );
    let out = run(
        Command::new(&python)
            .args([
                "-m",
                "pytest",
                "-q",
                "-p",
                "no:cacheprovider",
                "python/tests",
            ])
            .env("SUPERTWIST_BIN", env!("CARGO_BIN_EXE_supertwist"))
            .env("RAY_USAGE_STATS_ENABLED", "0")
            .current_dir(&repo),
        "pytest python/tests",
    );
    println!("{out}");
    // pytest's summary line: every test passed, none skipped or failed.
    let summary = out
        .lines()
        .rev()
        .find(|l| l.contains(" passed"))
        .unwrap_or_else(|| panic!("no pytest summary:\n{out}"));
    assert!(
        !summary.contains("skipped") && !summary.contains("failed"),
        "{summary}"
    );
}

/// `PATH` with `dir` first (maturin and cargo are found from the build).
fn path_with(dir: &Path) -> std::ffi::OsString {
    let mut paths = vec![dir.to_path_buf()];
    if let Some(p) = std::env::var_os("PATH") {
        paths.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(paths).unwrap_or_default()
}
