//! `supertwist check-gains`: the gain conditions (32) and (36) per channel, with margins.
//!
//! The conditions themselves are `supertwist_control::gain_conditions` (Theorem 1, eq. 32, and
//! Theorem 2, eq. 36, both in terms of the bound δ_i of Assumption 1); this module only gathers
//! the inputs and prints the table:
//! - the gains λ_i, α_i (and ε_i) are the scenario's `[controller.gains]`;
//! - δ_i is given (`--delta`), or estimated from a logged flight (`--from-log`, see
//!   [`crate::perturbation`]), or [`DEFAULT_DELTA`];
//! - ϱ_i (Assumption 3) is given (`--rho`), or, for the sigmoid channels x, y, z (eq. 21, 27),
//!   `sigmoid_rho(ε_i, σ_min)` = 1 − tanh(ε_i σ_min) outside the boundary layer |σ| < σ_min
//!   (`--boundary-layer`, default [`DEFAULT_BOUNDARY_LAYER`]), and 0 for the sign channels φ, θ,
//!   ψ (eq. 17), for which (36) is (32).
//!
//! Besides the margins, the table gives δ_max: the largest δ_i for which each theorem's
//! conditions still hold with the channel's gains (found by bisection on the theorem's own
//! check, which is monotone in δ).

use crate::perturbation::{
    estimate_delta, ChannelEstimate, Percentile, Perturbation, CHANNELS, GROUND_MARGIN_S,
};
use anyhow::{bail, Context, Result};
use std::fmt::Write;
use std::path::Path;
use supertwist_control::gain_conditions::{self, GainMargin};
use supertwist_control::{Gains, NominalParams};
use supertwist_sim::LogRow;

/// Default δ_i when none is given and no log is read: 0.1 for every channel (in λ's units). A
/// documented choice, a small perturbation to show the margins; `δ_max` in the table is the
/// informative number.
pub const DEFAULT_DELTA: f64 = 0.1;

/// Default boundary layer σ_min for ϱ of the sigmoid channels: 0.2 (m/s), the band in which
/// tanh(5σ) is more than 25 % away from sign (the controller's default ε = 5, see `Gains`).
pub const DEFAULT_BOUNDARY_LAYER: f64 = 0.2;

/// Where the δ_i come from.
#[derive(Clone, Debug)]
pub enum DeltaSource {
    /// Given on the command line (or the default).
    Given([f64; 6]),
    /// Estimated from a log.
    Estimated {
        /// The log file read.
        log: String,
        /// Rows read.
        rows: usize,
        /// The |σ| floor used.
        sigma_floor: f64,
        /// Which perturbation was bounded.
        kind: Perturbation,
        /// Which statistic of the ratio is δ_i.
        judge: Percentile,
        /// Per channel (boxed: the variant would otherwise dwarf `Given`).
        estimates: Box<[ChannelEstimate; 6]>,
    },
}

impl DeltaSource {
    /// δ_i per channel (0 for a channel with no usable sample).
    pub fn deltas(&self) -> [f64; 6] {
        match self {
            DeltaSource::Given(d) => *d,
            DeltaSource::Estimated {
                estimates, judge, ..
            } => core::array::from_fn(|i| judge.of(&estimates[i]).unwrap_or(0.0)),
        }
    }
}

/// Reads a `log.csv` written by `supertwist run` back into rows. Errors name the file and line.
pub fn read_log(path: &Path) -> Result<Vec<LogRow>> {
    use std::io::BufRead;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = match lines.next() {
        Some(h) => h.with_context(|| format!("cannot read {}", path.display()))?,
        None => bail!(
            "{}: the file is empty (expected a CSV header)",
            path.display()
        ),
    };
    if header.trim_end() != LogRow::CSV_HEADER {
        bail!(
            "{}:1: unexpected header (expected the header of a supertwist log: {})",
            path.display(),
            LogRow::CSV_HEADER
        );
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        let row = LogRow::parse_csv_line(&line)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", path.display(), k + 2))?;
        rows.push(row);
    }
    Ok(rows)
}

/// Estimates δ from `dir/log.csv`, for the controller's `nominal` parameters and `gains`; δ_i
/// is the `judge` statistic of the ratio.
pub fn delta_from_log(
    dir: &Path,
    nominal: &NominalParams,
    gains: &Gains,
    kind: Perturbation,
    sigma_floor: f64,
    judge: Percentile,
) -> Result<DeltaSource> {
    let log = dir.join("log.csv");
    let rows = read_log(&log)?;
    Ok(DeltaSource::Estimated {
        log: log.display().to_string(),
        rows: rows.len(),
        sigma_floor,
        kind,
        judge,
        estimates: Box::new(estimate_delta(&rows, nominal, gains, kind, sigma_floor)),
    })
}

/// ϱ_i of Assumption 3 (see the module documentation).
pub fn default_rho(gains: &Gains, boundary_layer: f64) -> [f64; 6] {
    core::array::from_fn(|i| {
        if i < 3 {
            gain_conditions::sigmoid_rho(gains.epsilon[i], boundary_layer)
        } else {
            0.0
        }
    })
}

/// Largest δ for which `met(δ)` holds, by bisection on [0, λ/2] (both theorems need λ > 2δ).
/// `None` when even δ = 0 fails.
fn delta_max(lambda: f64, met: impl Fn(f64) -> bool) -> Option<f64> {
    if !met(0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, (lambda / 2.0).max(0.0));
    if met(hi) {
        return Some(hi);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if met(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// What a failed condition means, printed under every table.
pub const MEANING: &str = "What the verdict means: (32) and (36) are the sufficient conditions of \
Theorems 1 and 2 for σ_i to reach 0 in finite time, and for the closed loop to stay stable under \
any mode switching (Theorem 3), when the perturbation obeys |f̄_i| ≤ δ_i |σ_i|^½ (Assumption 1). \
A channel that fails them is not predicted to be unstable: the theorems then guarantee nothing \
for it, and the flight itself (tracking errors, chattering) is the evidence. A δ_i estimated from \
a log bounds everything the STA sees in simulation, including what the theorems' continuous-time \
model leaves out: the motors' lag, the discrete-time update and sensor noise.";

/// True when conditions (36), and so (32), hold on every channel: exit code 0 of
/// `check-gains`, else 4.
pub fn all_met(report: &GainReport) -> bool {
    gain_conditions::all_met(&report.theorem1) && gain_conditions::all_met(&report.theorem2)
}

/// The results of one check.
#[derive(Clone, Debug)]
pub struct GainReport {
    /// δ used per channel.
    pub delta: [f64; 6],
    /// ϱ used per channel.
    pub rho: [f64; 6],
    /// Theorem 1, eq. (32).
    pub theorem1: [GainMargin; 6],
    /// Theorem 2, eq. (36).
    pub theorem2: [GainMargin; 6],
    /// Largest δ meeting (32), per channel.
    pub delta_max_32: [Option<f64>; 6],
    /// Largest δ meeting (36), per channel.
    pub delta_max_36: [Option<f64>; 6],
}

/// Checks `gains` against δ and ϱ.
pub fn check(gains: &Gains, delta: &[f64; 6], rho: &[f64; 6]) -> GainReport {
    GainReport {
        delta: *delta,
        rho: *rho,
        theorem1: gain_conditions::check_theorem1(gains, delta),
        theorem2: gain_conditions::check_theorem2(gains, delta, rho),
        delta_max_32: core::array::from_fn(|i| {
            delta_max(gains.lambda[i], |d| {
                gain_conditions::theorem1(gains.lambda[i], gains.alpha[i], d).met
            })
        }),
        delta_max_36: core::array::from_fn(|i| {
            delta_max(gains.lambda[i], |d| {
                gain_conditions::theorem2(gains.lambda[i], gains.alpha[i], d, rho[i]).met
            })
        }),
    }
}

fn num(x: f64) -> String {
    if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if x.is_nan() {
        "nan".to_string()
    } else if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

/// A margin, or `n/a` for the α margin when λ ≤ 2δ (the α bound of (32)/(36) is then
/// undefined: the λ condition already fails).
fn margin(x: f64) -> String {
    if x == f64::NEG_INFINITY {
        "n/a".to_string()
    } else {
        num(x)
    }
}

fn yes(met: bool) -> &'static str {
    if met {
        "yes"
    } else {
        "NO"
    }
}

/// The printed table and verdict.
pub fn render(
    scenario_name: &str,
    origin: &str,
    gains: &Gains,
    source: &DeltaSource,
    report: &GainReport,
) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Gain conditions for scenario `{scenario_name}` ({origin})"
    );
    match source {
        DeltaSource::Given(_) => {
            let _ = writeln!(
                o,
                "δ_i: perturbation bounds of Assumption 1, |f̄_i| ≤ δ_i |σ_i|^½, as given."
            );
        }
        DeltaSource::Estimated {
            log,
            rows,
            sigma_floor,
            kind,
            judge,
            ..
        } => {
            let what = match kind {
                Perturbation::Residual => {
                    "f̄_i − f̂_i = σ̇_i + V_i − f̂_i, the perturbation left to the STA once the \
                     controller's feed-forward f̂_i is applied (--perturbation residual)"
                }
                Perturbation::Paper => "the paper's f̄_i = σ̇_i + V_i (--perturbation paper)",
            };
            let _ = writeln!(
                o,
                "δ_i estimated from {log} ({rows} rows) as the {} of |f̄_i| / |σ_i|^½ \
                 (--judge), bounding {what}; samples with |σ_i| < {} skipped, and those within \
                 {GROUND_MARGIN_S} s of a ground contact (touchdown, take-off, on the ground).",
                judge.name(),
                num(*sigma_floor)
            );
        }
    }
    let _ = writeln!(
        o,
        "(32) Theorem 1: λ > 2δ and α > λ(5δλ + 4δ²)/(2(λ − 2δ)).  \
         (36) Theorem 2: λ > 2δ/(1 − ϱ) and the same α condition."
    );
    let _ = writeln!(
        o,
        "Margins are gain − bound (> 0 when met; n/a: the α bound is undefined while \
         λ ≤ 2δ). δ_max: largest δ the gains tolerate.\n"
    );
    let _ = writeln!(
        o,
        "{:<8} {:>7} {:>7} {:>10} {:>7} | {:>10} {:>10} {:>4} | {:>10} {:>10} {:>4} | {:>10} {:>10}",
        "channel",
        "λ",
        "α",
        "δ",
        "ϱ",
        "(32) λ-m",
        "(32) α-m",
        "met",
        "(36) λ-m",
        "(36) α-m",
        "met",
        "δ_max(32)",
        "δ_max(36)"
    );
    for (i, channel) in CHANNELS.iter().enumerate() {
        let (t1, t2) = (&report.theorem1[i], &report.theorem2[i]);
        let dm = |d: Option<f64>| d.map(num).unwrap_or_else(|| "none".into());
        let _ = writeln!(
            o,
            "{:<8} {:>7} {:>7} {:>10} {:>7} | {:>10} {:>10} {:>4} | {:>10} {:>10} {:>4} | {:>10} {:>10}",
            channel,
            num(gains.lambda[i]),
            num(gains.alpha[i]),
            num(report.delta[i]),
            num(report.rho[i]),
            margin(t1.lambda_margin),
            margin(t1.alpha_margin),
            yes(t1.met),
            margin(t2.lambda_margin),
            margin(t2.alpha_margin),
            yes(t2.met),
            dm(report.delta_max_32[i]),
            dm(report.delta_max_36[i]),
        );
    }
    if let DeltaSource::Estimated { estimates, .. } = source {
        let _ = writeln!(
            o,
            "\nThe estimate per channel: the ratio |f̄_i| / |σ_i|^½ over the samples used \
             (units of δ_i), the time of its maximum and the largest |f̄_i| (m/s² for x, y, z; \
             rad/s² for φ, θ, ψ); samples skipped below the |σ| floor, near the ground, and \
             excluded (inactive channel, mode switch, motors off, ends)."
        );
        let _ = writeln!(
            o,
            "{:<8} {:>10} {:>10} {:>10} {:>9} {:>10} | {:>7} {:>7} {:>7} {:>7}",
            "channel",
            "δ p50",
            "δ p99",
            "δ max",
            "t max s",
            "max |f̄|",
            "used",
            "floor",
            "ground",
            "excl."
        );
        for (i, e) in estimates.iter().enumerate() {
            let opt = |d: Option<f64>| d.map(num).unwrap_or_else(|| "none".into());
            let _ = writeln!(
                o,
                "{:<8} {:>10} {:>10} {:>10} {:>9} {:>10} | {:>7} {:>7} {:>7} {:>7}",
                CHANNELS[i],
                opt(e.delta_p50),
                opt(e.delta_p99),
                opt(e.delta),
                e.t_at_max_s
                    .map(|t| format!("{t:.3}"))
                    .unwrap_or_else(|| "-".into()),
                num(e.max_abs_fbar),
                e.samples_used,
                e.samples_below_floor,
                e.samples_near_ground,
                e.samples_excluded
            );
        }
        if estimates.iter().any(|e| e.delta.is_none()) {
            let _ = writeln!(o, "(none: no usable sample; δ taken as 0)");
        }
    }
    let all32 = gain_conditions::all_met(&report.theorem1);
    let all36 = gain_conditions::all_met(&report.theorem2);
    let which = match source {
        DeltaSource::Given(_) => "for these bounds".to_string(),
        DeltaSource::Estimated { .. } => "on this flight".to_string(),
    };
    let count = |m: &[GainMargin; 6]| m.iter().filter(|m| m.met).count();
    let verdict = |all: bool, m: &[GainMargin; 6]| {
        if all {
            "met on all 6 channels".to_string()
        } else {
            format!("NOT met (met on {} of 6 channels)", count(m))
        }
    };
    let _ = writeln!(
        o,
        "\nVerdict {which}: conditions (32) {}; conditions (36) {}{}.",
        verdict(all32, &report.theorem1),
        verdict(all36, &report.theorem2),
        if all36 {
            " (Theorem 3: stable whatever the switching signal ρ(t))"
        } else {
            ""
        }
    );
    if !all36 {
        let failing: Vec<&str> = (0..6)
            .filter(|&i| !report.theorem2[i].met)
            .map(|i| CHANNELS[i])
            .collect();
        let _ = writeln!(o, "Channels failing (36): {}.", failing.join(", "));
    }
    let _ = writeln!(o, "\n{MEANING}");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_six_channels_and_a_verdict() {
        let gains = Gains::default();
        let rho = default_rho(&gains, DEFAULT_BOUNDARY_LAYER);
        let d = [DEFAULT_DELTA; 6];
        let r = check(&gains, &d, &rho);
        let text = render("s", "built-in", &gains, &DeltaSource::Given(d), &r);
        for c in CHANNELS {
            assert!(text.contains(c), "{c} missing:\n{text}");
        }
        assert!(text.contains("Verdict for these bounds"));
    }

    #[test]
    fn delta_max_is_the_edge_of_the_theorems_own_check() {
        let gains = Gains::default();
        let rho = [0.0; 6];
        let r = check(&gains, &[0.0; 6], &rho);
        for i in 0..6 {
            let d = r.delta_max_32[i].unwrap();
            let (l, a) = (gains.lambda[i], gains.alpha[i]);
            assert!(gain_conditions::theorem1(l, a, d * 0.999).met);
            assert!(!gain_conditions::theorem1(l, a, d * 1.001 + 1e-12).met);
            // With ϱ = 0, (36) is (32).
            assert!((r.delta_max_36[i].unwrap() - d).abs() <= 1e-9 * (1.0 + d));
        }
    }

    #[test]
    fn sign_channels_have_rho_zero_and_sigmoid_channels_follow_epsilon() {
        let gains = Gains::default();
        let rho = default_rho(&gains, 0.2);
        assert_eq!(rho[3..], [0.0; 3]);
        for (r, eps) in rho.iter().zip(gains.epsilon).take(3) {
            let expected = 1.0 - (eps * 0.2).tanh();
            assert!((r - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn a_large_delta_fails_and_says_which_channels() {
        let gains = Gains::default();
        let d = [100.0; 6];
        let r = check(&gains, &d, &[0.0; 6]);
        let text = render("s", "o", &gains, &DeltaSource::Given(d), &r);
        assert!(text.contains("NOT met"));
        assert!(text.contains("Channels failing (36): x, y, z, roll φ, pitch θ, yaw ψ."));
    }
}
