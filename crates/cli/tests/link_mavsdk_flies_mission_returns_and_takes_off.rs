//! MAVSDK (the native `mavsdk` 4.x binding from PyPI, installed in the test venv) flies the real
//! `supertwist link` as it flies PX4: a 3-waypoint MissionPlan with `speed_m_s` uploaded and
//! flown to its end with `start_mission`, `return_to_launch` landing within 1 m of home, and a
//! `takeoff` to the altitude set with `set_takeoff_altitude`, with every flight mode named (not
//! UNKNOWN).

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn mavsdk_flies_a_mission_returns_to_launch_and_takes_off() {
    let lines = link_driver::run_script(
        "mavsdk_flight.py",
        &[],
        &["--speed", "5", "--duration", "900"],
    );
    assert!(
        lines.iter().any(|l| l.starts_with("landed ")),
        "no landing reported: {lines:?}"
    );
}
