//! A run is deterministic: the same scenario gives bit-identical rows and metrics, and the log
//! decimation changes which rows are written, never their values nor the metrics.

use supertwist_sim::{run, LogRow, MemorySink, RunOptions, RunResult, Scenario};

/// The forest-fire mission through all its switches and the pilot's stage (to 50 s).
fn scenario() -> Scenario {
    let mut s = Scenario::forest_fire();
    s.sim.duration_s = 50.0;
    s
}

fn run_with(s: &Scenario, log_every: usize) -> (RunResult, Vec<LogRow>) {
    let mut sink = MemorySink::with_capacity(60_000);
    let r = run(
        s,
        &mut sink,
        RunOptions {
            log_every,
            progress: None,
            ..Default::default()
        },
    );
    (r, sink.rows)
}

fn same_bits(a: &LogRow, b: &LogRow) -> bool {
    // Compare through the CSV text, which is exact (shortest round-trip formatting).
    let (mut x, mut y) = (Vec::new(), Vec::new());
    a.write_csv(&mut x).unwrap();
    b.write_csv(&mut y).unwrap();
    x == y
}

#[test]
fn same_scenario_same_rows_and_decimation_only_selects_rows() {
    let s = scenario();
    let (r1, rows1) = run_with(&s, 1);
    let (r2, rows2) = run_with(&s, 1);
    let (r7, rows7) = run_with(&s, 7);
    assert_eq!(r1.status, r2.status);
    assert_eq!(rows1.len(), rows2.len());
    assert!(rows1.iter().zip(&rows2).all(|(a, b)| same_bits(a, b)));
    assert_eq!(r1.switches, r2.switches);
    assert_eq!(r1.events, r2.events);
    let mut m1 = r1.metrics.clone();
    let mut m2 = r2.metrics.clone();
    let mut m7 = r7.metrics.clone();
    m1.steps_per_s = 0.0;
    m2.steps_per_s = 0.0;
    m7.steps_per_s = 0.0;
    assert_eq!(m1, m2);
    assert_eq!(m1, m7, "metrics must not depend on the log decimation");

    // Every 7th row, plus the last one.
    let n = r1.steps as usize;
    let expect: Vec<&LogRow> = rows1
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 7 == 0 || *k == n)
        .map(|(_, r)| r)
        .collect();
    assert_eq!(rows7.len(), expect.len());
    assert!(rows7.iter().zip(expect).all(|(a, b)| same_bits(a, b)));
    assert_eq!(r7.rows_logged as usize, rows7.len());
    assert_eq!(rows1.len(), n + 1);
    assert!((rows1.last().unwrap().t - 50.0).abs() < 1e-9);
}

#[test]
fn the_seed_is_part_of_the_scenario_and_turbulence_follows_it() {
    // Dryden turbulence seeded in the file: two runs agree; another seed gives another flight.
    let text = "[sim]\nduration_s = 3.0\ninitial_position_m = [0.0, 0.0, 2.0]\ninitial_mode = \"gps_fixed\"\n\
                [[wind]]\nkind = \"dryden\"\nseed = 7\n";
    let a = Scenario::from_toml_str(text, "a.toml").unwrap();
    let b = Scenario::from_toml_str(&text.replace("seed = 7", "seed = 8"), "b.toml").unwrap();
    let (_, ra1) = run_with(&a, 10);
    let (_, ra2) = run_with(&a, 10);
    let (_, rb) = run_with(&b, 10);
    assert!(ra1.iter().zip(&ra2).all(|(x, y)| same_bits(x, y)));
    assert!(ra1.iter().zip(&rb).any(|(x, y)| x.wind != y.wind));
}
