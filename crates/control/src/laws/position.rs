//! Horizontal position (x, y) by block control, eq. (23)–(29), with the sigmoid STA.
//!
//! # Model
//! From eq. (7): ẍ = (U1/m) U_x − A_x and ÿ = (U1/m) U_y − A_y with the pseudo-controls
//!
//! ```text
//! U_x = Sφ Sψ + Cφ Sθ Cψ,     U_y = −Sφ Cψ + Cφ Sθ Sψ                       (28)
//! ```
//!
//! the horizontal components of the body thrust axis R(Θ) e3.
//!
//! # Surfaces and what goes where
//! z1 = x_r − x, ż1 = ẋ_r − ẋ, σ1 = ż1 + k1 z1, and
//!
//! ```text
//! σ̇1 = ẍ_r + A_x + k1 ż1 − (U1/m) U_x = f̄1 − V1,    V1 = +(U1/m) U_x
//! ```
//!
//! (y likewise with index 3). Known part f̂1 = ẍ_r + k1 ż1 + Â_x (reference acceleration from the
//! trajectory, the surface term, and the nominal drag `drag_accel_coeff · ẋ|ẋ|`, 0 by default);
//! left to the STA: wind, drag, attitude tracking lag, mass error.
//!
//! # Paper slips resolved here (pinned by `tests/paper_slips.rs`)
//! - Eq. (23)/(25) print ż1 = ẋ1r − ẋ2 and ż3 = ẋ3r − ẋ4: the derivative of z1 = x1r − x1 is
//!   ẋ1r − x2 (x2 = ẋ is the velocity, ẋ2 the acceleration).
//! - Eq. (25) prints ẍ1r in z̈3; it is ẍ3r (the y reference).
//! - Eq. (24)/(26) print V1 = −(U1/m) U_x and V3 = −(U1/m) U_y. From z̈1 = ẍ1r − (U1/m)U_x + A_x,
//!   σ̇1 = f̄1 − V1 requires V1 = +(U1/m) U_x: with the printed sign the loop would push away from
//!   the reference. They also print σ̇1 = z̈1 − f̈1 − V1 with a double dot; it is f̄1 − V1.
//! - Eq. (27) writes the integral term as sigm(σ_i) without ε; the same ε_i is used.
//! - Eq. (29), φ_d = asin(U_xd Sψ + U_yd Cψ), θ_d = asin((U_xd Cψ − U_yd Sψ)/Cφ_d), is not the
//!   inverse of (28) (its y signs are flipped: at ψ = 0 it gives φ_d = asin(+U_yd) where (28)
//!   needs Sφ = −U_yd). The exact inverse, derived below, is used.
//!
//! # The inversion of (28)
//! Multiply (28) by (Sψ, −Cψ) and by (Cψ, Sψ):
//!
//! ```text
//! U_x Sψ − U_y Cψ = Sφ (S²ψ + C²ψ) + CφSθ (CψSψ − SψCψ) = Sφ
//! U_x Cψ + U_y Sψ = Sφ (SψCψ − CψSψ) + CφSθ (C²ψ + S²ψ) = Cφ Sθ
//! ```
//!
//! so φ_d = asin(U_xd Sψ − U_yd Cψ) and θ_d = asin((U_xd Cψ + U_yd Sψ) / Cφ_d), valid at every
//! heading ψ for φ_d, θ_d ∈ (−π/2, π/2).
//!
//! # Pseudo-controls, tilt limit and U1 ≈ 0
//! U_xd = m V1 / U1 and U_yd = m V3 / U1, with U1 the thrust of the vertical law this step, floored
//! at [`U1_FLOOR_FRACTION`] · m g so that a near-zero thrust does not ask for a huge tilt.
//! |(U_xd, U_yd)| = sin(total tilt) (R(Θ) e3 is a unit vector), so the tilt limit is applied by
//! scaling (U_xd, U_yd) to a norm ≤ sin(`tilt_max_rad`) before inverting. This keeps the
//! direction of the horizontal acceleration (PX4's `ControlMath::limitTilt`) and guarantees
//! |φ_d|, |θ_d| ≤ tilt of the thrust axis ≤ `tilt_max_rad`, and that both asin arguments lie in
//! [−1, 1] (|U_xd Cψ + U_yd Sψ|² ≤ 1 − S²φ_d = C²φ_d). `math::asin_clamped` covers rounding.
//! When scaling or the floor is active, the channels report saturation in the direction of their
//! V, and their STA integrals stop winding.

use crate::{
    estimate::Estimate,
    laws::{clamp, drag_accel, Surface},
    math::{self, Trig},
    params::{Limits, NominalParams},
    setpoint::AxisRef,
    sta::Saturation,
    Real, Vec3,
};

/// U1 below this fraction of the nominal weight m g is raised to it in U_xd = m V1 / U1, so that
/// a near-zero thrust does not command a huge tilt (documented choice: 0.1).
pub const U1_FLOOR_FRACTION: Real = 0.1;

/// Largest tilt limit honoured, rad (85°): `tilt_max_rad` above it is treated as 85°, which keeps
/// the inversion away from the singularity Cφ_d = 0.
pub const TILT_LIMIT_CAP_RAD: Real = 85.0 * math::PI / 180.0;

/// The x and y surfaces [σ1, σ3] and their known parts, for slopes `k` = [k1, k3] (1/s).
pub fn surfaces(
    p: &NominalParams,
    k: [Real; 2],
    est: &Estimate,
    x: &AxisRef,
    y: &AxisRef,
) -> [Surface; 2] {
    let axis = |r: &AxisRef, pos: Real, vel: Real, k: Real, drag: Real| {
        let z = r.pos - pos;
        let z_dot = r.vel - vel;
        Surface {
            sigma: z_dot + k * z,
            known: r.acc + k * z_dot + drag_accel(drag, vel),
        }
    };
    [
        axis(
            x,
            est.position.x,
            est.velocity.x,
            k[0],
            p.drag_accel_coeff[0],
        ),
        axis(
            y,
            est.position.y,
            est.velocity.y,
            k[1],
            p.drag_accel_coeff[1],
        ),
    ]
}

/// Eq. (28): the pseudo-controls (U_x, U_y) of attitude (φ, θ, ψ), rad.
#[inline]
pub fn forward(roll: Real, pitch: Real, yaw: Real) -> (Real, Real) {
    let axis = Trig::of(&Vec3::new(roll, pitch, yaw)).thrust_axis();
    (axis.x, axis.y)
}

/// The exact inverse of eq. (28) at heading `yaw` (module docs): (φ_d, θ_d), rad, with
/// φ_d = asin(U_xd Sψ − U_yd Cψ), θ_d = asin((U_xd Cψ + U_yd Sψ)/Cφ_d). Never NaN for finite
/// inputs (asin arguments clamped).
#[inline]
pub fn invert(uxd: Real, uyd: Real, yaw: Real) -> (Real, Real) {
    invert_at(uxd, uyd, math::sin(yaw), math::cos(yaw))
}

/// [`invert`] with the heading's sine `sp` and cosine `cp` already computed.
#[inline]
pub fn invert_at(uxd: Real, uyd: Real, sp: Real, cp: Real) -> (Real, Real) {
    let s_roll = clamp(uxd * sp - uyd * cp, -1.0, 1.0);
    let roll = math::asin_clamped(s_roll);
    // cos φ_d = √(1 − sin² φ_d) for φ_d ∈ [−π/2, π/2] (cheaper than cos(asin(·))).
    let c_roll = math::sqrt(1.0 - s_roll * s_roll).max(Real::EPSILON);
    let pitch = math::asin_clamped((uxd * cp + uyd * sp) / c_roll);
    (roll, pitch)
}

/// Eq. (29) **as printed** in the paper. It is *not* the inverse of eq. (28) (module docs); it is
/// kept only so that `tests/paper_slips.rs` can pin the slip. Do not use it to fly.
pub fn printed_eq29(uxd: Real, uyd: Real, yaw: Real) -> (Real, Real) {
    let (sp, cp) = (math::sin(yaw), math::cos(yaw));
    let roll = math::asin_clamped(uxd * sp + uyd * cp);
    let c_roll = math::cos(roll).max(Real::EPSILON);
    let pitch = math::asin_clamped((uxd * cp - uyd * sp) / c_roll);
    (roll, pitch)
}

/// Roll and pitch references produced by the position law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TiltCommand {
    /// φ_d, rad, |φ_d| ≤ tilt limit.
    pub roll: Real,
    /// θ_d, rad, |θ_d| ≤ tilt limit.
    pub pitch: Real,
    /// (U_xd, U_yd) after the tilt limit (dimensionless, norm ≤ sin(tilt limit)).
    pub pseudo: (Real, Real),
    /// Saturation of the x and y channels (tilt limit or thrust floor active).
    pub saturation: [Saturation; 2],
}

/// The thrust used to divide by in U_xd = m V1 / U1: `u1` floored at [`U1_FLOOR_FRACTION`] m g.
#[inline]
pub fn effective_thrust(p: &NominalParams, u1: Real) -> Real {
    let floor = (U1_FLOOR_FRACTION * p.mass * p.gravity).max(Real::EPSILON);
    u1.max(floor)
}

/// The tilt limit actually applied, rad: `limits.tilt_max_rad` within [0, 85°].
#[inline]
pub fn tilt_limit(limits: &Limits) -> Real {
    clamp(limits.tilt_max_rad, 0.0, TILT_LIMIT_CAP_RAD)
}

/// The tilt limit applied while landing, rad: `limits.land_tilt_max_rad`, at most
/// [`tilt_limit`].
#[inline]
pub fn land_tilt_limit(limits: &Limits) -> Real {
    clamp(limits.land_tilt_max_rad, 0.0, tilt_limit(limits))
}

/// From the virtual controls `v` = [V1, V3] (m/s²) and this step's thrust `u1` (N) to the
/// desired roll and pitch at heading `yaw` (rad), within the tilt limit (module docs).
pub fn desired_attitude(
    p: &NominalParams,
    limits: &Limits,
    v: [Real; 2],
    u1: Real,
    yaw: Real,
) -> TiltCommand {
    desired_attitude_at(
        p,
        &TiltLimit::of(limits),
        v,
        u1,
        math::sin(yaw),
        math::cos(yaw),
    )
}

/// The tilt limit of [`tilt_limit`] with its sine, computed once per configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TiltLimit {
    /// The tilt limit applied, rad.
    pub limit: Real,
    /// Its sine: the largest norm of (U_xd, U_yd).
    pub sin_limit: Real,
}

impl TiltLimit {
    /// No tilt: limit and sine 0 (a stack not configured yet).
    pub const NONE: TiltLimit = TiltLimit {
        limit: 0.0,
        sin_limit: 0.0,
    };

    /// The tilt limit of `limits` ([`tilt_limit`]) and its sine.
    pub fn of(limits: &Limits) -> Self {
        Self::at(tilt_limit(limits))
    }

    /// The landing descent's tilt limit ([`land_tilt_limit`]) and its sine.
    pub fn landing(limits: &Limits) -> Self {
        Self::at(land_tilt_limit(limits))
    }

    fn at(limit: Real) -> Self {
        Self {
            limit,
            sin_limit: math::sin(limit),
        }
    }
}

/// [`desired_attitude`] with the tilt limit and the heading's sine `sp` and cosine `cp` already
/// computed.
pub fn desired_attitude_at(
    p: &NominalParams,
    tilt: &TiltLimit,
    v: [Real; 2],
    u1: Real,
    sp: Real,
    cp: Real,
) -> TiltCommand {
    let u1_eff = effective_thrust(p, u1);
    let floored = u1.is_nan() || u1 < u1_eff;
    let mut ux = p.mass * v[0] / u1_eff;
    let mut uy = p.mass * v[1] / u1_eff;
    if !ux.is_finite() || !uy.is_finite() {
        ux = 0.0;
        uy = 0.0;
    }
    let (limit, s_max) = (tilt.limit, tilt.sin_limit);
    let norm = math::sqrt(ux * ux + uy * uy);
    let scaled = norm > s_max;
    if scaled {
        let f = s_max / norm;
        ux *= f;
        uy *= f;
    }
    let (roll, pitch) = invert_at(ux, uy, sp, cp);
    let flag = |vi: Real| {
        if (scaled || floored) && vi > 0.0 {
            Saturation::High
        } else if (scaled || floored) && vi < 0.0 {
            Saturation::Low
        } else {
            Saturation::None
        }
    };
    TiltCommand {
        roll: clamp(roll, -limit, limit),
        pitch: clamp(pitch, -limit, limit),
        pseudo: (ux, uy),
        saturation: [flag(v[0]), flag(v[1])],
    }
}

/// The virtual controls [V1, V3] (m/s²) for which [`desired_attitude`] gives (`roll`, `pitch`)
/// at heading `yaw` with thrust `u1` (when within the tilt limit): V = (U1_eff/m) · (28).
/// For bumpless transfer.
pub fn accel_for_attitude(
    p: &NominalParams,
    roll: Real,
    pitch: Real,
    yaw: Real,
    u1: Real,
) -> [Real; 2] {
    let (ux, uy) = forward(roll, pitch, yaw);
    let g = effective_thrust(p, u1) / p.mass;
    [g * ux, g * uy]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_and_on_reference_gives_level_attitude() {
        let p = NominalParams::default();
        let l = Limits::default();
        let est = Estimate::default();
        let s = surfaces(
            &p,
            [1.5, 1.5],
            &est,
            &AxisRef::hold(0.0),
            &AxisRef::hold(0.0),
        );
        assert_eq!(s[0].sigma, 0.0);
        assert_eq!(s[1].known, 0.0);
        let t = desired_attitude(&p, &l, [0.0, 0.0], p.mass * p.gravity, 0.7);
        assert_eq!((t.roll, t.pitch), (0.0, 0.0));
        assert_eq!(t.saturation, [Saturation::None; 2]);
    }

    #[test]
    fn forward_acceleration_at_heading_zero_pitches_nose_down() {
        // conventions.md: positive pitch tilts thrust toward +x; positive roll toward −y (ψ = 0).
        let p = NominalParams::default();
        let l = Limits::default();
        let w = p.mass * p.gravity;
        let t = desired_attitude(&p, &l, [1.0, 0.0], w, 0.0);
        assert!(t.pitch > 0.0 && t.roll.abs() < 1e-6);
        let t = desired_attitude(&p, &l, [0.0, 1.0], w, 0.0);
        assert!(t.roll < 0.0 && t.pitch.abs() < 1e-6);
    }

    #[test]
    fn tilt_limit_keeps_direction_and_flags_saturation() {
        let p = NominalParams::default();
        let l = Limits::default();
        let w = p.mass * p.gravity;
        let t = desired_attitude(&p, &l, [30.0, -40.0], w, 0.3);
        let (ux, uy) = t.pseudo;
        assert!((math::sqrt(ux * ux + uy * uy) - math::sin(l.tilt_max_rad)).abs() < 1e-5);
        assert!((ux / uy - 30.0 / -40.0).abs() < 1e-4);
        assert_eq!(t.saturation, [Saturation::High, Saturation::Low]);
        assert!(t.roll.abs() <= l.tilt_max_rad && t.pitch.abs() <= l.tilt_max_rad);
    }

    #[test]
    fn near_zero_thrust_is_floored_and_flagged() {
        let p = NominalParams::default();
        let l = Limits::default();
        let t = desired_attitude(&p, &l, [0.5, 0.0], 0.0, 0.0);
        let expected_ux = 0.5 / (U1_FLOOR_FRACTION * p.gravity);
        assert!((t.pseudo.0 - expected_ux).abs() < 1e-4);
        assert_eq!(t.saturation[0], Saturation::High);
        let t = desired_attitude(&p, &l, [Real::NAN, 1.0], 12.0, 0.0);
        assert_eq!((t.roll, t.pitch), (0.0, 0.0));
    }

    #[test]
    fn accel_for_attitude_inverts_desired_attitude() {
        let p = NominalParams::default();
        let l = Limits::default();
        let v = accel_for_attitude(&p, 0.2, -0.3, 2.0, 13.0);
        let t = desired_attitude(&p, &l, v, 13.0, 2.0);
        assert!((t.roll - 0.2).abs() < 1e-5 && (t.pitch + 0.3).abs() < 1e-5);
    }
}
