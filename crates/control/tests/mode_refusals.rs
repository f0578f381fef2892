//! Mode refusals: a request whose requirement is missing (position fix for GPS fixed and
//! autonomous, altitude estimate for altitude and above, mission for autonomous) is refused with
//! a readable reason; the active and intended modes stay as they were. Met requests are taken.

mod support;

use supertwist_control::{FlightMode, MissionItem, ModeReason, Vec3, YawSetting};
use support::{Output, Sim};

fn request(sim: &mut Sim, m: FlightMode) -> Output {
    sim.step(Some(m))
}

#[test]
fn gps_fixed_and_autonomous_are_refused_without_a_position_fix() {
    let mut sim = Sim::new(FlightMode::Altitude, Vec3::new(0.0, 0.0, 5.0));
    sim.ctl
        .set_mission(&[MissionItem::waypoint(5.0, 0.0, 5.0, YawSetting::Hold)])
        .unwrap();
    sim.position_valid = false;
    sim.run(0.5, |_, _| {});
    for m in [FlightMode::GpsFixed, FlightMode::Autonomous] {
        let out = request(&mut sim, m);
        let tm = out.telemetry;
        assert_eq!(out.events.refused, Some((m, ModeReason::NoPositionFix)));
        assert_eq!(ModeReason::NoPositionFix.text(), "requires a position fix");
        assert_eq!(tm.mode, FlightMode::Altitude);
        assert_eq!(tm.intended_mode, FlightMode::Altitude);
        assert_eq!(out.events.mode_changed, None);
    }
    // Once the fix is there, the same request is taken.
    sim.position_valid = true;
    let out = request(&mut sim, FlightMode::GpsFixed);
    assert_eq!(out.events.refused, None);
    assert_eq!(
        out.events.mode_changed,
        Some((
            FlightMode::Altitude,
            FlightMode::GpsFixed,
            ModeReason::Requested
        ))
    );
}

#[test]
fn altitude_and_above_are_refused_without_an_altitude_estimate() {
    let mut sim = Sim::new(FlightMode::Manual, Vec3::new(0.0, 0.0, 5.0));
    sim.altitude_valid = false;
    sim.step(None);
    for m in [FlightMode::Altitude, FlightMode::GpsFixed] {
        let out = request(&mut sim, m);
        assert_eq!(
            out.events.refused,
            Some((m, ModeReason::NoAltitudeEstimate))
        );
        assert_eq!(out.telemetry.mode, FlightMode::Manual);
    }
    assert_eq!(
        ModeReason::NoAltitudeEstimate.text(),
        "requires an altitude estimate"
    );
}

#[test]
fn autonomous_is_refused_without_a_mission() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 5.0));
    sim.step(None);
    let out = request(&mut sim, FlightMode::Autonomous);
    assert_eq!(
        out.events.refused,
        Some((FlightMode::Autonomous, ModeReason::NoMission))
    );
    assert_eq!(ModeReason::NoMission.text(), "requires a mission");
    assert_eq!(out.telemetry.mode, FlightMode::GpsFixed);
    sim.ctl
        .set_mission(&[MissionItem::waypoint(5.0, 0.0, 5.0, YawSetting::Hold)])
        .unwrap();
    let out = request(&mut sim, FlightMode::Autonomous);
    assert_eq!(out.telemetry.mode, FlightMode::Autonomous);
    assert_eq!(out.events.refused, None);
}

#[test]
fn manual_is_never_refused_and_a_refusal_keeps_the_intent() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 5.0));
    sim.position_valid = false;
    sim.altitude_valid = false;
    // Both lost: degraded to manual, intent GPS fixed kept.
    let out = sim.step(None);
    assert_eq!(out.telemetry.mode, FlightMode::Manual);
    assert_eq!(out.telemetry.intended_mode, FlightMode::GpsFixed);
    // Refused request: the intent is still GPS fixed.
    let out = request(&mut sim, FlightMode::Altitude);
    assert_eq!(
        out.events.refused,
        Some((FlightMode::Altitude, ModeReason::NoAltitudeEstimate))
    );
    assert_eq!(out.telemetry.intended_mode, FlightMode::GpsFixed);
    // Manual is always available; requesting it makes it the intent.
    let out = request(&mut sim, FlightMode::Manual);
    assert_eq!(out.events.refused, None);
    assert_eq!(out.telemetry.intended_mode, FlightMode::Manual);
    assert_eq!(out.telemetry.mode_reason, ModeReason::Requested);
}

#[test]
fn refusals_work_on_the_ground_and_disarmed() {
    let mut ctl = supertwist_control::Controller::new(Default::default(), FlightMode::Manual);
    let out = ctl.update(&supertwist_control::Inputs {
        estimate: supertwist_control::Estimate {
            position_valid: false,
            ..Default::default()
        },
        sticks: Default::default(),
        mode_request: Some(FlightMode::GpsFixed),
        dt: 0.001,
    });
    assert_eq!(
        out.events.refused,
        Some((FlightMode::GpsFixed, ModeReason::NoPositionFix))
    );
    assert_eq!(out.rotor_speed_cmd, [0.0; 4]);
    assert!(!ctl.telemetry().armed);
}
