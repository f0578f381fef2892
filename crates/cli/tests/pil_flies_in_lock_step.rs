//! `supertwist pil` flies the forest-fire mission in lock step with the controller running as
//! firmware on an emulated STM32F405 (QEMU netduinoplus2): 10 s of it complete with every output
//! of `run`, one firmware update per controller step, the firmware in the same mode as the
//! simulator's controller at every update, rotor commands within 1e-3 rad/s of the host f32
//! build on the same inputs, a stack high-water mark within 16 KiB, and instruction counts,
//! flash and RAM reported. The whole 80 s mission completes its mission within the host run's
//! acceptance bounds. Frames go over semihosting pipes by default; over the USART (as a board is
//! wired) the same flight gives the same log, byte for byte.
//!
//! Under CI (`CI=true`) a missing QEMU or firmware fails the test; elsewhere a missing firmware
//! is built here (`cargo build` in `firmware/`), and a missing QEMU skips it with a message.

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The firmware ELF and the host twin, built here if missing (not under CI).
fn firmware() -> &'static (PathBuf, PathBuf) {
    static BUILT: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    BUILT.get_or_init(|| {
        let elf = repo().join(supertwist_cli::pil::DEFAULT_FIRMWARE);
        let twin = repo().join(supertwist_cli::pil::DEFAULT_HOST_F32);
        if !(elf.is_file() && twin.is_file()) {
            assert!(
                !under_ci(),
                "CI: the firmware must be built before the tests ({} / {} missing); .ci/run \
                 builds it",
                elf.display(),
                twin.display()
            );
            let fw = repo().join("firmware");
            for args in [
                &[
                    "build",
                    "--release",
                    "-p",
                    "supertwist-fw",
                    "--target",
                    "thumbv7em-none-eabihf",
                ][..],
                &["build", "--release", "-p", "supertwist-host-f32"][..],
            ] {
                let ok = Command::new(env!("CARGO"))
                    .current_dir(&fw)
                    .args(args)
                    .env_remove("CARGO_TARGET_DIR")
                    .status()
                    .expect("cargo runs");
                assert!(ok.success(), "building the firmware failed: cargo {args:?}");
            }
        }
        (elf, twin)
    })
}

/// True if QEMU is there; under CI its absence fails.
fn qemu_present() -> bool {
    let ok = Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok || !under_ci(),
        "CI: qemu-system-arm is missing (.ci/run installs it with apt-get)"
    );
    if !ok {
        eprintln!("qemu-system-arm not found: PIL test not run (apt-get install qemu-system-arm)");
    }
    ok
}

/// Flies the forest-fire scenario for `duration_s` (None: as it is) under `pil` with frames over
/// `transport`; returns the output directory and its summary.
fn fly(name: &str, duration_s: Option<f64>, transport: &str) -> (PathBuf, serde_json::Value) {
    let (elf, twin) = firmware();
    let dir = scratch(name);
    let mut scenario = supertwist_sim::Scenario::forest_fire();
    if let Some(d) = duration_s {
        scenario.sim.duration_s = d;
    }
    write(&dir, "s.toml", &scenario.to_toml_string());
    let o = supertwist(
        &dir,
        &[
            "pil",
            "s.toml",
            "--out",
            "o",
            "--quiet",
            "--firmware",
            elf.to_str().unwrap(),
            "--host-f32",
            twin.to_str().unwrap(),
            "--transport",
            transport,
        ],
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "stdout:\n{out}\nstderr:\n{err}");
    let od = dir.join("o");
    let s = summary(&od);
    (od, s)
}

fn f(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {v}"))
}

/// The checks every PIL flight must pass.
fn check_pil(s: &serde_json::Value, steps: u64) {
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["steps"].as_u64(), Some(steps));
    let p = &s["pil"];
    // One firmware update per controller update: every plant step and t = 0 (controller_every 1).
    assert_eq!(p["updates"].as_u64(), Some(steps + 1), "{p}");
    assert_eq!(p["mode_mismatch_updates"].as_u64(), Some(0), "{p}");
    let diff = f(p, &["max_command_diff_rads"]);
    assert!(diff <= 1e-3, "firmware vs host f32: {diff} rad/s");
    let (med, max) = (
        f(p, &["instructions_per_update", "median"]),
        f(p, &["instructions_per_update", "max"]),
    );
    assert!(
        med > 100.0 && med <= max,
        "instructions median {med}, max {max}"
    );
    assert!(f(p, &["instructions_per_update", "median_autonomous"]) > 100.0);
    let tpi = f(p, &["ticks_per_instruction"]);
    // 168 MHz × 2^7 ns per instruction under -icount shift=7.
    assert!((tpi - 21.504).abs() < 0.05, "ticks per instruction {tpi}");
    let stack = f(p, &["stack_bytes_used"]);
    assert!(
        stack > 0.0 && stack <= 16384.0,
        "stack high-water {stack} B"
    );
    assert!(stack >= f(p, &["stack_bytes_flight"]) && stack >= f(p, &["stack_bytes_construct"]));
    let flash = f(p, &["flash_bytes"]);
    assert!(
        flash > 10_000.0 && flash < 1024.0 * 1024.0,
        "flash {flash} B"
    );
    assert_eq!(
        f(p, &["ram_static_bytes"]) + f(p, &["stack_size_bytes"]),
        128.0 * 1024.0,
        "statics and stack fill the 128 KiB SRAM"
    );
    assert!(f(p, &["step_wall_us", "median"]) > 0.0);
}

#[test]
fn ten_seconds_of_the_mission_fly_in_lock_step_with_the_firmware() {
    if !qemu_present() {
        return;
    }
    let (od, s) = fly("pil-10s", Some(10.0), "semihosting");
    check_pil(&s, 10_000);
    assert_eq!(s["pil"]["transport"], "semihosting");
    // The outputs of `run`.
    for file in [
        "log.csv",
        "log.ulg",
        "report.html",
        "scenario.toml",
        "fig1_aerial_xy.svg",
        "fig7_rotor_forces.png",
    ] {
        assert!(od.join(file).is_file(), "{file} missing");
    }
    // 10 s of the mission: take-off and the start of the inspection, tracked closely.
    let rmse = f(&s, &["metrics", "autonomous_tracking_rmse_m"]);
    assert!(rmse <= 0.10, "autonomous tracking RMSE {rmse} m");
}

#[test]
fn the_usart_transport_flies_the_same_log_as_semihosting() {
    if !qemu_present() {
        return;
    }
    // Over the USART every byte takes a pass of QEMU's main loop: a short flight.
    let (od_usart, s_usart) = fly("pil-usart", Some(0.5), "usart");
    check_pil(&s_usart, 500);
    assert_eq!(s_usart["pil"]["transport"], "usart");
    let (od_semi, s_semi) = fly("pil-semi", Some(0.5), "semihosting");
    check_pil(&s_semi, 500);
    let log = |d: &Path| std::fs::read(d.join("log.csv")).expect("log.csv");
    assert!(
        log(&od_usart) == log(&od_semi),
        "the transport changed the flight: {} and {} differ",
        od_usart.display(),
        od_semi.display()
    );
}

/// The whole default mission (80 s; about 10 s over semihosting).
#[test]
fn the_whole_mission_completes_within_the_acceptance_bounds() {
    if !qemu_present() {
        return;
    }
    let (_, s) = fly("pil-full", None, "semihosting");
    check_pil(&s, 80_000);
    let events: Vec<&str> = s["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|e| e["text"].as_str())
        .collect();
    assert!(events.contains(&"mission complete"), "{events:?}");
    let m = &s["metrics"];
    // The bounds of crates/sim/tests/acceptance_forest_fire.rs.
    assert!(f(m, &["autonomous_tracking_rmse_m"]) <= 0.10, "{m}");
    assert!(
        f(m, &["max_altitude_deviation_after_switch_m"]) <= 0.20,
        "{m}"
    );
    assert!(f(m, &["gps_hold_max_deviation_m"]) <= 0.20, "{m}");
    assert!(f(m, &["wind_max_deviation_m"]) <= 0.5, "{m}");
    assert!(f(m, &["wind_recovery_time_s"]) <= 3.0, "{m}");
    // Saturation as the firmware's mixer reports it (the log's column is the f64 controller's).
    let sat = f(&s, &["pil", "firmware_saturated_fraction"]);
    assert!(sat < 0.01, "firmware saturated {sat}");
    assert!(f(m, &["rotor_force_peak_n"]) <= f(m, &["motor_force_limit_n"]) * (1.0 + 1e-9));
}
