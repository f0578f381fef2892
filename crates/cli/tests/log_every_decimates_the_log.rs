//! `--log-every N` writes one log row every N plant steps, starting at t = 0 and always ending
//! with the run's last instant; a second run into the same (marked) directory is accepted.

mod common;
use common::*;

#[test]
fn log_every_n_writes_every_nth_step_and_the_last() {
    let dir = scratch("log-every");
    write(&dir, "takeoff.toml", TAKEOFF_3S);
    supertwist_ok(
        &dir,
        &["run", "takeoff.toml", "--out", "o", "--log-every", "7"],
    );
    let od = dir.join("o");
    let steps = summary(&od)["steps"].as_u64().unwrap();
    let log = std::fs::read_to_string(od.join("log.csv")).unwrap();
    let rows: Vec<supertwist_sim::LogRow> = log
        .lines()
        .skip(1)
        .map(|l| supertwist_sim::LogRow::parse_csv_line(l).unwrap())
        .collect();
    // Steps 0, 7, 14, ..., and the last step when it is not a multiple of 7.
    let expected = steps / 7 + 1 + u64::from(!steps.is_multiple_of(7));
    assert_eq!(rows.len() as u64, expected);
    assert_eq!(summary(&od)["log_rows"].as_u64().unwrap(), expected);
    assert!((rows[1].t - 0.007).abs() < 1e-9);
    assert!((rows.last().unwrap().t - 3.0).abs() < 1e-9);

    // Same directory again (it carries the marker): accepted without --force.
    supertwist_ok(
        &dir,
        &["run", "takeoff.toml", "--out", "o", "--log-every", "1000"],
    );
    let log = std::fs::read_to_string(od.join("log.csv")).unwrap();
    assert_eq!(log.lines().count(), 1 + 4, "header + t = 0, 1, 2, 3 s");
    std::fs::remove_dir_all(&dir).unwrap();
}
