//! What the link exchanges with the engine and how it is set up: its identity and
//! [`LinkConfig`], the [`Action`]s it hands to the engine with their [`Token`]s, the engine's
//! [`ActionResult`], and the [`LinkStats`] counters.

use supertwist_control::{ControllerConfig, FlightMode, MissionItem, Sticks};

use super::{codec::RxCounters, telemetry::StreamRates};
use crate::frames::GeoPoint;

/// This vehicle's MAVLink system id.
pub const SYSTEM_ID: u8 = 1;
/// This vehicle's MAVLink component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;
/// Lowest take-off altitude accepted, m above home.
pub const MIN_TAKEOFF_ALT_M: f64 = 0.5;
/// Highest take-off altitude accepted, m above home.
pub const MAX_TAKEOFF_ALT_M: f64 = 500.0;

/// Settings of the link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkConfig {
    /// Home, the origin of the local frame (until a snapshot says otherwise).
    pub home: GeoPoint,
    /// Telemetry rates.
    pub rates: StreamRates,
    /// Time after which a mission item request is sent again, s of simulated time. Documented
    /// choice: 0.5 s (PX4 retries after 0.25 s; QGroundControl's own timeout is 1.5 s).
    pub mission_retry_s: f64,
    /// Requests sent again for one item before the upload is cancelled (default 5).
    pub mission_max_retries: u32,
    /// Time an action may wait in the queue, untaken by the engine, before it is refused as
    /// TEMPORARILY_REJECTED; also the time a mode change may take to show in the snapshot, s
    /// (default 1 s).
    pub ack_timeout_s: f64,
    /// Take-off altitude when NAV_TAKEOFF gives none (param7 NaN), m above home (default 2.5 m,
    /// PX4's MIS_TAKEOFF_ALT).
    pub default_takeoff_alt_m: f64,
    /// Largest number of encoded frames waiting to be sent (default 1024).
    pub max_outgoing: usize,
    /// Largest number of actions waiting for the engine (default 64).
    pub max_actions: usize,
    /// PARAM_VALUE messages sent per tick while answering PARAM_REQUEST_LIST (default 10).
    pub params_per_tick: usize,
}

impl Default for LinkConfig {
    fn default() -> Self {
        Self {
            home: GeoPoint::DEFAULT_HOME,
            rates: StreamRates::default(),
            mission_retry_s: 0.5,
            mission_max_retries: 5,
            ack_timeout_s: 1.0,
            default_takeoff_alt_m: 2.5,
            max_outgoing: 1024,
            max_actions: 64,
            params_per_tick: 10,
        }
    }
}

/// What the ground station asks of the vehicle.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Switch to this flight mode (SET_MODE or DO_SET_MODE): the controller's `mode_request`.
    SetMode(FlightMode),
    /// Hold the current point (AUTO.LOITER): GPS fixed, entered where the vehicle is.
    Hold,
    /// Arm the motors (COMPONENT_ARM_DISARM, param1 = 1). Refused while a pre-arm check
    /// fails (see [`super::telemetry::VehicleSnapshot::prearm_failure`]) unless `force`
    /// (param2 = 21196).
    Arm {
        /// Arm even if a pre-arm check fails.
        force: bool,
    },
    /// Disarm the motors (COMPONENT_ARM_DISARM, param1 = 0); `force` (param2 = 21196, PX4's
    /// code) disarms in flight too.
    Disarm {
        /// Disarm even in flight.
        force: bool,
    },
    /// Take off to this height above home, m (NAV_TAKEOFF).
    Takeoff {
        /// Target height above home, m.
        alt_m: f64,
    },
    /// Land where the vehicle is (NAV_LAND).
    Land,
    /// Return home and land (NAV_RETURN_TO_LAUNCH).
    ReturnToLaunch,
    /// Fly to a point and hold there (DO_REPOSITION: MAVSDK's `goto_location`,
    /// QGroundControl's "go to location"), reported as AUTO.LOITER as PX4 does.
    Reposition {
        /// Target, m ENU about home.
        target: [f64; 3],
        /// Ground speed of the leg, m/s (`None`: the cruise speed).
        speed_mps: Option<f64>,
    },
    /// Start the loaded mission (MISSION_START).
    MissionStart,
    /// A complete, validated mission was uploaded (local ENU about home), with the ground
    /// station's numbers of its items.
    SetMission(Vec<MissionItem>, ItemNumbers),
    /// Make this item the active one (MISSION_SET_CURRENT).
    SetCurrent(u16),
    /// Remove the mission (MISSION_CLEAR_ALL, or an upload of 0 items).
    ClearMission,
    /// The pilot's sticks from MANUAL_CONTROL.
    Sticks(Sticks),
    /// A parameter was set (PARAM_SET): its name, the value stored, and the whole controller
    /// configuration with it applied (push it with `Controller::set_config`).
    SetParam {
        /// Parameter name (see [`super::params::PARAMS`]).
        name: &'static str,
        /// Value stored, in the parameter's unit.
        value: f32,
        /// The controller configuration with the change applied.
        config: Box<ControllerConfig>,
    },
}

/// The ground station's numbers of the controller's mission items (its missions hold DO and
/// CONDITION items the controller does not fly; see
/// [`crate::mission_file::convert_mission`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ItemNumbers {
    /// For each controller item, the ground station's item it came from (MISSION_CURRENT).
    pub seq: Vec<u16>,
    /// For each controller item, the last ground-station item it completes
    /// (MISSION_ITEM_REACHED), covering the DO items that follow it.
    pub reached_seq: Vec<u16>,
    /// Camera and gimbal items: (the controller item they follow, or `None` before the first;
    /// ground-station item; command name).
    pub payload: Vec<(Option<usize>, u16, &'static str)>,
}

impl ItemNumbers {
    /// The numbers of a mission the ground station numbers as the controller does.
    pub fn identity(len: usize) -> Self {
        let seq: Vec<u16> = (0..len.min(u16::MAX as usize) as u16).collect();
        Self {
            reached_seq: seq.clone(),
            seq,
            payload: Vec::new(),
        }
    }
}

/// Identifies an action for [`Link::complete`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token(pub(super) u32);

/// An action with its token.
#[derive(Clone, Debug, PartialEq)]
pub struct PendingAction {
    /// Pass to [`Link::complete`] to accept or refuse.
    pub token: Token,
    /// What is asked.
    pub action: Action,
}

/// The engine's answer to an action.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionResult {
    /// Done (MAV_RESULT_ACCEPTED / MAV_MISSION_ACCEPTED).
    Accepted,
    /// Refused for a reason a pilot can read (MAV_RESULT_DENIED / MAV_MISSION_DENIED, and a
    /// STATUSTEXT "`<what> refused: <reason>`").
    Denied(String),
    /// Tried and failed (MAV_RESULT_FAILED / MAV_MISSION_ERROR, and a STATUSTEXT).
    Failed(String),
}

/// Counters of the link, cumulative.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Framing counters (garbage, bad CRC, unknown ids, unparsable payloads).
    pub rx: RxCounters,
    /// Messages addressed to another system or component.
    pub not_for_us: u64,
    /// Known messages this vehicle does not handle, or that came out of protocol (an item
    /// outside an upload, an unknown parameter name).
    pub ignored: u64,
    /// Actions dropped because the queue was full.
    pub actions_dropped: u64,
    /// Outgoing frames dropped because the queue was full.
    pub frames_dropped: u64,
    /// Frames queued for sending.
    pub frames_queued: u64,
    /// Missions uploaded and accepted.
    pub missions_accepted: u64,
    /// Mission uploads that failed (bad item, timeout, refusal).
    pub mission_failures: u64,
}

impl LinkStats {
    /// Everything received that was rejected or ignored.
    pub fn rejected(&self) -> u64 {
        self.rx.bad_crc
            + self.rx.unknown_messages
            + self.rx.unparsable
            + self.rx.unsupported_flags
            + self.not_for_us
            + self.ignored
    }
}
