//! pymavlink asks the real `supertwist link` for autonomous mode with no mission loaded: the
//! controller refuses it, the COMMAND_ACK is MAV_RESULT_DENIED, exactly one STATUSTEXT says
//! "refused" and "requires a mission", and the vehicle stays in its mode.

#[path = "py/link_driver.rs"]
mod link_driver;
#[path = "py/pyenv.rs"]
mod pyenv;

#[test]
fn pymavlink_is_refused_a_mode_and_reads_the_reason() {
    link_driver::run_script(
        "refused_mode.py",
        &["MISSION", "requires a mission"],
        &["--speed", "10", "--duration", "600"],
    );
}
