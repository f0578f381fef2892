//! The mode vocabulary, as ArduPilot's `mode.h`: the flight modes with their stable numbers,
//! what each requires, what is available, and the reasons a pilot reads for a mode change or a
//! refusal. Everything else about modes (the tasks, one file each) is in [`crate::modes`]; the
//! decision which mode is active is in [`crate::manager`].

use core::fmt;

/// The flight modes, with stable numbers (as ArduPilot's `Mode::Number`); the numbers are the
/// MAVLink `custom_mode` of this vehicle and never change meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum FlightMode {
    /// Pilot flies attitude and throttle (Section III-A, eq. 9–18).
    Manual = 0,
    /// Altitude held, attitude from the sticks (Section III-B, eq. 19–22).
    Altitude = 1,
    /// Position and heading held (Section III-C, eq. 23–29).
    GpsFixed = 2,
    /// Mission following (Section III-D).
    Autonomous = 3,
}

impl FlightMode {
    /// All modes in number order.
    pub const ALL: [FlightMode; 4] = [
        FlightMode::Manual,
        FlightMode::Altitude,
        FlightMode::GpsFixed,
        FlightMode::Autonomous,
    ];

    /// The stable number.
    pub const fn number(self) -> u8 {
        self as u8
    }

    /// The mode with this stable number.
    pub const fn from_number(n: u8) -> Option<Self> {
        match n {
            0 => Some(FlightMode::Manual),
            1 => Some(FlightMode::Altitude),
            2 => Some(FlightMode::GpsFixed),
            3 => Some(FlightMode::Autonomous),
            _ => None,
        }
    }

    /// Snake-case name used in logs and scenario files: `manual`, `altitude`, `gps_fixed`,
    /// `autonomous`.
    pub const fn name(self) -> &'static str {
        match self {
            FlightMode::Manual => "manual",
            FlightMode::Altitude => "altitude",
            FlightMode::GpsFixed => "gps_fixed",
            FlightMode::Autonomous => "autonomous",
        }
    }

    /// Parses a [`FlightMode::name`].
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

impl fmt::Display for FlightMode {
    /// The [`FlightMode::name`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a mode needs to run (PX4's `kRequiredInputs`, ArduPilot's `requires_GPS()`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Requirements {
    /// A horizontal position fix ([`crate::Estimate::position_valid`]).
    pub position_fix: bool,
    /// An altitude estimate ([`crate::Estimate::altitude_valid`]).
    pub altitude_estimate: bool,
    /// A loaded, non-empty mission.
    pub mission: bool,
    /// A pilot on the sticks (an RC link): used by the RC-loss failsafe, not by refusals.
    pub pilot: bool,
}

/// What is available this update, to check [`Requirements`] against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Availability {
    /// A horizontal position fix is available.
    pub position_fix: bool,
    /// An altitude estimate is available.
    pub altitude_estimate: bool,
    /// A non-empty mission is loaded.
    pub mission: bool,
}

impl Requirements {
    /// The first requirement `avail` does not meet, as the reason a pilot reads, in the order
    /// position fix, altitude estimate, mission; `None` if all are met.
    pub const fn first_missing(&self, avail: &Availability) -> Option<ModeReason> {
        if self.position_fix && !avail.position_fix {
            Some(ModeReason::NoPositionFix)
        } else if self.altitude_estimate && !avail.altitude_estimate {
            Some(ModeReason::NoAltitudeEstimate)
        } else if self.mission && !avail.mission {
            Some(ModeReason::NoMission)
        } else {
            None
        }
    }
}

impl FlightMode {
    /// What the mode requires. GPS fixed and autonomous also need the altitude estimate, since
    /// they run the altitude law (eq. 19–22) for z.
    pub const fn requirements(self) -> Requirements {
        match self {
            FlightMode::Manual => Requirements {
                position_fix: false,
                altitude_estimate: false,
                mission: false,
                pilot: true,
            },
            FlightMode::Altitude => Requirements {
                position_fix: false,
                altitude_estimate: true,
                mission: false,
                pilot: true,
            },
            FlightMode::GpsFixed => Requirements {
                position_fix: true,
                altitude_estimate: true,
                mission: false,
                pilot: false,
            },
            FlightMode::Autonomous => Requirements {
                position_fix: true,
                altitude_estimate: true,
                mission: true,
                pilot: false,
            },
        }
    }

    /// The mode to fall back to when a requirement is lost in flight (PX4's Position →
    /// Altitude → Stabilized): GPS fixed and autonomous go to altitude, altitude to manual.
    pub const fn fallback(self) -> Option<FlightMode> {
        match self {
            FlightMode::Autonomous | FlightMode::GpsFixed => Some(FlightMode::Altitude),
            FlightMode::Altitude => Some(FlightMode::Manual),
            FlightMode::Manual => None,
        }
    }
}

/// Why the controller is in its current mode, or why a request was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeReason {
    /// The mode the controller starts in.
    Initial,
    /// The pilot, the scenario or the ground station asked for it.
    Requested,
    /// A requirement of the intended mode is missing: a position fix (GPS fixed, autonomous).
    NoPositionFix,
    /// A requirement is missing: an altitude estimate (altitude and above).
    NoAltitudeEstimate,
    /// A requirement is missing: no mission loaded (autonomous).
    NoMission,
    /// RC link lost in a mode that needs the pilot (failsafe).
    RcLost,
    /// The mission finished (autonomous then holds, or has landed).
    MissionComplete,
}

impl ModeReason {
    /// A short text a pilot can read, e.g. for MAVLink STATUSTEXT.
    pub const fn text(self) -> &'static str {
        match self {
            ModeReason::Initial => "initial mode",
            ModeReason::Requested => "requested",
            ModeReason::NoPositionFix => "requires a position fix",
            ModeReason::NoAltitudeEstimate => "requires an altitude estimate",
            ModeReason::NoMission => "requires a mission",
            ModeReason::RcLost => "RC lost",
            ModeReason::MissionComplete => "mission complete",
        }
    }
}

impl fmt::Display for ModeReason {
    /// The [`ModeReason::text`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.text())
    }
}

/// What the RC-loss failsafe asks of the modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RcFailsafe {
    /// No failsafe.
    #[default]
    None,
    /// Holding position in GPS fixed.
    HoldPosition,
    /// Altitude mode: hold altitude, then descend slowly and land.
    Land,
    /// Manual mode with centred sticks (no altitude estimate: nothing better is possible).
    Level,
}
