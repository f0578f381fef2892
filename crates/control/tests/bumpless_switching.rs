//! Bumpless transfer: at every one of the 12 kinds of mode switch, U1..U4 are continuous at the
//! switch instant — the jump |U(k) − U(k−1)| of the switching step is below a small stated bound
//! — and they stay smooth in the second after it.
//!
//! Closed loop: the test plant of `support` (rigid body, eq. 5 and 8), flying and manoeuvring in
//! the "from" mode (sticks deflected, or a mission leg at cruise speed) when the switch comes.

mod support;

use supertwist_control::{FlightMode, MissionItem, Real, Sticks, Vec3, YawSetting};
use support::{Sim, DT};

/// Bounds on the jump of U1 (N), U2, U3 (N m) and U4 (N m) at the switching step. For scale:
/// hover thrust is 12.4 N, and the largest roll/pitch torque d·(F_max − F_min) is about 1.7 N m.
/// 0.01 N is 0.08 % of hover, 5e-4 N m is 0.03 % of the roll authority; both are below the
/// ordinary step-to-step change of U in the manoeuvres before the switch (≈ 1e-3 N m for U2/U3,
/// ≈ 2.5e-4 N m for U4), i.e. the switch is smoother than ordinary flight.
const JUMP_BOUND: [Real; 4] = [0.01, 5e-4, 5e-4, 1e-4];

/// Bounds on any per-step change of U in the second after the switch (the new mode pulling the
/// vehicle to its new references, not a jump). U1 into manual slews Th_r at 2mg/s = 0.025 N per
/// step by design.
const AFTER_BOUND: [Real; 4] = [0.05, 0.05, 0.05, 5e-3];

fn mission() -> [MissionItem; 3] {
    [
        MissionItem::waypoint(30.0, 5.0, 12.0, YawSetting::FaceTravel),
        MissionItem::waypoint(30.0, 30.0, 10.0, YawSetting::FaceTravel),
        MissionItem::waypoint(0.0, 0.0, 10.0, YawSetting::Hold),
    ]
}

fn manoeuvring_sticks() -> Sticks {
    Sticks {
        roll: 0.15,
        pitch: 0.1,
        yaw: 0.2,
        throttle: 0.53,
        valid: true,
    }
}

struct Jump {
    at_switch: [Real; 4],
    /// The jump the same switch gives without the preload (new mode's first setpoint on the old
    /// stack state): what the bumpless transfer removes.
    naive: [Real; 4],
    before_max: [Real; 4],
    after_max: [Real; 4],
}

fn diff(a: &[Real; 4], b: &[Real; 4]) -> [Real; 4] {
    core::array::from_fn(|i| (a[i] - b[i]).abs())
}

fn max4(a: [Real; 4], b: [Real; 4]) -> [Real; 4] {
    core::array::from_fn(|i| a[i].max(b[i]))
}

fn switch_jump(from: FlightMode, to: FlightMode) -> Jump {
    // Hover, then 3 s of manual flight with the sticks deflected (tilted, drifting, turning),
    // then 1.5 s in `from` (still braking or flying its leg), then the switch to `to`.
    let mut sim = Sim::new(FlightMode::GpsFixed, Vec3::new(0.0, 0.0, 10.0));
    sim.ctl.set_mission(&mission()).unwrap();
    sim.run(1.0, |_, _| {});
    sim.sticks = manoeuvring_sticks();
    assert_eq!(
        sim.step(Some(FlightMode::Manual)).telemetry.mode,
        FlightMode::Manual
    );
    sim.run(3.0, |_, _| {});
    if from != FlightMode::Manual {
        let out = sim.step(Some(from));
        assert_eq!(out.telemetry.mode, from);
    }
    // Keep the largest per-step change of the last 0.5 s before the switch.
    let mut before_max = [0.0; 4];
    let mut prev = sim.last.unwrap().telemetry.u_cmd;
    let n = (1.5 / DT) as usize;
    for k in 0..n {
        let u = sim.step(None).telemetry.u_cmd;
        if k > n - (0.5 / DT) as usize {
            before_max = max4(before_max, diff(&u, &prev));
        }
        prev = u;
    }
    // The switch happens in motion, not from a trivial hover.
    let speed = sim.plant.vel.norm();
    let turning = sim.plant.rate.z.abs();
    assert!(
        speed > 0.3 || turning > 0.1,
        "{from:?}: speed {speed} m/s, yaw rate {turning} rad/s"
    );
    let stack_before = *sim.ctl.stack();
    let est = sim.estimate();
    let out = sim.step(Some(to));
    assert_eq!(out.telemetry.mode, to, "{from:?} -> {to:?} refused");
    assert_eq!(
        out.events.mode_changed,
        Some((from, to, supertwist_control::ModeReason::Requested))
    );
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
        before_max,
        after_max,
    }
}

#[test]
fn u_is_continuous_at_every_kind_of_switch() {
    let mut failures = Vec::new();
    for from in FlightMode::ALL {
        for to in FlightMode::ALL {
            if from == to {
                continue;
            }
            let j = switch_jump(from, to);
            println!(
                "{:>10} -> {:<10} jump {:.1e} {:.1e} {:.1e} {:.1e} | no preload {:.1e} {:.1e} {:.1e} {:.1e} | before {:.1e} {:.1e} {:.1e} {:.1e} | after {:.1e} {:.1e} {:.1e} {:.1e}",
                from.name(), to.name(),
                j.at_switch[0], j.at_switch[1], j.at_switch[2], j.at_switch[3],
                j.naive[0], j.naive[1], j.naive[2], j.naive[3],
                j.before_max[0], j.before_max[1], j.before_max[2], j.before_max[3],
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
}
