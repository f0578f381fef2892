//! The actuator-aware attitude law (`[controller] attitude_law = "actuator_aware"`) removes the
//! limit cycle that the paper's explicit STA has with the vehicle's second-order motors, in the
//! GPS-fixed hover of the forest-fire mission (`metrics.chattering.hover`): with the default
//! motors (ω_n = 50 rad/s) roll and pitch HF RMS ≤ 0.02°, U2 and U3 ≤ 0.01 N m, every rotor speed
//! ≤ 2 rad/s; with ω_n = 25 rad/s and a matching nominal, completed, ≤ 0.1°, ≤ 0.025 N m and
//! autonomous tracking RMSE ≤ 0.05 m; with ω_n = 25 rad/s and the nominal left at 50, completed
//! and ≤ 0.3°. The paper's law, still selectable, keeps its cycle on the same mission (at least
//! ten times the new law's roll and pitch, five times its U2/U3).
//!
//! Issue 10 asked for U2/U3 ≤ 0.005 N m and rotors ≤ 1 rad/s at 50 rad/s and U2/U3 ≤ 0.01 N m at
//! 25 rad/s. The second-order lead met those (0.0038 N m, 0.53 rad/s; 0.0087 N m) but flew away
//! or crashed in 11 of 200 runs of the sensor-noise campaign
//! (`scenarios/forest_fire_campaign.toml`), against 1 with the paper's law; the third-order lead
//! used now has none, and gives 0.0083 N m, 1.7 rad/s and 0.020 N m here
//! (`crates/control/src/motor_lead.rs`, # Why third order). These bounds hold what it does. The
//! default predictive law adds a σ predictor to this lead and meets the targets
//! (`predictive_attitude_law_meets_the_issue_10_hover_targets.rs`).

mod hover_chattering;

use hover_chattering::{
    assert_roll_pitch_within, assert_rotors_within, assert_torque_within, assert_tracking_within,
    fly, hover, roll_pitch, torque,
};
use supertwist_control::AttitudeLaw as AttitudeLawSetting;

#[test]
fn default_motors_hover_without_chattering() {
    let r = fly(50.0, 50.0, AttitudeLawSetting::ActuatorAware);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.02);
    assert_torque_within(h, 0.01);
    assert_rotors_within(h, 2.0);
    let paper = fly(50.0, 50.0, AttitudeLawSetting::Paper);
    let p = hover(&paper);
    assert!(
        roll_pitch(p) >= 10.0 * roll_pitch(h),
        "paper law {} rad against {} rad",
        roll_pitch(p),
        roll_pitch(h)
    );
    assert!(
        torque(p) >= 5.0 * torque(h),
        "paper law {} N m against {} N m",
        torque(p),
        torque(h)
    );
}

#[test]
fn slow_motors_with_a_matching_nominal_hover_without_chattering() {
    let r = fly(25.0, 25.0, AttitudeLawSetting::ActuatorAware);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.1);
    assert_torque_within(h, 0.025);
    assert_tracking_within(&r, 0.05);
}

#[test]
fn slow_motors_with_a_twice_too_fast_nominal_stay_within_a_third_of_a_degree() {
    let r = fly(25.0, 50.0, AttitudeLawSetting::ActuatorAware);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.3);
}
