//! Landing: the land detector and the leash that keeps a descending reference near the vehicle.

use crate::{estimate::Estimate, math, trajectory::Shaper, Real};

/// Land detection: the vehicle is landed when, for [`LAND_DETECT_S`], its altitude reference is
/// more than [`LAND_REF_BELOW_M`] below it (it is asked to descend and does not), its vertical
/// speed is below [`LAND_VZ_MAX_MPS`] and its horizontal speed below [`LAND_VXY_MAX_MPS`], and,
/// if the ground height is known, it is within [`LAND_NEAR_GROUND_M`] of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LandDetector {
    timer_s: Real,
}

/// How long the landed conditions must hold, s (documented choice: 1 s; PX4 uses about 1–2 s).
pub const LAND_DETECT_S: Real = 1.0;
/// The altitude reference is below the vehicle by more than this, m.
pub const LAND_REF_BELOW_M: Real = 0.2;
/// Vertical speed below this, m/s.
pub const LAND_VZ_MAX_MPS: Real = 0.15;
/// Horizontal speed below this, m/s.
pub const LAND_VXY_MAX_MPS: Real = 0.5;
/// Within this height of the known ground, m.
pub const LAND_NEAR_GROUND_M: Real = 1.0;
/// During a landing descent the altitude reference is not allowed more than this below the
/// vehicle, m, so that once on the ground the altitude integrator does not wind down without end.
pub const LAND_LEASH_M: Real = 0.5;

impl LandDetector {
    /// A detector with its timer at zero.
    pub const fn new() -> Self {
        Self { timer_s: 0.0 }
    }

    /// Restarts the timer.
    pub fn reset(&mut self) {
        self.timer_s = 0.0;
    }

    /// One update; true once landed.
    pub fn update(
        &mut self,
        est: &Estimate,
        z_ref: Real,
        ground_z: Option<Real>,
        dt: Real,
    ) -> bool {
        let near = ground_z.is_none_or(|g| est.position.z <= g + LAND_NEAR_GROUND_M);
        let vxy = math::sqrt(est.velocity.x * est.velocity.x + est.velocity.y * est.velocity.y);
        if near
            && z_ref < est.position.z - LAND_REF_BELOW_M
            && math::abs(est.velocity.z) < LAND_VZ_MAX_MPS
            && vxy < LAND_VXY_MAX_MPS
        {
            self.timer_s += dt;
        } else {
            self.timer_s = 0.0;
        }
        self.timer_s >= LAND_DETECT_S
    }
}

/// Keeps a descending altitude reference on a leash of [`LAND_LEASH_M`] below the vehicle.
pub fn leash_descent(shaper: &mut Shaper, est: &Estimate) {
    let floor = est.position.z - LAND_LEASH_M;
    let s = &mut shaper.state;
    if s.pos.z < floor {
        s.pos.z = floor;
        if s.vel.z < 0.0 {
            s.vel.z = 0.0;
        }
        if s.acc.z < 0.0 {
            s.acc.z = 0.0;
        }
    }
}
