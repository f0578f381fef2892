//! Speed of a campaign: runs of the default 80 s forest-fire mission (80 000 plant steps each),
//! perturbed (plant ±20 %, wind, 10 Hz GPS with noise and latency, IMU and baro noise), on 1
//! and on 2 worker threads.
//!
//! The goal of issue 5 is 1 000 runs in ≤ 10 s on 2 cores (10 ms per run and thread) and a
//! speed-up ≥ 1.8× from 1 to 2 threads. `forest_fire_8_runs` runs 8 runs per sample to stay
//! short. `thousand_runs` is the whole 1 000-run campaign on 2 threads, one sample (about 35 s
//! here), ignored by default; the release binary gives the same figure
//! (`supertwist campaign scenarios/forest_fire_campaign.toml --runs 1000 --jobs J`).
//!
//! Run with `cargo bench -p supertwist-sim --bench campaign`, and with `-- --ignored
//! thousand_runs` for the 1 000 runs.

use supertwist_sim::campaign::{run_campaign, Quiet};
use supertwist_sim::Scenario;

fn main() {
    divan::main();
}

/// `scenarios/forest_fire_campaign.toml`: the forest-fire mission with campaign distributions.
fn perturbed() -> Scenario {
    Scenario::from_toml_str(
        include_str!("../../../scenarios/forest_fire_campaign.toml"),
        "scenarios/forest_fire_campaign.toml",
    )
    .expect("the campaign scenario parses")
}

#[divan::bench(args = [1, 2], sample_count = 3, sample_size = 1)]
fn forest_fire_8_runs(bencher: divan::Bencher, jobs: usize) {
    let s = perturbed();
    bencher.bench_local(|| {
        let r = run_campaign(&s, 0, 0..8, jobs, &Quiet).expect("a thread pool");
        divan::black_box(r.records.len())
    });
}

/// The 1 000-run campaign on 2 threads (issue 14's `campaign/thousand_runs`), one sample.
#[divan::bench(sample_count = 1, sample_size = 1)]
#[ignore = "about 35 s: run with `-- --ignored thousand_runs`"]
fn thousand_runs(bencher: divan::Bencher) {
    let s = perturbed();
    bencher.bench_local(|| {
        let r = run_campaign(&s, 0, 0..1000, 2, &Quiet).expect("a thread pool");
        divan::black_box(r.records.len())
    });
}
