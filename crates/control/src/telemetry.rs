//! What the controller reports: the [`Events`] of each update (returned with the rotor commands),
//! and its [`Telemetry`], pulled when someone publishes it (PX4's `getRateControlStatus`): a
//! logger row or a ground-station message, not every update.

use core::fmt;

use crate::{
    mode::{FlightMode, ModeReason},
    Real, Vec3,
};

/// Things that happened during one update (a few bytes; usually all empty).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Events {
    /// The active mode changed: (from, to, reason).
    pub mode_changed: Option<(FlightMode, FlightMode, ModeReason)>,
    /// A mode request was refused: (requested mode, reason).
    pub refused: Option<(FlightMode, ModeReason)>,
    /// Mission item with this index was reached this update.
    pub waypoint_reached: Option<u16>,
    /// The last mission item was completed this update.
    pub mission_complete: bool,
    /// The vehicle was detected landed and disarmed this update.
    pub disarmed: bool,
}

/// One thing that happened, for a log or a ground station. Its [`fmt::Display`] is the one text
/// of each event that the simulator's records and the link's STATUSTEXT use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// The active mode changed.
    ModeChanged {
        /// The mode before.
        from: FlightMode,
        /// The mode after.
        to: FlightMode,
        /// Why.
        reason: ModeReason,
    },
    /// A mode request was refused.
    Refused {
        /// The mode asked for.
        mode: FlightMode,
        /// Why it was refused.
        reason: ModeReason,
    },
    /// A mission item was reached.
    WaypointReached(u16),
    /// The mission was completed.
    MissionComplete,
    /// Landed and disarmed.
    Disarmed,
}

impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Event::ModeChanged { from, to, reason } => write!(f, "mode {from} -> {to} ({reason})"),
            Event::Refused { mode, reason } => {
                write!(f, "request for {mode} refused: {reason}")
            }
            Event::WaypointReached(i) => write!(f, "mission item {i} reached"),
            Event::MissionComplete => f.write_str("mission complete"),
            Event::Disarmed => f.write_str("landed and disarmed"),
        }
    }
}

impl Events {
    /// No event happened.
    pub fn is_empty(&self) -> bool {
        *self == Events::default()
    }

    /// The events of this update, in a fixed order: mode change, refusal, waypoint reached,
    /// mission complete, disarmed.
    pub fn iter(&self) -> impl Iterator<Item = Event> {
        let changed = self
            .mode_changed
            .map(|(from, to, reason)| Event::ModeChanged { from, to, reason });
        let refused = self
            .refused
            .map(|(mode, reason)| Event::Refused { mode, reason });
        let reached = self.waypoint_reached.map(Event::WaypointReached);
        let complete = self.mission_complete.then_some(Event::MissionComplete);
        let disarmed = self.disarmed.then_some(Event::Disarmed);
        [changed, refused, reached, complete, disarmed]
            .into_iter()
            .flatten()
    }
}

/// The controller's telemetry of itself, filled on demand by
/// [`crate::Controller::fill_telemetry`]. Channel arrays are indexed [x, y, z, φ, θ, ψ].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Telemetry {
    /// Active mode.
    pub mode: FlightMode,
    /// The mode the user wants (may differ from `mode` while degraded).
    pub intended_mode: FlightMode,
    /// Why `mode` is active.
    pub mode_reason: ModeReason,
    /// Motors armed.
    pub armed: bool,
    /// Position reference (m); for attitude-only modes it is the current position.
    pub position_ref: Vec3,
    /// Velocity reference (m/s).
    pub velocity_ref: Vec3,
    /// Acceleration reference (m/s²).
    pub acceleration_ref: Vec3,
    /// Attitude references (φ_r, θ_r, ψ_r), rad, as fed to the attitude STA.
    pub euler_ref: Vec3,
    /// Sliding variables σ_i of the six channels (σ_1, σ_3, σ_5, σ_7, σ_9, σ_11).
    pub sigma: [Real; 6],
    /// STA integral states v_i (σ_{i+1} in the paper's notation).
    pub sta_integral: [Real; 6],
    /// Known part f̂_i of each channel's perturbation f̄_i, applied as feed-forward
    /// (m/s² for x, y, z; rad/s² for φ, θ, ψ; 0 for channels not active).
    pub known: [Real; 6],
    /// Virtual controls V_i = STA_i(σ_i) + f̂_i of each channel (units as `known`; 0 for channels
    /// not active): σ̇_i = f̄_i − V_i, so f̄_i − f̂_i can be estimated from a log.
    pub virtual_control: [Real; 6],
    /// Commanded U1..U4 before mixing (N, N m, N m, N m): the paper's Figure 6.
    pub u_cmd: [Real; 4],
    /// U1..U4 the mixed rotor commands actually give, after saturation.
    pub u_mixed: [Real; 4],
    /// The mixer saturated a rotor this update.
    pub saturated: bool,
    /// Index of the active mission item.
    pub mission_index: u16,
    /// The mission has been completed.
    pub mission_complete: bool,
}

impl Telemetry {
    /// The telemetry of a controller that has not run yet: disarmed in `mode`, every reference
    /// and law output zero.
    pub const fn initial(mode: FlightMode) -> Self {
        let zero = Vec3::new(0.0, 0.0, 0.0);
        Self {
            mode,
            intended_mode: mode,
            mode_reason: ModeReason::Initial,
            armed: false,
            position_ref: zero,
            velocity_ref: zero,
            acceleration_ref: zero,
            euler_ref: zero,
            sigma: [0.0; 6],
            sta_integral: [0.0; 6],
            known: [0.0; 6],
            virtual_control: [0.0; 6],
            u_cmd: [0.0; 4],
            u_mixed: [0.0; 4],
            saturated: false,
            mission_index: 0,
            mission_complete: false,
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::{string::ToString, vec::Vec};

    #[test]
    fn events_iterate_in_order_with_their_texts() {
        let ev = Events {
            refused: Some((FlightMode::GpsFixed, ModeReason::NoPositionFix)),
            waypoint_reached: Some(3),
            disarmed: true,
            ..Events::default()
        };
        let texts: Vec<_> = ev.iter().map(|e| e.to_string()).collect();
        assert_eq!(
            texts,
            [
                "request for gps_fixed refused: requires a position fix",
                "mission item 3 reached",
                "landed and disarmed",
            ]
        );
        assert!(Events::default().is_empty() && !ev.is_empty());
        assert_eq!(Events::default().iter().count(), 0);
    }
}
