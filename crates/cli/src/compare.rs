//! `supertwist compare`: the same scenario flown by each control law (`[controller] law`), side
//! by side; with `--runs N`, also the same campaign draws per law.
//!
//! | file | content |
//! |---|---|
//! | `compare.json` | per law: the flight's metrics (the table below), and with `--runs` its campaign summary (success rate, percentiles of every metric, as `campaign.json`); the pairing of the campaign runs |
//! | `compare.csv` | the table: one row per metric (name, unit), one column per law |
//! | `compare_runs.csv` | with `--runs`: one row per run index: its seed, then per law status, success, tracking RMSE and largest error |
//! | `cmp_fig1_aerial_xy`, `cmp_fig4_pose`, `cmp_fig5_position`, `cmp_fig6_control_laws` (`.svg`, `.png`) | the paper's Figures 1, 4, 5 and 6 with every law overlaid ([`figures`]) |
//! | `cmp_campaign` (`.svg`, `.png`) | with `--runs`: success rate per law and the distributions (empirical CDFs) of tracking RMSE and largest error |
//! | `report.html` | the table and every figure on one page |
//! | `scenario.toml` | the base scenario as given (the law is set per flight) |
//!
//! # Pairing
//! Every law flies the scenario with only `controller.law` changed. With `--runs`, run i of each
//! law is the campaign variant (seed S, index i) of that scenario: the variant's seed and every
//! sampled value (plant error, wind, sensor errors, switching) derive from (S, i) alone and not
//! from the law, so run i meets the same plant, wind and schedule under every law. The pairing is
//! checked (seeds and sampled values equal) before anything is written.
//!
//! # The table
//! Tracking RMSE in autonomous (the acceptance exclusions), the largest deviation during the
//! wind and the recovery time after it, the largest altitude deviation in the 3 s after a switch,
//! the largest step-to-step change of U1..U4 in the 50 ms after a switch, chattering (the
//! high-frequency RMS of U2..U4 and the largest of the four rotor speeds', in the GPS-fixed hover
//! and the autonomous cruise, `crates/sim/src/chattering.rs`), the control effort ∫ΣF_i dt
//! (actual rotor forces, every plant step), the time saturated, and with `--runs` the campaign
//! success rate and the median and 95th percentile of the tracking RMSE and largest error.

pub mod figures;

use crate::output::OutDir;
use crate::run::LoadedScenario;
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;
use supertwist_control::{AttitudeLaw, ControlLaw};
use supertwist_sim::campaign::{self, CampaignInfo, Quiet, RunRecord, Shard};
use supertwist_sim::{LogRow, LogSink, RunResult, Scenario};

/// A law `compare` flies: the controller's law (`[controller] law`) and, for the STA, its
/// attitude law (`[controller] attitude_law`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Law {
    /// `[controller] law`.
    pub control: ControlLaw,
    /// `[controller] attitude_law` (the PID does not use it: it keeps the scenario's).
    pub attitude: Option<AttitudeLaw>,
}

impl Law {
    /// The paper's STA with the default attitude law: the motor lead and the σ predictor
    /// ([`AttitudeLaw::Predictive`]).
    pub const STA: Law = Law {
        control: ControlLaw::Sta,
        attitude: Some(AttitudeLaw::Predictive),
    };
    /// The paper's STA with the motor lead alone ([`AttitudeLaw::ActuatorAware`]).
    pub const STA_LEAD: Law = Law {
        control: ControlLaw::Sta,
        attitude: Some(AttitudeLaw::ActuatorAware),
    };
    /// The paper's STA with its explicit attitude law, eq. (17) as printed.
    pub const STA_PAPER: Law = Law {
        control: ControlLaw::Sta,
        attitude: Some(AttitudeLaw::Paper),
    };
    /// The PX4-style cascaded PID.
    pub const PID: Law = Law {
        control: ControlLaw::Pid,
        attitude: None,
    };
    /// Every law, in the order of `--laws`' help.
    pub const ALL: [Law; 4] = [Law::STA, Law::STA_LEAD, Law::STA_PAPER, Law::PID];

    /// The `--laws` spelling: `sta`, `sta_lead`, `sta_paper` or `pid`.
    pub fn name(self) -> &'static str {
        match (self.control, self.attitude) {
            (ControlLaw::Pid, _) => "pid",
            (_, Some(AttitudeLaw::Paper)) => "sta_paper",
            (_, Some(AttitudeLaw::ActuatorAware)) => "sta_lead",
            _ => "sta",
        }
    }

    /// The law of a `--laws` name. `sta_predictive`, its name while the predictive attitude
    /// law was not the default, is still read as `sta`.
    pub fn from_name(name: &str) -> Option<Law> {
        let name = if name == "sta_predictive" {
            "sta"
        } else {
            name
        };
        Law::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// Options of `supertwist compare`.
#[derive(Clone, Debug)]
pub struct CompareArgs {
    /// The laws, in order (at least one, no repeats).
    pub laws: Vec<Law>,
    /// Campaign runs per law; `None`: single flights only.
    pub runs: Option<u64>,
    /// Campaign seed S; `None`: the scenario's `campaign.seed`.
    pub seed: Option<u64>,
    /// Worker threads; `None`: one per core.
    pub jobs: Option<usize>,
    /// Output directory; `None`: `out/<name>-compare/`.
    pub out: Option<PathBuf>,
    /// Write into a non-empty directory that supertwist did not create.
    pub force: bool,
}

/// Parses `--laws sta,pid`: known names, at least one, no repeats.
pub fn parse_laws(s: &str) -> Result<Vec<Law>, String> {
    let mut laws = Vec::new();
    for name in s.split(',').map(str::trim) {
        let law = Law::from_name(name).ok_or_else(|| {
            let known: Vec<&str> = Law::ALL.iter().map(|l| l.name()).collect();
            format!("unknown law `{name}`, expected one of {}", known.join(", "))
        })?;
        if laws.contains(&law) {
            return Err(format!("law `{name}` given twice"));
        }
        laws.push(law);
    }
    Ok(laws)
}

/// Rows kept per flight for the figures: every this many plant steps.
const FIGURE_EVERY: u64 = 10;

/// One law's single flight.
#[derive(Debug)]
pub struct Flight {
    /// The law flown.
    pub law: Law,
    /// The engine's result (status, outcome, metrics).
    pub result: RunResult,
    /// Every [`FIGURE_EVERY`]-th log row, for the figures.
    pub rows: Vec<LogRow>,
    /// Control effort ∫ Σ F_i dt over the flight, actual rotor forces, N s.
    pub effort_ns: f64,
}

/// Keeps every N-th row and integrates the rotor forces of every row.
struct EffortSink {
    n: u64,
    last_t: Option<f64>,
    effort_ns: f64,
    rows: Vec<LogRow>,
}

impl LogSink for EffortSink {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        if let Some(t0) = self.last_t {
            self.effort_ns += (row.t - t0) * row.f.iter().sum::<f64>();
        }
        self.last_t = Some(row.t);
        if self.n.is_multiple_of(FIGURE_EVERY) {
            self.rows.push(*row);
        }
        self.n += 1;
        Ok(())
    }
}

/// `scenario` with its controller law (and, for the STA, its attitude law) set to `law`.
pub fn with_law(scenario: &Scenario, law: Law) -> Scenario {
    let mut s = scenario.clone();
    s.controller.law = law.control;
    if let Some(a) = law.attitude {
        s.controller.attitude_law = a;
    }
    s
}

/// Flies `scenario` once under `law` (with its sensor suite), every plant step logged to the
/// effort integral, every [`FIGURE_EVERY`]-th kept.
pub fn fly(scenario: &Scenario, law: Law) -> Flight {
    let s = with_law(scenario, law);
    let mut sink = EffortSink {
        n: 0,
        last_t: None,
        effort_ns: 0.0,
        rows: Vec::with_capacity((s.duration_s() / s.sim.dt_s / FIGURE_EVERY as f64) as usize + 2),
    };
    let options = supertwist_sim::RunOptions {
        log_every: 1,
        ..Default::default()
    };
    let result = supertwist_sim::run_with_sensors(
        &s,
        &mut supertwist_sim::SensorSuite::for_scenario(&s),
        &mut sink,
        options,
    );
    Flight {
        law,
        result,
        rows: sink.rows,
        effort_ns: sink.effort_ns,
    }
}

/// One law's campaign: the records of runs 0..runs of seed S.
#[derive(Debug)]
pub struct LawCampaign {
    /// The law.
    pub law: Law,
    /// Sampled column names.
    pub columns: Vec<String>,
    /// One record per run, by index.
    pub records: Vec<RunRecord>,
    /// `campaign.json`'s summary of these records.
    pub summary: Value,
}

/// Runs the campaign of `scenario` (its `[campaign]` section) under each law with the same seed
/// and indices, and checks the pairing (module docs).
pub fn campaigns(
    scenario: &Scenario,
    origin: Option<String>,
    laws: &[Law],
    seed: u64,
    runs: u64,
    jobs: usize,
) -> Result<Vec<LawCampaign>> {
    let mut out: Vec<LawCampaign> = Vec::new();
    for &law in laws {
        let s = with_law(scenario, law);
        let r =
            campaign::run_campaign(&s, seed, 0..runs, jobs, &Quiet).map_err(anyhow::Error::msg)?;
        let info = CampaignInfo {
            scenario: s.name.clone(),
            origin: origin.clone(),
            seed,
            runs,
            shard: Shard::WHOLE,
            success_max_error_m: s.campaign.success_max_error_m,
            worst_runs: s.campaign.worst_runs,
        };
        let summary = campaign::summary(&info, &r.columns, &r.records);
        out.push(LawCampaign {
            law,
            columns: r.columns,
            records: r.records,
            summary,
        });
    }
    check_pairing(&out)?;
    Ok(out)
}

/// Every law's run i has the same index, seed and sampled values (bit for bit) as the first
/// law's.
pub fn check_pairing(campaigns: &[LawCampaign]) -> Result<()> {
    let Some(first) = campaigns.first() else {
        return Ok(());
    };
    for c in &campaigns[1..] {
        if c.records.len() != first.records.len() || c.columns != first.columns {
            bail!(
                "campaigns of {} and {} are not paired: different runs",
                first.law.name(),
                c.law.name()
            );
        }
        for (a, b) in first.records.iter().zip(&c.records) {
            let same = a.index == b.index
                && a.seed == b.seed
                && a.sampled.len() == b.sampled.len()
                && a.sampled
                    .iter()
                    .zip(&b.sampled)
                    .all(|(x, y)| x.to_bits() == y.to_bits());
            if !same {
                bail!(
                    "campaigns of {} and {} are not paired at run {}",
                    first.law.name(),
                    c.law.name(),
                    a.index
                );
            }
        }
    }
    Ok(())
}

/// One row of the table: a metric, its unit, and its value per law (`None`: not defined).
#[derive(Clone, Debug, PartialEq)]
pub struct TableRow {
    /// Metric name (snake_case, as in `compare.csv`).
    pub name: &'static str,
    /// Unit and meaning, for the terminal and the report.
    pub label: &'static str,
    /// Value per law, in the laws' order.
    pub values: Vec<Option<f64>>,
}

fn m(f: &Flight) -> &supertwist_sim::Metrics {
    &f.result.metrics
}

fn max_of(v: impl Iterator<Item = f64>) -> Option<f64> {
    v.fold(None, |m, x| Some(m.map_or(x, |m: f64| m.max(x))))
}

/// The table of the module docs, for the flights and (if any) the campaigns.
pub fn table(flights: &[Flight], campaigns: &[LawCampaign]) -> Vec<TableRow> {
    let mut rows = Vec::new();
    let mut row = |name, label, f: &dyn Fn(&Flight) -> Option<f64>| {
        rows.push(TableRow {
            name,
            label,
            values: flights.iter().map(f).collect(),
        });
    };
    row("completed", "flight completed (1/0)", &|f| {
        Some(f.result.status.is_completed() as u8 as f64)
    });
    row(
        "mission_complete_landed",
        "mission complete and landed (1/0)",
        &|f| Some((f.result.outcome.mission_complete && f.result.outcome.landed) as u8 as f64),
    );
    row("tracking_rmse_m", "autonomous tracking RMSE, m", &|f| {
        m(f).autonomous_tracking_rmse_m
    });
    row(
        "tracking_max_error_m",
        "autonomous largest tracking error, m",
        &|f| m(f).autonomous_tracking_max_error_m,
    );
    row(
        "wind_max_dev_m",
        "largest deviation during the wind, m",
        &|f| m(f).wind_max_deviation_m,
    );
    row(
        "wind_recovery_s",
        "recovery time after the wind (< 0.1 m), s",
        &|f| m(f).wind_recovery_time_s,
    );
    row(
        "switch_altitude_dev_m",
        "largest altitude deviation 3 s after a switch, m",
        &|f| m(f).max_altitude_deviation_after_switch_m,
    );
    for (i, (name, label)) in [
        ("switch_du1_n", "largest |ΔU1| at a switch (50 ms), N"),
        ("switch_du2_nm", "largest |ΔU2| at a switch (50 ms), N m"),
        ("switch_du3_nm", "largest |ΔU3| at a switch (50 ms), N m"),
        ("switch_du4_nm", "largest |ΔU4| at a switch (50 ms), N m"),
    ]
    .into_iter()
    .enumerate()
    {
        row(name, label, &move |f: &Flight| {
            (!f.result.metrics.switches.is_empty()).then(|| f.result.metrics.max_u_jump[i])
        });
    }
    type Window = fn(
        &supertwist_sim::chattering::Chattering,
    ) -> Option<&supertwist_sim::chattering::WindowChattering>;
    let windows: [(&str, Window); 2] = [
        ("hover", |c| c.hover.as_ref()),
        ("cruise", |c| c.cruise.as_ref()),
    ];
    for (wname, window) in windows {
        let names: [(&'static str, &'static str); 4] = match wname {
            "hover" => [
                ("hover_hf_rms_u2_nm", "hover: high-frequency RMS of U2, N m"),
                ("hover_hf_rms_u3_nm", "hover: high-frequency RMS of U3, N m"),
                ("hover_hf_rms_u4_nm", "hover: high-frequency RMS of U4, N m"),
                (
                    "hover_hf_rms_rotor_rads",
                    "hover: high-frequency RMS of the rotor speeds (largest), rad/s",
                ),
            ],
            _ => [
                (
                    "cruise_hf_rms_u2_nm",
                    "cruise: high-frequency RMS of U2, N m",
                ),
                (
                    "cruise_hf_rms_u3_nm",
                    "cruise: high-frequency RMS of U3, N m",
                ),
                (
                    "cruise_hf_rms_u4_nm",
                    "cruise: high-frequency RMS of U4, N m",
                ),
                (
                    "cruise_hf_rms_rotor_rads",
                    "cruise: high-frequency RMS of the rotor speeds (largest), rad/s",
                ),
            ],
        };
        for (k, (name, label)) in names.into_iter().enumerate() {
            row(name, label, &move |f: &Flight| {
                let w = window(&f.result.metrics.chattering)?;
                if k < 3 {
                    Some(w.u_hf_rms[k + 1])
                } else {
                    max_of(w.rotor_speed_hf_rms_rads.iter().copied())
                }
            });
        }
    }
    row("effort_ns", "control effort ∫ΣF_i dt, N s", &|f| {
        Some(f.effort_ns)
    });
    row("saturated_time_s", "time saturated, s", &|f| {
        Some(m(f).saturated_time_s)
    });
    if !campaigns.is_empty() {
        let stat =
            |c: &LawCampaign, metric: &str, p: &str| c.summary["metrics"][metric][p].as_f64();
        let mut crow = |name, label, f: &dyn Fn(&LawCampaign) -> Option<f64>| {
            rows.push(TableRow {
                name,
                label,
                values: campaigns.iter().map(f).collect(),
            });
        };
        crow(
            "campaign_success_rate",
            "campaign success rate (0..1)",
            &|c| c.summary["success_rate"].as_f64(),
        );
        crow(
            "campaign_tracking_rmse_p50_m",
            "campaign tracking RMSE, median, m",
            &|c| stat(c, "tracking_rmse_m", "p50"),
        );
        crow(
            "campaign_tracking_rmse_p95_m",
            "campaign tracking RMSE, 95th percentile, m",
            &|c| stat(c, "tracking_rmse_m", "p95"),
        );
        crow(
            "campaign_max_error_p50_m",
            "campaign largest error, median, m",
            &|c| stat(c, "max_error_m", "p50"),
        );
        crow(
            "campaign_max_error_p95_m",
            "campaign largest error, 95th percentile, m",
            &|c| stat(c, "max_error_m", "p95"),
        );
    }
    rows
}

/// A number for the table: 4 significant digits, `—` when undefined.
pub fn fmt_value(v: Option<f64>) -> String {
    match v {
        None => "—".into(),
        Some(0.0) => "0".into(),
        Some(x) if x.fract() == 0.0 && x.abs() < 1e5 => format!("{x:.0}"),
        Some(x) if x.abs() >= 1e-3 && x.abs() < 1e5 => {
            let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.digits$}")
        }
        Some(x) => format!("{x:.3e}"),
    }
}

/// The table as aligned text for the terminal.
pub fn table_text(laws: &[Law], rows: &[TableRow]) -> String {
    let w0 = rows
        .iter()
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(0);
    let mut s = format!("{:w0$}", "");
    for l in laws {
        s.push_str(&format!("  {:>11}", l.name()));
    }
    s.push('\n');
    for r in rows {
        let pad = w0 - r.label.chars().count();
        s.push_str(r.label);
        s.push_str(&" ".repeat(pad));
        for v in &r.values {
            s.push_str(&format!("  {:>11}", fmt_value(*v)));
        }
        s.push('\n');
    }
    s
}

/// `compare.csv`: `metric,unit_and_meaning,<law>...`, values in shortest round-trip form.
pub fn table_csv(laws: &[Law], rows: &[TableRow]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut head = vec!["metric".to_string(), "meaning".to_string()];
    head.extend(laws.iter().map(|l| l.name().to_string()));
    let _ = w.write_record(&head);
    for r in rows {
        let mut rec = vec![r.name.to_string(), r.label.to_string()];
        rec.extend(
            r.values
                .iter()
                .map(|v| v.map(|x| format!("{x:?}")).unwrap_or_default()),
        );
        let _ = w.write_record(&rec);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// `compare_runs.csv`: the paired runs (module docs).
pub fn runs_csv(campaigns: &[LawCampaign], limit: Option<f64>) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut head = vec!["index".to_string(), "seed".to_string()];
    for c in campaigns {
        for col in ["status", "success", "tracking_rmse_m", "max_error_m"] {
            head.push(format!("{}_{col}", c.law.name()));
        }
    }
    let _ = w.write_record(&head);
    if let Some(first) = campaigns.first() {
        for (i, r) in first.records.iter().enumerate() {
            let mut rec = vec![r.index.to_string(), r.seed.to_string()];
            for c in campaigns {
                let x = &c.records[i];
                rec.push(x.status.clone());
                let ok = x.success(limit);
                rec.push((ok as u8).to_string());
                for m in ["tracking_rmse_m", "max_error_m"] {
                    rec.push(x.metric(m).map(|v| format!("{v:?}")).unwrap_or_default());
                }
            }
            let _ = w.write_record(&rec);
        }
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// Paired counts of two laws' campaigns: runs both succeeded, only the first, only the second,
/// neither; and the runs where the second's tracking RMSE was lower than the first's.
pub fn paired_counts(a: &LawCampaign, b: &LawCampaign, limit: Option<f64>) -> Value {
    let (mut both, mut only_a, mut only_b, mut neither, mut b_better, mut compared) =
        (0u64, 0u64, 0u64, 0u64, 0u64, 0u64);
    for (x, y) in a.records.iter().zip(&b.records) {
        match (x.success(limit), y.success(limit)) {
            (true, true) => both += 1,
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            (false, false) => neither += 1,
        }
        if let (Some(ex), Some(ey)) = (x.metric("tracking_rmse_m"), y.metric("tracking_rmse_m")) {
            compared += 1;
            if ey < ex {
                b_better += 1;
            }
        }
    }
    json!({
        "first": a.law.name(),
        "second": b.law.name(),
        "both_succeeded": both,
        "only_first_succeeded": only_a,
        "only_second_succeeded": only_b,
        "neither_succeeded": neither,
        "runs_with_tracking_rmse": compared,
        "second_lower_tracking_rmse": b_better,
    })
}

/// What `compare` produced.
#[derive(Debug)]
pub struct CompareOutcome {
    /// The output directory.
    pub out_dir: PathBuf,
    /// The table as printed.
    pub table: String,
    /// Whether every law's single flight completed.
    pub all_completed: bool,
}

/// The default output directory: `out/<name>-compare/`.
pub fn default_out_dir(name: &str) -> PathBuf {
    Path::new("out").join(format!("{name}-compare"))
}

/// `supertwist compare`: flies, compares, writes every output (module docs).
pub fn compare(
    loaded: &LoadedScenario,
    from_file: bool,
    args: &CompareArgs,
) -> Result<CompareOutcome> {
    if args.laws.is_empty() {
        bail!("--laws: give at least one law");
    }
    let start = Instant::now();
    let scenario = &loaded.scenario;
    let out_path = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&scenario.name));
    let out = OutDir::prepare(&out_path, args.force)?;
    let flights: Vec<Flight> = std::thread::scope(|scope| {
        let handles: Vec<_> = args
            .laws
            .iter()
            .map(|&law| scope.spawn(move || fly(scenario, law)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a flight thread panicked"))
            .collect()
    });
    let camps = match args.runs {
        Some(runs) => {
            let seed = args.seed.unwrap_or(scenario.campaign.seed);
            campaigns(
                scenario,
                from_file.then(|| loaded.origin.clone()),
                &args.laws,
                seed,
                runs,
                args.jobs.unwrap_or(0),
            )?
        }
        None => Vec::new(),
    };
    let rows = table(&flights, &camps);
    let text = table_text(&args.laws, &rows);

    // compare.json
    let laws_json: Vec<Value> = flights
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let mut flight = serde_json::Map::new();
            flight.insert("status".into(), json!(f.result.status.to_string()));
            for r in &rows {
                if !r.name.starts_with("campaign_") {
                    flight.insert(r.name.into(), json!(r.values[k]));
                }
            }
            json!({
                "law": f.law.name(),
                "flight": flight,
                "campaign": camps.get(k).map(|c| c.summary.clone()),
            })
        })
        .collect();
    let pairing = if camps.len() >= 2 {
        let limit = scenario.campaign.success_max_error_m;
        let pairs: Vec<Value> = camps[1..]
            .iter()
            .map(|c| paired_counts(&camps[0], c, limit))
            .collect();
        json!({
            "runs": camps[0].records.len(),
            "seed": args.seed.unwrap_or(scenario.campaign.seed),
            "checked": "run i of every law has the same seed and sampled values",
            "pairs": pairs,
        })
    } else {
        Value::Null
    };
    let doc = json!({
        "supertwist_version": env!("CARGO_PKG_VERSION"),
        "scenario": scenario.name,
        "laws": laws_json,
        "pairing": pairing,
        "table": rows.iter().map(|r| json!({"metric": r.name, "meaning": r.label, "values": r.values})).collect::<Vec<_>>(),
    });
    let json_text = serde_json::to_string_pretty(&doc).context("cannot serialise compare.json")?;
    out.write("compare.json", format!("{json_text}\n").as_bytes())?;
    out.write("compare.csv", table_csv(&args.laws, &rows).as_bytes())?;
    if !camps.is_empty() {
        out.write(
            "compare_runs.csv",
            runs_csv(&camps, scenario.campaign.success_max_error_m).as_bytes(),
        )?;
    }
    out.write("scenario.toml", loaded.text.as_bytes())?;

    let input = figures::CompareFigureInput {
        scenario: &scenario.name,
        flights: &flights,
        campaigns: &camps,
        switches: &flights
            .first()
            .map(|f| f.result.switches.iter().map(|s| s.t_s).collect::<Vec<_>>())
            .unwrap_or_default(),
        wind_intervals: &flights
            .first()
            .map(|f| f.result.wind_intervals.clone())
            .unwrap_or_default(),
    };
    let figs = figures::write_all(&input, &out)?;
    let page = report_html(
        scenario,
        &args.laws,
        &rows,
        &figs,
        &doc,
        start.elapsed().as_secs_f64(),
    );
    out.write("report.html", page.as_bytes())?;
    Ok(CompareOutcome {
        out_dir: out.path().to_path_buf(),
        table: text,
        all_completed: flights.iter().all(|f| f.result.status.is_completed()),
    })
}

fn report_html(
    scenario: &Scenario,
    laws: &[Law],
    rows: &[TableRow],
    figs: &[(String, String)],
    doc: &Value,
    wall_s: f64,
) -> String {
    use crate::report::esc;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    h.push_str(&format!(
        "<title>{} — control laws compared</title>",
        esc(&scenario.name)
    ));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:1250px;margin:auto;padding:1em}\
         table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px}\
         td.v{text-align:right;font-variant-numeric:tabular-nums}svg{max-width:100%;height:auto}</style>",
    );
    h.push_str("</head><body>");
    h.push_str(&format!(
        "<h1>{}: control laws compared</h1><p>Each law flies the same scenario, only \
         <code>[controller] law</code> changed; campaign runs are paired (run i has the same \
         seed and sampled plant, wind and schedule under every law). Written by supertwist {} \
         in {:.1} s.</p>",
        esc(&scenario.name),
        env!("CARGO_PKG_VERSION"),
        wall_s
    ));
    h.push_str("<table><tr><th>metric</th>");
    for l in laws {
        h.push_str(&format!("<th>{}</th>", esc(l.name())));
    }
    h.push_str("</tr>");
    for r in rows {
        h.push_str(&format!("<tr><td>{}</td>", esc(r.label)));
        for v in &r.values {
            h.push_str(&format!("<td class=\"v\">{}</td>", esc(&fmt_value(*v))));
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
    if let Some(pairs) = doc["pairing"]["pairs"].as_array() {
        h.push_str("<h2>Paired campaign runs</h2><ul>");
        for p in pairs {
            h.push_str(&format!(
                "<li>{a} and {b}: both succeeded {bo}, only {a} {oa}, only {b} {ob}, neither {n}; \
                 {b} tracked better (lower RMSE) in {bb} of {c} runs</li>",
                a = esc(p["first"].as_str().unwrap_or("")),
                b = esc(p["second"].as_str().unwrap_or("")),
                bo = p["both_succeeded"],
                oa = p["only_first_succeeded"],
                ob = p["only_second_succeeded"],
                n = p["neither_succeeded"],
                bb = p["second_lower_tracking_rmse"],
                c = p["runs_with_tracking_rmse"],
            ));
        }
        h.push_str("</ul>");
    }
    for (title, svg) in figs {
        h.push_str(&format!("<h2>{}</h2>\n{}\n", esc(title), svg));
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_are_parsed_and_bad_ones_named() {
        assert_eq!(parse_laws("sta,pid").unwrap(), vec![Law::STA, Law::PID]);
        assert_eq!(parse_laws(" pid ").unwrap(), vec![Law::PID]);
        assert_eq!(
            parse_laws("sta_paper,sta").unwrap(),
            vec![Law::STA_PAPER, Law::STA]
        );
        let e = parse_laws("sta,lqr").unwrap_err();
        assert!(
            e.contains("`lqr`") && e.contains("sta, sta_lead, sta_paper, pid"),
            "{e}"
        );
        assert!(parse_laws("pid,pid").unwrap_err().contains("twice"));
        assert_eq!(parse_laws("sta_lead").unwrap(), vec![Law::STA_LEAD]);
        assert_eq!(parse_laws("sta_predictive").unwrap(), vec![Law::STA]);
        assert!(parse_laws("sta,sta_predictive")
            .unwrap_err()
            .contains("twice"));
    }

    #[test]
    fn values_are_formatted_to_four_digits() {
        assert_eq!(fmt_value(None), "—");
        assert_eq!(fmt_value(Some(0.0)), "0");
        assert_eq!(fmt_value(Some(0.09656)), "0.09656");
        assert_eq!(fmt_value(Some(123.456)), "123.5");
        assert_eq!(fmt_value(Some(2.5e-5)), "2.500e-5");
    }
}
