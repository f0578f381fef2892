//! Degenerate inputs never panic and never produce a non-finite or out-of-range rotor command:
//! dt ≤ 0 or non-finite freezes the controller (previous commands repeated, nothing advances);
//! a non-finite position or altitude counts as a lost sensor; a non-finite attitude repeats the
//! previous commands until it recovers; any finite garbage (huge values, random requests and
//! sticks, random dt) and any mission are handled.

mod support;

use proptest::prelude::*;
use supertwist_control::{
    Controller, ControllerConfig, Estimate, FlightMode, Inputs, ItemKind, MissionItem, Real,
    Sticks, Vec3, YawSetting,
};
use support::Sim;

#[test]
fn bad_dt_freezes_the_controller() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 5.0));
    sim.run(0.5, |_, _| {});
    let before = *sim.ctl.stack();
    let rotor = sim.last.unwrap().rotor_speed_cmd;
    for dt in [0.0, -0.01, Real::NAN, Real::INFINITY, Real::NEG_INFINITY] {
        let estimate = sim.estimate();
        let out = support::update(
            &mut sim.ctl,
            &Inputs {
                estimate,
                sticks: Sticks::default(),
                mode_request: None,
                dt,
            },
        );
        assert_eq!(out.rotor_speed_cmd, rotor, "dt = {dt}");
    }
    assert_eq!(*sim.ctl.stack(), before, "nothing advanced");
}

#[test]
fn non_finite_estimates_are_lost_sensors() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 5.0));
    sim.run(0.5, |_, _| {});
    let mut est = sim.estimate();
    est.position.x = Real::NAN;
    let out = support::update(
        &mut sim.ctl,
        &Inputs {
            estimate: est,
            sticks: Sticks::default(),
            mode_request: None,
            dt: 0.001,
        },
    );
    assert_eq!(out.telemetry.mode, FlightMode::Altitude);
    assert!(out.rotor_speed_cmd.iter().all(|w| w.is_finite()));
    est.velocity.z = Real::INFINITY;
    let out = support::update(
        &mut sim.ctl,
        &Inputs {
            estimate: est,
            sticks: Sticks::default(),
            mode_request: None,
            dt: 0.001,
        },
    );
    assert_eq!(out.telemetry.mode, FlightMode::Manual);
    assert!(out.rotor_speed_cmd.iter().all(|w| w.is_finite()));
    assert!(out.telemetry.position_ref.iter().all(|v| v.is_finite()));
}

#[test]
fn a_non_finite_attitude_repeats_the_last_commands_until_it_recovers() {
    let mut sim = Sim::new(FlightMode::Altitude, Vec3::new(0.0, 0.0, 5.0));
    sim.run(0.5, |_, _| {});
    let rotor = sim.last.unwrap().rotor_speed_cmd;
    let mut est = sim.estimate();
    est.euler.y = Real::NAN;
    let out = support::update(
        &mut sim.ctl,
        &Inputs {
            estimate: est,
            sticks: Sticks::default(),
            mode_request: None,
            dt: 0.001,
        },
    );
    assert_eq!(out.rotor_speed_cmd, rotor);
    sim.run(1.0, |s, out| {
        assert!(out.rotor_speed_cmd.iter().all(|w| w.is_finite()));
        assert!((s.plant.pos.z - 5.0).abs() < 0.1);
    });
}

fn any_real() -> impl Strategy<Value = Real> {
    prop_oneof![
        (-1e6..1e6f64).prop_map(|x| x as Real),
        (-10.0..10.0f64).prop_map(|x| x as Real),
        Just(0.0 as Real),
        Just(1e30 as Real),
        Just(-1e30 as Real),
        Just(Real::MAX),
    ]
}

fn any_vec() -> impl Strategy<Value = Vec3> {
    (any_real(), any_real(), any_real()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn any_item() -> impl Strategy<Value = MissionItem> {
    (
        0..4u8,
        any_vec(),
        any_real(),
        proptest::option::of(any_real()),
        any_real(),
        proptest::option::of(any_real()),
    )
        .prop_map(|(k, target, h, r, hold, v)| MissionItem {
            kind: [
                ItemKind::Takeoff,
                ItemKind::Waypoint,
                ItemKind::Land,
                ItemKind::ReturnToLaunch,
            ][k as usize],
            target,
            yaw: YawSetting::Heading(h),
            acceptance_radius_m: r,
            hold_s: hold,
            speed_mps: v,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn finite_garbage_never_panics_and_commands_stay_in_range(
        mission in proptest::collection::vec(any_item(), 0..6),
        steps in proptest::collection::vec(
            (any_vec(), any_vec(), any_vec(), any_vec(), any::<[bool; 3]>(),
             (any_real(), any_real(), any_real(), any_real()), 0..5u8, -0.2..0.2f64),
            1..60,
        ),
    ) {
        let cfg = ControllerConfig::default();
        let mut ctl = Controller::new(cfg, FlightMode::Autonomous);
        let _ = ctl.set_mission(&mission);
        ctl.arm();
        for (pos, vel, euler, rate, flags, (r, p, y, t), req, dt) in steps {
            let out = support::update(&mut ctl, &Inputs {
                estimate: Estimate {
                    position: pos,
                    velocity: vel,
                    euler,
                    euler_rate: rate,
                    position_valid: flags[0],
                    altitude_valid: flags[1],
                },
                sticks: Sticks { roll: r, pitch: p, yaw: y, throttle: t, valid: flags[2] },
                mode_request: FlightMode::from_number(req),
                dt: dt as Real,
            });
            for w in out.rotor_speed_cmd {
                prop_assert!(w.is_finite());
                prop_assert!((0.0..=cfg.vehicle.omega_max * 1.0001).contains(&w), "{}", w);
            }
        }
    }
}
