//! Identities of the PID law's geometry, over random inputs (proptest): the attitude built from
//! a thrust axis has that axis and, below 90° of tilt, the heading asked for; the tilt limit
//! keeps the unit length and the direction about the vertical and never exceeds the limit; PX4's
//! `constrainXY` never exceeds the limit and keeps the sum when it fits; the attitude law's rate
//! setpoint is zero on the setpoint and points toward it for a small error.

use proptest::prelude::*;
use supertwist_control::{
    math,
    pid::{
        attitude::{body_z, body_z_to_attitude, limit_tilt, quat_from_euler, rate_setpoint},
        constrain_xy,
    },
    Real, Vec3,
};

fn tol() -> Real {
    if core::mem::size_of::<Real>() == 4 {
        2e-3
    } else {
        1e-9
    }
}

proptest! {
    #[test]
    fn body_z_to_attitude_has_the_axis_and_the_heading(
        x in -2.0..2.0f64, y in -2.0..2.0f64, z in 0.2..3.0f64, yaw in -3.1..3.1f64,
    ) {
        let axis = Vec3::new(x as Real, y as Real, z as Real);
        let q = body_z_to_attitude(axis, yaw as Real);
        prop_assert!((body_z(&q) - axis.normalize()).norm() < tol() * 10.0);
        // The body x axis lies in the vertical plane of the heading, pointing forward.
        let bx = q * Vec3::new(1.0, 0.0, 0.0);
        let (s, c) = math::sin_cos(yaw as Real);
        let across = -s * bx.x + c * bx.y;
        let along = c * bx.x + s * bx.y;
        prop_assert!(across.abs() < tol() * 10.0, "across {}", across);
        prop_assert!(along > 0.0);
    }

    #[test]
    fn limit_tilt_keeps_length_and_direction(
        x in -2.0..2.0f64, y in -2.0..2.0f64, z in -1.0..3.0f64, lim in 0.05..1.4f64,
    ) {
        let v = Vec3::new(x as Real, y as Real, z as Real);
        prop_assume!(v.norm() > 1e-3 && (x.abs() + y.abs()) > 1e-3);
        let u = v.normalize();
        let out = limit_tilt(u, lim as Real);
        prop_assert!((out.norm() - 1.0).abs() < tol() * 10.0);
        let tilt = libm::acos(out.z.clamp(-1.0, 1.0) as f64);
        prop_assert!(tilt <= lim + 1e-3);
        // Same azimuth as the input.
        let cross = out.x * u.y - out.y * u.x;
        prop_assert!(cross.abs() < tol() * 10.0 && out.x * u.x + out.y * u.y >= 0.0);
    }

    #[test]
    fn constrain_xy_respects_the_limit(
        a in -10.0..10.0f64, b in -10.0..10.0f64, c in -10.0..10.0f64, d in -10.0..10.0f64,
        max in 0.1..12.0f64,
    ) {
        let v0 = [a as Real, b as Real];
        let v1 = [c as Real, d as Real];
        let out = constrain_xy(v0, v1, max as Real);
        let n = math::sqrt(out[0] * out[0] + out[1] * out[1]);
        prop_assert!(n <= max as Real * (1.0 + tol()) + tol());
        let sum = [v0[0] + v1[0], v0[1] + v1[1]];
        if math::sqrt(sum[0] * sum[0] + sum[1] * sum[1]) <= max as Real {
            prop_assert_eq!(out, sum);
        }
    }

    #[test]
    fn rate_setpoint_vanishes_on_the_setpoint_and_points_toward_it(
        r in -0.6..0.6f64, p in -0.6..0.6f64, yaw in -3.0..3.0f64,
        dr in -0.05..0.05f64, dp in -0.05..0.05f64,
    ) {
        let gains = [6.5, 6.5, 2.8];
        let max = [10.0; 3];
        let e = Vec3::new(r as Real, p as Real, yaw as Real);
        let q = quat_from_euler(&e);
        let zero = rate_setpoint(&q, &q, gains, 0.4, 0.0, max);
        prop_assert!(zero.norm() < tol());
        // A small roll/pitch error: the rate setpoint rotates the thrust axis toward the
        // setpoint's (its rate of change under this rate has a positive component along it).
        let qd = quat_from_euler(&Vec3::new((r + dr) as Real, (p + dp) as Real, yaw as Real));
        let w = rate_setpoint(&q, &qd, gains, 0.4, 0.0, max);
        let z = body_z(&q);
        let zd = body_z(&qd);
        prop_assume!((zd - z).norm() > 1e-3);
        let z_dot = (q * w).cross(&z);
        prop_assert!(z_dot.dot(&(zd - z)) > 0.0);
    }
}
