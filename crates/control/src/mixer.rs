//! The mixer: U1..U4 → rotor-speed commands, the inverse of eq. (5), within [ω_min, ω_max].
//!
//! # Eq. (5) with `docs/conventions.md`'s rotor layout
//! F_i = b ω_i², U1 = ΣF_i, U2 = d(F4 − F2), U3 = d(F3 − F1), U4 = c(−ω1² + ω2² − ω3² + ω4²).
//! The paper prints U4 = c Σ(−1)^i F_i, which is off in units (c is N m s²/rad², F_i is N);
//! the intended reading is c ω_i² = (c/b) F_i (pinned by the `u4_has_units_of_torque` test).
//!
//! With κ = c/b (m), every rotor force is a thrust share plus a roll/pitch part plus a yaw part:
//!
//! ```text
//! F1 = T − a − w,   F2 = T − e + w,   F3 = T + a − w,   F4 = T + e + w,
//! T = U1/4,   a = U3/(2d),   e = U2/(2d),   w = U4/(4κ).
//! ```
//!
//! # Saturation priority: thrust, then roll/pitch, then yaw
//! The limits are F_min = b ω_min², F_max = b ω_max². The algorithm (closed form, in force space,
//! in the spirit of PX4's `ControlAllocationSequentialDesaturation` with airmode off):
//! 1. **Thrust** T is clamped to [F_min, F_max]. It is never changed otherwise: thrust is kept
//!    whenever 4 F_min ≤ U1 ≤ 4 F_max.
//! 2. **Roll/pitch** (a, e) are scaled by the largest common factor s ∈ [0, 1] for which *some*
//!    yaw part w between 0 and the commanded w keeps all four rotors within [F_min, F_max]. The
//!    rotor constraints are linear in (s, w), so s is the minimum of eight ratios (each pair of a
//!    lower and an upper bound on w). The torque *direction* (U2 : U3) is kept; s < 1 only when
//!    the roll/pitch demand cannot be met even with the help of the commanded yaw.
//! 3. **Yaw** w is the value closest to its command within the interval that keeps all rotors
//!    within limits given T, a, e, intersected with [min(0, w_cmd), max(0, w_cmd)]: yaw is
//!    reduced toward 0 first, and the mixer never produces a yaw torque of the wrong sign or
//!    larger than commanded.
//!
//! Every rotor-speed set inside [ω_min, ω_max]⁴ is reproduced exactly (round trip), since its U
//! is feasible with s = 1 and w = w_cmd.
//!
//! A consequence, by design: near zero or full collective thrust there is little roll/pitch
//! authority (the thrust is not raised or lowered to make room, as PX4 does with airmode off
//! for low thrust). The laws bound U1 to [0, 4 F_max], and in flight U1 stays near m g.
//!
//! # Saturation report
//! Each of U1..U4 is flagged [`Saturation::High`] when the achieved value is below the command
//! (the command pushed past an upper limit) and [`Saturation::Low`] when above, decided by the
//! branches of the algorithm, ignoring overshoots within 64 ε F_max (rounding of a command that
//! sits exactly on a limit). The stack feeds the flags to the STA
//! anti-windup of the channel that commanded that U (U1 → z, U2 → φ, U3 → θ, U4 → ψ).

use crate::{params::NominalParams, sta::Saturation, Real};

/// The mixer for one set of nominal parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mixer {
    /// Thrust factor b, N s²/rad².
    b: Real,
    /// Arm length d, m.
    d: Real,
    /// Lowest rotor force b ω_min², N.
    f_min: Real,
    /// Highest rotor force b ω_max², N.
    f_max: Real,
    /// κ = c/b, m.
    kappa: Real,
    /// 1/b, rad² /(N s²).
    inv_b: Real,
    /// 1/(2d), 1/m.
    inv_2d: Real,
    /// 1/(4κ), 1/m.
    inv_4kappa: Real,
}

/// What the mixer gives back.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MixerOutput {
    /// Rotor-speed commands ω_1..ω_4, rad/s, within [ω_min, ω_max].
    pub rotor_speed: [Real; 4],
    /// U1..U4 (N, N m, N m, N m) that these rotor speeds give by eq. (5).
    pub u: [Real; 4],
    /// Saturation of U1..U4 (module docs).
    pub saturation: [Saturation; 4],
}

impl MixerOutput {
    /// Whether any channel was saturated.
    pub fn saturated(&self) -> bool {
        self.saturation.iter().any(|s| *s != Saturation::None)
    }
}

impl Mixer {
    /// The mixer of these nominal parameters (b, d, c, ω_min, ω_max).
    pub const fn new(p: &NominalParams) -> Self {
        let w_min = p.omega_min.max(0.0);
        let w_max = p.omega_max.max(w_min);
        let kappa = p.torque_coeff / p.thrust_coeff;
        Self {
            b: p.thrust_coeff,
            d: p.arm_length,
            f_min: p.thrust_coeff * w_min * w_min,
            f_max: p.thrust_coeff * w_max * w_max,
            kappa,
            inv_b: 1.0 / p.thrust_coeff,
            inv_2d: 0.5 / p.arm_length,
            inv_4kappa: 0.25 / kappa,
        }
    }

    /// Eq. (5): U1..U4 (N, N m, N m, N m) of rotor speeds `omega` (rad/s).
    pub fn forward(&self, omega: &[Real; 4]) -> [Real; 4] {
        let w2 = omega.map(|w| w * w);
        self.forces_to_u(&w2.map(|x| self.b * x))
    }

    /// Eq. (5) in force space: U1..U4 of rotor forces `f` (N).
    pub fn forces_to_u(&self, f: &[Real; 4]) -> [Real; 4] {
        let kappa = self.kappa;
        [
            f[0] + f[1] + f[2] + f[3],
            self.d * (f[3] - f[1]),
            self.d * (f[2] - f[0]),
            kappa * (-f[0] + f[1] - f[2] + f[3]),
        ]
    }

    /// The exact inverse of eq. (5) without limits: rotor forces (N) for U1..U4.
    pub fn u_to_forces(&self, u: &[Real; 4]) -> [Real; 4] {
        let (t, a, e, w) = self.split(u);
        [t - a - w, t - e + w, t + a - w, t + e + w]
    }

    fn split(&self, u: &[Real; 4]) -> (Real, Real, Real, Real) {
        (
            0.25 * u[0],
            u[2] * self.inv_2d,
            u[1] * self.inv_2d,
            u[3] * self.inv_4kappa,
        )
    }

    /// Rotor-speed commands for the desired U1..U4 `u` (N, N m, N m, N m), with the priority of
    /// the module docs. Non-finite inputs are treated as 0 (so a NaN U1 gives
    /// 4 F_min, flagged `Low`).
    pub fn mix(&self, u: [Real; 4]) -> MixerOutput {
        let u = u.map(|x| if x.is_finite() { x } else { 0.0 });
        let (t_cmd, a_cmd, e_cmd, w_cmd) = self.split(&u);

        // Fast path: every rotor within limits, nothing to desaturate.
        let f = [
            t_cmd - a_cmd - w_cmd,
            t_cmd - e_cmd + w_cmd,
            t_cmd + a_cmd - w_cmd,
            t_cmd + e_cmd + w_cmd,
        ];
        if f.iter().all(|fi| *fi >= self.f_min && *fi <= self.f_max) {
            return MixerOutput {
                rotor_speed: f.map(|fi| crate::math::sqrt(fi * self.inv_b)),
                u,
                saturation: [Saturation::None; 4],
            };
        }
        let mut sat = [Saturation::None; 4];

        // 1. Thrust.
        // Flags ignore overshoots within `tol` (rounding of a command that sits on a limit).
        let tol = 64.0 * Real::EPSILON * self.f_max;
        let t = t_cmd.max(self.f_min).min(self.f_max);
        if t_cmd > self.f_max + tol {
            sat[0] = Saturation::High;
        } else if t_cmd < self.f_min - tol {
            sat[0] = Saturation::Low;
        }

        // 2. Roll/pitch: the largest common scale s ≤ 1 for which some yaw part w between 0
        //    and the command keeps every rotor within limits (module docs).
        let (big_a, big_e) = (a_cmd.abs(), e_cmd.abs());
        let (w_lo0, w_hi0) = (w_cmd.min(0.0), w_cmd.max(0.0));
        let (lo, hi) = (self.f_min, self.f_max);
        let mut s: Real = 1.0;
        let mut limit = |coef: Real, rhs: Real| {
            // Divide only when the constraint binds (coef · 1 > rhs): the unsaturated case has
            // no division.
            if coef > rhs && coef > 0.0 {
                s = s.min(rhs.max(0.0) / coef);
            }
        };
        limit(2.0 * big_a, hi - lo);
        limit(2.0 * big_e, hi - lo);
        limit(big_a + big_e, 2.0 * (hi - t));
        limit(big_a + big_e, 2.0 * (t - lo));
        limit(big_a, w_hi0 + hi - t);
        limit(big_e, w_hi0 + t - lo);
        limit(big_a, t - lo - w_lo0);
        limit(big_e, hi - t - w_lo0);
        if (1.0 - s) * big_a.max(big_e) > tol {
            sat[1] = direction(u[1]);
            sat[2] = direction(u[2]);
        }
        let (a, e) = (a_cmd * s, e_cmd * s);

        // 3. Yaw: the value closest to the command that keeps every rotor within limits.
        let base = [t - a, t - e, t + a, t + e];
        let w_hi = (base[0] - lo)
            .min(base[2] - lo)
            .min(hi - base[1])
            .min(hi - base[3])
            .min(w_hi0);
        let w_lo = (base[0] - hi)
            .max(base[2] - hi)
            .max(lo - base[1])
            .max(lo - base[3])
            .max(w_lo0);
        let w = w_cmd.max(w_lo).min(w_hi);
        if w_cmd > w + tol {
            sat[3] = Saturation::High;
        } else if w_cmd < w - tol {
            sat[3] = Saturation::Low;
        }

        let f = [base[0] - w, base[1] + w, base[2] - w, base[3] + w]
            .map(|fi| fi.max(self.f_min).min(self.f_max));
        let rotor_speed = f.map(|fi| crate::math::sqrt(fi * self.inv_b));
        MixerOutput {
            rotor_speed,
            u: self.forces_to_u(&f),
            saturation: sat,
        }
    }
}

fn direction(x: Real) -> Saturation {
    if x > 0.0 {
        Saturation::High
    } else if x < 0.0 {
        Saturation::Low
    } else {
        Saturation::None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u4_has_units_of_torque() {
        // Rotors 2 and 4 (clockwise) 10 rad/s faster than 1 and 3: U4 = c (ω2² + ω4² − ω1² − ω3²),
        // N m of the size of c ω², not c F (which would be ~1e5 times smaller).
        let p = NominalParams::default();
        let m = Mixer::new(&p);
        let u = m.forward(&[570.0, 580.0, 570.0, 580.0]);
        let expected = p.torque_coeff * 2.0 * (580.0 * 580.0 - 570.0 * 570.0);
        assert!((u[3] - expected).abs() < 1e-4 * expected.abs());
        assert!(u[3] > 1e-3, "U4 = {} N m", u[3]);
    }

    #[test]
    fn hover_gives_equal_rotor_speeds() {
        let p = NominalParams::default();
        let out = Mixer::new(&p).mix([p.mass * p.gravity, 0.0, 0.0, 0.0]);
        for w in out.rotor_speed {
            assert!((w - p.hover_omega()).abs() < 1e-3);
        }
        assert!(!out.saturated());
    }

    #[test]
    fn non_finite_input_gives_finite_speeds() {
        let p = NominalParams::default();
        let out = Mixer::new(&p).mix([Real::NAN, Real::INFINITY, 0.0, Real::NAN]);
        for w in out.rotor_speed {
            assert!(w.is_finite() && w >= p.omega_min - 1e-3);
        }
    }
}
