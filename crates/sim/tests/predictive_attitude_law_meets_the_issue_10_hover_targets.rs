//! The predictive attitude law (`[controller] attitude_law = "predictive"`, the default: the
//! actuator-aware law's motor lead, and the attitude STA fed σ − p, p the integral of the torque
//! the nominal model's rotor speeds have not delivered yet) meets issue 10's hover targets on the
//! forest-fire mission's GPS-fixed hover (`metrics.chattering.hover`):
//! - ω_n = 50 rad/s (plant and nominal): roll and pitch HF RMS ≤ 0.02°, U2 and U3 ≤ 0.005 N m,
//!   every rotor ≤ 1 rad/s (measured: 0.0025°, 0.0005 N m, 0.002 rad/s);
//! - ω_n = 25 rad/s with a matching nominal: completed, ≤ 0.1°, ≤ 0.01 N m, autonomous tracking
//!   RMSE ≤ 0.05 m (measured: 0.0029°, 0.0005 N m, 0.005 m);
//! - ω_n = 25 rad/s with the nominal left at 50: completed, ≤ 0.3° (measured: 0.0036°).
//!
//! What is left (0.0005 N m, at 500 Hz) is the explicit sign STA's own discretisation chattering,
//! which the motors filter out. The bounds below are the targets, with the measured values well
//! inside them.

mod hover_chattering;

use hover_chattering::{
    assert_roll_pitch_within, assert_rotors_within, assert_torque_within, assert_tracking_within,
    hover,
};
use supertwist_control::AttitudeLaw;
use supertwist_sim::RunResult;

/// The forest-fire mission with the predictive law, plant motor ω_n `plant` and nominal ω_n
/// `nominal` (rad/s).
fn fly(plant: f64, nominal: f64) -> RunResult {
    hover_chattering::fly(plant, nominal, AttitudeLaw::Predictive)
}

#[test]
fn the_default_mission_flies_the_predictive_law() {
    assert_eq!(AttitudeLaw::default(), AttitudeLaw::Predictive);
    let s = supertwist_sim::Scenario::forest_fire();
    assert_eq!(s.controller.attitude_law, AttitudeLaw::Predictive);
    assert_eq!(s.vehicle.motor_natural_freq, 50.0);
    assert_eq!(s.controller.vehicle.motor_natural_freq, 50.0);
}

#[test]
fn default_motors_meet_the_hover_targets() {
    let r = fly(50.0, 50.0);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.02);
    assert_torque_within(h, 0.005);
    assert_rotors_within(h, 1.0);
}

#[test]
fn slow_motors_with_a_matching_nominal_meet_the_hover_targets() {
    let r = fly(25.0, 25.0);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.1);
    assert_torque_within(h, 0.01);
    assert_tracking_within(&r, 0.05);
}

#[test]
fn slow_motors_with_a_twice_too_fast_nominal_meet_the_hover_target() {
    let r = fly(25.0, 50.0);
    let h = hover(&r);
    assert_roll_pitch_within(h, 0.3);
}
