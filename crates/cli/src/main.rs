//! `supertwist`: run the paper's forest-fire mission (or your own scenario, or a mission file)
//! end to end, with its figures, report and logs; check the gain conditions; print the default
//! scenario; fly a scenario as a MAVLink vehicle for a ground station (`supertwist link`).
//!
//! Exit codes: 0 success; 1 an error (bad scenario, I/O); 2 a usage error (clap); 3 the run's
//! outputs were written but the flight did not complete (crashed, diverged, flyaway, ...);
//! 4 `check-gains`: conditions (32)/(36) fail on a channel; 5 the run reached its end but its
//! mission is not complete.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use supertwist_cli::check_gains::{self, DeltaSource, DEFAULT_BOUNDARY_LAYER, DEFAULT_DELTA};
use supertwist_cli::link::{session, transport::parse_gcs_address};
use supertwist_cli::perturbation::{Percentile, Perturbation, DEFAULT_SIGMA_FLOOR};
use supertwist_cli::run::{self, load_scenario, RunArgs};
use supertwist_sim::Scenario;

/// Exit code of a run whose flight did not complete.
const EXIT_FLIGHT_FAILED: u8 = 3;
/// Exit code of a run that reached its end (status completed) with its mission not complete.
const EXIT_MISSION_INCOMPLETE: u8 = 5;

#[derive(Parser, Debug)]
#[command(
    name = "supertwist",
    version,
    about = "Multi-mode super-twisting sliding-mode flight control for a quadrotor: simulate \
             missions, draw the paper's figures, check the gain conditions.",
    long_about = "Multi-mode super-twisting sliding-mode flight control for a quadrotor \
                  (manual, altitude, GPS fixed and autonomous modes).\n\n\
                  `supertwist run` flies the paper's Section V forest-fire mission and writes \
                  its log, summary, Figures 1-7 and an HTML report; give it a scenario file to \
                  fly your own (`supertwist scenario --print-default` shows every field).\n\n\
                  Exit codes: 0 success, 1 error, 2 usage error, 3 the flight did not complete, \
                  4 check-gains: the gain conditions fail on a channel, 5 the run reached its \
                  end but the mission is not complete."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario (default: the built-in forest-fire mission) and write its log, summary,
    /// figures and report.
    #[command(
        long_about = "Run a scenario and write, into the output directory:\n  \
        log.csv        50 rows per simulated second (--log-every N: every N steps; --log-full: every step)\n  \
        log.ulg        the same rows in PX4 ULog (Flight Review, PlotJuggler, pyulog), the \
        gains as parameters, mode changes and refusals as logged strings\n  \
        summary.json   status, steps, wall time, force limit, metrics, switches, events\n  \
        fig1..fig7     the paper's Figures 1-7, each as .svg and .png\n  \
        report.html    one self-contained page with the scenario, metrics and every figure\n  \
        scenario.toml  the scenario as run, every field written out\n\n\
        The directory (default out/<scenario name>/) is created and marked with a .supertwist \
        file; a non-empty directory without that marker is refused unless --force. Every file \
        is written to a temp file and renamed, so a failed run leaves no half-written output. \
        When the flight does not complete (crash, divergence, flyaway) the outputs are still \
        written, the log ending at the failure, and the exit code is 3. A run that reaches its \
        end with its mission not complete exits with 5.\n\n\
        With --mission FILE and no [sim] duration_s in the scenario file, the flight runs \
        until landed and disarmed, for at most 1800 s."
    )]
    Run(RunCmd),
    /// Print the gain conditions (32) and (36) per channel with their margins, for given
    /// perturbation bounds or for bounds estimated from a logged flight.
    #[command(
        long_about = "Print, for each channel (x, y, z, roll, pitch, yaw), the gain \
        conditions of Theorem 1, eq. (32), and Theorem 2, eq. (36), with their margins and the \
        largest perturbation bound the gains tolerate.\n\n\
        The gains are the scenario's (default: the built-in forest-fire mission, or \
        DIR/scenario.toml with --from-log). The perturbation bounds δ_i of Assumption 1 \
        (|f̄_i| ≤ δ_i |σ_i|^½) are --delta, or, with --from-log DIR, estimated from DIR/log.csv \
        as max |f̄_i| / |σ_i|^½ over the flight, with f̄_i = σ̇_i + V_i; the verdict then says \
        whether the gains met the conditions on that flight."
    )]
    CheckGains(CheckGainsCmd),
    /// Scenario files: print the full default scenario, commented, or check a file.
    Scenario(ScenarioCmd),
    /// Predict the attitude limit cycle of the STA against the motors' lag (harmonic balance)
    /// for several motor bandwidths, and with --simulate fly each to compare.
    #[command(
        long_about = "Predict, by harmonic balance (the describing function of the STA with \
        the plant's second-order motors, Boiko & Fridman 2005), the limit cycle of the paper's \
        attitude law: its frequency and the high-frequency RMS of roll, U2 and the rotor \
        speeds, as the run's chattering measure reports them, for each motor natural \
        frequency ω_n of --omega-n. The gains are the scenario's (default: the built-in \
        forest-fire mission).\n\n\
        With --simulate, each ω_n is also flown (the scenario with [vehicle] \
        motor_natural_freq = ω_n and attitude_law = \"paper\") and its GPS-fixed hover \
        measured. With --out DIR, chatter_prediction.csv and the figure \
        chatter_prediction.svg/.png are written there."
    )]
    ChatterPredict(ChatterPredictCmd),
    /// Fly a scenario as a MAVLink 2 vehicle for QGroundControl, pymavlink or MAVSDK, in real
    /// time or faster.
    #[command(
        long_about = "Fly a scenario (default: an empty one, landed at home in manual mode) \
        as a MAVLink 2 vehicle: system 1, component 1, a quadrotor reporting PX4's flight modes \
        (autopilot PX4, so that MAVSDK, MAVProxy and QGroundControl name and switch them). It \
        sends HEARTBEAT and telemetry to the ground station's address (udpout) and accepts \
        SET_MODE, COMMAND_LONG/INT as PX4 answers them (arm, PX4 modes, take-off, land, RTL, \
        mission start, message intervals and requests), MANUAL_CONTROL, the mission protocol \
        and the parameter protocol.\n\n\
        The vehicle starts disarmed if it starts on the ground. The simulation runs --speed \
        times faster than real time (paced by absolute deadlines, so it does not drift); \
        --speed 0 runs as fast as possible. It ends after --duration seconds of simulated \
        time or when the flight fails (exit code 3), and prints the link's counters.\n\n\
        QGroundControl listens on UDP 14550: `supertwist link` with the default --gcs shows \
        the vehicle there. pymavlink: mavutil.mavlink_connection('udpin:127.0.0.1:14550')."
    )]
    Link(LinkCmd),
    /// Run a Monte-Carlo campaign over variants of a scenario (its [campaign] section), or merge
    /// the shards of one (`supertwist campaign merge DIR...`).
    #[command(
        long_about = "Run N variants of a scenario, perturbed by the distributions of its \
        [campaign] section (plant error, wind, sensor errors, initial offsets, random switching), \
        on J threads, and write into the output directory (default out/<name>-campaign/):\n  \
        campaign.csv   one row per run: index, seed, status, sampled values, metrics\n  \
        campaign.json  success rate, percentiles of every metric, the worst runs with the \
        command that replays each (supertwist run SCENARIO --variant S:INDEX)\n  \
        envelope.csv   min/max of x, y, z over the runs on a time grid\n  \
        campaign_histograms, campaign_envelope  figures (.svg and .png)\n  \
        report.html    everything on one page\n\n\
        Run i's seed derives from (S, i) only, so the results do not depend on --jobs. \
        --shard K/N runs one slice of the indices with the same seeds; `supertwist campaign \
        merge DIR...` combines the slices into the same results as one unsharded campaign. The \
        directory is refused if it is not empty and supertwist did not create it, unless \
        --force."
    )]
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Campaign(CampaignCmd),
    /// Processor in the loop: fly a scenario with the controller running as firmware on an
    /// emulated STM32F405 (QEMU netduinoplus2), in lock step, with every output of `run`.
    #[command(
        long_about = "Fly a scenario (default: the built-in forest-fire mission) with the \
        controller running as firmware on an emulated STM32F405: qemu-system-arm -M \
        netduinoplus2 -icount. The firmware says Hello on its USART1 (a pipe), then frames move \
        over two named pipes through ARM semihosting (--transport usart keeps them on the \
        USART, about 40 times slower under QEMU). Each controller update is one frame to the \
        firmware and one back; the plant steps with the firmware's rotor commands. The host f32 \
        twin (the same firmware code built for this machine) gets the same frames.\n\n\
        Writes the outputs of `supertwist run`, and in summary.json a `pil` object: \
        instructions per update (median, max), stack high-water, flash and RAM, the largest \
        rotor-command difference to the host f32 twin, and the lock-step wall time.\n\n\
        Builds nothing: build the firmware and the twin first (README, Embedded)."
    )]
    Pil(PilCmd),
    /// Fly a scenario once per control law (`--laws sta,pid`) and compare them side by side;
    /// with --runs N, also the same campaign draws per law (paired runs).
    #[command(
        long_about = "Fly a scenario (default: the built-in forest-fire mission) once per \
        control law, with only [controller] law (and for sta_paper attitude_law) changed, and write into the output directory \
        (default out/<name>-compare/):\n  \
        compare.json      per law the flight's metrics and, with --runs, its campaign summary; \
        the pairing\n  \
        compare.csv       the table: one row per metric, one column per law\n  \
        compare_runs.csv  with --runs: the paired runs, one row per run index\n  \
        cmp_fig1, cmp_fig4, cmp_fig5, cmp_fig6  the paper's Figures 1, 4, 5, 6 with the laws \
        overlaid; cmp_campaign with --runs (.svg and .png)\n  \
        report.html       the table and the figures on one page\n\n\
        With --runs N, run i of every law is campaign variant (S, i) of the scenario: the same \
        seed, plant, wind and schedule for every law. The table is printed on the terminal. \
        Exit code 3 when a law's single flight did not complete."
    )]
    Compare(CompareCmd),
}

#[derive(Args, Debug)]
struct CompareCmd {
    /// Scenario file (TOML). Default: the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// The control laws to compare, comma-separated, in order: `sta` (the paper's STA with the
    /// default predictive attitude law: the motor lead and a predictor of σ), `sta_lead` (the
    /// STA with the motor lead alone, `attitude_law = "actuator_aware"`), `sta_paper` (the STA
    /// with the paper's explicit attitude law, eq. 17 as printed), `pid` (PX4-style cascaded
    /// PID).
    #[arg(long, value_name = "LAW,..", default_value = "sta,pid",
          value_parser = supertwist_cli::compare::parse_laws)]
    laws: std::vec::Vec<supertwist_cli::compare::Law>,
    /// Also run N campaign variants per law (the scenario's [campaign] section), paired.
    #[arg(long, short = 'n', value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..=supertwist_sim::campaign::MAX_RUNS))]
    runs: Option<u64>,
    /// Campaign seed S. Default: the scenario's campaign.seed (0).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads of the campaigns. Default: one per core.
    #[arg(long, short, value_name = "J", value_parser = clap::value_parser!(u64).range(1..=4096))]
    jobs: Option<u64>,
    /// Output directory. Default: out/<name>-compare/.
    #[arg(long, short, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write into a non-empty directory that supertwist did not create.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct PilCmd {
    /// Scenario file (TOML). Default: the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// Output directory. Default: out/<scenario name>-pil/.
    #[arg(long, short, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The firmware ELF. Default: firmware/target/thumbv7em-none-eabihf/release/supertwist-fw
    /// under the repository.
    #[arg(long, value_name = "ELF")]
    firmware: Option<PathBuf>,
    /// The host f32 twin. Default: firmware/target/release/supertwist-host-f32 under the
    /// repository.
    #[arg(long, value_name = "FILE")]
    host_f32: Option<PathBuf>,
    /// The QEMU binary.
    #[arg(long, value_name = "FILE", default_value = "qemu-system-arm")]
    qemu: PathBuf,
    /// How frames reach the firmware: semihosting pipes (fast) or USART1 on stdio (as a board
    /// is wired; about 1.3 ms per lock step under QEMU).
    #[arg(long, value_enum, default_value_t = supertwist_cli::pil::Transport::Semihosting)]
    transport: supertwist_cli::pil::Transport,
    /// Write one log row every N plant steps (the last instant is always written).
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u64).range(1..))]
    log_every: u64,
    /// Write into a non-empty directory that supertwist did not create.
    #[arg(long)]
    force: bool,
    /// No progress bar (the final line is still printed).
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct CampaignCmd {
    #[command(subcommand)]
    merge: Option<CampaignSub>,
    /// Scenario file (TOML). Default: the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// Number of runs. Default: the scenario's campaign.runs (100).
    #[arg(long, short = 'n', value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..=supertwist_sim::campaign::MAX_RUNS))]
    runs: Option<u64>,
    /// Campaign seed S. Default: the scenario's campaign.seed (0).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads. Default: one per core.
    #[arg(long, short, value_name = "J", value_parser = clap::value_parser!(u64).range(1..=4096))]
    jobs: Option<u64>,
    /// Output directory. Default: out/<name>-campaign/ (out/<name>-campaign-shard-K-of-N/).
    #[arg(long, short, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also write every run's full log, runs/run-NNNNNN.csv (large: one row per plant step).
    #[arg(long)]
    keep_logs: bool,
    /// Run only slice K of N of the run indices (same seeds as the whole campaign).
    #[arg(long, value_name = "K/N", value_parser = supertwist_sim::campaign::Shard::parse)]
    shard: Option<supertwist_sim::campaign::Shard>,
    /// Write into a non-empty directory that supertwist did not create.
    #[arg(long)]
    force: bool,
    /// No progress output (the final line is still printed).
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum CampaignSub {
    /// Combine the output directories of the shards 1/N..N/N of one campaign into the results
    /// of the whole campaign (identical to an unsharded run).
    Merge {
        /// The shards' output directories.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output directory. Default: out/<name>-campaign/.
        #[arg(long, short, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write into a non-empty directory that supertwist did not create.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Args, Debug)]
struct RunCmd {
    /// Scenario file (TOML). Default: the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// Output directory. Default: out/<scenario name>/.
    #[arg(long, short, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write one log.csv row every N plant steps (the last instant is always written).
    /// Default: 50 Hz (every 20th 1 ms step). The figures, metrics and log.ulg do not
    /// depend on it.
    #[arg(long, value_name = "N", conflicts_with = "log_full",
          value_parser = clap::value_parser!(u64).range(1..))]
    log_every: Option<u64>,
    /// Write every plant step to log.csv (--log-every 1; about 89 MB for the 80 s mission).
    #[arg(long)]
    log_full: bool,
    /// Write into a non-empty directory that supertwist did not create.
    #[arg(long)]
    force: bool,
    /// No progress bar (the final line is still printed).
    #[arg(long, short)]
    quiet: bool,
    /// Fly this mission file instead of the scenario's mission: a QGroundControl `.plan` or a
    /// `QGC WPL 110` file. A scenario home left at 0, 0, 0 takes the file's home.
    #[arg(long, value_name = "FILE")]
    mission: Option<PathBuf>,
    /// Fly run INDEX of the campaign with seed S (`supertwist campaign`): the scenario as that
    /// run sampled it. Default output: out/<name>-variant-S-INDEX/.
    #[arg(long, value_name = "S:INDEX")]
    variant: Option<String>,
}

#[derive(Args, Debug)]
struct LinkCmd {
    /// Scenario file (TOML). Default: an empty scenario (landed at home in manual mode, no
    /// mission).
    scenario: Option<PathBuf>,
    /// The ground station's address: udp:HOST:PORT (telemetry is sent there).
    #[arg(
        long,
        value_name = "udp:HOST:PORT",
        default_value = "udp:127.0.0.1:14550"
    )]
    gcs: String,
    /// Simulated seconds per wall-clock second: 1 is real time, 10 ten times faster, 0 as fast
    /// as possible.
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = parse_speed)]
    speed: f64,
    /// Simulated duration, s. Default: one hour (the scenario's own duration is not used).
    #[arg(long, value_name = "S", value_parser = parse_positive)]
    duration: Option<f64>,
    /// Fly this mission file (`.plan` or `QGC WPL 110`) instead of the scenario's mission.
    #[arg(long, value_name = "FILE")]
    mission: Option<PathBuf>,
    /// Print mode changes and events on stderr as they happen.
    #[arg(long, short)]
    verbose: bool,
}

#[derive(Args, Debug)]
struct CheckGainsCmd {
    /// Scenario file whose gains are checked. Default: DIR/scenario.toml with --from-log, else
    /// the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// Estimate δ_i from DIR/log.csv, written by `supertwist run`.
    #[arg(long, value_name = "DIR", conflicts_with = "delta")]
    from_log: Option<PathBuf>,
    /// Perturbation bounds δ_i of Assumption 1 for x, y, z, roll, pitch, yaw (in λ's units).
    /// Default: 0.1 each.
    #[arg(long, value_name = "D1,..,D6", value_parser = parse_six_nonneg)]
    delta: Option<Six>,
    /// Bounds ϱ_i of Assumption 3 on |sign − sigm| (0 ≤ ϱ ≤ 1). Default: 1 − tanh(ε_i σ_min)
    /// for x, y, z (sigmoid STA) and 0 for roll, pitch, yaw (sign STA).
    #[arg(long, value_name = "R1,..,R6", value_parser = parse_six_unit)]
    rho: Option<Six>,
    /// σ_min of the default ϱ: the boundary layer |σ| < σ_min excluded for the sigmoid
    /// channels (m/s).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_BOUNDARY_LAYER,
          value_parser = parse_positive)]
    boundary_layer: f64,
    /// With --from-log: skip samples with |σ_i| below this floor (σ's units).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SIGMA_FLOOR,
          value_parser = parse_positive)]
    sigma_floor: f64,
    /// With --from-log: which perturbation to bound. `residual`: f̄_i − f̂_i, what the STA
    /// must reject once the controller's feed-forward f̂_i (gravity, k_i ż_i, reference
    /// accelerations, Coriolis and gyroscopic terms) is applied; `paper`: the paper's
    /// f̄_i = σ̇_i + V_i, which contains those terms (g for z).
    #[arg(long, value_enum, default_value_t = PerturbationArg::Residual)]
    perturbation: PerturbationArg,
    /// With --from-log: which statistic of |f̄_i| / |σ_i|^½ over the flight is δ_i for the
    /// verdict: the median, the 99th percentile, or the maximum (one sample sets it).
    #[arg(long, value_enum, default_value_t = JudgeArg::P99)]
    judge: JudgeArg,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum JudgeArg {
    P50,
    P99,
    Max,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum PerturbationArg {
    Residual,
    Paper,
}

#[derive(Args, Debug)]
struct ChatterPredictCmd {
    /// Scenario whose gains and plant are used. Default: the built-in forest-fire mission.
    scenario: Option<PathBuf>,
    /// Motor natural frequencies ω_n to predict for, rad/s.
    #[arg(long, value_name = "W1,W2,..", value_delimiter = ',',
          default_values_t = [25.0, 35.0, 50.0, 100.0, 200.0], value_parser = parse_positive)]
    omega_n: Vec<f64>,
    /// Also fly each ω_n and measure the hover.
    #[arg(long)]
    simulate: bool,
    /// Write chatter_prediction.csv and the figure into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Use an output directory that supertwist did not create.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("action").required(true).args(["print_default", "check", "resolve"]))]
struct ScenarioCmd {
    /// Print the full default scenario (the forest-fire mission), every field with its default
    /// and a comment, to copy and edit.
    #[arg(long)]
    print_default: bool,
    /// Parse and validate a scenario file, and print what it runs.
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
    /// Print a scenario file resolved over its chain of bases (`base = ...`), every field
    /// written out.
    #[arg(long, value_name = "FILE")]
    resolve: Option<PathBuf>,
}

/// Six numbers, one per channel.
#[derive(Clone, Copy, Debug)]
struct Six([f64; 6]);

fn parse_six(s: &str) -> Result<Six, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 6 {
        return Err(format!(
            "expected 6 comma-separated numbers (x, y, z, roll, pitch, yaw), got {}",
            parts.len()
        ));
    }
    let mut v = [0.0; 6];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("value {} `{p}` is not a finite number", i + 1))?;
    }
    Ok(Six(v))
}

fn parse_six_nonneg(s: &str) -> Result<Six, String> {
    let v = parse_six(s)?;
    if let Some(x) = v.0.iter().find(|x| **x < 0.0) {
        return Err(format!("bounds must be ≥ 0, got {x}"));
    }
    Ok(v)
}

fn parse_six_unit(s: &str) -> Result<Six, String> {
    let v = parse_six(s)?;
    if let Some(x) = v.0.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(format!("ϱ must be in [0, 1], got {x}"));
    }
    Ok(v)
}

fn parse_speed(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!(
            "expected a number ≥ 0 (1 = real time, 0 = as fast as possible), got `{s}`"
        )),
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a positive number, got `{s}`")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run(c) => cmd_run(c),
        Command::CheckGains(c) => cmd_check_gains(c),
        Command::Scenario(c) => cmd_scenario(c).map(|()| ExitCode::SUCCESS),
        Command::ChatterPredict(c) => cmd_chatter_predict(c).map(|()| ExitCode::SUCCESS),
        Command::Link(c) => cmd_link(c),
        Command::Campaign(c) => cmd_campaign(c),
        Command::Pil(c) => cmd_pil(c),
        Command::Compare(c) => cmd_compare(c),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("supertwist: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn cmd_compare(c: CompareCmd) -> Result<ExitCode> {
    let loaded = load_scenario(c.scenario.as_deref())?;
    let args = supertwist_cli::compare::CompareArgs {
        laws: c.laws,
        runs: c.runs,
        seed: c.seed,
        jobs: c.jobs.map(|j| j as usize),
        out: c.out,
        force: c.force,
    };
    let outcome = supertwist_cli::compare::compare(&loaded, c.scenario.is_some(), &args)?;
    print!("{}", outcome.table);
    println!(
        "{}: compared {}; report: {}",
        loaded.scenario.name,
        args.laws
            .iter()
            .map(|l| l.name())
            .collect::<Vec<_>>()
            .join(", "),
        outcome.out_dir.join("report.html").display()
    );
    Ok(if outcome.all_completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_FLIGHT_FAILED)
    })
}

fn cmd_pil(c: PilCmd) -> Result<ExitCode> {
    let loaded = load_scenario(c.scenario.as_deref())?;
    let log_every = usize::try_from(c.log_every).context("--log-every is too large")?;
    let out = c.out.unwrap_or_else(|| {
        std::path::Path::new("out").join(format!("{}-pil", loaded.scenario.name))
    });
    let outcome = supertwist_cli::pil::pil(
        &loaded,
        &supertwist_cli::pil::PilArgs {
            run: RunArgs {
                out: Some(out),
                log_every,
                force: c.force,
                progress: !c.quiet,
                stop_when_landed: false,
            },
            firmware: c.firmware,
            host_f32: c.host_f32,
            qemu: c.qemu,
            transport: c.transport,
        },
    )?;
    let r = &outcome.result;
    let line = format!(
        "{name} (processor in the loop): {status}; {outcome}; {steps} steps ({t:.1} s simulated) in \
         {wall:.2} s; report: {report}",
        name = loaded.scenario.name,
        status = r.status,
        outcome = r.outcome,
        steps = r.steps,
        t = r.end_time_s,
        wall = r.wall_s,
        report = outcome.out_dir.join("report.html").display(),
    );
    // The processor-in-the-loop command reports an unfinished mission but does not fail on it.
    Ok(finish_flight(&line, r.status.is_completed(), false))
}

/// Prints a flight's terminal line and gives its exit code: [`EXIT_FLIGHT_FAILED`] when the
/// flight did not complete, [`EXIT_MISSION_INCOMPLETE`] when `mission_incomplete`, else success.
fn finish_flight(line: &str, completed: bool, mission_incomplete: bool) -> ExitCode {
    if !completed {
        eprintln!("supertwist: flight did not complete: {line}");
        ExitCode::from(EXIT_FLIGHT_FAILED)
    } else if mission_incomplete {
        eprintln!("supertwist: the mission is not complete: {line}");
        ExitCode::from(EXIT_MISSION_INCOMPLETE)
    } else {
        println!("{line}");
        ExitCode::SUCCESS
    }
}

fn cmd_run(c: RunCmd) -> Result<ExitCode> {
    let mut loaded = run::load_scenario_quietly(c.scenario.as_deref())?;
    let mut stop_when_landed = false;
    if let Some(m) = &c.mission {
        stop_when_landed = !run::file_sets_duration(&loaded);
        run::apply_mission_file(&mut loaded, m)?;
        if stop_when_landed {
            run::fly_until_landed(&mut loaded);
        }
    }
    run::warn_if_idle(&loaded);
    if let Some(v) = &c.variant {
        supertwist_cli::campaign::apply_variant(&mut loaded, v)?;
    }
    let log_every = match (c.log_full, c.log_every) {
        (true, _) => 1,
        (false, Some(n)) => usize::try_from(n).context("--log-every is too large")?,
        // 50 Hz by default (`run::DEFAULT_LOG_RATE_HZ`); the ULog gets every step whatever
        // the CSV's rate, and the figures their own copy.
        (false, None) => run::default_log_every(loaded.scenario.sim.dt_s),
    };
    let outcome = run::run(
        &loaded,
        &RunArgs {
            out: c.out,
            log_every,
            force: c.force,
            progress: !c.quiet,
            stop_when_landed,
        },
    )?;
    let r = &outcome.result;
    let line = format!(
        "{name}: {status}; {outcome}; {steps} steps ({t:.1} s simulated) in {wall:.2} s ({sps:.0} steps/s), \
         {total:.2} s with outputs; {rows} log rows; report: {report}",
        name = loaded.scenario.name,
        status = r.status,
        outcome = r.outcome,
        steps = r.steps,
        t = r.end_time_s,
        wall = r.wall_s,
        sps = r.steps_per_s,
        total = outcome.total_wall_s,
        rows = outcome.log_rows,
        report = outcome.out_dir.join("report.html").display(),
    );
    Ok(finish_flight(
        &line,
        r.status.is_completed(),
        r.outcome.mission_incomplete(),
    ))
}

fn cmd_campaign(c: CampaignCmd) -> Result<ExitCode> {
    use supertwist_cli::campaign;
    let outcome = match c.merge {
        Some(CampaignSub::Merge { dirs, out, force }) => {
            campaign::merge(&dirs, out.as_deref(), force)?
        }
        None => {
            let loaded = load_scenario(c.scenario.as_deref())?;
            campaign::run(
                &loaded,
                c.scenario.is_some(),
                &campaign::CampaignArgs {
                    runs: c.runs,
                    seed: c.seed,
                    jobs: c.jobs.map(|j| j as usize),
                    out: c.out,
                    keep_logs: c.keep_logs,
                    shard: c.shard.unwrap_or(supertwist_sim::campaign::Shard::WHOLE),
                    force: c.force,
                    progress: !c.quiet,
                },
            )?
        }
    };
    println!("{}", outcome.line());
    Ok(ExitCode::SUCCESS)
}

fn cmd_link(c: LinkCmd) -> Result<ExitCode> {
    let gcs = parse_gcs_address(&c.gcs).map_err(anyhow::Error::msg)?;
    let mut scenario = match &c.scenario {
        Some(p) => load_scenario(Some(p))?.scenario,
        None => Scenario {
            name: "link".into(),
            ..Scenario::default()
        },
    };
    if let Some(m) = &c.mission {
        scenario
            .set_mission_from_file(m)
            .map_err(anyhow::Error::new)?;
    }
    let outcome = session::run_link(
        &scenario,
        &session::LinkArgs {
            gcs,
            speed: c.speed,
            duration_s: c.duration,
            verbose: c.verbose,
        },
    )?;
    let line = outcome.summary_line(&scenario.name);
    if outcome.result.status.is_completed() {
        println!("{line}");
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!("supertwist: flight did not complete: {line}");
        Ok(ExitCode::from(EXIT_FLIGHT_FAILED))
    }
}

/// Exit code of `check-gains` when conditions (32)/(36) fail on a channel.
const EXIT_GAINS_FAIL: u8 = 4;

fn cmd_check_gains(c: CheckGainsCmd) -> Result<ExitCode> {
    let from_log_scenario = c
        .from_log
        .as_ref()
        .map(|d| d.join("scenario.toml"))
        .filter(|p| p.is_file());
    let path = c.scenario.clone().or(from_log_scenario);
    let loaded = load_scenario(path.as_deref())?;
    let config = loaded.scenario.controller_config();
    let gains = config.gains;
    let source = match &c.from_log {
        Some(dir) => {
            let kind = match c.perturbation {
                PerturbationArg::Residual => Perturbation::Residual,
                PerturbationArg::Paper => Perturbation::Paper,
            };
            let judge = match c.judge {
                JudgeArg::P50 => Percentile::P50,
                JudgeArg::P99 => Percentile::P99,
                JudgeArg::Max => Percentile::Max,
            };
            check_gains::delta_from_log(dir, kind, c.sigma_floor, judge)?
        }
        None => DeltaSource::Given(c.delta.map(|d| d.0).unwrap_or([DEFAULT_DELTA; 6])),
    };
    let rho = c
        .rho
        .map(|r| r.0)
        .unwrap_or_else(|| check_gains::default_rho(&gains, c.boundary_layer));
    let report = check_gains::check(&gains, &source.deltas(), &rho);
    print!(
        "{}",
        check_gains::render(
            &loaded.scenario.name,
            &loaded.origin,
            &gains,
            &source,
            &report
        )
    );
    Ok(if check_gains::all_met(&report) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_GAINS_FAIL)
    })
}

fn cmd_chatter_predict(c: ChatterPredictCmd) -> Result<()> {
    use rayon::prelude::*;
    use supertwist_cli::chatter_predict as cp;
    let loaded = load_scenario(c.scenario.as_deref())?;
    let scenario = &loaded.scenario;
    let rows: Vec<cp::Row> = c
        .omega_n
        .par_iter()
        .map(|&wn| {
            let mut row = cp::predict_row(scenario, wn);
            if c.simulate {
                row.measured = cp::simulate(scenario, wn);
            }
            row
        })
        .collect();
    print!("{}", cp::render(scenario, &rows));
    if let Some(dir) = &c.out {
        let out = supertwist_cli::output::OutDir::prepare(dir, c.force)?;
        out.write("chatter_prediction.csv", cp::csv(&rows).as_bytes())?;
        let (lo, hi) = c
            .omega_n
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
        let curve: Vec<cp::Row> = (0..=120)
            .map(|i| {
                let w = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / 120.0).exp();
                cp::predict_row(scenario, w)
            })
            .collect();
        supertwist_cli::chart::write_svg_and_png(
            &cp::PredictionFigure {
                scenario: &scenario.name,
                curve: &curve,
                rows: &rows,
            },
            &out,
        )?;
        println!(
            "wrote {} (chatter_prediction.csv, chatter_prediction.svg, chatter_prediction.png)",
            dir.display()
        );
    }
    Ok(())
}

fn cmd_scenario(c: ScenarioCmd) -> Result<()> {
    if c.print_default {
        print!("{}", Scenario::default_commented_toml());
    }
    if let Some(path) = &c.resolve {
        let loaded = load_scenario(Some(path))?;
        print!(
            "# {} resolved over its bases\n{}",
            path.display(),
            loaded.scenario.to_toml_string()
        );
    }
    if let Some(path) = c.check {
        let loaded = load_scenario(Some(&path))?;
        let s = &loaded.scenario;
        println!(
            "{}: ok: scenario `{}`, {:.1} s at dt = {} s ({} steps), {} mission items, {} mode \
             requests, {} stick keyframes, {} wind components",
            path.display(),
            s.name,
            s.duration_s(),
            s.sim.dt_s,
            s.steps(),
            s.mission.items.len(),
            s.modes.len(),
            s.pilot.len(),
            s.wind.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn six_values_are_parsed_and_wrong_counts_or_values_are_named() {
        assert_eq!(
            parse_six("1,2,3,4,5,6").unwrap().0,
            [1., 2., 3., 4., 5., 6.]
        );
        assert!(parse_six("1,2,3").unwrap_err().contains("got 3"));
        assert!(parse_six("1,2,x,4,5,6").unwrap_err().contains("`x`"));
        assert!(parse_six("1,2,inf,4,5,6").is_err());
        assert!(parse_six_nonneg("1,2,-3,4,5,6").is_err());
        assert!(parse_six_unit("0,0,0,0,0,1.5").is_err());
        assert!(parse_positive("0").is_err());
    }
}
