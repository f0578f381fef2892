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
//! Identity: system 1, component 1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4; the flight mode is
//! HEARTBEAT's `custom_mode` in PX4's encoding ([`px4_mode`]), so that MAVSDK, MAVProxy and
//! QGroundControl name and switch it.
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

mod action;
pub mod codec;
mod commands;
pub mod mission;
pub mod params;
pub mod px4_mode;
pub mod session;
pub mod telemetry;
pub mod transport;

#[cfg(test)]
mod tests;

use std::collections::VecDeque;

use mavlink::{
    dialects::common::{
        MavCmd, MavMessage, MavMissionResult, MavMissionType, MavModeFlag, MavParamType, MavResult,
        MavType, COMMAND_ACK_DATA, MISSION_ITEM_REACHED_DATA, PARAM_VALUE_DATA, STATUSTEXT_DATA,
    },
    MavHeader, Message,
};
use supertwist_control::{ControllerConfig, Events, FlightMode, MissionItem, ModeReason, Sticks};

use crate::{
    frames::LocalFrame,
    mission_file::{self, RawItem},
};

pub use action::{
    Action, ActionResult, ItemNumbers, LinkConfig, LinkStats, PendingAction, Token, COMPONENT_ID,
    MAX_TAKEOFF_ALT_M, MIN_TAKEOFF_ALT_M, SYSTEM_ID,
};
pub use codec::{Frame, RxCounters};
pub use mavlink::dialects::common::MavSeverity as Severity;
pub use telemetry::{StreamRates, VehicleSnapshot};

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
    missions: mission::MissionProtocol,
    effects: Vec<mission::Effect>,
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
    /// The custom_mode last reported in CURRENT_MODE (sent again on every change).
    reported_mode: Option<u32>,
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
        let missions = mission::MissionProtocol::new(cfg.mission_retry_s, cfg.mission_max_retries);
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
            missions,
            effects: Vec::new(),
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
            reported_mode: None,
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
        self.missions.stored()
    }

    /// Sets the mission a ground station downloads, e.g. one read from a file with
    /// [`crate::mission_file::load_mission_file`] (its `raw` items). Does not create an
    /// [`Action`]: the engine loads the controller itself. At most [`supertwist_control::MAX_MISSION_ITEMS`] are
    /// kept.
    pub fn set_mission(&mut self, raw: &[RawItem]) {
        self.missions.store(raw);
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
            AckKind::Mission { to, commit } => match &result {
                ActionResult::Accepted => {
                    self.missions.commit(commit);
                    self.stats.missions_accepted += 1;
                    self.mission_ack(to, MavMissionResult::MAV_MISSION_ACCEPTED);
                }
                ActionResult::Denied(r) | ActionResult::Failed(r) => {
                    let (ack, what) = if matches!(&result, ActionResult::Denied(_)) {
                        (MavMissionResult::MAV_MISSION_DENIED, "refused")
                    } else {
                        (MavMissionResult::MAV_MISSION_ERROR, "failed")
                    };
                    self.stats.mission_failures += 1;
                    self.mission_ack(to, ack);
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!("mission {what}: {r}"),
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
        if mission::is_item_message(msgid) {
            let from = (h.system_id as u8, h.component_id);
            self.missions.unparsable_item(from, &mut self.effects);
            self.apply_effects();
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
                    self.request_mode(
                        from,
                        ((d.custom_mode >> 16) & 0xff) as f64,
                        (d.custom_mode >> 24) as f64,
                    );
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
            m @ (MavMessage::MISSION_COUNT(_)
            | MavMessage::MISSION_ITEM_INT(_)
            | MavMessage::MISSION_ITEM(_)
            | MavMessage::MISSION_REQUEST_LIST(_)
            | MavMessage::MISSION_REQUEST_INT(_)
            | MavMessage::MISSION_REQUEST(_)
            | MavMessage::MISSION_ACK(_)
            | MavMessage::MISSION_CLEAR_ALL(_)) => self.on_mission_message(from, m),
            MavMessage::MISSION_SET_CURRENT(d) => {
                if (d.seq as usize) < self.missions.stored().len() {
                    self.push_action(Action::SetCurrent(d.seq), None);
                    let mut s = self.last;
                    s.mission_index = d.seq;
                    self.reported_index = Some(d.seq);
                    self.push(telemetry::mission_current(
                        &s,
                        self.missions.stored().len() as u16,
                    ));
                } else {
                    self.statustext(
                        Severity::MAV_SEVERITY_WARNING,
                        &format!(
                            "mission item {} does not exist ({} items)",
                            d.seq,
                            self.missions.stored().len()
                        ),
                    );
                }
            }
            MavMessage::PARAM_REQUEST_LIST(_) => self.params_cursor = Some(0),
            MavMessage::PARAM_REQUEST_READ(d) => {
                let found = if d.param_index >= 0 {
                    let i = d.param_index as usize;
                    (i < param_count()).then_some(i)
                } else {
                    param_name(&d.param_id).and_then(|n| {
                        if n == TAKEOFF_ALT_PARAM {
                            Some(params::PARAMS.len())
                        } else {
                            params::find(n).map(|(i, _)| i)
                        }
                    })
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

    fn send_param(&mut self, index: usize) {
        let (value, name) = match params::PARAMS.get(index) {
            Some(spec) => (spec.get(&self.controller), spec.name),
            None => (self.cfg.default_takeoff_alt_m as f32, TAKEOFF_ALT_PARAM),
        };
        self.push(MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: value,
            param_count: param_count() as u16,
            param_index: index as u16,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
    }

    /// The take-off altitude of a NAV_TAKEOFF without one (param7 NaN) and of AUTO.TAKEOFF, m
    /// above home: [`LinkConfig::default_takeoff_alt_m`], or as last set by `MIS_TAKEOFF_ALT`.
    pub(super) fn takeoff_alt_m(&self) -> f64 {
        self.cfg.default_takeoff_alt_m
    }

    fn on_param_set(&mut self, id: &[u8; 16], value: f32) {
        if param_name(id) == Some(TAKEOFF_ALT_PARAM) {
            let v = value as f64;
            if (MIN_TAKEOFF_ALT_M..=MAX_TAKEOFF_ALT_M).contains(&v) {
                self.cfg.default_takeoff_alt_m = v;
            } else {
                self.statustext(
                    Severity::MAV_SEVERITY_WARNING,
                    &format!(
                        "{TAKEOFF_ALT_PARAM}: {value} m is outside \
                         {MIN_TAKEOFF_ALT_M}..{MAX_TAKEOFF_ALT_M} m"
                    ),
                );
            }
            self.send_param(params::PARAMS.len());
            return;
        }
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
        self.push(mission::ack(
            to,
            result,
            MavMissionType::MAV_MISSION_TYPE_MISSION,
        ));
    }

    fn on_mission_message(&mut self, from: (u8, u8), msg: MavMessage) {
        let cx = mission::Context {
            now_s: self.now_s,
            local: &self.local,
            current: self.last.mission_index,
        };
        self.missions.handle(cx, from, msg, &mut self.effects);
        self.apply_effects();
    }

    /// Applies what the mission protocol asked for, in order.
    fn apply_effects(&mut self) {
        let mut effects = std::mem::take(&mut self.effects);
        for e in effects.drain(..) {
            match e {
                mission::Effect::Send(msg) => self.push(msg),
                mission::Effect::Warn(text) => {
                    self.statustext(Severity::MAV_SEVERITY_WARNING, &text)
                }
                mission::Effect::Failed => self.stats.mission_failures += 1,
                mission::Effect::Ignored => self.stats.ignored += 1,
                mission::Effect::Commit {
                    to,
                    items,
                    numbers,
                    raw,
                } => self.push_action(
                    Action::SetMission(items, numbers),
                    Some(AckKind::Mission { to, commit: raw }),
                ),
                mission::Effect::Clear { to } => self.push_action(
                    Action::ClearMission,
                    Some(AckKind::Mission {
                        to,
                        commit: Vec::new(),
                    }),
                ),
            }
        }
        self.effects = effects;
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
        self.missions.tick(now, &mut self.effects);
        self.apply_effects();
        if let Some(c) = self.params_cursor {
            let end = (c + self.cfg.params_per_tick.max(1)).min(param_count());
            for i in c..end {
                self.send_param(i);
            }
            self.params_cursor = (end < param_count()).then_some(end);
        }
        if !self.missions.stored().is_empty() && self.reported_index != Some(snapshot.mission_index)
        {
            self.reported_index = Some(snapshot.mission_index);
            self.push(telemetry::mission_current(
                snapshot,
                self.missions.stored().len() as u16,
            ));
        }
        let mode = px4_mode::Px4Mode::reported(snapshot.mode, snapshot.task).custom_mode();
        if self.reported_mode != Some(mode) {
            // (The first tick's is the stream's own.)
            if self.reported_mode.is_some() {
                self.push(telemetry::current_mode(snapshot));
            }
            self.reported_mode = Some(mode);
        }
        let now_us = crate::ulog::micros(now);
        let mut due = [false; telemetry::Stream::ALL.len()];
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
            if let Some(msg) = self.stream_message(*s) {
                self.push(msg);
            }
        }
    }

    /// The message of one telemetry stream, now (`None`: nothing to send, e.g. no battery).
    fn stream_message(&self, s: telemetry::Stream) -> Option<MavMessage> {
        let snapshot = &self.last;
        if s == telemetry::Stream::BatteryStatus {
            return telemetry::battery_status(snapshot);
        }
        Some(match s {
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
            telemetry::Stream::GlobalPosition => telemetry::global_position(snapshot, &self.local),
            telemetry::Stream::GpsRaw => telemetry::gps_raw(snapshot, &self.local),
            telemetry::Stream::VfrHud => telemetry::vfr_hud(snapshot, &self.local),
            telemetry::Stream::ExtendedSysState => telemetry::extended_sys_state(snapshot),
            telemetry::Stream::MissionCurrent => {
                telemetry::mission_current(snapshot, self.missions.stored().len() as u16)
            }
            telemetry::Stream::BatteryStatus => return telemetry::battery_status(snapshot),
            telemetry::Stream::CurrentMode => telemetry::current_mode(snapshot),
        })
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
}

/// The text of a mode refusal, shared by the event and acknowledgement paths.
fn refusal_text(mode: FlightMode, reason: &str) -> String {
    format!("mode {} refused: {reason}", mode.name())
}

/// The link's own parameter, after the controller's [`params::PARAMS`]: the take-off altitude,
/// m above home, under PX4's name (MAVSDK's `set_takeoff_altitude` sets it on a PX4 vehicle).
pub const TAKEOFF_ALT_PARAM: &str = "MIS_TAKEOFF_ALT";

/// Parameters a ground station sees: the controller's and [`TAKEOFF_ALT_PARAM`].
fn param_count() -> usize {
    params::PARAMS.len() + 1
}

fn param_name(id: &[u8; 16]) -> Option<&str> {
    let end = id.iter().position(|b| *b == 0).unwrap_or(16);
    std::str::from_utf8(&id[..end]).ok()
}
