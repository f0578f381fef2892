//! Bumpless transfer under the PID law (`law = "pid"`): at every one of the 12 kinds of mode
//! switch, U1..U4 are continuous at the switch instant (the jump of the switching step is below
//! the same bounds as the STA's, `bumpless_switching.rs`) and smooth in the second after it.
//!
//! Closed loop: the test plant of `support` (rigid body, eq. 5 and 8), flying and manoeuvring in
//! the "from" mode (sticks deflected, or a mission leg at cruise speed) when the switch comes.

mod support;

use supertwist_control::{
    ControlLaw, ControllerConfig, FlightMode, MissionItem, Real, Sticks, Vec3, YawSetting,
};
use support::{Sim, DT};

/// Bounds on the jump of U1 (N), U2, U3 (N m) and U4 (N m) at the switching step: the STA's
/// (`bumpless_switching.rs`, which gives their scale).
const JUMP_BOUND: [Real; 4] = [0.01, 5e-4, 5e-4, 1e-4];

/// Bounds on any per-step change of U in the second after the switch: the STA's.
const AFTER_BOUND: [Real; 4] = [0.05, 0.05, 0.05, 5e-3];

fn mission() -> [MissionItem; 3] {
    [
        MissionItem::waypoint(30.0, 5.0, 12.0, YawSetting::FaceTravel),
        MissionItem::waypoint(30.0, 30.0, 10.0, YawSetting::FaceTravel),
        MissionItem::waypoint(0.0, 0.0, 10.0, YawSetting::Hold),
    ]
}

fn diff(a: &[Real; 4], b: &[Real; 4]) -> [Real; 4] {
    core::array::from_fn(|i| (a[i] - b[i]).abs())
}

fn max4(a: [Real; 4], b: [Real; 4]) -> [Real; 4] {
    core::array::from_fn(|i| a[i].max(b[i]))
}

struct Jump {
    at_switch: [Real; 4],
    naive: [Real; 4],
    after_max: [Real; 4],
}

fn switch_jump(from: FlightMode, to: FlightMode) -> Jump {
    let cfg = ControllerConfig {
        law: ControlLaw::Pid,
        ..ControllerConfig::default()
    };
    let mut sim = Sim::with_config(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 10.0), cfg);
    sim.ctl.set_mission(&mission()).unwrap();
    sim.run(1.0, |_, _| {});
    sim.sticks = Sticks {
        roll: 0.15,
        pitch: 0.1,
        yaw: 0.2,
        throttle: 0.53,
        valid: true,
    };
    assert_eq!(
        sim.step(Some(FlightMode::Manual)).telemetry.mode,
        FlightMode::Manual
    );
    sim.run(3.0, |_, _| {});
    if from != FlightMode::Manual {
        assert_eq!(sim.step(Some(from)).telemetry.mode, from);
    }
    sim.run(1.5, |_, _| {});
    let speed = sim.plant.vel.norm();
    let turning = sim.plant.rate.z.abs();
    assert!(
        speed > 0.3 || turning > 0.1,
        "{from:?}: speed {speed} m/s, yaw rate {turning} rad/s"
    );
    let prev = sim.last.unwrap().telemetry.u_cmd;
    let stack_before = *sim.ctl.stack();
    let est = sim.estimate();
    let out = sim.step(Some(to));
    assert_eq!(out.telemetry.mode, to, "{from:?} -> {to:?} refused");
    let at_switch = diff(&out.telemetry.u_cmd, &prev);
    let mut naive_stack = stack_before;
    let naive_u = naive_stack
        .update(sim.ctl.config(), &est, sim.ctl.last_setpoint(), DT)
        .u_cmd;
    let naive = diff(&naive_u, &prev);
    let mut after_max = [0.0; 4];
    let mut prev = out.telemetry.u_cmd;
    for _ in 0..(1.0 / DT) as usize {
        let u = sim.step(None).telemetry.u_cmd;
        after_max = max4(after_max, diff(&u, &prev));
        prev = u;
    }
    Jump {
        at_switch,
        naive,
        after_max,
    }
}

#[test]
fn u_is_continuous_at_every_kind_of_switch_under_the_pid() {
    let mut failures = Vec::new();
    let mut naive_worst = [0.0; 4];
    for from in FlightMode::ALL {
        for to in FlightMode::ALL {
            if from == to {
                continue;
            }
            let j = switch_jump(from, to);
            naive_worst = max4(naive_worst, j.naive);
            println!(
                "{:>10} -> {:<10} jump {:.1e} {:.1e} {:.1e} {:.1e} | no preload {:.1e} {:.1e} {:.1e} {:.1e} | after {:.1e} {:.1e} {:.1e} {:.1e}",
                from.name(), to.name(),
                j.at_switch[0], j.at_switch[1], j.at_switch[2], j.at_switch[3],
                j.naive[0], j.naive[1], j.naive[2], j.naive[3],
                j.after_max[0], j.after_max[1], j.after_max[2], j.after_max[3],
            );
            for i in 0..4 {
                if j.at_switch[i] > JUMP_BOUND[i] {
                    failures.push(format!(
                        "{from:?}->{to:?}: |dU{}| = {:.3e} at the switch > {:.1e}",
                        i + 1,
                        j.at_switch[i],
                        JUMP_BOUND[i]
                    ));
                }
                if j.after_max[i] > AFTER_BOUND[i] {
                    failures.push(format!(
                        "{from:?}->{to:?}: |dU{}| = {:.3e} after the switch > {:.1e}",
                        i + 1,
                        j.after_max[i],
                        AFTER_BOUND[i]
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // The preload is what makes it bumpless: without it some switch jumps by more than the bound.
    assert!(
        (0..4).any(|i| naive_worst[i] > JUMP_BOUND[i]),
        "no switch needed the preload: {naive_worst:?}"
    );
}

/// A change of law in flight (`Controller::set_config` with another `law`, STA → PID and back)
/// is bumpless too: the new law's integrators are preloaded at the next update.
#[test]
fn a_change_of_law_in_flight_is_bumpless() {
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 10.0));
    sim.ctl.set_mission(&mission()).unwrap();
    sim.run(1.0, |_, _| {});
    assert_eq!(
        sim.step(Some(FlightMode::Autonomous)).telemetry.mode,
        FlightMode::Autonomous
    );
    sim.run(4.0, |_, _| {});
    assert!(sim.plant.vel.norm() > 0.3, "flying a leg");
    for law in [ControlLaw::Pid, ControlLaw::Sta] {
        let prev = sim.last.unwrap().telemetry.u_cmd;
        let cfg = ControllerConfig {
            law,
            ..*sim.ctl.config()
        };
        sim.ctl.set_config(cfg).unwrap();
        let u = sim.step(None).telemetry.u_cmd;
        let jump = diff(&u, &prev);
        for i in 0..4 {
            assert!(
                jump[i] <= JUMP_BOUND[i],
                "to {}: |dU{}| = {:.3e} > {:.1e}",
                law.name(),
                i + 1,
                jump[i],
                JUMP_BOUND[i]
            );
        }
        assert_eq!(sim.ctl.mode(), FlightMode::Autonomous);
        sim.run(2.0, |_, _| {});
    }
}
