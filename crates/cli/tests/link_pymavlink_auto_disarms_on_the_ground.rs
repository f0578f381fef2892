//! pymavlink against the real `supertwist link`: a vehicle armed on the ground without taking
//! off disarms itself 10 s later (PX4's COM_DISARM_PRFLT), and one flown down to a touchdown by
//! the pilot (ALTCTL, MANUAL_CONTROL) disarms 2 s after it (COM_DISARM_LAND), in simulated
//! time, each with a STATUSTEXT.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn pymavlink_sees_the_vehicle_disarm_itself_on_the_ground() {
    let lines = link_driver::run_script(
        "auto_disarm.py",
        &[],
        &["--speed", "4", "--duration", "900"],
    );
    for l in &lines {
        println!("{l}");
    }
}
