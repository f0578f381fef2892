//! `[log] ulog_rates = "full"` writes every `log.ulg` topic at every plant step, whatever the
//! rate of `log.csv`; the default writes each at PX4's logger interval (vehicle_attitude at
//! 100 Hz, vehicle_gps_position at 10 Hz).

mod common;
use common::*;

use std::collections::HashMap;

/// Number of data messages per topic name in a ULog file (a minimal reader of the 'A' and 'D'
/// messages).
fn samples_per_topic(bytes: &[u8]) -> HashMap<String, usize> {
    let mut names = HashMap::new();
    let mut counts = HashMap::new();
    let mut i = 16;
    while i + 3 <= bytes.len() {
        let size = u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
        let body = &bytes[i + 3..i + 3 + size];
        match bytes[i + 2] {
            b'A' => {
                let id = u16::from_le_bytes([body[1], body[2]]);
                names.insert(id, String::from_utf8(body[3..].to_vec()).unwrap());
            }
            b'D' => {
                let id = u16::from_le_bytes([body[0], body[1]]);
                *counts.entry(names[&id].clone()).or_insert(0) += 1;
            }
            _ => {}
        }
        i += 3 + size;
    }
    assert_eq!(i, bytes.len(), "the file ends with a whole message");
    counts
}

#[test]
fn full_rate_logs_every_topic_at_every_step() {
    let dir = scratch("ulog-full-rate");
    write(&dir, "default.toml", TAKEOFF_3S);
    write(
        &dir,
        "full.toml",
        &format!("{TAKEOFF_3S}\n[log]\nulog_rates = \"full\"\n"),
    );
    supertwist_ok(&dir, &["run", "default.toml", "--out", "d", "-q"]);
    supertwist_ok(&dir, &["run", "full.toml", "--out", "f", "-q"]);

    // 3 s at 1 ms: 3001 steps, both ends included.
    let full = samples_per_topic(&std::fs::read(dir.join("f/log.ulg")).unwrap());
    for topic in [
        "vehicle_attitude",
        "vehicle_angular_velocity",
        "vehicle_gps_position",
        "sensor_combined",
        "actuator_motors",
    ] {
        assert_eq!(full[topic], 3001, "{topic} at full rate");
    }
    let default = samples_per_topic(&std::fs::read(dir.join("d/log.ulg")).unwrap());
    assert_eq!(default["vehicle_attitude"], 301);
    assert_eq!(default["vehicle_gps_position"], 31);
    // log.csv keeps its own rate (50 Hz) in both.
    for d in ["d", "f"] {
        let csv = std::fs::read_to_string(dir.join(d).join("log.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 151, "{d}/log.csv");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
