//! A run that reaches its duration with the mission not done is not reported as a success: its
//! status stays `completed`, its `outcome` in summary.json says the mission is not complete and
//! the vehicle ended in the air, the terminal line says so, and the exit code is 5.

mod common;
use common::*;

/// A take-off to 2 m cut off at 1 s, long before the item is reached.
const CUT_OFF: &str = r#"
name = "cut_off"
[sim]
duration_s = 1.0
initial_mode = "autonomous"
[[mission.items]]
kind = "takeoff"
z = 2.0
"#;

#[test]
fn an_unfinished_mission_is_reported_and_exits_with_5() {
    let dir = scratch("unfinished-mission");
    write(&dir, "cut.toml", CUT_OFF);
    let o = supertwist(&dir, &["run", "cut.toml", "--out", "o", "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(5), "{err}");
    assert!(err.contains("mission NOT complete (0/1 items)"), "{err}");
    let s = summary(&dir.join("o"));
    assert_eq!(s["status"], "completed");
    let outcome = &s["outcome"];
    assert_eq!(outcome["mission_complete"], false);
    assert_eq!(outcome["landed"], false);
    assert_eq!(outcome["ended_airborne"], true);
    assert_eq!(outcome["items_reached"], 0);
    assert_eq!(outcome["items_total"], 1);
}
