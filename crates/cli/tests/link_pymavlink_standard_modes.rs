//! pymavlink (development dialect) against the real `supertwist link`: the MAVLink standard
//! modes protocol lists the vehicle's modes (AVAILABLE_MODES), reports the current one
//! (CURRENT_MODE) and switches with DO_SET_STANDARD_MODE; a standard mode it has not (ORBIT) is
//! denied.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn pymavlink_lists_reports_and_sets_standard_modes() {
    let lines = link_driver::run_script(
        "standard_modes.py",
        &[],
        &["--speed", "5", "--duration", "600"],
    );
    for l in &lines {
        println!("{l}");
    }
}
