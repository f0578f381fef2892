//! A return-to-launch begun below the return altitude (`Limits::rtl_return_alt_m`, PX4's
//! `RTL_RETURN_ALT`) climbs over where it is to that altitude before flying home, as PX4's RTL
//! does; one begun above it flies home at its own altitude; 0 turns the climb off.

mod support;

use supertwist_control::{FlightMode, ItemKind, MissionItem, Real, Vec3, YawSetting};
use support::Sim;

fn rtl() -> MissionItem {
    MissionItem {
        kind: ItemKind::ReturnToLaunch,
        ..MissionItem::waypoint(0.0, 0.0, 0.0, YawSetting::Hold)
    }
}

/// Flies a return to launch from `start` and gives (the highest altitude, the horizontal distance
/// from `start` when 95 % of the climb above `start.z` toward `ret_alt` was done (None if it never
/// was), the final position, whether the mission completed).
fn fly(start: Vec3, ret_alt: Real) -> (Real, Option<Real>, Vec3, bool) {
    let mut cfg = support::ideal_motor_config();
    cfg.limits.rtl_return_alt_m = ret_alt;
    let mut sim = Sim::with_config(FlightMode::Autonomous, start, cfg);
    sim.ctl.set_mission(&[rtl()]).unwrap();
    let mut z_max: Real = start.z;
    let mut drift_at_climb = None;
    let target = start.z + 0.95 * (ret_alt - start.z);
    let done = sim.run_until(120.0, |s, _| {
        let p = s.plant.pos;
        z_max = z_max.max(p.z);
        if drift_at_climb.is_none() && ret_alt > start.z && p.z >= target {
            let d = p - start;
            drift_at_climb = Some((d.x * d.x + d.y * d.y).sqrt());
        }
        s.ctl.telemetry().mission_complete
    });
    (z_max, drift_at_climb, sim.plant.pos, done)
}

#[test]
fn a_low_return_climbs_first_then_flies_home_and_lands() {
    let start = Vec3::new(20.0, 15.0, 3.0);
    let (z_max, drift, end, done) = fly(start, 10.0);
    println!("z max {z_max:.2} m, drift at 95 % of the climb {drift:?} m, end {end:?}");
    assert!(done, "the return did not complete");
    assert!(z_max > 9.5 && z_max < 10.6, "highest altitude {z_max} m");
    let drift = drift.expect("never climbed to 95 % of the return altitude");
    assert!(drift < 0.5, "moved {drift} m toward home while climbing");
    assert!(end.x.hypot(end.y) < 0.5 && end.z < 0.1, "ended at {end:?}");
}

#[test]
fn a_high_return_or_a_zero_return_altitude_flies_home_without_climbing() {
    for (start, ret_alt) in [
        (Vec3::new(20.0, 15.0, 12.0), 10.0),
        (Vec3::new(20.0, 15.0, 3.0), 0.0),
    ] {
        let (z_max, _, end, done) = fly(start, ret_alt);
        println!("from {start:?}, return altitude {ret_alt}: z max {z_max:.2} m");
        assert!(done, "the return did not complete");
        assert!(
            z_max < start.z + 0.3,
            "climbed to {z_max} m from {} m",
            start.z
        );
        assert!(end.x.hypot(end.y) < 0.5 && end.z < 0.1, "ended at {end:?}");
    }
}
