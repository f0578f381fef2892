//! The vehicle's MAVLink 2 endpoint: what lets QGroundControl, pymavlink or MAVSDK watch
//! supertwist, switch its modes, upload missions, tune gains and fly it with a joystick.
//!
//! [`Link`] is a pure state machine without a clock or a socket: the engine hands it received
//! datagrams ([`Link::receive`]) and, once per engine tick, the vehicle's state
//! ([`Link::tick`] with a [`VehicleSnapshot`]); it hands back [`Action`]s for the engine
//! ([`Link::next_action`]) and encoded frames to send ([`Link::pop_frame`]). All timing
//! (stream rates, mission retries, acknowledgement timeouts) runs on the simulated time given to
//! it, so tests are exact and a faster-than-real-time run keeps the protocol consistent.
//! [`transport::UdpTransport`] moves the frames over UDP.
//!
//! Identity: system 1, component 1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_GENERIC; the flight mode
//! is HEARTBEAT's `custom_mode` = [`FlightMode::number`].
//!
//! # How the engine drives it, each tick
//! 1. `transport.poll(t, &mut link)` — feeds every pending datagram to [`Link::receive`].
//! 2. `while let Some(a) = link.next_action()` — apply each [`Action`] (mode request, arm,
//!    mission, sticks, parameters). To refuse one, call [`Link::complete`] with
//!    [`ActionResult::Denied`] and a reason before the next [`Link::tick`]; actions taken and
//!    not completed are acknowledged as accepted at the next tick. A [`Action::SetMode`] is
//!    resolved by the link itself from the snapshot and the controller's events (accepted once
//!    the mode or intended mode is the one asked, denied with the reason on a refusal event).
//! 3. Run the controller; after each controller update call [`Link::note_events`] with its
//!    [`Events`] (mode changes and refusals become STATUSTEXT, reached items
//!    MISSION_ITEM_REACHED).
//! 4. `link.tick(&snapshot)` then `transport.flush(&mut link)`.
//!
//! # Robustness
//! Garbage bytes, bad CRCs, unknown message ids, unparsable payloads and messages for other
//! systems are counted in [`LinkStats`] and otherwise ignored. Every queue is bounded
//! ([`LinkConfig::max_outgoing`], [`LinkConfig::max_actions`]); what does not fit is dropped
//! and counted (commands that do not fit are answered TEMPORARILY_REJECTED).

// The legacy messages (SET_MODE, MISSION_ITEM, MISSION_REQUEST, MISSION_SET_CURRENT) and the
// `*_INT` frame names are deprecated in the MAVLink XML but still sent by pymavlink helpers and
// older ground stations: this vehicle accepts them on purpose.
#![allow(deprecated)]
// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

pub mod codec;
pub mod mission;
pub mod params;
pub mod session;
pub mod telemetry;
pub mod transport;

#[cfg(test)]
mod tests;

use std::collections::VecDeque;

use mavlink::{
    dialects::common::{
        MavCmd, MavFrame, MavMessage, MavMissionResult, MavMissionType, MavModeFlag, MavParamType,
        MavProtocolCapability, MavResult, MavType, AUTOPILOT_VERSION_DATA, COMMAND_ACK_DATA,
        MISSION_ACK_DATA, MISSION_COUNT_DATA, MISSION_ITEM_REACHED_DATA, MISSION_REQUEST_DATA,
        MISSION_REQUEST_INT_DATA, PARAM_VALUE_DATA, STATUSTEXT_DATA,
    },
    MavHeader, Message, MessageData,
};
use supertwist_control::{
    ControllerConfig, Events, FlightMode, ItemKind, MissionItem, ModeReason, Real, Sticks,
    MAX_MISSION_ITEMS,
};

use crate::{
    frames::{GeoPoint, LocalFrame},
    mission_file::{self, RawItem},
};

pub use codec::{Frame, RxCounters};
pub use mavlink::dialects::common::MavSeverity as Severity;
pub use telemetry::{StreamRates, VehicleSnapshot};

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
    /// Arm the motors (COMPONENT_ARM_DISARM, param1 = 1).
    Arm,
    /// Disarm the motors (COMPONENT_ARM_DISARM, param1 = 0).
    Disarm,
    /// Take off to this height above home, m (NAV_TAKEOFF).
    Takeoff {
        /// Target height above home, m.
        alt_m: f64,
    },
    /// Land where the vehicle is (NAV_LAND).
    Land,
    /// Return home and land (NAV_RETURN_TO_LAUNCH).
    ReturnToLaunch,
    /// Start the loaded mission (MISSION_START).
    MissionStart,
    /// A complete, validated mission was uploaded (local ENU about home).
    SetMission(Vec<MissionItem>),
    /// Make this item the active one (MISSION_SET_CURRENT).
    SetCurrent(u16),
    /// Remove the mission (MISSION_CLEAR_ALL, or an upload of 0 items).
    ClearMission,
    /// The pilot's sticks from MANUAL_CONTROL.
    Sticks(Sticks),
    /// A parameter was set (PARAM_SET): its name, the value stored, and the whole controller
    /// configuration with it applied (push it with `Controller::set_config`).
    SetParam {
        /// Parameter name (see [`params::PARAMS`]).
        name: &'static str,
        /// Value stored, in the parameter's unit.
        value: f32,
        /// The controller configuration with the change applied.
        config: Box<ControllerConfig>,
    },
}

/// Identifies an action for [`Link::complete`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token(u32);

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

#[derive(Clone, Debug)]
enum AckKind {
    Command {
        cmd: MavCmd,
        to: (u8, u8),
        mode: Option<FlightMode>,
        what: String,
    },
    Mission {
        to: (u8, u8),
        commit: Vec<RawItem>,
    },
}

#[derive(Clone, Debug)]
struct Pending {
    token: u32,
    kind: AckKind,
    created_s: f64,
    taken: bool,
}

/// The vehicle-side MAVLink state machine. See the module documentation.
pub struct Link {
    cfg: LinkConfig,
    controller: ControllerConfig,
    local: LocalFrame,
    enc: codec::Encoder,
    out: VecDeque<Frame>,
    actions: VecDeque<PendingAction>,
    pending: VecDeque<Pending>,
    next_token: u32,
    sched: telemetry::Scheduler,
    mission: Vec<RawItem>,
    upload: Option<mission::Upload>,
    params_cursor: Option<usize>,
    stats: LinkStats,
    last: VehicleSnapshot,
    now_s: f64,
    reported_index: Option<u16>,
    last_text: Option<(String, f64)>,
    text_id: u16,
    gcs_heartbeat_s: Option<f64>,
    sticks: Sticks,
    sticks_time_s: Option<f64>,
}

fn ok_result(r: &ActionResult) -> MavResult {
    match r {
        ActionResult::Accepted => MavResult::MAV_RESULT_ACCEPTED,
        ActionResult::Denied(_) => MavResult::MAV_RESULT_DENIED,
        ActionResult::Failed(_) => MavResult::MAV_RESULT_FAILED,
    }
}

impl Link {
    /// A link with `cfg`, exposing and editing a copy of `controller` through its parameters.
    /// Errors if the home point is invalid.
    pub fn new(cfg: LinkConfig, controller: ControllerConfig) -> Result<Self, String> {
        let local = LocalFrame::new(cfg.home)?;
        let sched = telemetry::Scheduler::new(&cfg.rates);
        let last = VehicleSnapshot {
            home: cfg.home,
            ..VehicleSnapshot::default()
        };
        Ok(Self {
            out: VecDeque::with_capacity(cfg.max_outgoing.min(4096)),
            actions: VecDeque::with_capacity(cfg.max_actions.min(4096)),
            cfg,
            controller,
            local,
            enc: codec::Encoder::new(SYSTEM_ID, COMPONENT_ID),
            pending: VecDeque::new(),
            next_token: 1,
            sched,
            mission: Vec::new(),
            upload: None,
            params_cursor: None,
            stats: LinkStats::default(),
            last,
            now_s: 0.0,
            reported_index: None,
            last_text: None,
            text_id: 0,
            gcs_heartbeat_s: None,
            sticks: Sticks::default(),
            sticks_time_s: None,
        })
    }

    /// Counters.
    pub fn stats(&self) -> &LinkStats {
        &self.stats
    }

    /// The controller configuration as edited by PARAM_SET.
    pub fn controller_config(&self) -> &ControllerConfig {
        &self.controller
    }

    /// Replaces the configuration the parameters show (e.g. after the engine changed it).
    pub fn set_controller_config(&mut self, config: ControllerConfig) {
        self.controller = config;
    }

    /// The mission as a ground station downloads it.
    pub fn mission(&self) -> &[RawItem] {
        &self.mission
    }

    /// Sets the mission a ground station downloads, e.g. one read from a file with
    /// [`crate::mission_file::load_mission_file`] (its `raw` items). Does not create an
    /// [`Action`]: the engine loads the controller itself. At most [`MAX_MISSION_ITEMS`] are
    /// kept.
    pub fn set_mission(&mut self, raw: &[RawItem]) {
        self.mission = raw.iter().take(MAX_MISSION_ITEMS).copied().collect();
    }

    /// As [`Link::set_mission`], from controller items (written in frame GLOBAL_RELATIVE_ALT).
    pub fn set_mission_items(&mut self, items: &[MissionItem]) {
        let raw: Vec<RawItem> = items
            .iter()
            .map(|i| mission_file::item_to_raw(i, &self.local))
            .collect();
        self.set_mission(&raw);
    }

    /// Seconds since the last ground-station HEARTBEAT, or `None` if none was heard.
    pub fn gcs_heartbeat_age_s(&self, now_s: f64) -> Option<f64> {
        self.gcs_heartbeat_s.map(|t| (now_s - t).max(0.0))
    }

    /// The last MANUAL_CONTROL sticks and when they arrived (s), for RC-loss detection.
    pub fn last_sticks(&self) -> Option<(f64, Sticks)> {
        self.sticks_time_s.map(|t| (t, self.sticks))
    }

    /// Takes the next action for the engine.
    pub fn next_action(&mut self) -> Option<PendingAction> {
        let a = self.actions.pop_front()?;
        if let Some(p) = self.pending.iter_mut().find(|p| p.token == a.token.0) {
            p.taken = true;
        }
        Some(a)
    }

    /// Takes the next frame to send.
    pub fn pop_frame(&mut self) -> Option<Frame> {
        self.out.pop_front()
    }

    /// Frames waiting to be sent.
    pub fn frames_waiting(&self) -> usize {
        self.out.len()
    }

    /// Actions waiting for the engine.
    pub fn actions_waiting(&self) -> usize {
        self.actions.len()
    }

    /// Answers an action (see [`ActionResult`]). Unknown or already answered tokens are ignored.
    pub fn complete(&mut self, token: Token, result: ActionResult) {
        if let Some(i) = self.pending.iter().position(|p| p.token == token.0) {
            let p = self.pending.remove(i).expect("index in range");
            self.resolve(p.kind, result);
        }
    }

    /// Sends a STATUSTEXT (split into chunks of 50 bytes if longer). The same text sent again
    /// within 0.5 s is dropped, so that a refusal reported both by an event and by an
    /// acknowledgement reaches the pilot once.
    pub fn statustext(&mut self, severity: Severity, text: &str) {
        if let Some((t, at)) = &self.last_text {
            if t == text && (self.now_s - at).abs() < 0.5 {
                return;
            }
        }
        self.last_text = Some((text.to_string(), self.now_s));
        let bytes = text.as_bytes();
        if bytes.len() <= 50 {
            self.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: text.into(),
                id: 0,
                chunk_seq: 0,
            }));
            return;
        }
        self.text_id = self.text_id.wrapping_add(1).max(1);
        let mut start = 0;
        let mut seq = 0u8;
        while start <= bytes.len() {
            let mut end = (start + 50).min(bytes.len());
            while end > start && !text.is_char_boundary(end) {
                end -= 1;
            }
            self.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: text[start..end].into(),
                id: self.text_id,
                chunk_seq: seq,
            }));
            // A final chunk of exactly 50 bytes carries no terminator: send an empty one.
            if end - start < 50 {
                break;
            }
            start = end;
            seq = seq.wrapping_add(1);
        }
    }

    /// Reports what happened in one controller update: mode changes and refusals (STATUSTEXT,
    /// and the answer to a pending mode request), reached items (MISSION_ITEM_REACHED),
    /// mission completion and disarming (STATUSTEXT).
    pub fn note_events(&mut self, now_s: f64, events: &Events) {
        self.now_s = now_s;
        if let Some((from, to, reason)) = events.mode_changed {
            let severity = if reason == ModeReason::Requested {
                Severity::MAV_SEVERITY_INFO
            } else {
                Severity::MAV_SEVERITY_WARNING
            };
            self.statustext(
                severity,
                &format!("mode {} -> {} ({})", from.name(), to.name(), reason.text()),
            );
            self.resolve_mode(to, ActionResult::Accepted);
        }
        if let Some((mode, reason)) = events.refused {
            let text = refusal_text(mode, reason.text());
            self.statustext(Severity::MAV_SEVERITY_WARNING, &text);
            self.resolve_mode(mode, ActionResult::Denied(reason.text().to_string()));
        }
        if let Some(seq) = events.waypoint_reached {
            self.push(MavMessage::MISSION_ITEM_REACHED(
                MISSION_ITEM_REACHED_DATA { seq },
            ));
        }
        if events.mission_complete {
            self.statustext(Severity::MAV_SEVERITY_INFO, "mission complete");
        }
        if events.disarmed {
            self.statustext(Severity::MAV_SEVERITY_INFO, "landed and disarmed");
        }
    }

    fn resolve_mode(&mut self, mode: FlightMode, result: ActionResult) {
        while let Some(i) = self
            .pending
            .iter()
            .position(|p| matches!(&p.kind, AckKind::Command { mode: Some(m), .. } if *m == mode))
        {
            let p = self.pending.remove(i).expect("index in range");
            self.resolve(p.kind, result.clone());
        }
    }

    fn resolve(&mut self, kind: AckKind, result: ActionResult) {
        match kind {
            AckKind::Command { cmd, to, what, .. } => {
                self.ack(cmd, ok_result(&result), to);
                if let ActionResult::Denied(r) | ActionResult::Failed(r) = &result {
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!("{what} refused: {r}"),
                    );
                }
            }
            AckKind::Mission { to, commit } => match result {
                ActionResult::Accepted => {
                    self.mission = commit;
                    self.stats.missions_accepted += 1;
                    self.mission_ack(to, MavMissionResult::MAV_MISSION_ACCEPTED);
                }
                ActionResult::Denied(r) => {
                    self.stats.mission_failures += 1;
                    self.mission_ack(to, MavMissionResult::MAV_MISSION_DENIED);
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!("mission refused: {r}"),
                    );
                }
                ActionResult::Failed(r) => {
                    self.stats.mission_failures += 1;
                    self.mission_ack(to, MavMissionResult::MAV_MISSION_ERROR);
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!("mission failed: {r}"),
                    );
                }
            },
        }
    }

    /// Feeds one received datagram (any number of frames). `now_s` is simulated time.
    pub fn receive(&mut self, now_s: f64, datagram: &[u8]) {
        self.now_s = now_s;
        let mut decoded = Vec::new();
        let mut rx = self.stats.rx;
        codec::decode_datagram(datagram, &mut rx, |d| {
            // Bound the work one datagram can cause (a 64 KiB datagram holds < 8000 frames).
            if decoded.len() < 8192 {
                decoded.push(d)
            }
        });
        self.stats.rx = rx;
        for d in decoded {
            match d {
                codec::Decoded::Message(h, m) => self.handle(h, m),
                codec::Decoded::Unparsable(h, id) => self.handle_unparsable(h, id),
            }
        }
    }

    fn handle_unparsable(&mut self, h: MavHeader, msgid: u32) {
        let from = (h.system_id as u8, h.component_id);
        // A mission item whose command or frame is not even in the dialect: fail the upload
        // now rather than let the ground station time out.
        let is_item = msgid == mavlink::dialects::common::MISSION_ITEM_INT_DATA::ID
            || msgid == mavlink::dialects::common::MISSION_ITEM_DATA::ID;
        if is_item && self.upload.as_ref().is_some_and(|u| u.partner == from) {
            let seq = self.upload.as_ref().map_or(0, |u| u.next_seq());
            self.upload = None;
            self.stats.mission_failures += 1;
            self.mission_ack(from, MavMissionResult::MAV_MISSION_ERROR);
            self.statustext(
                Severity::MAV_SEVERITY_WARNING,
                &format!("mission item {seq}: unknown command or frame"),
            );
        }
    }

    fn handle(&mut self, h: MavHeader, msg: MavMessage) {
        let from = (h.system_id as u8, h.component_id);
        if let Some(t) = msg.target_system_id() {
            if t != 0 && t != SYSTEM_ID {
                self.stats.not_for_us += 1;
                return;
            }
        }
        if let Some(c) = msg.target_component_id() {
            if c != 0 && c != COMPONENT_ID {
                self.stats.not_for_us += 1;
                return;
            }
        }
        match msg {
            MavMessage::HEARTBEAT(hb) => {
                if hb.mavtype == MavType::MAV_TYPE_GCS {
                    self.gcs_heartbeat_s = Some(self.now_s);
                }
            }
            MavMessage::SET_MODE(d) => {
                if !d
                    .base_mode
                    .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
                {
                    self.deny_now(
                        MavCmd::MAV_CMD_DO_SET_MODE,
                        from,
                        "set mode",
                        "base_mode needs MAV_MODE_FLAG_CUSTOM_MODE_ENABLED",
                    );
                } else {
                    self.request_mode(from, d.custom_mode as f64);
                }
            }
            MavMessage::COMMAND_LONG(d) => {
                let p = [
                    d.param1, d.param2, d.param3, d.param4, d.param5, d.param6, d.param7,
                ]
                .map(|v| v as f64);
                self.on_command(from, d.command, p, None);
            }
            MavMessage::COMMAND_INT(d) => {
                let p = [
                    d.param1 as f64,
                    d.param2 as f64,
                    d.param3 as f64,
                    d.param4 as f64,
                    d.x as f64,
                    d.y as f64,
                    d.z as f64,
                ];
                self.on_command(from, d.command, p, Some(d.frame));
            }
            MavMessage::MANUAL_CONTROL(d) => self.on_manual_control(d.x, d.y, d.z, d.r),
            MavMessage::MISSION_COUNT(d) => self.on_mission_count(from, d.count, d.mission_type),
            MavMessage::MISSION_ITEM_INT(d) => {
                let raw = mission::raw_from_item_int(&d);
                self.on_mission_item(from, d.seq, raw, d.mission_type);
            }
            MavMessage::MISSION_ITEM(d) => {
                let raw = mission::raw_from_item(&d);
                self.on_mission_item(from, d.seq, raw, d.mission_type);
            }
            MavMessage::MISSION_REQUEST_LIST(d) => {
                let count = if d.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
                    self.mission.len() as u16
                } else {
                    0 // no fence, no rally points
                };
                self.push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                    count,
                    target_system: from.0,
                    target_component: from.1,
                    mission_type: d.mission_type,
                    opaque_id: 0,
                }));
            }
            MavMessage::MISSION_REQUEST_INT(d) => {
                self.on_mission_request(from, d.seq, d.mission_type, true)
            }
            MavMessage::MISSION_REQUEST(d) => {
                self.on_mission_request(from, d.seq, d.mission_type, false)
            }
            MavMessage::MISSION_ACK(d) => {
                if self.upload.as_ref().is_some_and(|u| u.partner == from)
                    && d.mavtype != MavMissionResult::MAV_MISSION_ACCEPTED
                {
                    // The ground station cancelled its upload.
                    self.upload = None;
                    self.stats.mission_failures += 1;
                }
            }
            MavMessage::MISSION_CLEAR_ALL(d) => {
                if matches!(
                    d.mission_type,
                    MavMissionType::MAV_MISSION_TYPE_MISSION | MavMissionType::MAV_MISSION_TYPE_ALL
                ) {
                    self.push_action(
                        Action::ClearMission,
                        Some(AckKind::Mission {
                            to: from,
                            commit: Vec::new(),
                        }),
                    );
                } else {
                    self.mission_ack_typed(
                        from,
                        MavMissionResult::MAV_MISSION_ACCEPTED,
                        d.mission_type,
                    );
                }
            }
            MavMessage::MISSION_SET_CURRENT(d) => {
                if (d.seq as usize) < self.mission.len() {
                    self.push_action(Action::SetCurrent(d.seq), None);
                    let mut s = self.last;
                    s.mission_index = d.seq;
                    self.reported_index = Some(d.seq);
                    self.push(telemetry::mission_current(&s, self.mission.len() as u16));
                } else {
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!(
                            "mission item {} does not exist ({} items)",
                            d.seq,
                            self.mission.len()
                        ),
                    );
                }
            }
            MavMessage::PARAM_REQUEST_LIST(_) => self.params_cursor = Some(0),
            MavMessage::PARAM_REQUEST_READ(d) => {
                let found = if d.param_index >= 0 {
                    let i = d.param_index as usize;
                    (i < params::PARAMS.len()).then_some(i)
                } else {
                    param_name(&d.param_id).and_then(|n| params::find(n).map(|(i, _)| i))
                };
                match found {
                    Some(i) => self.send_param(i),
                    None => self.stats.ignored += 1,
                }
            }
            MavMessage::PARAM_SET(d) => self.on_param_set(&d.param_id, d.param_value),
            _ => self.stats.ignored += 1,
        }
    }

    fn request_mode(&mut self, from: (u8, u8), number: f64) {
        let mode = if number.fract() == 0.0 && (0.0..=255.0).contains(&number) {
            FlightMode::from_number(number as u8)
        } else {
            None
        };
        match mode {
            Some(m) => self.push_action(
                Action::SetMode(m),
                Some(AckKind::Command {
                    cmd: MavCmd::MAV_CMD_DO_SET_MODE,
                    to: from,
                    mode: Some(m),
                    what: format!("mode {}", m.name()),
                }),
            ),
            None => self.deny_now(
                MavCmd::MAV_CMD_DO_SET_MODE,
                from,
                "set mode",
                &format!("unknown mode {number} (0 manual, 1 altitude, 2 gps_fixed, 3 autonomous)"),
            ),
        }
    }

    fn on_command(&mut self, from: (u8, u8), cmd: MavCmd, p: [f64; 7], frame: Option<MavFrame>) {
        let command = |what: &str| AckKind::Command {
            cmd,
            to: from,
            mode: None,
            what: what.to_string(),
        };
        match cmd {
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                if p[0] == 1.0 {
                    self.push_action(Action::Arm, Some(command("arm")));
                } else if p[0] == 0.0 {
                    self.push_action(Action::Disarm, Some(command("disarm")));
                } else {
                    self.deny_now(
                        cmd,
                        from,
                        "arm/disarm",
                        "param1 must be 1 (arm) or 0 (disarm)",
                    );
                }
            }
            MavCmd::MAV_CMD_DO_SET_MODE => {
                if (p[0] as u32) & (MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as u32)
                    == 0
                {
                    self.deny_now(
                        cmd,
                        from,
                        "set mode",
                        "param1 needs MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 the mode number",
                    );
                } else {
                    self.request_mode(from, p[1]);
                }
            }
            MavCmd::MAV_CMD_NAV_TAKEOFF => {
                let home_alt = self.local.home().alt_m;
                let (alt, how) = if p[6].is_nan() {
                    (self.cfg.default_takeoff_alt_m, "default")
                } else {
                    match frame {
                        Some(
                            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
                            | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                        ) => (p[6], "relative"),
                        Some(MavFrame::MAV_FRAME_LOCAL_ENU) => (p[6], "local ENU"),
                        Some(MavFrame::MAV_FRAME_LOCAL_NED) => (-p[6], "local NED"),
                        _ => (p[6] - home_alt, "AMSL"),
                    }
                };
                if (MIN_TAKEOFF_ALT_M..=MAX_TAKEOFF_ALT_M).contains(&alt) {
                    self.push_action(Action::Takeoff { alt_m: alt }, Some(command("takeoff")));
                } else {
                    self.deny_now(
                        cmd,
                        from,
                        "takeoff",
                        &format!(
                            "altitude {} ({how}) is {alt:.1} m above home (at {home_alt:.1} m \
                             AMSL), expected {MIN_TAKEOFF_ALT_M}..{MAX_TAKEOFF_ALT_M} m",
                            p[6]
                        ),
                    );
                }
            }
            MavCmd::MAV_CMD_NAV_LAND => self.push_action(Action::Land, Some(command("land"))),
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH => {
                self.push_action(Action::ReturnToLaunch, Some(command("return to launch")))
            }
            MavCmd::MAV_CMD_MISSION_START => {
                self.push_action(Action::MissionStart, Some(command("mission start")))
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE => {
                let id = p[0];
                if id == AUTOPILOT_VERSION_DATA::ID as f64 {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    self.push(autopilot_version());
                } else if id == mavlink::dialects::common::HOME_POSITION_DATA::ID as f64 {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    self.push(telemetry::home_position(&self.last));
                } else if id == mavlink::dialects::common::HEARTBEAT_DATA::ID as f64 {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    self.push(telemetry::heartbeat(&self.last));
                } else {
                    self.ack(cmd, MavResult::MAV_RESULT_UNSUPPORTED, from);
                }
            }
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
                self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                self.push(autopilot_version());
            }
            _ => {
                self.stats.ignored += 1;
                self.ack(cmd, MavResult::MAV_RESULT_UNSUPPORTED, from);
            }
        }
    }

    fn on_manual_control(&mut self, x: i16, y: i16, z: i16, r: i16) {
        // INT16_MAX marks an axis as invalid: keep its previous value.
        let axis = |v: i16, prev: Real| -> Real {
            if v == i16::MAX {
                prev
            } else {
                (v as Real / 1000.0).clamp(-1.0, 1.0)
            }
        };
        let s = self.sticks;
        self.sticks = Sticks {
            pitch: axis(x, s.pitch),
            roll: axis(y, s.roll),
            throttle: if z == i16::MAX {
                s.throttle
            } else {
                (z as Real / 1000.0).clamp(0.0, 1.0)
            },
            yaw: axis(r, s.yaw),
            valid: true,
        };
        self.sticks_time_s = Some(self.now_s);
        // Coalesce: only the newest sticks wait in the queue.
        if let Some(PendingAction {
            action: Action::Sticks(old),
            ..
        }) = self.actions.back_mut()
        {
            *old = self.sticks;
            return;
        }
        self.push_action(Action::Sticks(self.sticks), None);
    }

    fn request_item(&mut self) {
        let Some(up) = &self.upload else { return };
        let (seq, to, use_int) = (up.next_seq(), up.partner, up.use_int);
        if use_int {
            self.push(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: to.0,
                target_component: to.1,
                mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            }));
        } else {
            self.push(MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
                seq,
                target_system: to.0,
                target_component: to.1,
                mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            }));
        }
    }

    fn on_mission_count(&mut self, from: (u8, u8), count: u16, mission_type: MavMissionType) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            self.mission_ack_typed(
                from,
                MavMissionResult::MAV_MISSION_UNSUPPORTED,
                mission_type,
            );
            return;
        }
        if self.upload.as_ref().is_some_and(|u| u.partner != from) {
            // Busy with another ground station's upload.
            self.mission_ack(from, MavMissionResult::MAV_MISSION_DENIED);
            return;
        }
        if count as usize > MAX_MISSION_ITEMS {
            self.upload = None;
            self.stats.mission_failures += 1;
            self.mission_ack(from, MavMissionResult::MAV_MISSION_NO_SPACE);
            self.statustext(
                Severity::MAV_SEVERITY_WARNING,
                &format!("mission of {count} items refused: at most {MAX_MISSION_ITEMS}"),
            );
            return;
        }
        if count == 0 {
            self.upload = None;
            self.push_action(
                Action::ClearMission,
                Some(AckKind::Mission {
                    to: from,
                    commit: Vec::new(),
                }),
            );
            return;
        }
        self.upload = Some(mission::Upload {
            partner: from,
            count,
            raw: Vec::with_capacity(count as usize),
            items: Vec::with_capacity(count as usize),
            deadline_s: self.now_s + self.cfg.mission_retry_s,
            retries: 0,
            use_int: true,
        });
        self.request_item();
    }

    fn on_mission_item(
        &mut self,
        from: (u8, u8),
        seq: u16,
        raw: RawItem,
        mission_type: MavMissionType,
    ) {
        let Some(up) = self.upload.as_mut().filter(|u| u.partner == from) else {
            self.stats.ignored += 1;
            return;
        };
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            self.stats.ignored += 1;
            return;
        }
        let next = up.next_seq();
        if seq != next {
            // A duplicate (our request was repeated) or a skipped item: ask for the one wanted.
            if seq > next {
                self.request_item();
            }
            return;
        }
        let prev_xy = match up.items.last() {
            Some(i) if i.kind != ItemKind::ReturnToLaunch => [i.target.x as f64, i.target.y as f64],
            _ => [0.0, 0.0],
        };
        match mission_file::item_from_raw(&raw, &self.local, prev_xy) {
            Err(problem) => {
                self.upload = None;
                self.stats.mission_failures += 1;
                self.mission_ack(from, mission::mission_result(problem.kind));
                self.statustext(
                    Severity::MAV_SEVERITY_WARNING,
                    &format!("mission item {seq}: {problem}"),
                );
            }
            Ok(item) => {
                up.raw.push(raw);
                up.items.push(item);
                up.retries = 0;
                up.deadline_s = self.now_s + self.cfg.mission_retry_s;
                if up.raw.len() == up.count as usize {
                    let up = self.upload.take().expect("upload in progress");
                    self.push_action(
                        Action::SetMission(up.items),
                        Some(AckKind::Mission {
                            to: from,
                            commit: up.raw,
                        }),
                    );
                } else {
                    self.request_item();
                }
            }
        }
    }

    fn on_mission_request(
        &mut self,
        from: (u8, u8),
        seq: u16,
        mission_type: MavMissionType,
        int: bool,
    ) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION
            || seq as usize >= self.mission.len()
        {
            self.mission_ack_typed(
                from,
                MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                mission_type,
            );
            return;
        }
        let raw = self.mission[seq as usize];
        let current = seq == self.last.mission_index;
        if int {
            self.push(MavMessage::MISSION_ITEM_INT(mission::item_int(
                &raw, seq, from, current,
            )));
        } else {
            self.push(MavMessage::MISSION_ITEM(mission::item_float(
                &raw, seq, from, current,
            )));
        }
    }

    fn send_param(&mut self, index: usize) {
        let spec = &params::PARAMS[index];
        self.push(MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: spec.get(&self.controller),
            param_count: params::PARAMS.len() as u16,
            param_index: index as u16,
            param_id: spec.name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
    }

    fn on_param_set(&mut self, id: &[u8; 16], value: f32) {
        let Some((index, spec)) = param_name(id).and_then(params::find) else {
            self.stats.ignored += 1;
            let shown =
                String::from_utf8_lossy(id.split(|b| *b == 0).next().unwrap_or(&[])).into_owned();
            self.statustext(
                Severity::MAV_SEVERITY_WARNING,
                &format!("unknown parameter {shown}"),
            );
            return;
        };
        match params::set(&mut self.controller, spec.name, value) {
            Ok(stored) => {
                self.send_param(index);
                self.push_action(
                    Action::SetParam {
                        name: spec.name,
                        value: stored,
                        config: Box::new(self.controller),
                    },
                    None,
                );
            }
            Err(reason) => {
                // Tell the ground station the value actually in force.
                self.send_param(index);
                self.statustext(Severity::MAV_SEVERITY_WARNING, &reason);
            }
        }
    }

    fn push_action(&mut self, action: Action, ack: Option<AckKind>) {
        if self.actions.len() >= self.cfg.max_actions
            || self.pending.len() >= 4 * self.cfg.max_actions
        {
            self.stats.actions_dropped += 1;
            match ack {
                Some(AckKind::Command { cmd, to, .. }) => {
                    self.ack(cmd, MavResult::MAV_RESULT_TEMPORARILY_REJECTED, to)
                }
                Some(AckKind::Mission { to, .. }) => {
                    self.stats.mission_failures += 1;
                    self.mission_ack(to, MavMissionResult::MAV_MISSION_ERROR)
                }
                None => {}
            }
            return;
        }
        let token = self.next_token;
        self.next_token = self.next_token.wrapping_add(1).max(1);
        if let Some(kind) = ack {
            self.pending.push_back(Pending {
                token,
                kind,
                created_s: self.now_s,
                taken: false,
            });
        }
        self.actions.push_back(PendingAction {
            token: Token(token),
            action,
        });
    }

    fn deny_now(&mut self, cmd: MavCmd, to: (u8, u8), what: &str, reason: &str) {
        self.ack(cmd, MavResult::MAV_RESULT_DENIED, to);
        self.statustext(
            Severity::MAV_SEVERITY_WARNING,
            &format!("{what} refused: {reason}"),
        );
    }

    fn ack(&mut self, command: MavCmd, result: MavResult, to: (u8, u8)) {
        self.push(MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command,
            result,
            progress: 0,
            result_param2: 0,
            target_system: to.0,
            target_component: to.1,
        }));
    }

    fn mission_ack(&mut self, to: (u8, u8), result: MavMissionResult) {
        self.mission_ack_typed(to, result, MavMissionType::MAV_MISSION_TYPE_MISSION);
    }

    fn mission_ack_typed(&mut self, to: (u8, u8), result: MavMissionResult, t: MavMissionType) {
        self.push(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: to.0,
            target_component: to.1,
            mavtype: result,
            mission_type: t,
            opaque_id: 0,
        }));
    }

    fn push(&mut self, msg: MavMessage) {
        if self.out.len() >= self.cfg.max_outgoing {
            self.stats.frames_dropped += 1;
            return;
        }
        match self.enc.encode(&msg) {
            Some(f) => {
                self.out.push_back(f);
                self.stats.frames_queued += 1;
            }
            None => self.stats.frames_dropped += 1,
        }
    }

    /// One engine tick: answers actions the engine took, resolves pending mode requests from
    /// `snapshot`, runs mission-upload timeouts, streams parameters, and sends the telemetry
    /// that is due. Call it at least at the highest stream rate (≥ 50 Hz is plenty).
    pub fn tick(&mut self, snapshot: &VehicleSnapshot) {
        let now = snapshot.time_s;
        self.now_s = now;
        self.last = *snapshot;
        if snapshot.home != self.local.home() {
            if let Ok(l) = LocalFrame::new(snapshot.home) {
                self.local = l;
            }
        }
        self.resolve_pending(snapshot);
        self.mission_timeouts();
        if let Some(c) = self.params_cursor {
            let end = (c + self.cfg.params_per_tick.max(1)).min(params::PARAMS.len());
            for i in c..end {
                self.send_param(i);
            }
            self.params_cursor = (end < params::PARAMS.len()).then_some(end);
        }
        if !self.mission.is_empty() && self.reported_index != Some(snapshot.mission_index) {
            self.reported_index = Some(snapshot.mission_index);
            self.push(telemetry::mission_current(
                snapshot,
                self.mission.len() as u16,
            ));
        }
        let now_us = crate::ulog::micros(now);
        let mut due = [false; 9];
        self.sched.due(now_us, |s| {
            due[telemetry::Stream::ALL
                .iter()
                .position(|x| *x == s)
                .unwrap_or(0)] = true;
        });
        for (i, s) in telemetry::Stream::ALL.iter().enumerate() {
            if !due[i] {
                continue;
            }
            let msg = match s {
                telemetry::Stream::Heartbeat => telemetry::heartbeat(snapshot),
                telemetry::Stream::SysStatus => {
                    let rx = &self.stats.rx;
                    let total = rx.messages + rx.bad_crc + rx.unparsable + rx.unknown_messages;
                    let frac = if total == 0 {
                        0.0
                    } else {
                        (total - rx.messages) as f64 / total as f64
                    };
                    telemetry::sys_status(snapshot, frac)
                }
                telemetry::Stream::Attitude => telemetry::attitude(snapshot),
                telemetry::Stream::LocalPosition => telemetry::local_position(snapshot),
                telemetry::Stream::GlobalPosition => {
                    telemetry::global_position(snapshot, &self.local)
                }
                telemetry::Stream::GpsRaw => telemetry::gps_raw(snapshot, &self.local),
                telemetry::Stream::VfrHud => telemetry::vfr_hud(snapshot, &self.local),
                telemetry::Stream::ExtendedSysState => telemetry::extended_sys_state(snapshot),
                telemetry::Stream::MissionCurrent => {
                    telemetry::mission_current(snapshot, self.mission.len() as u16)
                }
            };
            self.push(msg);
        }
    }

    fn resolve_pending(&mut self, s: &VehicleSnapshot) {
        let timeout = self.cfg.ack_timeout_s;
        let mut i = 0;
        while i < self.pending.len() {
            let p = &self.pending[i];
            let age = s.time_s - p.created_s;
            let decision = match &p.kind {
                AckKind::Command { mode: Some(m), .. } if p.taken => {
                    if s.mode == *m || s.intended_mode == *m {
                        Some(ActionResult::Accepted)
                    } else if age > timeout {
                        Some(ActionResult::Failed(format!(
                            "not confirmed within {timeout} s"
                        )))
                    } else {
                        None
                    }
                }
                _ if p.taken => Some(ActionResult::Accepted),
                _ if age > timeout => Some(ActionResult::Failed(String::new())),
                _ => None,
            };
            let Some(result) = decision else {
                i += 1;
                continue;
            };
            let p = self.pending.remove(i).expect("index in range");
            if !p.taken {
                // The engine never took it: withdraw it and say so.
                self.actions.retain(|a| a.token.0 != p.token);
                self.stats.actions_dropped += 1;
                match p.kind {
                    AckKind::Command { cmd, to, .. } => {
                        self.ack(cmd, MavResult::MAV_RESULT_TEMPORARILY_REJECTED, to)
                    }
                    AckKind::Mission { to, .. } => {
                        self.stats.mission_failures += 1;
                        self.mission_ack(to, MavMissionResult::MAV_MISSION_ERROR)
                    }
                }
            } else {
                self.resolve(p.kind, result);
            }
        }
    }

    fn mission_timeouts(&mut self) {
        let Some(up) = self.upload.as_mut() else {
            return;
        };
        if self.now_s < up.deadline_s {
            return;
        }
        if up.retries < self.cfg.mission_max_retries {
            up.retries += 1;
            up.deadline_s = self.now_s + self.cfg.mission_retry_s;
            self.request_item();
        } else {
            let (to, seq) = (up.partner, up.next_seq());
            self.upload = None;
            self.stats.mission_failures += 1;
            self.mission_ack(to, MavMissionResult::MAV_MISSION_OPERATION_CANCELLED);
            self.statustext(
                Severity::MAV_SEVERITY_WARNING,
                &format!("mission upload timed out waiting for item {seq}"),
            );
        }
    }
}

/// The text of a mode refusal, shared by the event and acknowledgement paths.
fn refusal_text(mode: FlightMode, reason: &str) -> String {
    format!("mode {} refused: {reason}", mode.name())
}

fn param_name(id: &[u8; 16]) -> Option<&str> {
    let end = id.iter().position(|b| *b == 0).unwrap_or(16);
    std::str::from_utf8(&id[..end]).ok()
}

/// AUTOPILOT_VERSION: capabilities MISSION_INT, MISSION_FLOAT, COMMAND_INT, PARAM_FLOAT,
/// MAVLINK2; flight software version = this crate's version (major.minor.patch, type 255
/// "official").
fn autopilot_version() -> MavMessage {
    let v = |s: &str| s.parse::<u32>().unwrap_or(0) & 0xff;
    let sw = (v(env!("CARGO_PKG_VERSION_MAJOR")) << 24)
        | (v(env!("CARGO_PKG_VERSION_MINOR")) << 16)
        | (v(env!("CARGO_PKG_VERSION_PATCH")) << 8)
        | 0xff;
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        uid: 1,
        flight_sw_version: sw,
        middleware_sw_version: 0,
        os_sw_version: 0,
        board_version: 0,
        vendor_id: 0,
        product_id: 0,
        flight_custom_version: [0; 8],
        middleware_custom_version: [0; 8],
        os_custom_version: [0; 8],
        uid2: [0; 18],
    })
}
