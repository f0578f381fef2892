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

use hover_chattering::{hover, roll_pitch, torque, DEG};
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
    assert!(
        roll_pitch(h) <= 0.02 * DEG,
        "roll/pitch {} rad",
        roll_pitch(h)
    );
    assert!(torque(h) <= 0.005, "U2/U3 {} N m", torque(h));
    for (i, &w) in h.rotor_speed_hf_rms_rads.iter().enumerate() {
        assert!(w <= 1.0, "rotor {} HF RMS {w} rad/s", i + 1);
    }
}

#[test]
fn slow_motors_with_a_matching_nominal_meet_the_hover_targets() {
    let r = fly(25.0, 25.0);
    let h = hover(&r);
    assert!(
        roll_pitch(h) <= 0.1 * DEG,
        "roll/pitch {} rad",
        roll_pitch(h)
    );
    assert!(torque(h) <= 0.01, "U2/U3 {} N m", torque(h));
    let rmse = r
        .metrics
        .autonomous_tracking_rmse_m
        .expect("autonomous rows");
    assert!(rmse <= 0.05, "tracking RMSE {rmse} m");
}

#[test]
fn slow_motors_with_a_twice_too_fast_nominal_meet_the_hover_target() {
    let r = fly(25.0, 50.0);
    let h = hover(&r);
    assert!(
        roll_pitch(h) <= 0.3 * DEG,
        "roll/pitch {} rad",
        roll_pitch(h)
    );
}
