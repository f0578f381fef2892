//! Running variants: one run with its record and trajectory trace, and the parallel map over a
//! slice of run indices.

use std::ops::Range;
use std::sync::Mutex;

use rayon::prelude::*;

use super::envelope::{Envelope, Grid, Trace};
use super::sample::{variant, Variant};
use crate::engine::{run_with_sensors, RunOptions, RunResult};
use crate::log::{LogRow, LogSink};
use crate::scenario::schema::Scenario;
use crate::sensors::SensorSuite;

/// The per-run metrics of `campaign.csv`, in column order, with their meaning (see
/// [`crate::metrics`] for the definitions of the underlying run metrics).
pub const METRICS: [(&str, &str); 15] = [
    (
        "max_error_m",
        "largest position error |p − p_ref| over the run, every mode, m",
    ),
    (
        "tracking_rmse_m",
        "autonomous tracking RMSE, excluding 2 s after each entry into autonomous and each wind window with 3 s after it, m",
    ),
    (
        "tracking_max_error_m",
        "largest autonomous tracking error (same rows), m",
    ),
    (
        "switch_altitude_dev_m",
        "largest altitude deviation in the 3 s after a switch into GPS fixed or altitude, m",
    ),
    ("gps_hold_dev_m", "largest GPS-fixed hold deviation, m"),
    (
        "wind_max_dev_m",
        "largest position error inside a gust or interval wind window, m",
    ),
    (
        "wind_recovery_s",
        "longest recovery time after a wind window, s",
    ),
    ("rotor_force_peak_n", "largest actual rotor force, N"),
    ("saturated_fraction", "fraction of the steps saturated"),
    ("switches", "number of mode switches"),
    (
        "final_error_m",
        "position error |p − p_ref| at the last instant, m",
    ),
    (
        "landed",
        "1 if the run ended on the ground and disarmed, else 0",
    ),
    ("end_time_s", "simulated time at the end of the run, s"),
    (
        "mission_complete",
        "1 if the controller reported the mission complete, else 0 (undefined without a mission)",
    ),
    (
        "items_reached",
        "mission items reached (undefined without a mission)",
    ),
];

/// Number of per-run metrics.
pub const N_METRICS: usize = METRICS.len();

/// One run of a campaign: a row of `campaign.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// Run index (0-based).
    pub index: u64,
    /// The run's seed.
    pub seed: u64,
    /// `completed`, `crashed`, `diverged`, `flyaway`, `io_error` or `invalid`.
    pub status: String,
    /// Time of the failure, s (`None` when completed).
    pub fail_t_s: Option<f64>,
    /// Cause of the failure (empty when completed).
    pub cause: String,
    /// The sampled values, in the order of the campaign's sampled columns.
    pub sampled: Vec<f64>,
    /// The metrics, in the order of [`METRICS`] (`None`: not defined for this run).
    pub metrics: [Option<f64>; N_METRICS],
}

impl RunRecord {
    /// The value of metric `name` (`None` if undefined or unknown).
    pub fn metric(&self, name: &str) -> Option<f64> {
        METRICS
            .iter()
            .position(|(n, _)| *n == name)
            .and_then(|i| self.metrics[i])
    }

    /// Whether the run is a success: completed, with its mission (if it has one) complete and
    /// the vehicle landed, and, when `max_error_m` is given, its largest position error at
    /// most that.
    pub fn success(&self, max_error_m: Option<f64>) -> bool {
        self.status == "completed"
            && self.outcome_class() == OUTCOME_CLASSES[0]
            && match max_error_m {
                None => true,
                Some(limit) => self.metric("max_error_m").is_some_and(|e| e <= limit),
            }
    }
}

/// What a run achieved, in the order `outcome_counts` lists them: status completed with the
/// mission complete (or no mission) and landed; completed with the mission complete but not
/// landed; completed with the mission not complete; not completed (crashed, diverged, ...).
pub const OUTCOME_CLASSES: [&str; 4] = [
    "mission_complete_landed",
    "mission_complete_not_landed",
    "mission_incomplete",
    "run_failed",
];

impl RunRecord {
    /// The run's class among [`OUTCOME_CLASSES`]. A run without a mission counts as "mission
    /// complete".
    pub fn outcome_class(&self) -> &'static str {
        if self.status != "completed" {
            OUTCOME_CLASSES[3]
        } else if self.metric("mission_complete") == Some(0.0) {
            OUTCOME_CLASSES[2]
        } else if self.metric("landed") == Some(1.0) {
            OUTCOME_CLASSES[0]
        } else {
            OUTCOME_CLASSES[1]
        }
    }
}

/// A run's full log, kept with `--keep-logs`.
pub trait KeptLog: LogSink + Send {
    /// Flushes and commits the log once the run is over.
    fn finish(self: Box<Self>) -> std::io::Result<()>;
}

/// What the caller of [`run_campaign`] hears of it, from the worker threads.
pub trait CampaignObserver: Sync {
    /// A sink for the full log of run `index`, or `None` (the default) to keep no log.
    fn log_sink(&self, index: u64) -> Option<Box<dyn KeptLog>> {
        let _ = index;
        None
    }
    /// Run `record.index` is done (called once per run, in no particular order).
    fn run_done(&self, record: &RunRecord) {
        let _ = record;
    }
}

/// An observer that does nothing.
pub struct Quiet;
impl CampaignObserver for Quiet {}

/// Records the trace on the envelope grid and the last row, and forwards to a kept log.
struct CampaignSink<'a> {
    grid: Grid,
    dt_s: f64,
    trace: Trace,
    last: Option<LogRow>,
    kept: Option<&'a mut dyn LogSink>,
}

impl LogSink for CampaignSink<'_> {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        if let Some(k) = self.kept.as_mut() {
            k.record(row)?;
        }
        let step = (row.t / self.dt_s).round() as u64;
        if step.is_multiple_of(self.grid.stride) {
            self.trace.set((step / self.grid.stride) as usize, row.pos);
        }
        self.last = Some(*row);
        Ok(())
    }
}

/// The record of a finished run.
pub fn record_of(v: &Variant, r: &RunResult, last: Option<&LogRow>) -> RunRecord {
    let m = &r.metrics;
    let has_mission = r.outcome.items_total > 0;
    let max_error = m
        .segments
        .iter()
        .map(|s| s.max_error_m)
        .fold(None, |a: Option<f64>, e| Some(a.map_or(e, |a| a.max(e))));
    let metrics = [
        max_error,
        m.autonomous_tracking_rmse_m,
        m.autonomous_tracking_max_error_m,
        m.max_altitude_deviation_after_switch_m,
        m.gps_hold_max_deviation_m,
        m.wind_max_deviation_m,
        m.wind_recovery_time_s,
        Some(m.rotor_force_peak_n),
        Some(m.saturated_fraction),
        Some(r.switches.len() as f64),
        last.map(LogRow::position_error),
        last.map(|row| f64::from(u8::from(row.on_ground && !row.armed))),
        Some(r.end_time_s),
        has_mission.then_some(f64::from(u8::from(r.outcome.mission_complete))),
        has_mission.then_some(r.outcome.items_reached as f64),
    ];
    let (fail_t_s, cause) = match r.status.failure() {
        // (A validation error of a variant has no file: drop its empty origin.)
        Some((t, c)) => (Some(t), c.trim_start_matches(": ").to_string()),
        None => (None, String::new()),
    };
    RunRecord {
        index: v.index,
        seed: v.seed,
        status: r.status.name().to_string(),
        fail_t_s,
        cause,
        sampled: v.sampled.clone(),
        metrics,
    }
}

/// Runs `scenario` (with its sensor suite) and returns the engine's result, its trace on `grid`
/// and its last row; the full log goes to `kept` if given.
pub fn run_traced(
    scenario: &Scenario,
    grid: &Grid,
    kept: Option<&mut dyn LogSink>,
) -> (RunResult, Trace, Option<LogRow>) {
    let keep = kept.is_some();
    let mut sink = CampaignSink {
        grid: *grid,
        dt_s: scenario.sim.dt_s,
        trace: Trace::new(grid.points),
        last: None,
        kept,
    };
    let mut sensors = SensorSuite::for_scenario(scenario);
    let options = RunOptions {
        log_every: if keep { 1 } else { grid.stride as usize },
        progress: None,
        // A run's record and trace read neither the sensor samples nor the chattering; a kept
        // log gets full rows.
        lean: !keep,
        ..Default::default()
    };
    let r = run_with_sensors(scenario, &mut sensors, &mut sink, options);
    (r, sink.trace, sink.last)
}

/// A kept log seen as a plain sink.
struct Forward<'a>(&'a mut dyn KeptLog);

impl LogSink for Forward<'_> {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        self.0.record(row)
    }
}

/// Runs one variant: its record and its trace on `grid`. With `kept`, the full log is streamed
/// there (and finished); a failure to finish is returned as the error text.
pub fn run_variant(
    v: &Variant,
    grid: &Grid,
    kept: Option<Box<dyn KeptLog>>,
) -> (RunRecord, Trace, Option<String>) {
    match kept {
        None => {
            let (r, trace, last) = run_traced(&v.scenario, grid, None);
            (record_of(v, &r, last.as_ref()), trace, None)
        }
        Some(mut k) => {
            let mut fwd = Forward(&mut *k);
            let (r, trace, last) = run_traced(&v.scenario, grid, Some(&mut fwd));
            let err = k
                .finish()
                .err()
                .map(|e| format!("run {}: cannot write its log: {e}", v.index));
            (record_of(v, &r, last.as_ref()), trace, err)
        }
    }
}

/// A slice `K/N` of a campaign: shard K (1-based) of N gets run indices
/// [⌊(K−1)·runs/N⌋, ⌊K·runs/N⌋).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, in 1..=N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// The whole campaign (1/1).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` (1 ≤ K ≤ N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("expected K/N (e.g. 2/4), got `{s}`"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("shard K `{k}` is not a positive integer"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count N `{n}` is not a positive integer"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k}/{n}: expected 1 ≤ K ≤ N"));
        }
        Ok(Shard { index: k, count: n })
    }

    /// The run indices of this shard of a campaign of `runs` runs.
    pub fn range(&self, runs: u64) -> Range<u64> {
        let at = |k: u64| ((k as u128 * runs as u128) / self.count as u128) as u64;
        at(self.index - 1)..at(self.index)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a campaign (or a shard of one) produced.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignResult {
    /// Names of the sampled columns.
    pub columns: Vec<String>,
    /// One record per run, sorted by index.
    pub records: Vec<RunRecord>,
    /// Min/max envelope of the runs' positions on the grid.
    pub envelope: Envelope,
    /// Errors writing kept logs (empty when none).
    pub log_errors: Vec<String>,
}

/// The envelope grid of a scenario's campaign.
pub fn grid_of(scenario: &Scenario) -> Grid {
    Grid::new(
        scenario.sim.dt_s,
        scenario.campaign.envelope_dt_s,
        scenario.duration_s(),
    )
}

/// Runs runs `range` of the campaign of `scenario` (its `[campaign]` section) with seed
/// `campaign_seed` on a pool of `jobs` threads (0: rayon's default, one per core), plus the
/// unperturbed scenario once for the nominal trajectory of the envelope. Records come in index
/// order; the envelope is a min/max fold, exact whatever the order: the result does not depend
/// on `jobs` or on scheduling.
pub fn run_campaign(
    scenario: &Scenario,
    campaign_seed: u64,
    range: Range<u64>,
    jobs: usize,
    observer: &dyn CampaignObserver,
) -> Result<CampaignResult, String> {
    let grid = grid_of(scenario);
    let columns = super::sample::sampled_columns(&scenario.campaign);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    // One envelope for the whole slice, folded under a lock once per run (a run takes
    // milliseconds; the lock nanoseconds): memory grows with the grid, not with the threads.
    let shared = Mutex::new(Envelope::new(grid));
    let fold = |trace: &Trace| {
        shared.lock().unwrap_or_else(|p| p.into_inner()).add(trace);
    };
    let (done, nominal): (Vec<(RunRecord, Option<String>)>, Trace) = pool.install(|| {
        rayon::join(
            || {
                range
                    .clone()
                    .into_par_iter()
                    .map(|i| {
                        let v = variant(scenario, campaign_seed, i);
                        let kept = observer.log_sink(i);
                        let (rec, trace, err) = run_variant(&v, &grid, kept);
                        fold(&trace);
                        observer.run_done(&rec);
                        (rec, err)
                    })
                    // An indexed parallel iterator collects in index order.
                    .collect()
            },
            || run_traced(scenario, &grid, None).1,
        )
    });
    let mut envelope = shared.into_inner().unwrap_or_else(|p| p.into_inner());
    envelope.set_nominal(&nominal);
    let mut records = Vec::with_capacity(done.len());
    let mut log_errors = Vec::new();
    for (rec, err) in done {
        records.push(rec);
        log_errors.extend(err);
    }
    Ok(CampaignResult {
        columns,
        records,
        envelope,
        log_errors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        for runs in [0u64, 1, 7, 100, 1001] {
            for n in 1..6u64 {
                let mut next = 0;
                for k in 1..=n {
                    let r = Shard { index: k, count: n }.range(runs);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, runs);
            }
        }
    }

    #[test]
    fn shard_text_is_parsed_and_bad_text_named() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        assert!(Shard::parse("0/4").is_err());
        assert!(Shard::parse("5/4").unwrap_err().contains("5/4"));
        assert!(Shard::parse("x").unwrap_err().contains("K/N"));
    }
}
