//! RC-loss failsafe (issue 5): after 0.5 s without valid sticks in a mode that needs the pilot,
//! the controller holds position in GPS fixed if it has a fix; otherwise it holds altitude, then
//! descends slowly, detects the touchdown and disarms. The RC link coming back returns the
//! pilot's mode at once.

mod support;

use supertwist_control::{
    manager::RC_LOSS_TIMEOUT_S, modes::altitude::RC_LOSS_HOLD_S, FlightMode, ModeReason, Real, Vec3,
};
use support::Sim;

#[test]
fn rc_loss_with_a_fix_holds_position_and_returns_with_the_link() {
    let mut sim = Sim::new(FlightMode::Manual, Vec3::new(1.0, 2.0, 6.0));
    sim.run(0.5, |_, _| {});
    sim.sticks.valid = false;
    let t0 = sim.t;
    let mut switched_after = None;
    sim.run_until(2.0, |s, out| {
        if let Some(ch) = out.events.mode_changed {
            assert_eq!(
                ch,
                (FlightMode::Manual, FlightMode::GpsFixed, ModeReason::RcLost)
            );
            switched_after = Some(s.t - t0);
            return true;
        }
        false
    });
    let after = switched_after.expect("failsafe engaged");
    assert!((after - RC_LOSS_TIMEOUT_S).abs() < 0.01, "after {after} s");
    assert_eq!(sim.ctl.intended_mode(), FlightMode::Manual);
    let p0 = sim.plant.pos;
    let mut drift: Real = 0.0;
    sim.run(5.0, |s, out| {
        assert_eq!(out.telemetry.mode, FlightMode::GpsFixed);
        drift = drift.max((s.plant.pos - p0).norm());
    });
    assert!(drift < 0.2, "held within {drift} m");
    sim.sticks.valid = true;
    let out = sim.step(None);
    assert_eq!(
        out.events.mode_changed,
        Some((
            FlightMode::GpsFixed,
            FlightMode::Manual,
            ModeReason::Requested
        ))
    );
}

#[test]
fn rc_loss_without_a_fix_holds_altitude_then_lands_and_disarms() {
    let mut sim = Sim::new(FlightMode::Altitude, Vec3::new(0.0, 0.0, 5.0));
    sim.position_valid = false;
    sim.run(0.5, |_, _| {});
    sim.sticks.valid = false;
    sim.run(RC_LOSS_TIMEOUT_S + 0.01, |_, _| {});
    let tm = sim.last.unwrap().telemetry;
    assert_eq!(tm.mode, FlightMode::Altitude);
    assert_eq!(tm.mode_reason, ModeReason::RcLost);
    // Hold first.
    let mut z_dev: Real = 0.0;
    sim.run(RC_LOSS_HOLD_S - 0.1, |s, _| {
        z_dev = z_dev.max((s.plant.pos.z - 5.0).abs())
    });
    assert!(z_dev < 0.05, "held altitude within {z_dev} m");
    // Then down, slowly, to a touchdown and a disarm.
    let mut vz_min: Real = 0.0;
    let mut disarmed_at = None;
    sim.run_until(30.0, |s, out| {
        vz_min = vz_min.min(s.plant.vel.z);
        if out.events.disarmed {
            disarmed_at = Some(s.t);
            return true;
        }
        false
    });
    assert!(disarmed_at.is_some(), "landed and disarmed");
    assert!(vz_min > -0.6, "slow descent: {vz_min} m/s");
    assert_eq!(sim.plant.pos.z, 0.0);
    assert_eq!(sim.last.unwrap().rotor_speed_cmd, [0.0; 4]);
    assert!(!sim.ctl.is_armed());
}

#[test]
fn a_short_rc_glitch_changes_nothing() {
    let mut sim = Sim::new(FlightMode::Altitude, Vec3::new(0.0, 0.0, 5.0));
    sim.run(0.2, |_, _| {});
    sim.sticks.valid = false;
    sim.run(RC_LOSS_TIMEOUT_S * 0.8, |_, out| {
        assert_eq!(out.telemetry.mode, FlightMode::Altitude);
        assert_eq!(out.events.mode_changed, None);
    });
    sim.sticks.valid = true;
    sim.run(1.0, |_, out| {
        assert_eq!(out.telemetry.mode, FlightMode::Altitude);
        assert_ne!(out.telemetry.mode_reason, ModeReason::RcLost);
    });
}
