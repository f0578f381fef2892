//! pyulog (the PX4 project's reader) reads the `log.ulg` that `supertwist run` writes:
//! `ulog_info` lists the topics, `ulog_params` the gains, `ulog_messages` the mode change and
//! the refusal, and `ulog2csv` gives positions that match `log.csv` at every logged instant
//! (ENU → NED), with `nav_state` following the modes.

#[path = "py/pyenv.rs"]
mod pyenv;

mod common;

use std::{collections::HashMap, path::Path, process::Command};

use supertwist_cli::frames;
use supertwist_sim::LogRow;

/// Hovers in GPS fixed, asks for autonomous without a mission (refused) at 0.5 s, switches to
/// altitude at 1 s and climbs on the stick.
const SCENARIO: &str = r#"
name = "ulog_check"
[sim]
duration_s = 2.0
initial_position_m = [1.0, 2.0, 3.0]
initial_mode = "gps_fixed"
[[modes]]
t_s = 0.5
mode = "autonomous"
[[modes]]
t_s = 1.0
mode = "altitude"
[[pilot]]
t_s = 1.0
throttle = 0.5
[[pilot]]
t_s = 2.0
throttle = 0.9
"#;

fn tool(venv: &Path, name: &str, args: &[&str]) -> String {
    let out = Command::new(pyenv::bin(venv, name))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("running {name}: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{name} {args:?} failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn read_csv(path: &Path) -> (HashMap<String, usize>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .enumerate()
        .map(|(i, h)| (h.to_string(), i))
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn pyulog_reads_log_ulg_and_its_positions_match_log_csv() {
    let venv = pyenv::venv();
    let dir = common::scratch("ulog-pyulog");
    common::write(&dir, "s.toml", SCENARIO);
    // Every 5th step: 401 rows in log.csv.
    let o = common::supertwist(&dir, &["run", "s.toml", "--out", "o", "--log-every", "5"]);
    let (out, err) = common::text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let od = dir.join("o");
    let ulg = od.join("log.ulg");
    let p = ulg.to_str().unwrap();

    let info = tool(&venv, "ulog_info", &[p]);
    assert!(info.contains("sys_name: supertwist"), "{info}");
    assert!(!info.to_lowercase().contains("corrupt"), "{info}");
    for topic in [
        "vehicle_local_position",
        "vehicle_local_position_setpoint",
        "vehicle_attitude",
        "vehicle_attitude_setpoint",
        "vehicle_angular_velocity",
        "vehicle_global_position",
        "vehicle_status",
        "actuator_outputs",
        "vehicle_rates_setpoint",
        "vehicle_torque_setpoint",
        "vehicle_thrust_setpoint",
        "actuator_motors",
        "esc_status",
    ] {
        assert!(info.contains(topic), "{topic} missing:\n{info}");
    }
    let params = tool(&venv, "ulog_params", &[p]);
    for name in ["MAV_TYPE", "SYS_AUTOSTART", "STA_LAM_X", "LIM_TILT_DEG"] {
        assert!(params.contains(name), "{name} missing:\n{params}");
    }
    let msgs = tool(&venv, "ulog_messages", &[p]);
    assert!(
        msgs.contains("request for autonomous refused: requires a mission"),
        "{msgs}"
    );
    assert!(
        msgs.contains("mode gps_fixed -> altitude (requested)"),
        "{msgs}"
    );

    let csv_dir = dir.join("csv");
    std::fs::create_dir_all(&csv_dir).unwrap();
    tool(&venv, "ulog2csv", &["-o", csv_dir.to_str().unwrap(), p]);
    let (col, ulog_rows) = read_csv(&csv_dir.join("log_vehicle_local_position_0.csv"));
    let text = std::fs::read_to_string(od.join("log.csv")).unwrap();
    let csv_rows: Vec<LogRow> = text
        .lines()
        .skip(1)
        .map(|l| LogRow::parse_csv_line(l).unwrap())
        .collect();
    assert_eq!(csv_rows.len(), 401);
    let by_time: HashMap<u64, &LogRow> = csv_rows
        .iter()
        .map(|r| ((r.t * 1e6).round() as u64, r))
        .collect();
    // Position is logged at 50 Hz (PX4's default profile) from the 200 Hz rows, and at the
    // last instant: every ULog sample is a log.csv row.
    assert!(
        ulog_rows.len() >= csv_rows.len() / 4,
        "{} position samples",
        ulog_rows.len()
    );
    let last = ulog_rows.last().unwrap()[col["timestamp"]];
    assert_eq!(
        last,
        (csv_rows[csv_rows.len() - 1].t * 1e6).round(),
        "ends with the run"
    );
    let mut climbed = false;
    for u in &ulog_rows {
        let t_us = u[col["timestamp"]] as u64;
        let c = by_time
            .get(&t_us)
            .unwrap_or_else(|| panic!("no log.csv row at {t_us} µs"));
        let ned = frames::enu_to_ned(c.pos);
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            // f32 in the ULog.
            assert!(
                (u[col[*name]] - ned[k]).abs() < 1e-5 * (1.0 + ned[k].abs()),
                "{name} at t = {}: ulog {} vs csv {}",
                c.t,
                u[col[*name]],
                ned[k]
            );
        }
        climbed |= c.pos[2] > 3.05;
    }
    assert!(climbed, "the altitude-mode climb is in both logs");
    let (h, rows) = read_csv(&csv_dir.join("log_vehicle_status_0.csv"));
    let nav = h["nav_state"];
    assert_eq!(rows[0][nav], 2.0, "gps_fixed is POSCTL");
    assert_eq!(rows[rows.len() - 1][nav], 1.0, "altitude is ALTCTL");
    std::fs::remove_dir_all(&dir).unwrap();
}
