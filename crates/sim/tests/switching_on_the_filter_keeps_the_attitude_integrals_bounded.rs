//! Random mode switching keeps the roll and pitch STA integrals bounded, on the navigation
//! filter as on the true state: the bumpless preload at a switch does not wind them up
//! (`scenarios/theorem3_sensors.toml`, the first 16 runs of its campaign; the integrals are
//! read from 0.25 s after each switch on, once the preload's fade is over).
//!
//! Before the fix, the attitude preload kept in the integrals the old law's own change over the
//! switching step (on the filter, the flip of λ|σ|^½ sign(σ) with a chattering σ and of the
//! gyroscopic feed-forward), and a switch into a stick mode dropped the position loop's
//! reference rate at once: each switch left up to tens of rad/s² in an integral that unwinds at
//! α = 5 rad/s³. The largest roll or pitch integral over these 16 runs on the filter was then
//! 33.5 rad/s² (run 11; 13.6 in run 9), over all 200 runs 33.5 on the filter and 37.7 on the
//! true state; after it, 7.5 and 7.1 over all 200.

mod repo_scenarios;

use supertwist_sim::campaign::variant;
use supertwist_sim::scenario::EstimatorKind;
use supertwist_sim::{run_with_sensors, MemorySink, RunOptions, Scenario, SensorSuite};

/// Bound on |v| of the roll and pitch integrals over a flight, rad/s².
const BOUND: f64 = 12.0;

fn scenario() -> Scenario {
    repo_scenarios::load("theorem3_sensors.toml")
}

/// The largest |v| of the roll and pitch integrals over run `index`, on the filter or, with
/// `truth`, on the true state (no sensor models); and the number of mode switches.
fn worst_integral(s: &Scenario, index: u64, truth: bool) -> (f64, usize) {
    let mut v = variant(s, s.campaign.seed, index).scenario;
    if truth {
        v.estimator.kind = EstimatorKind::Truth;
        v.sensors = Default::default();
    }
    let mut sensors = SensorSuite::for_scenario(&v);
    let mut sink = MemorySink::with_capacity(20_000);
    let options = RunOptions {
        log_every: 10,
        ..RunOptions::default()
    };
    let r = run_with_sensors(&v, &mut sensors, &mut sink, options);
    assert!(r.status.is_completed(), "run {index}: {}", r.status);
    let mut worst: f64 = 0.0;
    let mut switches = 0;
    let mut last_switch = f64::NEG_INFINITY;
    for w in sink.rows.windows(2) {
        if w[0].mode != w[1].mode {
            switches += 1;
            last_switch = w[1].t;
        }
        if w[1].t - last_switch >= 0.25 {
            let i = &w[1].sta_integral;
            worst = worst.max(i[3].abs()).max(i[4].abs());
        }
    }
    (worst, switches)
}

fn check(truth: bool) {
    let s = scenario();
    let mut failures = Vec::new();
    for i in 0..16 {
        let (worst, switches) = worst_integral(&s, i, truth);
        println!("run {i}: largest roll/pitch integral {worst:.2} rad/s² over {switches} switches");
        assert!(switches >= 5, "run {i} switched only {switches} times");
        if worst > BOUND {
            failures.push(format!("run {i}: {worst:.2} rad/s²"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn on_the_filter_the_roll_and_pitch_integrals_stay_bounded() {
    check(false);
}

#[test]
fn on_the_true_state_the_roll_and_pitch_integrals_stay_bounded() {
    check(true);
}
