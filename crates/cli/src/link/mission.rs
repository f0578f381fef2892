//! The MAVLink mission protocol, vehicle side: wire items (MISSION_ITEM_INT, MISSION_ITEM) ↔
//! [`RawItem`], and the upload/download state machine ([`MissionProtocol`]: MISSION_COUNT,
//! item requests with retries and timeouts, MISSION_ACK, downloads, MISSION_CLEAR_ALL).
//!
//! The state machine knows nothing of the link's queues: each call appends [`Effect`]s (a
//! message to send, a warning for the pilot, a mission for the engine, a counter to bump) that
//! [`crate::link::Link`] applies in order.
//!
//! Wire encodings (MAVLink's definitions): in MISSION_ITEM_INT, x/y are degrees × 10⁷ in global
//! frames and metres × 10⁴ in local frames; in MISSION_ITEM they are plain floats (degrees or
//! metres). A mission is stored as the [`RawItem`]s received, so that a download returns exactly
//! what was uploaded.

// The legacy MISSION_ITEM and MISSION_REQUEST are deprecated in the MAVLink XML but still sent
// by pymavlink helpers and older ground stations: this vehicle accepts them on purpose.
#![allow(deprecated)]
// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

use super::ItemNumbers;
use mavlink::{
    dialects::common::{
        MavCmd, MavFrame, MavMessage, MavMissionResult, MavMissionType, MISSION_ACK_DATA,
        MISSION_COUNT_DATA, MISSION_ITEM_DATA, MISSION_ITEM_INT_DATA, MISSION_REQUEST_DATA,
        MISSION_REQUEST_INT_DATA,
    },
    MessageData,
};
use supertwist_control::{ItemKind, MissionItem, MAX_MISSION_ITEMS};

use crate::{
    frames::LocalFrame,
    mission_file::{self, ProblemKind, RawItem},
};

fn is_global(frame: u8) -> bool {
    matches!(frame, 0 | 3 | 5 | 6 | 10 | 11)
}

fn is_local(frame: u8) -> bool {
    matches!(frame, 1 | 4 | 7 | 20 | 21)
}

/// RawItem of a MISSION_ITEM_INT.
pub fn raw_from_item_int(m: &MISSION_ITEM_INT_DATA) -> RawItem {
    let frame = m.frame as u8;
    let (x, y) = if is_global(frame) {
        (m.x as f64 * 1e-7, m.y as f64 * 1e-7)
    } else if is_local(frame) {
        (m.x as f64 * 1e-4, m.y as f64 * 1e-4)
    } else {
        (m.x as f64, m.y as f64)
    };
    RawItem {
        command: m.command as u16,
        frame,
        params: [
            m.param1 as f64,
            m.param2 as f64,
            m.param3 as f64,
            m.param4 as f64,
        ],
        x,
        y,
        z: m.z as f64,
    }
}

/// RawItem of a (float) MISSION_ITEM.
pub fn raw_from_item(m: &MISSION_ITEM_DATA) -> RawItem {
    RawItem {
        command: m.command as u16,
        frame: m.frame as u8,
        params: [
            m.param1 as f64,
            m.param2 as f64,
            m.param3 as f64,
            m.param4 as f64,
        ],
        x: m.x as f64,
        y: m.y as f64,
        z: m.z as f64,
    }
}

/// The MavFrame of a frame number this vehicle stores (the ones `mission_file` accepts, plus
/// terrain so that a refusal can name it); `None` for others.
pub fn mav_frame(frame: u8) -> Option<MavFrame> {
    Some(match frame {
        0 => MavFrame::MAV_FRAME_GLOBAL,
        1 => MavFrame::MAV_FRAME_LOCAL_NED,
        2 => MavFrame::MAV_FRAME_MISSION,
        3 => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
        4 => MavFrame::MAV_FRAME_LOCAL_ENU,
        5 => MavFrame::MAV_FRAME_GLOBAL_INT,
        6 => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        10 => MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT,
        11 => MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
        _ => return None,
    })
}

/// The MavCmd of a supported mission command number.
pub fn mav_cmd(command: u16) -> Option<MavCmd> {
    Some(match command {
        16 => MavCmd::MAV_CMD_NAV_WAYPOINT,
        20 => MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
        21 => MavCmd::MAV_CMD_NAV_LAND,
        22 => MavCmd::MAV_CMD_NAV_TAKEOFF,
        _ => return None,
    })
}

fn scaled(v: f64, scale: f64) -> i32 {
    let s = (v * scale).round();
    if s.is_nan() {
        0
    } else {
        s.clamp(i32::MIN as f64, i32::MAX as f64) as i32
    }
}

/// MISSION_ITEM_INT of a stored item (seq, targets and `current` filled by the caller's
/// arguments). Items are only stored after [`crate::mission_file::item_from_raw`] accepted them,
/// so their command and frame are known; anything else is written as a waypoint in frame
/// GLOBAL (not expected).
pub fn item_int(raw: &RawItem, seq: u16, target: (u8, u8), current: bool) -> MISSION_ITEM_INT_DATA {
    let frame = mav_frame(raw.frame).unwrap_or(MavFrame::MAV_FRAME_GLOBAL);
    let (x, y) = if is_global(raw.frame) {
        (scaled(raw.x, 1e7), scaled(raw.y, 1e7))
    } else if is_local(raw.frame) {
        (scaled(raw.x, 1e4), scaled(raw.y, 1e4))
    } else {
        (scaled(raw.x, 1.0), scaled(raw.y, 1.0))
    };
    MISSION_ITEM_INT_DATA {
        param1: raw.params[0] as f32,
        param2: raw.params[1] as f32,
        param3: raw.params[2] as f32,
        param4: raw.params[3] as f32,
        x,
        y,
        z: raw.z as f32,
        seq,
        command: mav_cmd(raw.command).unwrap_or(MavCmd::MAV_CMD_NAV_WAYPOINT),
        target_system: target.0,
        target_component: target.1,
        frame,
        current: current as u8,
        autocontinue: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    }
}

/// MISSION_ITEM (float) of a stored item, for ground stations that ask with MISSION_REQUEST.
pub fn item_float(raw: &RawItem, seq: u16, target: (u8, u8), current: bool) -> MISSION_ITEM_DATA {
    MISSION_ITEM_DATA {
        param1: raw.params[0] as f32,
        param2: raw.params[1] as f32,
        param3: raw.params[2] as f32,
        param4: raw.params[3] as f32,
        x: raw.x as f32,
        y: raw.y as f32,
        z: raw.z as f32,
        seq,
        command: mav_cmd(raw.command).unwrap_or(MavCmd::MAV_CMD_NAV_WAYPOINT),
        target_system: target.0,
        target_component: target.1,
        frame: mav_frame(raw.frame).unwrap_or(MavFrame::MAV_FRAME_GLOBAL),
        current: current as u8,
        autocontinue: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    }
}

/// The MAV_MISSION_RESULT for an item problem.
pub fn mission_result(kind: ProblemKind) -> MavMissionResult {
    match kind {
        ProblemKind::UnsupportedCommand => MavMissionResult::MAV_MISSION_UNSUPPORTED,
        ProblemKind::UnsupportedFrame => MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME,
        ProblemKind::InvalidParam(1) => MavMissionResult::MAV_MISSION_INVALID_PARAM1,
        ProblemKind::InvalidParam(2) => MavMissionResult::MAV_MISSION_INVALID_PARAM2,
        ProblemKind::InvalidParam(3) => MavMissionResult::MAV_MISSION_INVALID_PARAM3,
        ProblemKind::InvalidParam(4) => MavMissionResult::MAV_MISSION_INVALID_PARAM4,
        ProblemKind::InvalidParam(5) => MavMissionResult::MAV_MISSION_INVALID_PARAM5_X,
        ProblemKind::InvalidParam(6) => MavMissionResult::MAV_MISSION_INVALID_PARAM6_Y,
        ProblemKind::InvalidParam(_) => MavMissionResult::MAV_MISSION_INVALID_PARAM7,
    }
}

/// MISSION_ACK to `to` with `result` for mission type `t`.
pub fn ack(to: (u8, u8), result: MavMissionResult, t: MavMissionType) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: to.0,
        target_component: to.1,
        mavtype: result,
        mission_type: t,
        opaque_id: 0,
    })
}

/// MISSION_ACK for the mission (not fence, not rally) type.
fn mission_ack(to: (u8, u8), result: MavMissionResult) -> MavMessage {
    ack(to, result, MavMissionType::MAV_MISSION_TYPE_MISSION)
}

/// Whether `msgid` is one of the mission item messages (MISSION_ITEM_INT, MISSION_ITEM).
pub fn is_item_message(msgid: u32) -> bool {
    msgid == MISSION_ITEM_INT_DATA::ID || msgid == MISSION_ITEM_DATA::ID
}

/// What the protocol asks of the link, in the order it must happen.
// Effects live only between a call and its application, in a buffer the link reuses: boxing the
// message would allocate once per message sent instead.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Send this message.
    Send(MavMessage),
    /// Tell the pilot (STATUSTEXT, severity warning).
    Warn(String),
    /// An upload failed or was cancelled (counted in `LinkStats::mission_failures`).
    Failed,
    /// A message outside the protocol (counted in `LinkStats::ignored`).
    Ignored,
    /// A complete, validated upload: hand `items` to the engine and, once it accepts them,
    /// store `raw` and acknowledge `to`.
    Commit {
        /// The ground station to acknowledge.
        to: (u8, u8),
        /// The mission, local ENU about home.
        items: Vec<MissionItem>,
        /// The ground station's numbers of the items.
        numbers: ItemNumbers,
        /// The items as received, for later downloads.
        raw: Vec<RawItem>,
    },
    /// Clear the mission (MISSION_CLEAR_ALL or an upload of 0 items); acknowledge `to` once the
    /// engine accepts.
    Clear {
        /// The ground station to acknowledge.
        to: (u8, u8),
    },
}

/// What a mission message is handled against: simulated time, the local frame, the active item.
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// Simulated time, s.
    pub now_s: f64,
    /// The frame uploaded items are converted into (ENU about home).
    pub local: &'a LocalFrame,
    /// The active item, marked `current` in downloads.
    pub current: u16,
}

/// An upload (ground station → vehicle) in progress.
#[derive(Clone, Debug)]
struct Upload {
    /// The ground station's system and component.
    partner: (u8, u8),
    /// Items announced by MISSION_COUNT.
    count: u16,
    /// Items received so far (the next one wanted is `raw.len()`).
    raw: Vec<RawItem>,
    /// Converted items so far.
    items: Vec<MissionItem>,
    /// When the current request times out, s of simulated time.
    deadline_s: f64,
    /// Requests re-sent for the current item.
    retries: u32,
    /// Ask with MISSION_REQUEST_INT (true) or the legacy MISSION_REQUEST.
    use_int: bool,
}

impl Upload {
    fn next_seq(&self) -> u16 {
        self.raw.len() as u16
    }

    fn request(&self) -> MavMessage {
        let (seq, to) = (self.next_seq(), self.partner);
        let mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
        if self.use_int {
            MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: to.0,
                target_component: to.1,
                mission_type,
            })
        } else {
            MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
                seq,
                target_system: to.0,
                target_component: to.1,
                mission_type,
            })
        }
    }
}

/// The vehicle side of the mission protocol: the stored mission (as downloaded) and the upload
/// in progress, if any.
#[derive(Clone, Debug)]
pub struct MissionProtocol {
    stored: Vec<RawItem>,
    upload: Option<Upload>,
    retry_s: f64,
    max_retries: u32,
}

impl MissionProtocol {
    /// No mission; an item request is sent again after `retry_s` (s of simulated time), at
    /// most `max_retries` times before the upload is cancelled.
    pub fn new(retry_s: f64, max_retries: u32) -> Self {
        Self {
            stored: Vec::new(),
            upload: None,
            retry_s,
            max_retries,
        }
    }

    /// The mission as a ground station downloads it.
    pub fn stored(&self) -> &[RawItem] {
        &self.stored
    }

    /// Replaces the stored mission (at most [`MAX_MISSION_ITEMS`] are kept).
    pub fn store(&mut self, raw: &[RawItem]) {
        self.stored = raw.iter().take(MAX_MISSION_ITEMS).copied().collect();
    }

    /// Replaces the stored mission with an accepted upload.
    pub fn commit(&mut self, raw: Vec<RawItem>) {
        self.stored = raw;
    }

    /// Handles one mission message from `from` (MISSION_COUNT, MISSION_ITEM(_INT),
    /// MISSION_REQUEST_LIST, MISSION_REQUEST(_INT), MISSION_ACK, MISSION_CLEAR_ALL; any other
    /// message is [`Effect::Ignored`]).
    pub fn handle(
        &mut self,
        cx: Context<'_>,
        from: (u8, u8),
        msg: MavMessage,
        out: &mut Vec<Effect>,
    ) {
        match msg {
            MavMessage::MISSION_COUNT(d) => self.on_count(cx, from, d.count, d.mission_type, out),
            MavMessage::MISSION_ITEM_INT(d) => {
                let raw = raw_from_item_int(&d);
                self.on_item(cx, from, d.seq, raw, d.mission_type, out);
            }
            MavMessage::MISSION_ITEM(d) => {
                let raw = raw_from_item(&d);
                self.on_item(cx, from, d.seq, raw, d.mission_type, out);
            }
            MavMessage::MISSION_REQUEST_LIST(d) => {
                let count = if d.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
                    self.stored.len() as u16
                } else {
                    0 // no fence, no rally points
                };
                out.push(Effect::Send(MavMessage::MISSION_COUNT(
                    MISSION_COUNT_DATA {
                        count,
                        target_system: from.0,
                        target_component: from.1,
                        mission_type: d.mission_type,
                        opaque_id: 0,
                    },
                )));
            }
            MavMessage::MISSION_REQUEST_INT(d) => {
                self.on_request(cx, from, d.seq, d.mission_type, true, out)
            }
            MavMessage::MISSION_REQUEST(d) => {
                self.on_request(cx, from, d.seq, d.mission_type, false, out)
            }
            MavMessage::MISSION_ACK(d) => {
                if self.is_uploading_from(from)
                    && d.mavtype != MavMissionResult::MAV_MISSION_ACCEPTED
                {
                    // The ground station cancelled its upload.
                    self.upload = None;
                    out.push(Effect::Failed);
                }
            }
            MavMessage::MISSION_CLEAR_ALL(d) => {
                if matches!(
                    d.mission_type,
                    MavMissionType::MAV_MISSION_TYPE_MISSION | MavMissionType::MAV_MISSION_TYPE_ALL
                ) {
                    out.push(Effect::Clear { to: from });
                } else {
                    out.push(Effect::Send(ack(
                        from,
                        MavMissionResult::MAV_MISSION_ACCEPTED,
                        d.mission_type,
                    )));
                }
            }
            _ => out.push(Effect::Ignored),
        }
    }

    /// A mission item from `from` that could not even be parsed (a command or frame outside
    /// the dialect): fails that partner's upload now rather than let it time out.
    pub fn unparsable_item(&mut self, from: (u8, u8), out: &mut Vec<Effect>) {
        if let Some(up) = self.upload.take_if(|u| u.partner == from) {
            out.push(Effect::Failed);
            out.push(Effect::Send(mission_ack(
                from,
                MavMissionResult::MAV_MISSION_ERROR,
            )));
            out.push(Effect::Warn(format!(
                "mission item {}: unknown command or frame",
                up.next_seq()
            )));
        }
    }

    /// Runs the upload's retry and timeout at simulated time `now_s`.
    pub fn tick(&mut self, now_s: f64, out: &mut Vec<Effect>) {
        let Some(up) = self.upload.as_mut() else {
            return;
        };
        if now_s < up.deadline_s {
            return;
        }
        if up.retries < self.max_retries {
            up.retries += 1;
            up.deadline_s = now_s + self.retry_s;
            out.push(Effect::Send(up.request()));
        } else {
            let (to, seq) = (up.partner, up.next_seq());
            self.upload = None;
            out.push(Effect::Failed);
            out.push(Effect::Send(mission_ack(
                to,
                MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
            )));
            out.push(Effect::Warn(format!(
                "mission upload timed out waiting for item {seq}"
            )));
        }
    }

    fn is_uploading_from(&self, from: (u8, u8)) -> bool {
        self.upload.as_ref().is_some_and(|u| u.partner == from)
    }

    fn on_count(
        &mut self,
        cx: Context<'_>,
        from: (u8, u8),
        count: u16,
        mission_type: MavMissionType,
        out: &mut Vec<Effect>,
    ) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            out.push(Effect::Send(ack(
                from,
                MavMissionResult::MAV_MISSION_UNSUPPORTED,
                mission_type,
            )));
            return;
        }
        if self.upload.as_ref().is_some_and(|u| u.partner != from) {
            // Busy with another ground station's upload.
            out.push(Effect::Send(mission_ack(
                from,
                MavMissionResult::MAV_MISSION_DENIED,
            )));
            return;
        }
        if count as usize > MAX_MISSION_ITEMS {
            self.upload = None;
            out.push(Effect::Failed);
            out.push(Effect::Send(mission_ack(
                from,
                MavMissionResult::MAV_MISSION_NO_SPACE,
            )));
            out.push(Effect::Warn(format!(
                "mission of {count} items refused: at most {MAX_MISSION_ITEMS}"
            )));
            return;
        }
        if count == 0 {
            self.upload = None;
            out.push(Effect::Clear { to: from });
            return;
        }
        let up = Upload {
            partner: from,
            count,
            raw: Vec::with_capacity(count as usize),
            items: Vec::with_capacity(count as usize),
            deadline_s: cx.now_s + self.retry_s,
            retries: 0,
            use_int: true,
        };
        out.push(Effect::Send(up.request()));
        self.upload = Some(up);
    }

    fn on_item(
        &mut self,
        cx: Context<'_>,
        from: (u8, u8),
        seq: u16,
        raw: RawItem,
        mission_type: MavMissionType,
        out: &mut Vec<Effect>,
    ) {
        let Some(up) = self.upload.as_mut().filter(|u| u.partner == from) else {
            out.push(Effect::Ignored);
            return;
        };
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            out.push(Effect::Ignored);
            return;
        }
        let next = up.next_seq();
        if seq != next {
            // A duplicate (our request was repeated) or a skipped item: ask for the one wanted.
            if seq > next {
                out.push(Effect::Send(up.request()));
            }
            return;
        }
        let prev_xy = match up.items.last() {
            Some(i) if i.kind != ItemKind::ReturnToLaunch => [i.target.x as f64, i.target.y as f64],
            _ => [0.0, 0.0],
        };
        // Each item is checked as it comes (so the ground station hears which one is bad);
        // the mission is converted as a whole once complete (DO_JUMP, speeds and headings
        // apply across items).
        let checked =
            mission_file::mavlink_item::check_command(&raw, up.count as usize).and_then(|()| {
                if mission_file::mavlink_item::is_nav(raw.command)
                    && raw.command != mission_file::mavlink_item::CMD_DELAY
                {
                    mission_file::item_from_raw(&raw, cx.local, prev_xy).map(Some)
                } else {
                    Ok(None)
                }
            });
        let failed = |up_seq: u16, problem: mission_file::ItemProblem, out: &mut Vec<Effect>| {
            out.push(Effect::Failed);
            out.push(Effect::Send(mission_ack(
                from,
                mission_result(problem.kind),
            )));
            out.push(Effect::Warn(format!("mission item {up_seq}: {problem}")));
        };
        match checked {
            Err(problem) => {
                self.upload = None;
                failed(seq, problem, out);
            }
            Ok(item) => {
                up.raw.push(raw);
                if let Some(item) = item {
                    up.items.push(item);
                }
                up.retries = 0;
                up.deadline_s = cx.now_s + self.retry_s;
                if up.raw.len() == up.count as usize {
                    let up = self.upload.take().expect("upload in progress");
                    match mission_file::convert_mission(&up.raw, cx.local) {
                        Ok(c) => out.push(Effect::Commit {
                            to: from,
                            items: c.items,
                            numbers: ItemNumbers {
                                seq: c.seq,
                                reached_seq: c.reached_seq,
                                payload: c.payload,
                            },
                            raw: up.raw,
                        }),
                        Err((i, problem)) => failed(i as u16, problem, out),
                    }
                } else {
                    out.push(Effect::Send(up.request()));
                }
            }
        }
    }

    fn on_request(
        &mut self,
        cx: Context<'_>,
        from: (u8, u8),
        seq: u16,
        mission_type: MavMissionType,
        int: bool,
        out: &mut Vec<Effect>,
    ) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION
            || seq as usize >= self.stored.len()
        {
            out.push(Effect::Send(ack(
                from,
                MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                mission_type,
            )));
            return;
        }
        let raw = self.stored[seq as usize];
        let current = seq == cx.current;
        out.push(Effect::Send(if int {
            MavMessage::MISSION_ITEM_INT(item_int(&raw, seq, from, current))
        } else {
            MavMessage::MISSION_ITEM(item_float(&raw, seq, from, current))
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn int_scaling_round_trips_exactly() {
        let m = MISSION_ITEM_INT_DATA {
            x: 473_977_420,
            y: 85_455_940,
            z: 12.5,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            param4: f32::NAN,
            ..Default::default()
        };
        let raw = raw_from_item_int(&m);
        assert!((raw.x - 47.397742).abs() < 1e-9);
        let back = item_int(&raw, 0, (255, 190), false);
        assert_eq!((back.x, back.y, back.z), (m.x, m.y, m.z));
        assert_eq!(back.frame, m.frame);
        assert!(back.param4.is_nan());
        let local = MISSION_ITEM_INT_DATA {
            x: 123_456,
            y: -70_000,
            frame: MavFrame::MAV_FRAME_LOCAL_NED,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            ..Default::default()
        };
        let raw = raw_from_item_int(&local);
        assert!((raw.x - 12.3456).abs() < 1e-9 && (raw.y + 7.0).abs() < 1e-9);
        let back = item_int(&raw, 0, (255, 190), false);
        assert_eq!((back.x, back.y), (local.x, local.y));
    }

    #[test]
    fn problem_kinds_map_to_mission_results() {
        assert_eq!(
            mission_result(ProblemKind::UnsupportedFrame),
            MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME
        );
        assert_eq!(
            mission_result(ProblemKind::InvalidParam(7)),
            MavMissionResult::MAV_MISSION_INVALID_PARAM7
        );
    }
}
