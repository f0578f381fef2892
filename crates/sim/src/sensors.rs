//! The sensor-model hook, and the configurable sensor suite of the scenario's `[sensors]`.
//!
//! The engine calls [`SensorModel::estimate`] once per controller update, just before it, with
//! the plant's true state. [`TrueState`] hands the truth over unchanged with a valid position
//! fix and altitude estimate (the paper's simulation). [`SensorSuite`] is the scenario's
//! `[sensors]` section made real: GPS, barometer and IMU errors, seeded from `[sim] seed`, so a
//! run stays deterministic.
//!
//! # What each sensor measures (a documented split)
//! - **GPS** ([`GpsSection`]): the horizontal position (x, y) of the estimate. Fixes are taken
//!   at `rate_hz` (at the first controller update at or after each instant n / rate,
//!   n = 0, 1, …), get white Gaussian noise, and are delivered `latency_s` later (a pre-sized
//!   ring buffer of pending fixes); between deliveries the last fix is held (sample and hold).
//!   The horizontal velocity is the navigation filter's, at every update (the truth plus
//!   `velocity_noise_mps` noise), as an IMU-aided estimator gives it between fixes; with
//!   `velocity_from_fix = true` it comes with the fix instead (held, delayed, noisy: a GPS-only
//!   velocity). *Finding*: with a GPS-only velocity at 5 Hz the horizontal STA loop, tuned for
//!   full-rate feedback, falls into a ±2.5 m/s limit cycle (and a hard landing); with the
//!   filter's velocity it tracks within the hold error v/(2 · rate). **Dropouts** — the scheduled windows `dropouts_s` and the random ones
//!   (Poisson onsets at `dropout_rate_per_s`, durations uniform in `dropout_duration_s`) — lose
//!   every fix *measured* inside them; `position_valid` is false from the window's start until
//!   the first fix measured after it is delivered. The receiver is taken to have been tracking
//!   before t = 0: the first update starts with a fix of the initial state (unless t = 0 lies in
//!   a dropout).
//! - **Barometer** ([`BaroSection`](crate::scenario::BaroSection)): the altitude z (noise + constant bias) and the climb rate
//!   ż (noise), sampled at `rate_hz` and held between samples, no latency. `altitude_valid`
//!   stays true.
//! - **IMU / attitude estimator** ([`ImuSection`](crate::scenario::ImuSection)): Euler angles (noise + constant bias) and
//!   Euler-angle rates (noise), at every controller update.
//!
//! - **GPS correlated error**: `correlated_noise_m` adds a first-order Gauss–Markov error to
//!   each horizontal coordinate, advanced at every fix (stream 5).
//!
//! # The `ekf` estimator
//! With `[estimator] kind = "ekf"` ([`SensorSuite::with_estimator`]) the controller sees only
//! the navigation filter ([`supertwist_control::nav::Ekf`]). At every call the IMU
//! ([`crate::imu`], stream 6) gives the sample of the motion since the previous call and the
//! filter predicts; a fix delivered at the call is fused with its age (call time − measurement
//! time), and the velocity that comes with it (3-D, `velocity_noise_mps` on each component); a
//! barometer sample taken at the call is fused as the height; a magnetometer sample
//! ([`crate::magnetometer`], stream 7) as the body field. The filter aligns at the first call
//! with a valid fix, on the mean of the fixes and barometer samples of [`PAD_SETTLE_S`] on the
//! pad (stream 8), and of that time's accelerometer, gyro (its mean is the gyro bias) and
//! magnetometer samples (streams 6 and 7). The estimate's flags are the filter's health; the running errors of the
//! estimate against the truth are [`SensorSuite::estimate_errors`].
//!
//! Apart from the correlated error, all noise is white, zero-mean Gaussian with the given standard deviation, drawn independently
//! per axis and per sample. Every default is a perfect sensor, so an absent `[sensors]` section
//! is [`TrueState`] exactly (the suite then copies the truth without drawing).
//!
//! # Randomness
//! Each source has its own ChaCha8 stream of the run's seed ([`SensorSuite::new`]):
//! `ChaCha8Rng::seed_from_u64(seed)` with stream 1 (GPS noise), 2 (GPS random dropouts),
//! 3 (barometer), 4 (IMU), 5 (GPS correlated error), 6 (the filter's IMU), 7 (magnetometer),
//! 8 (the filter's pad-settled alignment). Turning one source's noise on or off does not change the draws of
//! the others. Nothing is allocated after construction.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp1, StandardNormal};
use supertwist_control::nav::{Ekf, EkfConfig};
use supertwist_control::{Estimate, Vec3};
use supertwist_model::State;

use crate::imu::{rotation_of, ImuModel};
use crate::log::{NavState, NavStatus, SensorSamples};
use crate::magnetometer::MagModel;
use crate::scenario::sensors::{
    EstimatorKind, GpsSection, SensorsSection, MAX_DROPOUT_RATE_PER_S, MAX_GPS_LATENCY_S,
    MAX_SENSOR_RATE_HZ, MIN_DROPOUT_DURATION_S,
};

/// How long the navigation filter is taken to have run on the pad before its alignment, s: it
/// aligns on the mean of the GPS fixes, barometer samples and accelerometer samples of that
/// time (the receiver is taken to have been tracking before t = 0), with the matching initial
/// position variance. (The accelerometer's mean fixes the tilt within its bias: at a held
/// heading the filter cannot tell a tilt error from an accelerometer bias.) The gyro's mean is
/// taken as its bias (ArduPilot's gyro calibration at boot), with the filter's gyro density
/// over √T as its initial standard deviation, and the magnetometer's mean gives the heading:
/// one 100 Hz magnetometer sample (0.3 µT against a 20 µT horizontal field) put up to 1.5° into
/// the initial heading, and the filter, still unsure of the gyro bias, took part of it for one.
/// Aligning on one noisy fix instead made the estimate jump by the fix noise (up to 0.3 m at
/// 0.36 m noise) in the first fusions while the vehicle sat on the ground, and the position
/// loop, holding the take-off point of the first fix, tipped the vehicle at lift-off into a
/// ±0.55 rad roll limit cycle (campaign `theorem3_sensors.toml`, run 70, crashed at 10.5 s).
pub const PAD_SETTLE_S: f64 = 10.0;

/// Turns the true state into the controller's [`Estimate`].
pub trait SensorModel {
    /// Writes the estimate the controller gets at time `t_s` (s) from the true state `truth`.
    /// `out` holds the previous estimate (a model with a lower rate or a dropout may keep parts
    /// of it). Must not allocate.
    fn estimate(&mut self, t_s: f64, truth: &State, out: &mut Estimate);

    /// The latest sample of each sensor model, as held after the latest
    /// [`SensorModel::estimate`] (for the log). The default, and perfect sensors, have none:
    /// [`SensorSamples::NONE`].
    fn samples(&self) -> SensorSamples {
        SensorSamples::NONE
    }

    /// Writes [`SensorModel::samples`] into `out` (the log row's, in place: the engine calls it
    /// at every step).
    fn write_samples(&self, out: &mut SensorSamples) {
        *out = self.samples();
    }
}

/// Perfect sensors: the estimate is the true state, position and altitude always valid.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrueState;

/// The true state as an estimate (position, velocity, Euler angles and rates copied).
pub fn truth_estimate(truth: &State) -> Estimate {
    Estimate {
        position: Vec3::new(truth.position.x, truth.position.y, truth.position.z),
        velocity: Vec3::new(truth.velocity.x, truth.velocity.y, truth.velocity.z),
        euler: Vec3::new(truth.euler.x, truth.euler.y, truth.euler.z),
        euler_rate: Vec3::new(truth.euler_rate.x, truth.euler_rate.y, truth.euler_rate.z),
        position_valid: true,
        altitude_valid: true,
    }
}

impl SensorModel for TrueState {
    fn estimate(&mut self, _t_s: f64, truth: &State, out: &mut Estimate) {
        *out = truth_estimate(truth);
    }
}

/// Tolerance on comparisons of times, s (far below any step).
pub(crate) const T_EPS: f64 = 1e-9;

/// One GPS fix waiting for its delivery.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Fix {
    /// Measurement time, s.
    meas_s: f64,
    /// Delivery time, s.
    due_s: f64,
    /// Measured x, y, m.
    pos: [f64; 2],
    /// Measured vx, vy, vz, m/s (vz only for the navigation filter).
    vel: [f64; 3],
}

/// Fixed-capacity FIFO of pending fixes (allocated once).
#[derive(Clone, Debug)]
struct FixQueue {
    buf: Vec<Fix>,
    head: usize,
    len: usize,
}

impl FixQueue {
    fn with_capacity(n: usize) -> Self {
        Self {
            buf: vec![Fix::default(); n.max(1)],
            head: 0,
            len: 0,
        }
    }

    /// Appends; when full the oldest fix is dropped (never happens with the sized capacity).
    fn push(&mut self, f: Fix) {
        let cap = self.buf.len();
        if self.len == cap {
            self.head = (self.head + 1) % cap;
            self.len -= 1;
        }
        self.buf[(self.head + self.len) % cap] = f;
        self.len += 1;
    }

    fn front(&self) -> Option<&Fix> {
        (self.len > 0).then(|| &self.buf[self.head])
    }

    fn pop(&mut self) -> Option<Fix> {
        let f = *self.front()?;
        self.head = (self.head + 1) % self.buf.len();
        self.len -= 1;
        Some(f)
    }
}

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

#[inline]
pub(crate) fn gauss(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    if sigma > 0.0 {
        let n: f64 = StandardNormal.sample(rng);
        sigma * n
    } else {
        0.0
    }
}

/// The scenario's `[sensors]` as a [`SensorModel`]. See the module documentation for what each
/// sensor does. Deterministic for a given section, seed and sequence of calls.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    cfg: SensorsSection,
    perfect: bool,
    started: bool,
    // GPS.
    gps_period: f64,
    gps_next: f64,
    gps_n: u64,
    gps_queue: FixQueue,
    gps_held: Fix,
    /// A fix measured after the last dropout instant has been delivered.
    gps_fresh: bool,
    gps_in_dropout: bool,
    /// Latest call time that lay in a dropout, s (−∞ before any).
    gps_last_dropout: f64,
    /// Index of the first scheduled window not yet over.
    gps_window: usize,
    /// The current or next random dropout window.
    gps_random: (f64, f64),
    gps_noise: ChaCha8Rng,
    gps_drop: ChaCha8Rng,
    // Barometer.
    baro_period: f64,
    baro_next: f64,
    baro_n: u64,
    /// Time of the latest barometer sample, s (NaN before the first).
    baro_t: f64,
    baro_held: (f64, f64),
    baro_rng: ChaCha8Rng,
    // IMU.
    imu_rng: ChaCha8Rng,
    /// Gauss–Markov GPS position error (x, y), m, and the time of its last update, s.
    gps_gm: ([f64; 2], f64),
    gps_gm_rng: ChaCha8Rng,
    /// A fix was delivered at the latest call.
    gps_delivered: bool,
    /// A barometer sample was taken at the latest call.
    baro_sampled: bool,
    /// The navigation filter and its own sensors, with `[estimator] kind = "ekf"`.
    nav: Option<Box<Nav>>,
}

/// The `ekf` estimator: the filter, the IMU and magnetometer that feed it, and the running
/// estimate-against-truth errors.
#[derive(Clone, Debug)]
struct Nav {
    ekf: Ekf,
    imu: ImuModel,
    mag: MagModel,
    errors: EstimateErrors,
    /// The latest IMU sample (time s, angular rate rad/s, specific force m/s², body).
    last_imu: Option<(f64, Vec3, Vec3)>,
    /// The latest magnetometer sample (time s, body field µT).
    last_mag: Option<(f64, Vec3)>,
    /// Draws of the pad-settled alignment ([`PAD_SETTLE_S`]), stream 8.
    align_rng: ChaCha8Rng,
}

/// Running sums of the estimate's errors against the truth, over the controller updates at
/// which the filter was aligned (with `[estimator] kind = "ekf"`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimateErrors {
    /// Updates counted.
    pub samples: u64,
    /// Σ |p̂ − p|², m².
    pub position_sq: f64,
    /// Σ |v̂ − v|², m²/s².
    pub velocity_sq: f64,
    /// Σ θ², rad², θ the angle of the rotation from the true attitude to the estimated one.
    pub attitude_sq: f64,
    /// Largest attitude error, rad.
    pub attitude_max: f64,
}

impl EstimateErrors {
    fn rms(sum: f64, n: u64) -> f64 {
        if n == 0 {
            0.0
        } else {
            (sum / n as f64).sqrt()
        }
    }

    /// RMS of the position error, m.
    pub fn position_rms_m(&self) -> f64 {
        Self::rms(self.position_sq, self.samples)
    }

    /// RMS of the velocity error, m/s.
    pub fn velocity_rms_mps(&self) -> f64 {
        Self::rms(self.velocity_sq, self.samples)
    }

    /// RMS of the attitude error angle, rad.
    pub fn attitude_rms_rad(&self) -> f64 {
        Self::rms(self.attitude_sq, self.samples)
    }
}

impl SensorSuite {
    /// The suite of `section`, seeded with `seed`, for a controller updating every
    /// `controller_dt_s` seconds (sizes the latency buffer when the GPS runs at every update).
    /// The section should have been validated ([`SensorsSection::validate`]); out-of-range
    /// values are clamped to their ranges here rather than trusted.
    pub fn new(section: &SensorsSection, seed: u64, controller_dt_s: f64) -> Self {
        let mut cfg = section.clone();
        let clamp = |v: f64, lo: f64, hi: f64| if v.is_finite() { v.clamp(lo, hi) } else { lo };
        cfg.gps.rate_hz = clamp(cfg.gps.rate_hz, 0.0, MAX_SENSOR_RATE_HZ);
        cfg.gps.latency_s = clamp(cfg.gps.latency_s, 0.0, MAX_GPS_LATENCY_S);
        cfg.gps.dropout_rate_per_s = clamp(cfg.gps.dropout_rate_per_s, 0.0, MAX_DROPOUT_RATE_PER_S);
        cfg.gps.dropout_duration_s[0] =
            clamp(cfg.gps.dropout_duration_s[0], MIN_DROPOUT_DURATION_S, 1e6);
        cfg.gps.dropout_duration_s[1] = clamp(
            cfg.gps.dropout_duration_s[1],
            cfg.gps.dropout_duration_s[0],
            1e6,
        );
        cfg.baro.rate_hz = clamp(cfg.baro.rate_hz, 0.0, MAX_SENSOR_RATE_HZ);
        let dt = if controller_dt_s.is_finite() && controller_dt_s > 0.0 {
            controller_dt_s
        } else {
            1e-3
        };
        let period = |hz: f64| if hz > 0.0 { 1.0 / hz } else { 0.0 };
        let gps_period = period(cfg.gps.rate_hz);
        // Fixes pending at once: one per fix interval (at least one controller step) over the
        // latency, plus the one being delivered.
        let interval = gps_period.max(dt);
        let capacity = (cfg.gps.latency_s / interval).ceil() as usize + 2;
        let mut gps_drop = rng(seed, 2);
        let first_random = if cfg.gps.dropout_rate_per_s > 0.0 {
            Self::draw_random_window(&mut gps_drop, &cfg.gps, 0.0)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        Self {
            perfect: cfg.is_perfect(),
            started: false,
            gps_period,
            gps_next: 0.0,
            gps_n: 0,
            gps_queue: FixQueue::with_capacity(capacity),
            gps_held: Fix::default(),
            gps_fresh: false,
            gps_in_dropout: false,
            gps_last_dropout: f64::NEG_INFINITY,
            gps_window: 0,
            gps_random: first_random,
            gps_noise: rng(seed, 1),
            gps_drop,
            baro_period: period(cfg.baro.rate_hz),
            baro_next: 0.0,
            baro_n: 0,
            baro_t: f64::NAN,
            baro_held: (0.0, 0.0),
            baro_rng: rng(seed, 3),
            imu_rng: rng(seed, 4),
            gps_gm: ([0.0; 2], f64::NAN),
            gps_gm_rng: rng(seed, 5),
            gps_delivered: false,
            baro_sampled: false,
            nav: None,
            cfg,
        }
    }

    /// As [`SensorSuite::new`], with the estimator `kind`: with [`EstimatorKind::Ekf`] the
    /// controller gets the navigation filter's output, fed by the IMU ([`ImuModel`], stream 6)
    /// at every call, the magnetometer ([`MagModel`], stream 7), and the GPS and barometer of
    /// the section. `gravity` (m/s²) is the plant's. The filter's measurement noises are the
    /// section's (with floors: GPS 0.05 m and 0.05 m/s, barometer 0.05 m, magnetometer 0.05 µT; the Earth field is the section's),
    /// the rest of its tuning [`EkfConfig::default`].
    pub fn with_estimator(
        section: &SensorsSection,
        kind: EstimatorKind,
        gravity: f64,
        seed: u64,
        controller_dt_s: f64,
    ) -> Self {
        let mut s = Self::new(section, seed, controller_dt_s);
        if kind == EstimatorKind::Ekf {
            let c = &s.cfg;
            let mag = MagModel::new(&c.mag, rng(seed, 7));
            let defaults = EkfConfig::default();
            let mut initial_sigma = defaults.initial_sigma;
            initial_sigma[0] = Self::pad_sigma(c)
                .0
                .hypot(c.gps.correlated_noise_m)
                .max(0.01);
            // The gyro bias is the pad's mean rate, known to the filter's density over √T.
            initial_sigma[3] = defaults.gyro_noise / PAD_SETTLE_S.sqrt();
            let ekf = Ekf::new(EkfConfig {
                initial_sigma,
                gravity_mps2: gravity,
                gps_position_noise_m: c.gps.noise_m.hypot(c.gps.correlated_noise_m).max(0.05),
                gps_velocity_noise_mps: c.gps.velocity_noise_mps.max(0.05),
                baro_noise_m: c.baro.noise_m.max(0.05),
                mag_noise_ut: c.mag.noise_ut.max(0.05),
                earth_field_ut: Vec3::from(c.mag.field_ut),
                ..defaults
            });
            s.nav = Some(Box::new(Nav {
                ekf,
                imu: ImuModel::new(&c.imu, gravity, rng(seed, 6)),
                mag,
                errors: EstimateErrors::default(),
                last_imu: None,
                last_mag: None,
                align_rng: rng(seed, 8),
            }));
            s.perfect = false;
        }
        s
    }

    /// Standard deviations of the white errors of the pad-settled alignment
    /// ([`PAD_SETTLE_S`]): the GPS position noise and the barometer noise, each averaged over
    /// the samples of that time, m. (The correlated GPS error does not average out.)
    fn pad_sigma(c: &SensorsSection) -> (f64, f64) {
        let n = |hz: f64| (hz * PAD_SETTLE_S).max(1.0).sqrt();
        (
            c.gps.noise_m / n(c.gps.rate_hz),
            c.baro.noise_m / n(c.baro.rate_hz),
        )
    }

    /// The navigation filter, with `[estimator] kind = "ekf"`.
    pub fn ekf(&self) -> Option<&Ekf> {
        self.nav.as_ref().map(|n| &n.ekf)
    }

    /// The estimate's errors against the truth so far, with `[estimator] kind = "ekf"`.
    pub fn estimate_errors(&self) -> Option<EstimateErrors> {
        self.nav.as_ref().map(|n| n.errors)
    }

    /// The section in use (after clamping).
    pub fn section(&self) -> &SensorsSection {
        &self.cfg
    }

    /// Whether the GPS is inside a dropout window at the latest call.
    pub fn gps_in_dropout(&self) -> bool {
        self.gps_in_dropout
    }

    /// The next random dropout window starting at or after `after` (s).
    fn draw_random_window(r: &mut ChaCha8Rng, g: &GpsSection, after: f64) -> (f64, f64) {
        let gap: f64 = Exp1.sample(r);
        let start = after + gap / g.dropout_rate_per_s;
        let [lo, hi] = g.dropout_duration_s;
        let u: f64 = rand::RngExt::random(r);
        (start, start + lo + (hi - lo) * u)
    }

    /// Whether `t` lies in a dropout window (advancing the window cursors).
    fn dropout_at(&mut self, t: f64) -> bool {
        let windows = &self.cfg.gps.dropouts_s;
        while self.gps_window < windows.len() && windows[self.gps_window][1] <= t + T_EPS {
            self.gps_window += 1;
        }
        let scheduled = windows
            .get(self.gps_window)
            .is_some_and(|w| w[0] <= t + T_EPS);
        while self.gps_random.1 <= t + T_EPS {
            let end = self.gps_random.1;
            self.gps_random = Self::draw_random_window(&mut self.gps_drop, &self.cfg.gps, end);
        }
        let random = self.gps_random.0 <= t + T_EPS;
        scheduled || random
    }

    /// Advances the Gauss–Markov position error to `t` (s): e ← a e + √(1 − a²) σ n with
    /// a = exp(−Δt/τ), drawn from its stationary law at the first fix. Draws nothing when off.
    fn gauss_markov(&mut self, t: f64) -> [f64; 2] {
        let g = &self.cfg.gps;
        let sigma = g.correlated_noise_m;
        if sigma <= 0.0 {
            return [0.0; 2];
        }
        let (mut e, last) = self.gps_gm;
        let r = &mut self.gps_gm_rng;
        if last.is_nan() {
            e = [gauss(r, sigma), gauss(r, sigma)];
        } else {
            let a = (-(t - last).max(0.0) / g.correlation_time_s).exp();
            let s = sigma * (1.0 - a * a).sqrt();
            e = [a * e[0] + gauss(r, s), a * e[1] + gauss(r, s)];
        }
        self.gps_gm = (e, t);
        e
    }

    fn measure_fix(&mut self, t: f64, truth: &State) -> Fix {
        let gm = self.gauss_markov(t);
        let ekf = self.nav.is_some();
        let g = &self.cfg.gps;
        let sp = g.noise_m;
        let sv = if g.velocity_from_fix || ekf {
            g.velocity_noise_mps
        } else {
            0.0
        };
        Fix {
            meas_s: t,
            due_s: t + g.latency_s,
            pos: [
                truth.position.x + gm[0] + gauss(&mut self.gps_noise, sp),
                truth.position.y + gm[1] + gauss(&mut self.gps_noise, sp),
            ],
            vel: [
                truth.velocity.x + gauss(&mut self.gps_noise, sv),
                truth.velocity.y + gauss(&mut self.gps_noise, sv),
                if ekf {
                    truth.velocity.z + gauss(&mut self.gps_noise, sv)
                } else {
                    truth.velocity.z
                },
            ],
        }
    }

    fn update_gps(&mut self, t: f64, truth: &State) {
        let dropout = self.dropout_at(t);
        self.gps_in_dropout = dropout;
        if dropout {
            self.gps_last_dropout = t;
            self.gps_fresh = false;
        }
        if !self.started && !dropout {
            // Tracking before t = 0: start with a delivered fix of the initial state.
            let mut f = self.measure_fix(t, truth);
            f.due_s = t;
            self.gps_held = f;
            self.gps_fresh = true;
        }
        if self.gps_next <= t + T_EPS {
            if !dropout {
                let f = self.measure_fix(t, truth);
                self.gps_queue.push(f);
            }
            if self.gps_period > 0.0 {
                while self.gps_next <= t + T_EPS {
                    self.gps_n += 1;
                    self.gps_next = self.gps_n as f64 * self.gps_period;
                }
            } else {
                self.gps_next = t + T_EPS;
            }
        }
        // Fixes measured before a window are still delivered and held, but only one measured
        // after the window's last instant makes the fix valid again.
        self.gps_delivered = false;
        while self.gps_queue.front().is_some_and(|f| f.due_s <= t + T_EPS) {
            if let Some(f) = self.gps_queue.pop() {
                self.gps_fresh |= f.meas_s > self.gps_last_dropout;
                self.gps_held = f;
                self.gps_delivered = true;
            }
        }
    }

    fn update_baro(&mut self, t: f64, truth: &State) {
        self.baro_sampled = false;
        if !self.started || self.baro_next <= t + T_EPS {
            self.baro_sampled = true;
            self.baro_t = t;
            let b = &self.cfg.baro;
            self.baro_held = (
                truth.position.z + b.bias_m + gauss(&mut self.baro_rng, b.noise_m),
                truth.velocity.z + gauss(&mut self.baro_rng, b.climb_rate_noise_mps),
            );
            if self.baro_period > 0.0 {
                while self.baro_next <= t + T_EPS {
                    self.baro_n += 1;
                    self.baro_next = self.baro_n as f64 * self.baro_period;
                }
            }
        }
    }
}

impl SensorSuite {
    /// The `ekf` estimator's call: IMU prediction, then the measurements that are new at this
    /// call (the fix delivered, the barometer and magnetometer samples), then the filter's
    /// estimate. Until the filter is aligned (on the first call with a valid fix) the estimate
    /// keeps its previous values with both flags false.
    fn navigate(&mut self, t_s: f64, truth: &State, out: &mut Estimate) {
        let Some(nav) = self.nav.as_deref_mut() else {
            return;
        };
        let imu = nav.imu.sample(t_s, truth);
        let mag = nav.mag.sample(t_s, truth);
        if let Some(i) = &imu {
            nav.last_imu = Some((t_s, i.angular_rate, i.specific_force));
        }
        if let Some(m) = &mag {
            nav.last_mag = Some((t_s, *m));
        }
        let fix = self.gps_held;
        let fresh = self.gps_fresh && !self.gps_in_dropout;
        if !nav.ekf.health().aligned {
            if fresh {
                let accel = nav.imu.at_rest(truth, PAD_SETTLE_S);
                let gyro = nav.imu.gyro_at_rest(PAD_SETTLE_S);
                let mag = nav.mag.at_rest(truth, PAD_SETTLE_S);
                // The mean of the fixes and barometer samples of the pad time: the truth, the
                // correlated GPS error of now and the baro bias, with the averaged white noise.
                let (white, sz) = Self::pad_sigma(&self.cfg);
                let gm = self.gps_gm.0;
                let r = &mut nav.align_rng;
                let p = Vec3::new(
                    truth.position.x + gm[0] + gauss(r, white),
                    truth.position.y + gm[1] + gauss(r, white),
                    truth.position.z + self.cfg.baro.bias_m + gauss(r, sz),
                );
                nav.ekf.align(&accel, &gyro, &mag, &p);
            } else {
                out.position_valid = false;
                out.altitude_valid = false;
                return;
            }
        } else {
            if let Some(sample) = imu {
                nav.ekf.predict(&sample);
            }
            if self.gps_delivered && fix.meas_s > self.gps_last_dropout {
                let v = Vec3::new(fix.vel[0], fix.vel[1], fix.vel[2]);
                nav.ekf
                    .fuse_gps([fix.pos[0], fix.pos[1]], &v, t_s - fix.meas_s);
            }
            if self.baro_sampled {
                nav.ekf.fuse_baro(self.baro_held.0);
            }
            if let Some(m) = mag {
                nav.ekf.fuse_mag(&m);
            }
        }
        *out = nav.ekf.estimate();
        let e = &mut nav.errors;
        e.samples += 1;
        let dp = out.position - Vec3::new(truth.position.x, truth.position.y, truth.position.z);
        let dv = out.velocity - Vec3::new(truth.velocity.x, truth.velocity.y, truth.velocity.z);
        e.position_sq += dp.norm_squared();
        e.velocity_sq += dv.norm_squared();
        let q = nav.ekf.attitude().to_rotation_matrix();
        let r = rotation_of(truth);
        let angle =
            nalgebra::Rotation3::from_matrix_unchecked(r.transpose() * q.into_inner()).angle();
        e.attitude_sq += angle * angle;
        e.attitude_max = e.attitude_max.max(angle);
    }
}

impl SensorModel for SensorSuite {
    fn samples(&self) -> SensorSamples {
        let mut out = SensorSamples::NONE;
        self.write_samples(&mut out);
        out
    }

    fn write_samples(&self, out: &mut SensorSamples) {
        *out = SensorSamples::NONE;
        if self.perfect || !self.started {
            return;
        }
        let g = &self.gps_held;
        if self.gps_fresh || self.gps_n > 0 {
            out.gps_t = g.meas_s;
            out.gps_pos = g.pos;
            out.gps_vel = g.vel;
            out.gps_valid = self.gps_fresh && !self.gps_in_dropout;
        }
        out.baro_t = self.baro_t;
        out.baro_z = self.baro_held.0;
        if let Some(nav) = self.nav.as_deref() {
            if let Some((t, w, f)) = nav.last_imu {
                out.imu_t = t;
                out.gyro = [w.x, w.y, w.z];
                out.accel = [f.x, f.y, f.z];
            }
            if let Some((t, m)) = nav.last_mag {
                out.mag_t = t;
                out.mag = [m.x, m.y, m.z];
            }
            let f = &nav.ekf;
            let h = f.health();
            if h.aligned {
                let i = f.innovations();
                let p = f.covariance();
                let e = f.estimate();
                let (bg, ba) = f.biases();
                let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
                out.nav = NavStatus {
                    t: f.time_s(),
                    position_test_ratio: i.position_test_ratio,
                    velocity_test_ratio: i.velocity_test_ratio,
                    height_test_ratio: i.height_test_ratio,
                    heading_test_ratio: i.heading_test_ratio,
                    horizontal_accuracy_m: (p[(0, 0)] + p[(1, 1)]).sqrt(),
                    vertical_accuracy_m: p[(2, 2)].sqrt(),
                    health: [h.aligned, h.position_valid, h.height_valid, h.heading_valid],
                    gps_resets: f.gps_resets(),
                    state: NavState {
                        pos: v3(&e.position),
                        vel: v3(&e.velocity),
                        euler: v3(&e.euler),
                        gyro_bias: v3(&bg),
                        accel_bias: v3(&ba),
                    },
                    variances: core::array::from_fn(|k| p[(k, k)]),
                };
            }
        }
    }

    fn estimate(&mut self, t_s: f64, truth: &State, out: &mut Estimate) {
        if self.perfect {
            *out = truth_estimate(truth);
            return;
        }
        self.update_gps(t_s, truth);
        self.update_baro(t_s, truth);
        self.started = true;
        if self.nav.is_some() {
            self.navigate(t_s, truth, out);
            return;
        }
        let vel = if self.cfg.gps.velocity_from_fix {
            [self.gps_held.vel[0], self.gps_held.vel[1]]
        } else {
            let s = self.cfg.gps.velocity_noise_mps;
            [
                truth.velocity.x + gauss(&mut self.gps_noise, s),
                truth.velocity.y + gauss(&mut self.gps_noise, s),
            ]
        };
        let g = &self.gps_held;
        let (z, vz) = self.baro_held;
        let m = &self.cfg.imu;
        let r = &mut self.imu_rng;
        let e = &truth.euler;
        let w = &truth.euler_rate;
        *out = Estimate {
            position: Vec3::new(g.pos[0], g.pos[1], z),
            velocity: Vec3::new(vel[0], vel[1], vz),
            euler: Vec3::new(
                e.x + m.euler_bias_rad[0] + gauss(r, m.euler_noise_rad[0]),
                e.y + m.euler_bias_rad[1] + gauss(r, m.euler_noise_rad[1]),
                e.z + m.euler_bias_rad[2] + gauss(r, m.euler_noise_rad[2]),
            ),
            euler_rate: Vec3::new(
                w.x + gauss(r, m.rate_noise_rads[0]),
                w.y + gauss(r, m.rate_noise_rads[1]),
                w.z + gauss(r, m.rate_noise_rads[2]),
            ),
            position_valid: self.gps_fresh && !self.gps_in_dropout,
            altitude_valid: true,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn true_state_copies_every_field_and_claims_valid_fixes() {
        let mut s = State::landed_at(Vector3::new(1.0, 2.0, 0.0), 0.3);
        s.velocity = Vector3::new(0.1, 0.2, 0.3);
        s.euler_rate = Vector3::new(0.4, 0.5, 0.6);
        let mut e = Estimate {
            position_valid: false,
            altitude_valid: false,
            ..Estimate::default()
        };
        TrueState.estimate(0.0, &s, &mut e);
        assert_eq!(e.position, Vec3::new(1.0, 2.0, 0.0));
        assert_eq!(e.velocity, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(e.euler, Vec3::new(0.0, 0.0, 0.3));
        assert_eq!(e.euler_rate, Vec3::new(0.4, 0.5, 0.6));
        assert!(e.position_valid && e.altitude_valid);
    }

    /// A state moving east at 1 m/s: x(t) = t.
    fn moving(t: f64) -> State {
        let mut s = State::landed_at(Vector3::new(t, 0.0, 5.0), 0.0);
        s.velocity = Vector3::new(1.0, 0.0, 0.0);
        s
    }

    fn run(section: &SensorsSection, seed: u64, dt: f64, steps: usize) -> Vec<(f64, Estimate)> {
        let mut suite = SensorSuite::new(section, seed, dt);
        let mut e = Estimate::default();
        (0..steps)
            .map(|k| {
                let t = k as f64 * dt;
                suite.estimate(t, &moving(t), &mut e);
                (t, e)
            })
            .collect()
    }

    #[test]
    fn the_default_suite_is_the_truth() {
        let s = SensorsSection::default();
        assert!(s.is_perfect());
        for (t, e) in run(&s, 7, 1e-3, 100) {
            assert_eq!(e, truth_estimate(&moving(t)));
        }
    }

    #[test]
    fn gps_samples_at_its_rate_and_holds_between_fixes() {
        let mut s = SensorsSection::default();
        s.gps.rate_hz = 10.0;
        let out = run(&s, 0, 1e-3, 1000);
        for (t, e) in &out {
            // The held fix is the one of the latest multiple of 0.1 s.
            let fix_t = (t / 0.1 + 1e-6).floor() * 0.1;
            assert!(
                (e.position.x - fix_t).abs() < 1e-9,
                "t {t}: {}",
                e.position.x
            );
            assert!(e.position_valid);
        }
    }

    #[test]
    fn the_velocity_is_the_filters_unless_it_comes_with_the_fix() {
        let mut s = SensorsSection::default();
        s.gps.rate_hz = 5.0;
        let accelerating = |t: f64| {
            let mut st = moving(t);
            st.velocity.x = t;
            st
        };
        for from_fix in [false, true] {
            s.gps.velocity_from_fix = from_fix;
            let mut suite = SensorSuite::new(&s, 0, 1e-3);
            let mut e = Estimate::default();
            suite.estimate(0.0, &accelerating(0.0), &mut e);
            suite.estimate(0.1, &accelerating(0.1), &mut e);
            let expected = if from_fix { 0.0 } else { 0.1 };
            assert!(
                (e.velocity.x - expected).abs() < 1e-12,
                "{from_fix}: {}",
                e.velocity.x
            );
        }
    }

    #[test]
    fn gps_latency_delays_each_fix() {
        let mut s = SensorsSection::default();
        s.gps.rate_hz = 10.0;
        s.gps.latency_s = 0.25;
        let out = run(&s, 0, 1e-3, 2000);
        for (t, e) in out.iter().filter(|(t, _)| *t > 0.3) {
            // Delivered fix: the latest measured at or before t − 0.25.
            let fix_t = ((t - 0.25) / 0.1 + 1e-6).floor() * 0.1;
            assert!(
                (e.position.x - fix_t).abs() < 1e-9,
                "t {t}: {}",
                e.position.x
            );
        }
    }

    #[test]
    fn a_scheduled_dropout_invalidates_the_fix_until_a_later_fix_arrives() {
        let mut s = SensorsSection::default();
        s.gps.rate_hz = 5.0;
        s.gps.latency_s = 0.1;
        s.gps.dropouts_s = vec![[1.0, 2.0]];
        let out = run(&s, 0, 1e-3, 3000);
        for (t, e) in &out {
            // Valid again once the fix measured at 2.0 s is delivered at 2.1 s.
            let valid = *t < 1.0 - 1e-9 || *t >= 2.1 - 1e-9;
            assert_eq!(e.position_valid, valid, "t {t}");
        }
    }

    #[test]
    fn noise_has_the_configured_spread_and_the_baro_its_bias() {
        let mut s = SensorsSection::default();
        s.gps.noise_m = 0.5;
        s.baro.noise_m = 0.2;
        s.baro.bias_m = 1.0;
        s.imu.euler_noise_rad = [0.01, 0.0, 0.0];
        let out = run(&s, 3, 1e-3, 20_000);
        let n = out.len() as f64;
        let ex: Vec<f64> = out.iter().map(|(t, e)| e.position.x - t).collect();
        let ez: Vec<f64> = out.iter().map(|(_, e)| e.position.z - 5.0).collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
        let sd = |v: &[f64]| {
            let m = mean(v);
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt()
        };
        assert!(mean(&ex).abs() < 0.02, "{}", mean(&ex));
        assert!((sd(&ex) - 0.5).abs() < 0.02, "{}", sd(&ex));
        assert!((mean(&ez) - 1.0).abs() < 0.01, "{}", mean(&ez));
        assert!((sd(&ez) - 0.2).abs() < 0.01, "{}", sd(&ez));
        let er: Vec<f64> = out.iter().map(|(_, e)| e.euler.x).collect();
        assert!((sd(&er) - 0.01).abs() < 0.001);
        assert!(out.iter().all(|(_, e)| e.euler.y == 0.0));
    }

    #[test]
    fn the_same_seed_gives_the_same_estimates_and_another_seed_others() {
        let mut s = SensorsSection::default();
        s.gps.noise_m = 0.3;
        s.gps.rate_hz = 8.0;
        s.gps.dropout_rate_per_s = 0.5;
        s.imu.rate_noise_rads = [0.01; 3];
        let a = run(&s, 11, 1e-3, 5000);
        assert_eq!(a, run(&s, 11, 1e-3, 5000));
        assert_ne!(a, run(&s, 12, 1e-3, 5000));
    }

    #[test]
    fn random_dropouts_come_at_the_configured_rate() {
        let mut s = SensorsSection::default();
        s.gps.rate_hz = 10.0;
        s.gps.dropout_rate_per_s = 0.1;
        s.gps.dropout_duration_s = [1.0, 3.0];
        let out = run(&s, 5, 0.01, 200_000);
        let mut onsets = 0;
        let mut invalid = 0usize;
        for w in out.windows(2) {
            if w[0].1.position_valid && !w[1].1.position_valid {
                onsets += 1;
            }
            invalid += usize::from(!w[1].1.position_valid);
        }
        // 2000 s: onsets ≈ 2000 / (10 + 2) ≈ 167 (a gap of 1/λ then a 2 s window on average).
        assert!((130..=210).contains(&onsets), "{onsets}");
        let frac = invalid as f64 / out.len() as f64;
        assert!((frac - 2.0 / 12.0).abs() < 0.04, "{frac}");
    }

    #[test]
    fn the_latency_buffer_never_drops_a_fix() {
        let mut s = SensorsSection::default();
        s.gps.latency_s = 0.2;
        let dt = 1e-3;
        let mut suite = SensorSuite::new(&s, 0, dt);
        let cap = suite.gps_queue.buf.len();
        let mut e = Estimate::default();
        for k in 0..2000 {
            let t = k as f64 * dt;
            suite.estimate(t, &moving(t), &mut e);
            assert!(suite.gps_queue.len < cap, "queue full at {t}");
        }
        assert_eq!(suite.gps_queue.buf.len(), cap, "no reallocation");
    }

    #[test]
    fn validation_names_the_field() {
        let mut s = SensorsSection::default();
        s.gps.latency_s = 5.0;
        assert_eq!(s.validate().unwrap_err().field, "sensors.gps.latency_s");
        let mut s = SensorsSection::default();
        s.gps.dropouts_s = vec![[2.0, 3.0], [2.5, 4.0]];
        assert_eq!(
            s.validate().unwrap_err().field,
            "sensors.gps.dropouts_s[1][0]"
        );
        let mut s = SensorsSection::default();
        s.imu.rate_noise_rads[2] = f64::NAN;
        assert_eq!(
            s.validate().unwrap_err().field,
            "sensors.imu.rate_noise_rads[2]"
        );
    }
}
