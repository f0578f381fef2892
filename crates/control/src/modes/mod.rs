//! The four flight modes, one file each. A mode only produces a [`Setpoint`]; the one shared
//! [`crate::stack`] executes it. The mode vocabulary (numbers, requirements, reasons) is in
//! [`crate::mode`].
//!
//! What the modes share lives beside them: [`capture`] (hold points at entry), [`sticks`] (the
//! pilot's stick maps) and [`land`] (land detection).

pub mod altitude;
pub mod autonomous;
pub mod capture;
pub mod gps_fixed;
pub mod land;
pub mod manual;
pub mod sticks;

pub use altitude::Altitude;
pub use autonomous::Autonomous;
pub use gps_fixed::GpsFixed;
pub use manual::Manual;

use crate::{
    estimate::{Estimate, Sticks},
    mission::MissionItem,
    mode::{FlightMode, ModeReason, RcFailsafe},
    params::ControllerConfig,
    setpoint::Setpoint,
    Real, Vec3,
};

/// Time constant of the velocity shapers of x, y and z (GPS-fixed braking, altitude climb stick),
/// s. Documented choice: 0.25 s, a double pole at −2 rad/s, slower than the position loop
/// (k = 1.5–2 1/s with the STA) so the references stay trackable.
pub const POSITION_SHAPER_TAU_S: Real = 0.25;

/// What a mode reads in one update.
#[derive(Clone, Copy, Debug)]
pub struct ModeInput<'a> {
    /// The controller's configuration (nominal parameters, limits).
    pub config: &'a ControllerConfig,
    /// The (sanitised, finite) state estimate.
    pub estimate: &'a Estimate,
    /// The sticks, already clamped to their ranges and centred when the RC link is down.
    pub sticks: &'a Sticks,
    /// The loaded mission (empty if none); only the autonomous mode reads it.
    pub mission: &'a [MissionItem],
    /// The RC-loss failsafe the mode manager has in force (the altitude mode lands on
    /// [`RcFailsafe::Land`]).
    pub rc_failsafe: RcFailsafe,
    /// Time step, s (> 0).
    pub dt: Real,
}

/// What the previous mode left when a switch happens in flight (PX4's
/// `FlightTask::activate(last_setpoint)`); `None` at the first activation after arming.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Previous {
    /// The last setpoint the stack executed.
    pub setpoint: Setpoint,
    /// The U1..U4 the stack last commanded (N, N m, N m, N m).
    pub u_cmd: [Real; 4],
    /// The attitude references (φ_r, θ_r, ψ_r) the attitude STA last tracked, rad.
    pub euler_ref: Vec3,
}

/// A flight mode: produces a [`Setpoint`] each update; the shared stack executes it.
///
/// `activate` is called once at every entry, before the first `update`; it captures hold points
/// from the current state (and the previous setpoint where that keeps the references continuous).
pub trait FlightTask {
    /// The mode this task implements.
    const MODE: FlightMode;
    /// Entry into the mode.
    fn activate(&mut self, input: &ModeInput<'_>, previous: Option<&Previous>);
    /// One update; returns the references for the stack and what happened.
    fn update(&mut self, input: &ModeInput<'_>) -> ModeOutput;
}

/// What a mode reports besides its setpoint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ModeEvents {
    /// This mission item index was reached this update.
    pub reached: Option<u16>,
    /// The mission completed this update.
    pub completed: bool,
    /// The vehicle touched down (a landing item, or the RC-loss landing): the controller
    /// disarms.
    pub landed: bool,
}

impl ModeEvents {
    /// Nothing happened.
    pub const NONE: ModeEvents = ModeEvents {
        reached: None,
        completed: false,
        landed: false,
    };
}

/// What one mode update gives: the references for the shared stack and the mode's events.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeOutput {
    /// The references the stack executes.
    pub setpoint: Setpoint,
    /// What happened in the mode this update.
    pub events: ModeEvents,
}

impl ModeOutput {
    /// A setpoint with no events.
    #[inline]
    pub const fn setpoint(setpoint: Setpoint) -> Self {
        Self {
            setpoint,
            events: ModeEvents::NONE,
        }
    }
}

/// The four flight tasks, one per [`FlightMode`]: the one place that maps a mode to its task,
/// so that the [`crate::Controller`] names no mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    manual: Manual,
    altitude: Altitude,
    gps_fixed: GpsFixed,
    autonomous: Autonomous,
}

impl Default for Modes {
    fn default() -> Self {
        Self::new()
    }
}

impl Modes {
    /// The four tasks, none activated yet.
    pub const fn new() -> Self {
        Self {
            manual: Manual::new(),
            altitude: Altitude::new(),
            gps_fixed: GpsFixed::new(),
            autonomous: Autonomous::new(),
        }
    }

    /// Entry into `mode` (see [`FlightTask::activate`]).
    pub fn activate(
        &mut self,
        mode: FlightMode,
        input: &ModeInput<'_>,
        previous: Option<&Previous>,
    ) {
        match mode {
            FlightMode::Manual => self.manual.activate(input, previous),
            FlightMode::Altitude => self.altitude.activate(input, previous),
            FlightMode::GpsFixed => self.gps_fixed.activate(input, previous),
            FlightMode::Autonomous => self.autonomous.activate(input, previous),
        }
    }

    /// One update of `mode` (see [`FlightTask::update`]).
    pub fn update(&mut self, mode: FlightMode, input: &ModeInput<'_>) -> ModeOutput {
        match mode {
            FlightMode::Manual => self.manual.update(input),
            FlightMode::Altitude => self.altitude.update(input),
            FlightMode::GpsFixed => self.gps_fixed.update(input),
            FlightMode::Autonomous => self.autonomous.update(input),
        }
    }

    /// A new mission was loaded: the mission task starts again from its first item.
    pub fn mission_changed(&mut self) {
        self.autonomous.restart();
    }

    /// Mission progress: the active item's index (the last one after completion) and whether
    /// the mission has been completed.
    pub fn mission_progress(&self) -> (u16, bool) {
        (
            self.autonomous.mission_index(),
            self.autonomous.is_complete(),
        )
    }

    /// The reason to report for `active`, given the manager's `reason`: a mission task that has
    /// completed its mission reports [`ModeReason::MissionComplete`] in place of a plain request.
    pub fn reported_reason(&self, active: FlightMode, reason: ModeReason) -> ModeReason {
        if active == Autonomous::MODE
            && self.autonomous.is_complete()
            && matches!(reason, ModeReason::Requested | ModeReason::Initial)
        {
            ModeReason::MissionComplete
        } else {
            reason
        }
    }
}
