//! Scalar math for `no_std`: thin wrappers over `libm` for the selected [`Real`].
//!
//! `core` has no `sqrt`, `sin`, `tanh`, ... for floats; these functions route to `libm`, which
//! is what runs on the microcontroller too, so host and target compute the same thing.

use crate::{Real, Vec3};

type L = libm::Libm<Real>;

/// π for [`Real`].
#[cfg(not(feature = "f32"))]
pub const PI: Real = core::f64::consts::PI;
/// π for [`Real`].
#[cfg(feature = "f32")]
pub const PI: Real = core::f32::consts::PI;

/// Square root.
///
/// On an ARM core with a single-precision FPU (Cortex-M4F/M7, the `f32` build) this is one
/// `VSQRT.F32`: `libm` 0.2 has no ARM hardware path and computes `sqrtf` in software, hundreds
/// of instructions. Both are IEEE 754 correctly rounded, so the result is the same bit for bit
/// as `libm`'s (and as the host's `sqrtss`).
#[inline]
pub fn sqrt(x: Real) -> Real {
    #[cfg(all(feature = "f32", target_arch = "arm", target_abi = "eabihf"))]
    {
        let r: u32;
        // SAFETY: s0 is saved and restored around its use; VSQRT.F32 touches no memory and no
        // flags. (Rust's `sreg` operand class needs the `vfp2` feature, which the single-precision
        // FPU of thumbv7em-none-eabihf does not declare, so the value travels in a core register.)
        unsafe {
            core::arch::asm!(
                "vpush {{s0}}",
                "vmov s0, {x}",
                "vsqrt.f32 s0, s0",
                "vmov {r}, s0",
                "vpop {{s0}}",
                x = in(reg) x.to_bits(),
                r = lateout(reg) r,
                options(pure, readonly, preserves_flags)
            );
        }
        f32::from_bits(r)
    }
    #[cfg(not(all(feature = "f32", target_arch = "arm", target_abi = "eabihf")))]
    {
        L::sqrt(x)
    }
}
/// Sine.
#[inline]
pub fn sin(x: Real) -> Real {
    L::sin(x)
}
/// Cosine.
#[inline]
pub fn cos(x: Real) -> Real {
    L::cos(x)
}
/// Sine and cosine of `x` with one argument reduction (`libm::sincos`, whose results are those
/// of [`sin`] and [`cos`] bit for bit: the same reduction and kernels).
#[inline]
pub fn sin_cos(x: Real) -> (Real, Real) {
    L::sincos(x)
}
/// Hyperbolic tangent.
#[inline]
pub fn tanh(x: Real) -> Real {
    L::tanh(x)
}
/// Arc sine; the argument is clamped to [−1, 1] first, so it never returns NaN for a finite input.
#[inline]
pub fn asin_clamped(x: Real) -> Real {
    L::asin(x.clamp(-1.0, 1.0))
}
/// Tangent.
#[inline]
pub fn tan(x: Real) -> Real {
    L::tan(x)
}
/// Two-argument arc tangent.
#[inline]
pub fn atan2(y: Real, x: Real) -> Real {
    L::atan2(y, x)
}
/// Absolute value.
#[inline]
pub fn abs(x: Real) -> Real {
    L::fabs(x)
}
/// `sign(x)` as used by the super-twisting algorithm: −1, 0 or +1 (0 at exactly 0).
#[inline]
pub fn sign(x: Real) -> Real {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
/// Wraps an angle to [−π, π): the one angle wrap of the project (the sim crate's frames use it
/// too).
#[inline]
pub fn wrap_pi(a: Real) -> Real {
    let two_pi = 2.0 * PI;
    let x = a + PI;
    // fmod(x, 2π) is x itself for |x| < 2π (the usual case: an angle difference): skip the
    // library call, which is exact and therefore gives the same bits.
    let mut w = if x > -two_pi && x < two_pi {
        x
    } else {
        L::fmod(x, two_pi)
    };
    if w < 0.0 {
        w += two_pi;
    }
    w - PI
}

/// Whether `dt` is a usable time step, s: positive and finite. The one check every part of the
/// controller applies before integrating.
#[inline]
pub fn valid_dt(dt: Real) -> bool {
    dt.is_finite() && dt > 0.0
}

/// All three components finite.
#[inline]
pub fn vec_finite(v: &Vec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// Sines and cosines of Euler angles (φ, θ, ψ), taken once and shared by the laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    /// sin φ.
    pub sf: Real,
    /// cos φ.
    pub cf: Real,
    /// sin θ.
    pub st: Real,
    /// cos θ.
    pub ct: Real,
    /// sin ψ.
    pub sp: Real,
    /// cos ψ.
    pub cp: Real,
}

impl Trig {
    /// The sines and cosines of `euler` = (φ, θ, ψ), rad.
    #[inline]
    pub fn of(euler: &Vec3) -> Self {
        let (sf, cf) = sin_cos(euler.x);
        let (st, ct) = sin_cos(euler.y);
        let (sp, cp) = sin_cos(euler.z);
        Self {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        }
    }

    /// The body thrust axis in the world frame, R(Θ) e₃ of eq. (1)/(28):
    /// (Sφ Sψ + Cφ Sθ Cψ, −Sφ Cψ + Cφ Sθ Sψ, Cφ Cθ). Its x and y are the pseudo-controls
    /// U_x, U_y of eq. (28). The one place this rotation is written.
    #[inline]
    pub fn thrust_axis(&self) -> Vec3 {
        Vec3::new(
            self.sf * self.sp + self.cf * self.st * self.cp,
            -self.sf * self.cp + self.cf * self.st * self.sp,
            self.cf * self.ct,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_pi_maps_into_range() {
        for k in -5..=5 {
            let a = 0.3 + (k as Real) * 2.0 * PI;
            assert!((wrap_pi(a) - 0.3).abs() < 1e-5);
        }
        assert!((wrap_pi(PI + 0.1) - (-PI + 0.1)).abs() < 1e-5);
    }

    #[test]
    fn sin_cos_and_wrap_pi_give_the_library_bits() {
        let two_pi = 2.0 * PI;
        for i in -4000..4000 {
            let x = i as Real * 0.00731 + 1e-9 * i as Real;
            let (s, c) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits())
            );
            let mut w = L::fmod(x + PI, two_pi);
            if w < 0.0 {
                w += two_pi;
            }
            assert_eq!(wrap_pi(x).to_bits(), (w - PI).to_bits(), "x = {x}");
        }
    }

    #[test]
    fn asin_never_nan() {
        assert_eq!(asin_clamped(2.0), PI / 2.0);
        assert_eq!(asin_clamped(-7.0), -PI / 2.0);
    }
}
