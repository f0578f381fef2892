//! The attitude laws (eq. 9–17, sign STA, always running) track roll, pitch and yaw references
//! on a double-integrator plant with 15 % parameter error, gyroscopic coupling and a step
//! disturbance torque, and reject the disturbance (the integral takes it over).

mod common;

use common::{perturbed, Plant};
use supertwist_control::{
    stack::ControlStack, AxisRef, HorizontalSetpoint, Real, Setpoint, Vec3, VerticalSetpoint,
};

const DT: Real = 1e-3;

fn attitude_setpoint(roll: Real, pitch: Real, yaw: Real) -> Setpoint {
    Setpoint {
        horizontal: HorizontalSetpoint::Attitude { roll, pitch },
        vertical: VerticalSetpoint::Thrust { th_r: 0.0 },
        yaw: AxisRef::hold(yaw),
        landing: false,
    }
}

#[test]
fn tracks_attitude_steps_and_rejects_a_disturbance_torque() {
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 10.0);
    let mut stack = ControlStack::new();
    let sp = attitude_setpoint(0.3, -0.2, 1.0);
    let target = Vec3::new(0.3, -0.2, 1.0);
    let mut worst_after_settle: Real = 0.0;
    let mut overshoot: Real = 0.0;
    for k in 0..8000 {
        let t = k as Real * DT;
        if k == 4000 {
            plant.torque_dist = Vec3::new(0.05, -0.05, 0.01);
        }
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        let err = target - plant.euler;
        if t < 4.0 {
            overshoot = overshoot
                .max(plant.euler.x - 0.3)
                .max(-(plant.euler.y + 0.2));
        }
        if (3.0..4.0).contains(&t) || t > 7.0 {
            worst_after_settle = worst_after_settle.max(err.amax());
        }
        assert!(
            plant.euler.amax() < 2.0,
            "diverged at t = {t}: {:?}",
            plant.euler
        );
    }
    eprintln!("worst |error| after settling: {worst_after_settle:e} rad, step overshoot {overshoot:e} rad");
    assert!(
        worst_after_settle < 2e-3,
        "attitude error {worst_after_settle} rad"
    );
    assert!(overshoot < 0.03, "overshoot {overshoot} rad");
    // The roll/pitch integrals took over the disturbance: I_x,nom v = d / (b_true / b_nom), since
    // the mixer's rotor speeds give only 95 % of the commanded torque on this plant.
    let v = stack.last().sta_integral;
    let expected = -0.05 / (cfg.vehicle.ixx * 0.95);
    assert!(
        (v[3] - expected).abs() < 0.03 * expected.abs(),
        "roll integral {} vs {expected}",
        v[3]
    );
    assert!(
        (v[4] + expected).abs() < 0.03 * expected.abs(),
        "pitch integral {} vs {}",
        v[4],
        -expected
    );
}

#[test]
fn yaw_takes_the_short_way_across_pi() {
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 10.0);
    plant.euler.z = 3.0;
    let mut stack = ControlStack::new();
    let sp = attitude_setpoint(0.0, 0.0, -3.0);
    let mut min_abs_yaw: Real = 10.0;
    for _ in 0..6000 {
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        min_abs_yaw = min_abs_yaw.min(plant.euler.z.abs());
    }
    // The short way from 3 to −3 (= 3.28) goes up through π: |ψ| never passes near 0.
    assert!(
        min_abs_yaw > 2.9,
        "went the long way (|ψ| reached {min_abs_yaw})"
    );
    let err = supertwist_control::math::wrap_pi(-3.0 - plant.euler.z);
    assert!(err.abs() < 2e-3, "final yaw error {err}");
}
