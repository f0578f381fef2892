//! Manual mode (Section III-A): the pilot flies attitude and throttle.
//!
//! - Roll and pitch sticks give angle references up to [`crate::Limits::tilt_max_rad`]
//!   (see [`StickAttitude`]).
//! - The yaw stick gives a yaw rate; the heading holds when it is released ([`YawStick`]).
//! - The throttle gives Th_r of eq. (18), U1 = (Th_r + m(g + A_z)) / (cφ cθ):
//!   [`Manual::throttle_to_th_r`] maps the stick 0..1 piecewise linearly with mid-stick = 0 N:
//!   stick 1 gives the motors' spare thrust 4bω_max² − mg, stick 0 gives −mg (no thrust at level).
//!
//! Bumpless entry: at activation Th_r starts at the value that reproduces the previous U1 at the
//! current attitude ([`Manual::th_r_for_u1`]) and slews to the stick's value at
//! [`THRUST_ENTRY_SLEW_G_PER_S`]·mg per second; once it meets the stick it follows it directly.

use super::{
    sticks::{StickAttitude, YawStick},
    FlightTask, ModeInput, ModeOutput, Previous,
};
use crate::{
    mode::FlightMode,
    params::ControllerConfig,
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    Estimate, Real,
};

/// Entry slew rate of Th_r, in units of the nominal weight mg per second. Documented choice: 2,
/// so a switch with the throttle stick at zero takes the thrust from hover to none in 0.5 s
/// instead of one step.
pub const THRUST_ENTRY_SLEW_G_PER_S: Real = 2.0;

/// The manual mode's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Manual {
    attitude: StickAttitude,
    yaw: YawStick,
    th_r: Real,
    th_blending: bool,
    first: bool,
}

impl Manual {
    /// A manual mode (activate it before use).
    pub const fn new() -> Self {
        Self {
            attitude: StickAttitude::new(),
            yaw: YawStick::new(),
            th_r: 0.0,
            th_blending: false,
            first: false,
        }
    }

    /// Bounds of Th_r, N: (−mg, 4bω_max² − mg), what the motors can add to or take from hover.
    pub fn th_r_bounds(cfg: &ControllerConfig) -> (Real, Real) {
        let w = cfg.vehicle.mass * cfg.vehicle.gravity;
        (-w, (cfg.vehicle.max_thrust() - w).max(0.0))
    }

    /// Th_r (N) for a throttle stick in 0..1: 0.5 → 0 N, 1 → 4bω_max² − mg, 0 → −mg, linear in
    /// between on each half. Out-of-range sticks are clamped.
    pub fn throttle_to_th_r(throttle: Real, cfg: &ControllerConfig) -> Real {
        let (lo, hi) = Self::th_r_bounds(cfg);
        let t = throttle.clamp(0.0, 1.0);
        if t >= 0.5 {
            (t - 0.5) * 2.0 * hi
        } else {
            (0.5 - t) * 2.0 * lo
        }
    }

    /// The Th_r (N) that makes eq. (18) give `u1` at the estimate's attitude and climb rate:
    /// the stack's inverse ([`crate::laws::thrust::throttle_ref_for_thrust`],
    /// Th_r = U1·max(cφcθ, c_min) − m(g + A_z)), clamped to [`Manual::th_r_bounds`].
    pub fn th_r_for_u1(u1: Real, est: &Estimate, cfg: &ControllerConfig) -> Real {
        let th = crate::laws::thrust::throttle_ref_for_thrust(&cfg.vehicle, &cfg.limits, est, u1);
        let (lo, hi) = Self::th_r_bounds(cfg);
        if th.is_finite() {
            th.clamp(lo, hi)
        } else {
            0.0
        }
    }

    /// The current Th_r, N.
    pub fn th_r(&self) -> Real {
        self.th_r
    }
}

impl FlightTask for Manual {
    const MODE: FlightMode = FlightMode::Manual;

    fn activate(&mut self, input: &ModeInput<'_>, previous: Option<&Previous>) {
        self.attitude.activate(input.estimate, previous);
        self.yaw
            .activate(super::capture::capture_yaw(input, previous));
        self.first = true;
        match previous {
            Some(prev) => {
                self.th_r = Self::th_r_for_u1(prev.u_cmd[0], input.estimate, input.config);
                self.th_blending = true;
            }
            None => {
                self.th_r = Self::throttle_to_th_r(input.sticks.throttle, input.config);
                self.th_blending = false;
            }
        }
    }

    fn update(&mut self, input: &ModeInput<'_>) -> ModeOutput {
        let cfg = input.config;
        let (roll, pitch) = self.attitude.update(input.sticks, &cfg.limits, input.dt);
        let yaw = self.yaw.update(input.sticks, &cfg.limits, input.dt);
        let target = Self::throttle_to_th_r(input.sticks.throttle, cfg);
        if self.first {
            // The first update after entry keeps the U1-reproducing Th_r exactly.
            self.first = false;
        } else if self.th_blending {
            let step =
                THRUST_ENTRY_SLEW_G_PER_S * cfg.vehicle.mass * cfg.vehicle.gravity * input.dt;
            let step = step.max(0.0);
            self.th_r += (target - self.th_r).clamp(-step, step);
            if self.th_r == target {
                self.th_blending = false;
            }
        } else {
            self.th_r = target;
        }
        ModeOutput::setpoint(Setpoint {
            horizontal: HorizontalSetpoint::Attitude { roll, pitch },
            vertical: VerticalSetpoint::Thrust { th_r: self.th_r },
            yaw,
            landing: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throttle_map_hits_its_anchors() {
        let cfg = ControllerConfig::default();
        let w = cfg.vehicle.mass * cfg.vehicle.gravity;
        assert_eq!(Manual::throttle_to_th_r(0.5, &cfg), 0.0);
        assert!((Manual::throttle_to_th_r(0.0, &cfg) + w).abs() < 1e-9);
        assert!(
            (Manual::throttle_to_th_r(1.0, &cfg) - (cfg.vehicle.max_thrust() - w)).abs() < 1e-9
        );
        assert!(
            (Manual::throttle_to_th_r(7.0, &cfg) - Manual::throttle_to_th_r(1.0, &cfg)).abs()
                < 1e-12
        );
    }

    #[test]
    fn th_r_inverse_reproduces_u1() {
        let cfg = ControllerConfig::default();
        let est = Estimate {
            euler: crate::Vec3::new(0.2, -0.1, 1.0),
            ..Estimate::default()
        };
        let u1 = 14.0;
        let th = Manual::th_r_for_u1(u1, &est, &cfg);
        let c = (0.2 as Real).cos() * (-0.1 as Real).cos();
        let back = (th + cfg.vehicle.mass * cfg.vehicle.gravity) / c;
        assert!((back - u1).abs() < 1e-9);
    }
}
