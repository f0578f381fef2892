//! Missions as ground stations write them fly with `supertwist run --mission FILE` to a landing:
//! a QGroundControl `.plan` with DO_CHANGE_SPEED, camera (IMAGE_START/STOP_CAPTURE) and gimbal
//! (DO_MOUNT_CONTROL) items, and an ArduPilot-style `QGC WPL 110` file with a take-off at lat/lon
//! 0,0 (here), CONDITION_YAW and NAV_LOITER_TIME. The DO and camera items become no controller
//! item of their own; the speed, the heading and the hold apply to the items they belong to.

mod common;
use common::*;

use std::path::{Path, PathBuf};

use supertwist_sim::{LogRow, Scenario};

const SCENARIO: &str = r#"
name = "gcs-items"
[sim]
duration_s = 80.0
initial_mode = "autonomous"
"#;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

/// Flies `file`; returns the scenario as run and the log rows. Checks the run completed with
/// `items` items reached and a landing at home.
fn fly(name: &str, file: &str, items: usize) -> (Scenario, Vec<LogRow>) {
    let dir = scratch(name);
    write(&dir, "s.toml", SCENARIO);
    let f = data(file);
    supertwist_ok(
        &dir,
        &[
            "run",
            "s.toml",
            "--mission",
            f.to_str().unwrap(),
            "--out",
            "o",
        ],
    );
    let od = dir.join("o");
    let s = summary(&od);
    assert_eq!(s["status"], "completed", "{s}");
    let events: Vec<String> = s["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["text"].as_str().unwrap().to_string())
        .collect();
    for i in 0..items {
        assert!(
            events.contains(&format!("mission item {i} reached")),
            "item {i} not reached: {events:?}"
        );
    }
    assert!(
        events.iter().any(|e| e == "landed and disarmed"),
        "{events:?}"
    );
    let log = std::fs::read_to_string(od.join("log.csv")).unwrap();
    let rows: Vec<LogRow> = log
        .lines()
        .skip(1)
        .map(|l| LogRow::parse_csv_line(l).unwrap())
        .collect();
    let last = rows.last().unwrap();
    assert!(
        last.pos[0].hypot(last.pos[1]) < 0.5 && last.pos[2] < 0.05,
        "ended at {:?}",
        last.pos
    );
    let toml = std::fs::read_to_string(od.join("scenario.toml")).unwrap();
    let back = Scenario::from_toml_str(&toml, "scenario.toml").unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (back, rows)
}

#[test]
fn a_plan_with_camera_gimbal_and_speed_items_flies_to_a_landing() {
    let (back, rows) = fly("gcs-items-plan", "camera_speed.plan", 4);
    // Take-off, two waypoints, return: the five DO and camera items are not flown.
    assert_eq!(back.mission.items.len(), 4);
    // DO_CHANGE_SPEED 3 m/s: no leg is flown faster than that (plus the overshoot margin).
    let vmax = rows
        .iter()
        .map(|r| r.vel[0].hypot(r.vel[1]))
        .fold(0.0, f64::max);
    assert!(
        vmax < 3.3 && vmax > 2.0,
        "fastest horizontal speed {vmax} m/s"
    );
}

#[test]
fn a_wpl_with_a_zero_zero_takeoff_and_condition_yaw_flies_to_a_landing() {
    let (back, rows) = fly("gcs-items-wpl", "yaw_zero_takeoff.waypoints", 4);
    assert_eq!(back.mission.items.len(), 4);
    // The 0,0 take-off climbs over home, not towards (0°, 0°).
    let at_5m = rows.iter().find(|r| r.pos[2] > 4.5).unwrap();
    assert!(at_5m.pos[0].hypot(at_5m.pos[1]) < 0.5, "{:?}", at_5m.pos);
}
