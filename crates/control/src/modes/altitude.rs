//! Altitude mode (Section III-B): altitude held by the sigmoid STA of eq. (19)–(22); roll, pitch
//! and yaw from the sticks as in manual mode.
//!
//! - Entry: the vertical reference is captured by [`super::capture::capture_position`]: an active
//!   altitude target is kept (ArduPilot), otherwise the measured altitude and climb rate with the
//!   acceleration of the previous thrust. From there a [`Shaper`] brings the climb rate to the
//!   stick's command, so the held altitude is where the reference comes to rest (the entry
//!   altitude when entering at rest).
//! - Beyond the paper, as PX4's Altitude mode: throttle outside the deadzone
//!   (|stick − 0.5| > [`Limits::throttle_deadzone`], in stick units 0..1) commands a climb rate,
//!   linear from 0 at the deadzone edge to [`Limits::climb_rate_max_mps`] at full stick (and to
//!   [`Limits::descent_rate_max_mps`] down). The shaper bounds the vertical acceleration by
//!   [`Limits::accel_max_mps2`], so the reference is C² (C¹ was required).
//! - The reference is kept within [`ALTITUDE_LEASH_M`] of the vehicle, so it cannot run away when
//!   the vehicle cannot follow (on the ground, at full thrust).
//! - RC-loss failsafe ([`RcFailsafe::Land`] in the mode's input): the sticks are centred, the
//!   altitude held for [`RC_LOSS_HOLD_S`], then the vehicle descends at [`RC_LOSS_DESCENT_MPS`]
//!   until the land detector fires; the mode then reports [`ModeEvents::landed`] (the controller
//!   disarms).

use super::{
    capture::{capture_position, capture_yaw},
    land::{leash_descent, LandDetector},
    sticks::{StickAttitude, YawStick},
    FlightTask, ModeEvents, ModeInput, ModeOutput, Previous, POSITION_SHAPER_TAU_S,
};
use crate::{
    mode::{FlightMode, RcFailsafe},
    params::Limits,
    setpoint::{AxisRef, HorizontalSetpoint, Setpoint, VerticalSetpoint},
    trajectory::{RefState3, Shaper},
    Real, Vec3,
};

/// The altitude reference never leaves the vehicle by more than this, m (documented choice:
/// 1 m, about one second of climb error at the default k_z = 2).
pub const ALTITUDE_LEASH_M: Real = 1.0;
/// RC-loss failsafe: time the altitude is held before descending, s (documented choice).
pub const RC_LOSS_HOLD_S: Real = 3.0;
/// RC-loss failsafe: descent rate, m/s (documented choice: a slow 0.5 m/s).
pub const RC_LOSS_DESCENT_MPS: Real = 0.5;

/// The altitude mode's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Altitude {
    attitude: StickAttitude,
    yaw: YawStick,
    z: Shaper,
    failsafe: bool,
    failsafe_s: Real,
    land: LandDetector,
    landed: bool,
}

impl Default for Altitude {
    fn default() -> Self {
        Self::new()
    }
}

impl Altitude {
    /// An altitude mode (activate it before use).
    pub const fn new() -> Self {
        Self {
            attitude: StickAttitude::new(),
            yaw: YawStick::new(),
            z: Shaper::new(RefState3::ORIGIN),
            failsafe: false,
            failsafe_s: 0.0,
            land: LandDetector::new(),
            landed: false,
        }
    }

    /// Climb rate (m/s, up positive) commanded by a throttle stick in 0..1.
    pub fn throttle_to_climb_rate(throttle: Real, limits: &Limits) -> Real {
        let dz = limits.throttle_deadzone.clamp(0.0, 0.499);
        let t = throttle.clamp(0.0, 1.0) - 0.5;
        let span = 0.5 - dz;
        if t > dz {
            (t - dz) / span * limits.climb_rate_max_mps.max(0.0)
        } else if t < -dz {
            (t + dz) / span * limits.descent_rate_max_mps.max(0.0)
        } else {
            0.0
        }
    }

    /// Turns the RC-loss hold-then-land failsafe on or off (turning it on restarts its timer).
    fn set_failsafe_land(&mut self, on: bool) {
        if on && !self.failsafe {
            self.failsafe_s = 0.0;
            self.land.reset();
        }
        self.failsafe = on;
    }

    /// The failsafe landing detected touchdown.
    pub fn landed(&self) -> bool {
        self.landed
    }

    /// The current vertical reference.
    pub fn vertical_ref(&self) -> AxisRef {
        self.z.state.axis(2)
    }
}

impl FlightTask for Altitude {
    const MODE: FlightMode = FlightMode::Altitude;

    fn activate(&mut self, input: &ModeInput<'_>, previous: Option<&Previous>) {
        self.attitude.activate(input.estimate, previous);
        self.yaw.activate(capture_yaw(input, previous));
        let c = capture_position(input, previous);
        let mut s = RefState3::rest(Vec3::zeros());
        s.pos.z = c.pos.z;
        s.vel.z = c.vel.z;
        s.acc.z = c.acc.z;
        self.z = Shaper::new(s);
        self.landed = false;
        self.land.reset();
        // The failsafe state is re-read from the first update's input.
        self.failsafe = false;
    }

    fn update(&mut self, input: &ModeInput<'_>) -> ModeOutput {
        self.set_failsafe_land(input.rc_failsafe == RcFailsafe::Land);
        let cfg = input.config;
        let est = input.estimate;
        let (roll, pitch) = self.attitude.update(input.sticks, &cfg.limits, input.dt);
        let yaw = self.yaw.update(input.sticks, &cfg.limits, input.dt);
        let climb = if self.failsafe {
            self.failsafe_s += input.dt;
            if self.failsafe_s >= RC_LOSS_HOLD_S {
                -RC_LOSS_DESCENT_MPS
            } else {
                0.0
            }
        } else {
            Self::throttle_to_climb_rate(input.sticks.throttle, &cfg.limits)
        };
        self.z.step(
            Vec3::new(0.0, 0.0, climb),
            POSITION_SHAPER_TAU_S,
            cfg.limits.accel_max_mps2,
            input.dt,
        );
        // Leash: keep the reference within reach; stop it moving further away.
        let s = &mut self.z.state;
        let (lo, hi) = (
            est.position.z - ALTITUDE_LEASH_M,
            est.position.z + ALTITUDE_LEASH_M,
        );
        if s.pos.z < lo {
            s.pos.z = lo;
            s.vel.z = s.vel.z.max(0.0);
            s.acc.z = s.acc.z.max(0.0);
        } else if s.pos.z > hi {
            s.pos.z = hi;
            s.vel.z = s.vel.z.min(0.0);
            s.acc.z = s.acc.z.min(0.0);
        }
        if self.failsafe && self.failsafe_s >= RC_LOSS_HOLD_S {
            leash_descent(&mut self.z, est);
            if self.land.update(est, self.z.state.pos.z, None, input.dt) {
                self.landed = true;
            }
        }
        ModeOutput {
            setpoint: Setpoint {
                horizontal: HorizontalSetpoint::Attitude { roll, pitch },
                vertical: VerticalSetpoint::Altitude(self.z.state.axis(2)),
                yaw,
                landing: false,
            },
            events: ModeEvents {
                landed: self.landed,
                ..ModeEvents::default()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn climb_stick_has_a_deadzone_and_reaches_the_limits() {
        let l = Limits::default();
        assert_eq!(Altitude::throttle_to_climb_rate(0.5, &l), 0.0);
        assert_eq!(Altitude::throttle_to_climb_rate(0.59, &l), 0.0);
        assert_eq!(Altitude::throttle_to_climb_rate(0.41, &l), 0.0);
        assert!((Altitude::throttle_to_climb_rate(1.0, &l) - l.climb_rate_max_mps).abs() < 1e-9);
        assert!((Altitude::throttle_to_climb_rate(0.0, &l) + l.descent_rate_max_mps).abs() < 1e-9);
        assert!(Altitude::throttle_to_climb_rate(0.8, &l) > 0.0);
    }
}
