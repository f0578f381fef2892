//! Thrust vector → attitude setpoint, and the attitude P law on the quaternion error (PX4's
//! `ControlMath::limitTilt`, `ControlMath::bodyzToAttitude` and `AttitudeControl::update`),
//! written in this project's frames: world ENU, body FLU, so the thrust axis is body +z and
//! "up" is world +z (PX4 writes them in NED/FRD, where both signs flip; the algorithms are the
//! same).

use nalgebra::{Quaternion, Rotation3, UnitQuaternion};

use crate::{math, Real, Vec3};

/// A unit quaternion of [`Real`] (body → world).
pub type Quat = UnitQuaternion<Real>;

/// The attitude of Z-Y-X Euler angles (φ, θ, ψ) of eq. (1): R = R_z(ψ) R_y(θ) R_x(φ).
#[inline]
pub fn quat_from_euler(euler: &Vec3) -> Quat {
    Quat::from_euler_angles(euler.x, euler.y, euler.z)
}

/// Limits the angle between `body_z` (a unit vector) and world up to `max_angle` (rad), keeping
/// its direction about the vertical (PX4 `ControlMath::limitTilt`).
pub fn limit_tilt(body_z: Vec3, max_angle: Real) -> Vec3 {
    let up = Vec3::new(0.0, 0.0, 1.0);
    let dot = body_z.dot(&up).clamp(-1.0, 1.0);
    let angle = L::acos(dot);
    if angle <= max_angle {
        return body_z;
    }
    let mut rejection = body_z - up * dot;
    if rejection.norm_squared() < Real::EPSILON {
        rejection = Vec3::new(1.0, 0.0, 0.0);
    }
    let (s, c) = math::sin_cos(max_angle);
    up * c + rejection.normalize() * s
}

type L = libm::Libm<Real>;

/// The attitude whose body z axis is `body_z` (world, need not be unit) and whose nose points
/// as close to heading `yaw` (rad) as that allows (PX4 `ControlMath::bodyzToAttitude`). A zero
/// vector gives level.
pub fn body_z_to_attitude(body_z: Vec3, yaw: Real) -> Quat {
    let mut z = body_z;
    if z.norm_squared() < Real::EPSILON || !math::vec_finite(&z) {
        z = Vec3::new(0.0, 0.0, 1.0);
    }
    let z = z.normalize();
    let (sy, cy) = math::sin_cos(yaw);
    // The desired heading's y axis (x axis rotated by +π/2 about up).
    let y_c = Vec3::new(-sy, cy, 0.0);
    let mut x = y_c.cross(&z);
    if z.z < 0.0 {
        // Keep the nose to the front while upside down.
        x = -x;
    }
    if math::abs(z.z) < 1e-6 {
        // Thrust in the horizontal plane: the heading is undefined.
        x = Vec3::new(0.0, 0.0, -1.0);
    }
    let x = x.normalize();
    let y = z.cross(&x);
    Quat::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[x, y, z]))
}

/// The body z axis (thrust axis) of `q` in the world frame.
#[inline]
pub fn body_z(q: &Quat) -> Vec3 {
    q * Vec3::new(0.0, 0.0, 1.0)
}

/// `q` with a non-negative scalar part (the same rotation; PX4 `Quaternion::canonical`).
#[inline]
fn canonical(q: Quaternion<Real>) -> Quaternion<Real> {
    if q.w < 0.0 {
        -q
    } else {
        q
    }
}

/// The attitude P law (PX4 `AttitudeControl::update`): the body-rate setpoint (rad/s, body FLU)
/// that turns attitude `q` toward the setpoint `qd`.
///
/// - Roll/pitch first: the setpoint is split into the reduced attitude that only tilts the
///   thrust axis onto the desired one, and a yaw about it; the yaw part is scaled by
///   `yaw_weight` (PX4 `MC_YAW_WEIGHT`).
/// - The error is 2·imag(q⁻¹ q_d) (the rotation axis scaled by sin(angle/2), canonical so the
///   short way is taken), times `p` = [roll, pitch, yaw] P gains, the yaw gain divided by the
///   yaw weight as PX4 does.
/// - `yaw_rate_ff` (rad/s, about world up) is added in the body frame; each rate is clamped to
///   `rate_max`.
pub fn rate_setpoint(
    q: &Quat,
    qd: &Quat,
    p: [Real; 3],
    yaw_weight: Real,
    yaw_rate_ff: Real,
    rate_max: [Real; 3],
) -> Vec3 {
    let e_z = body_z(q);
    let e_z_d = body_z(qd);
    let qd_red = match Quat::rotation_between(&e_z, &e_z_d) {
        Some(r) => r * q,
        None => *qd,
    };
    let yaw_w = yaw_weight.clamp(0.0, 1.0);
    let mut q_mix = canonical((qd_red.inverse() * qd).into_inner());
    q_mix.w = q_mix.w.clamp(-1.0, 1.0);
    q_mix.k = q_mix.k.clamp(-1.0, 1.0);
    let yaw_part = Quaternion::new(
        L::cos(yaw_w * L::acos(q_mix.w)),
        0.0,
        0.0,
        L::sin(yaw_w * L::asin(q_mix.k)),
    );
    let qd_w = qd_red.into_inner() * yaw_part;
    let qe = canonical(q.into_inner().conjugate() * qd_w);
    let eq = qe.imag() * 2.0;
    let yaw_gain = if yaw_w > 1e-4 { p[2] / yaw_w } else { p[2] };
    let mut rate = Vec3::new(eq.x * p[0], eq.y * p[1], eq.z * yaw_gain);
    if yaw_rate_ff.is_finite() {
        rate += q.inverse() * Vec3::new(0.0, 0.0, yaw_rate_ff);
    }
    for i in 0..3 {
        rate[i] = rate[i].clamp(-rate_max[i], rate_max[i]);
    }
    rate
}

/// Body rates (p, q, r), rad/s, of Euler-angle rates (φ̇, θ̇, ψ̇) at attitude (φ, θ) given by
/// their sines and cosines (Z-Y-X): p = φ̇ − ψ̇ sθ, q = θ̇ cφ + ψ̇ cθ sφ, r = −θ̇ sφ + ψ̇ cθ cφ.
#[inline]
pub fn body_rates(t: &math::Trig, euler_rate: &Vec3) -> Vec3 {
    Vec3::new(
        euler_rate.x - euler_rate.z * t.st,
        euler_rate.y * t.cf + euler_rate.z * t.ct * t.sf,
        -euler_rate.y * t.sf + euler_rate.z * t.ct * t.cf,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Real = 1e-5;

    #[test]
    fn tilt_is_limited_and_its_direction_kept() {
        let v = Vec3::new(1.0, 1.0, 0.5).normalize();
        let lim = 0.5;
        let out = limit_tilt(v, lim);
        assert!((out.norm() - 1.0).abs() < TOL);
        assert!((L::acos(out.z) - lim).abs() < TOL);
        assert!((out.x - out.y).abs() < TOL && out.x > 0.0);
        let small = Vec3::new(0.1, 0.0, 1.0).normalize();
        assert_eq!(limit_tilt(small, lim), small);
    }

    #[test]
    fn body_z_to_attitude_gives_that_axis_and_heading() {
        for yaw in [-2.5, -0.3, 0.0, 1.0, 3.0] {
            let z = Vec3::new(0.2, -0.1, 1.0);
            let q = body_z_to_attitude(z, yaw);
            assert!((body_z(&q) - z.normalize()).norm() < TOL);
            // Level thrust: the Euler yaw is the heading asked for.
            let level = body_z_to_attitude(Vec3::new(0.0, 0.0, 3.0), yaw);
            let (r, p, y) = level.euler_angles();
            assert!(r.abs() < TOL && p.abs() < TOL);
            assert!(math::wrap_pi(y - yaw).abs() < TOL, "{y} vs {yaw}");
        }
    }

    #[test]
    fn euler_quaternion_matches_the_thrust_axis_of_eq_1() {
        let e = Vec3::new(0.3, -0.2, 1.1);
        let q = quat_from_euler(&e);
        let axis = math::Trig::of(&e).thrust_axis();
        assert!((body_z(&q) - axis).norm() < TOL);
    }

    #[test]
    fn rate_setpoint_turns_toward_the_setpoint() {
        let q = quat_from_euler(&Vec3::zeros());
        let p = [6.5, 6.5, 2.8];
        let max = [10.0; 3];
        // Roll setpoint +0.1 rad: positive roll rate, no pitch, nearly no yaw.
        let qd = quat_from_euler(&Vec3::new(0.1, 0.0, 0.0));
        let r = rate_setpoint(&q, &qd, p, 0.4, 0.0, max);
        assert!((r.x - 6.5 * 2.0 * L::sin(0.05)).abs() < 1e-4, "{r:?}");
        assert!(r.y.abs() < TOL && r.z.abs() < TOL);
        // A pure yaw error gets MC_YAW_P whatever the yaw weight (PX4 divides by it).
        let qd = quat_from_euler(&Vec3::new(0.0, 0.0, 0.2));
        let r = rate_setpoint(&q, &qd, p, 0.4, 0.0, max);
        let expected = 2.8 / 0.4 * 2.0 * L::sin(0.4 * 0.1);
        assert!((r.z - expected).abs() < 1e-4, "{r:?} vs {expected}");
        // The short way round: a setpoint at −3 rad from +3 rad turns left (positive).
        let q = quat_from_euler(&Vec3::new(0.0, 0.0, 3.0));
        let qd = quat_from_euler(&Vec3::new(0.0, 0.0, -3.0));
        assert!(rate_setpoint(&q, &qd, p, 1.0, 0.0, max).z > 0.0);
    }

    #[test]
    fn body_rates_of_a_pure_yaw_rate_at_level_are_a_yaw_rate() {
        let t = math::Trig::of(&Vec3::zeros());
        let w = body_rates(&t, &Vec3::new(0.1, -0.2, 0.5));
        assert!((w - Vec3::new(0.1, -0.2, 0.5)).norm() < TOL);
    }
}
