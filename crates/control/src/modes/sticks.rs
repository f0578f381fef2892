//! What the pilot's sticks command in the modes that read them: roll/pitch angles (manual,
//! altitude) and a yaw rate (manual, altitude, GPS fixed).

use super::Previous;
use crate::{
    estimate::{Estimate, Sticks},
    math,
    params::Limits,
    setpoint::AxisRef,
    trajectory::{RefState3, Shaper},
    Real, Vec3,
};

/// Time constant of the yaw-stick shaper, s. Documented choice: 0.05 s (yaw rate reached in about
/// 0.3 s, a double pole at −10 rad/s, well inside the yaw loop k = 3 plus STA).
pub const YAW_SHAPER_TAU_S: Real = 0.05;
/// Yaw acceleration bound of the yaw-stick shaper, as a multiple of
/// [`Limits::yaw_rate_max_rads`] per second. Documented choice: 4 (full rate in ≈ 0.25 s).
pub const YAW_ACCEL_PER_RATE: Real = 4.0;
/// Rate at which manual and altitude modes move the roll/pitch references from the previous
/// attitude reference to the stick's angle after an entry, rad/s. Documented choice: 2 rad/s
/// (a 10° difference is closed in 90 ms). Once reached, the references follow the sticks.
pub const TILT_ENTRY_SLEW_RADS: Real = 2.0;

/// Roll/pitch references from the sticks (manual and altitude modes).
///
/// The stick vector (roll, pitch) is clamped to the unit disc, so the combined tilt reference
/// never exceeds [`Limits::tilt_max_rad`] on either axis and √(φ_r² + θ_r²) ≤ tilt_max. After an
/// entry the references start at the previous attitude references and move to the stick's at
/// [`TILT_ENTRY_SLEW_RADS`]; once there, they follow the sticks directly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StickAttitude {
    roll: Real,
    pitch: Real,
    blending: bool,
}

impl StickAttitude {
    /// Level references, not blending.
    pub const fn new() -> Self {
        Self {
            roll: 0.0,
            pitch: 0.0,
            blending: false,
        }
    }

    /// Entry: start from the previous attitude references (or the measured attitude).
    pub fn activate(&mut self, est: &Estimate, previous: Option<&Previous>) {
        let (r, p) = match previous {
            Some(prev) if prev.euler_ref.x.is_finite() && prev.euler_ref.y.is_finite() => {
                (prev.euler_ref.x, prev.euler_ref.y)
            }
            _ => (est.euler.x, est.euler.y),
        };
        self.roll = r;
        self.pitch = p;
        self.blending = previous.is_some();
    }

    /// The stick's targets (φ_r, θ_r), rad.
    pub fn targets(sticks: &Sticks, limits: &Limits) -> (Real, Real) {
        let (mut r, mut p) = (sticks.roll, sticks.pitch);
        let n = math::sqrt(r * r + p * p);
        if n > 1.0 {
            r /= n;
            p /= n;
        }
        let tilt = limits.tilt_max_rad.max(0.0);
        (r * tilt, p * tilt)
    }

    /// One update: (φ_r, θ_r), rad.
    pub fn update(&mut self, sticks: &Sticks, limits: &Limits, dt: Real) -> (Real, Real) {
        let (tr, tp) = Self::targets(sticks, limits);
        if self.blending {
            let step = TILT_ENTRY_SLEW_RADS * dt;
            self.roll += (tr - self.roll).clamp(-step, step);
            self.pitch += (tp - self.pitch).clamp(-step, step);
            if self.roll == tr && self.pitch == tp {
                self.blending = false;
            }
        } else {
            self.roll = tr;
            self.pitch = tp;
        }
        (self.roll, self.pitch)
    }
}

/// Heading from the yaw stick (manual, altitude, GPS fixed): the stick commands a yaw rate up to
/// [`Limits::yaw_rate_max_rads`] (stick right = clockwise = negative ψ̇); a [`Shaper`] turns it
/// into a C² yaw reference, so the heading holds where the turn stops when the stick is released.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawStick {
    shaper: Shaper,
}

impl Default for YawStick {
    fn default() -> Self {
        Self::new()
    }
}

impl YawStick {
    /// Heading 0, at rest.
    pub const fn new() -> Self {
        Self {
            shaper: Shaper::new(RefState3::ORIGIN),
        }
    }

    /// Entry: start from `yaw`.
    pub fn activate(&mut self, yaw: AxisRef) {
        self.shaper = Shaper::new(RefState3 {
            pos: Vec3::new(yaw.pos, 0.0, 0.0),
            vel: Vec3::new(yaw.vel, 0.0, 0.0),
            acc: Vec3::new(yaw.acc, 0.0, 0.0),
        });
    }

    /// One update; returns ψ_r (wrapped to (−π, π]) with rate and acceleration.
    pub fn update(&mut self, sticks: &Sticks, limits: &Limits, dt: Real) -> AxisRef {
        let rate_max = limits.yaw_rate_max_rads.max(0.0);
        let cmd = -sticks.yaw * rate_max;
        let s = self.shaper.step(
            Vec3::new(cmd, 0.0, 0.0),
            YAW_SHAPER_TAU_S,
            YAW_ACCEL_PER_RATE * rate_max,
            dt,
        );
        let pos = math::wrap_pi(s.pos.x);
        self.shaper.state.pos.x = pos;
        AxisRef {
            pos,
            vel: s.vel.x,
            acc: s.acc.x,
        }
    }
}
