//! The position law (eq. 23–29, sigmoid STA, exact inversion of eq. 28) closed around the
//! attitude and altitude laws holds a position at any heading and tracks a trajectory with
//! feed-forward, on a rigid-body plant with 15 % parameter error, within the tilt limit.

mod common;

use common::{perturbed, Plant};
use supertwist_control::{
    stack::ControlStack, AxisRef, HorizontalSetpoint, Real, Setpoint, VerticalSetpoint,
};

const DT: Real = 1e-3;

fn hold(x: Real, y: Real, z: Real, yaw: Real) -> Setpoint {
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

#[test]
fn holds_position_at_any_heading() {
    let cfg = common::ideal_motor_config();
    for yaw in [0.0, 2.0, -2.5] {
        let mut plant = Plant::new(perturbed(&cfg.vehicle), 5.0);
        plant.xy = [1.0, -0.5];
        plant.euler.z = yaw;
        let mut stack = ControlStack::new();
        let sp = hold(0.0, 0.0, 5.0, yaw);
        let mut max_tilt: Real = 0.0;
        let mut worst: Real = 0.0;
        for k in 0..20_000 {
            let t = k as Real * DT;
            let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
            plant.step(&out.rotor_speed_cmd, DT, 5);
            max_tilt = max_tilt
                .max(out.euler_ref.x.abs())
                .max(out.euler_ref.y.abs());
            if t > 15.0 {
                worst = worst
                    .max(plant.xy[0].abs())
                    .max(plant.xy[1].abs())
                    .max((plant.z - 5.0).abs());
            }
        }
        eprintln!(
            "ψ = {yaw}: worst |error| after 15 s = {worst:e} m, max tilt ref {max_tilt:.3} rad"
        );
        assert!(worst < 1e-2, "ψ = {yaw}: position error {worst} m");
        assert!(max_tilt <= cfg.limits.tilt_max_rad + 1e-6);
    }
}

#[test]
fn tracks_a_circle_with_feed_forward_against_a_steady_wind_force() {
    // Circle of radius 2 m at 0.5 rad/s (1 m/s, 0.5 m/s²), heading fixed at 1 rad, a 1 N
    // disturbance force toward −x (wind) from the start.
    let cfg = common::ideal_motor_config();
    let mut plant = Plant::new(perturbed(&cfg.vehicle), 5.0);
    plant.xy = [2.0, 0.0];
    plant.vxy = [0.0, 1.0];
    plant.euler.z = 1.0;
    plant.force_dist.x = -1.0;
    let mut stack = ControlStack::new();
    let (r, w) = (2.0, 0.5);
    let mut worst: Real = 0.0;
    for k in 0..30_000 {
        let t = k as Real * DT;
        let (s, c) = ((w * t).sin(), (w * t).cos());
        let sp = Setpoint {
            horizontal: HorizontalSetpoint::Position {
                x: AxisRef {
                    pos: r * c,
                    vel: -r * w * s,
                    acc: -r * w * w * c,
                },
                y: AxisRef {
                    pos: r * s,
                    vel: r * w * c,
                    acc: -r * w * w * s,
                },
            },
            vertical: VerticalSetpoint::Altitude(AxisRef::hold(5.0)),
            yaw: AxisRef::hold(1.0),
            landing: false,
        };
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        if t > 20.0 {
            let ex = plant.xy[0] - r * c;
            let ey = plant.xy[1] - r * s;
            worst = worst.max((ex * ex + ey * ey).sqrt());
        }
    }
    eprintln!("circle: worst horizontal error after 20 s = {worst:e} m");
    assert!(worst < 2e-2, "tracking error {worst} m");
    // The x integral carries the wind and the model error. On the surface the plant's
    // acceleration is g_e (a_ref + v1) + F/m_true with gain g_e = 0.95 m_nom/m_true (weaker
    // rotors, heavier body), so v1 = (a_ref (1 − g_e) − F/m_true) / g_e, a_ref,x ∈ [−0.5, 0.5].
    let v1 = stack.last().sta_integral[0];
    let m_true = plant.p.mass;
    let g_e = 0.95 * cfg.vehicle.mass / m_true;
    let v_of = |a: Real| (a * (1.0 - g_e) + 1.0 / m_true) / g_e;
    eprintln!("v1 = {v1}, expected within [{}, {}]", v_of(-0.5), v_of(0.5));
    assert!(v1 > v_of(-0.5) - 0.02 && v1 < v_of(0.5) + 0.02, "v1 = {v1}");
}
