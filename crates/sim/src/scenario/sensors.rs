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
    /// `[sensors.imu]`: attitude and attitude rates; with `[estimator] kind = "ekf"`, the raw
    /// IMU (specific force and angular rate).
    pub imu: ImuSection,
    /// `[sensors.mag]`: the magnetometer (used with `[estimator] kind = "ekf"` only).
    pub mag: MagSection,
}

/// `[estimator]`: what turns the sensors into the controller's estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorSection {
    /// `truth` or `ekf`. Default `truth` (the paper's experiment).
    pub kind: EstimatorKind,
}

/// The estimator of `[estimator] kind`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The controller sees the `[sensors]` outputs directly (the true state when they are
    /// perfect, the default).
    #[default]
    Truth,
    /// The controller sees only the navigation filter's output
    /// ([`supertwist_control::nav::Ekf`]), fed by the IMU at every controller update, the GPS,
    /// the barometer and the magnetometer, all with their `[sensors.*]` settings.
    Ekf,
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
    /// Stationary standard deviation of a first-order Gauss–Markov position error on each
    /// horizontal coordinate, m, added to the white `noise_m` (real GPS error is correlated:
    /// multipath, atmosphere). Default 0 (off).
    pub correlated_noise_m: f64,
    /// Correlation time of that error, s, in [0.1, 10000]. Default 30 (a documented choice, of
    /// the order of the ionospheric and multipath error of a single-frequency receiver).
    pub correlation_time_s: f64,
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
            correlated_noise_m: 0.0,
            correlation_time_s: 30.0,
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

/// `[sensors.imu]`: the attitude estimate (Euler angles and their rates) of the `truth`
/// estimator, and the raw IMU of the `ekf` estimator.
///
/// The `euler_*` and `rate_noise_rads` fields describe an attitude estimator's output and apply
/// with `[estimator] kind = "truth"` only. The `gyro_*` and `accel_*` fields describe the IMU
/// the filter integrates and apply with `kind = "ekf"` only; their defaults are a common
/// flight-controller IMU, the TDK InvenSense ICM-42688-P (datasheet noise densities), sampled
/// at every controller update (1 kHz at the default rates).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuSection {
    /// Standard deviation of the noise on φ, θ, ψ, rad. Default [0, 0, 0].
    pub euler_noise_rad: [f64; 3],
    /// Constant bias on φ, θ, ψ, rad, each within ±0.5. Default [0, 0, 0].
    pub euler_bias_rad: [f64; 3],
    /// Standard deviation of the noise on φ̇, θ̇, ψ̇, rad/s. Default [0, 0, 0].
    pub rate_noise_rads: [f64; 3],
    /// Gyro white-noise density, rad/s/√Hz, in [0, 0.1]. Default 4.887e-5: the ICM-42688-P
    /// datasheet's 0.0028 °/s/√Hz (1.5e-3 rad/s per sample at 1 kHz).
    pub gyro_noise_density: f64,
    /// Gyro bias at t = 0, rad/s (body FLU), each within ±0.5. Default [0.002, −0.0015, 0.001]
    /// (about 0.1 °/s: a documented choice, the residual after the at-rest calibration; the
    /// datasheet's factory offset is ±0.5 °/s).
    pub gyro_bias_rads: [f64; 3],
    /// Gyro bias random walk, rad/s/√s, in [0, 0.1]. Default 1e-5 (a documented choice; the
    /// datasheet gives no bias instability).
    pub gyro_bias_walk: f64,
    /// Accelerometer white-noise density, m/s²/√Hz, in [0, 1]. Default 6.865e-4: the
    /// ICM-42688-P datasheet's 70 µg/√Hz (0.022 m/s² per sample at 1 kHz).
    pub accel_noise_density: f64,
    /// Accelerometer bias at t = 0, m/s² (body FLU), each within ±2. Default [0.03, −0.02,
    /// 0.04] (about 3 mg: a documented choice, the residual after calibration; the datasheet's
    /// factory offset is ±20 mg).
    pub accel_bias_mps2: [f64; 3],
    /// Accelerometer bias random walk, m/s²/√s, in [0, 1]. Default 1e-4 (a documented choice).
    pub accel_bias_walk: f64,
}

impl Default for ImuSection {
    fn default() -> Self {
        Self {
            euler_noise_rad: [0.0; 3],
            euler_bias_rad: [0.0; 3],
            rate_noise_rads: [0.0; 3],
            gyro_noise_density: 0.0028_f64.to_radians(),
            gyro_bias_rads: [0.002, -0.0015, 0.001],
            gyro_bias_walk: 1e-5,
            accel_noise_density: 70e-6 * 9.80665,
            accel_bias_mps2: [0.03, -0.02, 0.04],
            accel_bias_walk: 1e-4,
        }
    }
}

/// `[sensors.mag]`: the magnetometer, body field = Rᵀ B + hard iron + noise (used with
/// `[estimator] kind = "ekf"`; the filter fuses its heading).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MagSection {
    /// Sample rate, Hz, in [0, 1000]; 0 = every controller update. Default 100 (a documented
    /// choice, within what common compasses give).
    pub rate_hz: f64,
    /// Standard deviation of the noise on each body axis, µT, in [0, 100]. Default 0.3 (a
    /// documented choice, the order of common MEMS compasses' RMS noise).
    pub noise_ut: f64,
    /// Hard-iron offset (a constant field of the airframe, in the body frame), µT, each within
    /// ±100. Default [0, 0, 0]: the residual after calibration is taken as removed; the filter
    /// does not estimate it, so a nonzero offset biases its heading.
    pub hard_iron_ut: [f64; 3],
    /// Earth's field in the world frame (ENU), µT. Default [0, 20, −45] (a documented choice:
    /// a mid-latitude field of 49 µT, inclination 66°, no declination).
    pub field_ut: [f64; 3],
}

impl Default for MagSection {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            noise_ut: 0.3,
            hard_iron_ut: [0.0; 3],
            field_ut: [0.0, 20.0, -45.0],
        }
    }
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

fn bounded(field: &str, v: f64, max: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v.abs() <= max {
        Ok(())
    } else {
        Err(bad(field.into(), v, &format!("a value in [-{max}, {max}]")))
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
    /// Every sensor the `truth` estimator reads is perfect: the suite is
    /// [`TrueState`](crate::sensors::TrueState) (the IMU's raw fields and the magnetometer are
    /// read by the `ekf` estimator only).
    pub fn is_perfect(&self) -> bool {
        let g = &self.gps;
        g.noise_m == 0.0
            && g.velocity_noise_mps == 0.0
            && !g.velocity_from_fix
            && g.latency_s == 0.0
            && g.rate_hz == 0.0
            && g.dropouts_s.is_empty()
            && g.dropout_rate_per_s == 0.0
            && g.correlated_noise_m == 0.0
            && self.baro == BaroSection::default()
            && self.imu.euler_noise_rad == [0.0; 3]
            && self.imu.euler_bias_rad == [0.0; 3]
            && self.imu.rate_noise_rads == [0.0; 3]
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
        sigma(
            "sensors.gps.correlated_noise_m",
            g.correlated_noise_m,
            "m",
            100.0,
        )?;
        if !(g.correlation_time_s.is_finite() && (0.1..=1e4).contains(&g.correlation_time_s)) {
            return Err(bad(
                "sensors.gps.correlation_time_s".into(),
                g.correlation_time_s,
                "a correlation time in [0.1, 10000] s",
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
            bounded(
                &format!("sensors.imu.gyro_bias_rads[{k}]"),
                m.gyro_bias_rads[k],
                0.5,
            )?;
            bounded(
                &format!("sensors.imu.accel_bias_mps2[{k}]"),
                m.accel_bias_mps2[k],
                2.0,
            )?;
            let mg = &self.mag;
            bounded(
                &format!("sensors.mag.hard_iron_ut[{k}]"),
                mg.hard_iron_ut[k],
                100.0,
            )?;
            bounded(&format!("sensors.mag.field_ut[{k}]"), mg.field_ut[k], 100.0)?;
        }
        sigma(
            "sensors.imu.gyro_noise_density",
            m.gyro_noise_density,
            "rad/s/√Hz",
            0.1,
        )?;
        sigma(
            "sensors.imu.gyro_bias_walk",
            m.gyro_bias_walk,
            "rad/s/√s",
            0.1,
        )?;
        sigma(
            "sensors.imu.accel_noise_density",
            m.accel_noise_density,
            "m/s²/√Hz",
            1.0,
        )?;
        sigma(
            "sensors.imu.accel_bias_walk",
            m.accel_bias_walk,
            "m/s²/√s",
            1.0,
        )?;
        let mg = &self.mag;
        rate("sensors.mag.rate_hz", mg.rate_hz)?;
        sigma("sensors.mag.noise_ut", mg.noise_ut, "µT", 100.0)?;
        let [bx, by, _] = mg.field_ut;
        if bx.hypot(by) < 1.0 {
            return Err(bad(
                "sensors.mag.field_ut".into(),
                format!("{:?}", mg.field_ut),
                "a field with a horizontal component of at least 1 µT (the heading needs it)",
            ));
        }
        Ok(())
    }
}
