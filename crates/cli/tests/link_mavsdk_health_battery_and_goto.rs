//! MAVSDK (the native `mavsdk` 4.x binding, in the test venv) against the real `supertwist
//! link`: `health_all_ok` becomes true within 10 s (gyro, accelerometer, magnetometer,
//! position, home, armable), `get_gps_global_origin` is home, `set_rate_battery` is accepted,
//! the simulated 4S battery drains and draws current in flight, `takeoff` climbs to the
//! altitude set, `goto_location` arrives within 1 m in HOLD, and `land` lands and disarms.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn mavsdk_sees_health_and_a_draining_battery_and_flies_goto_location() {
    let lines = link_driver::run_script(
        "mavsdk_health_battery_goto.py",
        &[],
        &["--speed", "5", "--duration", "900"],
    );
    for l in &lines {
        println!("{l}");
    }
    assert!(
        lines.iter().any(|l| l.starts_with("arrived within ")),
        "no arrival reported: {lines:?}"
    );
}
