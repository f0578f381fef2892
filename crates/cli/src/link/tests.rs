//! Unit tests of the link state machine, driven with the `mavlink` crate's own encoder and
//! decoder (no sockets) on simulated time.

use super::px4_mode::Px4Mode;
use super::*;
use crate::{frames::GeoPoint, link::codec::Decoded};
use mavlink::dialects::common::*;
use supertwist_control::{telemetry::Events, ItemKind};

struct Gcs {
    enc: codec::Encoder,
}

impl Gcs {
    fn new() -> Self {
        Self {
            enc: codec::Encoder::new(255, 190),
        }
    }
    fn send(&mut self, link: &mut Link, now: f64, msg: MavMessage) {
        let f = self.enc.encode(&msg).unwrap();
        link.receive(now, f.bytes());
    }
}

fn new_link() -> Link {
    Link::new(LinkConfig::default(), ControllerConfig::default()).unwrap()
}

/// A fresh link and a ground station talking to it.
fn setup() -> (Link, Gcs) {
    (new_link(), Gcs::new())
}

/// The payloads of every message of one kind, in order.
macro_rules! all_of {
    ($msgs:expr, $kind:ident) => {
        $msgs
            .iter()
            .filter_map(|m| match m {
                MavMessage::$kind(d) => Some(d.clone()),
                _ => None,
            })
            .collect::<Vec<_>>()
    };
}

fn snap(t: f64) -> VehicleSnapshot {
    VehicleSnapshot {
        time_s: t,
        ..Default::default()
    }
}

/// Every queued frame, decoded; asserts each is one MAVLink 2 frame from system 1, component 1.
fn drain(link: &mut Link) -> Vec<MavMessage> {
    let mut v = Vec::new();
    while let Some(f) = link.pop_frame() {
        assert_eq!(f.bytes()[0], 0xFD, "MAVLink 2");
        let mut rx = RxCounters::default();
        codec::decode_datagram(f.bytes(), &mut rx, |d| {
            if let Decoded::Message(h, m) = d {
                assert_eq!((h.system_id, h.component_id), (1, 1));
                v.push(m);
            }
        });
        assert_eq!(rx.messages, 1, "one message per frame");
    }
    v
}

fn acks(msgs: &[MavMessage]) -> Vec<(MavCmd, MavResult)> {
    let acks = all_of!(msgs, COMMAND_ACK);
    acks.iter().map(|a| (a.command, a.result)).collect()
}

/// STATUSTEXT texts, with chunked ones (same nonzero id) joined.
fn texts(msgs: &[MavMessage]) -> Vec<String> {
    let mut out: Vec<(u16, String)> = Vec::new();
    for m in msgs {
        if let MavMessage::STATUSTEXT(s) = m {
            let t = s.text.to_str().unwrap();
            match out.last_mut() {
                Some((id, text)) if s.id != 0 && *id == s.id => text.push_str(t),
                _ => out.push((s.id, t.to_string())),
            }
        }
    }
    out.into_iter().map(|(_, t)| t).collect()
}

fn mission_acks(msgs: &[MavMessage]) -> Vec<MavMissionResult> {
    let acks = all_of!(msgs, MISSION_ACK);
    acks.iter().map(|a| a.mavtype).collect()
}

/// The items the vehicle asked for with MISSION_REQUEST_INT, in order.
fn requested(msgs: &[MavMessage]) -> Vec<u16> {
    let reqs = all_of!(msgs, MISSION_REQUEST_INT);
    reqs.iter().map(|r| r.seq).collect()
}

/// MISSION_COUNT announcing an upload of `count` mission items.
fn mission_count(count: u16) -> MavMessage {
    MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count,
        target_system: 1,
        target_component: 1,
        ..Default::default()
    })
}

/// MISSION_REQUEST_LIST for `mission_type`.
fn request_list(mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
        mission_type,
    })
}

/// MISSION_REQUEST_INT for mission item `seq`.
fn request_int(seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: 1,
        target_component: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    })
}

fn cmd_long(command: MavCmd, p: [f32; 7]) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        param1: p[0],
        param2: p[1],
        param3: p[2],
        param4: p[3],
        param5: p[4],
        param6: p[5],
        param7: p[6],
        command,
        target_system: 1,
        target_component: 1,
        confirmation: 0,
    })
}

fn take_all(link: &mut Link) -> Vec<PendingAction> {
    std::iter::from_fn(|| link.next_action()).collect()
}

/// Seven command parameters: `head`, then zeros.
fn params(head: &[f32]) -> [f32; 7] {
    let mut p = [0.0; 7];
    p[..head.len()].copy_from_slice(head);
    p
}

/// The events of a controller update that changed the mode.
fn mode_changed(from: FlightMode, to: FlightMode, reason: ModeReason) -> Events {
    Events {
        mode_changed: Some((from, to, reason)),
        ..Default::default()
    }
}

/// DO_SET_MODE of a controller mode by its number (PX4 main/sub mode on the wire); numbers
/// past 3 are sent as that main mode.
fn set_mode_cmd(mode: u8) -> MavMessage {
    let (main, sub) = match FlightMode::from_number(mode) {
        Some(m) => Px4Mode::reported(m, None).main_sub(),
        None => (mode, 0),
    };
    cmd_long(
        MavCmd::MAV_CMD_DO_SET_MODE,
        params(&[1.0, main as f32, sub as f32]),
    )
}

// ---------------------------------------------------------------------------------------------
// Telemetry

#[test]
fn first_tick_sends_heartbeat_with_identity_and_mode() {
    let mut link = new_link();
    let s = VehicleSnapshot {
        mode: FlightMode::Altitude,
        armed: true,
        ..snap(0.0)
    };
    link.tick(&s);
    let msgs = drain(&mut link);
    let MavMessage::HEARTBEAT(h) = &msgs[0] else {
        panic!("{msgs:?}")
    };
    assert_eq!(h.mavtype, MavType::MAV_TYPE_QUADROTOR);
    assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_PX4);
    assert_eq!(h.custom_mode, Px4Mode::Altctl.custom_mode());
    assert!(h.base_mode.contains(
        MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED
    ));
    assert_eq!(h.system_status, MavState::MAV_STATE_ACTIVE);
    for name in [
        "SYS_STATUS",
        "ATTITUDE",
        "LOCAL_POSITION_NED",
        "GLOBAL_POSITION_INT",
        "GPS_RAW_INT",
        "VFR_HUD",
        "EXTENDED_SYS_STATE",
    ] {
        assert!(
            msgs.iter().any(|m| m.message_name() == name),
            "{name} not sent on the first tick"
        );
    }
}

#[test]
fn stream_rates_over_ten_seconds_of_ticks() {
    let mut link = new_link();
    let mut counts = std::collections::HashMap::<&'static str, usize>::new();
    for k in 0..=1000 {
        link.tick(&snap(k as f64 * 0.01));
        for m in drain(&mut link) {
            *counts.entry(m.message_name()).or_default() += 1;
        }
    }
    // 10.0 s inclusive of both ends.
    assert_eq!(counts["HEARTBEAT"], 11);
    assert!(counts["ATTITUDE"] >= 200, "{counts:?}");
    assert!(counts["LOCAL_POSITION_NED"] >= 100, "{counts:?}");
    assert!(counts["GLOBAL_POSITION_INT"] >= 100, "{counts:?}");
    assert!(counts["SYS_STATUS"] >= 10);
    assert!(counts["EXTENDED_SYS_STATE"] >= 10);
    // MISSION_CURRENT is streamed even without a mission (state NO_MISSION, total 0).
    assert!(counts["MISSION_CURRENT"] >= 10);
}

// ---------------------------------------------------------------------------------------------
// Modes and commands

#[test]
fn set_mode_is_acked_once_the_snapshot_shows_it() {
    let (mut link, mut gcs) = setup();
    gcs.send(
        &mut link,
        0.0,
        MavMessage::SET_MODE(SET_MODE_DATA {
            custom_mode: Px4Mode::Posctl.custom_mode(),
            target_system: 1,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        }),
    );
    let a = take_all(&mut link);
    assert_eq!(a.len(), 1);
    assert_eq!(a[0].action, Action::SetMode(FlightMode::GpsFixed));
    // Not yet visible: no ack.
    link.tick(&snap(0.01));
    assert!(acks(&drain(&mut link)).is_empty());
    link.tick(&VehicleSnapshot {
        mode: FlightMode::GpsFixed,
        intended_mode: FlightMode::GpsFixed,
        ..snap(0.02)
    });
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED)]
    );
    link.tick(&VehicleSnapshot {
        mode: FlightMode::GpsFixed,
        intended_mode: FlightMode::GpsFixed,
        ..snap(1.0)
    });
    assert_eq!(
        all_of!(drain(&mut link), HEARTBEAT)[0].custom_mode,
        Px4Mode::Posctl.custom_mode()
    );
}

#[test]
fn refused_mode_is_denied_with_the_reason_once() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, set_mode_cmd(3));
    let a = take_all(&mut link);
    assert_eq!(a[0].action, Action::SetMode(FlightMode::Autonomous));
    link.note_events(
        0.004,
        &Events {
            refused: Some((FlightMode::Autonomous, ModeReason::NoMission)),
            ..Default::default()
        },
    );
    link.tick(&snap(0.01));
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED)]
    );
    assert_eq!(
        texts(&msgs),
        vec!["mode autonomous refused: requires a mission".to_string()]
    );
    let sev = all_of!(msgs, STATUSTEXT)[0].severity;
    assert_eq!(sev, MavSeverity::MAV_SEVERITY_WARNING);
}

#[test]
fn engine_denial_of_a_mode_reports_its_reason() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, set_mode_cmd(2));
    let a = take_all(&mut link);
    link.complete(
        a[0].token,
        ActionResult::Denied("requires a position fix".into()),
    );
    let msgs = drain(&mut link);
    assert_eq!(acks(&msgs)[0].1, MavResult::MAV_RESULT_DENIED);
    assert_eq!(
        texts(&msgs),
        vec!["mode gps_fixed refused: requires a position fix"]
    );
    // A second answer to the same token does nothing.
    link.complete(a[0].token, ActionResult::Accepted);
    assert!(drain(&mut link).is_empty());
}

#[test]
fn mode_change_event_accepts_and_reports_failsafes() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, set_mode_cmd(1));
    take_all(&mut link);
    link.note_events(
        0.01,
        &mode_changed(
            FlightMode::Manual,
            FlightMode::Altitude,
            ModeReason::Requested,
        ),
    );
    let msgs = drain(&mut link);
    assert_eq!(acks(&msgs)[0].1, MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(texts(&msgs), vec!["mode manual -> altitude (requested)"]);
    link.note_events(
        5.0,
        &mode_changed(
            FlightMode::GpsFixed,
            FlightMode::Altitude,
            ModeReason::NoPositionFix,
        ),
    );
    let msgs = drain(&mut link);
    assert!(acks(&msgs).is_empty());
    let MavMessage::STATUSTEXT(s) = &msgs[0] else {
        panic!()
    };
    assert_eq!(s.severity, MavSeverity::MAV_SEVERITY_WARNING);
}

#[test]
fn unknown_mode_and_missing_custom_flag_are_denied_at_once() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, set_mode_cmd(7));
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_DO_SET_MODE, params(&[0.0, 1.0])),
    );
    gcs.send(&mut link, 0.0, set_mode_cmd(1).clone());
    assert_eq!(
        take_all(&mut link).len(),
        1,
        "only the valid request becomes an action"
    );
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![
            (MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED),
            (MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED)
        ]
    );
    let t = texts(&msgs);
    assert!(t[0].contains("unknown mode (main 7"), "{t:?}");
    assert!(t[1].contains("CUSTOM_MODE_ENABLED"), "{t:?}");
}

#[test]
fn arm_disarm_land_rtl_start_become_actions_acked_at_next_tick() {
    let (mut link, mut gcs) = setup();
    let cases = [
        (
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 0.0],
            Action::Arm { force: false },
        ),
        (
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [0.0, 0.0],
            Action::Disarm { force: false },
        ),
        (MavCmd::MAV_CMD_NAV_LAND, [0.0, 0.0], Action::Land),
        (
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
            [0.0, 0.0],
            Action::ReturnToLaunch,
        ),
        (
            MavCmd::MAV_CMD_MISSION_START,
            [0.0, 0.0],
            Action::MissionStart,
        ),
    ];
    for (cmd, p, expect) in cases {
        gcs.send(&mut link, 0.0, cmd_long(cmd, params(&p)));
        let a = take_all(&mut link);
        assert_eq!(a.len(), 1);
        assert_eq!(a[0].action, expect);
        link.tick(&snap(0.01));
        assert_eq!(
            acks(&drain(&mut link)),
            vec![(cmd, MavResult::MAV_RESULT_ACCEPTED)]
        );
    }
}

#[test]
fn engine_refusal_of_arm_is_denied_with_statustext() {
    let (mut link, mut gcs) = setup();
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, params(&[1.0])),
    );
    let a = take_all(&mut link);
    link.complete(a[0].token, ActionResult::Denied("not on the ground".into()));
    link.tick(&snap(0.01));
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            MavResult::MAV_RESULT_DENIED
        )]
    );
    assert_eq!(texts(&msgs), vec!["arm refused: not on the ground"]);
}

#[test]
fn takeoff_altitude_is_amsl_in_command_long_and_relative_in_command_int() {
    let (mut link, mut gcs) = setup();
    let home = GeoPoint::DEFAULT_HOME.alt_m as f32;
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, home + 10.0],
        ),
    );
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, f32::NAN],
        ),
    );
    gcs.send(
        &mut link,
        0.0,
        MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            command: MavCmd::MAV_CMD_NAV_TAKEOFF,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
            z: 7.0,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        }),
    );
    // 10 m AMSL is far below a 488 m home: refused with an explanation.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0],
        ),
    );
    let a: Vec<Action> = take_all(&mut link).into_iter().map(|p| p.action).collect();
    assert_eq!(a.len(), 3);
    let Action::Takeoff { alt_m } = a[0] else {
        panic!()
    };
    assert!((alt_m - 10.0).abs() < 1e-3);
    assert_eq!(a[1], Action::Takeoff { alt_m: 2.5 });
    assert_eq!(a[2], Action::Takeoff { alt_m: 7.0 });
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(MavCmd::MAV_CMD_NAV_TAKEOFF, MavResult::MAV_RESULT_DENIED)]
    );
    assert!(texts(&msgs)[0].contains("AMSL"), "{:?}", texts(&msgs));
}

#[test]
fn untaken_actions_are_rejected_after_the_timeout() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, cmd_long(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]));
    link.tick(&snap(0.5));
    assert!(acks(&drain(&mut link)).is_empty());
    link.tick(&snap(1.5));
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(
            MavCmd::MAV_CMD_NAV_LAND,
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED
        )]
    );
    assert!(link.next_action().is_none(), "withdrawn from the queue");
}

#[test]
fn unconfirmed_mode_change_fails_after_the_timeout() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, set_mode_cmd(2));
    take_all(&mut link);
    link.tick(&snap(0.5));
    assert!(acks(&drain(&mut link)).is_empty());
    link.tick(&snap(1.2));
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_FAILED)]
    );
}

#[test]
fn unsupported_commands_get_unsupported() {
    let (mut link, mut gcs) = setup();
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_DO_FLIGHTTERMINATION, [1.0; 7]),
    );
    assert!(link.next_action().is_none());
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(
            MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
            MavResult::MAV_RESULT_UNSUPPORTED
        )]
    );
}

#[test]
fn request_message_autopilot_version() {
    let (mut link, mut gcs) = setup();
    for id in [148.0, 242.0, 9999.0] {
        gcs.send(
            &mut link,
            0.0,
            cmd_long(MavCmd::MAV_CMD_REQUEST_MESSAGE, params(&[id])),
        );
    }
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![
            (
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                MavResult::MAV_RESULT_ACCEPTED
            ),
            (
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                MavResult::MAV_RESULT_ACCEPTED
            ),
            (
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                MavResult::MAV_RESULT_UNSUPPORTED
            )
        ]
    );
    let v = &all_of!(msgs, AUTOPILOT_VERSION)[0];
    assert!(v
        .capabilities
        .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT));
    assert!(v
        .capabilities
        .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2));
    assert!(msgs
        .iter()
        .any(|m| matches!(m, MavMessage::HOME_POSITION(h) if h.altitude == 488_000)));
}

#[test]
fn messages_for_other_systems_are_ignored_and_counted() {
    let (mut link, mut gcs) = setup();
    for target in [(2, 1), (1, 154)] {
        let mut m = cmd_long(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]);
        if let MavMessage::COMMAND_LONG(d) = &mut m {
            (d.target_system, d.target_component) = target;
        }
        gcs.send(&mut link, 0.0, m);
    }
    assert!(link.next_action().is_none());
    assert!(drain(&mut link).is_empty());
    assert_eq!(link.stats().not_for_us, 2);
}

// ---------------------------------------------------------------------------------------------
// Sticks

fn manual(x: i16, y: i16, z: i16, r: i16) -> MavMessage {
    MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        x,
        y,
        z,
        r,
        target: 1,
        ..Default::default()
    })
}

#[test]
fn manual_control_maps_to_sticks_and_coalesces() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 1.0, manual(500, -250, 750, 1000));
    gcs.send(&mut link, 1.01, manual(400, -250, 750, -2000));
    let a = take_all(&mut link);
    assert_eq!(a.len(), 1, "only the newest sticks wait");
    let Action::Sticks(s) = a[0].action else {
        panic!()
    };
    assert_eq!(
        (s.pitch, s.roll, s.throttle, s.yaw),
        (0.4, -0.25, 0.75, -1.0)
    );
    assert!(s.valid);
    assert_eq!(link.last_sticks().unwrap().0, 1.01);
    // INT16_MAX marks an axis invalid: it keeps its value.
    gcs.send(&mut link, 1.02, manual(i16::MAX, 100, i16::MAX, 0));
    let Action::Sticks(s) = take_all(&mut link)[0].action else {
        panic!()
    };
    assert_eq!((s.pitch, s.roll, s.throttle, s.yaw), (0.4, 0.1, 0.75, 0.0));
    // Sticks need no acknowledgement.
    link.tick(&snap(1.03));
    assert!(acks(&drain(&mut link)).is_empty());
}

#[test]
fn throttle_is_clamped_to_0_1() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, manual(0, 0, -500, 0));
    let Action::Sticks(s) = take_all(&mut link)[0].action else {
        panic!()
    };
    assert_eq!(s.throttle, 0.0);
    gcs.send(&mut link, 0.0, manual(0, 0, 1500, 0));
    let Action::Sticks(s) = take_all(&mut link)[0].action else {
        panic!()
    };
    assert_eq!(s.throttle, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Mission protocol

fn item(
    seq: u16,
    command: MavCmd,
    frame: MavFrame,
    x: i32,
    y: i32,
    z: f32,
) -> MISSION_ITEM_INT_DATA {
    MISSION_ITEM_INT_DATA {
        param1: 0.0,
        param2: 0.0,
        param3: 0.0,
        param4: f32::NAN,
        x,
        y,
        z,
        seq,
        command,
        target_system: 1,
        target_component: 1,
        frame,
        current: 0,
        autocontinue: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    }
}

fn sample_mission() -> Vec<MISSION_ITEM_INT_DATA> {
    let lat = 473_977_420;
    let lon = 85_455_940;
    vec![
        item(
            0,
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
            lat,
            lon,
            10.0,
        ),
        item(
            1,
            MavCmd::MAV_CMD_NAV_WAYPOINT,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            lat + 4500,
            lon,
            10.0,
        ),
        item(
            2,
            MavCmd::MAV_CMD_NAV_WAYPOINT,
            MavFrame::MAV_FRAME_LOCAL_NED,
            100_000,
            50_000,
            -12.0,
        ),
        item(
            3,
            MavCmd::MAV_CMD_NAV_WAYPOINT,
            MavFrame::MAV_FRAME_GLOBAL,
            lat,
            lon + 6000,
            498.0,
        ),
        item(
            4,
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
            MavFrame::MAV_FRAME_MISSION,
            0,
            0,
            0.0,
        ),
    ]
}

/// Plays the ground-station side of an upload until the vehicle stops asking; returns every
/// message the vehicle sent.
fn upload(
    link: &mut Link,
    gcs: &mut Gcs,
    items: &[MISSION_ITEM_INT_DATA],
    t: &mut f64,
) -> Vec<MavMessage> {
    gcs.send(link, *t, mission_count(items.len() as u16));
    let mut all = Vec::new();
    loop {
        let msgs = drain(link);
        let reqs = requested(&msgs);
        all.extend(msgs);
        if reqs.is_empty() {
            break;
        }
        for seq in reqs {
            *t += 0.01;
            gcs.send(
                link,
                *t,
                MavMessage::MISSION_ITEM_INT(items[seq as usize].clone()),
            );
        }
    }
    all
}

/// A fresh link to which the ground station has announced an upload of `count` items (the
/// vehicle's first request drained).
fn start_upload(count: u16) -> (Link, Gcs) {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, mission_count(count));
    drain(&mut link);
    (link, gcs)
}

/// Uploads [`sample_mission`], lets the engine take it and answers the upload; returns the
/// simulated time reached.
fn with_sample_mission(link: &mut Link, gcs: &mut Gcs) -> f64 {
    let mut t = 0.0;
    upload(link, gcs, &sample_mission(), &mut t);
    take_all(link);
    link.tick(&snap(t));
    drain(link);
    t
}

fn download(link: &mut Link, gcs: &mut Gcs) -> Vec<MISSION_ITEM_INT_DATA> {
    gcs.send(
        link,
        0.0,
        request_list(MavMissionType::MAV_MISSION_TYPE_MISSION),
    );
    let count = all_of!(drain(link), MISSION_COUNT)[0].count;
    let mut out = Vec::new();
    for seq in 0..count {
        gcs.send(link, 0.0, request_int(seq));
        out.extend(all_of!(drain(link), MISSION_ITEM_INT));
    }
    out
}

fn same_item(a: &MISSION_ITEM_INT_DATA, b: &MISSION_ITEM_INT_DATA) -> bool {
    let f = |x: f32, y: f32| x == y || (x.is_nan() && y.is_nan());
    a.seq == b.seq
        && a.command == b.command
        && a.frame == b.frame
        && a.x == b.x
        && a.y == b.y
        && a.z == b.z
        && f(a.param1, b.param1)
        && f(a.param2, b.param2)
        && f(a.param3, b.param3)
        && f(a.param4, b.param4)
}

#[test]
fn mission_upload_then_download_round_trips_unchanged() {
    let (mut link, mut gcs) = setup();
    let items = sample_mission();
    let mut t = 0.0;
    let sent = upload(&mut link, &mut gcs, &items, &mut t);
    assert!(mission_acks(&sent).is_empty(), "ack waits for the engine");
    let a = take_all(&mut link);
    let Action::SetMission(m, _) = &a[0].action else {
        panic!("{a:?}")
    };
    assert_eq!(m.len(), 5);
    assert_eq!(m[0].kind, ItemKind::Takeoff);
    assert!((m[0].target.z - 10.0).abs() < 1e-6);
    assert!((m[1].target.y - 50.0).abs() < 0.2, "{:?}", m[1].target);
    // Local NED (10 m north, 5 m east, 12 m up) → ENU (5, 10, 12).
    assert!((m[2].target - supertwist_control::Vec3::new(5.0, 10.0, 12.0)).norm() < 1e-9);
    assert!(
        (m[3].target.z - 10.0).abs() < 0.01,
        "AMSL 498 m is 10 m above home"
    );
    assert_eq!(m[4].kind, ItemKind::ReturnToLaunch);
    link.tick(&snap(t + 0.01));
    assert_eq!(
        mission_acks(&drain(&mut link)),
        vec![MavMissionResult::MAV_MISSION_ACCEPTED]
    );
    let back = download(&mut link, &mut gcs);
    assert_eq!(back.len(), items.len());
    for (a, b) in items.iter().zip(&back) {
        assert!(same_item(a, b), "{a:?}\n{b:?}");
    }
    assert_eq!(back[0].current, 1, "item 0 is current");
    assert_eq!(link.stats().missions_accepted, 1);
}

#[test]
fn mission_current_is_streamed_and_sent_on_change() {
    let (mut link, mut gcs) = setup();
    let mut t = 0.0;
    upload(&mut link, &mut gcs, &sample_mission(), &mut t);
    take_all(&mut link);
    link.tick(&snap(1.0));
    let msgs = drain(&mut link);
    let cur: Vec<u16> = all_of!(msgs, MISSION_CURRENT)
        .iter()
        .map(|c| c.total)
        .collect();
    assert!(!cur.is_empty() && cur.iter().all(|&n| n == 5), "{cur:?}");
    link.tick(&VehicleSnapshot {
        mission_index: 2,
        ..snap(1.01)
    });
    assert!(drain(&mut link)
        .iter()
        .any(|m| matches!(m, MavMessage::MISSION_CURRENT(c) if c.seq == 2)));
    link.note_events(
        1.02,
        &Events {
            waypoint_reached: Some(2),
            ..Default::default()
        },
    );
    assert!(matches!(
        drain(&mut link)[..],
        [MavMessage::MISSION_ITEM_REACHED(
            MISSION_ITEM_REACHED_DATA { seq: 2 }
        )]
    ));
}

#[test]
fn legacy_float_items_and_requests_work() {
    let (mut link, mut gcs) = start_upload(1);
    gcs.send(
        &mut link,
        0.01,
        MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
            x: 47.3982,
            y: 8.5456,
            z: 15.0,
            seq: 0,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        }),
    );
    assert!(matches!(take_all(&mut link)[0].action, Action::SetMission(ref m, _) if m.len() == 1));
    link.tick(&snap(0.02));
    drain(&mut link);
    gcs.send(
        &mut link,
        0.03,
        MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq: 0,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        }),
    );
    let msgs = drain(&mut link);
    let MavMessage::MISSION_ITEM(i) = &msgs[0] else {
        panic!("{msgs:?}")
    };
    assert_eq!((i.x, i.y, i.z), (47.3982, 8.5456, 15.0));
}

#[test]
fn upload_requests_are_retried_then_cancelled() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, mission_count(2));
    let mut requests = 0;
    let mut cancelled_at = None;
    for k in 0..400 {
        let t = k as f64 * 0.01;
        link.tick(&snap(t));
        let msgs = drain(&mut link);
        requests += msgs
            .iter()
            .filter(|m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == 0))
            .count();
        if mission_acks(&msgs) == vec![MavMissionResult::MAV_MISSION_OPERATION_CANCELLED] {
            assert!(texts(&msgs)[0].contains("timed out"), "{:?}", texts(&msgs));
            cancelled_at = Some(t);
            break;
        }
    }
    assert_eq!(requests, 6, "first request + 5 retries");
    let t = cancelled_at.expect("upload cancelled");
    assert!((t - 3.0).abs() < 0.02, "cancelled at {t}");
    assert_eq!(link.stats().mission_failures, 1);
    assert!(link.next_action().is_none());
}

#[test]
fn a_retry_answered_late_still_completes_the_upload() {
    let (mut link, mut gcs) = start_upload(2);
    let items = sample_mission();
    // The ground station misses request 0; the vehicle asks again at 0.5 s.
    link.tick(&snap(0.6));
    assert!(drain(&mut link)
        .iter()
        .any(|m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == 0)));
    gcs.send(
        &mut link,
        0.61,
        MavMessage::MISSION_ITEM_INT(items[0].clone()),
    );
    // A duplicate of item 0 and an item from the future are not taken.
    gcs.send(
        &mut link,
        0.62,
        MavMessage::MISSION_ITEM_INT(items[0].clone()),
    );
    let mut future = items[3].clone();
    future.seq = 5;
    gcs.send(&mut link, 0.63, MavMessage::MISSION_ITEM_INT(future));
    assert_eq!(requested(&drain(&mut link)), vec![1, 1]);
    gcs.send(
        &mut link,
        0.64,
        MavMessage::MISSION_ITEM_INT(items[1].clone()),
    );
    assert!(matches!(take_all(&mut link)[0].action, Action::SetMission(ref m, _) if m.len() == 2));
}

#[test]
fn terrain_and_unsupported_items_fail_the_upload_with_reason() {
    let (mut link, mut gcs) = setup();
    let mut items = sample_mission();
    items[1].frame = MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT;
    let mut t = 0.0;
    let msgs = upload(&mut link, &mut gcs, &items, &mut t);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME]
    );
    let text = texts(&msgs).join(" ");
    assert!(
        text.contains("mission item 1") && text.contains("terrain"),
        "{text}"
    );
    assert!(link.next_action().is_none());

    let mut items = sample_mission();
    items[2].command = MavCmd::MAV_CMD_DO_SET_SERVO;
    let msgs = upload(&mut link, &mut gcs, &items, &mut t);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_UNSUPPORTED]
    );

    let mut items = sample_mission();
    items[1].x = 950_000_000; // 95° latitude
    let msgs = upload(&mut link, &mut gcs, &items, &mut t);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_INVALID_PARAM5_X]
    );
    assert_eq!(link.stats().mission_failures, 3);
    assert!(link.mission().is_empty());
}

#[test]
fn an_item_with_an_unknown_enum_value_fails_the_upload_at_once() {
    let (mut link, mut gcs) = start_upload(1);
    let items = sample_mission();
    // Encode a valid item, then patch its frame byte to 99 and fix the CRC.
    let f = gcs
        .enc
        .encode(&MavMessage::MISSION_ITEM_INT(items[1].clone()))
        .unwrap();
    let mut b = f.bytes().to_vec();
    let plen = b[1] as usize;
    let frame_offset = 10 + 34; // payload offset of `frame` in MISSION_ITEM_INT
    assert!(frame_offset < 10 + plen);
    b[frame_offset] = 99;
    let crc = mavlink::calculate_crc(&b[1..10 + plen], MavMessage::extra_crc(73));
    b[10 + plen..10 + plen + 2].copy_from_slice(&crc.to_le_bytes());
    link.receive(0.01, &b);
    let msgs = drain(&mut link);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_ERROR]
    );
    assert_eq!(link.stats().rx.unparsable, 1);
}

#[test]
fn too_many_items_and_other_mission_types_are_refused() {
    let (mut link, mut gcs) = setup();
    gcs.send(&mut link, 0.0, mission_count(1000));
    let msgs = drain(&mut link);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_NO_SPACE]
    );
    assert!(texts(&msgs)[0].contains("at most 256"));
    gcs.send(
        &mut link,
        0.0,
        MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: 3,
            target_system: 1,
            target_component: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
            opaque_id: 0,
        }),
    );
    assert_eq!(
        mission_acks(&drain(&mut link)),
        vec![MavMissionResult::MAV_MISSION_UNSUPPORTED]
    );
    // A fence download is an empty list, so ground stations that ask are satisfied.
    gcs.send(
        &mut link,
        0.0,
        request_list(MavMissionType::MAV_MISSION_TYPE_RALLY),
    );
    assert!(matches!(
        drain(&mut link)[..],
        [MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: 0,
            mission_type: MavMissionType::MAV_MISSION_TYPE_RALLY,
            ..
        })]
    ));
}

#[test]
fn engine_refusal_of_a_mission_keeps_the_old_one() {
    let (mut link, mut gcs) = setup();
    let mut t = with_sample_mission(&mut link, &mut gcs);
    let short = &sample_mission()[..2];
    upload(&mut link, &mut gcs, short, &mut t);
    let a = take_all(&mut link);
    link.complete(
        a[0].token,
        ActionResult::Denied("armed in autonomous".into()),
    );
    let msgs = drain(&mut link);
    assert_eq!(
        mission_acks(&msgs),
        vec![MavMissionResult::MAV_MISSION_DENIED]
    );
    assert_eq!(texts(&msgs), vec!["mission refused: armed in autonomous"]);
    assert_eq!(link.mission().len(), 5);
}

#[test]
fn clear_all_and_empty_upload_clear_the_mission() {
    let (mut link, mut gcs) = setup();
    let mut t = with_sample_mission(&mut link, &mut gcs);
    gcs.send(
        &mut link,
        t,
        MavMessage::MISSION_CLEAR_ALL(MISSION_CLEAR_ALL_DATA {
            target_system: 1,
            target_component: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        }),
    );
    assert_eq!(take_all(&mut link)[0].action, Action::ClearMission);
    link.tick(&snap(t + 0.01));
    assert_eq!(
        mission_acks(&drain(&mut link)),
        vec![MavMissionResult::MAV_MISSION_ACCEPTED]
    );
    assert!(link.mission().is_empty());
    assert!(download(&mut link, &mut gcs).is_empty());
    // An upload of zero items is a clear too.
    upload(&mut link, &mut gcs, &[], &mut t);
    assert_eq!(take_all(&mut link)[0].action, Action::ClearMission);
}

#[test]
fn set_current_is_an_action_and_answered_with_mission_current() {
    let (mut link, mut gcs) = setup();
    let t = with_sample_mission(&mut link, &mut gcs);
    let set = |seq| {
        MavMessage::MISSION_SET_CURRENT(MISSION_SET_CURRENT_DATA {
            seq,
            target_system: 1,
            target_component: 1,
        })
    };
    gcs.send(&mut link, t, set(3));
    assert_eq!(take_all(&mut link)[0].action, Action::SetCurrent(3));
    assert!(matches!(
        drain(&mut link)[..],
        [MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
            seq: 3,
            total: 5,
            ..
        })]
    ));
    gcs.send(&mut link, t, set(9));
    assert!(link.next_action().is_none());
    assert!(texts(&drain(&mut link))[0].contains("does not exist"));
}

#[test]
fn missions_loaded_from_files_can_be_downloaded() {
    let (mut link, mut gcs) = setup();
    let plan = crate::mission_file::parse_mission(
        "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.397742\t8.545594\t488\t1\n\
         1\t0\t3\t22\t0\t0\t0\t0\t0\t0\t5\t1\n\
         2\t0\t3\t16\t0\t0\t0\t0\t47.3980\t8.5460\t5\t1\n",
        "m.waypoints",
        None,
    )
    .unwrap();
    link.set_mission(&plan.raw);
    let back = download(&mut link, &mut gcs);
    assert_eq!(back.len(), 2);
    assert_eq!(back[1].x, 473_980_000);
    assert_eq!(back[1].frame, MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT);
    // And from controller items.
    link.set_mission_items(&plan.items);
    let back = download(&mut link, &mut gcs);
    assert!((back[1].x - 473_980_000).abs() <= 1, "{}", back[1].x);
    assert!((back[1].z - 5.0).abs() < 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Parameters

fn param_values(msgs: &[MavMessage]) -> Vec<(String, f32, u16, u16)> {
    let values = all_of!(msgs, PARAM_VALUE);
    values
        .iter()
        .map(|p| {
            let name = p.param_id.to_str().unwrap().to_string();
            (name, p.param_value, p.param_index, p.param_count)
        })
        .collect()
}

#[test]
fn param_list_streams_every_parameter() {
    let (mut link, mut gcs) = setup();
    gcs.send(
        &mut link,
        0.0,
        MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
            target_system: 1,
            target_component: 1,
        }),
    );
    let mut got = Vec::new();
    for k in 0..10 {
        link.tick(&snap(k as f64 * 0.02));
        got.extend(param_values(&drain(&mut link)));
    }
    let n = params::PARAMS.len() + 1;
    assert_eq!(got.len(), n);
    for (i, (name, value, index, count)) in got.iter().enumerate() {
        assert_eq!(*index as usize, i);
        assert_eq!(*count as usize, n);
        if i == n - 1 {
            assert_eq!(name, TAKEOFF_ALT_PARAM);
            assert_eq!(*value, 2.5);
            continue;
        }
        assert_eq!(name, params::PARAMS[i].name);
        assert_eq!(*value, params::PARAMS[i].get(&ControllerConfig::default()));
    }
    assert!(got
        .iter()
        .any(|(n, v, _, _)| n == "STA_LAM_X" && *v == 10.0));
    assert!(got
        .iter()
        .any(|(n, v, _, _)| n == "STA_ALP_ROLL" && *v == 5.0));
    assert!(got.iter().any(|(n, _, _, _)| n == "LIM_TILT_DEG"));
}

#[test]
fn param_read_by_name_and_index() {
    let (mut link, mut gcs) = setup();
    let read = |index: i16, name: &str| {
        MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: index,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
        })
    };
    gcs.send(&mut link, 0.0, read(-1, "STA_K_Z"));
    gcs.send(&mut link, 0.0, read(0, ""));
    gcs.send(&mut link, 0.0, read(-1, "NO_SUCH"));
    gcs.send(&mut link, 0.0, read(500, ""));
    let v = param_values(&drain(&mut link));
    assert_eq!(v.len(), 2);
    assert_eq!((v[0].0.as_str(), v[0].1), ("STA_K_Z", 2.0));
    assert_eq!(v[1].0, "STA_LAM_X");
    assert_eq!(link.stats().ignored, 2);
}

#[test]
fn param_set_applies_to_the_controller_config() {
    let (mut link, mut gcs) = setup();
    let set = |name: &str, v: f32| {
        MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: v,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        })
    };
    gcs.send(&mut link, 0.0, set("STA_LAM_ROLL", 20.0));
    let v = param_values(&drain(&mut link));
    assert_eq!((v[0].0.as_str(), v[0].1), ("STA_LAM_ROLL", 20.0));
    let a = take_all(&mut link);
    let Action::SetParam {
        name,
        value,
        config,
    } = &a[0].action
    else {
        panic!()
    };
    assert_eq!((*name, *value), ("STA_LAM_ROLL", 20.0));
    assert_eq!(config.gains.lambda[3], 20.0);
    assert_eq!(link.controller_config().gains.lambda[3], 20.0);
    // Out of range: the value in force is echoed, the reason told.
    gcs.send(&mut link, 0.0, set("LIM_TILT_DEG", 120.0));
    let msgs = drain(&mut link);
    let v = param_values(&msgs);
    assert!((v[0].1 - 35.0).abs() < 1e-4, "{v:?}");
    assert!(texts(&msgs)[0].contains("out of range"));
    assert!(link.next_action().is_none());
    gcs.send(&mut link, 0.0, set("BOGUS", 1.0));
    assert!(texts(&drain(&mut link))[0].contains("unknown parameter BOGUS"));
}

// ---------------------------------------------------------------------------------------------
// Status texts

#[test]
fn long_statustext_is_chunked_and_duplicates_are_dropped() {
    let mut link = new_link();
    let long = "x".repeat(120);
    link.statustext(MavSeverity::MAV_SEVERITY_INFO, &long);
    let msgs = drain(&mut link);
    let chunks: Vec<(u16, u8, usize)> = all_of!(msgs, STATUSTEXT)
        .iter()
        .map(|s| (s.id, s.chunk_seq, s.text.to_str().unwrap().len()))
        .collect();
    assert_eq!(chunks.len(), 3);
    assert!(chunks.iter().all(|c| c.0 != 0 && c.0 == chunks[0].0));
    assert_eq!(chunks.iter().map(|c| c.2).sum::<usize>(), 120);
    assert_eq!(
        chunks.iter().map(|c| c.1).collect::<Vec<_>>(),
        vec![0, 1, 2]
    );
    link.statustext(MavSeverity::MAV_SEVERITY_INFO, &long);
    assert!(drain(&mut link).is_empty(), "same text within 0.5 s");
    link.tick(&snap(1.0));
    drain(&mut link);
    link.statustext(MavSeverity::MAV_SEVERITY_INFO, &long);
    assert_eq!(drain(&mut link).len(), 3);
}

#[test]
fn mission_events_become_statustext() {
    let mut link = new_link();
    link.note_events(
        3.0,
        &Events {
            mission_complete: true,
            disarmed: true,
            ..Default::default()
        },
    );
    assert_eq!(
        texts(&drain(&mut link)),
        vec!["mission complete", "landed and disarmed"]
    );
}

// ---------------------------------------------------------------------------------------------
// Robustness

#[test]
fn garbage_bad_crc_and_unknown_messages_are_counted_and_ignored() {
    let (mut link, mut gcs) = setup();
    link.receive(0.0, &[]);
    link.receive(0.0, b"hello, vehicle");
    link.receive(0.0, &[0xFD; 300]);
    let mut f = gcs
        .enc
        .encode(&cmd_long(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]))
        .unwrap()
        .bytes()
        .to_vec();
    let n = f.len();
    f[n - 2] ^= 0xFF;
    link.receive(0.0, &f);
    // Unknown message id 0x0F0F0F.
    let mut u = vec![0xFD, 2, 0, 0, 9, 255, 190, 0x0F, 0x0F, 0x0F, 1, 2];
    let crc = mavlink::calculate_crc(&u[1..], 0);
    u.extend_from_slice(&crc.to_le_bytes());
    link.receive(0.0, &u);
    // A known message the vehicle does not handle.
    gcs.send(
        &mut link,
        0.0,
        MavMessage::SYSTEM_TIME(SYSTEM_TIME_DATA::default()),
    );
    assert!(link.next_action().is_none());
    assert!(drain(&mut link).is_empty());
    let s = link.stats();
    assert_eq!(s.rx.datagrams, 6);
    assert!(s.rx.garbage_bytes >= 14, "{s:?}");
    assert_eq!(s.rx.bad_crc, 1);
    assert_eq!(s.rx.unknown_messages, 1);
    assert_eq!(s.ignored, 1);
    assert!(s.rejected() >= 3);
}

#[test]
fn a_flood_keeps_every_queue_bounded() {
    // 10,000 messages per second for 10 s of simulated time, ticks at 100 Hz: commands,
    // parameter reads, mission requests, sticks and garbage, with an engine that takes actions
    // and a transport that sends everything each tick; then the same with nobody draining.
    for drain_each_tick in [true, false] {
        let (mut link, mut gcs) = setup();
        let mut max_out = 0;
        let mut max_actions = 0;
        let mut t = 0.0;
        for k in 0..1000 {
            t = k as f64 * 0.01;
            for j in 0..100 {
                let m = match j % 5 {
                    0 => cmd_long(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]),
                    1 => MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                        param_index: (j % 30) as i16,
                        target_system: 1,
                        target_component: 1,
                        param_id: "".into(),
                    }),
                    2 => request_int(0),
                    3 => manual(0, 0, 500, 0),
                    _ => {
                        link.receive(t, &[0x55; 40]);
                        continue;
                    }
                };
                gcs.send(&mut link, t, m);
            }
            max_actions = max_actions.max(link.actions_waiting());
            if drain_each_tick {
                take_all(&mut link);
            }
            link.tick(&snap(t));
            max_out = max_out.max(link.frames_waiting());
            if drain_each_tick {
                while link.pop_frame().is_some() {}
            }
        }
        let cfg = LinkConfig::default();
        assert!(max_out <= cfg.max_outgoing, "{max_out}");
        assert!(max_actions <= cfg.max_actions, "{max_actions}");
        assert!(link.pending.len() <= 4 * cfg.max_actions);
        let s = link.stats();
        assert_eq!(s.rx.messages, 80_000);
        if !drain_each_tick {
            assert!(s.frames_dropped > 0 && s.actions_dropped > 0, "{s:?}");
        } else {
            assert_eq!(s.frames_dropped, 0, "{s:?}");
        }
        // Still answering: a heartbeat goes out at the next second.
        while link.pop_frame().is_some() {}
        link.tick(&snap(t + 1.0));
        assert!(drain(&mut link)
            .iter()
            .any(|m| matches!(m, MavMessage::HEARTBEAT(_))));
    }
}

#[test]
fn arbitrary_datagrams_never_panic() {
    use proptest::prelude::*;
    proptest!(|(chunks in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..300), 1..8))| {
        let mut link = new_link();
        for c in &chunks {
            link.receive(0.0, c);
        }
        link.tick(&snap(0.1));
        while link.pop_frame().is_some() {}
    });
}

#[test]
fn arbitrary_valid_messages_never_panic() {
    use proptest::prelude::*;
    // Random payloads for every message the vehicle handles, framed with valid CRCs.
    let ids: Vec<u32> = [
        0u32, 11, 20, 21, 23, 39, 40, 43, 44, 45, 47, 51, 69, 73, 75, 76, 41,
    ]
    .to_vec();
    proptest!(|(picks in proptest::collection::vec((0usize..17, proptest::collection::vec(any::<u8>(), 0..60)), 1..30))| {
        let mut link = new_link();
        for (k, (i, payload)) in picks.iter().enumerate() {
            let id = ids[*i];
            let mut f = vec![0xFD, payload.len() as u8, 0, 0, k as u8, 255, 190, id as u8, (id >> 8) as u8, 0];
            f.extend_from_slice(payload);
            let crc = mavlink::calculate_crc(&f[1..], MavMessage::extra_crc(id));
            f.extend_from_slice(&crc.to_le_bytes());
            link.receive(k as f64 * 0.01, &f);
            while link.next_action().is_some() {}
        }
        link.tick(&snap(1.0));
        link.tick(&snap(5.0));
        while link.pop_frame().is_some() {}
    });
}

// ---------------------------------------------------------------------------------------------
// What a PX4 ground station sends

fn px4_mode_cmd(m: Px4Mode) -> MavMessage {
    let (main, sub) = m.main_sub();
    cmd_long(
        MavCmd::MAV_CMD_DO_SET_MODE,
        params(&[1.0, main as f32, sub as f32]),
    )
}

#[test]
fn px4_auto_sub_modes_become_the_commands_they_name() {
    let (mut link, mut gcs) = setup();
    for (m, want) in [
        (
            Px4Mode::AutoMission,
            Action::SetMode(FlightMode::Autonomous),
        ),
        (Px4Mode::AutoLoiter, Action::Hold),
        (Px4Mode::AutoRtl, Action::ReturnToLaunch),
        (Px4Mode::AutoLand, Action::Land),
        (Px4Mode::AutoTakeoff, Action::Takeoff { alt_m: 2.5 }),
        (Px4Mode::Manual, Action::SetMode(FlightMode::Manual)),
        (Px4Mode::Altctl, Action::SetMode(FlightMode::Altitude)),
        (Px4Mode::Posctl, Action::SetMode(FlightMode::GpsFixed)),
    ] {
        gcs.send(&mut link, 0.0, px4_mode_cmd(m));
        let a = take_all(&mut link);
        assert_eq!(a.len(), 1, "{m:?}");
        assert_eq!(a[0].action, want, "{m:?}");
    }
    // SET_MODE carries the same numbers in custom_mode.
    gcs.send(
        &mut link,
        0.0,
        MavMessage::SET_MODE(SET_MODE_DATA {
            custom_mode: Px4Mode::AutoRtl.custom_mode(),
            target_system: 1,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        }),
    );
    assert_eq!(take_all(&mut link)[0].action, Action::ReturnToLaunch);
}

#[test]
fn heartbeat_names_the_auto_sub_mode_the_controller_flies() {
    let mut link = new_link();
    link.tick(&VehicleSnapshot {
        mode: FlightMode::Autonomous,
        task: Some(Px4Mode::AutoRtl),
        ..snap(0.0)
    });
    assert_eq!(
        all_of!(drain(&mut link), HEARTBEAT)[0].custom_mode,
        Px4Mode::AutoRtl.custom_mode()
    );
    // Degraded to altitude: ALTCTL, whatever was asked.
    link.tick(&VehicleSnapshot {
        mode: FlightMode::Altitude,
        task: Some(Px4Mode::AutoRtl),
        ..snap(1.0)
    });
    assert_eq!(
        all_of!(drain(&mut link), HEARTBEAT)[0].custom_mode,
        Px4Mode::Altctl.custom_mode()
    );
}

#[test]
fn takeoff_altitude_parameter_sets_the_nan_takeoff_altitude() {
    let (mut link, mut gcs) = setup();
    let mut id = [0u8; 16];
    id[..TAKEOFF_ALT_PARAM.len()].copy_from_slice(TAKEOFF_ALT_PARAM.as_bytes());
    gcs.send(
        &mut link,
        0.0,
        MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: 10.0,
            target_system: 1,
            target_component: 1,
            param_id: id.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }),
    );
    let vals = param_values(&drain(&mut link));
    assert_eq!(vals[0].0, TAKEOFF_ALT_PARAM);
    assert_eq!(vals[0].1, 10.0);
    let mut p = [0.0f32; 7];
    p[6] = f32::NAN;
    gcs.send(&mut link, 0.0, cmd_long(MavCmd::MAV_CMD_NAV_TAKEOFF, p));
    assert_eq!(
        take_all(&mut link)[0].action,
        Action::Takeoff { alt_m: 10.0 }
    );
}

#[test]
fn force_disarm_message_interval_and_origin_are_answered() {
    let (mut link, mut gcs) = setup();
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            params(&[0.0, 21196.0]),
        ),
    );
    assert_eq!(
        take_all(&mut link)[0].action,
        Action::Disarm { force: true }
    );
    // GPS_GLOBAL_ORIGIN on request.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_REQUEST_MESSAGE, params(&[49.0])),
    );
    let msgs = drain(&mut link);
    assert!(acks(&msgs).contains(&(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        MavResult::MAV_RESULT_ACCEPTED
    )));
    assert_eq!(all_of!(msgs, GPS_GLOBAL_ORIGIN).len(), 1);
    // ATTITUDE at 50 Hz: about 500 in 10 s (25 by default).
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            params(&[30.0, 20_000.0]),
        ),
    );
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            MavResult::MAV_RESULT_ACCEPTED
        )]
    );
    let mut n = 0;
    for k in 0..1000 {
        link.tick(&snap(k as f64 * 0.01));
        n += all_of!(drain(&mut link), ATTITUDE).len();
    }
    assert!((490..=510).contains(&n), "{n} ATTITUDE in 10 s");
    // BATTERY_STATUS (147) is a stream (MAVSDK's `set_rate_battery`).
    gcs.send(
        &mut link,
        10.0,
        cmd_long(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, params(&[147.0, 5e5])),
    );
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            MavResult::MAV_RESULT_ACCEPTED
        )]
    );
    // GET_MESSAGE_INTERVAL reads it back (µs), -1 when off, 0 for a message not streamed.
    for (id, expected) in [(147.0, 500_000), (30.0, 20_000), (105.0, 0)] {
        gcs.send(
            &mut link,
            10.0,
            cmd_long(MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL, params(&[id])),
        );
        let mi = all_of!(drain(&mut link), MESSAGE_INTERVAL);
        assert_eq!((mi[0].message_id as f32, mi[0].interval_us), (id, expected));
    }
    gcs.send(
        &mut link,
        10.0,
        cmd_long(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, params(&[147.0, -1.0])),
    );
    drain(&mut link);
    gcs.send(
        &mut link,
        10.0,
        cmd_long(MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL, params(&[147.0])),
    );
    assert_eq!(
        all_of!(drain(&mut link), MESSAGE_INTERVAL)[0].interval_us,
        -1
    );
    // An id we do not send (HIGHRES_IMU): UNSUPPORTED.
    gcs.send(
        &mut link,
        10.0,
        cmd_long(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, params(&[105.0, 1e6])),
    );
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            MavResult::MAV_RESULT_UNSUPPORTED
        )]
    );
}

#[test]
fn reposition_targets_follow_the_command_frame_and_are_bounded() {
    let (mut link, mut gcs) = setup();
    link.tick(&snap(0.0));
    drain(&mut link);
    let home = GeoPoint::DEFAULT_HOME;
    let local = LocalFrame::new(home).unwrap();
    let north = local.to_geodetic([0.0, 20.0, 0.0]);
    // COMMAND_INT in GLOBAL_RELATIVE_ALT_INT (degE7, m above home), speed 3 m/s.
    gcs.send(
        &mut link,
        0.0,
        MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            param1: 3.0,
            param2: 1.0,
            param3: 0.0,
            param4: f32::NAN,
            x: crate::frames::deg_to_e7(north.lat_deg),
            y: crate::frames::deg_to_e7(north.lon_deg),
            z: 8.0,
            command: MavCmd::MAV_CMD_DO_REPOSITION,
            target_system: 1,
            target_component: 1,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            current: 0,
            autocontinue: 0,
        }),
    );
    match &take_all(&mut link)[..] {
        [PendingAction {
            action: Action::Reposition { target, speed_mps },
            ..
        }] => {
            assert!(
                (target[1] - 20.0).abs() < 0.05 && target[0].abs() < 0.05,
                "{target:?}"
            );
            assert!((target[2] - 8.0).abs() < 1e-3, "{target:?}");
            assert_eq!(*speed_mps, Some(3.0));
        }
        other => panic!("{other:?}"),
    }
    // COMMAND_LONG: degrees and AMSL altitude (PX4's reading); NaN latitude keeps the point.
    let amsl = (home.alt_m + 6.0) as f32;
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_DO_REPOSITION,
            [-1.0, 1.0, 0.0, f32::NAN, f32::NAN, f32::NAN, amsl],
        ),
    );
    match &take_all(&mut link)[..] {
        [PendingAction {
            action: Action::Reposition { target, speed_mps },
            ..
        }] => {
            assert!(
                target[0].abs() < 1e-6 && target[1].abs() < 1e-6,
                "{target:?}"
            );
            assert!((target[2] - 6.0).abs() < 0.01, "{target:?}");
            assert_eq!(*speed_mps, None);
        }
        other => panic!("{other:?}"),
    }
    // An altitude of 10 m AMSL is below home (488 m): denied with the numbers.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(
            MavCmd::MAV_CMD_DO_REPOSITION,
            [-1.0, 1.0, 0.0, f32::NAN, f32::NAN, f32::NAN, 10.0],
        ),
    );
    assert!(take_all(&mut link).is_empty());
    let msgs = drain(&mut link);
    assert_eq!(
        acks(&msgs),
        vec![(MavCmd::MAV_CMD_DO_REPOSITION, MavResult::MAV_RESULT_DENIED)]
    );
    assert!(texts(&msgs)[0].contains("above home"), "{:?}", texts(&msgs));
}

#[test]
fn health_bits_and_battery_follow_the_snapshot() {
    use super::telemetry::{battery_status, sys_status, BatterySnapshot};
    use MavSysStatusSensor as S;
    let mut s = VehicleSnapshot {
        battery: Some(BatterySnapshot {
            voltage_v: 15.2,
            current_a: 17.5,
            remaining: 0.634,
            consumed_ah: 1.83,
            cells: 4,
            warning: 0,
        }),
        ..Default::default()
    };
    let MavMessage::SYS_STATUS(st) = sys_status(&s, 0.0) else {
        panic!()
    };
    // MAVSDK's health_all_ok: gyro, accel, mag present and healthy, GPS healthy, armable.
    for bit in [
        S::MAV_SYS_STATUS_SENSOR_3D_GYRO,
        S::MAV_SYS_STATUS_SENSOR_3D_ACCEL,
        S::MAV_SYS_STATUS_SENSOR_3D_MAG,
        S::MAV_SYS_STATUS_SENSOR_GPS,
        S::MAV_SYS_STATUS_SENSOR_BATTERY,
        S::MAV_SYS_STATUS_PREARM_CHECK,
    ] {
        assert!(st.onboard_control_sensors_present.contains(bit), "{bit:?}");
        assert!(st.onboard_control_sensors_health.contains(bit), "{bit:?}");
    }
    assert_eq!(
        (st.voltage_battery, st.current_battery, st.battery_remaining),
        (15_200, 1_750, 63)
    );
    let Some(MavMessage::BATTERY_STATUS(b)) = battery_status(&s) else {
        panic!()
    };
    assert_eq!(b.voltages[..5], [3_800, 3_800, 3_800, 3_800, u16::MAX]);
    assert_eq!((b.current_battery, b.current_consumed), (1_750, 1_830));
    assert_eq!(b.battery_remaining, 63);
    assert_eq!(
        b.charge_state,
        MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_OK
    );
    // Not armable: PREARM_CHECK present but not healthy; a critical battery is unhealthy.
    s.prearm_failure = Some("battery low");
    s.battery.as_mut().unwrap().warning = 2;
    let MavMessage::SYS_STATUS(st) = sys_status(&s, 0.0) else {
        panic!()
    };
    assert!(!st
        .onboard_control_sensors_health
        .contains(S::MAV_SYS_STATUS_PREARM_CHECK));
    assert!(!st
        .onboard_control_sensors_health
        .contains(S::MAV_SYS_STATUS_SENSOR_BATTERY));
    let Some(MavMessage::BATTERY_STATUS(b)) = battery_status(&s) else {
        panic!()
    };
    assert_eq!(
        b.charge_state,
        MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_CRITICAL
    );
    // Without a battery: unknown in SYS_STATUS, no BATTERY_STATUS.
    s.battery = None;
    let MavMessage::SYS_STATUS(st) = sys_status(&s, 0.0) else {
        panic!()
    };
    assert_eq!(
        (st.voltage_battery, st.current_battery, st.battery_remaining),
        (u16::MAX, -1, -1)
    );
    assert!(battery_status(&s).is_none());
}

#[test]
fn standard_modes_are_listed_reported_and_set() {
    let (mut link, mut gcs) = setup();
    link.tick(&snap(0.0));
    let first = drain(&mut link);
    let cm = all_of!(first, CURRENT_MODE);
    assert_eq!(cm.len(), 1, "CURRENT_MODE at the first tick");
    assert_eq!(cm[0].custom_mode, Px4Mode::Manual.custom_mode());
    // Every mode, 1-based, with its PX4 name and standard mode.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_REQUEST_MESSAGE, params(&[435.0, 0.0])),
    );
    let msgs = drain(&mut link);
    let modes = all_of!(msgs, AVAILABLE_MODES);
    assert_eq!(modes.len(), Px4Mode::ALL.len());
    for (i, m) in modes.iter().enumerate() {
        assert_eq!((m.mode_index as usize, m.number_modes as usize), (i + 1, 8));
        assert_eq!(
            Px4Mode::from_custom_mode(m.custom_mode),
            Some(Px4Mode::ALL[i])
        );
    }
    let posctl = modes
        .iter()
        .find(|m| m.mode_name.to_str().unwrap() == "POSCTL")
        .unwrap();
    assert_eq!(
        posctl.standard_mode,
        MavStandardMode::MAV_STANDARD_MODE_POSITION_HOLD
    );
    // One by index; a bad index is denied.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_REQUEST_MESSAGE, params(&[435.0, 6.0])),
    );
    let one = all_of!(drain(&mut link), AVAILABLE_MODES);
    assert_eq!(one.len(), 1);
    assert_eq!(one[0].custom_mode, Px4Mode::AutoMission.custom_mode());
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_REQUEST_MESSAGE, params(&[435.0, 9.0])),
    );
    assert_eq!(
        acks(&drain(&mut link)),
        vec![(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            MavResult::MAV_RESULT_DENIED
        )]
    );
    // DO_SET_STANDARD_MODE POSITION_HOLD is a request for GPS fixed; ORBIT is refused.
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_DO_SET_STANDARD_MODE, params(&[1.0])),
    );
    assert_eq!(
        take_all(&mut link)[0].action,
        Action::SetMode(FlightMode::GpsFixed)
    );
    gcs.send(
        &mut link,
        0.0,
        cmd_long(MavCmd::MAV_CMD_DO_SET_STANDARD_MODE, params(&[2.0])),
    );
    let msgs = drain(&mut link);
    assert!(acks(&msgs).contains(&(
        MavCmd::MAV_CMD_DO_SET_STANDARD_MODE,
        MavResult::MAV_RESULT_DENIED
    )));
    // A change of mode is reported at once.
    link.tick(&VehicleSnapshot {
        time_s: 0.01,
        mode: FlightMode::GpsFixed,
        intended_mode: FlightMode::GpsFixed,
        ..Default::default()
    });
    let cm = all_of!(drain(&mut link), CURRENT_MODE);
    assert_eq!(cm.len(), 1);
    assert_eq!(
        (cm[0].custom_mode, cm[0].standard_mode),
        (
            Px4Mode::Posctl.custom_mode(),
            MavStandardMode::MAV_STANDARD_MODE_POSITION_HOLD
        )
    );
}
