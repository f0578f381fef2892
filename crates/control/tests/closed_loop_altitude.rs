//! The altitude law (eq. 19–22, sigmoid STA) holds and tracks altitude on a double-integrator
//! plant 15 % heavier than the controller believes, compensates tilt by 1/(cos φ cos θ), and
//! the manual-thrust law (eq. 18) with Th_r = 0 holds the climb rate at any tilt.

mod common;

use common::{perturbed, Plant};
use supertwist_control::{
    stack::ControlStack, AxisRef, HorizontalSetpoint, Real, Setpoint, VerticalSetpoint,
};

const DT: Real = 1e-3;

fn setpoint(roll: Real, z: AxisRef) -> Setpoint {
    Setpoint {
        horizontal: HorizontalSetpoint::Attitude { roll, pitch: 0.0 },
        vertical: VerticalSetpoint::Altitude(z),
        yaw: AxisRef::hold(0.0),
        landing: false,
    }
}

#[test]
fn altitude_step_with_mass_error_settles_without_offset() {
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 0.0);
    let mut stack = ControlStack::new();
    let sp = setpoint(0.0, AxisRef::hold(2.0));
    let mut peak: Real = 0.0;
    let mut settled: Real = 0.0;
    for k in 0..15_000 {
        let t = k as Real * DT;
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        peak = peak.max(plant.z);
        if t > 10.0 {
            settled = settled.max((plant.z - 2.0).abs());
        }
    }
    eprintln!(
        "peak {peak:.4} m, |error| after 10 s ≤ {settled:e} m, v5 = {}",
        stack.last().sta_integral[2]
    );
    assert!(settled < 5e-3, "altitude error {settled} m after 10 s");
    assert!(peak < 2.3, "overshoot to {peak} m");
    // The integral carries the mass error: the plant needs U1 = m_true g / (b_true/b_nom).
    let v5 = stack.last().sta_integral[2];
    let p = cfg.vehicle;
    let expected = p.gravity * (plant.p.mass / p.mass / 0.95 - 1.0);
    assert!(
        (v5 - expected).abs() < 0.05 * expected,
        "v5 = {v5}, expected ≈ {expected}"
    );
}

#[test]
fn tracks_a_climb_ramp_with_feed_forward_while_banked() {
    // Banked at 0.3 rad the whole time: the law divides by cos φ cos θ.
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 0.0);
    let mut stack = ControlStack::new();
    // Start on the ramp's initial point after a hover phase, then climb at 0.5 m/s.
    let mut worst: Real = 0.0;
    for k in 0..20_000 {
        let t = k as Real * DT;
        let r = if t < 8.0 {
            AxisRef::hold(0.0)
        } else {
            AxisRef {
                pos: 0.5 * (t - 8.0),
                vel: 0.5,
                acc: 0.0,
            }
        };
        let out = stack.update(&cfg, &plant.estimate(), &setpoint(0.3, r), DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        if t > 6.0 && t < 8.0 || t > 12.0 {
            worst = worst.max((plant.z - r.pos).abs());
        }
    }
    eprintln!(
        "ramp: worst |error| = {worst:e} m, roll {:.4}",
        plant.euler.x
    );
    assert!((plant.euler.x - 0.3).abs() < 1e-3);
    assert!(worst < 1e-2, "tracking error {worst} m");
}

#[test]
fn manual_thrust_with_zero_throttle_reference_holds_climb_rate_when_tilted() {
    // Nominal plant (no model error): Th_r = 0 gives vertical thrust m g at any tilt (eq. 18).
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(cfg.vehicle, 5.0);
    let mut stack = ControlStack::new();
    let sp = Setpoint {
        horizontal: HorizontalSetpoint::Attitude {
            roll: 0.4,
            pitch: -0.3,
        },
        vertical: VerticalSetpoint::Thrust { th_r: 0.0 },
        yaw: AxisRef::hold(0.0),
        landing: false,
    };
    for _ in 0..3000 {
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
    }
    // Once the tilt has settled the climb rate stays constant (what the transient left).
    let vz0 = plant.vz;
    for _ in 0..2000 {
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
    }
    eprintln!("climb rate {vz0:e} → {:e} m/s", plant.vz);
    assert!(
        (plant.vz - vz0).abs() < 1e-3,
        "climb rate drifted {vz0} → {}",
        plant.vz
    );
    assert!(stack.last().sigma[2] == 0.0 && stack.last().sta_integral[2] == 0.0);
}
