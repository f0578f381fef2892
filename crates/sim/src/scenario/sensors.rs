//! `[sensors]`: the schema of the sensor models of the controller's estimate, their defaults
//! and their checks. What each model does at run time is documented with the suite that makes
//! them real, [`crate::sensors::SensorSuite`].

use serde::{Deserialize, Serialize};

use super::error::{at_most, ScenarioError};

/// Largest sensor rate, Hz (above it the rate is the controller's anyway).
pub const MAX_SENSOR_RATE_HZ: f64 = 1000.0;
/// Largest GPS latency, s.
pub const MAX_GPS_LATENCY_S: f64 = 2.0;
/// Largest number of scheduled GPS dropout windows.
pub const MAX_DROPOUTS: usize = 1000;
/// Largest mean rate of random GPS dropouts, 1/s.
pub const MAX_DROPOUT_RATE_PER_S: f64 = 10.0;
/// Shortest random dropout, s (a shorter one is lost between two fixes).
pub const MIN_DROPOUT_DURATION_S: f64 = 1e-3;

/// `[sensors]`: what the controller's estimate is made of. Every default is a perfect sensor
/// (the paper's simulation).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorsSection {
    /// `[sensors.gps]`: horizontal position and velocity.
    pub gps: GpsSection,
    /// `[sensors.baro]`: altitude and climb rate.
    pub baro: BaroSection,
    /// `[sensors.imu]`: attitude and attitude rates.
    pub imu: ImuSection,
}

/// `[sensors.gps]`: the GPS receiver (horizontal position and velocity).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct GpsSection {
    /// Fix rate, Hz, in [0, 1000]; 0 = a fix at every controller update. Default 0 (perfect;
    /// a real receiver gives 5–10 Hz).
    pub rate_hz: f64,
    /// Standard deviation of the noise on each horizontal position coordinate of a fix, m.
    /// Default 0.
    pub noise_m: f64,
    /// Standard deviation of the noise on each horizontal velocity component, m/s (per update,
    /// or per fix with `velocity_from_fix`). Default 0.
    pub velocity_noise_mps: f64,
    /// The horizontal velocity comes with each fix (held and delayed like the position) instead
    /// of from the navigation filter at every update. Default false.
    pub velocity_from_fix: bool,
    /// Delay from the measurement of a fix to its delivery, s, in [0, 2]. Default 0.
    pub latency_s: f64,
    /// Scheduled dropouts, `[start_s, end_s]` windows (sorted, end > start): fixes measured
    /// inside are lost. Default: none.
    pub dropouts_s: Vec<[f64; 2]>,
    /// Mean number of random dropouts per second (Poisson onsets), 1/s, in [0, 10]. Default 0.
    pub dropout_rate_per_s: f64,
    /// Duration of a random dropout, uniform in `[min, max]`, s. Default [1, 5] (a documented
    /// choice: an urban-canyon or canopy outage).
    pub dropout_duration_s: [f64; 2],
}

impl Default for GpsSection {
    fn default() -> Self {
        Self {
            rate_hz: 0.0,
            noise_m: 0.0,
            velocity_noise_mps: 0.0,
            velocity_from_fix: false,
            latency_s: 0.0,
            dropouts_s: Vec::new(),
            dropout_rate_per_s: 0.0,
            dropout_duration_s: [1.0, 5.0],
        }
    }
}

/// `[sensors.baro]`: the barometric altimeter (altitude and climb rate).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaroSection {
    /// Sample rate, Hz, in [0, 1000]; 0 = every controller update. Default 0.
    pub rate_hz: f64,
    /// Standard deviation of the altitude noise, m. Default 0.
    pub noise_m: f64,
    /// Constant altitude bias (reads this much high), m, |bias| ≤ 100. Default 0.
    pub bias_m: f64,
    /// Standard deviation of the climb-rate noise, m/s. Default 0.
    pub climb_rate_noise_mps: f64,
}

/// `[sensors.imu]`: the attitude estimate (Euler angles and their rates).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuSection {
    /// Standard deviation of the noise on φ, θ, ψ, rad. Default [0, 0, 0].
    pub euler_noise_rad: [f64; 3],
    /// Constant bias on φ, θ, ψ, rad, each within ±0.5. Default [0, 0, 0].
    pub euler_bias_rad: [f64; 3],
    /// Standard deviation of the noise on φ̇, θ̇, ψ̇, rad/s. Default [0, 0, 0].
    pub rate_noise_rads: [f64; 3],
}

fn bad(field: String, got: impl std::fmt::Display, expected: &str) -> ScenarioError {
    ScenarioError::value(field, "value out of range", got, expected)
}

fn sigma(field: &str, v: f64, unit: &str, max: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && (0.0..=max).contains(&v) {
        Ok(())
    } else {
        Err(bad(
            field.into(),
            v,
            &format!("a standard deviation in [0, {max}] {unit}"),
        ))
    }
}

fn rate(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && (0.0..=MAX_SENSOR_RATE_HZ).contains(&v) {
        Ok(())
    } else {
        Err(bad(
            field.into(),
            v,
            &format!("a rate in [0, {MAX_SENSOR_RATE_HZ}] Hz (0: every controller update)"),
        ))
    }
}

impl SensorsSection {
    /// Every sensor is perfect: the suite is [`TrueState`](crate::sensors::TrueState).
    pub fn is_perfect(&self) -> bool {
        let g = &self.gps;
        g.noise_m == 0.0
            && g.velocity_noise_mps == 0.0
            && !g.velocity_from_fix
            && g.latency_s == 0.0
            && g.rate_hz == 0.0
            && g.dropouts_s.is_empty()
            && g.dropout_rate_per_s == 0.0
            && self.baro == BaroSection::default()
            && self.imu == ImuSection::default()
    }

    /// Checks every value; errors name the field (`sensors.gps.latency_s`, …).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let g = &self.gps;
        rate("sensors.gps.rate_hz", g.rate_hz)?;
        sigma("sensors.gps.noise_m", g.noise_m, "m", 100.0)?;
        sigma(
            "sensors.gps.velocity_noise_mps",
            g.velocity_noise_mps,
            "m/s",
            100.0,
        )?;
        if !(g.latency_s.is_finite() && (0.0..=MAX_GPS_LATENCY_S).contains(&g.latency_s)) {
            return Err(bad(
                "sensors.gps.latency_s".into(),
                g.latency_s,
                &format!("a latency in [0, {MAX_GPS_LATENCY_S}] s"),
            ));
        }
        at_most(
            "sensors.gps.dropouts_s",
            "dropout windows",
            g.dropouts_s.len(),
            MAX_DROPOUTS,
        )?;
        let mut prev_end = f64::NEG_INFINITY;
        for (i, w) in g.dropouts_s.iter().enumerate() {
            let f = format!("sensors.gps.dropouts_s[{i}]");
            if !(w[0].is_finite() && w[0] >= 0.0) {
                return Err(bad(format!("{f}[0]"), w[0], "a start time ≥ 0 s"));
            }
            if !(w[1].is_finite() && w[1] > w[0]) {
                return Err(bad(
                    format!("{f}[1]"),
                    w[1],
                    &format!("an end time after the start {} s", w[0]),
                ));
            }
            if w[0] < prev_end {
                return Err(bad(
                    format!("{f}[0]"),
                    w[0],
                    &format!("≥ the previous window's end {prev_end} s (windows sorted, apart)"),
                ));
            }
            prev_end = w[1];
        }
        if !(g.dropout_rate_per_s.is_finite()
            && (0.0..=MAX_DROPOUT_RATE_PER_S).contains(&g.dropout_rate_per_s))
        {
            return Err(bad(
                "sensors.gps.dropout_rate_per_s".into(),
                g.dropout_rate_per_s,
                &format!("a rate in [0, {MAX_DROPOUT_RATE_PER_S}] per s"),
            ));
        }
        let [lo, hi] = g.dropout_duration_s;
        if !(lo.is_finite() && (MIN_DROPOUT_DURATION_S..=1e6).contains(&lo)) {
            return Err(bad(
                "sensors.gps.dropout_duration_s[0]".into(),
                lo,
                &format!("a duration in [{MIN_DROPOUT_DURATION_S}, 1e6] s"),
            ));
        }
        if !(hi.is_finite() && hi >= lo && hi <= 1e6) {
            return Err(bad(
                "sensors.gps.dropout_duration_s[1]".into(),
                hi,
                &format!("a duration in [{lo}, 1e6] s (≥ the minimum)"),
            ));
        }
        let b = &self.baro;
        rate("sensors.baro.rate_hz", b.rate_hz)?;
        sigma("sensors.baro.noise_m", b.noise_m, "m", 100.0)?;
        if !(b.bias_m.is_finite() && b.bias_m.abs() <= 100.0) {
            return Err(bad(
                "sensors.baro.bias_m".into(),
                b.bias_m,
                "a bias in [-100, 100] m",
            ));
        }
        sigma(
            "sensors.baro.climb_rate_noise_mps",
            b.climb_rate_noise_mps,
            "m/s",
            100.0,
        )?;
        let m = &self.imu;
        for k in 0..3 {
            sigma(
                &format!("sensors.imu.euler_noise_rad[{k}]"),
                m.euler_noise_rad[k],
                "rad",
                1.0,
            )?;
            let b = m.euler_bias_rad[k];
            if !(b.is_finite() && b.abs() <= 0.5) {
                return Err(bad(
                    format!("sensors.imu.euler_bias_rad[{k}]"),
                    b,
                    "a bias in [-0.5, 0.5] rad",
                ));
            }
            sigma(
                &format!("sensors.imu.rate_noise_rads[{k}]"),
                m.rate_noise_rads[k],
                "rad/s",
                10.0,
            )?;
        }
        Ok(())
    }
}
