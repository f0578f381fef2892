//! Commands (COMMAND_LONG, COMMAND_INT, SET_MODE) and MANUAL_CONTROL: how the link turns
//! them into [`Action`]s for the engine or answers them itself (refusals, AUTOPILOT_VERSION,
//! requested messages).

// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

use mavlink::{
    dialects::common::{
        MavCmd, MavFrame, MavMessage, MavModeFlag, MavProtocolCapability, MavResult,
        AUTOPILOT_VERSION_DATA,
    },
    MessageData,
};
use supertwist_control::{FlightMode, Real, Sticks};

use super::{
    telemetry, AckKind, Action, Link, PendingAction, MAX_TAKEOFF_ALT_M, MIN_TAKEOFF_ALT_M,
};

impl Link {
    pub(super) fn request_mode(&mut self, from: (u8, u8), number: f64) {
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

    pub(super) fn on_command(
        &mut self,
        from: (u8, u8),
        cmd: MavCmd,
        p: [f64; 7],
        frame: Option<MavFrame>,
    ) {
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

    pub(super) fn on_manual_control(&mut self, x: i16, y: i16, z: i16, r: i16) {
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
