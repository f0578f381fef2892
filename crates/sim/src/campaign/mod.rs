//! Monte-Carlo campaigns: N variants of a scenario, perturbed by the distributions of its
//! `[campaign]` section, run in parallel, aggregated (`supertwist campaign`).
//!
//! # What varies ([`CampaignSection`])
//! - `[campaign.plant]`: relative errors of the plant's true parameters (mass, inertia, thrust
//!   and torque factors, drag, motor dynamics); the controller keeps its nominal values;
//! - `[campaign.wind]`: a constant wind, "1 − cos" gusts and Dryden turbulence of random
//!   strength and direction, added to the scenario's wind;
//! - `[campaign.sensors]`: the sensor errors of the run's [`crate::sensors::SensorSuite`];
//! - `[campaign.initial]`: offsets of the initial position and heading;
//! - `[campaign.switching]`: a random switching signal ρ(t), random modes with random dwell
//!   times (0.2–5 s by default), to measure Theorem 3's claim of stability under any switching.
//!
//! # Seeds
//! The seed of run i is [`run_seed`]`(S, i)`: the first output of ChaCha8 seeded from the
//! campaign seed S, on stream i. Every random choice of the run derives from that seed (its
//! sampling categories on streams 101–105, its sensors on streams 1–4), so a run's result
//! depends on (S, i) only — not on the thread count, the order of scheduling or the shard — and
//! `supertwist run SCENARIO --variant S:i` replays it exactly ([`variant`]).
//!
//! # Results
//! One [`RunRecord`] per run (status with time and cause, sampled values, the metrics of
//! [`METRICS`]), computed from the engine's streamed metrics; the run's positions on a coarse
//! time grid are folded into a min/max [`Envelope`] as the run finishes. Memory grows with the
//! number of runs (a record each) and the grid, not with the steps; full logs are written only
//! through a [`CampaignObserver::log_sink`] (`--keep-logs`).
//!
//! # Shards
//! [`Shard`] `K/N` runs a contiguous slice of the indices with the same seeds; [`merge`] puts
//! the slices back together, giving exactly the records and envelope of the unsharded campaign.

mod aggregate;
mod envelope;
mod exec;
mod files;
mod sample;
pub(crate) mod spec;

pub use aggregate::{
    csv_header, merge, percentile, records_from_csv, records_to_csv, replay_command, shell_quote,
    summary, worst_first, CampaignInfo, Part, PERCENTILES, SEED_DERIVATION, STATUSES,
};
pub use envelope::{Envelope, Grid, Trace, MAX_GRID_POINTS};
pub use exec::{
    grid_of, record_of, run_campaign, run_traced, run_variant, CampaignObserver, CampaignResult,
    KeptLog, Quiet, RunRecord, Shard, METRICS, N_METRICS,
};
pub use files::{merge_dirs, output_texts, part_from_texts, read_part, OutputTexts};
pub use sample::{run_seed, sampled_columns, variant, Variant, DRYDEN_LIGHT_SIGMA_MPS};
pub use spec::{
    CampaignSection, Dist, InitialSpread, PlantSpread, SensorSpread, SwitchingSpec, WindSpread,
    MAX_GUSTS, MAX_RUNS, MIN_DWELL_S, NORMAL_TRUNCATION_SD,
};
