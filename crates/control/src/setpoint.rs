//! What a flight mode produces: references for the one shared controller stack.
//!
//! A mode never computes U1..U4 itself. It fills a [`Setpoint`], and [`crate::stack`] executes it
//! with the paper's laws. This is PX4's split between a `FlightTask` and `PositionControl`.

use crate::Real;

/// Reference for one axis: value and its first two time derivatives (feed-forward).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisRef {
    /// Reference value (m or rad).
    pub pos: Real,
    /// First derivative (m/s or rad/s).
    pub vel: Real,
    /// Second derivative (m/s² or rad/s²).
    pub acc: Real,
}

impl AxisRef {
    /// A constant reference (zero derivatives).
    pub const fn hold(pos: Real) -> Self {
        Self {
            pos,
            vel: 0.0,
            acc: 0.0,
        }
    }
}

/// Horizontal part of a setpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HorizontalSetpoint {
    /// Roll and pitch references straight to the attitude STA (manual and altitude modes), rad.
    Attitude {
        /// Roll reference φ_r, rad.
        roll: Real,
        /// Pitch reference θ_r, rad.
        pitch: Real,
    },
    /// x/y position references for the block-control law eq. (23)–(29) (GPS fixed, autonomous).
    Position {
        /// East reference, m.
        x: AxisRef,
        /// North reference, m.
        y: AxisRef,
    },
}

/// Vertical part of a setpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VerticalSetpoint {
    /// Manual thrust, eq. (18): `th_r` is the throttle reference Th_r in N, added to the hover
    /// thrust m(g + A_z) before the tilt compensation.
    Thrust {
        /// Th_r, N.
        th_r: Real,
    },
    /// Altitude reference for the sigmoid STA of eq. (19)–(22), m.
    Altitude(AxisRef),
}

/// A complete setpoint: what every mode hands to the shared stack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// Horizontal references.
    pub horizontal: HorizontalSetpoint,
    /// Vertical references.
    pub vertical: VerticalSetpoint,
    /// Yaw reference ψ_r (rad) with rate (rad/s) and acceleration (rad/s²).
    pub yaw: AxisRef,
    /// The vehicle is in a landing descent: the stack limits the tilt of a position setpoint to
    /// [`crate::Limits::land_tilt_max_rad`] in place of [`crate::Limits::tilt_max_rad`], as
    /// PX4's `FlightTaskAuto` applies `MPC_TILTMAX_LND` while it lands. A fix that steps the
    /// position estimate a few centimetres above the ground then moves the vehicle sideways
    /// gently instead of tilting it by tens of degrees as it touches down.
    pub landing: bool,
}

impl Setpoint {
    /// Level attitude, zero extra thrust, yaw held at `yaw_rad`.
    pub const fn level(yaw_rad: Real) -> Self {
        Self {
            horizontal: HorizontalSetpoint::Attitude {
                roll: 0.0,
                pitch: 0.0,
            },
            vertical: VerticalSetpoint::Thrust { th_r: 0.0 },
            yaw: AxisRef::hold(yaw_rad),
            landing: false,
        }
    }
}
