//! `supertwist run`: one scenario end to end, with every output.
//!
//! Writes into the output directory (see [`crate::output`] for the marker and atomic writes):
//!
//! | file | content |
//! |---|---|
//! | `log.csv` | one row per plant step (or every N with `--log-every N`, always ending with the last instant), columns of `LogRow::CSV_HEADER` |
//! | `log.ulg` | the same flight as PX4 ULog topics at PX4's default logging rates ([`crate::ulog::UlogSink`]), the controller's parameters ([`crate::link::params`]) as its parameters, mode changes, refusals and mission events as logged strings; opens in Flight Review, PlotJuggler, pyulog |
//! | `summary.json` | status, steps, times, the force limit, metrics, switches, events |
//! | `fig1_aerial_xy.{svg,png}` … `fig7_rotor_forces.{svg,png}` | the paper's Figures 1–7 ([`crate::figures`]) |
//! | `report.html` | one self-contained page ([`crate::report`]) |
//! | `scenario.toml` | the scenario as run, every field written out (parses back to it) |
//!
//! The outputs are written even when the flight did not complete (the log then ends at the
//! failure); the caller turns a status other than `completed` into a non-zero exit code.

use crate::figures::{self, FigureInput};
use crate::law_figure::HoverCapture;
use crate::link::params;
use crate::output::OutDir;
use crate::pipeline;
use crate::report::{self, ReportInput};
use crate::tee::{TeeSink, DEFAULT_MEMORY_ROWS};
use crate::ulog::{UlogConfig, UlogSink};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Value};
use std::io::{BufWriter, IsTerminal};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use supertwist_control::AttitudeLaw;
use supertwist_sim::schedule::ModeName;
use supertwist_sim::{CsvSink, LogRow, LogSink, RunOptions, RunResult, Scenario, FOREST_FIRE_TOML};

/// A scenario with the text it was read from.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The parsed, validated scenario.
    pub scenario: Scenario,
    /// The TOML text as written (comments kept), for the report.
    pub text: String,
    /// Where it came from: the file path, or the built-in's origin.
    pub origin: String,
}

/// Loads `path`, or the built-in forest-fire mission when `None`, and warns on stderr when the
/// scenario flies nothing ([`Scenario::idle_warning`]). Errors name the file, line, column and
/// field (the sim crate's [`supertwist_sim::ScenarioError`]).
pub fn load_scenario(path: Option<&Path>) -> Result<LoadedScenario> {
    let loaded = load_scenario_quietly(path)?;
    warn_if_idle(&loaded);
    Ok(loaded)
}

/// The warning of [`load_scenario`], for a caller that changes the scenario first (`run
/// --mission` gives a mission to a scenario that has none).
pub fn warn_if_idle(loaded: &LoadedScenario) {
    if let Some(w) = loaded.scenario.idle_warning() {
        eprintln!("supertwist: warning: {w}");
    }
}

/// [`load_scenario`] without its warning.
pub fn load_scenario_quietly(path: Option<&Path>) -> Result<LoadedScenario> {
    match path {
        None => Ok(LoadedScenario {
            scenario: Scenario::forest_fire(),
            text: FOREST_FIRE_TOML.to_string(),
            origin: supertwist_sim::scenario::FOREST_FIRE_ORIGIN.to_string(),
        }),
        Some(p) => {
            let scenario = Scenario::from_file(p).map_err(anyhow::Error::new)?;
            // Parsed above, so the file is readable UTF-8 within the size limit.
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            Ok(LoadedScenario {
                scenario,
                text,
                origin: p.display().to_string(),
            })
        }
    }
}

/// Replaces the scenario's mission with a mission file's (`supertwist run --mission FILE`, see
/// [`Scenario::set_mission_from_file`]), and notes it in the origin shown by the report.
pub fn apply_mission_file(loaded: &mut LoadedScenario, path: &Path) -> Result<()> {
    let parsed = loaded
        .scenario
        .set_mission_from_file(path)
        .map_err(anyhow::Error::new)?;
    loaded.origin = format!(
        "{} with --mission {} ({} items)",
        loaded.origin,
        path.display(),
        parsed.items.len()
    );
    Ok(())
}

/// The default rate of `log.csv`, Hz (the ULog gets every step, decimated per topic by its own
/// rates): 50 Hz, PX4's default logging rate of the local position, resolves the attitude
/// loop (time constant 67 ms: 3 rows) and keeps the 80 s mission's log near 4.5 MB (89 MB at
/// every 1 ms step with all 72 columns), so that the default run writes less than 15 MB in
/// all. The figures and metrics come from every step (the in-memory copy, [`crate::tee`]),
/// not from this log.
pub const DEFAULT_LOG_RATE_HZ: f64 = 50.0;

/// The `--log-every` of [`DEFAULT_LOG_RATE_HZ`] for plant step `dt_s` (s): at least 1.
pub fn default_log_every(dt_s: f64) -> usize {
    let n = (1.0 / (DEFAULT_LOG_RATE_HZ * dt_s)).round();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}

/// Upper bound of a flight of `run --mission FILE` whose scenario file gives no
/// `[sim] duration_s`, s: it runs until landed and disarmed, for at most this long. Half an
/// hour is beyond the endurance of a battery of this vehicle class (about 20 min).
pub const MISSION_FILE_LIMIT_S: f64 = 1800.0;

/// True if the scenario file the user wrote sets `[sim] duration_s` itself (the built-in
/// scenario counts as not setting it: its 80 s belong to the paper's mission).
pub fn file_sets_duration(loaded: &LoadedScenario) -> bool {
    if loaded.origin == supertwist_sim::scenario::FOREST_FIRE_ORIGIN {
        return false;
    }
    let Ok(table) = loaded.text.parse::<toml::Table>() else {
        return true;
    };
    table.get("sim").and_then(|s| s.get("duration_s")).is_some()
}

/// For `run --mission FILE` when the scenario file does not set `duration_s`
/// ([`file_sets_duration`], asked before the mission file is applied): fly until landed and
/// disarmed ([`RunArgs::stop_when_landed`]), bounded by [`MISSION_FILE_LIMIT_S`].
pub fn fly_until_landed(loaded: &mut LoadedScenario) {
    loaded.scenario.sim.duration_s = MISSION_FILE_LIMIT_S;
    loaded.origin = format!(
        "{}; until landed and disarmed, at most {MISSION_FILE_LIMIT_S} s",
        loaded.origin
    );
}

/// What the ULog sink needs of `scenario`: home, the controller's nominal parameters, gravity,
/// the magnetic field, the GPS model's accuracy, whether the estimate differs from the truth,
/// the mission's targets, `[log] ulog_rates`.
pub fn ulog_config(scenario: &Scenario) -> UlogConfig {
    use crate::ulog::more::setpoint_type;
    use supertwist_control::mission::ItemKind;
    let config = scenario.controller_config();
    let g = &scenario.sensors.gps;
    let mut c = UlogConfig::new(scenario.home(), &config.vehicle);
    c.gravity_mps2 = scenario.vehicle.gravity;
    c.mag_field_ut = scenario.sensors.mag.field_ut;
    c.gps_accuracy_m = [
        g.noise_m.hypot(g.correlated_noise_m),
        scenario.sensors.baro.noise_m,
    ];
    c.estimate_differs = scenario.estimate_differs();
    c.estimator = scenario.estimator.kind == supertwist_sim::scenario::sensors::EstimatorKind::Ekf;
    c.rates = match scenario.log.ulog_rates {
        supertwist_sim::scenario::UlogRates::Px4Default => crate::ulog::LogRates::Px4Default,
        supertwist_sim::scenario::UlogRates::Full => crate::ulog::LogRates::Full,
    };
    c.mission = scenario
        .mission_items()
        .iter()
        .map(|m| {
            let ty = match m.kind {
                ItemKind::Takeoff => setpoint_type::TAKEOFF,
                ItemKind::Land | ItemKind::ReturnToLaunch => setpoint_type::LAND,
                ItemKind::Waypoint => setpoint_type::POSITION,
            };
            ([m.target.x, m.target.y, m.target.z], ty)
        })
        .collect();
    c
}

/// Streams each row and record to the CSV and the ULog sinks.
struct BothSinks<'a> {
    /// The logs thread's sink ([`Logs`] on the other side).
    logs: &'a mut dyn LogSink,
    /// Figure 8's capture of the hover, when the run flies what figure 8's second flight would.
    hover: Option<&'a mut HoverCapture>,
}

impl LogSink for BothSinks<'_> {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        if let Some(h) = self.hover.as_mut() {
            h.observe(row);
        }
        self.logs.record(row)
    }

    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        self.logs.event(t_s, text)
    }
}

/// What the logs thread records into: every row to the tee (log.csv, the figures' copy), then
/// to log.ulg; every event to both.
struct Logs<U> {
    tee: TeeSink<pipeline::ThreadedSink>,
    ulog: U,
}

impl<U: LogSink> LogSink for Logs<U> {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        self.tee.record(row)?;
        self.ulog.record(row)
    }

    fn record_all(&mut self, rows: &[LogRow]) -> std::io::Result<()> {
        // The two sinks are independent: each takes the whole batch in turn.
        self.tee.record_all(rows)?;
        self.ulog.record_all(rows)
    }

    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        self.tee.event(t_s, text)?;
        self.ulog.event(t_s, text)
    }
}

/// Options of `supertwist run`.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// Output directory; `None` for `out/<scenario name>/`.
    pub out: Option<PathBuf>,
    /// Write one CSV row every this many plant steps (≥ 1).
    pub log_every: usize,
    /// Write into a non-empty directory that supertwist did not create.
    pub force: bool,
    /// Show a progress bar (on a terminal, for runs longer than about a second).
    pub progress: bool,
    /// End the flight when it has landed and disarmed ([`RunOptions::stop_when_landed`]).
    pub stop_when_landed: bool,
}

/// What a finished `run` produced.
#[derive(Debug)]
pub struct RunOutcome {
    /// The engine's result.
    pub result: RunResult,
    /// The output directory.
    pub out_dir: PathBuf,
    /// Rows written to `log.csv`.
    pub log_rows: u64,
    /// Wall time of the whole command up to the summary, s.
    pub total_wall_s: f64,
}

/// The default output directory of a scenario: `out/<name>/`.
pub fn default_out_dir(scenario: &Scenario) -> PathBuf {
    Path::new("out").join(&scenario.name)
}

/// Runs the scenario and writes every output. Returns an error only for I/O and drawing
/// failures; a flight that did not complete is an `Ok` outcome with that status.
pub fn run(loaded: &LoadedScenario, args: &RunArgs) -> Result<RunOutcome> {
    // With the scenario's own (not the paper's) attitude law on perfect sensors this flight is
    // figure 8's second one.
    let s = &loaded.scenario;
    let reuse = s.controller.attitude_law != AttitudeLaw::Paper && !s.estimate_differs();
    run_flown(loaded, args, reuse, |scenario, sink, options| {
        // The scenario's [sensors] (perfect by default), seeded from [sim] seed.
        let result = supertwist_sim::run_with_sensors(
            scenario,
            &mut supertwist_sim::SensorSuite::for_scenario(scenario),
            sink,
            options,
        );
        Ok((result, Vec::new()))
    })
}

/// What a flight flown for [`run_flown_by`] gives back: the engine's result and extra
/// `summary.json` entries (name, value).
pub type Flown = (RunResult, Vec<(String, Value)>);

/// As [`run`], with the flight flown by `fly` (`supertwist pil` flies it in lock step with the
/// firmware); every output is the same, and `fly`'s extra entries are added to `summary.json`.
///
/// `fly` gets the scenario, the log sink (every row goes to it; it decimates) and the run
/// options (the progress callback).
///
/// `log.csv` and `log.ulg` are each written by a thread of their own, fed in chunks while the
/// flight runs ([`crate::pipeline`]); once it ends, the figures, `scenario.toml` and the
/// report are drawn and written while those threads finish, and `summary.json` comes last.
pub fn run_flown_by(
    loaded: &LoadedScenario,
    args: &RunArgs,
    fly: impl FnOnce(&Scenario, &mut dyn LogSink, RunOptions) -> Result<Flown>,
) -> Result<RunOutcome> {
    run_flown(loaded, args, false, fly)
}

/// [`run_flown_by`]; with `reuse_hover`, the flight is the host's own with figure 8's compared
/// law on perfect sensors, and figure 8 takes that law's window from it instead of flying it.
fn run_flown(
    loaded: &LoadedScenario,
    args: &RunArgs,
    reuse_hover: bool,
    fly: impl FnOnce(&Scenario, &mut dyn LogSink, RunOptions) -> Result<Flown>,
) -> Result<RunOutcome> {
    let start = Instant::now();
    let scenario = &loaded.scenario;
    let out_path = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(scenario));
    let out = OutDir::prepare(&out_path, args.force)?;

    // log.csv and log.ulg, each into a temp file, committed by its writer thread.
    let mut log_file = out.create("log.csv")?;
    let log_path = out.file("log.csv");
    let csv = CsvSink::with_layout(log_file.take_file(), scenario.csv_layout())
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    let mut ulog_file = out.create("log.ulg")?;
    let ulog_path = out.file("log.ulg");
    let config = scenario.controller_config();
    let ulog = UlogSink::with_config(
        BufWriter::with_capacity(1 << 16, ulog_file.take_file()),
        &params::values(&config),
        ulog_config(scenario),
    )
    .with_context(|| format!("cannot write {}", ulog_path.display()))?
    .with_battery(crate::ulog::BatteryLog::new(
        scenario.battery.cells,
        [
            scenario.battery.low_threshold,
            scenario.battery.critical_threshold,
            scenario.battery.emergency_threshold,
        ],
    ));

    // Figure 8's paper-law flight, flown beside the run (it needs nothing of it but the hover's
    // start, known at the end); cancelled if the run has no hover.
    let cancel_capture = AtomicBool::new(false);
    std::thread::scope(|scope| {
        // Only when the scenario asks for GPS fixed (a hover reached otherwise, by a failsafe,
        // is flown for the figure afterwards).
        let gps_fixed = |m: &ModeName| *m == ModeName::GpsFixed;
        let asks_hover = gps_fixed(&scenario.sim.initial_mode)
            || scenario.modes.iter().any(|r| gps_fixed(&r.mode));
        let paper_capture = if reuse_hover && asks_hover {
            let cancel = &cancel_capture;
            Some(
                std::thread::Builder::new()
                    .name("fig8 paper law".into())
                    .spawn_scoped(scope, move || {
                        crate::law_figure::capture(scenario, AttitudeLaw::Paper, cancel)
                    })
                    .context("cannot start figure 8's flight")?,
            )
        } else {
            None
        };
        // The simulation's thread hands every row to one writer thread ("logs"), which writes
        // log.ulg (decimated by its own per-topic rates) and passes each row to the tee: the
        // tee keeps the figures' copy and forwards every `log_every`-th row to the log.csv
        // thread. The copy's 23 MB are thus first touched off the simulation's thread, whose
        // page faults they were. (Closed, not fsynced: see `AtomicFile::commit`.)
        let (csv, csv_writer) = pipeline::spawn(scope, "log.csv", csv, move |csv| {
            drop(csv.finish()?);
            log_file.commit()
        })?;
        let logs = Logs {
            tee: TeeSink::new(
                csv,
                args.log_every,
                scenario.duration_s(),
                DEFAULT_MEMORY_ROWS,
            ),
            ulog,
        };
        let (mut logs, logs_writer) = pipeline::spawn(scope, "logs", logs, move |logs| {
            let Logs { mut tee, ulog } = logs;
            // Sending to log.csv fails only if its writer stopped, whose own error then comes
            // from its join; log.ulg is finished whatever happened to log.csv.
            let tee_finished = tee.finish();
            let log_rows = tee.rows_forwarded();
            let (rows, csv) = tee.into_parts();
            let sent = tee_finished.and(csv.finish());
            drop(ulog.finish()?.into_inner().map_err(|e| e.into_error())?);
            ulog_file.commit()?;
            Ok((rows, log_rows, sent))
        })?;
        let mut progress = Progress::new(args.progress, &scenario.name);
        let mut on_progress = |t: f64, d: f64| progress.update(t, d);
        let mut hover_capture = reuse_hover.then(HoverCapture::new);
        let flown = {
            let mut both = BothSinks {
                logs: &mut logs,
                hover: hover_capture.as_mut(),
            };
            fly(
                scenario,
                &mut both,
                RunOptions {
                    log_every: 1,
                    progress: Some(&mut on_progress),
                    stop_when_landed: args.stop_when_landed,
                    lean: false,
                },
            )
        };
        progress.finish();
        let (result, extra) = flown?;
        // Close the channel; the logs thread writes what is queued, finishes log.ulg and hands
        // back the figures' copy (log.csv finishes in the background). A failure to send shows
        // as the writer's own error, from join.
        let sent_logs = logs.finish();
        let (rows, log_rows, sent_csv) = match logs_writer.join() {
            Ok(done) => done,
            Err(e) => {
                // A log.csv writer that stopped stops the logs thread too: its own error first.
                csv_writer
                    .join()
                    .with_context(|| format!("cannot write {}", log_path.display()))?;
                return Err(e).with_context(|| format!("cannot write {}", ulog_path.display()));
            }
        };

        // Figures, scenario.toml and the report, while the logs are finished.
        let switches: Vec<f64> = result.switches.iter().map(|s| s.t_s).collect();
        let input = FigureInput {
            scenario: &scenario.name,
            rows: &rows,
            switches: &switches,
            wind_intervals: &result.wind_intervals,
            force_limit_n: result.motor_force_limit_n,
        };
        // Figure 8 (the hover flown with both attitude laws) when the flight has a hover.
        let hover_start = result
            .metrics
            .chattering
            .hover
            .as_ref()
            .map(|h| h.t_start_s);
        if hover_start.is_none() {
            cancel_capture.store(true, Ordering::Relaxed);
        }
        // A capture thread that panicked is as no capture: figure 8 flies that law itself.
        let paper_capture = paper_capture.and_then(|h| h.join().ok());
        let ((figs, toml), fig8) = rayon::join(
            || {
                rayon::join(
                    || figures::write_all(&input, &out),
                    || out.write("scenario.toml", scenario.to_toml_string().as_bytes()),
                )
            },
            || -> Result<Vec<(&'static str, &'static str, String)>> {
                let Some(t) = hover_start else {
                    return Ok(Vec::new());
                };
                let fig = crate::law_figure::HoverLawsFigure::fly_reusing(
                    scenario,
                    t,
                    paper_capture.as_ref(),
                    hover_capture.as_ref(),
                );
                let svg = crate::chart::write_svg_and_png(&fig, &out)?;
                Ok(vec![(
                    "fig8_hover_laws",
                    crate::law_figure::HoverLawsFigure::TITLE,
                    svg,
                )])
            },
        );
        let mut fig8 = fig8;
        let mut estimate_errors = None;
        if scenario.estimate_differs() {
            // The estimate against the truth, with the sensor samples, and its errors.
            let fig = figures::EstimateFigure { input: &input };
            let svg = crate::chart::write_svg_and_png(&fig, &out)?;
            if let Ok(v) = fig8.as_mut() {
                v.push((
                    figures::EstimateFigure::STEM,
                    figures::EstimateFigure::TITLE,
                    svg,
                ));
            }
            estimate_errors = figures::estimate_errors(&rows);
        }
        let figs = figs?;
        toml?;
        let fig8 = fig8?;
        let mut summary = summary_json(&result, loaded, args.log_every, log_rows)?;
        for (name, value) in extra {
            summary[name] = value;
        }
        if let Some(e) = estimate_errors {
            summary["estimate_errors"] = e;
        }
        let page = report::render(&ReportInput {
            scenario: &scenario.name,
            origin: &loaded.origin,
            scenario_toml: &loaded.text,
            summary: &summary,
            figures: &figs,
            extra_figures: &fig8,
        });
        out.write("report.html", page.as_bytes())?;

        csv_writer
            .join()
            .with_context(|| format!("cannot write {}", log_path.display()))?;
        sent_csv.with_context(|| format!("cannot write {}", log_path.display()))?;
        sent_logs.with_context(|| format!("cannot write {}", ulog_path.display()))?;

        let total_wall_s = start.elapsed().as_secs_f64();
        summary["total_wall_s"] = json!(total_wall_s);
        let text =
            serde_json::to_string_pretty(&summary).context("cannot serialise the summary")?;
        out.write("summary.json", text.as_bytes())?;

        Ok(RunOutcome {
            result,
            out_dir: out_path,
            log_rows,
            total_wall_s,
        })
    })
}

/// `summary.json`: [`supertwist_sim::summary::run_summary`] (the engine's result regrouped,
/// the scenario's name and origin, `duration_s`, `log_every`, `log_rows`, the acceptance
/// criteria) plus `plant_vs_nominal`; `total_wall_s` (added last) covers the whole command up to
/// the summary.
pub fn summary_json(
    result: &RunResult,
    loaded: &LoadedScenario,
    log_every: usize,
    log_rows: u64,
) -> Result<Value> {
    let mut v = supertwist_sim::summary::run_summary(
        result,
        &loaded.scenario,
        &loaded.origin,
        log_every,
        log_rows,
    )
    .context("cannot serialise the run result")?;
    v["plant_vs_nominal"] = json!(plant_vs_nominal(&loaded.scenario));
    Ok(v)
}

/// The plant's parameters that differ from the controller's nominal ones, in words, e.g.
/// "mass 1.638 kg against a nominal 1.26 kg (+30.0 %)" (relative differences below 1e-9 are
/// equal).
pub fn plant_vs_nominal(scenario: &Scenario) -> Vec<String> {
    let plant = &scenario.vehicle;
    let nominal = scenario.controller_config().vehicle;
    let pairs = [
        ("mass", "kg", plant.mass, nominal.mass),
        ("arm length", "m", plant.arm_length, nominal.arm_length),
        ("inertia Ixx", "kg m²", plant.ixx, nominal.ixx),
        ("inertia Iyy", "kg m²", plant.iyy, nominal.iyy),
        ("inertia Izz", "kg m²", plant.izz, nominal.izz),
        (
            "rotor inertia",
            "kg m²",
            plant.rotor_inertia,
            nominal.rotor_inertia,
        ),
        (
            "thrust factor b",
            "N s²",
            plant.thrust_coeff,
            nominal.thrust_coeff,
        ),
        (
            "drag factor d",
            "N m s²",
            plant.torque_coeff,
            nominal.torque_coeff,
        ),
        ("gravity", "m/s²", plant.gravity, nominal.gravity),
        (
            "maximum rotor speed",
            "rad/s",
            plant.omega_max,
            nominal.omega_max,
        ),
    ];
    pairs
        .iter()
        .filter(|(_, _, p, n)| (p - n).abs() > 1e-9 * n.abs().max(1e-300))
        .map(|(name, unit, p, n)| {
            let rel = if *n != 0.0 {
                format!(" ({:+.1} %)", 100.0 * (p - n) / n)
            } else {
                String::new()
            };
            format!("{name} {p} {unit} against a nominal {n} {unit}{rel}")
        })
        .collect()
}

/// The progress bar: shown only on a terminal, and only once the run has taken more than
/// [`Progress::DELAY`].
struct Progress {
    enabled: bool,
    start: Instant,
    bar: Option<ProgressBar>,
    name: String,
}

impl Progress {
    const DELAY: Duration = Duration::from_secs(1);

    fn new(wanted: bool, name: &str) -> Self {
        Self {
            enabled: wanted && std::io::stderr().is_terminal(),
            start: Instant::now(),
            bar: None,
            name: name.to_string(),
        }
    }

    fn update(&mut self, t: f64, duration: f64) {
        if !self.enabled {
            return;
        }
        let per_mille = if duration > 0.0 {
            ((t / duration).clamp(0.0, 1.0) * 1000.0) as u64
        } else {
            1000
        };
        if self.bar.is_none() && self.start.elapsed() >= Self::DELAY {
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template("{prefix} [{bar:40}] {msg} (eta {eta})")
                .map(|s| s.progress_chars("=> "))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar.set_prefix(self.name.clone());
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(per_mille);
            bar.set_message(format!("t = {t:.1} / {duration:.1} s"));
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
