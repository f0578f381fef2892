//! The default flight's `log.ulg`, read with pyulog, carries every topic and field that Flight
//! Review plots for a multicopter (main page, PID analysis, GPS map and 3D view), with PX4's
//! type and plausible values (finite, in range, and equal to `log.csv` where both hold the
//! quantity); the topics whose data the run does not have are absent rather than faked; the
//! file is at most 8 MB. On the sensors scenario (a navigation filter in the loop) the vehicle
//! topics carry the estimate and the `*_groundtruth` topics the truth, as PX4 SITL logs them,
//! `estimator_status` carries the filter's test ratios, accuracies and status bits, and
//! `estimator_states` the filter's state and variances in EKF2's slots.
//!
//! The fact table below was written from Flight Review's plotting code (`app/plot_app/`:
//! `configured_plots.py` for the main page, `pid_analysis_plots.py` with `rate_response.py` and
//! `gyro_filter_analysis.py` for the PID analysis page, `plotted_tables.py` for the title and the
//! info table, `plotting.py` for the map, `helper.py` for the vehicle type and the thrust and
//! torque setpoints and the GPS fields, `tornado_handlers/three_d.py` for the 3D view; the topic
//! list is `helper.load_ulog_file`'s message filter). The spectra (`DataPlotFFT`,
//! `DataPlotSpec`) are drawn only for topics logged at 100 Hz or more. Field types are PX4
//! v1.14's `msg/*.msg`
//! (`vehicle_gps_position` with integer `lat`/`lon`/`alt`, read as such for `ver_data_format` < 2).

#[path = "py/pyenv.rs"]
mod pyenv;

mod common;

use std::{collections::HashMap, path::Path, process::Command};

use serde_json::Value;
use supertwist_cli::frames;
use supertwist_sim::{LogRow, Scenario};

/// What a field must hold.
#[derive(Clone, Copy, Debug)]
enum Check {
    /// Finite everywhere.
    Finite,
    /// Finite and within [lo, hi] everywhere.
    Range(f64, f64),
    /// Finite and within [lo, hi] while armed; NaN (PX4's "stopped") while disarmed.
    RangeArmed(f64, f64),
    /// PX4's "not set": NaN everywhere (the run has no such reference).
    Unset,
}

use Check::*;

/// (topic, fields, PX4 type, check, where Flight Review reads it).
type Fact = (
    &'static str,
    &'static [&'static str],
    &'static str,
    Check,
    &'static str,
);

const QUAT: &[&str] = &["q[0]", "q[1]", "q[2]", "q[3]"];
const XYZ: &[&str] = &["xyz[0]", "xyz[1]", "xyz[2]"];

/// Every field Flight Review reads of the topics we write.
const FACTS: &[Fact] = &[
    (
        "vehicle_local_position",
        &["x", "y", "z"],
        "float",
        Range(-1e4, 1e4),
        "configured_plots: position and local position plots; plotted_tables: distance",
    ),
    (
        "vehicle_local_position",
        &["vx", "vy", "vz"],
        "float",
        Range(-50.0, 50.0),
        "configured_plots: velocity; plotted_tables: speeds",
    ),
    (
        "vehicle_local_position",
        &["xy_valid", "z_valid", "v_xy_valid", "v_z_valid"],
        "bool",
        Range(1.0, 1.0),
        "plotted_tables: valid samples",
    ),
    (
        "vehicle_local_position",
        &["ref_lat"],
        "double",
        Range(-90.0, 90.0),
        "plotting.plot_map: anchor",
    ),
    (
        "vehicle_local_position",
        &["ref_lon"],
        "double",
        Range(-180.0, 180.0),
        "plotting.plot_map: anchor",
    ),
    (
        "vehicle_local_position",
        &["ref_timestamp"],
        "uint64_t",
        Range(0.0, 0.0),
        "plotting.plot_map: anchor (the reference is set before the flight)",
    ),
    (
        "vehicle_local_position_setpoint",
        &["x", "y", "z"],
        "float",
        Range(-1e4, 1e4),
        "configured_plots: position setpoints",
    ),
    (
        "vehicle_local_position_setpoint",
        &["vx", "vy", "vz"],
        "float",
        Unset,
        "configured_plots: velocity setpoints",
    ),
    (
        "vehicle_global_position",
        &["alt"],
        "float",
        Range(-500.0, 9000.0),
        "configured_plots: altitude estimate",
    ),
    (
        "vehicle_attitude",
        QUAT,
        "float",
        Range(-1.0, 1.0),
        "pyulog add_roll_pitch_yaw: roll/pitch/yaw plots, tilt; three_d; rate_response angle steps",
    ),
    (
        "vehicle_attitude_setpoint",
        &["q_d[0]", "q_d[1]", "q_d[2]", "q_d[3]"],
        "float",
        Range(-1.0, 1.0),
        "roll_d/pitch_d/yaw_d setpoints; rate_response angle steps",
    ),
    (
        "vehicle_attitude_setpoint",
        &["yaw_sp_move_rate"],
        "float",
        Unset,
        "configured_plots: yaw FF setpoint",
    ),
    (
        "vehicle_angular_velocity",
        XYZ,
        "float",
        Range(-35.0, 35.0),
        "configured_plots: angular rates, FFT, PSD; pid_analysis",
    ),
    (
        "vehicle_angular_velocity",
        &["timestamp_sample"],
        "uint64_t",
        Finite,
        "rate_response: time base",
    ),
    (
        "vehicle_rates_setpoint",
        &["roll", "pitch", "yaw"],
        "float",
        Range(-35.0, 35.0),
        "configured_plots and pid_analysis: rate setpoints, step response",
    ),
    (
        "vehicle_thrust_setpoint",
        XYZ,
        "float",
        Range(-1.5, 0.0),
        "helper.ActuatorControls: thrust (pid_analysis thrust band)",
    ),
    (
        "vehicle_torque_setpoint",
        XYZ,
        "float",
        Range(-1.5, 1.5),
        "helper.ActuatorControls: torque setpoints (actuator controls plots)",
    ),
    (
        "actuator_motors",
        &["control[0]", "control[1]", "control[2]", "control[3]"],
        "float",
        RangeArmed(0.0, 1.0),
        "pid_analysis: dynamic control allocation",
    ),
    (
        "actuator_outputs",
        &["noutputs"],
        "uint32_t",
        Range(4.0, 4.0),
        "configured_plots: actuator outputs",
    ),
    (
        "actuator_outputs",
        &["output[0]", "output[1]", "output[2]", "output[3]"],
        "float",
        Range(900.0, 2000.0),
        "configured_plots: actuator outputs (PWM, µs)",
    ),
    (
        "esc_status",
        &[
            "esc[0].esc_rpm",
            "esc[1].esc_rpm",
            "esc[2].esc_rpm",
            "esc[3].esc_rpm",
        ],
        "int32_t",
        Range(0.0, 30000.0),
        "gyro_filter_analysis: motor rpm",
    ),
    (
        "esc_status",
        &["esc_online_flags"],
        "uint8_t",
        Range(15.0, 15.0),
        "gyro_filter_analysis: online ESCs",
    ),
    (
        "vehicle_status",
        &["nav_state"],
        "uint8_t",
        Range(0.0, 3.0),
        "helper.get_flight_mode_changes: mode shading; three_d",
    ),
    (
        "vehicle_status",
        &["arming_state"],
        "uint8_t",
        Range(1.0, 2.0),
        "gyro_filter_analysis.get_flying_intervals",
    ),
    (
        "vehicle_status",
        &["is_vtol", "in_transition_mode"],
        "bool",
        Range(0.0, 0.0),
        "configured_plots: VTOL states",
    ),
    (
        "vehicle_status",
        &["vehicle_type"],
        "uint8_t",
        Range(1.0, 1.0),
        "configured_plots: VTOL states",
    ),
    (
        "vehicle_status",
        &["failsafe", "failsafe_and_user_took_over"],
        "bool",
        Range(0.0, 1.0),
        "failsafe shading",
    ),
    (
        "vehicle_land_detected",
        &["landed"],
        "bool",
        Range(0.0, 1.0),
        "gyro_filter_analysis.get_flying_intervals (PID analysis windows)",
    ),
    (
        "battery_status",
        &["voltage_v", "voltage_filtered_v"],
        "float",
        Range(12.0, 16.8),
        "configured_plots: power (4S pack)",
    ),
    (
        "battery_status",
        &["current_a", "current_filtered_a"],
        "float",
        Range(0.0, 60.0),
        "configured_plots: power",
    ),
    (
        "battery_status",
        &["discharged_mah"],
        "float",
        Range(0.0, 5000.0),
        "configured_plots: power",
    ),
    (
        "battery_status",
        &["remaining"],
        "float",
        Range(0.0, 1.0),
        "configured_plots: power",
    ),
    (
        "vehicle_gps_position",
        &["lat"],
        "int32_t",
        Range(-90e7, 90e7),
        "plotting.plot_map, leaflet, three_d: track (1e-7 deg)",
    ),
    (
        "vehicle_gps_position",
        &["lon"],
        "int32_t",
        Range(-180e7, 180e7),
        "plotting.plot_map, leaflet, three_d: track (1e-7 deg)",
    ),
    (
        "vehicle_gps_position",
        &["alt"],
        "int32_t",
        Range(-500e3, 9000e3),
        "configured_plots: GPS altitude; three_d (mm AMSL)",
    ),
    (
        "vehicle_gps_position",
        &["fix_type", "satellites_used"],
        "uint8_t",
        Range(3.0, 10.0),
        "plot_map and three_d: fixes > 2; configured_plots: GPS uncertainty",
    ),
    (
        "vehicle_gps_position",
        &["eph", "epv"],
        "float",
        Range(0.0, 50.0),
        "configured_plots: GPS uncertainty",
    ),
    (
        "vehicle_gps_position",
        &["noise_per_ms", "jamming_indicator"],
        "int32_t",
        Range(0.0, 0.0),
        "configured_plots: GPS noise and jamming",
    ),
    (
        "vehicle_gps_position",
        &["time_utc_usec"],
        "uint64_t",
        Range(1.7e15, 1.8e15),
        "three_d: UTC offset; plotted_tables: flight date",
    ),
    (
        "vehicle_gps_position",
        &["vel_m_s"],
        "float",
        Range(0.0, 50.0),
        "configured_plots: ground speed (from GPS)",
    ),
    (
        "sensor_combined",
        &[
            "accelerometer_m_s2[0]",
            "accelerometer_m_s2[1]",
            "accelerometer_m_s2[2]",
        ],
        "float",
        Range(-60.0, 60.0),
        "configured_plots: raw acceleration, acceleration PSD, sampling regularity",
    ),
    (
        "sensor_combined",
        &["gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]"],
        "float",
        Range(-35.0, 35.0),
        "configured_plots: raw angular speed",
    ),
    (
        "vehicle_air_data",
        &["baro_alt_meter"],
        "float",
        Range(-500.0, 9000.0),
        "configured_plots: barometer altitude",
    ),
    (
        "sensor_baro",
        &["temperature"],
        "float",
        Range(-60.0, 60.0),
        "configured_plots: temperature",
    ),
    (
        "vehicle_magnetometer",
        &[
            "magnetometer_ga[0]",
            "magnetometer_ga[1]",
            "magnetometer_ga[2]",
        ],
        "float",
        Range(-1.0, 1.0),
        "configured_plots: raw magnetic field, thrust and magnetic field",
    ),
    (
        "vehicle_angular_acceleration",
        XYZ,
        "float",
        Range(-1e3, 1e3),
        "configured_plots: angular acceleration FFT and PSD",
    ),
    (
        "manual_control_setpoint",
        &["roll", "pitch", "yaw", "throttle", "aux1", "aux2"],
        "float",
        Range(-1.0, 1.0),
        "configured_plots: manual control inputs; three_d: sticks",
    ),
    (
        "manual_control_setpoint",
        &["x", "y", "r"],
        "float",
        Range(-1.0, 1.0),
        "configured_plots: stick plot and three_d: sticks, under PX4 <= v1.13's names",
    ),
    (
        "manual_control_setpoint",
        &["z"],
        "float",
        Range(0.0, 1.0),
        "configured_plots and three_d: throttle in [0, 1] (PX4 <= v1.13)",
    ),
    (
        "vehicle_status",
        &["rc_signal_lost"],
        "bool",
        Range(0.0, 1.0),
        "configured_plots: RC quality (RC lost, detected; PX4 <= v1.13's field)",
    ),
    (
        "manual_control_switches",
        &["mode_slot"],
        "uint8_t",
        Range(1.0, 4.0),
        "configured_plots: flight mode switch",
    ),
    (
        "manual_control_switches",
        &["kill_switch"],
        "uint8_t",
        Range(3.0, 3.0),
        "configured_plots: kill switch (3 = off)",
    ),
    (
        "position_setpoint_triplet",
        &["current.lat"],
        "double",
        Range(-90.0, 90.0),
        "plotting.plot_map: mission setpoints",
    ),
    (
        "position_setpoint_triplet",
        &["current.lon"],
        "double",
        Range(-180.0, 180.0),
        "plotting.plot_map: mission setpoints",
    ),
    (
        "position_setpoint_triplet",
        &["current.alt"],
        "float",
        Range(-500.0, 9000.0),
        "configured_plots: altitude setpoint",
    ),
    (
        "rate_ctrl_status",
        &["rollspeed_integ", "pitchspeed_integ", "yawspeed_integ"],
        "float",
        Range(-1.0, 1.0),
        "configured_plots and pid_analysis: rate integral (*100)",
    ),
    (
        "input_rc",
        &["rssi"],
        "int32_t",
        Range(0.0, 100.0),
        "configured_plots: RC quality (RSSI / 100; drawn where load_ulog_file's filter keeps input_rc)",
    ),
    (
        "input_rc",
        &["rc_lost"],
        "bool",
        Range(0.0, 1.0),
        "configured_plots: RC quality (RC lost indicator)",
    ),
    (
        "failsafe_flags",
        &[
            "local_position_invalid",
            "local_altitude_invalid",
            "manual_control_signal_lost",
        ],
        "bool",
        Range(0.0, 1.0),
        "helper.load_ulog_file: failsafe flags",
    ),
];

/// Topics Flight Review reads that the default run has no data for: they must be absent (not
/// faked). Each names what is missing.
const LEFT_OUT: &[(&str, &str)] = &[
    (
        "estimator_status",
        "no navigation filter in the default run",
    ),
    (
        "vehicle_local_position_groundtruth",
        "no filter: vehicle_local_position is the truth",
    ),
    (
        "vehicle_attitude_groundtruth",
        "no filter: vehicle_attitude is the truth",
    ),
    ("vehicle_angular_velocity_groundtruth", "no filter"),
    (
        "estimator_states",
        "no navigation filter in the default run",
    ),
];

fn run_python(venv: &Path, script: &str, args: &[&str]) {
    let py = pyenv::bin(venv, "python");
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/py")
        .join(script);
    let out = Command::new(&py)
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("running {py:?}: {e}"));
    assert!(
        out.status.success(),
        "{script:?} failed: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn num(v: &Value) -> f64 {
    match v {
        Value::Null => f64::NAN,
        Value::Bool(b) => f64::from(u8::from(*b)),
        v => v.as_f64().unwrap_or_else(|| panic!("not a number: {v}")),
    }
}

struct Log {
    topics: HashMap<String, HashMap<String, (String, Vec<f64>)>>,
    params: HashMap<String, (f64, String)>,
    info: HashMap<String, String>,
}

fn load(json: &Path) -> Log {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let topics = v["topics"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(name, fields)| {
            let fields = fields
                .as_object()
                .unwrap()
                .iter()
                .map(|(f, d)| {
                    let vals = d["values"].as_array().unwrap().iter().map(num).collect();
                    (f.clone(), (d["type"].as_str().unwrap().to_string(), vals))
                })
                .collect();
            (name.clone(), fields)
        })
        .collect();
    let params = v["params"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, p)| (k.clone(), (num(&p[0]), p[1].as_str().unwrap().to_string())))
        .collect();
    let info = v["info"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, s)| (k.clone(), s.as_str().unwrap().to_string()))
        .collect();
    Log {
        topics,
        params,
        info,
    }
}

impl Log {
    fn series(&self, topic: &str, field: &str) -> &[f64] {
        &self.topics[topic]
            .get(field)
            .unwrap_or_else(|| panic!("{topic}.{field} missing"))
            .1
    }

    /// (csv row, ulog sample index) of the samples of `topic` that have a `log.csv` row at
    /// their timestamp (log.csv is at 50 Hz, the ULog at its per-topic rates); at least a
    /// fifth of the samples must have one (every sample of a topic at 50 Hz or slower, every
    /// fifth of one at 250 Hz).
    fn matched<'a>(&self, topic: &str, rows: &'a HashMap<u64, LogRow>) -> Vec<(&'a LogRow, usize)> {
        let ts = self.series(topic, "timestamp");
        let m: Vec<(&LogRow, usize)> = ts
            .iter()
            .enumerate()
            .filter_map(|(i, t)| rows.get(&(*t as u64)).map(|row| (row, i)))
            .collect();
        assert!(
            m.len() * 5 >= ts.len(),
            "{topic}: {} of {} samples at a log.csv row",
            m.len(),
            ts.len()
        );
        m
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn default_flight_ulog_has_what_flight_review_reads() {
    let venv = pyenv::venv();
    let dir = common::scratch("ulog-flight-review");
    let o = common::supertwist(&dir, &["run", "--out", "o"]);
    let (out, err) = common::text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let ulg = dir.join("o/log.ulg");
    let size = std::fs::metadata(&ulg).unwrap().len();
    assert!(size <= 8_000_000, "log.ulg is {size} bytes");
    let json = dir.join("dump.json");
    run_python(
        &venv,
        "ulog_dump.py",
        &[ulg.to_str().unwrap(), json.to_str().unwrap()],
    );
    let log = load(&json);

    // Identity: the title says Quadrotor, the info table names a generic quadrotor airframe.
    assert_eq!(log.params["MAV_TYPE"], (2.0, "int".to_string()));
    assert_eq!(log.params["SYS_AUTOSTART"], (4001.0, "int".to_string()));
    assert_eq!(log.info["sys_name"], "supertwist");
    assert_eq!(log.info["ver_hw"], "SITL");
    // ver_sw: the commit the binary was built from (build.rs), the crate version outside git.
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    match head {
        Some(h) if std::env::var_os("SUPERTWIST_GIT_HASH").is_none() => {
            assert_eq!(log.info["ver_sw"], h, "ver_sw is the checked-out commit")
        }
        _ => assert!(!log.info["ver_sw"].is_empty()),
    }
    assert!(
        log.params.contains_key("STA_LAM_X"),
        "the gains stay parameters"
    );

    for (topic, fields, ty, check, by) in FACTS {
        assert!(
            log.topics.contains_key(*topic),
            "{topic} missing (read by {by})"
        );
        let samples = log.series(topic, "timestamp").len();
        for f in *fields {
            let (t, vals) = &log.topics[*topic]
                .get(*f)
                .unwrap_or_else(|| panic!("{topic}.{f} missing (read by {by})"));
            assert_eq!(t, ty, "type of {topic}.{f}");
            assert_eq!(vals.len(), samples);
            assert!(!vals.is_empty(), "{topic}.{f} has no samples");
            match *check {
                Finite => assert!(vals.iter().all(|v| v.is_finite()), "{topic}.{f} not finite"),
                Range(lo, hi) => {
                    for v in vals {
                        assert!(
                            v.is_finite() && *v >= lo && *v <= hi,
                            "{topic}.{f} = {v}, expected [{lo}, {hi}]"
                        );
                    }
                }
                RangeArmed(lo, hi) => {
                    let arming = log.series("vehicle_status", "arming_state");
                    let st = log.series("vehicle_status", "timestamp");
                    let ts = log.series(topic, "timestamp");
                    for (v, t) in vals.iter().zip(ts) {
                        // The arming state of the last status at or before t.
                        let k = st.partition_point(|s| s <= t).max(1) - 1;
                        if arming[k] == 2.0 {
                            assert!(*v >= lo && *v <= hi, "{topic}.{f} = {v} at {t} while armed");
                        } else {
                            assert!(v.is_nan(), "{topic}.{f} = {v} at {t} while disarmed");
                        }
                    }
                }
                Unset => assert!(
                    vals.iter().all(|v| v.is_nan()),
                    "{topic}.{f}: expected NaN (not set)"
                ),
            }
        }
        let ts = log.series(topic, "timestamp");
        assert!(
            ts.windows(2).all(|w| w[0] < w[1]),
            "{topic} timestamps increase"
        );
    }
    for (topic, why) in LEFT_OUT {
        assert!(
            !log.topics.contains_key(*topic),
            "{topic} is written, but {why}"
        );
    }

    // Quaternions are unit.
    for (topic, q) in [
        ("vehicle_attitude", "q"),
        ("vehicle_attitude_setpoint", "q_d"),
    ] {
        let c: Vec<&[f64]> = (0..4)
            .map(|i| log.series(topic, &format!("{q}[{i}]")))
            .collect();
        for k in 0..c[0].len() {
            let n: f64 = c.iter().map(|s| s[k] * s[k]).sum();
            assert!((n - 1.0).abs() < 1e-5, "|{topic}.{q}| = {n}");
        }
    }
    // Logging rates of PX4's default profile: 250 Hz body rates, 100 Hz attitude, 50 Hz position,
    // 10 Hz status (median interval; status is also written at each change). The angular
    // acceleration at the body rates' 250 Hz: Flight Review draws its FFT and spectrogram only
    // at 100 Hz or more.
    for (topic, us) in [
        ("vehicle_angular_velocity", 4_000.0),
        ("vehicle_rates_setpoint", 4_000.0),
        ("vehicle_angular_acceleration", 4_000.0),
        ("vehicle_attitude", 10_000.0),
        ("sensor_combined", 10_000.0),
        ("vehicle_local_position", 20_000.0),
        ("vehicle_torque_setpoint", 4_000.0),
        ("rate_ctrl_status", 20_000.0),
        ("esc_status", 100_000.0),
        ("actuator_motors", 100_000.0),
        ("vehicle_gps_position", 100_000.0),
        ("vehicle_magnetometer", 100_000.0),
        ("manual_control_setpoint", 100_000.0),
        ("position_setpoint_triplet", 200_000.0),
        ("input_rc", 500_000.0),
    ] {
        let ts = log.series(topic, "timestamp");
        let mut d: Vec<f64> = ts.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        assert_eq!(d[d.len() / 2], us, "{topic} interval");
    }

    // Consistency with log.csv, sample by sample.
    let text = std::fs::read_to_string(dir.join("o/log.csv")).unwrap();
    let rows: HashMap<u64, LogRow> = text
        .lines()
        .skip(1)
        .map(|l| {
            let r = LogRow::parse_csv_line(l).unwrap();
            ((r.t * 1e6).round() as u64, r)
        })
        .collect();
    let last_t = rows.keys().max().copied().unwrap();
    for (row, i) in log.matched("vehicle_local_position", &rows) {
        let p = frames::enu_to_ned(row.pos);
        let v = frames::enu_to_ned(row.vel);
        for (k, a) in ["x", "y", "z"].iter().enumerate() {
            assert!(
                close(log.series("vehicle_local_position", a)[i], p[k], 1e-6),
                "{a} at {}",
                row.t
            );
        }
        for (k, a) in ["vx", "vy", "vz"].iter().enumerate() {
            assert!(
                close(log.series("vehicle_local_position", a)[i], v[k], 1e-6),
                "{a} at {}",
                row.t
            );
        }
    }
    let lp_t = log.series("vehicle_local_position", "timestamp");
    assert_eq!(
        lp_t[lp_t.len() - 1] as u64,
        last_t,
        "the log ends at the run's end"
    );
    for (row, i) in log.matched("vehicle_attitude", &rows) {
        let q = frames::quat_ned_from_euler_enu(row.euler);
        for (k, qk) in q.iter().enumerate() {
            assert!(close(
                log.series("vehicle_attitude", &format!("q[{k}]"))[i],
                *qk,
                1e-6
            ));
        }
    }
    for (row, i) in log.matched("vehicle_angular_velocity", &rows) {
        let w = frames::body_rates_frd(row.euler, row.euler_rate);
        for (k, wk) in w.iter().enumerate() {
            assert!(close(
                log.series("vehicle_angular_velocity", &format!("xyz[{k}]"))[i],
                *wk,
                1e-6
            ));
        }
    }
    let mut battery_samples = 0;
    for (row, i) in log.matched("battery_status", &rows) {
        let b = |f: &str| log.series("battery_status", f)[i];
        assert!(close(b("voltage_v"), row.battery_v, 1e-6), "V at {}", row.t);
        assert!(close(b("current_a"), row.battery_a, 1e-6), "A at {}", row.t);
        assert!(
            close(b("remaining"), row.battery_soc, 1e-6),
            "SoC at {}",
            row.t
        );
        // Charge drawn, integrated from the rows' current, matches the state of charge (5 Ah).
        assert!(
            (b("discharged_mah") - 5000.0 * (1.0 - row.battery_soc)).abs() < 2.0,
            "mAh at {}",
            row.t
        );
        battery_samples += 1;
    }
    assert!(
        battery_samples >= 79,
        "{battery_samples} battery_status samples"
    );
    let nominal = Scenario::forest_fire().controller_config().vehicle;
    let f_max = nominal.thrust_coeff * nominal.omega_max * nominal.omega_max;
    for (row, i) in log.matched("vehicle_thrust_setpoint", &rows) {
        let z = log.series("vehicle_thrust_setpoint", "xyz[2]")[i];
        assert!(
            close(z, -row.u[0] / (4.0 * f_max), 1e-6),
            "thrust at {}",
            row.t
        );
    }
    for (row, i) in log.matched("esc_status", &rows) {
        for k in 0..4 {
            let rpm = log.series("esc_status", &format!("esc[{k}].esc_rpm"))[i];
            assert!(
                (rpm - row.w[k] * 60.0 / std::f64::consts::TAU).abs() <= 0.5,
                "rpm {k} at {}",
                row.t
            );
        }
    }
    // The rate setpoint is the row's Euler-rate setpoint as body FRD rates.
    for (row, i) in log.matched("vehicle_rates_setpoint", &rows) {
        let sp = frames::body_rates_frd(row.euler, row.rate_sp);
        for (k, a) in ["roll", "pitch", "yaw"].iter().enumerate() {
            assert!(
                close(log.series("vehicle_rates_setpoint", a)[i], sp[k], 1e-5),
                "rate setpoint {a} at {}",
                row.t
            );
        }
    }
    // The motors are the controller's own rotor commands, normalised.
    let (w_min, w_max) = (nominal.omega_min, nominal.omega_max);
    for (row, i) in log.matched("actuator_motors", &rows) {
        for k in 0..4 {
            let c = log.series("actuator_motors", &format!("control[{k}]"))[i];
            if row.armed {
                let want = ((row.w_cmd[k] - w_min) / (w_max - w_min)).clamp(0.0, 1.0);
                assert!(
                    close(c, want, 1e-5),
                    "motor {k} at {}: {c} vs {want}",
                    row.t
                );
            }
        }
    }
    // The GPS track is the flight: lat/lon of the logged position (a perfect receiver here).
    let home = Scenario::forest_fire().home();
    let local = frames::LocalFrame::new(home).unwrap();
    for (row, i) in log.matched("vehicle_gps_position", &rows) {
        let g = local.to_geodetic(row.pos);
        let lat = log.series("vehicle_gps_position", "lat")[i] * 1e-7;
        let lon = log.series("vehicle_gps_position", "lon")[i] * 1e-7;
        let alt = log.series("vehicle_gps_position", "alt")[i] * 1e-3;
        assert!((lat - g.lat_deg).abs() < 2e-7, "lat at {}", row.t);
        assert!((lon - g.lon_deg).abs() < 2e-7, "lon at {}", row.t);
        assert!((alt - g.alt_m).abs() < 2e-3, "alt at {}", row.t);
    }
    // The sampling frequency Flight Review's FFT and spectrogram plots compute (samples over
    // the span) is at least their 100 Hz (the torque setpoint's FFT is drawn by the versions
    // whose `helper.ActuatorControls` reads vehicle_torque_setpoint).
    for topic in [
        "vehicle_angular_velocity",
        "vehicle_angular_acceleration",
        "vehicle_torque_setpoint",
        "sensor_combined",
    ] {
        let ts = log.series(topic, "timestamp");
        let fs = ts.len() as f64 / ((ts[ts.len() - 1] - ts[0]) * 1e-6);
        assert!(fs >= 100.0, "{topic} at {fs} Hz");
    }
    // The receiver: the sticks as PWM on channels 1-4 (PX4's default map), the link as RSSI.
    let mut rc_seen = 0;
    for (row, i) in log.matched("input_rc", &rows) {
        let rc = |f: &str| log.series("input_rc", f)[i];
        let [r, p, y, thr] = row.sticks;
        assert_eq!(
            rc("values[0]"),
            (1500.0 + 500.0 * r).round(),
            "roll at {}",
            row.t
        );
        assert_eq!(
            rc("values[1]"),
            (1500.0 + 500.0 * p).round(),
            "pitch at {}",
            row.t
        );
        assert_eq!(
            rc("values[2]"),
            (1000.0 + 1000.0 * thr).round(),
            "throttle at {}",
            row.t
        );
        assert_eq!(
            rc("values[3]"),
            (1500.0 - 500.0 * y).round(),
            "yaw at {}",
            row.t
        );
        assert_eq!(
            rc("rc_lost"),
            f64::from(u8::from(!row.rc_valid)),
            "lost at {}",
            row.t
        );
        assert_eq!(rc("rssi"), if row.rc_valid { 100.0 } else { 0.0 });
        assert_eq!(rc("channel_count"), 5.0);
        rc_seen += 1;
    }
    assert!(rc_seen > 50, "{rc_seen} receiver samples matched");
    // Sticks in PX4's convention: throttle 2 t − 1, yaw clockwise.
    for (row, i) in log.matched("manual_control_setpoint", &rows) {
        let m = |f: &str| log.series("manual_control_setpoint", f)[i];
        assert!(close(m("roll"), row.sticks[0], 1e-6));
        assert!(close(m("pitch"), row.sticks[1], 1e-6));
        assert!(close(m("yaw"), -row.sticks[2], 1e-6));
        assert!(close(m("throttle"), 2.0 * row.sticks[3] - 1.0, 1e-6));
        // The same sticks under PX4 <= v1.13's names.
        assert!(close(m("x"), m("pitch"), 1e-6) && close(m("y"), m("roll"), 1e-6));
        assert!(close(m("r"), m("yaw"), 1e-6));
        assert!(close(m("z"), row.sticks[3], 1e-6));
    }
    // The ideal IMU: the true body rates; at rest on the ground, the specific force is g up.
    for (row, i) in log.matched("sensor_combined", &rows) {
        let w = frames::body_rates_frd(row.euler, row.euler_rate);
        for (k, wk) in w.iter().enumerate() {
            let g = log.series("sensor_combined", &format!("gyro_rad[{k}]"))[i];
            assert!(close(g, *wk, 1e-5), "gyro {k} at {}", row.t);
        }
        if row.on_ground && row.vel.iter().all(|v| v.abs() < 1e-9) && row.t > 0.0 {
            let az = log.series("sensor_combined", "accelerometer_m_s2[2]")[i];
            assert!((az + 9.81).abs() < 0.05, "az {az} at rest at {}", row.t);
        }
    }
    // The mission triplet is valid exactly in autonomous mode, its current item the row's.
    let items = Scenario::forest_fire().mission_items();
    let mut valid_seen = false;
    for (row, i) in log.matched("position_setpoint_triplet", &rows) {
        let valid = log.series("position_setpoint_triplet", "current.valid")[i] == 1.0;
        let auto = row.mode.name() == "autonomous" && usize::from(row.mission_index) < items.len();
        assert_eq!(valid, auto, "triplet validity at {}", row.t);
        if valid {
            valid_seen = true;
            let m = items[usize::from(row.mission_index)].target;
            let g = local.to_geodetic([m.x, m.y, m.z]);
            let lat = log.series("position_setpoint_triplet", "current.lat")[i];
            assert!((lat - g.lat_deg).abs() < 1e-9, "current item at {}", row.t);
        }
    }
    assert!(valid_seen, "the mission shows in the triplet");
    let mut flew = false;
    for (row, i) in log.matched("vehicle_status", &rows) {
        let nav = log.series("vehicle_status", "nav_state")[i];
        let expected = match row.mode.name() {
            "manual" => 0.0,
            "altitude" => 1.0,
            "gps_fixed" => 2.0,
            _ => 3.0,
        };
        assert_eq!(nav, expected, "nav_state at {}", row.t);
        let arming = log.series("vehicle_status", "arming_state")[i];
        assert_eq!(
            arming,
            if row.armed { 2.0 } else { 1.0 },
            "arming at {}",
            row.t
        );
        let rc_lost = log.series("vehicle_status", "rc_signal_lost")[i];
        assert_eq!(
            rc_lost,
            f64::from(u8::from(!row.rc_valid)),
            "RC lost at {}",
            row.t
        );
    }
    for (row, i) in log.matched("vehicle_land_detected", &rows) {
        let landed = log.series("vehicle_land_detected", "landed")[i];
        assert_eq!(
            landed,
            f64::from(u8::from(row.on_ground)),
            "landed at {}",
            row.t
        );
        flew |= landed == 0.0;
    }
    assert!(flew, "the land detector shows a flight");
    // The mode shading has the run's switches: nav_state changes at the switch instants.
    let summary = common::summary(&dir.join("o"));
    let switches = summary["switches"].as_array().unwrap();
    let nav = log.series("vehicle_status", "nav_state");
    let st = log.series("vehicle_status", "timestamp");
    let changes: Vec<f64> = (1..nav.len())
        .filter(|&k| nav[k] != nav[k - 1])
        .map(|k| st[k])
        .collect();
    assert_eq!(
        changes.len(),
        switches.len(),
        "one nav_state change per switch"
    );
    for (c, s) in changes.iter().zip(switches) {
        let t = s["t_s"].as_f64().unwrap();
        assert!(
            (c - t * 1e6).abs() <= 1.0,
            "nav_state change at {c} µs, switch at {t} s"
        );
    }

    // PID analysis (rate_response.estimate_response): a rate step response is estimated from
    // the segments of max(2, 2.5 × its response time) s (1 s roll and pitch, 4 s yaw), half
    // overlapping, in which the rate setpoint's standard deviation is at least 5 °/s. The
    // default run has such a segment on every axis (the pilot's hop and yaw pan in altitude
    // mode), so the page draws the three step responses.
    let sp_t = log.series("vehicle_rates_setpoint", "timestamp");
    for (axis, segment_s) in [("roll", 2.5), ("pitch", 2.5), ("yaw", 10.0)] {
        let sp = log.series("vehicle_rates_setpoint", axis);
        let rate_hz = (sp_t.len() - 1) as f64 / ((sp_t[sp_t.len() - 1] - sp_t[0]) * 1e-6);
        let n = (segment_s * rate_hz).log2().round().exp2() as usize;
        let best = (0..sp.len().saturating_sub(n))
            .step_by((n / 2).max(1))
            .map(|start| {
                let seg = &sp[start..start + n];
                let mean = seg.iter().sum::<f64>() / n as f64;
                let var = seg.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
                var.sqrt().to_degrees()
            })
            .fold(0.0, f64::max);
        assert!(
            best >= 5.0,
            "{axis} rate setpoint: largest segment std {best} °/s, under the PID page's 5 °/s"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The rows of a `log.csv` of any layout, by timestamp (µs).
fn csv_rows(path: &Path) -> (supertwist_sim::CsvLayout, HashMap<u64, LogRow>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let layout = supertwist_sim::CsvLayout::from_header(lines.next().unwrap()).unwrap();
    let rows = lines
        .map(|l| {
            let r = LogRow::parse_csv_line_as(layout, l).unwrap();
            ((r.t * 1e6).round() as u64, r)
        })
        .collect();
    (layout, rows)
}

#[test]
fn with_the_navigation_filter_the_log_overlays_estimate_and_groundtruth() {
    let venv = pyenv::venv();
    let dir = common::scratch("ulog-groundtruth");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/forest_fire_sensors.toml");
    // log.csv at 100 Hz (every 10th step): the fixes, delivered 50 ms after their 10 Hz
    // measurement, fall on its rows (at the default 50 Hz only one in five would).
    let o = common::supertwist(
        &dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "o",
            "-q",
            "--log-every",
            "10",
        ],
    );
    let (out, err) = common::text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let json = dir.join("dump.json");
    run_python(
        &venv,
        "ulog_dump.py",
        &[
            dir.join("o/log.ulg").to_str().unwrap(),
            json.to_str().unwrap(),
        ],
    );
    let log = load(&json);
    let (layout, rows) = csv_rows(&dir.join("o/log.csv"));
    assert!(
        layout.estimate && layout.sensors,
        "log.csv has the estimate and the sensors"
    );

    for topic in [
        "vehicle_local_position_groundtruth",
        "vehicle_attitude_groundtruth",
        "vehicle_angular_velocity_groundtruth",
    ] {
        assert!(log.topics.contains_key(topic), "{topic} missing");
    }
    // vehicle_local_position is the estimate, its groundtruth the truth; they differ, a little.
    let mut largest = 0.0_f64;
    for (row, i) in log.matched("vehicle_local_position", &rows) {
        let est = frames::enu_to_ned(row.est.pos);
        let truth = frames::enu_to_ned(row.pos);
        for (k, a) in ["x", "y", "z"].iter().enumerate() {
            assert!(close(
                log.series("vehicle_local_position", a)[i],
                est[k],
                1e-6
            ));
            largest = largest.max((est[k] - truth[k]).abs());
        }
    }
    for (row, i) in log.matched("vehicle_local_position_groundtruth", &rows) {
        let truth = frames::enu_to_ned(row.pos);
        for (k, a) in ["x", "y", "z"].iter().enumerate() {
            let v = log.series("vehicle_local_position_groundtruth", a)[i];
            assert!(close(v, truth[k], 1e-6));
        }
    }
    assert!(
        largest > 1e-3 && largest < 2.0,
        "estimate against truth: largest difference {largest} m"
    );
    for (row, i) in log.matched("vehicle_attitude_groundtruth", &rows) {
        let q = frames::quat_ned_from_euler_enu(row.euler);
        for (k, qk) in q.iter().enumerate() {
            let v = log.series("vehicle_attitude_groundtruth", &format!("q[{k}]"))[i];
            assert!(close(v, *qk, 1e-6));
        }
    }
    // The GPS topic is the receiver model's: one sample per fix (10 Hz), each dated by its
    // measurement, that fix's position; eph its 0.3 m noise.
    let gps_t = log.series("vehicle_gps_position", "timestamp_sample");
    let n = gps_t.len();
    assert!((840..=862).contains(&n), "{n} GPS samples in 85 s at 10 Hz");
    assert!(
        log.series("vehicle_gps_position", "eph")
            .iter()
            .all(|e| (e - 0.3).abs() < 1e-6),
        "eph is the model's noise"
    );
    let home = Scenario::forest_fire().home();
    let local = frames::LocalFrame::new(home).unwrap();
    let mut fixes = 0;
    for (row, i) in log.matched("vehicle_gps_position", &rows) {
        assert_eq!(
            gps_t[i],
            (row.sensors.gps_t * 1e6).round(),
            "fix time at {}",
            row.t
        );
        let g = local.to_geodetic([row.sensors.gps_pos[0], row.sensors.gps_pos[1], row.pos[2]]);
        let lat = log.series("vehicle_gps_position", "lat")[i] * 1e-7;
        assert!((lat - g.lat_deg).abs() < 2e-7, "fix latitude at {}", row.t);
        fixes += 1;
    }
    assert!(fixes > 100, "{fixes} fixes matched");
    // The barometer at its 50 Hz, the magnetometer at its 100 Hz, the IMU the model's.
    let baro = log.series("vehicle_air_data", "timestamp").len();
    assert!(
        (4240..=4260).contains(&baro),
        "{baro} barometer samples in 85 s"
    );
    let mag = log.series("vehicle_magnetometer", "timestamp").len();
    assert!(
        (8490..=8510).contains(&mag),
        "{mag} magnetometer samples in 85 s"
    );
    for (row, i) in log.matched("sensor_combined", &rows) {
        if row.sensors.imu_t.is_nan() {
            continue;
        }
        let g = frames::flu_to_frd(row.sensors.gyro);
        for (k, gk) in g.iter().enumerate() {
            let v = log.series("sensor_combined", &format!("gyro_rad[{k}]"))[i];
            assert!(close(v, *gk, 1e-5), "gyro {k} at {}", row.t);
        }
    }
    // estimator_status at 10 Hz: the filter's test ratios (consistent: most below 1), its
    // position accuracy (below the GPS's 0.3 m once fused), and EKF2's status bits.
    let es = |f: &str| log.series("estimator_status", f);
    let n = es("timestamp").len();
    assert!(
        (840..=862).contains(&n),
        "{n} estimator_status samples in 85 s at 10 Hz"
    );
    for (f, ty) in [
        ("pos_test_ratio", "float"),
        ("vel_test_ratio", "float"),
        ("hgt_test_ratio", "float"),
        ("hdg_test_ratio", "float"),
        ("pos_horiz_accuracy", "float"),
        ("pos_vert_accuracy", "float"),
        ("control_mode_flags", "uint64_t"),
        ("solution_status_flags", "uint16_t"),
        ("reset_count_pos_ne", "uint8_t"),
        ("time_slip", "float"),
        ("health_flags", "uint8_t"),
        ("timeout_flags", "uint8_t"),
        // configured_plots: vibration metrics and the estimator watchdog (pre-v1.14 fields).
        ("vibe[0]", "float"),
        ("vibe[2]", "float"),
        ("innovation_check_flags", "uint16_t"),
    ] {
        assert_eq!(
            log.topics["estimator_status"][f].0, ty,
            "estimator_status.{f}"
        );
    }
    for f in [
        "pos_test_ratio",
        "vel_test_ratio",
        "hgt_test_ratio",
        "hdg_test_ratio",
    ] {
        // NaN only before the first fusion (the sample at t = 0).
        let v = es(f);
        assert!(v[1..].iter().all(|r| r.is_finite() && *r >= 0.0), "{f}");
        let below = v.iter().filter(|r| **r <= 1.0).count();
        assert!(below * 100 >= 95 * n, "{f}: {below} of {n} within the gate");
        let mean = v[1..].iter().sum::<f64>() / (n - 1) as f64;
        assert!(mean > 1e-4 && mean < 0.5, "{f}: mean {mean}");
    }
    assert!(es("pos_horiz_accuracy")
        .iter()
        .all(|a| *a > 0.0 && *a < 0.3));
    assert!(es("pos_vert_accuracy").iter().all(|a| *a > 0.0 && *a < 0.1));
    let flags = es("control_mode_flags");
    let bit = |v: f64, b: u32| (v as u64 >> b) & 1 == 1;
    // Tilt and yaw aligned, GNSS position, 3-D magnetometer, baro height, GNSS velocity.
    for b in [0, 1, 2, 5, 9, 44] {
        assert!(
            flags.iter().all(|f| bit(*f, b)),
            "control_mode_flags bit {b}"
        );
    }
    // In air (bit 7) in flight, not before take-off nor after the landing.
    let in_air = flags.iter().filter(|f| bit(**f, 7)).count();
    assert!(in_air > n / 2 && in_air < n, "{in_air} of {n} in air");
    for (row, i) in log.matched("estimator_status", &rows) {
        assert_eq!(bit(flags[i], 7), !row.on_ground, "in air at {}", row.t);
    }
    assert!(es("solution_status_flags")
        .iter()
        .all(|f| *f as u64 & 0x3f == 0x3f));
    assert!(es("reset_count_pos_ne").iter().all(|r| *r == 0.0));
    // Flight Review's sampling plot reads the filter's time slip: none in lock-step.
    assert!(es("time_slip").iter().all(|s| *s == 0.0));
    // Vibration: the IMU model's noise, far below EKF2's 0.02 m/s "orange" level of Δv
    // vibration, and not zero (the metric sees the noise).
    for k in 0..3 {
        let v = es(&format!("vibe[{k}]"));
        assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "vibe[{k}]");
        let mean = v.iter().sum::<f64>() / n as f64;
        assert!(mean > 0.0, "vibe[{k}] mean {mean}");
    }
    let dv = es("vibe[2]");
    assert!(dv.iter().all(|x| *x < 0.02), "Δv vibration above 0.02 m/s");
    // The watchdog's innovation-check bits: set exactly where a test ratio is over its gate.
    let checks = es("innovation_check_flags");
    let ratio = |f: &str, i: usize| es(f)[i] > 1.0;
    for (i, c) in checks.iter().enumerate() {
        let c = *c as u16;
        assert_eq!(
            c & 1 == 1,
            ratio("vel_test_ratio", i),
            "velocity check at {i}"
        );
        assert_eq!(
            c >> 1 & 1 == 1,
            ratio("pos_test_ratio", i),
            "position check at {i}"
        );
        assert_eq!(
            c >> 2 & 1 == 1,
            ratio("hgt_test_ratio", i),
            "height check at {i}"
        );
        assert_eq!(
            c >> 3 & 7 == 7,
            ratio("hdg_test_ratio", i),
            "mag checks at {i}"
        );
    }

    // estimator_states at 10 Hz: the filter's state in EKF2's slots (NED/FRD), its variances
    // positive where it has the state and NaN where it has none.
    let st = |f: &str| log.series("estimator_states", f);
    let topic = &log.topics["estimator_states"];
    for (f, ty) in [
        ("states[0]", "float"),
        ("states[23]", "float"),
        ("covariances[23]", "float"),
        ("n_states", "uint8_t"),
        ("timestamp_sample", "uint64_t"),
    ] {
        assert_eq!(topic[f].0, ty, "estimator_states.{f}");
    }
    let n = st("timestamp").len();
    assert!(
        (840..=862).contains(&n),
        "{n} estimator_states samples in 85 s"
    );
    let aligned: Vec<usize> = (0..n).filter(|&k| st("n_states")[k] == 16.0).collect();
    assert!(
        aligned.len() + 2 >= n,
        "the filter is aligned from the start"
    );
    for &k in &aligned {
        let q: f64 = (0..4).map(|j| st(&format!("states[{j}]"))[k].powi(2)).sum();
        assert!((q - 1.0).abs() < 1e-5, "|q| = {q}");
        for j in 1..16 {
            let v = st(&format!("covariances[{j}]"))[k];
            assert!(v > 0.0 && v < 100.0, "covariances[{j}] = {v}");
        }
        for j in 16..24 {
            assert!(
                st(&format!("states[{j}]"))[k].is_nan(),
                "states[{j}] is no state"
            );
        }
        // The position variance is the accuracy estimator_status reports, squared.
        let var_xy = st("covariances[7]")[k] + st("covariances[8]")[k];
        let acc = es("pos_horiz_accuracy");
        let j = es("timestamp").partition_point(|t| *t < st("timestamp")[k]);
        if j < acc.len() && es("timestamp")[j] == st("timestamp")[k] {
            assert!(
                close(var_xy.sqrt(), acc[j], 1e-5),
                "√(P_N + P_E) at sample {k}"
            );
        }
    }
    // Its position is the estimate vehicle_local_position carries (NED), at the same instants.
    let mut compared = 0;
    for (row, i) in log.matched("estimator_states", &rows) {
        if st("n_states")[i] != 16.0 {
            continue;
        }
        let est = frames::enu_to_ned(row.est.pos);
        for (k, e) in est.iter().enumerate() {
            let v = st(&format!("states[{}]", 7 + k))[i];
            assert!(
                (v - e).abs() < 0.05,
                "position state {k} {v} against {e} at {}",
                row.t
            );
        }
        compared += 1;
    }
    assert!(compared > 100, "{compared} states compared with log.csv");
    std::fs::remove_dir_all(&dir).unwrap();
}
