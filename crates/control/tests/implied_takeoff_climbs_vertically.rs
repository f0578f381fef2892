//! A mission started on the ground with a waypoint (no take-off item) climbs vertically over
//! the launch point to the waypoint's height before flying to it, as PX4's implied take-off
//! does: the horizontal drift stays below 0.5 m until 95 % of the height is reached, then the
//! waypoint is reached.

mod support;

use supertwist_control::{FlightMode, MissionItem, Real, Vec3, YawSetting};
use support::Sim;

#[test]
fn a_waypoint_mission_from_the_ground_climbs_vertically_first() {
    let mut sim = Sim::new(FlightMode::Autonomous, Vec3::zeros());
    let wp = MissionItem::waypoint(15.0, 10.0, 8.0, YawSetting::FaceTravel);
    sim.ctl.set_mission(&[wp]).unwrap();
    let mut drift_below_95: Real = 0.0;
    let mut climbed_at = None;
    let mut reached_at = None;
    let mut max_drift_after: Real = 0.0;
    sim.run_until(60.0, |s, out| {
        let p = s.plant.pos;
        let drift = (p.x * p.x + p.y * p.y).sqrt();
        if climbed_at.is_none() {
            if p.z < 0.95 * 8.0 {
                drift_below_95 = drift_below_95.max(drift);
            } else {
                climbed_at = Some(s.t);
            }
        } else if reached_at.is_none() {
            max_drift_after = max_drift_after.max(drift);
        }
        if out.events.waypoint_reached == Some(0) {
            reached_at = Some(s.t);
            return true;
        }
        false
    });
    println!(
        "drift below 95 %: {drift_below_95:.3} m; 95 % at {climbed_at:?} s; reached at \
         {reached_at:?} s"
    );
    assert!(climbed_at.is_some(), "never climbed to 95 % of 8 m");
    assert!(
        drift_below_95 < 0.5,
        "drifted {drift_below_95} m horizontally while climbing"
    );
    assert!(reached_at.is_some(), "the waypoint was not reached");
    assert!(max_drift_after > 15.0, "flew to the waypoint afterwards");
    let p = sim.plant.pos;
    assert!((p - Vec3::new(15.0, 10.0, 8.0)).norm() < 1.0, "at {p:?}");
}

#[test]
fn a_waypoint_begun_in_flight_is_flown_straight() {
    // Control: the same waypoint begun at 3 m (not on the ground) is a straight leg, which
    // moves horizontally long before 95 % of the height.
    let mut sim = Sim::new(FlightMode::Autonomous, Vec3::new(0.0, 0.0, 3.0));
    let wp = MissionItem::waypoint(15.0, 10.0, 8.0, YawSetting::FaceTravel);
    sim.ctl.set_mission(&[wp]).unwrap();
    let mut drift_below_95: Real = 0.0;
    sim.run_until(60.0, |s, out| {
        let p = s.plant.pos;
        if p.z < 0.95 * 8.0 {
            drift_below_95 = drift_below_95.max((p.x * p.x + p.y * p.y).sqrt());
        }
        out.events.waypoint_reached == Some(0)
    });
    assert!(drift_below_95 > 5.0, "{drift_below_95}");
}
