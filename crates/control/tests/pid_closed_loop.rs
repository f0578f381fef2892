//! The PX4-style cascaded PID (`law = "pid"`) closed around the test plant: it holds a hover on
//! a plant 15 % off its nominal parameters (the integrators remove the weight error), and it
//! answers a 1 m horizontal position step with the overshoot and settling time stated below.

mod common;

use common::{perturbed, Plant};
use supertwist_control::{
    stack::ControlStack, AxisRef, ControlLaw, ControllerConfig, HorizontalSetpoint, Real, Setpoint,
    VerticalSetpoint,
};

const DT: Real = 1e-3;

fn pid_config() -> ControllerConfig {
    ControllerConfig {
        law: ControlLaw::Pid,
        ..ControllerConfig::default()
    }
}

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
fn holds_hover_on_a_plant_15_percent_off_nominal() {
    let cfg = pid_config();
    for yaw in [0.0, 2.0, -2.5] {
        let mut plant = Plant::new(perturbed(&cfg.vehicle), 5.0);
        plant.euler.z = yaw;
        let mut stack = ControlStack::new();
        stack.configure(&cfg);
        let sp = hold(0.0, 0.0, 5.0, yaw);
        let mut worst_early: Real = 0.0;
        let mut worst_late: Real = 0.0;
        for k in 0..30_000 {
            let t = k as Real * DT;
            let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
            plant.step(&out.rotor_speed_cmd, DT, 5);
            let err = (plant.xy[0].abs())
                .max(plant.xy[1].abs())
                .max((plant.z - 5.0).abs())
                .max(supertwist_control::math::wrap_pi(plant.euler.z - yaw).abs());
            if t < 5.0 {
                worst_early = worst_early.max(err);
            } else if t > 20.0 {
                worst_late = worst_late.max(err);
            }
        }
        eprintln!("ψ = {yaw}: worst error first 5 s {worst_early:.3}, after 20 s {worst_late:e}");
        // The 15 % heavier plant sags at first (the nominal hover thrust is short by ~9 %)...
        assert!(
            worst_early > 0.05,
            "ψ = {yaw}: no sag at all? {worst_early}"
        );
        assert!(worst_early < 1.0, "ψ = {yaw}: sag {worst_early} m");
        // ...and the velocity integrators take it out.
        assert!(
            worst_late < 5e-3,
            "ψ = {yaw}: error {worst_late} after 20 s"
        );
    }
}

/// Overshoot (m) and 5 %-settling time (s) of a 1 m step of the x position setpoint at hover,
/// with PX4's default gains, on the nominal plant (no motor lag in this plant). Measured: 0.134 m
/// (13.4 %, the velocity integrator MPC_XY_VEL_I_ACC winding during the approach) and 3.88 s.
/// The bands are ±~30 % around them: the step must look like PX4's cascade, neither slower nor
/// a different loop shape.
const STEP_OVERSHOOT_M: (Real, Real) = (0.09, 0.18);
const STEP_SETTLING_S: (Real, Real) = (2.7, 4.5);

#[test]
fn tracks_a_position_step_with_the_stated_overshoot_and_settling_time() {
    let cfg = pid_config();
    let mut plant = Plant::new(cfg.vehicle, 5.0);
    let mut stack = ControlStack::new();
    stack.configure(&cfg);
    let sp = hold(1.0, 0.0, 5.0, 0.0);
    let mut peak: Real = 0.0;
    let mut last_outside = 0.0;
    let mut max_tilt: Real = 0.0;
    for k in 0..20_000 {
        let t = k as Real * DT;
        let out = stack.update(&cfg, &plant.estimate(), &sp, DT);
        plant.step(&out.rotor_speed_cmd, DT, 5);
        peak = peak.max(plant.xy[0]);
        if (plant.xy[0] - 1.0).abs() > 0.05 || plant.xy[1].abs() > 0.05 {
            last_outside = t;
        }
        max_tilt = max_tilt.max(out.euler_ref.y.abs());
    }
    let overshoot = peak - 1.0;
    eprintln!("overshoot {overshoot:.4} m, settling (5 %) {last_outside:.3} s, max tilt ref {max_tilt:.3} rad");
    // f32: the test plant's own rounding (1 ms steps of a position near 1 m) leaves ~1.5 mm.
    let final_tol = if core::mem::size_of::<Real>() == 4 {
        5e-3
    } else {
        1e-3
    };
    assert!((plant.xy[0] - 1.0).abs() < final_tol, "x = {}", plant.xy[0]);
    assert!(
        (STEP_OVERSHOOT_M.0..=STEP_OVERSHOOT_M.1).contains(&overshoot),
        "overshoot {overshoot} m, expected within {STEP_OVERSHOOT_M:?}"
    );
    assert!(
        (STEP_SETTLING_S.0..=STEP_SETTLING_S.1).contains(&last_outside),
        "settling {last_outside} s, expected within {STEP_SETTLING_S:?}"
    );
    assert!(max_tilt <= cfg.limits.tilt_max_rad + 1e-6);
}
