//! Manual thrust, eq. (18): U1 = (Th_r + m (g + A_z)) / (cos φ cos θ).
//!
//! The throttle reference Th_r (N) is added to the hover thrust m(g + A_z) and the sum is divided
//! by cos φ cos θ, so that the *vertical* component of the thrust is Th_r + m(g + A_z) whatever
//! the tilt: Th_r = 0 holds the climb rate (in still air, nominal mass), Th_r > 0 climbs.
//!
//! - A_z is the nominal drag feed-forward `drag_accel_coeff[2] · ż|ż|` (0 by default).
//! - cos φ cos θ is guarded from below by `limits.min_tilt_cos` ([`super::guarded_tilt_cos`]).
//! - U1 is bounded to what the motors can give, [0, 4 b ω_max²].
//!
//! No STA runs here (the z channel is inactive in manual thrust).

use crate::{
    estimate::Estimate,
    laws::{bound_thrust, drag_accel, guarded_tilt_cos, ThrustCommand},
    params::{Limits, NominalParams},
    Real,
};

/// U1 of eq. (18) for throttle reference `th_r` (N).
pub fn manual_thrust(
    p: &NominalParams,
    limits: &Limits,
    est: &Estimate,
    th_r: Real,
) -> ThrustCommand {
    manual_thrust_at_tilt(p, limits, est, super::tilt_cos(est), th_r)
}

/// [`manual_thrust`] with cos φ cos θ of the estimate (`tilt_cos`) already computed.
#[inline]
pub fn manual_thrust_at_tilt(
    p: &NominalParams,
    limits: &Limits,
    est: &Estimate,
    tilt_cos: Real,
    th_r: Real,
) -> ThrustCommand {
    let hover = p.mass * (p.gravity + drag_accel(p.drag_accel_coeff[2], est.velocity.z));
    bound_thrust(
        (th_r + hover) / super::guard_tilt_cos(tilt_cos, limits),
        p.max_thrust(),
    )
}

/// The throttle reference Th_r (N) for which [`manual_thrust`] gives `u1` (N) in this state:
/// the inverse of eq. (18), for bumpless entry into a manual-thrust setpoint.
pub fn throttle_ref_for_thrust(
    p: &NominalParams,
    limits: &Limits,
    est: &Estimate,
    u1: Real,
) -> Real {
    let hover = p.mass * (p.gravity + drag_accel(p.drag_accel_coeff[2], est.velocity.z));
    u1 * guarded_tilt_cos(est, limits) - hover
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sta::Saturation;

    #[test]
    fn zero_throttle_reference_is_hover_thrust_compensated_for_tilt() {
        let p = NominalParams::default();
        let l = Limits::default();
        let mut est = Estimate::default();
        let level = manual_thrust(&p, &l, &est, 0.0);
        assert!((level.u1 - p.mass * p.gravity).abs() < 1e-4);
        est.euler.x = 0.3;
        est.euler.y = -0.2;
        let tilted = manual_thrust(&p, &l, &est, 0.0);
        let vertical = tilted.u1 * crate::math::cos(0.3) * crate::math::cos(0.2);
        assert!((vertical - p.mass * p.gravity).abs() < 1e-4);
        assert_eq!(tilted.saturation, Saturation::None);
    }

    #[test]
    fn bounded_by_motor_limits_and_tilt_guard() {
        let p = NominalParams::default();
        let l = Limits::default();
        let mut est = Estimate::default();
        let full = manual_thrust(&p, &l, &est, 1.0e3);
        assert_eq!(full.u1, p.max_thrust());
        assert_eq!(full.saturation, Saturation::High);
        let none = manual_thrust(&p, &l, &est, -1.0e3);
        assert_eq!(none.u1, 0.0);
        assert_eq!(none.saturation, Saturation::Low);
        // Inverted: the guard keeps the division finite and positive.
        est.euler.x = 3.0;
        let inv = manual_thrust(&p, &l, &est, -8.0);
        assert!((inv.u1 - (p.mass * p.gravity - 8.0) / l.min_tilt_cos).abs() < 1e-3);
    }

    #[test]
    fn throttle_ref_inverts_manual_thrust() {
        let p = NominalParams::default();
        let l = Limits::default();
        let mut est = Estimate::default();
        est.euler.x = 0.2;
        est.velocity.z = -1.0;
        let th = throttle_ref_for_thrust(&p, &l, &est, 14.0);
        assert!((manual_thrust(&p, &l, &est, th).u1 - 14.0).abs() < 1e-4);
    }
}
