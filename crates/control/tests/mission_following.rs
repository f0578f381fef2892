//! Mission following: from the ground, the autonomous mode takes off, flies its waypoints with
//! per-item yaw (face travel, fixed heading) and hold time, lands, reports every item reached in
//! order, then the mission's completion and the disarm — tracking its C² reference closely, and
//! descends under the landing tilt limit (PX4's `MPC_TILTMAX_LND`) only while it lands.

mod support;

use supertwist_control::{
    math::{wrap_pi, PI},
    FlightMode, ItemKind, MissionItem, Real, Vec3, YawSetting,
};
use support::Sim;

fn mission() -> [MissionItem; 5] {
    let takeoff = MissionItem {
        kind: ItemKind::Takeoff,
        target: Vec3::new(0.0, 0.0, 5.0),
        ..MissionItem::waypoint(0.0, 0.0, 5.0, YawSetting::Hold)
    };
    let mut hold = MissionItem::waypoint(10.0, 10.0, 6.0, YawSetting::FaceTravel);
    hold.hold_s = 2.0;
    let mut heading = MissionItem::waypoint(0.0, 10.0, 5.0, YawSetting::Heading(PI / 2.0));
    heading.acceptance_radius_m = Some(0.5);
    let land = MissionItem {
        kind: ItemKind::Land,
        ..MissionItem::waypoint(0.0, 0.0, 0.0, YawSetting::Hold)
    };
    [
        takeoff,
        MissionItem::waypoint(10.0, 0.0, 5.0, YawSetting::FaceTravel),
        hold,
        heading,
        land,
    ]
}

#[test]
fn takes_off_flies_the_waypoints_lands_and_reports_each_step() {
    let mut sim = Sim::new(FlightMode::Autonomous, Vec3::zeros());
    // Model error: the plant is 11 % heavier than the controller believes (1.4 vs 1.26 kg).
    sim.plant.p.mass = 1.4;
    sim.ctl.set_mission(&mission()).unwrap();
    let mut reached: Vec<(u16, Real)> = Vec::new();
    let mut completed_at = None;
    let mut disarmed_at = None;
    let mut max_err: Real = 0.0;
    // Steps flagged as landing before the land item, and on it; largest tilt reference on it.
    let (mut landing_early, mut landing_steps) = (0usize, 0usize);
    let mut landing_tilt: Real = 0.0;
    // (t, yaw, mission index, reference speed)
    let mut log: Vec<(Real, Real, u16, Real)> = Vec::new();
    let ok = sim.run_until(120.0, |s, out| {
        let tm = &out.telemetry;
        if let Some(i) = out.events.waypoint_reached {
            reached.push((i, s.t));
        }
        if out.events.mission_complete {
            completed_at = Some(s.t);
        }
        if out.events.disarmed {
            disarmed_at = Some(s.t);
            return true;
        }
        if s.ctl.last_setpoint().landing {
            if tm.mission_index < 4 {
                landing_early += 1;
            }
            landing_steps += 1;
            let r = s.ctl.stack().last().euler_ref;
            landing_tilt = landing_tilt.max(r.x.abs()).max(r.y.abs());
        }
        if tm.armed && tm.mission_index < 4 {
            max_err = max_err.max((tm.position_ref - s.plant.pos).norm());
        }
        log.push((
            s.t,
            wrap_pi(s.plant.euler.z),
            tm.mission_index,
            tm.velocity_ref.norm(),
        ));
        false
    });
    println!("reached {reached:?}, complete {completed_at:?}, disarmed {disarmed_at:?}");
    assert!(ok, "never disarmed; reached {reached:?}");
    // Face travel: while cruising, once the turn (≤ 90° at 1 rad/s, about 3 s) is over, the
    // heading is the leg's: east on the leg to item 1, north on the leg to item 2.
    let yaw_err = |item: u16, heading: Real, after: Real| {
        let errs: Vec<Real> = log
            .iter()
            .filter(|r| r.2 == item && r.0 > after && r.3 > 1.9)
            .map(|r| wrap_pi(r.1 - heading).abs())
            .collect();
        assert!(errs.len() > 500, "too few cruise samples on item {item}");
        errs.into_iter().fold(0.0 as Real, Real::max)
    };
    let yaw_err_leg1 = yaw_err(1, 0.0, 0.0);
    let yaw_err_leg2 = yaw_err(2, PI / 2.0, reached[1].1 + 3.5);
    // Fixed heading: at item 3 (reached), facing north.
    let at_item3: Vec<Real> = log
        .iter()
        .filter(|r| r.0 >= reached[3].1 && r.0 < reached[3].1 + 0.5)
        .map(|r| wrap_pi(r.1 - PI / 2.0).abs())
        .collect();
    assert!(at_item3.len() > 400);
    let yaw_err_heading = at_item3.into_iter().fold(0.0 as Real, Real::max);
    println!("max tracking error {max_err:.3} m, yaw errors {yaw_err_leg1:.3} {yaw_err_leg2:.3} {yaw_err_heading:.3} rad");
    let order: Vec<u16> = reached.iter().map(|r| r.0).collect();
    assert_eq!(order, vec![0, 1, 2, 3, 4]);
    assert_eq!(
        completed_at, disarmed_at,
        "completion is reported with the touchdown"
    );
    // Hold time: item 3's leg starts 2 s after item 2 was reached.
    let t2 = reached[2].1;
    let t3 = reached[3].1;
    assert!(
        t3 - t2 > 2.0 + 5.0,
        "item 3 came {} s after item 2",
        t3 - t2
    );
    assert!(max_err < 0.25, "tracking error {max_err} m");
    assert_eq!(landing_early, 0, "landing flagged before the land item");
    // The descent from 5 m at 0.7 m/s takes about 7 s (1 kHz steps).
    assert!(
        landing_steps > 6000,
        "landing flagged for {landing_steps} steps"
    );
    let lim = sim.ctl.config().limits.land_tilt_max_rad;
    assert!(
        landing_tilt <= lim,
        "tilt reference {landing_tilt} rad while landing"
    );
    assert!(yaw_err_leg1 < 0.05 && yaw_err_leg2 < 0.05, "face travel");
    assert!(yaw_err_heading < 0.05, "fixed heading");
    let last = sim.last.unwrap();
    assert_eq!(last.rotor_speed_cmd, [0.0; 4]);
    assert!(!sim.ctl.is_armed());
    assert!(sim.plant.pos.z.abs() < 1e-9, "on the ground");
    assert!(
        (sim.plant.pos - Vec3::zeros()).norm() < 0.3,
        "landed at {:?}",
        sim.plant.pos
    );
}
