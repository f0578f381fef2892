//! The scenario's `[campaign]` section: what varies from run to run, and how.
//!
//! Every distribution is optional (`None`: the value is not varied) and written as an inline
//! table, `{ uniform = [lo, hi] }` or `{ normal = [mean, sd] }` ([`Dist`]).

use serde::{Deserialize, Serialize};

use crate::scenario::error::ScenarioError;
use crate::schedule::ModeName;

/// Largest number of runs of one campaign (a record is a few hundred bytes; a million is a few
/// hundred MB of results).
pub const MAX_RUNS: u64 = 1_000_000;
/// Largest number of random gusts per run.
pub const MAX_GUSTS: u32 = 16;
/// Shortest dwell time of random switching, s.
pub const MIN_DWELL_S: f64 = 0.01;
/// A normal distribution is truncated to mean ± this many standard deviations.
pub const NORMAL_TRUNCATION_SD: f64 = 3.0;

/// The distribution of one sampled number.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    /// `{ uniform = [lo, hi] }`: uniform on [lo, hi] (lo ≤ hi).
    Uniform([f64; 2]),
    /// `{ normal = [mean, sd] }`: Gaussian with this mean and standard deviation (sd ≥ 0),
    /// truncated to mean ± 3 sd (a draw outside is redrawn).
    Normal([f64; 2]),
}

impl Dist {
    /// The interval every draw lies in.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Dist::Uniform([lo, hi]) => (lo, hi),
            Dist::Normal([m, sd]) => (m - NORMAL_TRUNCATION_SD * sd, m + NORMAL_TRUNCATION_SD * sd),
        }
    }

    /// Checks the parameters and that the support lies in [min, max]. `what` says what the
    /// numbers are (for the message).
    pub fn validate(
        &self,
        field: &str,
        min: f64,
        max: f64,
        what: &str,
    ) -> Result<(), ScenarioError> {
        let (name, [a, b]) = match *self {
            Dist::Uniform(p) => ("uniform", p),
            Dist::Normal(p) => ("normal", p),
        };
        if !(a.is_finite() && b.is_finite()) {
            return Err(ScenarioError::value(
                format!("{field}.{name}"),
                "distribution parameters must be finite",
                format!("[{a}, {b}]"),
                "two finite numbers",
            ));
        }
        match self {
            Dist::Uniform(_) if a > b => {
                return Err(ScenarioError::value(
                    format!("{field}.uniform"),
                    "uniform bounds out of order",
                    format!("[{a}, {b}]"),
                    "[lo, hi] with lo ≤ hi",
                ))
            }
            Dist::Normal(_) if b < 0.0 => {
                return Err(ScenarioError::value(
                    format!("{field}.normal"),
                    "negative standard deviation",
                    format!("[{a}, {b}]"),
                    "[mean, sd] with sd ≥ 0",
                ))
            }
            _ => {}
        }
        let (lo, hi) = self.support();
        if lo < min || hi > max {
            return Err(ScenarioError::value(
                format!("{field}.{name}"),
                "distribution reaches values out of range",
                format!("[{a}, {b}] (draws in [{lo}, {hi}])"),
                format!("draws within [{min}, {max}] ({what})"),
            ));
        }
        Ok(())
    }
}

fn check_opt(
    d: &Option<Dist>,
    field: &str,
    min: f64,
    max: f64,
    what: &str,
) -> Result<(), ScenarioError> {
    match d {
        Some(d) => d.validate(field, min, max, what),
        None => Ok(()),
    }
}

/// `[campaign]`: a Monte-Carlo campaign over variants of the scenario (`supertwist campaign`).
/// Defaults: nothing varies.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignSection {
    /// Number of runs when `--runs` is not given, in [1, 1 000 000]. Default 100.
    pub runs: u64,
    /// Campaign seed S when `--seed` is not given. Default 0.
    pub seed: u64,
    /// Spacing of the time grid of the trajectory envelope, s (rounded to a multiple of
    /// `sim.dt_s`), in [dt, 10]. Default 0.1.
    pub envelope_dt_s: f64,
    /// A run succeeds when it completes and, if this is set, its largest position error
    /// `max_error_m` stays at or below this, m. Default: not set (completed is success).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub success_max_error_m: Option<f64>,
    /// Number of worst runs listed (with their replay command) in `campaign.json`, in
    /// [0, 1000]. Default 10.
    pub worst_runs: usize,
    /// `[campaign.plant]`: the plant's true parameters vary; the controller keeps its nominal.
    pub plant: PlantSpread,
    /// `[campaign.wind]`: random wind added to the scenario's.
    pub wind: WindSpread,
    /// `[campaign.sensors]`: random sensor errors (replacing the `[sensors]` values).
    pub sensors: SensorSpread,
    /// `[campaign.initial]`: initial-condition offsets.
    pub initial: InitialSpread,
    /// `[campaign.switching]`: random switching signal ρ(t).
    pub switching: SwitchingSpec,
}

impl Default for CampaignSection {
    fn default() -> Self {
        Self {
            runs: 100,
            seed: 0,
            envelope_dt_s: 0.1,
            success_max_error_m: None,
            worst_runs: 10,
            plant: PlantSpread::default(),
            wind: WindSpread::default(),
            sensors: SensorSpread::default(),
            initial: InitialSpread::default(),
            switching: SwitchingSpec::default(),
        }
    }
}

/// `[campaign.plant]`: relative errors of the plant's true parameters: a draw u scales the
/// scenario's `[vehicle]` value by (1 + u); `{ uniform = [-0.2, 0.2] }` is ±20 %. Draws must
/// stay in (−1, 10]. The controller's `[controller.nominal]` is not touched (model error).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantSpread {
    /// Mass m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<Dist>,
    /// Inertias I_x, I_y, I_z (one draw each; I_z is then clamped to I_x + I_y, the rigid-body
    /// triangle inequality, which the flat default vehicle meets with equality).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Dist>,
    /// Thrust factor b.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust_coeff: Option<Dist>,
    /// Reaction-torque factor c.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_coeff: Option<Dist>,
    /// Translational drag C_x, C_y, C_z and rotational drag C_p, C_q, C_r (one draw each).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drag: Option<Dist>,
    /// Motor natural frequency ω_n.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_freq: Option<Dist>,
    /// Motor damping ratio ζ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_damping: Option<Dist>,
}

/// `[campaign.wind]`: wind components added to the scenario's `[[wind]]`. Directions are
/// uniform over the horizon (the direction the air moves toward, degrees ENU).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindSpread {
    /// Speed of a constant horizontal wind, m/s (draws in [0, 50]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub constant_speed_mps: Option<Dist>,
    /// Peak speed of each random horizontal "1 − cos" gust, m/s (draws in [0, 50]); no gust
    /// when not set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gust_speed_mps: Option<Dist>,
    /// Number of gusts per run, in [0, 16], each starting uniformly in [0, duration − length].
    /// Default 1.
    pub gusts: u32,
    /// Length of each gust, uniform in [min, max], s, within [0.01, 1000]. Default [1, 4].
    pub gust_duration_s: [f64; 2],
    /// Dryden turbulence intensity: a draw k gives σ = k · [1.46, 1.46, 0.77] m/s (MIL-F-8785C
    /// light turbulence at 10 m), with the default scale lengths and a seed from the run's;
    /// draws in [0, 10]. No turbulence when not set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dryden_intensity: Option<Dist>,
}

impl Default for WindSpread {
    fn default() -> Self {
        Self {
            constant_speed_mps: None,
            gust_speed_mps: None,
            gusts: 1,
            gust_duration_s: [1.0, 4.0],
            dryden_intensity: None,
        }
    }
}

/// `[campaign.sensors]`: each draw replaces the matching `[sensors]` value of the run.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpread {
    /// `sensors.gps.rate_hz`, Hz (draws in [0.1, 1000]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gps_rate_hz: Option<Dist>,
    /// `sensors.gps.noise_m`, m (draws in [0, 100]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gps_noise_m: Option<Dist>,
    /// `sensors.gps.velocity_noise_mps`, m/s (draws in [0, 100]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gps_velocity_noise_mps: Option<Dist>,
    /// `sensors.gps.latency_s`, s (draws in [0, 2]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gps_latency_s: Option<Dist>,
    /// `sensors.gps.dropout_rate_per_s`, 1/s (draws in [0, 10]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gps_dropout_rate_per_s: Option<Dist>,
    /// `sensors.baro.noise_m`, m (draws in [0, 100]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baro_noise_m: Option<Dist>,
    /// `sensors.baro.bias_m`, m (draws in [−100, 100]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baro_bias_m: Option<Dist>,
    /// `sensors.baro.climb_rate_noise_mps`, m/s (draws in [0, 100]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baro_climb_rate_noise_mps: Option<Dist>,
    /// `sensors.imu.euler_noise_rad`, one draw for all three angles, rad (draws in [0, 1]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub euler_noise_rad: Option<Dist>,
    /// `sensors.imu.euler_bias_rad`, one draw per angle, rad (draws in [−0.5, 0.5]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub euler_bias_rad: Option<Dist>,
    /// `sensors.imu.rate_noise_rads`, one draw for all three rates, rad/s (draws in [0, 10]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_noise_rads: Option<Dist>,
}

/// `[campaign.initial]`: offsets added to `[sim]`'s initial state.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialSpread {
    /// Offset of x and of y (one draw each), m (draws in [−1000, 1000]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizontal_m: Option<Dist>,
    /// Offset of z, m (draws in [−1000, 1000]); the height is clamped at 0 (landed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height_m: Option<Dist>,
    /// Offset of the initial heading, degrees (draws in [−360, 360]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<Dist>,
}

/// `[campaign.switching]`: a random switching signal ρ(t). From `start_s` to `end_s`, a mode
/// drawn uniformly from `modes` (never the one just requested, when there are two or more) is
/// requested, held for a dwell time drawn uniformly from `dwell_s`, and so on. The scenario's own
/// `[[modes]]` requests in [`start_s`, `end_s`) are replaced; earlier ones are kept, and so are
/// those at or after a given `end_s` (e.g. an autonomous request that finishes the mission after
/// the random stretch). The controller may still refuse or degrade a request (a missing
/// requirement), as always.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchingSpec {
    /// Random switching on. Default false.
    pub enabled: bool,
    /// The modes drawn from (at least one). Default ["altitude", "gps_fixed", "autonomous"]:
    /// the closed-loop modes; manual with centred sticks does not hold the altitude (see the
    /// crate's README on Theorem 3).
    pub modes: Vec<ModeName>,
    /// Dwell time of each request, uniform in [min, max], s. Default [0.2, 5] (issue 5).
    pub dwell_s: [f64; 2],
    /// First random request, s (≥ 0). Default 0.
    pub start_s: f64,
    /// No random request at or after this, s; the scenario's own requests from here on are
    /// kept. Default: the end of the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
}

impl Default for SwitchingSpec {
    fn default() -> Self {
        Self {
            enabled: false,
            modes: vec![ModeName::Altitude, ModeName::GpsFixed, ModeName::Autonomous],
            dwell_s: [0.2, 5.0],
            start_s: 0.0,
            end_s: None,
        }
    }
}

fn range_err(field: &str, got: impl std::fmt::Display, expected: &str) -> ScenarioError {
    ScenarioError::value(field, "value out of range", got, expected)
}

impl CampaignSection {
    /// Whether any value varies (a campaign without variation runs N identical flights).
    pub fn varies_anything(&self) -> bool {
        let p = &self.plant;
        let w = &self.wind;
        let s = &self.sensors;
        let i = &self.initial;
        [
            p.mass,
            p.inertia,
            p.thrust_coeff,
            p.torque_coeff,
            p.drag,
            p.motor_freq,
            p.motor_damping,
            w.constant_speed_mps,
            w.gust_speed_mps,
            w.dryden_intensity,
            s.gps_rate_hz,
            s.gps_noise_m,
            s.gps_velocity_noise_mps,
            s.gps_latency_s,
            s.gps_dropout_rate_per_s,
            s.baro_noise_m,
            s.baro_bias_m,
            s.baro_climb_rate_noise_mps,
            s.euler_noise_rad,
            s.euler_bias_rad,
            s.rate_noise_rads,
            i.horizontal_m,
            i.height_m,
            i.yaw_deg,
        ]
        .iter()
        .any(Option::is_some)
            || self.switching.enabled
    }

    /// Checks every value; errors name the field (`campaign.plant.mass.uniform`, …).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(1..=MAX_RUNS).contains(&self.runs) {
            return Err(range_err(
                "campaign.runs",
                self.runs,
                &format!("an integer in [1, {MAX_RUNS}]"),
            ));
        }
        let e = self.envelope_dt_s;
        if !(e.is_finite() && e > 0.0 && e <= 10.0) {
            return Err(range_err(
                "campaign.envelope_dt_s",
                e,
                "a grid spacing in (0, 10] s",
            ));
        }
        if let Some(m) = self.success_max_error_m {
            if !(m.is_finite() && m > 0.0) {
                return Err(range_err(
                    "campaign.success_max_error_m",
                    m,
                    "a finite number > 0 m",
                ));
            }
        }
        if self.worst_runs > 1000 {
            return Err(range_err(
                "campaign.worst_runs",
                self.worst_runs,
                "an integer in [0, 1000]",
            ));
        }
        let rel = "a relative error u of the factor 1 + u, in (−1, 10]";
        let p = &self.plant;
        for (name, d) in [
            ("mass", &p.mass),
            ("inertia", &p.inertia),
            ("thrust_coeff", &p.thrust_coeff),
            ("torque_coeff", &p.torque_coeff),
            ("drag", &p.drag),
            ("motor_freq", &p.motor_freq),
            ("motor_damping", &p.motor_damping),
        ] {
            // Strictly above −1: a factor of 0 is no vehicle.
            check_opt(d, &format!("campaign.plant.{name}"), -0.99, 10.0, rel)?;
        }
        let w = &self.wind;
        check_opt(
            &w.constant_speed_mps,
            "campaign.wind.constant_speed_mps",
            0.0,
            50.0,
            "m/s",
        )?;
        check_opt(
            &w.gust_speed_mps,
            "campaign.wind.gust_speed_mps",
            0.0,
            50.0,
            "m/s",
        )?;
        if w.gusts > MAX_GUSTS {
            return Err(range_err(
                "campaign.wind.gusts",
                w.gusts,
                &format!("an integer in [0, {MAX_GUSTS}]"),
            ));
        }
        Dist::Uniform(w.gust_duration_s).validate(
            "campaign.wind.gust_duration_s",
            0.01,
            1000.0,
            "s",
        )?;
        check_opt(
            &w.dryden_intensity,
            "campaign.wind.dryden_intensity",
            0.0,
            10.0,
            "a factor on the MIL-F-8785C light intensities",
        )?;
        let s = &self.sensors;
        let f = "campaign.sensors";
        for (name, d, lo, hi, unit) in [
            ("gps_rate_hz", &s.gps_rate_hz, 0.1, 1000.0, "Hz"),
            ("gps_noise_m", &s.gps_noise_m, 0.0, 100.0, "m"),
            (
                "gps_velocity_noise_mps",
                &s.gps_velocity_noise_mps,
                0.0,
                100.0,
                "m/s",
            ),
            ("gps_latency_s", &s.gps_latency_s, 0.0, 2.0, "s"),
            (
                "gps_dropout_rate_per_s",
                &s.gps_dropout_rate_per_s,
                0.0,
                10.0,
                "1/s",
            ),
            ("baro_noise_m", &s.baro_noise_m, 0.0, 100.0, "m"),
            ("baro_bias_m", &s.baro_bias_m, -100.0, 100.0, "m"),
            (
                "baro_climb_rate_noise_mps",
                &s.baro_climb_rate_noise_mps,
                0.0,
                100.0,
                "m/s",
            ),
            ("euler_noise_rad", &s.euler_noise_rad, 0.0, 1.0, "rad"),
            ("euler_bias_rad", &s.euler_bias_rad, -0.5, 0.5, "rad"),
            ("rate_noise_rads", &s.rate_noise_rads, 0.0, 10.0, "rad/s"),
        ] {
            check_opt(d, &format!("{f}.{name}"), lo, hi, unit)?;
        }
        let i = &self.initial;
        check_opt(
            &i.horizontal_m,
            "campaign.initial.horizontal_m",
            -1000.0,
            1000.0,
            "m",
        )?;
        check_opt(
            &i.height_m,
            "campaign.initial.height_m",
            -1000.0,
            1000.0,
            "m",
        )?;
        check_opt(&i.yaw_deg, "campaign.initial.yaw_deg", -360.0, 360.0, "°")?;
        let sw = &self.switching;
        if sw.modes.is_empty() || sw.modes.len() > 4 {
            return Err(ScenarioError::value(
                "campaign.switching.modes",
                "random switching needs modes to draw from",
                sw.modes.len(),
                "1 to 4 of \"manual\", \"altitude\", \"gps_fixed\", \"autonomous\"",
            ));
        }
        let [lo, hi] = sw.dwell_s;
        if !(lo.is_finite() && lo >= MIN_DWELL_S) {
            return Err(range_err(
                "campaign.switching.dwell_s[0]",
                lo,
                &format!("a dwell time ≥ {MIN_DWELL_S} s"),
            ));
        }
        if !(hi.is_finite() && hi >= lo) {
            return Err(range_err(
                "campaign.switching.dwell_s[1]",
                hi,
                &format!("a finite dwell time ≥ the minimum {lo} s"),
            ));
        }
        if !(sw.start_s.is_finite() && sw.start_s >= 0.0) {
            return Err(range_err(
                "campaign.switching.start_s",
                sw.start_s,
                "a finite time ≥ 0 s",
            ));
        }
        if let Some(end) = sw.end_s {
            if !(end.is_finite() && end >= sw.start_s) {
                return Err(range_err(
                    "campaign.switching.end_s",
                    end,
                    &format!("a finite time ≥ start_s = {} s", sw.start_s),
                ));
            }
        }
        Ok(())
    }
}
