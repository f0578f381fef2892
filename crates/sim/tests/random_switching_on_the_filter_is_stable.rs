//! Theorem 3 on sensors: random switching among altitude, GPS fixed and autonomous with the
//! navigation filter in the loop (`scenarios/theorem3_sensors.toml`: GPS noise drawn from
//! [0, 0.5] m, plant error, wind) completes, finishes its mission and lands in ≥ 99 % of the
//! runs; the `[campaign.sensors]` draws reach the filter of each run.

mod repo_scenarios;

use supertwist_sim::campaign::{run_campaign, variant, Quiet};
use supertwist_sim::{Scenario, SensorSuite};

fn scenario() -> Scenario {
    repo_scenarios::load("theorem3_sensors.toml")
}

/// Runs `runs` variants of the campaign (seed 0) and checks that at least `min_fraction` of
/// them succeed (completed, mission complete, landed), each after at least five switches.
fn check(runs: u64, min_fraction: f64) {
    let s = scenario();
    let r = run_campaign(&s, s.campaign.seed, 0..runs, 2, &Quiet).unwrap();
    let failed: Vec<String> = r
        .records
        .iter()
        .filter(|x| !x.success(None))
        .map(|x| {
            format!(
                "run {} ({}, {}): {} at {:?} s: {}",
                x.index,
                x.status,
                x.outcome_class(),
                x.status,
                x.fail_t_s,
                x.cause
            )
        })
        .collect();
    let ok = runs as usize - failed.len();
    println!("{ok}/{runs} runs succeeded; failures: {failed:#?}");
    assert!(
        ok as f64 >= min_fraction * runs as f64,
        "{ok}/{runs}: {failed:#?}"
    );
    for rec in &r.records {
        let switches = rec.metric("switches").unwrap();
        assert!(
            switches >= 5.0,
            "run {} switched only {switches} times",
            rec.index
        );
    }
}

#[test]
fn sixteen_randomly_switched_runs_on_the_filter_all_complete_and_land() {
    check(16, 1.0);
}

/// The full acceptance campaign: `cargo test -p supertwist-sim --test
/// random_switching_on_the_filter_is_stable -- --ignored` (or, with every output,
/// `supertwist campaign scenarios/theorem3_sensors.toml`).
#[test]
#[ignore = "200 runs: about 45 s in the test profile on 2 cores"]
fn two_hundred_randomly_switched_runs_on_the_filter_complete_and_land_in_99_percent() {
    check(200, 0.99);
}

#[test]
fn the_drawn_gps_noise_reaches_each_runs_filter() {
    let s = scenario();
    let mut seen = Vec::new();
    for i in 0..8 {
        let v = variant(&s, s.campaign.seed, i);
        let drawn = v.scenario.sensors.gps.noise_m;
        assert!((0.0..=0.5).contains(&drawn), "{drawn}");
        let suite = SensorSuite::for_scenario(&v.scenario);
        let ekf = suite.ekf().expect("the filter is on in every run");
        // The filter's GPS noise is the drawn one (with its 0.05 m floor).
        assert_eq!(ekf.config().gps_position_noise_m, drawn.max(0.05));
        assert_eq!(suite.section().gps.noise_m, drawn);
        seen.push(drawn);
    }
    seen.dedup();
    assert!(seen.len() > 1, "every run drew the same noise: {seen:?}");
    // The random stretch ends at 36 s, and the scenario's autonomous request there is kept.
    let v = variant(&s, s.campaign.seed, 0);
    let last = v.scenario.modes.last().unwrap();
    assert_eq!(last.t_s, 36.0);
    assert!(v.scenario.modes.iter().rev().skip(1).all(|m| m.t_s < 36.0));
}
