//! `ControlStack::preload_for_continuity` makes U1..U4 continuous across a setpoint change of
//! every kind the modes produce (attitude ↔ position horizontally, thrust ↔ altitude
//! vertically): the jump at the switch is within a small stated bound, and would not be without
//! the preload. Holds are captured as a mode's entry should capture them: at the current position
//! *and velocity* (a hold at rest while moving asks for a deceleration, which no preload within
//! the integral bounds can hide).

mod common;

use common::{perturbed, Plant};
use supertwist_control::{
    stack::{ControlStack, StackOutput},
    AxisRef, ControllerConfig, HorizontalSetpoint, Real, Setpoint, VerticalSetpoint,
};

const DT: Real = 1e-3;

/// Bound on |ΔU| across the switch step: U1 in N, U2..U4 in N m. The preloaded update
/// reproduces the previous command up to rounding and the integral bounds.
const BOUND: [Real; 4] = [0.02, 1e-3, 1e-3, 1e-3];

/// Bound on |ΔU| of each step in the 0.2 s after the switch: the new law takes over at a finite
/// rate (the STA's λ|σ|^½ term is steep near σ = 0), far below the jump without preload
/// (≈ 1.5 N and 0.3–0.6 N m in these scenarios).
const AFTER_BOUND: [Real; 4] = [0.1, 0.1, 0.1, 0.01];

fn stick(roll: Real, pitch: Real, vertical: VerticalSetpoint, yaw: Real) -> Setpoint {
    Setpoint {
        horizontal: HorizontalSetpoint::Attitude { roll, pitch },
        vertical,
        yaw: AxisRef::hold(yaw),
        landing: false,
    }
}

/// A position/altitude hold captured at the plant's current position and velocity.
fn capture(p: &Plant, yaw: Real) -> Setpoint {
    let axis = |pos: Real, vel: Real| AxisRef { pos, vel, acc: 0.0 };
    Setpoint {
        horizontal: HorizontalSetpoint::Position {
            x: axis(p.xy[0], p.vxy[0]),
            y: axis(p.xy[1], p.vxy[1]),
        },
        vertical: VerticalSetpoint::Altitude(axis(p.z, p.vz)),
        yaw: AxisRef::hold(yaw),
        landing: false,
    }
}

fn goto(x: Real, y: Real, z: Real, yaw: Real) -> Setpoint {
    Setpoint {
        horizontal: HorizontalSetpoint::Position {
            x: AxisRef::hold(x),
            y: AxisRef::hold(y),
        },
        vertical: VerticalSetpoint::Altitude(AxisRef::hold(z)),
        yaw: AxisRef::hold(yaw),
        landing: false,
    }
}

fn jump(a: &StackOutput, b: &StackOutput) -> [Real; 4] {
    core::array::from_fn(|i| (a.u_cmd[i] - b.u_cmd[i]).abs())
}

/// Flies `before` for 1.5 s, then switches to the setpoint `after(plant)` (built from the state at
/// the switch, as a mode's entry does), with or without the preload. Returns |ΔU| at the switch
/// and the largest |ΔU| of one step in the 0.5 s before it.
fn switch(
    before: &dyn Fn(&Plant, &ControlStack, &ControllerConfig) -> Setpoint,
    after: &dyn Fn(&Plant, &ControlStack, &ControllerConfig) -> Setpoint,
    preload: bool,
) -> ([Real; 4], [Real; 4], [Real; 4]) {
    let cfg = ControllerConfig::default();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 5.0);
    plant.euler.z = 0.8;
    let mut stack = ControlStack::new();
    let mut step_max = [0.0 as Real; 4];
    for k in 0..1500 {
        let prev = *stack.last();
        let sp = before(&plant, &stack, &cfg);
        let out = *stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        if k > 1000 {
            let j = jump(&out, &prev);
            for i in 0..4 {
                step_max[i] = step_max[i].max(j[i]);
            }
        }
    }
    let prev = *stack.last();
    let sp = after(&plant, &stack, &cfg);
    if preload {
        stack.preload_for_continuity(&cfg, &plant.estimate(), &sp);
    }
    let out = *stack.update(&cfg, &plant.estimate(), &sp, DT);
    if preload {
        // The position law reproduces the previous attitude references.
        if let HorizontalSetpoint::Position { .. } = sp.horizontal {
            assert!(
                (out.euler_ref - prev.euler_ref).norm() < 1e-4,
                "{:?} vs {:?}",
                out.euler_ref,
                prev.euler_ref
            );
        }
    }
    // Then fly on: the largest one-step change in the 0.2 s after the switch.
    let mut after_max = [0.0 as Real; 4];
    plant.step(&out.rotor_speed_cmd, DT, 5);
    let mut last = out;
    for _ in 0..200 {
        let o = *stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&o.rotor_speed_cmd, DT, 5);
        let j = jump(&o, &last);
        for i in 0..4 {
            after_max[i] = after_max[i].max(j[i]);
        }
        last = o;
    }
    (jump(&out, &prev), step_max, after_max)
}

fn check(
    name: &str,
    before: &dyn Fn(&Plant, &ControlStack, &ControllerConfig) -> Setpoint,
    after: &dyn Fn(&Plant, &ControlStack, &ControllerConfig) -> Setpoint,
    preload_matters: bool,
) {
    let (with, step, after_with) = switch(before, after, true);
    let (without, _, _) = switch(before, after, false);
    let f = |a: [Real; 4]| a.map(|x| format!("{x:.1e}")).join(" ");
    eprintln!(
        "{name}: |ΔU| with preload [{}], without [{}], largest step before [{}], after [{}]",
        f(with),
        f(without),
        f(step),
        f(after_with)
    );
    for i in 0..4 {
        assert!(
            with[i] <= BOUND[i],
            "{name}: |ΔU{}| = {} > {}",
            i + 1,
            with[i],
            BOUND[i]
        );
        assert!(
            after_with[i] <= AFTER_BOUND[i],
            "{name}: |ΔU{}| = {} after the switch",
            i + 1,
            after_with[i]
        );
    }
    if preload_matters {
        assert!(
            (0..4).any(|i| without[i] > 10.0 * BOUND[i]),
            "{name}: the switch is smooth even without preload; the test shows nothing"
        );
    }
}

fn alt_hold(z: Real) -> VerticalSetpoint {
    VerticalSetpoint::Altitude(AxisRef::hold(z))
}

#[test]
fn attitude_to_position_is_bumpless() {
    // Altitude mode with the sticks held (banked, drifting), then GPS fixed at the current point.
    check(
        "attitude → position",
        &|_, _, _| stick(0.1, -0.15, alt_hold(5.0), 0.8),
        &|p, _, _| capture(p, 0.8),
        true,
    );
}

#[test]
fn position_to_attitude_is_bumpless() {
    // GPS fixed toward a point 2 m away (tilted), then altitude mode with centred sticks.
    check(
        "position → attitude",
        &|_, _, _| goto(2.0, -1.0, 5.0, 0.8),
        &|p, _, _| stick(0.0, 0.0, alt_hold(p.z), 0.8),
        true,
    );
}

#[test]
fn thrust_to_altitude_is_bumpless() {
    // Manual with some throttle (the vehicle is moving vertically), then altitude hold
    // captured at the current altitude and climb rate.
    check(
        "thrust → altitude",
        &|_, _, _| stick(0.05, 0.0, VerticalSetpoint::Thrust { th_r: 1.5 }, 0.8),
        &|p, _, _| {
            let z = AxisRef {
                pos: p.z,
                vel: p.vz,
                acc: 0.0,
            };
            stick(0.05, 0.0, VerticalSetpoint::Altitude(z), 0.8)
        },
        true,
    );
}

#[test]
fn altitude_to_thrust_is_bumpless_with_the_throttle_reference_helper() {
    // Altitude hold climbing toward 8 m, then manual: Th_r chosen by thrust_ref_for_continuity.
    check(
        "altitude → thrust",
        &|_, _, _| stick(0.05, 0.0, alt_hold(8.0), 0.8),
        &|p, s, cfg| {
            let th_r = s.thrust_ref_for_continuity(cfg, &p.estimate());
            stick(0.05, 0.0, VerticalSetpoint::Thrust { th_r }, 0.8)
        },
        false,
    );
}

#[test]
fn identical_inputs_reproduce_the_previous_command_exactly() {
    // Same estimate before and after the switch: the preloaded update returns last().u_cmd.
    let cfg = ControllerConfig::default();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 5.0);
    let mut stack = ControlStack::new();
    for _ in 0..2000 {
        let out = stack.update(
            &cfg,
            &plant.estimate(),
            &stick(0.2, -0.1, alt_hold(6.0), 0.3),
            DT,
        );
        plant.step(&out.rotor_speed_cmd, DT, 5);
    }
    let est = plant.estimate();
    let prev = *stack.update(&cfg, &est, &stick(0.2, -0.1, alt_hold(6.0), 0.3), DT);
    let sp = capture(&plant, 0.3);
    stack.preload_for_continuity(&cfg, &est, &sp);
    let out = stack.update(&cfg, &est, &sp, DT);
    assert!((out.euler_ref - prev.euler_ref).norm() < 1e-5);
    for i in 0..4 {
        let tol = 1e-5 * (1.0 + prev.u_cmd[i].abs());
        assert!(
            (out.u_cmd[i] - prev.u_cmd[i]).abs() < tol,
            "U{}: {} vs {}",
            i + 1,
            out.u_cmd[i],
            prev.u_cmd[i]
        );
    }
}
