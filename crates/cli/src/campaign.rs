//! `supertwist campaign`: a Monte-Carlo campaign over variants of a scenario, and
//! `supertwist campaign merge`: shards put back together.
//!
//! The campaign itself (sampling, runs, aggregation) is `supertwist_sim::campaign`; this module
//! adds the command's side: progress, the output directory and its files.
//!
//! | file | content |
//! |---|---|
//! | `campaign.csv` | one row per run, sorted by index: index, seed, status, failure time and cause, sampled values, metrics |
//! | `campaign.json` | success rate, status counts, percentiles of every metric and sampled value, the worst runs with their replay command |
//! | `envelope.csv` | min/max of x, y, z over the runs on the envelope grid, with the nominal run |
//! | `campaign_histograms.{svg,png}`, `campaign_envelope.{svg,png}` | the figures ([`figures`]) |
//! | `report.html` | everything on one page ([`report`]) |
//! | `scenario.toml` | the base scenario, every field written out (merge checks the shards agree on it) |
//! | `runs/run-NNNNNN.csv` | with `--keep-logs`: each run's full log |
//!
//! `campaign.csv`, `campaign.json` and `envelope.csv` depend only on the scenario, the seed and
//! the runs: not on `--jobs`, the scheduling or the sharding. Wall-clock times are printed and
//! shown in the report only.

pub mod figures;
pub mod report;

use crate::output::{AtomicFile, OutDir};
use crate::run::LoadedScenario;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::Value;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use supertwist_sim::campaign::{
    self, CampaignInfo, CampaignObserver, KeptLog, Part, RunRecord, Shard, MAX_RUNS,
};
use supertwist_sim::{CsvSink, LogRow, LogSink, Scenario};

/// Options of `supertwist campaign`.
#[derive(Clone, Debug)]
pub struct CampaignArgs {
    /// Number of runs; `None`: the scenario's `campaign.runs`.
    pub runs: Option<u64>,
    /// Campaign seed S; `None`: the scenario's `campaign.seed`.
    pub seed: Option<u64>,
    /// Worker threads; `None`: one per core.
    pub jobs: Option<usize>,
    /// Output directory; `None`: `out/<name>-campaign/` (`…-shard-K-of-N/` for a shard).
    pub out: Option<PathBuf>,
    /// Write every run's full log into `runs/`.
    pub keep_logs: bool,
    /// The slice to run.
    pub shard: Shard,
    /// Write into a non-empty directory that supertwist did not create.
    pub force: bool,
    /// Show progress (a bar on a terminal, plain lines otherwise).
    pub progress: bool,
}

/// What a campaign or a merge produced.
#[derive(Debug)]
pub struct CampaignOutcome {
    /// The output directory.
    pub out_dir: PathBuf,
    /// `campaign.json`.
    pub summary: Value,
    /// Wall time of the runs, s (0 for a merge).
    pub wall_s: f64,
    /// Worker threads used (0 for a merge).
    pub jobs: usize,
}

impl CampaignOutcome {
    /// One line for the terminal.
    pub fn line(&self) -> String {
        let s = &self.summary;
        let n = s["runs_in_results"].as_u64().unwrap_or(0);
        let rate = s["success_rate"].as_f64().unwrap_or(0.0);
        let mut failures = String::new();
        if let Some(c) = s["status_counts"].as_object() {
            for (k, v) in c {
                if k != "completed" && v.as_u64().unwrap_or(0) > 0 {
                    failures.push_str(&format!(", {v} {k}"));
                }
            }
        }
        // Runs that completed but did not finish the mission or did not land.
        if let Some(c) = s["outcome_counts"].as_object() {
            for k in ["mission_incomplete", "mission_complete_not_landed"] {
                if let Some(v) = c.get(k).and_then(Value::as_u64).filter(|&v| v > 0) {
                    failures.push_str(&format!(", {v} {}", k.replace('_', " ")));
                }
            }
        }
        let timing = if self.jobs > 0 {
            format!(
                " in {:.2} s on {} thread{}",
                self.wall_s,
                self.jobs,
                if self.jobs == 1 { "" } else { "s" }
            )
        } else {
            String::new()
        };
        format!(
            "{name}: {n} runs{timing}: success rate {pct:.1} % ({ok} ok{failures}); report: {r}",
            name = s["campaign"]["scenario"].as_str().unwrap_or(""),
            pct = 100.0 * rate,
            ok = s["successes"],
            r = self.out_dir.join("report.html").display(),
        )
    }
}

/// The default output directory of a campaign (or a shard of one).
pub fn default_out_dir(name: &str, shard: Shard) -> PathBuf {
    if shard == Shard::WHOLE {
        Path::new("out").join(format!("{name}-campaign"))
    } else {
        Path::new("out").join(format!(
            "{name}-campaign-shard-{}-of-{}",
            shard.index, shard.count
        ))
    }
}

/// Parses `S:INDEX` (`--variant`).
pub fn parse_variant(s: &str) -> Result<(u64, u64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("expected S:INDEX (campaign seed and run index), got `{s}`"))?;
    let seed = a
        .trim()
        .parse()
        .map_err(|_| format!("campaign seed `{a}` is not a non-negative integer"))?;
    let index = b
        .trim()
        .parse()
        .map_err(|_| format!("run index `{b}` is not a non-negative integer"))?;
    Ok((seed, index))
}

/// Replaces the loaded scenario by its campaign variant `S:INDEX` (`supertwist run
/// --variant`): the very scenario run `INDEX` of the campaign with seed S flew, renamed
/// `<name>-variant-S-INDEX` (so its outputs go to their own directory by default).
pub fn apply_variant(loaded: &mut LoadedScenario, spec: &str) -> Result<()> {
    let (seed, index) = parse_variant(spec).map_err(anyhow::Error::msg)?;
    let v = campaign::variant(&loaded.scenario, seed, index);
    let mut s = v.scenario;
    let suffix = format!("-variant-{seed}-{index}");
    let keep = 64usize.saturating_sub(suffix.len());
    let base: String = s.name.chars().take(keep).collect();
    s.name = format!("{base}{suffix}");
    s.validate().map_err(|e| {
        anyhow::anyhow!(
            "variant {spec} of {} is not a valid scenario: {e}",
            loaded.origin
        )
    })?;
    loaded.text = format!(
        "# Variant {spec} of {} (supertwist campaign): run {index} of the campaign with seed \
         {seed}, as sampled.\n{}",
        loaded.origin,
        s.to_toml_string()
    );
    loaded.scenario = s;
    Ok(())
}

/// A kept log: CSV streamed into a temp file, renamed when the run is over.
struct KeptCsv {
    sink: Option<CsvSink<std::fs::File>>,
    file: Option<AtomicFile>,
}

impl LogSink for KeptCsv {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        match self.sink.as_mut() {
            Some(s) => s.record(row),
            None => Err(std::io::Error::other("log already finished")),
        }
    }
}

impl KeptLog for KeptCsv {
    fn finish(mut self: Box<Self>) -> std::io::Result<()> {
        if let Some(s) = self.sink.take() {
            // Closed, not fsynced (see `AtomicFile::commit`).
            drop(s.finish()?);
        }
        match self.file.take() {
            Some(f) => f
                .commit()
                .map_err(|e| std::io::Error::other(format!("{e:#}"))),
            None => Ok(()),
        }
    }
}

/// Progress and kept logs, from the worker threads.
struct Observer {
    total: u64,
    done: AtomicU64,
    failed: AtomicU64,
    bar: Option<ProgressBar>,
    plain: bool,
    start: Instant,
    /// (time of the last plain line, last tenth printed).
    last: Mutex<(Instant, u64)>,
    logs: Option<OutDir>,
    errors: Mutex<Vec<String>>,
    success_max_error_m: Option<f64>,
}

/// Plain progress lines come at every tenth of the runs, and at least this often.
const PLAIN_EVERY: Duration = Duration::from_secs(10);

impl Observer {
    fn new(total: u64, progress: bool, logs: Option<OutDir>, limit: Option<f64>) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (progress && terminal).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "campaign [{bar:40}] {pos}/{len} runs, {msg} (eta {eta})",
            )
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        Self {
            total,
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            bar,
            plain: progress && !terminal,
            start: Instant::now(),
            last: Mutex::new((Instant::now(), 0)),
            logs,
            errors: Mutex::new(Vec::new()),
            success_max_error_m: limit,
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl CampaignObserver for Observer {
    fn log_sink(&self, index: u64) -> Option<Box<dyn KeptLog>> {
        let dir = self.logs.as_ref()?;
        let name = format!("run-{index:06}.csv");
        let made = dir.create(&name).and_then(|mut f| {
            let sink = CsvSink::new(f.take_file())
                .with_context(|| format!("cannot write {}", f.temp_path().display()))?;
            Ok(KeptCsv {
                sink: Some(sink),
                file: Some(f),
            })
        });
        match made {
            Ok(k) => Some(Box::new(k)),
            Err(e) => {
                self.errors
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push(format!("run {index}: {e:#}"));
                None
            }
        }
    }

    fn run_done(&self, record: &RunRecord) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let failed = if record.success(self.success_max_error_m) {
            self.failed.load(Ordering::Relaxed)
        } else {
            self.failed.fetch_add(1, Ordering::Relaxed) + 1
        };
        if let Some(bar) = &self.bar {
            bar.set_position(done);
            bar.set_message(format!("{failed} unsuccessful"));
        } else if self.plain {
            let mut last = self.last.lock().unwrap_or_else(|p| p.into_inner());
            let tenth = done * 10 / self.total.max(1);
            if tenth > last.1 || last.0.elapsed() >= PLAIN_EVERY || done == self.total {
                *last = (Instant::now(), tenth);
                eprintln!(
                    "campaign: {done}/{} runs ({:.0} %), {failed} unsuccessful, {:.1} s",
                    self.total,
                    100.0 * done as f64 / self.total.max(1) as f64,
                    self.start.elapsed().as_secs_f64()
                );
            }
        }
    }
}

/// Writes every output of a campaign's (merged or not) results; returns `campaign.json`.
fn write_outputs(
    out: &OutDir,
    part: &Part,
    scenario: &Scenario,
    scenario_toml: &str,
    timing: &str,
) -> Result<Value> {
    let (texts, summary) = campaign::output_texts(part);
    out.write("campaign.csv", texts.csv.as_bytes())?;
    out.write("campaign.json", texts.json.as_bytes())?;
    out.write("envelope.csv", texts.envelope.as_bytes())?;
    out.write("scenario.toml", scenario_toml.as_bytes())?;
    let figs = figures::write_all(
        &figures::CampaignFigureInput {
            scenario: &scenario.name,
            records: &part.records,
            success_max_error_m: part.info.success_max_error_m,
            envelope: &part.envelope,
        },
        out,
    )?;
    let page = report::render(&report::CampaignReportInput {
        scenario: &scenario.name,
        summary: &summary,
        figures: &figs,
        scenario_toml,
        timing,
    });
    out.write("report.html", page.as_bytes())?;
    Ok(summary)
}

/// Runs the campaign (or the shard `args.shard` of it) of the loaded scenario and writes every
/// output. `from_file`: the scenario came from a file (else the built-in default), which the
/// replay commands name.
pub fn run(
    loaded: &LoadedScenario,
    from_file: bool,
    args: &CampaignArgs,
) -> Result<CampaignOutcome> {
    let scenario = &loaded.scenario;
    let c = &scenario.campaign;
    let runs = args.runs.unwrap_or(c.runs);
    if !(1..=MAX_RUNS).contains(&runs) {
        bail!("--runs {runs}: expected 1 to {MAX_RUNS} runs");
    }
    let seed = args.seed.unwrap_or(c.seed);
    let jobs = match args.jobs {
        Some(0) => bail!("--jobs 0: expected at least one thread"),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if !c.varies_anything() {
        eprintln!(
            "supertwist: note: the scenario's [campaign] section varies nothing: every run is the \
             same flight (see `supertwist scenario --print-default`, [campaign])"
        );
    }
    let out_path = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&scenario.name, args.shard));
    let out = OutDir::prepare(&out_path, args.force)?;
    let logs = if args.keep_logs {
        Some(OutDir::prepare(&out.file("runs"), args.force)?)
    } else {
        None
    };
    let range = args.shard.range(runs);
    let observer = Observer::new(
        range.end - range.start,
        args.progress,
        logs,
        c.success_max_error_m,
    );
    let start = Instant::now();
    let result = campaign::run_campaign(scenario, seed, range.clone(), jobs, &observer)
        .map_err(anyhow::Error::msg)?;
    observer.finish();
    let wall_s = start.elapsed().as_secs_f64();
    let mut errors = observer
        .errors
        .into_inner()
        .unwrap_or_else(|p| p.into_inner());
    errors.extend(result.log_errors.iter().cloned());
    let info = CampaignInfo {
        scenario: scenario.name.clone(),
        origin: from_file.then(|| loaded.origin.clone()),
        seed,
        runs,
        shard: args.shard,
        success_max_error_m: c.success_max_error_m,
        worst_runs: c.worst_runs,
    };
    let part = Part {
        info,
        columns: result.columns,
        records: result.records,
        envelope: result.envelope,
    };
    let timing = format!(
        "{} runs in {wall_s:.2} s on {jobs} thread{} ({:.1} runs/s)",
        part.records.len(),
        if jobs == 1 { "" } else { "s" },
        part.records.len() as f64 / wall_s.max(1e-9)
    );
    let summary = write_outputs(&out, &part, scenario, &scenario.to_toml_string(), &timing)?;
    if !errors.is_empty() {
        bail!(
            "{} kept log(s) could not be written (the campaign's results are in {}): {}",
            errors.len(),
            out_path.display(),
            errors.join("; ")
        );
    }
    Ok(CampaignOutcome {
        out_dir: out_path,
        summary,
        wall_s,
        jobs,
    })
}

/// Merges the outputs of shards of one campaign into `out` (default: `out/<name>-campaign/`):
/// the same `campaign.csv`, `campaign.json` and `envelope.csv` as the unsharded campaign.
pub fn merge(dirs: &[PathBuf], out: Option<&Path>, force: bool) -> Result<CampaignOutcome> {
    let (whole, toml, scenario) = campaign::merge_dirs(dirs).map_err(anyhow::Error::msg)?;
    let out_path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| default_out_dir(&scenario.name, Shard::WHOLE));
    let outdir = OutDir::prepare(&out_path, force)?;
    let summary = write_outputs(&outdir, &whole, &scenario, &toml, "")?;
    Ok(CampaignOutcome {
        out_dir: out_path,
        summary,
        wall_s: 0.0,
        jobs: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variant_specs_are_parsed_and_bad_ones_named() {
        assert_eq!(parse_variant("7:42").unwrap(), (7, 42));
        assert!(parse_variant("7").unwrap_err().contains("S:INDEX"));
        assert!(parse_variant("x:1").unwrap_err().contains("`x`"));
        assert!(parse_variant("1:-3").unwrap_err().contains("`-3`"));
    }

    #[test]
    fn a_variant_is_renamed_and_keeps_a_valid_name() {
        let mut loaded = LoadedScenario {
            scenario: Scenario {
                name: "a".repeat(64),
                ..Scenario::default()
            },
            text: String::new(),
            origin: "x.toml".into(),
        };
        apply_variant(&mut loaded, "3:9").unwrap();
        assert!(loaded.scenario.name.ends_with("-variant-3-9"));
        assert!(loaded.scenario.name.len() <= 64);
        assert!(loaded.text.starts_with("# Variant 3:9 of x.toml"));
    }

    #[test]
    fn shards_get_their_own_default_directory() {
        assert_eq!(
            default_out_dir("s", Shard::WHOLE),
            Path::new("out/s-campaign")
        );
        assert_eq!(
            default_out_dir("s", Shard { index: 2, count: 3 }),
            Path::new("out/s-campaign-shard-2-of-3")
        );
    }
}
