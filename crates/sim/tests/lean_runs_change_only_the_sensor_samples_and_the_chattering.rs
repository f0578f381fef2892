//! A lean run (`RunOptions::lean`, what a campaign's runs without a kept log fly) gives the same
//! flight as a full one: every row equal bit for bit but for its sensor samples, and every
//! metric equal but for the chattering, which it leaves empty.

mod repo_scenarios;

use supertwist_sim::campaign::variant;
use supertwist_sim::{
    run_with_sensors, LogRow, MemorySink, RunOptions, RunResult, SensorSamples, SensorSuite,
};

/// Run 3 of the default campaign (perturbed plant, wind, GPS, IMU and baro noise), to 40 s:
/// through the GPS-fixed hover, where the chattering is measured.
fn flown(lean: bool) -> (RunResult, Vec<LogRow>) {
    let base = repo_scenarios::load("forest_fire_campaign.toml");
    let mut v = variant(&base, base.campaign.seed, 3).scenario;
    v.sim.duration_s = 40.0;
    let mut sensors = SensorSuite::for_scenario(&v);
    let mut sink = MemorySink::with_capacity(4_100);
    let options = RunOptions {
        log_every: 10,
        lean,
        ..RunOptions::default()
    };
    let r = run_with_sensors(&v, &mut sensors, &mut sink, options);
    (r, sink.rows)
}

fn csv(row: &LogRow) -> Vec<u8> {
    // The CSV text is exact (shortest round-trip floats).
    let mut out = Vec::new();
    row.write_csv(&mut out).unwrap();
    out
}

#[test]
fn a_lean_run_flies_the_same_flight_with_the_same_metrics() {
    let (full, full_rows) = flown(false);
    let (lean, lean_rows) = flown(true);
    assert!(full.status.is_completed(), "{}", full.status);
    assert_eq!(full.status, lean.status);
    assert_eq!(full.steps, lean.steps);
    assert_eq!(full.switches, lean.switches);
    assert_eq!(full.events, lean.events);
    assert_eq!(full.outcome, lean.outcome);

    // The full run measured the hover; the lean one measured nothing.
    assert!(full.metrics.chattering.hover.is_some());
    assert!(lean.metrics.chattering.windows.is_empty());
    let (mut a, mut b) = (full.metrics.clone(), lean.metrics.clone());
    a.chattering = Default::default();
    (a.steps_per_s, b.steps_per_s) = (0.0, 0.0);
    assert_eq!(a, b);

    // Rows: the full run's carry sensor samples; with them blanked, both are the same bits.
    assert_eq!(full_rows.len(), lean_rows.len());
    assert!(full_rows.iter().any(|r| r.sensors.gps_t.is_finite()));
    for (f, l) in full_rows.iter().zip(&lean_rows) {
        let blank = LogRow {
            sensors: l.sensors,
            ..*f
        };
        assert_eq!(csv(&blank), csv(l), "row at t = {} s", f.t);
        assert!(
            l.sensors == SensorSamples::NONE,
            "a lean row carries sensor samples (t = {} s)",
            l.t
        );
    }
}
