//! `log.csv` holds the documented columns; every row written by the CSV sink parses back to
//! the identical row (what its columns hold: `LogRow::as_written`), and a run writes one row
//! per `log_every` steps plus the last.

use supertwist_control::FlightMode;
use supertwist_sim::{run, CsvLayout, CsvSink, LogRow, LogSink, RunOptions, Scenario};

const REQUIRED: &str = "t, mode, x, y, z, vx, vy, vz, roll, pitch, yaw, roll_rate, pitch_rate, yaw_rate, x_ref, y_ref, z_ref, roll_ref, pitch_ref, yaw_ref, u1, u2, u3, u4, f1, f2, f3, f4, w1, w2, w3, w4, wind_x, wind_y, wind_z";

#[test]
fn header_holds_the_issues_columns_in_order() {
    let header: Vec<&str> = LogRow::CSV_HEADER.split(',').collect();
    let required: Vec<&str> = REQUIRED.split(", ").collect();
    assert_eq!(&header[..required.len()], &required[..]);
}

#[test]
fn rows_round_trip_through_csv() {
    let rows = [
        LogRow {
            t: 0.001,
            mode: FlightMode::GpsFixed,
            pos: [1.0 / 3.0, -2.5e-17, 5.0],
            u: [12.36, -1e-300, 0.1, f64::MIN_POSITIVE],
            saturated: true,
            ..LogRow::ZERO
        },
        LogRow {
            t: 79.999,
            mode: FlightMode::Autonomous,
            sigma: [1.0, 2.0, 3.0, 4.0, 5.0, -6.0],
            wind: [-3.0, 0.0, 0.0],
            ..LogRow::ZERO
        },
    ];
    let mut sink = CsvSink::new(Vec::new()).unwrap();
    for r in &rows {
        sink.record(r).unwrap();
    }
    let text = String::from_utf8(sink.finish().unwrap()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), LogRow::CSV_HEADER);
    for r in &rows {
        assert_eq!(
            LogRow::parse_csv_line(lines.next().unwrap()).unwrap(),
            r.as_written(CsvLayout::default())
        );
    }
    assert!(lines.next().is_none());
}

#[test]
fn a_run_writes_one_row_per_log_every_steps_plus_the_last() {
    let s = Scenario::from_toml_str(
        "[sim]\nduration_s = 1.0\ninitial_position_m = [0.0, 0.0, 2.0]\ninitial_mode = \"gps_fixed\"\n",
        "csv.toml",
    )
    .unwrap();
    let mut sink = CsvSink::new(Vec::new()).unwrap();
    let r = run(
        &s,
        &mut sink,
        RunOptions {
            log_every: 300,
            progress: None,
            ..Default::default()
        },
    );
    let text = String::from_utf8(sink.finish().unwrap()).unwrap();
    // Steps 0, 300, 600, 900 and the last, 1000.
    assert_eq!(text.lines().count(), 1 + 5);
    assert_eq!(r.rows_logged, 5);
    let last = LogRow::parse_csv_line(text.lines().last().unwrap()).unwrap();
    assert!((last.t - 1.0).abs() < 1e-12);
    assert_eq!(last.mode, FlightMode::GpsFixed);
}

#[test]
fn progress_is_reported_a_bounded_number_of_times_and_at_the_end() {
    let s = Scenario::from_toml_str("[sim]\nduration_s = 3.0\n", "p.toml").unwrap();
    let mut calls = Vec::new();
    let mut cb = |t: f64, d: f64| calls.push((t, d));
    run(
        &s,
        &mut supertwist_sim::NullSink,
        RunOptions {
            log_every: 1,
            progress: Some(&mut cb),
            ..Default::default()
        },
    );
    assert!(calls.len() > 10 && calls.len() <= 202, "{}", calls.len());
    assert!(calls.windows(2).all(|w| w[0].0 <= w[1].0));
    assert_eq!(*calls.last().unwrap(), (3.0, 3.0));
}
