//! A PX4 ULog writer (file format version 1), so that supertwist's flights open in the tools PX4
//! users already have: Flight Review (main page and PID analysis), PlotJuggler, pyulog.
//!
//! - [`format`]: a topic's fields, payload size and format string;
//! - [`topics`]: the PX4 topics written, with PX4's field names and types, and their logging
//!   intervals (PX4's default logger profile, or every row with [`LogRates::Full`]);
//! - [`writer`]: the file layer ([`UlogWriter`]): header, definitions, subscriptions, data, logged
//!   strings, written in one pass with every format fixed before the first sample;
//! - [`sink`]: [`UlogSink`], the mapping from the engine's [`supertwist_sim::LogRow`]s to the
//!   vehicle topics; [`more`]: the sensor, pilot, mission and controller-status topics.
//!
//! Topics are in PX4's frames: NED world, FRD body, quaternions `[w, x, y, z]`; the simulator's
//! ENU/FLU values are converted through [`crate::frames`], the only place frames are converted.
//!
//! # Identity
//! Info `sys_name` = `supertwist`, `ver_hw` = `SITL`, `ver_sw` = the git commit given at build
//! time in `SUPERTWIST_GIT_HASH`, else the crate version; `ver_data_format` = 1 (PX4 v1.14's:
//! `vehicle_gps_position` with integer `lat`, `lon` in 1e-7 deg and `alt` in mm). Parameters [`MAV_TYPE`] = 2
//! (MAV_TYPE_QUADROTOR) and [`SYS_AUTOSTART`] = 4001 (PX4's "Generic Quadcopter" airframe), then
//! the controller's gains and limits ([`crate::link::params`], as `float`).

pub mod format;
pub mod more;
pub mod sink;
pub mod topics;
pub mod writer;

#[cfg(test)]
mod tests;

pub use sink::{event_level, BatteryLog, UlogConfig, UlogSink};
pub use topics::{LogRates, ACTUATOR_SLOTS};
pub use writer::{ParamValue, UlogWriter};

use supertwist_control::FlightMode;

/// The ULog file magic ("ULog" 0x01 0x12 0x35), followed by the version byte.
pub const MAGIC: [u8; 7] = [0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35];
/// ULog file format version written.
pub const VERSION: u8 = 1;
/// The sync magic of a 'S' message.
pub const SYNC_MAGIC: [u8; 8] = [0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12];
/// Longest logged string kept, bytes (longer ones are cut at a character boundary).
pub const MAX_LOG_STRING: usize = 1000;
/// `MAV_TYPE` parameter: MAV_TYPE_QUADROTOR (MAVLink common), which Flight Review and pyulog
/// show as "Quadrotor".
pub const MAV_TYPE: i32 = 2;
/// `SYS_AUTOSTART` parameter: PX4's airframe 4001, "Generic Quadcopter" (quadrotor x).
pub const SYS_AUTOSTART: i32 = 4001;

/// PX4 `vehicle_status` and `esc_status` values used here (PX4 v1.14 `msg/*.msg`).
pub mod px4 {
    /// NAVIGATION_STATE_MANUAL.
    pub const NAV_MANUAL: u8 = 0;
    /// NAVIGATION_STATE_ALTCTL.
    pub const NAV_ALTCTL: u8 = 1;
    /// NAVIGATION_STATE_POSCTL.
    pub const NAV_POSCTL: u8 = 2;
    /// NAVIGATION_STATE_AUTO_MISSION.
    pub const NAV_AUTO_MISSION: u8 = 3;
    /// ARMING_STATE_DISARMED (PX4 ≥ 1.14; STANDBY = 1 before).
    pub const ARMING_DISARMED: u8 = 1;
    /// ARMING_STATE_ARMED.
    pub const ARMING_ARMED: u8 = 2;
    /// VEHICLE_TYPE_ROTARY_WING.
    pub const VEHICLE_TYPE_ROTARY_WING: u8 = 1;
    /// `vehicle_status.system_type`: MAV_TYPE_QUADROTOR.
    pub const SYSTEM_TYPE_QUADROTOR: u8 = 2;
    /// `esc_status.esc_connectiontype`: ESC_CONNECTION_TYPE_PPM (a PWM-driven ESC).
    pub const ESC_CONNECTION_TYPE_PPM: u8 = 0;
    /// PWM of a stopped (disarmed) motor, µs (PX4's `PWM_MAIN_DISn` default).
    pub const PWM_DISARMED_US: f64 = 900.0;
    /// PWM of the lowest motor command, µs (PX4's `PWM_MAIN_MINn` default).
    pub const PWM_MIN_US: f64 = 1000.0;
    /// PWM of the highest motor command, µs (PX4's `PWM_MAIN_MAXn` default).
    pub const PWM_MAX_US: f64 = 2000.0;
}

/// PX4 navigation state of a flight mode: manual → MANUAL (0), altitude → ALTCTL (1),
/// GPS fixed → POSCTL (2), autonomous → AUTO_MISSION (3).
pub fn nav_state(mode: FlightMode) -> u8 {
    match mode {
        FlightMode::Manual => px4::NAV_MANUAL,
        FlightMode::Altitude => px4::NAV_ALTCTL,
        FlightMode::GpsFixed => px4::NAV_POSCTL,
        FlightMode::Autonomous => px4::NAV_AUTO_MISSION,
    }
}

/// Severity of a logged string (syslog levels; written as the ASCII digit '0'..'7').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum LogLevel {
    /// System is unusable.
    Emergency = 0,
    /// Action must be taken immediately.
    Alert = 1,
    /// Critical conditions.
    Critical = 2,
    /// Error conditions.
    Error = 3,
    /// Warning conditions (refusals, failsafes).
    Warning = 4,
    /// Normal but significant (mode changes).
    Notice = 5,
    /// Informational.
    Info = 6,
    /// Debug messages.
    Debug = 7,
}

/// Microseconds of a time in seconds (rounded; negative and NaN become 0).
pub fn micros(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e6).round().min(u64::MAX as f64) as u64
    } else {
        0
    }
}

/// Identity written in the log's info messages.
#[derive(Clone, Copy, Debug)]
pub struct UlogInfo<'a> {
    /// `sys_name` (Flight Review shows it in the title, before the vehicle type).
    pub sys_name: &'a str,
    /// `ver_hw` (hardware: "SITL" for the simulator).
    pub ver_hw: &'a str,
    /// `ver_sw` (software version: a git commit where known).
    pub ver_sw: &'a str,
}

/// The software version of this build: `SUPERTWIST_GIT_HASH` when the crate was compiled, which
/// the build script (`build.rs`) sets to the checked-out git commit unless the environment
/// already gives it; the crate version outside a git checkout.
pub const VER_SW: &str = match option_env!("SUPERTWIST_GIT_HASH") {
    Some(h) => h,
    None => env!("CARGO_PKG_VERSION"),
};

impl Default for UlogInfo<'_> {
    /// `supertwist`, `SITL`, and [`VER_SW`].
    fn default() -> Self {
        Self {
            sys_name: "supertwist",
            ver_hw: "SITL",
            ver_sw: VER_SW,
        }
    }
}
