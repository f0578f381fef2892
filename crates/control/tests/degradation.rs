//! Degradation in flight (PX4's pattern, issue 5's position-fix loss): losing a requirement
//! degrades GPS fixed / autonomous → altitude → manual, with the reason reported and the
//! intended mode kept; the mode returns once the requirement has been back for 1 s. The
//! vehicle keeps its altitude through a GPS outage, and an interrupted mission continues.

mod support;

use supertwist_control::{
    manager::RETURN_HOLD_S, FlightMode, MissionItem, ModeReason, Real, Vec3, YawSetting,
};
use support::Sim;

#[test]
fn gps_fixed_degrades_to_altitude_on_fix_loss_and_returns() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(2.0, 3.0, 8.0));
    sim.run(1.0, |_, _| {});
    let u_before = sim.last.unwrap().telemetry.u_cmd;
    sim.position_valid = false;
    let out = sim.step(None);
    let tm = out.telemetry;
    // The degradation is a switch like any other: bumpless (bounds of bumpless_switching.rs).
    for (i, bound) in [0.01, 5e-4, 5e-4, 1e-4].into_iter().enumerate() {
        assert!(
            (tm.u_cmd[i] - u_before[i]).abs() < bound,
            "U{} jumped",
            i + 1
        );
    }
    assert_eq!(
        out.events.mode_changed,
        Some((
            FlightMode::GpsFixed,
            FlightMode::Altitude,
            ModeReason::NoPositionFix
        ))
    );
    assert_eq!(tm.mode, FlightMode::Altitude);
    assert_eq!(tm.intended_mode, FlightMode::GpsFixed);
    assert_eq!(tm.mode_reason, ModeReason::NoPositionFix);
    // A 3 s outage: the altitude holds.
    let mut z_dev: Real = 0.0;
    sim.run(3.0, |s, out| {
        assert_eq!(out.telemetry.mode, FlightMode::Altitude);
        z_dev = z_dev.max((s.plant.pos.z - 8.0).abs());
    });
    assert!(z_dev < 0.05, "altitude deviation {z_dev} m");
    // The fix returns: after RETURN_HOLD_S, back to the intended mode.
    sim.position_valid = true;
    let mut back_after = None;
    let t0 = sim.t;
    sim.run_until(3.0, |s, out| {
        if let Some(ch) = out.events.mode_changed {
            assert_eq!(
                ch,
                (
                    FlightMode::Altitude,
                    FlightMode::GpsFixed,
                    ModeReason::Requested
                )
            );
            back_after = Some(s.t - t0);
            return true;
        }
        false
    });
    let dt = back_after.expect("returned to GPS fixed");
    assert!((dt - RETURN_HOLD_S).abs() < 0.01, "returned after {dt} s");
}

#[test]
fn a_flickering_fix_does_not_make_the_mode_flap() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 8.0));
    sim.step(None);
    let mut changes = 0;
    for k in 0..4000 {
        // 0.3 s of fix, 0.1 s without, repeatedly.
        sim.position_valid = (k % 400) < 300;
        if sim.step(None).events.mode_changed.is_some() {
            changes += 1;
        }
    }
    assert_eq!(changes, 1, "one degradation, no return while flickering");
    assert_eq!(sim.ctl.mode(), FlightMode::Altitude);
    assert_eq!(sim.ctl.intended_mode(), FlightMode::GpsFixed);
}

#[test]
fn altitude_loss_degrades_to_manual() {
    let mut sim = Sim::new(FlightMode::Altitude, Vec3::new(0.0, 0.0, 8.0));
    sim.run(0.5, |_, _| {});
    sim.altitude_valid = false;
    let out = sim.step(None);
    assert_eq!(
        out.events.mode_changed,
        Some((
            FlightMode::Altitude,
            FlightMode::Manual,
            ModeReason::NoAltitudeEstimate
        ))
    );
    // GPS fixed with both the fix and the altitude lost also ends in manual.
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 8.0));
    sim.run(0.5, |_, _| {});
    sim.altitude_valid = false;
    let out = sim.step(None);
    assert_eq!(out.telemetry.mode, FlightMode::Manual);
    assert_eq!(out.telemetry.mode_reason, ModeReason::NoAltitudeEstimate);
    // Altitude comes back (the fix does not): the best available, altitude, after the hold.
    sim.altitude_valid = true;
    sim.position_valid = false;
    sim.run(RETURN_HOLD_S + 0.1, |_, _| {});
    assert_eq!(sim.ctl.mode(), FlightMode::Altitude);
    assert_eq!(sim.ctl.intended_mode(), FlightMode::GpsFixed);
}

#[test]
fn autonomous_keeps_its_mission_through_a_gps_outage() {
    let mut sim = Sim::new(FlightMode::Autonomous, Vec3::new(0.0, 0.0, 10.0));
    let items = [
        MissionItem::waypoint(15.0, 0.0, 10.0, YawSetting::FaceTravel),
        MissionItem::waypoint(15.0, 15.0, 10.0, YawSetting::FaceTravel),
        MissionItem::waypoint(0.0, 15.0, 10.0, YawSetting::FaceTravel),
    ];
    sim.ctl.set_mission(&items).unwrap();
    let mut reached = Vec::new();
    // Fly until item 0 is reached and a few seconds into the next leg.
    sim.run_until(30.0, |_, out| {
        if let Some(i) = out.events.waypoint_reached {
            reached.push(i);
        }
        !reached.is_empty()
    });
    sim.run(3.0, |_, _| {});
    assert_eq!(sim.last.unwrap().telemetry.mission_index, 1);
    sim.position_valid = false;
    let out = sim.step(None);
    assert_eq!(out.telemetry.mode, FlightMode::Altitude);
    assert_eq!(out.telemetry.intended_mode, FlightMode::Autonomous);
    sim.run(2.0, |_, _| {});
    sim.position_valid = true;
    let mut complete = false;
    sim.run_until(60.0, |_, out| {
        if let Some(i) = out.events.waypoint_reached {
            reached.push(i);
        }
        complete = out.events.mission_complete;
        complete
    });
    assert_eq!(reached, vec![0, 1, 2], "resumed at item 1");
    assert!(complete);
    assert_eq!(sim.ctl.mode(), FlightMode::Autonomous);
    let tm = sim.last.unwrap().telemetry;
    assert_eq!(tm.mode_reason, ModeReason::MissionComplete);
    assert!(tm.mission_complete);
}
