//! Attitude kinematics: R(Θ) of eq. (1), M(Θ) of eq. (2) and conversions to quaternions.
//!
//! Euler angles Θ = (φ, θ, ψ) are Z-Y-X: R(Θ) = Rz(ψ) Ry(θ) Rx(φ) maps body (FLU) vectors to
//! world (ENU) vectors. Body rates Ω = (p, q, r) = M(Θ) Θ̇.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// R(Θ) of eq. (1): the body-to-world rotation for Euler angles `euler` = (φ, θ, ψ), rad.
pub fn rotation(euler: &Vector3<f64>) -> Matrix3<f64> {
    rotation_of_sin_cos([euler.x.sin_cos(), euler.y.sin_cos(), euler.z.sin_cos()])
}

/// [`rotation`] from the (sin, cos) pairs of φ, θ, ψ (as `f64::sin_cos` gives them), for a
/// caller that has them already: the same matrix, bit for bit.
pub fn rotation_of_sin_cos(sin_cos: [(f64, f64); 3]) -> Matrix3<f64> {
    let [(sf, cf), (st, ct), (sp, cp)] = sin_cos;
    Matrix3::new(
        cp * ct,
        cp * st * sf - sp * cf,
        cp * st * cf + sp * sf,
        sp * ct,
        sp * st * sf + cp * cf,
        sp * st * cf - cp * sf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// M(Θ) of eq. (2): maps Euler-angle rates Θ̇ (rad/s) to body rates Ω = M(Θ) Θ̇ (rad/s).
pub fn euler_rate_to_body(euler: &Vector3<f64>) -> Matrix3<f64> {
    let (sf, cf) = euler.x.sin_cos();
    let (st, ct) = euler.y.sin_cos();
    Matrix3::new(1.0, 0.0, -st, 0.0, cf, ct * sf, 0.0, -sf, ct * cf)
}

/// Θ̇ = M(Θ)⁻¹ Ω: Euler-angle rates (rad/s) from body rates `body_rate` (rad/s).
///
/// Singular at θ = ±π/2 (gimbal lock), where the result is not finite.
pub fn body_rate_to_euler_rate(euler: &Vector3<f64>, body_rate: &Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = euler.x.sin_cos();
    let (st, ct) = euler.y.sin_cos();
    let (p, q, r) = (body_rate.x, body_rate.y, body_rate.z);
    let a = sf * q + cf * r;
    Vector3::new(p + st / ct * a, cf * q - sf * r, a / ct)
}

/// The unit quaternion of R(Θ) for Euler angles `euler` = (φ, θ, ψ), rad.
pub fn quaternion(euler: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(euler.x, euler.y, euler.z)
}

/// Z-Y-X Euler angles (φ, θ, ψ) of `q`, rad, with φ and ψ moved by whole turns to lie within π
/// of `previous` (so that a continuously rotating body gives continuous angles).
pub fn euler_near(q: &UnitQuaternion<f64>, previous: &Vector3<f64>) -> Vector3<f64> {
    let (r, p, y) = q.euler_angles();
    Vector3::new(unwrap_near(r, previous.x), p, unwrap_near(y, previous.z))
}

/// `angle` plus the whole number of turns that brings it closest to `reference`, rad.
pub fn unwrap_near(angle: f64, reference: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle + tau * ((reference - angle) / tau).round()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn angles() -> impl Strategy<Value = Vector3<f64>> {
        (-3.0..3.0f64, -1.4..1.4f64, -3.0..3.0f64).prop_map(|(a, b, c)| Vector3::new(a, b, c))
    }

    proptest! {
        #[test]
        fn eq1_matches_rz_ry_rx_and_the_quaternion(e in angles()) {
            let r = rotation(&e);
            let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), e.z);
            let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), e.y);
            let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), e.x);
            let expected = (rz * ry * rx).into_inner();
            prop_assert!((r - expected).abs().max() < 1e-12);
            prop_assert!((quaternion(&e).to_rotation_matrix().into_inner() - r).abs().max() < 1e-12);
        }

        #[test]
        fn m_inverse_inverts_eq2(e in angles(), w in (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64)) {
            let omega = Vector3::new(w.0, w.1, w.2);
            let back = euler_rate_to_body(&e) * body_rate_to_euler_rate(&e, &omega);
            prop_assert!((back - omega).norm() < 1e-9);
        }

        #[test]
        fn euler_round_trip_through_quaternion(e in angles()) {
            let back = euler_near(&quaternion(&e), &e);
            prop_assert!((back - e).norm() < 1e-9);
        }
    }

    #[test]
    fn body_rate_is_the_angular_velocity_of_r() {
        // dR/dt = R [Ω]ₓ with Ω = M(Θ) Θ̇: check by finite differences.
        let e = Vector3::new(0.4, -0.3, 1.1);
        let ed = Vector3::new(0.7, -0.2, 0.5);
        let h = 1e-6;
        let rdot = (rotation(&(e + ed * h)) - rotation(&(e - ed * h))) / (2.0 * h);
        let skew = rotation(&e).transpose() * rdot;
        let omega = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
        assert_relative_eq!(omega, euler_rate_to_body(&e) * ed, epsilon = 1e-8);
    }

    #[test]
    fn unwrap_moves_by_whole_turns() {
        assert_relative_eq!(unwrap_near(-3.1, 3.1), -3.1 + std::f64::consts::TAU);
        assert_relative_eq!(unwrap_near(0.2, 0.1), 0.2);
    }
}
