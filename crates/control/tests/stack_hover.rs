//! At hover (estimate level and at rest, altitude setpoint at the current z) the stack commands
//! U1 = m g, zero torques and four equal rotor speeds at the hover speed, step after step.

use supertwist_control::{
    stack::ControlStack, AxisRef, ControllerConfig, Estimate, HorizontalSetpoint, Setpoint, Vec3,
    VerticalSetpoint,
};

#[test]
fn hover_gives_weight_and_equal_rotor_speeds() {
    let cfg = ControllerConfig::default();
    let p = cfg.vehicle;
    let est = Estimate {
        position: Vec3::new(3.0, -2.0, 7.5),
        euler: Vec3::new(0.0, 0.0, 1.2),
        ..Default::default()
    };
    for horizontal in [
        HorizontalSetpoint::Attitude {
            roll: 0.0,
            pitch: 0.0,
        },
        HorizontalSetpoint::Position {
            x: AxisRef::hold(3.0),
            y: AxisRef::hold(-2.0),
        },
    ] {
        let sp = Setpoint {
            horizontal,
            vertical: VerticalSetpoint::Altitude(AxisRef::hold(7.5)),
            yaw: AxisRef::hold(1.2),
            landing: false,
        };
        let mut stack = ControlStack::new();
        for _ in 0..100 {
            let out = stack.update(&cfg, &est, &sp, 1e-3);
            let w_hover = p.hover_omega();
            assert!(
                (out.u_cmd[0] - p.mass * p.gravity).abs() < 1e-4,
                "U1 = {}",
                out.u_cmd[0]
            );
            for u in &out.u_cmd[1..] {
                assert!(u.abs() < 1e-9, "torque {u}");
            }
            for w in out.rotor_speed_cmd {
                assert!((w - w_hover).abs() < 1e-3, "ω = {w}, hover {w_hover}");
            }
            assert!(!out.saturated);
            assert!(out.sigma.iter().all(|s| *s == 0.0));
            assert!(out.sta_integral.iter().all(|v| *v == 0.0));
            assert!((out.euler_ref - Vec3::new(0.0, 0.0, 1.2)).norm() < 1e-9);
        }
    }
}
