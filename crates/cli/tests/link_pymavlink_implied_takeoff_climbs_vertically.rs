//! pymavlink against the real `supertwist link`: a mission of one waypoint (no take-off item)
//! started on the ground climbs vertically over the launch point (horizontal drift below 0.5 m
//! until 95 % of the altitude) before flying to the waypoint, as PX4's implied take-off does.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn pymavlink_mission_from_the_ground_climbs_vertically_first() {
    let lines = link_driver::run_script(
        "implied_takeoff.py",
        &[],
        &["--speed", "5", "--duration", "900"],
    );
    for l in &lines {
        println!("{l}");
    }
}
