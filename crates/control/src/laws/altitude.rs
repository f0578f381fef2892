//! Altitude (z), eq. (19)–(22), with the sigmoid STA.
//!
//! # Model and surface
//! z̈ = (U1/m) cos φ cos θ − g − A_z (eq. 7). With z5 = z_r − z, ż5 = ż_r − ż (eq. 19) and
//! σ5 = ż5 + k5 z5 (eq. 20):
//!
//! ```text
//! σ̇5 = z̈_r + g + A_z + k5 ż5 − (cos φ cos θ / m) U1 = f̄5 − V5,   V5 = cos φ cos θ U1 / m.
//! ```
//!
//! # What goes where
//! - Known part f̂5 = z̈_r + g + k5 ż5 + Â_z (feed-forward), with Â_z the nominal drag
//!   `drag_accel_coeff[2] · ż|ż|` (0 by default).
//! - Left to the STA: mass and thrust-factor errors, wind, unmodelled drag.
//!
//! # Input map
//! U1 = m V5 / max(cos φ cos θ, `min_tilt_cos`), bounded to [0, 4 b ω_max²]. The guard keeps U1
//! finite near 90° of tilt and when inverted; beyond it the law under-compensates the tilt, and
//! reports saturation so that the STA does not wind up.

use crate::{
    estimate::Estimate,
    laws::{bound_thrust, drag_accel, guarded_tilt_cos, Surface, ThrustCommand},
    params::{Limits, NominalParams},
    setpoint::AxisRef,
    sta::Saturation,
    Real,
};

/// The altitude surface σ5 and its known part f̂5, for slope `k` (1/s) and reference `z_ref`.
pub fn surface(p: &NominalParams, k: Real, est: &Estimate, z_ref: &AxisRef) -> Surface {
    let z5 = z_ref.pos - est.position.z;
    let z5_dot = z_ref.vel - est.velocity.z;
    Surface {
        sigma: z5_dot + k * z5,
        known: z_ref.acc
            + p.gravity
            + k * z5_dot
            + drag_accel(p.drag_accel_coeff[2], est.velocity.z),
    }
}

/// U1 = m V5 / max(cos φ cos θ, min_tilt_cos), bounded to [0, 4 b ω_max²], for the virtual
/// control `v5` (m/s²). The saturation flag is `High` also when the tilt guard was active (the
/// law could not give the vertical acceleration asked for).
pub fn thrust(p: &NominalParams, limits: &Limits, est: &Estimate, v5: Real) -> ThrustCommand {
    thrust_at_tilt(p, limits, super::tilt_cos(est), v5)
}

/// [`thrust`] with cos φ cos θ of the estimate (`tilt_cos`) already computed.
#[inline]
pub fn thrust_at_tilt(
    p: &NominalParams,
    limits: &Limits,
    tilt_cos: Real,
    v5: Real,
) -> ThrustCommand {
    let raw = tilt_cos;
    let c = super::guard_tilt_cos(raw, limits);
    let mut cmd = bound_thrust(p.mass * v5 / c, p.max_thrust());
    if cmd.saturation == Saturation::None && c > raw && v5 > 0.0 {
        cmd.saturation = Saturation::High;
    }
    cmd
}

/// The virtual control V5 (m/s²) for which [`thrust`] gives `u1` (N) in this state (before the
/// bounds): V5 = U1 · max(cos φ cos θ, min_tilt_cos) / m. For bumpless transfer.
pub fn v5_for_thrust(p: &NominalParams, limits: &Limits, est: &Estimate, u1: Real) -> Real {
    u1 * guarded_tilt_cos(est, limits) / p.mass
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_hover_on_reference_known_part_is_gravity_and_u1_is_weight() {
        let p = NominalParams::default();
        let l = Limits::default();
        let est = Estimate::default();
        let s = surface(&p, 2.0, &est, &AxisRef::hold(0.0));
        assert_eq!(s.sigma, 0.0);
        assert!((s.known - p.gravity).abs() < 1e-6);
        let u = thrust(&p, &l, &est, s.known);
        assert!((u.u1 - p.mass * p.gravity).abs() < 1e-4);
        assert_eq!(u.saturation, Saturation::None);
    }

    #[test]
    fn sliding_dynamics_match_the_model() {
        // σ̇5 computed by finite differences on the model equals f̄5 − V5 with f̄5 = f̂5 here.
        let p = NominalParams::default();
        let l = Limits::default();
        let k = 2.0;
        let mut est = Estimate::default();
        est.euler.x = 0.2;
        est.velocity.z = 0.5;
        est.position.z = 1.0;
        let r = AxisRef {
            pos: 2.0,
            vel: 0.1,
            acc: 0.3,
        };
        let s0 = surface(&p, k, &est, &r);
        let v5 = 7.0;
        let u1 = thrust(&p, &l, &est, v5).u1;
        let z_dd = u1 / p.mass * crate::math::cos(0.2) - p.gravity;
        let h = 1e-4;
        let mut est1 = est;
        est1.position.z += h * est.velocity.z;
        est1.velocity.z += h * z_dd;
        let r1 = AxisRef {
            pos: r.pos + h * r.vel,
            vel: r.vel + h * r.acc,
            acc: r.acc,
        };
        let s1 = surface(&p, k, &est1, &r1);
        let sigma_dot = (s1.sigma - s0.sigma) / h;
        assert!((sigma_dot - (s0.known - v5)).abs() < 1e-2);
    }

    #[test]
    fn tilt_guard_reports_saturation() {
        let p = NominalParams::default();
        let l = Limits::default();
        let mut est = Estimate::default();
        est.euler.y = 1.4;
        let u = thrust(&p, &l, &est, 1.0);
        assert_eq!(u.saturation, Saturation::High);
        assert!((u.u1 - p.mass / l.min_tilt_cos).abs() < 1e-4);
        assert!(
            (v5_for_thrust(&p, &l, &est, u.u1) - 1.0).abs() < 1e-5,
            "v5_for_thrust inverts thrust"
        );
    }
}
