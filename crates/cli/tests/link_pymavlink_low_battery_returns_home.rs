//! pymavlink against the real `supertwist link` flying `tests/data/low_battery.toml` (a battery
//! below PX4's low level): the pre-arm check fails with the reason and arming is DENIED; armed
//! with the force code and flown away from home, the vehicle reaches the critical battery level,
//! warns (STATUSTEXT), switches to AUTO.RTL by itself, lands within 1 m of home and disarms.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn pymavlink_sees_the_low_battery_failsafe_return_home() {
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/low_battery.toml");
    let lines = link_driver::run_script(
        "low_battery_return.py",
        &[],
        &[scenario, "--speed", "10", "--duration", "900"],
    );
    for l in &lines {
        println!("{l}");
    }
}
