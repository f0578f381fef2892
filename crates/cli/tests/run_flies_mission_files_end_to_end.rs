//! Mission files are flown end to end by `supertwist run`: a QGroundControl `.plan` (SimpleItems,
//! null params) and a `QGC WPL 110` file with CRLF line endings, given with `--mission` or as
//! the scenario's `[mission] file` (relative to the scenario file). The vehicle reaches every
//! item (take-off, two waypoints, return to launch), lands at home and disarms, and the scenario
//! as run holds the file's home and its items in local coordinates. A scenario without a mission
//! of its own gets no "flies nothing" warning when `--mission` gives it one.

mod common;
use common::*;

use std::path::{Path, PathBuf};

use supertwist_sim::{LogRow, Scenario};

/// Starts landed at home in autonomous mode; the mission comes from the file. The home is left
/// at its default, so the file's home is taken.
const SCENARIO: &str = r#"
name = "square"
[sim]
duration_s = 60.0  # the return climbs to RTL_RETURN_ALT (10 m) first, as PX4 does
initial_mode = "autonomous"
"#;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

/// Checks a finished run in `od`: every item reached, landed and disarmed at home, the file's
/// home and local items in scenario.toml.
fn check_flight(od: &Path) {
    let s = summary(od);
    assert_eq!(s["status"], "completed", "{s}");
    let events: Vec<String> = s["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["text"].as_str().unwrap().to_string())
        .collect();
    for i in 0..4 {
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
    assert!(!last.armed && last.on_ground);
    // The square's far corner, 8 m north and 8 m east of home, at 5 m.
    let corner = rows
        .iter()
        .map(|r| ((r.pos[0] - 8.0).hypot(r.pos[1] - 8.0), r.pos[2]))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    assert!(corner.0 < 0.5, "closest to the corner: {corner:?}");
    assert!(
        (corner.1 - 5.0).abs() < 0.5,
        "height at the corner: {corner:?}"
    );

    let toml = std::fs::read_to_string(od.join("scenario.toml")).unwrap();
    let back = Scenario::from_toml_str(&toml, "scenario.toml").unwrap();
    assert!(back.mission.file.is_none());
    assert_eq!(back.mission.home_lat, 47.397742);
    assert_eq!(back.mission.home_lon, 8.545594);
    assert_eq!(back.mission.items.len(), 4);
    // The fixtures' coordinates put the corner 8 m north and east of home to within 2 cm.
    let wp = &back.mission.items[2];
    let (x, y) = (wp.x.unwrap(), wp.y.unwrap());
    assert!(
        (x - 8.0).abs() < 0.02 && (y - 8.0).abs() < 0.02,
        "corner at {x}, {y}"
    );
}

/// Runs the scenario with `--mission file` in a scratch directory `name` and checks the flight.
fn fly_with_run_mission(name: &str, file: &std::path::Path) {
    let dir = scratch(name);
    write(&dir, "s.toml", SCENARIO);
    let file = file.to_str().unwrap();
    let (_, err) = supertwist_ok(&dir, &["run", "s.toml", "--mission", file, "--out", "o"]);
    // The scenario has no mission of its own; --mission gives it one, so nothing is idle.
    assert!(!err.contains("warning"), "{err}");
    check_flight(&dir.join("o"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_qgroundcontrol_plan_is_flown_with_run_mission() {
    fly_with_run_mission("mission-plan", &data("square.plan"));
}

#[test]
fn a_qgc_wpl_110_file_with_crlf_is_flown_with_run_mission() {
    let wpl = data("square.waypoints");
    let bytes = std::fs::read(&wpl).unwrap();
    assert!(
        bytes.windows(2).any(|w| w == b"\r\n"),
        "the fixture keeps its CRLF line endings"
    );
    fly_with_run_mission("mission-wpl", &wpl);
}

#[test]
fn the_scenario_mission_file_is_read_relative_to_the_scenario() {
    let dir = scratch("mission-scenario-file");
    let sub = dir.join("plans");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::copy(data("square.plan"), sub.join("square.plan")).unwrap();
    write(
        &sub,
        "s.toml",
        &format!("{SCENARIO}[mission]\nfile = \"square.plan\"\n"),
    );
    // Run from the parent directory: the path is the scenario file's, not the working
    // directory's.
    supertwist_ok(&dir, &["run", "plans/s.toml", "--out", "o"]);
    check_flight(&dir.join("o"));
    std::fs::remove_dir_all(&dir).unwrap();
}
