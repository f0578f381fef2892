//! Test support (included with `#[path = "py/pyenv.rs"] mod pyenv;`): a pinned Python virtual
//! environment under the cargo target directory, created on first use, for the real-client
//! tests (pymavlink, pyulog, MAVSDK: `mavsdk` 4.x ships its native library in the wheel).
//!
//! A missing or broken Python makes the calling test FAIL with a message saying what to
//! install; it never skips. The interpreter is `python3` on `PATH`, or `$SUPERTWIST_PYTHON`.
//! Creation is guarded by a lock directory so that test binaries running at the same time do
//! not build the same environment twice; a `.ready` marker holding the exact requirements
//! makes later runs reuse it without touching the network.
#![allow(dead_code)]

use std::{
    path::{Path, PathBuf},
    process::Command,
    time::{Duration, SystemTime},
};

/// The pinned packages of the real-client tests.
pub const REQUIREMENTS: &[&str] = &["pymavlink==2.4.50", "pyulog==1.3.0", "mavsdk==4.1.0"];

fn python() -> String {
    std::env::var("SUPERTWIST_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd.output().unwrap_or_else(|e| {
        panic!(
            "{what}: could not start {:?} ({e}). The real-client tests need Python 3 with the \
             venv module (Debian: apt-get install python3 python3-venv), or set SUPERTWIST_PYTHON.",
            cmd.get_program()
        )
    });
    assert!(
        out.status.success(),
        "{what} failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The directory of the shared virtual environment with [`REQUIREMENTS`] installed, creating it
/// if needed. Panics (fails the test) if Python or pip cannot provide it.
pub fn venv() -> PathBuf {
    venv_named("supertwist-pyvenv", REQUIREMENTS)
}

/// As [`venv`], for another set of pinned `requirements`, in its own environment `name` under
/// the cargo target directory (the Python package's tests: numpy, gymnasium, Ray, maturin).
pub fn venv_named(name: &str, requirements: &[&str]) -> PathBuf {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let dir = base.join(name);
    let want = requirements.join("\n");
    let ready = dir.join(".ready");
    if std::fs::read_to_string(&ready).ok().as_deref() == Some(want.as_str()) {
        return dir;
    }
    let lock = base.join(format!("{name}.lock"));
    let _guard = Lock::acquire(&lock);
    if std::fs::read_to_string(&ready).ok().as_deref() == Some(want.as_str()) {
        return dir;
    }
    let _ = std::fs::remove_dir_all(&dir);
    run(
        Command::new(python()).args(["-m", "venv"]).arg(&dir),
        "creating the Python venv",
    );
    run(
        Command::new(dir.join("bin").join("python"))
            .args(["-m", "pip", "install", "--disable-pip-version-check", "-q"])
            .args(requirements),
        "pip install of the pinned test packages",
    );
    std::fs::write(&ready, want).expect("writing the venv marker");
    dir
}

/// Path of a program installed in the venv (`python`, `ulog_info`, ...).
pub fn bin(venv: &Path, name: &str) -> PathBuf {
    venv.join("bin").join(name)
}

struct Lock(PathBuf);

impl Lock {
    fn acquire(path: &Path) -> Lock {
        let start = SystemTime::now();
        loop {
            match std::fs::create_dir(path) {
                Ok(()) => return Lock(path.to_path_buf()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // A lock older than 15 minutes belongs to a dead process.
                    let stale = std::fs::metadata(path)
                        .and_then(|m| m.modified())
                        .ok()
                        .and_then(|t| t.elapsed().ok())
                        .is_some_and(|age| age > Duration::from_secs(900));
                    if stale {
                        let _ = std::fs::remove_dir(path);
                        continue;
                    }
                    assert!(
                        start.elapsed().unwrap_or_default() < Duration::from_secs(900),
                        "waited 15 minutes for {path:?}"
                    );
                    std::thread::sleep(Duration::from_millis(200));
                }
                Err(e) => panic!("cannot create the lock {path:?}: {e}"),
            }
        }
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir(&self.0);
    }
}
