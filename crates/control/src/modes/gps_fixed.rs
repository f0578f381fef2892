//! GPS fixed mode (Section III-C): holds the position and heading captured on entry; the yaw
//! stick turns the heading. x/y by the block-control law eq. (23)–(29), z by eq. (19)–(22).
//!
//! Capture (robust to entering at speed, e.g. from the autonomous mode at cruise speed, as at
//! 32 s of the paper's forest-fire mission): the reference starts from the state given by
//! [`super::capture::capture_position`] (the previous position reference when the vehicle tracks it,
//! otherwise the measured position and velocity with the acceleration of the previous thrust) and
//! a [`Shaper`] with a zero velocity command brakes it to rest with a continuous acceleration
//! bounded by [`BRAKE_ACCEL_FACTOR`] × [`crate::Limits::accel_max_mps2`] (PX4 also brakes to a
//! stop before holding). The hold point is where the reference comes to rest: the entry position
//! when entering at rest, about 4τ·v ≈ v·1 s further along the velocity for moderate speeds, and
//! about v²/(2 a_brake) for fast ones.

use super::{
    capture::{capture_position, capture_yaw},
    sticks::YawStick,
    FlightTask, ModeInput, ModeOutput, Previous, POSITION_SHAPER_TAU_S,
};
use crate::{
    mode::FlightMode,
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    trajectory::{RefState3, Shaper},
    Vec3,
};

/// The braking acceleration of the hold, as a multiple of [`crate::Limits::accel_max_mps2`].
/// Documented choice: 2 (3 m/s² by default): a hold should stop sooner than a mission leg
/// accelerates, and 3 m/s² needs only 17° of tilt.
pub const BRAKE_ACCEL_FACTOR: crate::Real = 2.0;

/// The GPS-fixed mode's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsFixed {
    xy: Shaper,
    z: Shaper,
    yaw: YawStick,
}

impl Default for GpsFixed {
    fn default() -> Self {
        Self::new()
    }
}

impl GpsFixed {
    /// A GPS-fixed mode (activate it before use).
    pub const fn new() -> Self {
        Self {
            xy: Shaper::new(RefState3::ORIGIN),
            z: Shaper::new(RefState3::ORIGIN),
            yaw: YawStick::new(),
        }
    }

    /// The current position reference (x, y, z).
    pub fn reference(&self) -> RefState3 {
        let mut r = self.xy.state;
        r.pos.z = self.z.state.pos.z;
        r.vel.z = self.z.state.vel.z;
        r.acc.z = self.z.state.acc.z;
        r
    }
}

impl FlightTask for GpsFixed {
    const MODE: FlightMode = FlightMode::GpsFixed;

    fn activate(&mut self, input: &ModeInput<'_>, previous: Option<&Previous>) {
        let c = capture_position(input, previous);
        let mut h = c;
        h.pos.z = 0.0;
        h.vel.z = 0.0;
        h.acc.z = 0.0;
        self.xy = Shaper::new(h);
        let mut v = RefState3::rest(Vec3::zeros());
        v.pos.z = c.pos.z;
        v.vel.z = c.vel.z;
        v.acc.z = c.acc.z;
        self.z = Shaper::new(v);
        self.yaw.activate(capture_yaw(input, previous));
    }

    fn update(&mut self, input: &ModeInput<'_>) -> ModeOutput {
        let cfg = input.config;
        let a_max = BRAKE_ACCEL_FACTOR * cfg.limits.accel_max_mps2;
        let xy = self
            .xy
            .step(Vec3::zeros(), POSITION_SHAPER_TAU_S, a_max, input.dt);
        let z = self
            .z
            .step(Vec3::zeros(), POSITION_SHAPER_TAU_S, a_max, input.dt);
        let yaw = self.yaw.update(input.sticks, &cfg.limits, input.dt);
        ModeOutput::setpoint(Setpoint {
            horizontal: HorizontalSetpoint::Position {
                x: xy.axis(0),
                y: xy.axis(1),
            },
            vertical: VerticalSetpoint::Altitude(z.axis(2)),
            yaw,
            landing: false,
        })
    }
}
