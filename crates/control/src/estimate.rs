//! What the controller sees of the vehicle and the pilot each update.

use crate::{Real, Vec3};

/// State estimate given to the controller (world ENU, see `docs/conventions.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Position (x east, y north, z up), m, relative to the home point.
    pub position: Vec3,
    /// Velocity in the world frame, m/s.
    pub velocity: Vec3,
    /// Euler angles (roll φ, pitch θ, yaw ψ), rad, Z-Y-X order of eq. (1).
    pub euler: Vec3,
    /// Euler-angle rates (φ̇, θ̇, ψ̇), rad/s.
    pub euler_rate: Vec3,
    /// A horizontal position fix is available (GPS). GPS fixed and autonomous need it.
    pub position_valid: bool,
    /// An altitude estimate is available (barometer, GPS or laser). Altitude mode needs it.
    pub altitude_valid: bool,
}

impl Estimate {
    /// At rest at the home point, level, facing east, with valid position and altitude (the
    /// [`Default`]).
    pub const AT_REST: Estimate = Estimate {
        position: Vec3::new(0.0, 0.0, 0.0),
        velocity: Vec3::new(0.0, 0.0, 0.0),
        euler: Vec3::new(0.0, 0.0, 0.0),
        euler_rate: Vec3::new(0.0, 0.0, 0.0),
        position_valid: true,
        altitude_valid: true,
    };
}

impl Default for Estimate {
    /// At rest at the home point, level, facing east, with valid position and altitude.
    fn default() -> Self {
        Self::AT_REST
    }
}

/// The pilot's RC sticks, normalised.
///
/// Sign conventions (mode 2 transmitter, as PX4's `manual_control_setpoint`):
/// - `roll` +1 = stick right = bank right = positive φ;
/// - `pitch` +1 = stick forward = nose down = positive θ (forward flight);
/// - `yaw` +1 = stick right = turn clockwise seen from above = negative ψ̇;
/// - `throttle` 0 = stick down, 1 = stick up, 0.5 = centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sticks {
    /// Roll stick, −1..1.
    pub roll: Real,
    /// Pitch stick, −1..1.
    pub pitch: Real,
    /// Yaw stick, −1..1.
    pub yaw: Real,
    /// Throttle stick, 0..1.
    pub throttle: Real,
    /// The RC link is alive this update (false = no RC input received).
    pub valid: bool,
}

impl Default for Sticks {
    /// Centred sticks, throttle at mid-stick, link valid.
    fn default() -> Self {
        Self {
            roll: 0.0,
            pitch: 0.0,
            yaw: 0.0,
            throttle: 0.5,
            valid: true,
        }
    }
}
