//! Helpers shared by the integration tests: a scratch directory per test and a way to run the
//! `supertwist` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty scratch directory for test `name` (removed first if it exists).
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "supertwist-cli-test-{}-{}",
        name,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary with `args` in working directory `cwd`.
pub fn supertwist(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_supertwist"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("the supertwist binary runs")
}

/// Runs the binary with `args` in `cwd` and asserts that it succeeded (showing both streams
/// if not); returns stdout and stderr as text.
pub fn supertwist_ok(cwd: &Path, args: &[&str]) -> (String, String) {
    let o = supertwist(cwd, args);
    let (out, err) = text(&o);
    assert!(
        o.status.success(),
        "{args:?} failed\nstdout:\n{out}\nstderr:\n{err}"
    );
    (out, err)
}

/// Stdout and stderr as text, for assertion messages.
pub fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A short scenario: a 3 s autonomous take-off to 1.5 m, reached at 2.5 s, so that its mission
/// is complete within the run (exit code 0; an unfinished mission exits with 5).
pub const TAKEOFF_3S: &str = r#"
name = "takeoff_3s"

[sim]
duration_s = 3.0
initial_mode = "autonomous"

[[mission.items]]
kind = "takeoff"
z = 1.5
"#;

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Parses `summary.json` of `dir`.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The seven figure stems.
pub const FIGURES: [&str; 7] = [
    "fig1_aerial_xy",
    "fig2_lateral_xz",
    "fig3_lateral_yz",
    "fig4_pose",
    "fig5_position",
    "fig6_control_laws",
    "fig7_rotor_forces",
];
