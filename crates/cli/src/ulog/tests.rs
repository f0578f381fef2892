//! Unit tests of the ULog layers: the byte format, the topic definitions, the row mapping.

use super::format::{types_known, Format};
use super::topics::{self as t, LogRates, NESTED, TOPICS};
use super::*;
use supertwist_control::NominalParams;
use supertwist_sim::{frames::GeoPoint, LogRow, LogSink};

/// A minimal ULog reader for the tests: (type, payload) of every message after the header.
fn messages(bytes: &[u8]) -> Vec<(u8, &[u8])> {
    let mut out = Vec::new();
    let mut i = 16;
    while i + 3 <= bytes.len() {
        let size = u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
        let ty = bytes[i + 2];
        assert!(i + 3 + size <= bytes.len(), "truncated message at {i}");
        out.push((ty, &bytes[i + 3..i + 3 + size]));
        i += 3 + size;
    }
    assert_eq!(i, bytes.len(), "trailing bytes");
    out
}

fn f32_at(p: &[u8], off: usize) -> f32 {
    f32::from_le_bytes(p[off..off + 4].try_into().unwrap())
}

/// Payload of the first data message of `topic`, and the byte offset of `field` in it (the
/// payload starts with the 2-byte msg_id).
fn field<'a>(msgs: &[(u8, &'a [u8])], topic: u16, name: &str) -> (&'a [u8], usize) {
    let (_, p) = msgs
        .iter()
        .find(|(ty, p)| *ty == b'D' && p[..2] == topic.to_le_bytes())
        .unwrap_or_else(|| panic!("no data of topic {topic}"));
    let off = TOPICS[topic as usize]
        .format
        .offset_of(name, &NESTED)
        .unwrap_or_else(|| panic!("no field {name}"));
    (p, 2 + off)
}

fn nominal() -> NominalParams {
    supertwist_control::ControllerConfig::default().vehicle
}

fn sink() -> UlogSink<Vec<u8>> {
    UlogSink::new(
        Vec::new(),
        &[("STA_LAM_X", 10.0), ("LIM_TILT_DEG", 35.0)],
        GeoPoint::DEFAULT_HOME,
        &nominal(),
    )
    .unwrap()
}

fn hover_row(t: f64) -> LogRow {
    let p = nominal();
    LogRow {
        t,
        mode: FlightMode::GpsFixed,
        pos: [1.0, 2.0, 3.0],
        vel: [0.1, 0.2, 0.3],
        euler: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
        u: [p.mass * p.gravity, 0.0, 0.0, 0.0],
        w: [560.0; 4],
        armed: true,
        ..LogRow::ZERO
    }
}

#[test]
fn header_is_magic_version_and_timestamp_then_zero_flag_bits() {
    let b = sink().finish().unwrap();
    assert_eq!(
        &b[..16],
        &[0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35, 0x01, 0, 0, 0, 0, 0, 0, 0, 0]
    );
    assert_eq!(&b[16..19], &[40, 0, b'B']);
    assert!(b[19..59].iter().all(|&x| x == 0));
}

#[test]
fn every_topic_type_is_known_and_starts_with_a_timestamp() {
    for tp in TOPICS.iter() {
        assert!(types_known(&tp.format, &NESTED), "{}", tp.format.name);
        assert_eq!(tp.format.fields[0], ("uint64_t", "timestamp"));
        assert!(tp.format.size(&NESTED) > 8);
    }
    // esc_report[8]: 8 × (8 + 4) bytes.
    let esc = TOPICS[t::ESC_STATUS as usize].format;
    assert_eq!(esc.size(&NESTED), 8 + 2 + 4 + 8 * 12);
}

#[test]
fn formats_subscriptions_and_data_sizes_agree() {
    let mut s = sink();
    s.record(&hover_row(0.0)).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let formats: Vec<&str> = msgs
        .iter()
        .filter(|(ty, _)| *ty == b'F')
        .map(|(_, p)| std::str::from_utf8(p).unwrap())
        .collect();
    assert_eq!(formats.len(), NESTED.len() + TOPICS.len());
    assert_eq!(formats[0], "esc_report:uint64_t timestamp;int32_t esc_rpm;");
    assert!(formats
        .contains(&"vehicle_attitude:uint64_t timestamp;uint64_t timestamp_sample;float[4] q;"));
    let first_a = msgs.iter().position(|(ty, _)| *ty == b'A').unwrap();
    assert!(msgs[..first_a].iter().all(|(ty, _)| b"BIFP".contains(ty)));
    let subs: Vec<(u16, &str)> = msgs
        .iter()
        .filter(|(ty, _)| *ty == b'A')
        .map(|(_, p)| {
            assert_eq!(p[0], 0, "multi_id");
            (
                u16::from_le_bytes([p[1], p[2]]),
                std::str::from_utf8(&p[3..]).unwrap(),
            )
        })
        .collect();
    // Perfect sensors: no groundtruth topics (the vehicle topics are the truth), and no
    // navigation filter: no estimator_status nor estimator_states.
    let groundtruth = TOPICS
        .iter()
        .filter(|t| t.format.name.ends_with("_groundtruth"))
        .count();
    assert_eq!(groundtruth, 3);
    assert_eq!(subs.len(), TOPICS.len() - groundtruth - 2);
    for (id, name) in &subs {
        assert_eq!(TOPICS[*id as usize].format.name, *name);
        assert!(!name.ends_with("_groundtruth"));
        assert!(!name.starts_with("estimator_"), "{name} without a filter");
    }
    // One row: every subscribed topic once, each with its format's size.
    let data: Vec<&[u8]> = msgs
        .iter()
        .filter(|(ty, _)| *ty == b'D')
        .map(|(_, p)| *p)
        .collect();
    assert_eq!(data.len(), subs.len());
    for p in data {
        let id = u16::from_le_bytes([p[0], p[1]]) as usize;
        assert_eq!(p.len() - 2, TOPICS[id].format.size(&NESTED), "topic {id}");
    }
}

#[test]
fn identity_params_are_int32_then_gains_as_float() {
    let b = sink().finish().unwrap();
    let msgs = messages(&b);
    let params: Vec<(&str, &[u8])> = msgs
        .iter()
        .filter(|(ty, _)| *ty == b'P')
        .map(|(_, p)| {
            let k = p[0] as usize;
            (std::str::from_utf8(&p[1..1 + k]).unwrap(), &p[1 + k..])
        })
        .collect();
    assert_eq!(params[0], ("int32_t MAV_TYPE", &2i32.to_le_bytes()[..]));
    assert_eq!(
        params[1],
        ("int32_t SYS_AUTOSTART", &4001i32.to_le_bytes()[..])
    );
    assert_eq!(params[2].0, "float STA_LAM_X");
    assert_eq!(f32_at(params[2].1, 0), 10.0);
    let (_, info) = msgs.iter().find(|(ty, _)| *ty == b'I').unwrap();
    let k = info[0] as usize;
    assert_eq!(&info[1..1 + k], b"char[10] sys_name");
    assert_eq!(&info[1 + k..], b"supertwist");
}

#[test]
fn local_position_is_ned_with_heading() {
    let mut s = sink();
    s.record(&hover_row(0.01)).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let (p, x) = field(&msgs, t::LOCAL_POSITION, "x");
    assert_eq!(u64::from_le_bytes(p[2..10].try_into().unwrap()), 10_000);
    // ENU (1, 2, 3) is NED (2, 1, −3); velocity likewise.
    assert_eq!(
        [f32_at(p, x), f32_at(p, x + 4), f32_at(p, x + 8)],
        [2.0, 1.0, -3.0]
    );
    let (_, vx) = field(&msgs, t::LOCAL_POSITION, "vx");
    assert_eq!(
        [f32_at(p, vx), f32_at(p, vx + 4), f32_at(p, vx + 8)],
        [0.2, 0.1, -0.3]
    );
    // Facing north (ψ = 90° ENU) is heading 0 in NED.
    let (_, h) = field(&msgs, t::LOCAL_POSITION, "heading");
    assert!(f32_at(p, h).abs() < 1e-6);
}

#[test]
fn hover_gives_balanced_motors_and_zero_torque() {
    let mut s = sink();
    s.record(&hover_row(0.0)).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let (p, c) = field(&msgs, t::ACTUATOR_MOTORS, "control");
    let c: Vec<f32> = (0..12).map(|i| f32_at(p, c + 4 * i)).collect();
    assert!(
        c[..4]
            .iter()
            .all(|x| (*x - c[0]).abs() < 1e-6 && *x > 0.05 && *x < 0.95),
        "{c:?}"
    );
    assert!(c[4..].iter().all(|x| x.is_nan()));
    let (p, o) = field(&msgs, t::ACTUATOR_OUTPUTS, "output");
    let pwm = f32_at(p, o);
    assert!((pwm - (1000.0 + 1000.0 * c[0])).abs() < 1e-3, "{pwm}");
    let (p, x) = field(&msgs, t::TORQUE_SETPOINT, "xyz");
    assert_eq!(
        [f32_at(p, x), f32_at(p, x + 4), f32_at(p, x + 8)],
        [0.0, 0.0, 0.0]
    );
    let (p, x) = field(&msgs, t::THRUST_SETPOINT, "xyz");
    let thrust = -f32_at(p, x + 8);
    assert!(thrust > 0.1 && thrust < 0.9, "{thrust}");
    let (p, e) = field(&msgs, t::ESC_STATUS, "esc");
    let rpm = i32::from_le_bytes(p[e + 8..e + 12].try_into().unwrap());
    assert_eq!(rpm, (560.0 * 60.0 / std::f64::consts::TAU).round() as i32);
}

#[test]
fn rate_setpoint_is_the_rows_euler_rate_setpoint_in_body_frd() {
    let mut s = sink();
    let mut row = hover_row(0.0);
    row.euler = [0.0; 3];
    row.euler_rate = [0.1, 0.0, 0.0];
    row.sigma = [0.0, 0.0, 0.0, 0.2, 0.3, 0.0];
    // The engine's Θ̇ + σ_{φ,θ,ψ}.
    row.rate_sp = [0.3, 0.3, 0.0];
    s.record(&row).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let (p, r) = field(&msgs, t::RATES_SETPOINT, "roll");
    // Level: body FRD rates are (φ̇, −θ̇, −ψ̇) of the ENU/FLU Euler rates.
    assert!((f32_at(p, r) - 0.3).abs() < 1e-6);
    assert!((f32_at(p, r + 4) + 0.3).abs() < 1e-6);
    assert_eq!(f32_at(p, r + 8), 0.0);
}

#[test]
fn decimation_follows_the_default_profile_and_full_rate_keeps_every_row() {
    let count = |rates: LogRates| {
        let mut s = sink().with_rates(rates);
        for k in 0..=1000 {
            s.record(&hover_row(k as f64 * 1e-3)).unwrap();
        }
        let b = s.finish().unwrap();
        let msgs = messages(&b);
        let n = |topic: u16| {
            msgs.iter()
                .filter(|(ty, p)| *ty == b'D' && p[..2] == topic.to_le_bytes())
                .count()
        };
        [
            n(t::ANGULAR_VELOCITY),
            n(t::ATTITUDE),
            n(t::LOCAL_POSITION),
            n(t::STATUS),
        ]
    };
    // 1 s of 1 kHz rows, both ends included.
    assert_eq!(count(LogRates::Px4Default), [251, 101, 51, 11]);
    assert_eq!(count(LogRates::Full), [1001; 4]);
}

#[test]
fn status_follows_switches_failsafe_keeps_the_intention() {
    let mut s = sink();
    let mut row = hover_row(0.0);
    s.record(&row).unwrap();
    s.event(
        0.001,
        "mode gps_fixed -> altitude (requires a position fix)",
    )
    .unwrap();
    row.t = 0.001;
    row.mode = FlightMode::Altitude;
    s.record(&row).unwrap();
    s.event(0.002, "mode altitude -> manual (requested)")
        .unwrap();
    row.t = 0.002;
    row.mode = FlightMode::Manual;
    s.record(&row).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let off = TOPICS[t::STATUS as usize]
        .format
        .offset_of("nav_state", &NESTED)
        .unwrap()
        + 2;
    let status: Vec<&[u8]> = msgs
        .iter()
        .filter(|(ty, p)| *ty == b'D' && p[..2] == t::STATUS.to_le_bytes())
        .map(|(_, p)| &p[off..off + 5])
        .collect();
    // nav_state, intention, arming, vehicle type, failsafe: written at each change.
    assert_eq!(
        status,
        vec![
            &[2, 2, 2, 1, 0][..],
            &[1, 2, 2, 1, 1][..],
            &[0, 0, 2, 1, 0][..]
        ]
    );
    let logs: Vec<(u8, &[u8])> = msgs
        .iter()
        .filter(|(ty, _)| *ty == b'L')
        .map(|(_, p)| (p[0], &p[9..]))
        .collect();
    assert_eq!(logs[0].0, b'4');
    assert_eq!(logs[1], (b'5', &b"mode altitude -> manual (requested)"[..]));
}

#[test]
fn long_and_multibyte_strings_are_cut_at_char_boundary() {
    let mut w = UlogWriter::with_info(Vec::new(), &[], &UlogInfo::default()).unwrap();
    w.write_log(1.0, LogLevel::Info, &"é".repeat(MAX_LOG_STRING))
        .unwrap();
    let b = w.into_inner().unwrap();
    let msgs = messages(&b);
    let (_, p) = msgs.last().unwrap();
    assert!(p.len() - 9 <= MAX_LOG_STRING);
    assert!(std::str::from_utf8(&p[9..]).is_ok());
}

#[test]
fn bad_parameter_names_are_refused() {
    for name in ["", "has space", "semi;colon", &"x".repeat(65)] {
        assert!(
            UlogSink::new(
                Vec::new(),
                &[(name, 1.0)],
                GeoPoint::DEFAULT_HOME,
                &nominal()
            )
            .is_err(),
            "{name}"
        );
    }
}

#[test]
fn writing_rows_does_not_grow_the_buffer() {
    let mut s = sink().with_rates(LogRates::Full);
    s.writer()
        .write_log(0.0, LogLevel::Info, &"x".repeat(MAX_LOG_STRING))
        .unwrap();
    let cap = s.writer().buf_capacity();
    for k in 0..1000 {
        s.record(&hover_row(k as f64 * 0.01)).unwrap();
    }
    assert_eq!(s.writer().buf_capacity(), cap);
}

#[test]
fn micros_rounds_and_clamps() {
    assert_eq!(micros(1.5), 1_500_000);
    assert_eq!(micros(-1.0), 0);
    assert_eq!(micros(f64::NAN), 0);
    assert_eq!(micros(0.0000015), 2);
}

#[test]
fn modes_map_to_px4_nav_states() {
    assert_eq!(nav_state(FlightMode::Manual), 0);
    assert_eq!(nav_state(FlightMode::Altitude), 1);
    assert_eq!(nav_state(FlightMode::GpsFixed), 2);
    assert_eq!(nav_state(FlightMode::Autonomous), 3);
}

#[test]
fn format_offsets_count_nested_types() {
    let f = Format {
        name: "x",
        fields: &[
            ("uint64_t", "timestamp"),
            ("esc_report[2]", "e"),
            ("bool", "b"),
        ],
    };
    assert_eq!(f.offset_of("b", &NESTED), Some(8 + 24));
    assert_eq!(f.size(&NESTED), 33);
    assert_eq!(f.offset_of("nope", &NESTED), None);
}

/// A sink whose estimate differs from the truth (a navigation filter).
fn filter_sink() -> UlogSink<Vec<u8>> {
    let mut cfg = UlogConfig::new(GeoPoint::DEFAULT_HOME, &nominal());
    cfg.estimate_differs = true;
    cfg.mission = vec![
        ([0.0, 0.0, 5.0], 3),
        ([10.0, 0.0, 5.0], 0),
        ([10.0, 0.0, 0.0], 4),
    ];
    UlogSink::with_config(Vec::new(), &[], cfg).unwrap()
}

#[test]
fn with_a_filter_the_vehicle_topics_carry_the_estimate_and_groundtruth_the_truth() {
    let mut s = filter_sink();
    let mut row = hover_row(0.0);
    row.est.pos = [1.5, 2.0, 3.0];
    row.est.position_valid = true;
    row.est.altitude_valid = false;
    s.record(&row).unwrap();
    let b = s.finish().unwrap();
    let msgs = messages(&b);
    let (p, x) = field(&msgs, t::LOCAL_POSITION, "x");
    assert_eq!([f32_at(p, x), f32_at(p, x + 4)], [2.0, 1.5]);
    let (_, zv) = field(&msgs, t::LOCAL_POSITION, "z_valid");
    assert_eq!(p[zv], 0, "altitude not valid");
    let (p, x) = field(&msgs, t::LOCAL_POSITION_GROUNDTRUTH, "x");
    assert_eq!([f32_at(p, x), f32_at(p, x + 4)], [2.0, 1.0]);
    let (p, f) = field(&msgs, t::FAILSAFE_FLAGS, "local_altitude_invalid");
    assert_eq!((p[f], p[f + 1]), (1, 0), "altitude invalid, position valid");
}

#[test]
fn the_triplet_names_the_previous_current_and_next_items_in_autonomous_only() {
    let ps = NESTED[1];
    assert_eq!(ps.name, "position_setpoint");
    let size = ps.size(&NESTED);
    let read = |row: LogRow| {
        let mut s = filter_sink();
        s.record(&row).unwrap();
        let b = s.finish().unwrap();
        let msgs = messages(&b);
        let (p, off) = field(&msgs, t::SETPOINT_TRIPLET, "previous");
        let valid = ps.offset_of("valid", &NESTED).unwrap();
        let ty = ps.offset_of("type", &NESTED).unwrap();
        let lon = ps.offset_of("lon", &NESTED).unwrap();
        (0..3)
            .map(|k| {
                let q = off + k * size;
                let lon = f64::from_le_bytes(p[q + lon..q + lon + 8].try_into().unwrap());
                (p[q + valid], p[q + ty], lon)
            })
            .collect::<Vec<_>>()
    };
    let mut row = hover_row(1.0);
    row.mode = FlightMode::Autonomous;
    row.mission_index = 1;
    let sp = read(row);
    assert_eq!(
        sp.iter().map(|s| (s.0, s.1)).collect::<Vec<_>>(),
        [(1, 3), (1, 0), (1, 4)]
    );
    // Item 1 is 10 m east of item 0: a larger longitude.
    assert!(sp[1].2 > sp[0].2);
    row.mission_index = 2;
    assert_eq!(read(row)[2].0, 0, "no item after the last");
    row.mode = FlightMode::GpsFixed;
    assert!(
        read(row).iter().all(|s| s.0 == 0),
        "no triplet outside a mission"
    );
}

#[test]
fn the_ideal_imu_measures_gravity_at_rest_and_the_acceleration_in_flight() {
    let read = |accel_up: f64| {
        let mut s = sink();
        for k in 0..=20 {
            let t = k as f64 * 1e-3;
            let mut row = hover_row(t);
            row.euler = [0.0; 3];
            row.vel = [0.0, 0.0, accel_up * t];
            s.record(&row).unwrap();
        }
        let b = s.finish().unwrap();
        let msgs = messages(&b);
        let last = msgs
            .iter()
            .rfind(|(ty, p)| *ty == b'D' && p[..2] == t::SENSOR_COMBINED.to_le_bytes())
            .unwrap()
            .1;
        let off = 2 + TOPICS[t::SENSOR_COMBINED as usize]
            .format
            .offset_of("accelerometer_m_s2", &NESTED)
            .unwrap();
        [0, 1, 2].map(|k| f32_at(last, off + 4 * k))
    };
    // FRD: the specific force of a vehicle at rest points up, −g on z.
    let rest = read(0.0);
    assert!(
        rest[0].abs() < 1e-6 && (rest[2] + 9.81).abs() < 1e-4,
        "{rest:?}"
    );
    let climbing = read(2.0);
    assert!((climbing[2] + 11.81).abs() < 1e-3, "{climbing:?}");
}

#[test]
fn isa_gives_sea_level_pressure_and_density() {
    let (p, t, rho) = more::isa(0.0);
    assert!((p - 101_325.0).abs() < 1e-6 && (t - 15.0).abs() < 1e-9);
    assert!((rho - 1.225).abs() < 1e-3, "{rho}");
    let (p1000, ..) = more::isa(1000.0);
    assert!((p1000 - 89_875.0).abs() < 10.0, "{p1000}");
}

#[test]
fn rows_recorded_in_batches_write_the_same_log_as_one_by_one() {
    // A changing flight: rates, a switch and the last row's topics written at the finish.
    let row = |k: usize| {
        let t = k as f64 * 1e-3;
        LogRow {
            mode: if k < 700 {
                FlightMode::GpsFixed
            } else {
                FlightMode::Autonomous
            },
            euler: [0.1 * t.sin(), -0.05 * t, 1.0 + 0.2 * t],
            euler_rate: [0.1 * t.cos(), -0.05, 0.2],
            vel: [t, -t, 0.5 * t],
            ..hover_row(t)
        }
    };
    let rows: Vec<LogRow> = (0..=1234).map(row).collect();
    let mut one = sink();
    for r in &rows {
        one.record(r).unwrap();
    }
    let mut batched = sink();
    for chunk in rows.chunks(100) {
        batched.record_all(chunk).unwrap();
    }
    assert_eq!(one.finish().unwrap(), batched.finish().unwrap());
}
