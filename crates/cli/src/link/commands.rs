//! Commands (COMMAND_LONG, COMMAND_INT, SET_MODE) and MANUAL_CONTROL: how the link turns
//! them into [`Action`]s for the engine or answers them itself (refusals, AUTOPILOT_VERSION,
//! requested messages).

// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

use mavlink::{
    dialects::common::{
        MavCmd, MavFrame, MavMessage, MavModeFlag, MavProtocolCapability, MavResult,
        AUTOPILOT_VERSION_DATA, AVAILABLE_MODES_DATA,
    },
    MessageData,
};
use supertwist_control::{FlightMode, Real, Sticks};

use super::{
    px4_mode::Px4Mode, telemetry, AckKind, Action, Link, PendingAction, MAX_TAKEOFF_ALT_M,
    MIN_TAKEOFF_ALT_M,
};

impl Link {
    /// A mode request in PX4's encoding (main and sub mode, see [`Px4Mode`]), from SET_MODE
    /// or DO_SET_MODE. MANUAL, ALTCTL, POSCTL and AUTO.MISSION are the controller's mode
    /// requests; AUTO.LOITER holds the current point; AUTO.TAKEOFF, AUTO.RTL and AUTO.LAND are
    /// the take-off (to the default take-off altitude), return and land commands.
    pub(super) fn request_mode(&mut self, from: (u8, u8), main: f64, sub: f64) {
        let byte = |v: f64| (v.fract() == 0.0 && (0.0..=255.0).contains(&v)).then_some(v as u8);
        let mode = match (byte(main), byte(sub)) {
            (Some(m), Some(s)) => Px4Mode::from_main_sub(m, s),
            (Some(m), None) if sub.is_nan() => Px4Mode::from_main_sub(m, 0),
            _ => None,
        };
        let unknown = format!(
            "unknown mode (main {main}, sub {sub}); PX4 modes: MANUAL 1, ALTCTL 2, POSCTL 3, \
             AUTO 4 with TAKEOFF 2, LOITER 3, MISSION 4, RTL 5, LAND 6"
        );
        self.request_px4_mode(from, MavCmd::MAV_CMD_DO_SET_MODE, mode, &unknown);
    }

    /// A request for `mode` (or a refusal with `unknown` when `None`), acknowledged as `cmd`.
    pub(super) fn request_px4_mode(
        &mut self,
        from: (u8, u8),
        cmd: MavCmd,
        mode: Option<Px4Mode>,
        unknown: &str,
    ) {
        let ack = |mode: Option<FlightMode>, what: &str| {
            Some(AckKind::Command {
                cmd,
                to: from,
                mode,
                what: what.to_string(),
            })
        };
        match mode {
            Some(
                m @ (Px4Mode::Manual | Px4Mode::Altctl | Px4Mode::Posctl | Px4Mode::AutoMission),
            ) => {
                let f = m.flight_mode();
                // Named as the controller's events name it, so that a refusal reported both
                // ways reaches the pilot once.
                self.push_action(
                    Action::SetMode(f),
                    ack(Some(f), &format!("mode {}", f.name())),
                )
            }
            Some(Px4Mode::AutoLoiter) => self.push_action(
                Action::Hold,
                ack(Some(FlightMode::GpsFixed), "mode gps_fixed"),
            ),
            Some(Px4Mode::AutoTakeoff) => self.push_action(
                Action::Takeoff {
                    alt_m: self.takeoff_alt_m(),
                },
                ack(None, "mode AUTO.TAKEOFF"),
            ),
            Some(Px4Mode::AutoRtl) => {
                self.push_action(Action::ReturnToLaunch, ack(None, "mode AUTO.RTL"))
            }
            Some(Px4Mode::AutoLand) => self.push_action(Action::Land, ack(None, "mode AUTO.LAND")),
            None => self.deny_now(cmd, from, "set mode", unknown),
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
                    let force = p[1] == FORCE_ARM_DISARM;
                    self.push_action(Action::Arm { force }, Some(command("arm")));
                } else if p[0] == 0.0 {
                    let force = p[1] == FORCE_ARM_DISARM;
                    self.push_action(Action::Disarm { force }, Some(command("disarm")));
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
                    self.request_mode(from, p[1], p[2]);
                }
            }
            MavCmd::MAV_CMD_NAV_TAKEOFF => {
                let home_alt = self.local.home().alt_m;
                let (alt, how) = if p[6].is_nan() {
                    (self.takeoff_alt_m(), "default")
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
            MavCmd::MAV_CMD_DO_REPOSITION => match self.reposition_target(p, frame) {
                Ok(target) => {
                    let speed_mps = (p[0].is_finite() && p[0] > 0.0).then_some(p[0]);
                    self.push_action(
                        Action::Reposition { target, speed_mps },
                        Some(command("reposition")),
                    )
                }
                Err(reason) => self.deny_now(cmd, from, "reposition", &reason),
            },
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH => {
                self.push_action(Action::ReturnToLaunch, Some(command("return to launch")))
            }
            MavCmd::MAV_CMD_MISSION_START => {
                self.push_action(Action::MissionStart, Some(command("mission start")))
            }
            MavCmd::MAV_CMD_DO_SET_STANDARD_MODE => {
                let byte = (p[0].fract() == 0.0 && (0.0..=255.0).contains(&p[0])).then_some(p[0]);
                let mode = byte.and_then(|b| Px4Mode::from_standard_mode(b as u8));
                let unknown = format!(
                    "standard mode {} is not flown here; standard modes: POSITION_HOLD 1, \
                     ALTITUDE_HOLD 4, SAFE_RECOVERY 5, MISSION 6, LAND 7, TAKEOFF 8",
                    p[0]
                );
                self.request_px4_mode(from, cmd, mode, &unknown);
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE if p[0] == AVAILABLE_MODES_DATA::ID as f64 => {
                // param2: 0 every mode, else the 1-based index of one.
                let n = Px4Mode::ALL.len();
                let index = p[1];
                if index == 0.0 || index.is_nan() {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    for i in 0..n {
                        self.push(telemetry::available_mode(i));
                    }
                } else if index.fract() == 0.0 && (1.0..=n as f64).contains(&index) {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    self.push(telemetry::available_mode(index as usize - 1));
                } else {
                    self.ack(cmd, MavResult::MAV_RESULT_DENIED, from);
                }
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE => match self.message_now(p[0]) {
                Some(msg) => {
                    self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    self.push(msg);
                }
                None => self.ack(cmd, MavResult::MAV_RESULT_UNSUPPORTED, from),
            },
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => {
                let id = p[0];
                let stream = telemetry::Stream::ALL
                    .into_iter()
                    .find(|s| s.message_id() as f64 == id);
                match stream {
                    Some(s) if p[1].is_finite() => {
                        // PX4's reading: -1 off, 0 the default rate, otherwise the interval, µs.
                        let hz = if p[1] < 0.0 {
                            0.0
                        } else if p[1] == 0.0 {
                            s.rate(&self.cfg.rates)
                        } else {
                            1e6 / p[1]
                        };
                        self.sched.set_rate(s, hz, crate::ulog::micros(self.now_s));
                        self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                    }
                    Some(_) => self.ack(cmd, MavResult::MAV_RESULT_DENIED, from),
                    None => self.ack(cmd, MavResult::MAV_RESULT_UNSUPPORTED, from),
                }
            }
            MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL => {
                // MESSAGE_INTERVAL: the interval in µs, -1 for a stream switched off, 0 for a
                // message this vehicle does not stream.
                let id = p[0];
                let interval_us = match telemetry::Stream::ALL
                    .into_iter()
                    .find(|s| s.message_id() as f64 == id)
                {
                    Some(s) => match self.sched.period_us(s) {
                        0 => -1,
                        us => us.min(i32::MAX as u64) as i32,
                    },
                    None => 0,
                };
                self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                self.push(MavMessage::MESSAGE_INTERVAL(
                    mavlink::dialects::common::MESSAGE_INTERVAL_DATA {
                        interval_us,
                        message_id: if (0.0..=65535.0).contains(&id) {
                            id as u16
                        } else {
                            0
                        },
                    },
                ));
            }
            MavCmd::MAV_CMD_GET_HOME_POSITION => {
                self.ack(cmd, MavResult::MAV_RESULT_ACCEPTED, from);
                self.push(telemetry::home_position(&self.last));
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

/// COMPONENT_ARM_DISARM param2 that forces the command (PX4 and ArduPilot: 21196).
pub const FORCE_ARM_DISARM: f64 = 21196.0;

impl Link {
    /// The target of a DO_REPOSITION, m ENU about home: param5/param6 latitude and longitude
    /// (degrees in COMMAND_LONG, degE7 in COMMAND_INT; NaN or INT32_MAX: the current horizontal
    /// position), param7 the altitude in the command's frame (COMMAND_LONG and frame GLOBAL:
    /// AMSL, as PX4 reads it; GLOBAL_RELATIVE_ALT: above home; NaN: the current altitude). The
    /// target must lie within [`supertwist_sim::scenario::MAX_DISTANCE_M`] of home and at most
    /// [`MAX_TAKEOFF_ALT_M`] above it, and not below home.
    fn reposition_target(&self, p: [f64; 7], frame: Option<MavFrame>) -> Result<[f64; 3], String> {
        let here = self.last.position_enu;
        let int = frame.is_some();
        let angle = |v: f64| -> Option<f64> {
            if int {
                (v != i32::MAX as f64).then_some(v * 1e-7)
            } else {
                v.is_finite().then_some(v)
            }
        };
        let home = self.local.home();
        let (lat, lon) = match (angle(p[4]), angle(p[5])) {
            (Some(lat), Some(lon)) => (lat, lon),
            _ => {
                let g = self.local.to_geodetic(here);
                (g.lat_deg, g.lon_deg)
            }
        };
        if !((-90.0..=90.0).contains(&lat) && (-180.0..=180.0).contains(&lon)) {
            return Err(format!(
                "latitude {lat} and longitude {lon}: expected degrees in [-90, 90] and [-180, 180]"
            ));
        }
        let relative = matches!(
            frame,
            Some(
                MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
                    | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
            )
        );
        let alt_amsl = if !p[6].is_finite() {
            self.local.to_geodetic(here).alt_m
        } else if relative {
            home.alt_m + p[6]
        } else {
            p[6]
        };
        let enu = self.local.to_enu(crate::frames::GeoPoint {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: alt_amsl,
        });
        let max = supertwist_sim::scenario::MAX_DISTANCE_M;
        if !(enu.iter().all(|v| v.is_finite())
            && enu[0].hypot(enu[1]) <= max
            && (0.0..=MAX_TAKEOFF_ALT_M).contains(&enu[2]))
        {
            return Err(format!(
                "target ({lat:.7}, {lon:.7}, {alt_amsl:.1} m AMSL) is {:.1} m east, {:.1} m north                  and {:.1} m above home: expected within {max} m of home and 0..{MAX_TAKEOFF_ALT_M}                  m above it",
                enu[0], enu[1], enu[2]
            ));
        }
        Ok(enu)
    }

    /// The message REQUEST_MESSAGE asks for by id, built now: AUTOPILOT_VERSION, HOME_POSITION,
    /// GPS_GLOBAL_ORIGIN, and every telemetry stream. `None` for other ids.
    fn message_now(&self, id: f64) -> Option<MavMessage> {
        use mavlink::dialects::common::{GPS_GLOBAL_ORIGIN_DATA, HOME_POSITION_DATA};
        if id == AUTOPILOT_VERSION_DATA::ID as f64 {
            return Some(autopilot_version());
        }
        if id == HOME_POSITION_DATA::ID as f64 {
            return Some(telemetry::home_position(&self.last));
        }
        if id == GPS_GLOBAL_ORIGIN_DATA::ID as f64 {
            return Some(telemetry::gps_global_origin(&self.last));
        }
        let s = telemetry::Stream::ALL
            .into_iter()
            .find(|s| s.message_id() as f64 == id)?;
        self.stream_message(s)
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
