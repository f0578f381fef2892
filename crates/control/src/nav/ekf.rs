//! The error-state EKF (Solà 2017, § 5–7, with the attitude error in the world frame, § 7.2).
//!
//! # State
//! Nominal state x = (p, v, q, b_g, b_a): position p (m) and velocity v (m/s) in the world ENU
//! frame, the attitude q (unit quaternion, body FLU to world), the gyro bias b_g (rad/s) and the
//! accelerometer bias b_a (m/s²), both in the body frame. The error state δx = (δp, δv, δθ, δb_g,
//! δb_a) has [`N_ERR`] = 15 components; δθ is a small rotation in the world frame, so that
//! q_true = Exp(δθ) ⊗ q.
//!
//! # Prediction (every IMU sample)
//! With the specific force f̃ and the angular rate ω̃ of the sample, f = f̃ − b_a, ω = ω̃ − b_g,
//! R = R(q) and a = R f + g (g = (0, 0, −gravity)):
//! p ← p + v dt + a dt²/2, v ← v + a dt, q ← q ⊗ Exp(ω dt).
//!
//! The covariance is predicted every [`EkfConfig::covariance_every`] samples (as EKF2 does) over
//! the accumulated interval Δt: P ← F P Fᵀ + Q, F = I + A Δt with ∂δṗ/∂δv = I,
//! ∂δv̇/∂δθ = −[R f]ₓ, ∂δv̇/∂δb_a = −R, ∂δθ̇/∂δb_g = −R, and Q diagonal: σ_a² Δt (velocity),
//! σ_g² Δt (attitude), σ_bg² Δt, σ_ba² Δt (biases), σ being the densities of [`EkfConfig`].
//! **Rate**: with the default `covariance_every = 4` and a 1 kHz IMU, the covariance is
//! predicted at 250 Hz; the nominal state at 1 kHz.
//!
//! # Fusion
//! Every measurement is fused as scalar updates (no matrix inverse): for a row h with noise
//! variance r, S = h P hᵀ + r, K = P hᵀ / S, δx = K ν, P ← P − K S Kᵀ (symmetric by
//! construction; the diagonal is kept ≥ [`P_MIN`]), then δx is injected into the nominal state
//! and reset to zero (the reset Jacobian is taken as I, Solà § 6.3's first-order choice).
//! - **GPS** ([`Ekf::fuse_gps`]): horizontal position and 3-D velocity, measured `age_s`
//!   before the present. The innovation is taken against the state of that instant, read from
//!   the [`DelayBuffer`], and the correction is applied to the present state (and to the
//!   buffer). Position and velocity are each gated as a whole: if any component's normalised
//!   innovation exceeds [`EkfConfig::gate_sigma`], none of them is fused.
//! - **Barometer** ([`Ekf::fuse_baro`]): the height z.
//! - **Magnetometer** ([`Ekf::fuse_mag`]): the body field as a 3-axis vector against Rᵀ B, B
//!   the known Earth field (EKF2's 3-D magnetometer fusion without its field and bias states).
//!   A heading-only fusion was tried first: with the field inclined 66°, the tilt error leaks
//!   into the levelled heading 2.2 times over, and a heading row that ignores it drove a 1° roll
//!   error on the forest-fire mission.
//!
//! A GPS position that fails the gate for longer than [`EkfConfig::gps_reset_after_s`] is a
//! gross jump (or a filter gone astray): position and velocity are reset to the GPS.
//!
//! # Health
//! [`Health`]: the position is valid for [`EkfConfig::position_timeout_s`] after the last fused
//! GPS position, the height for [`EkfConfig::height_timeout_s`] after the last fused barometer
//! sample, the heading for [`EkfConfig::heading_timeout_s`] after the last fused heading.
//!
//! # Tuning (the [`EkfConfig`] default)
//! The IMU densities are those of the TDK InvenSense ICM-42688-P datasheet (gyro
//! 0.0028 °/s/√Hz, accelerometer 70 µg/√Hz) inflated 2×, for the unmodelled vibration and the
//! discretisation; the bias random walks are documented choices, 10× (gyro) and 3× (accelerometer)
//! those of the simulator's IMU model so that the filter keeps tracking the biases; the
//! measurement noises are set by the user to the receiver's accuracy (the simulator passes its
//! sensor section's).
//!
//! # Attitude accuracy: what limits it
//! The 3-axis magnetometer sees every rotation but one about the field B; gravity, through the
//! GPS velocity, sees the tilt only up to the accelerometer bias (a tilt error δ and a bias
//! g δ give the same hover). So at a held heading one combination is unobservable: a rotation
//! about B with the horizontal bias that hides its tilt. On the forest-fire mission (heading
//! east, B inclined 66°, the simulator's x bias 0.03 m/s²) that is 0.43° about B (0.17° of
//! pitch, 0.39° of yaw), and only the mission's accelerations tell it apart, slowly. This is
//! where the attitude error lies (measured per world axis: x 0.02°, y 0.17°, z 0.38° on the
//! worst seed); [`Ekf::align`]'s tilt–bias correlation, the pad-averaged gyro bias and heading
//! of the simulator's alignment, and the slower accelerometer bias walk bring its RMS over
//! seeds 0–99 from 0.87° to 0.42° at worst (mean 0.37° to 0.27°).

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion};

use crate::math::{atan2, cos, sin_cos, sqrt, wrap_pi};
use crate::nav::buffer::DelayBuffer;
use crate::{Estimate, Real, Vec3};

/// Dimension of the error state (δp, δv, δθ, δb_g, δb_a).
pub const N_ERR: usize = 15;
/// Smallest variance kept on the covariance diagonal (units of each state squared).
pub const P_MIN: Real = 1e-12;

type Mat15 = SMatrix<Real, N_ERR, N_ERR>;
type Vec15 = SVector<Real, N_ERR>;

/// Index of δp in the error state.
const IP: usize = 0;
/// Index of δv.
const IV: usize = 3;
/// Index of δθ.
const ITH: usize = 6;
/// Index of δb_g.
const IBG: usize = 9;
/// Index of δb_a.
const IBA: usize = 12;

/// The filter's tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EkfConfig {
    /// Gravity, m/s² (the world's g = (0, 0, −gravity)). Default 9.81 (Table I).
    pub gravity_mps2: Real,
    /// Gyro white-noise density, rad/s/√Hz. Default 9.8e-5: 2× the ICM-42688-P datasheet's
    /// 0.0028 °/s/√Hz.
    pub gyro_noise: Real,
    /// Accelerometer white-noise density, m/s²/√Hz. Default 1.4e-3: 2× the ICM-42688-P
    /// datasheet's 70 µg/√Hz.
    pub accel_noise: Real,
    /// Gyro bias random walk, rad/s/√s. Default 1e-4 (a documented choice).
    pub gyro_bias_walk: Real,
    /// Accelerometer bias random walk, m/s²/√s. Default 3e-4 (a documented choice: 3× the
    /// simulator's IMU; 1e-3 forgot what the manoeuvres had told of the bias, and the
    /// forest-fire mission's attitude error RMS over seeds 0–99 was 0.446° at worst instead
    /// of 0.420°).
    pub accel_bias_walk: Real,
    /// GPS horizontal position noise (standard deviation), m. Default 0.5.
    pub gps_position_noise_m: Real,
    /// GPS velocity noise (standard deviation), m/s. Default 0.1.
    pub gps_velocity_noise_mps: Real,
    /// Barometer height noise (standard deviation), m. Default 0.2.
    pub baro_noise_m: Real,
    /// Magnetometer noise on each axis (standard deviation), µT. Default 0.5.
    pub mag_noise_ut: Real,
    /// Earth's magnetic field in the world frame (ENU), µT. Default (0, 20, −45): a
    /// mid-latitude field of 49 µT, inclination 66°, no declination (a documented choice; set
    /// it from a world magnetic model for the flight's location).
    pub earth_field_ut: Vec3,
    /// Innovation gate, standard deviations of the innovation. Default 5 (EKF2's GPS gate).
    pub gate_sigma: Real,
    /// A GPS position rejected by the gate for longer than this resets position and velocity
    /// to the GPS, s. Default 1.
    pub gps_reset_after_s: Real,
    /// The position is valid for this long after the last fused GPS position, s. Default 0.5
    /// (five fixes missed at 10 Hz).
    pub position_timeout_s: Real,
    /// The height is valid for this long after the last fused barometer sample, s. Default 0.5.
    pub height_timeout_s: Real,
    /// The heading is valid for this long after the last fused heading, s. Default 1.
    pub heading_timeout_s: Real,
    /// The covariance is predicted every this many IMU samples (≥ 1). Default 4: 250 Hz at a
    /// 1 kHz IMU.
    pub covariance_every: u32,
    /// Initial standard deviations at alignment: position m, velocity m/s, attitude rad, gyro
    /// bias rad/s, accelerometer bias m/s². Default [0.5, 0.1, 0.01, 0.005, 0.05]. The attitude's
    /// is the part independent of the accelerometer bias ([`Ekf::align`] adds the levelling's
    /// correlation with it); the gyro bias's is that of the rate averaged at alignment.
    pub initial_sigma: [Real; 5],
}

impl Default for EkfConfig {
    fn default() -> Self {
        Self {
            gravity_mps2: 9.81,
            gyro_noise: 9.8e-5,
            accel_noise: 1.4e-3,
            gyro_bias_walk: 1e-4,
            accel_bias_walk: 3e-4,
            gps_position_noise_m: 0.5,
            gps_velocity_noise_mps: 0.1,
            baro_noise_m: 0.2,
            mag_noise_ut: 0.5,
            earth_field_ut: Vec3::new(0.0, 20.0, -45.0),
            gate_sigma: 5.0,
            gps_reset_after_s: 1.0,
            position_timeout_s: 0.5,
            height_timeout_s: 0.5,
            heading_timeout_s: 1.0,
            covariance_every: 4,
            initial_sigma: [0.5, 0.1, 0.01, 0.005, 0.05],
        }
    }
}

/// One IMU sample (body FLU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Specific force (acceleration minus gravity, in the body frame), m/s².
    pub specific_force: Vec3,
    /// Angular rate, rad/s.
    pub angular_rate: Vec3,
    /// Interval this sample covers (since the previous one), s.
    pub dt: Real,
}

/// What the filter can vouch for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Health {
    /// The filter has been aligned ([`Ekf::align`]).
    pub aligned: bool,
    /// A GPS position was fused within [`EkfConfig::position_timeout_s`].
    pub position_valid: bool,
    /// A barometer height was fused within [`EkfConfig::height_timeout_s`].
    pub height_valid: bool,
    /// A magnetometer sample was fused within [`EkfConfig::heading_timeout_s`].
    pub heading_valid: bool,
}

/// The latest innovations and test ratios of each fusion (for `estimator_status` logs), as
/// PX4's EKF2 reports them: a test ratio is ν² / (gate² S), the normalised innovation squared
/// over the gate's, so a measurement with a ratio above 1 is rejected. Unlike EKF2's, the
/// ratios are the latest fusion's, not low-pass filtered. NaN before the first fusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Innovations {
    /// GPS horizontal position innovation (x, y), m, at the latest fix.
    pub gps_position_m: [Real; 2],
    /// GPS velocity innovation (x, y, z), m/s, at the latest fix.
    pub gps_velocity_mps: [Real; 3],
    /// Barometer height innovation, m, at the latest sample.
    pub baro_m: Real,
    /// Magnetometer innovation (body x, y, z), µT, at the latest sample.
    pub mag_ut: [Real; 3],
    /// Largest test ratio of the GPS position components (EKF2's `pos_test_ratio`).
    pub position_test_ratio: Real,
    /// Largest test ratio of the GPS velocity components (`vel_test_ratio`).
    pub velocity_test_ratio: Real,
    /// Test ratio of the barometer height (`hgt_test_ratio`).
    pub height_test_ratio: Real,
    /// Largest test ratio of the magnetometer components (`hdg_test_ratio`).
    pub heading_test_ratio: Real,
}

impl Innovations {
    /// Every value NaN (no fusion yet).
    pub const NONE: Innovations = Innovations {
        gps_position_m: [Real::NAN; 2],
        gps_velocity_mps: [Real::NAN; 3],
        baro_m: Real::NAN,
        mag_ut: [Real::NAN; 3],
        position_test_ratio: Real::NAN,
        velocity_test_ratio: Real::NAN,
        height_test_ratio: Real::NAN,
        heading_test_ratio: Real::NAN,
    };
}

/// The error-state EKF of the module documentation.
#[derive(Clone, Debug)]
pub struct Ekf {
    cfg: EkfConfig,
    /// Filter time, s (the sum of the IMU samples' dt).
    time_s: Real,
    p: Vec3,
    v: Vec3,
    q: UnitQuaternion<Real>,
    bg: Vec3,
    ba: Vec3,
    cov: Mat15,
    /// Bias-corrected angular rate of the latest sample, rad/s.
    rate: Vec3,
    /// Samples since the last covariance prediction.
    pending: u32,
    /// Time since the last covariance prediction, s.
    pending_dt: Real,
    buffer: DelayBuffer,
    aligned: bool,
    last_gps_s: Real,
    last_baro_s: Real,
    last_heading_s: Real,
    /// Start of the current run of rejected GPS positions, s (None: the last was accepted).
    gps_rejected_since: Option<Real>,
    resets: u32,
    innovations: Innovations,
}

/// [v]ₓ, the skew matrix of the cross product.
fn skew(v: &Vec3) -> Matrix3<Real> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Ekf {
    /// An unaligned filter with tuning `cfg` ([`Ekf::align`] starts it).
    pub fn new(cfg: EkfConfig) -> Self {
        let mut f = Self {
            cfg,
            time_s: 0.0,
            p: Vec3::zeros(),
            v: Vec3::zeros(),
            q: UnitQuaternion::identity(),
            bg: Vec3::zeros(),
            ba: Vec3::zeros(),
            cov: Mat15::zeros(),
            rate: Vec3::zeros(),
            pending: 0,
            pending_dt: 0.0,
            buffer: DelayBuffer::new(),
            aligned: false,
            last_gps_s: Real::NEG_INFINITY,
            last_baro_s: Real::NEG_INFINITY,
            last_heading_s: Real::NEG_INFINITY,
            gps_rejected_since: None,
            resets: 0,
            innovations: Innovations::NONE,
        };
        f.cfg.covariance_every = f.cfg.covariance_every.max(1);
        f.reset_covariance();
        f
    }

    /// The tuning in use.
    pub fn config(&self) -> &EkfConfig {
        &self.cfg
    }

    fn reset_covariance(&mut self) {
        let s = self.cfg.initial_sigma;
        self.cov = Mat15::zeros();
        for (block, sigma) in [IP, IV, ITH, IBG, IBA].iter().zip(s) {
            for i in 0..3 {
                self.cov[(block + i, block + i)] = sigma * sigma;
            }
        }
    }

    /// Starts the filter at rest: roll and pitch from the specific force `accel` (m/s², body,
    /// the vehicle still), the gyro bias from the angular rate `gyro` (rad/s, body, the vehicle
    /// still: the gyro calibration at boot of ArduPilot's `INS_GYR_CAL`), heading from the
    /// magnetometer's body field `mag` (any unit), position `position` (m), zero velocity and
    /// accelerometer bias, the initial covariance. Pass means over the time on the pad: their
    /// noise then averages out. The position and the height count as just fused (the caller
    /// aligns on a fix and a barometer sample).
    ///
    /// The accelerometer bias is still unknown, and the levelling took it for a tilt: the tilt
    /// error is b_a/g, and the heading levelled with that tilt carries it too (2.2 times over
    /// at a 66° inclination). So the initial covariance correlates the attitude error with the
    /// accelerometer bias error, δθ = M δb_a (M the alignment's sensitivity to the specific
    /// force, taken by central differences), on top of the independent
    /// [`EkfConfig::initial_sigma`]: P_θθ = σ_θ² I + M P_ba Mᵀ, P_θ,ba = M P_ba (Groves,
    /// "Principles of GNSS, Inertial, and Multisensor Integrated Navigation Systems", 2nd ed.,
    /// § 14.2.4). Whatever later tells the bias (a manoeuvre, the magnetometer) then corrects
    /// the tilt and the heading with it.
    pub fn align(&mut self, accel: &Vec3, gyro: &Vec3, mag: &Vec3, position: &Vec3) {
        self.q = self.levelled_attitude(accel, mag);
        self.p = *position;
        self.v = Vec3::zeros();
        self.bg = if crate::math::vec_finite(gyro) {
            *gyro
        } else {
            Vec3::zeros()
        };
        self.ba = Vec3::zeros();
        self.reset_covariance();
        // M: ∂δθ/∂b_a, with the true attitude that of the unbiased force accel − b_a.
        let eps: Real = 0.01;
        let inv = self.q.inverse();
        let mut m = Matrix3::<Real>::zeros();
        for i in 0..3 {
            let mut d = Vec3::zeros();
            d[i] = eps;
            let plus = (self.levelled_attitude(&(accel - d), mag) * inv).scaled_axis();
            let minus = (self.levelled_attitude(&(accel + d), mag) * inv).scaled_axis();
            m.set_column(i, &((plus - minus) / (2.0 * eps)));
        }
        let p_ba = self.cov.fixed_view::<3, 3>(IBA, IBA).into_owned();
        let cross = m * p_ba;
        let tilt = self.cov.fixed_view::<3, 3>(ITH, ITH) + cross * m.transpose();
        self.cov.fixed_view_mut::<3, 3>(ITH, ITH).copy_from(&tilt);
        self.cov.fixed_view_mut::<3, 3>(ITH, IBA).copy_from(&cross);
        self.cov
            .fixed_view_mut::<3, 3>(IBA, ITH)
            .copy_from(&cross.transpose());
        self.condition();
        self.buffer.clear();
        self.buffer.push(self.time_s, self.p, self.v);
        self.aligned = true;
        self.last_gps_s = self.time_s;
        self.last_baro_s = self.time_s;
        self.last_heading_s = self.time_s;
        self.gps_rejected_since = None;
    }

    /// The attitude of the levelling: roll and pitch from the specific force `accel` at rest,
    /// yaw from the body field `mag` levelled with them.
    fn levelled_attitude(&self, accel: &Vec3, mag: &Vec3) -> UnitQuaternion<Real> {
        let roll = atan2(accel.y, accel.z);
        let pitch = atan2(-accel.x, sqrt(accel.y * accel.y + accel.z * accel.z));
        let yaw = self.heading_of(mag, roll, pitch);
        UnitQuaternion::from_euler_angles(roll, pitch, yaw)
    }

    /// The heading (rad) of the body field `mag` levelled with `roll` and `pitch` (rad).
    fn heading_of(&self, mag: &Vec3, roll: Real, pitch: Real) -> Real {
        let (sr, cr) = sin_cos(roll);
        let (sp, cp) = sin_cos(pitch);
        // Ry(θ) Rx(φ) m: the field in the yaw-only frame.
        let y1 = cr * mag.y - sr * mag.z;
        let z1 = sr * mag.y + cr * mag.z;
        let x2 = cp * mag.x + sp * z1;
        let b = &self.cfg.earth_field_ut;
        wrap_pi(atan2(b.y, b.x) - atan2(y1, x2))
    }

    /// One IMU sample: the nominal-state prediction, and the covariance prediction every
    /// [`EkfConfig::covariance_every`] samples. Samples with a non-finite or non-positive dt
    /// are ignored.
    pub fn predict(&mut self, imu: &ImuSample) {
        let dt = imu.dt;
        let usable = crate::math::valid_dt(dt)
            && crate::math::vec_finite(&imu.specific_force)
            && crate::math::vec_finite(&imu.angular_rate);
        if !usable {
            return;
        }
        let f = imu.specific_force - self.ba;
        let w = imu.angular_rate - self.bg;
        self.rate = w;
        let r = self.q.to_rotation_matrix().into_inner();
        let f_world = r * f;
        let a = f_world + Vec3::new(0.0, 0.0, -self.cfg.gravity_mps2);
        self.p += self.v * dt + a * (0.5 * dt * dt);
        self.v += a * dt;
        self.q *= UnitQuaternion::from_scaled_axis(w * dt);
        self.time_s += dt;
        self.pending += 1;
        self.pending_dt += dt;
        if self.pending >= self.cfg.covariance_every {
            self.predict_covariance(&r, &f_world);
            self.buffer.push(self.time_s, self.p, self.v);
        }
    }

    fn predict_covariance(&mut self, r: &Matrix3<Real>, f_world: &Vec3) {
        let dt = self.pending_dt;
        self.pending = 0;
        self.pending_dt = 0.0;
        let mut fm = Mat15::identity();
        let i3 = Matrix3::<Real>::identity();
        fm.fixed_view_mut::<3, 3>(IP, IV).copy_from(&(i3 * dt));
        fm.fixed_view_mut::<3, 3>(IV, ITH)
            .copy_from(&(-skew(f_world) * dt));
        fm.fixed_view_mut::<3, 3>(IV, IBA).copy_from(&(-r * dt));
        fm.fixed_view_mut::<3, 3>(ITH, IBG).copy_from(&(-r * dt));
        let mut cov = fm * self.cov * fm.transpose();
        let c = &self.cfg;
        let q = [
            (IV, c.accel_noise),
            (ITH, c.gyro_noise),
            (IBG, c.gyro_bias_walk),
            (IBA, c.accel_bias_walk),
        ];
        for (block, density) in q {
            for i in 0..3 {
                cov[(block + i, block + i)] += density * density * dt;
            }
        }
        self.cov = cov;
        self.condition();
    }

    /// Keeps P symmetric with a diagonal ≥ [`P_MIN`].
    fn condition(&mut self) {
        for i in 0..N_ERR {
            for j in (i + 1)..N_ERR {
                let m = 0.5 * (self.cov[(i, j)] + self.cov[(j, i)]);
                self.cov[(i, j)] = m;
                self.cov[(j, i)] = m;
            }
            // Also replaces a NaN.
            if self.cov[(i, i)].is_nan() || self.cov[(i, i)] < P_MIN {
                self.cov[(i, i)] = P_MIN;
            }
        }
    }

    /// Normalised innovation squared ν² / (h P hᵀ + r) of a unit row at `index`.
    fn nis(&self, index: usize, innovation: Real, r: Real) -> Real {
        innovation * innovation / (self.cov[(index, index)] + r)
    }

    /// One scalar update with row `h`, innovation ν and noise variance r; returns the error
    /// state's correction (already applied to the covariance, not to the state).
    fn scalar_update(&mut self, h: &Vec15, innovation: Real, r: Real) -> Vec15 {
        let ph = self.cov * h;
        let s = h.dot(&ph) + r;
        if !(s.is_finite() && s > 0.0) {
            return Vec15::zeros();
        }
        let k = ph / s;
        self.cov -= k * ph.transpose();
        self.condition();
        k * innovation
    }

    /// Adds the error state `dx` to the nominal state.
    fn inject(&mut self, dx: &Vec15) {
        let dp = dx.fixed_rows::<3>(IP).into_owned();
        let dv = dx.fixed_rows::<3>(IV).into_owned();
        self.p += dp;
        self.v += dv;
        self.buffer.shift(&dp, &dv);
        let dth = dx.fixed_rows::<3>(ITH).into_owned();
        self.q = UnitQuaternion::from_scaled_axis(dth) * self.q;
        self.bg += dx.fixed_rows::<3>(IBG);
        self.ba += dx.fixed_rows::<3>(IBA);
    }

    fn unit(index: usize) -> Vec15 {
        let mut h = Vec15::zeros();
        h[index] = 1.0;
        h
    }

    /// Fuses a GPS fix measured `age_s` seconds ago (s, ≥ 0): horizontal position `position_xy`
    /// (m) and velocity `velocity` (m/s, world ENU). Returns whether the position was fused.
    /// Ignored before alignment.
    pub fn fuse_gps(&mut self, position_xy: [Real; 2], velocity: &Vec3, age_s: Real) -> bool {
        if !self.aligned || !position_xy.iter().all(|x| x.is_finite()) {
            return false;
        }
        let t_meas = self.time_s - age_s.max(0.0);
        let Some((p_then, v_then)) = self.buffer.at(t_meas) else {
            return false;
        };
        let rp = self.cfg.gps_position_noise_m * self.cfg.gps_position_noise_m;
        let rv = self.cfg.gps_velocity_noise_mps * self.cfg.gps_velocity_noise_mps;
        let g2 = self.cfg.gate_sigma * self.cfg.gate_sigma;
        let nu_p = [position_xy[0] - p_then.x, position_xy[1] - p_then.y];
        let ratio_p = self.nis(IP, nu_p[0], rp).max(self.nis(IP + 1, nu_p[1], rp)) / g2;
        self.innovations.gps_position_m = nu_p;
        self.innovations.position_test_ratio = ratio_p;
        let pos_ok = (0..2).all(|i| self.nis(IP + i, nu_p[i], rp) <= g2);
        if pos_ok {
            for (i, nu) in nu_p.iter().enumerate() {
                // The innovation of the second axis is re-read after the first's correction.
                let nu = if i == 0 {
                    *nu
                } else {
                    position_xy[1] - self.buffer.at(t_meas).map_or(p_then.y, |s| s.0.y)
                };
                let dx = self.scalar_update(&Self::unit(IP + i), nu, rp);
                self.inject(&dx);
            }
            self.last_gps_s = self.time_s;
            self.gps_rejected_since = None;
        } else {
            let since = *self.gps_rejected_since.get_or_insert(self.time_s);
            if self.time_s - since > self.cfg.gps_reset_after_s {
                self.reset_to_gps(position_xy, velocity, &p_then);
                return true;
            }
        }
        if velocity.iter().all(|x| x.is_finite()) {
            let nu_v = [
                velocity.x - v_then.x,
                velocity.y - v_then.y,
                velocity.z - v_then.z,
            ];
            self.innovations.gps_velocity_mps = nu_v;
            self.innovations.velocity_test_ratio =
                (0..3).fold(0.0, |m: Real, i| m.max(self.nis(IV + i, nu_v[i], rv))) / g2;
            if (0..3).all(|i| self.nis(IV + i, nu_v[i], rv) <= g2) {
                for i in 0..3 {
                    let now = self.buffer.at(t_meas).map_or(v_then, |s| s.1);
                    let dx = self.scalar_update(&Self::unit(IV + i), velocity[i] - now[i], rv);
                    self.inject(&dx);
                }
            }
        }
        pos_ok
    }

    /// Position and velocity reset to a GPS fix after a gross jump; their covariance to the
    /// fix's.
    fn reset_to_gps(&mut self, position_xy: [Real; 2], velocity: &Vec3, p_then: &Vec3) {
        let dp = Vec3::new(position_xy[0] - p_then.x, position_xy[1] - p_then.y, 0.0);
        let dv = if velocity.iter().all(|x| x.is_finite()) {
            velocity - self.v
        } else {
            Vec3::zeros()
        };
        self.p += dp;
        self.v += dv;
        self.buffer.shift(&dp, &dv);
        let rp = self.cfg.gps_position_noise_m * self.cfg.gps_position_noise_m;
        let rv = self.cfg.gps_velocity_noise_mps * self.cfg.gps_velocity_noise_mps;
        for i in 0..6 {
            for j in 0..N_ERR {
                self.cov[(i, j)] = 0.0;
                self.cov[(j, i)] = 0.0;
            }
        }
        for i in 0..3 {
            self.cov[(IP + i, IP + i)] = rp;
            self.cov[(IV + i, IV + i)] = rv;
        }
        self.last_gps_s = self.time_s;
        self.gps_rejected_since = None;
        self.resets += 1;
    }

    /// Fuses a barometric height `z_m` (m, up, no latency). Returns whether it passed the gate.
    pub fn fuse_baro(&mut self, z_m: Real) -> bool {
        if !self.aligned || !z_m.is_finite() {
            return false;
        }
        let r = self.cfg.baro_noise_m * self.cfg.baro_noise_m;
        let nu = z_m - self.p.z;
        let g2 = self.cfg.gate_sigma * self.cfg.gate_sigma;
        self.innovations.baro_m = nu;
        self.innovations.height_test_ratio = self.nis(IP + 2, nu, r) / g2;
        if self.nis(IP + 2, nu, r) > g2 {
            return false;
        }
        let dx = self.scalar_update(&Self::unit(IP + 2), nu, r);
        self.inject(&dx);
        self.last_baro_s = self.time_s;
        true
    }

    /// Fuses the magnetometer's body field `mag` (µT, hard iron removed) as a 3-axis vector
    /// against Rᵀ B ([`EkfConfig::earth_field_ut`]); gated as a whole. Returns whether it was
    /// fused.
    pub fn fuse_mag(&mut self, mag: &Vec3) -> bool {
        if !self.aligned || !crate::math::vec_finite(mag) {
            return false;
        }
        let b = self.cfg.earth_field_ut;
        let r = self.cfg.mag_noise_ut * self.cfg.mag_noise_ut;
        let g2 = self.cfg.gate_sigma * self.cfg.gate_sigma;
        // Rows: h = Rᵀ B, and along a world-frame rotation δθ, Rᵀ Exp(−δθ) B ≈ h + Rᵀ [B]ₓ δθ.
        let rows = |q: &UnitQuaternion<Real>| {
            let rt = q.to_rotation_matrix().into_inner().transpose();
            (rt * b, rt * skew(&b))
        };
        let (h0, jac) = rows(&self.q);
        let mut ratio: Real = 0.0;
        for i in 0..3 {
            let mut h = Vec15::zeros();
            for j in 0..3 {
                h[ITH + j] = jac[(i, j)];
            }
            let nu = mag[i] - h0[i];
            self.innovations.mag_ut[i] = nu;
            ratio = ratio.max(nu * nu / (h.dot(&(self.cov * h)) + r) / g2);
        }
        self.innovations.heading_test_ratio = ratio;
        if ratio > 1.0 {
            return false;
        }
        for i in 0..3 {
            let (h0, jac) = rows(&self.q);
            let mut h = Vec15::zeros();
            for j in 0..3 {
                h[ITH + j] = jac[(i, j)];
            }
            let dx = self.scalar_update(&h, mag[i] - h0[i], r);
            self.inject(&dx);
        }
        self.last_heading_s = self.time_s;
        true
    }

    /// The filter's health now.
    pub fn health(&self) -> Health {
        let t = self.time_s;
        let c = &self.cfg;
        Health {
            aligned: self.aligned,
            position_valid: self.aligned && t - self.last_gps_s <= c.position_timeout_s,
            height_valid: self.aligned && t - self.last_baro_s <= c.height_timeout_s,
            heading_valid: self.aligned && t - self.last_heading_s <= c.heading_timeout_s,
        }
    }

    /// The controller's [`Estimate`]: position, velocity, Euler angles (Z-Y-X of eq. 1) and
    /// their rates (from the bias-corrected gyro). `position_valid` is the health's position
    /// and heading (a position mode needs both), `altitude_valid` its height.
    pub fn estimate(&self) -> Estimate {
        let (roll, pitch, yaw) = self.q.euler_angles();
        let (sr, cr) = sin_cos(roll);
        let cp = cos(pitch);
        let tp = crate::math::tan(pitch);
        let w = &self.rate;
        let qr = w.y * sr + w.z * cr;
        let euler_rate = Vec3::new(
            w.x + qr * tp,
            w.y * cr - w.z * sr,
            if crate::math::abs(cp) > 1e-6 {
                qr / cp
            } else {
                0.0
            },
        );
        let h = self.health();
        Estimate {
            position: self.p,
            velocity: self.v,
            euler: Vec3::new(roll, pitch, yaw),
            euler_rate,
            position_valid: h.position_valid && h.heading_valid,
            altitude_valid: h.height_valid,
        }
    }

    /// Filter time, s.
    pub fn time_s(&self) -> Real {
        self.time_s
    }

    /// The attitude, body to world.
    pub fn attitude(&self) -> &UnitQuaternion<Real> {
        &self.q
    }

    /// The gyro bias, rad/s, and the accelerometer bias, m/s² (body).
    pub fn biases(&self) -> (Vec3, Vec3) {
        (self.bg, self.ba)
    }

    /// The error-state covariance (order δp, δv, δθ, δb_g, δb_a).
    pub fn covariance(&self) -> &SMatrix<Real, N_ERR, N_ERR> {
        &self.cov
    }

    /// The latest innovations and test ratios of each fusion ([`Innovations`]).
    pub fn innovations(&self) -> &Innovations {
        &self.innovations
    }

    /// Position and velocity resets on a gross GPS jump so far.
    pub fn gps_resets(&self) -> u32 {
        self.resets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Real = 9.81;
    const DT: Real = 1e-3;

    /// At rest, level, facing east: f = (0, 0, g), ω = 0.
    fn still() -> ImuSample {
        ImuSample {
            specific_force: Vec3::new(0.0, 0.0, G),
            angular_rate: Vec3::zeros(),
            dt: DT,
        }
    }

    /// The field of magnetic north = true north, inclined down: (0, 20, −45) µT in ENU, seen
    /// level facing east.
    fn mag_level_east() -> Vec3 {
        Vec3::new(0.0, 20.0, -45.0)
    }

    fn aligned() -> Ekf {
        let mut f = Ekf::new(EkfConfig::default());
        f.align(
            &still().specific_force,
            &Vec3::zeros(),
            &mag_level_east(),
            &Vec3::new(1.0, 2.0, 0.0),
        );
        f
    }

    /// P is symmetric, finite, and positive definite (Cholesky succeeds).
    fn assert_healthy_covariance(f: &Ekf) {
        let p = f.covariance();
        assert!(p.iter().all(|x| x.is_finite()), "non-finite P");
        assert_eq!(*p, p.transpose(), "asymmetric P");
        assert!(p.cholesky().is_some(), "P not positive definite");
    }

    #[test]
    fn alignment_reads_tilt_from_gravity_and_heading_from_the_field() {
        let q = UnitQuaternion::from_euler_angles(0.1, -0.05, 0.7);
        let r = q.to_rotation_matrix().into_inner();
        let f_body = r.transpose() * Vec3::new(0.0, 0.0, G);
        let m_body = r.transpose() * mag_level_east();
        let mut f = Ekf::new(EkfConfig::default());
        f.align(&f_body, &Vec3::zeros(), &m_body, &Vec3::zeros());
        let (roll, pitch, yaw) = f.attitude().euler_angles();
        assert!(
            (roll - 0.1).abs() < 1e-5 && (pitch + 0.05).abs() < 1e-5,
            "{roll} {pitch}"
        );
        assert!((yaw - 0.7).abs() < 1e-5, "{yaw}");
    }

    #[test]
    fn alignment_correlates_the_attitude_with_the_accelerometer_bias() {
        // Level, facing east: a bias b along the nose reads as a pitch of b/g (a rotation
        // about the world y axis), one to the left as a roll of −b/g, and the heading levelled
        // with that pitch is off by tan(66°) = 2.25 times as much (the field's inclination).
        let f = aligned();
        let p = f.covariance();
        let s2 = 0.05 * 0.05;
        let tol = 0.02 * s2 / G;
        assert!(
            (p[(ITH + 1, IBA)] - s2 / G).abs() < tol,
            "{}",
            p[(ITH + 1, IBA)]
        );
        assert!(
            (p[(ITH, IBA + 1)] + s2 / G).abs() < tol,
            "{}",
            p[(ITH, IBA + 1)]
        );
        let ratio = p[(ITH + 2, IBA)] / p[(ITH + 1, IBA)];
        assert!((ratio.abs() - 2.25).abs() < 0.05, "{ratio}");
        // The vertical bias does not tilt.
        assert!(p[(ITH, IBA + 2)].abs() < tol && p[(ITH + 1, IBA + 2)].abs() < tol);
        assert_healthy_covariance(&f);
    }

    #[test]
    fn alignment_takes_the_still_gyro_rate_as_its_bias() {
        let mut f = Ekf::new(EkfConfig::default());
        let bias = Vec3::new(0.002, -0.0015, 0.001);
        f.align(
            &still().specific_force,
            &bias,
            &mag_level_east(),
            &Vec3::zeros(),
        );
        assert_eq!(f.biases().0, bias);
        // Predicting from the biased gyro then keeps the attitude.
        for _ in 0..10_000 {
            f.predict(&ImuSample {
                angular_rate: bias,
                ..still()
            });
        }
        assert!(f.estimate().euler.norm() < 1e-6, "{}", f.estimate().euler);
    }

    #[test]
    fn a_static_imu_keeps_the_state() {
        let mut f = aligned();
        for _ in 0..10_000 {
            f.predict(&still());
        }
        let e = f.estimate();
        assert!(
            (e.position - Vec3::new(1.0, 2.0, 0.0)).norm() < 1e-6,
            "{}",
            e.position
        );
        assert!(e.velocity.norm() < 1e-6, "{}", e.velocity);
        assert!(e.euler.norm() < 1e-6, "{}", e.euler);
        assert_healthy_covariance(&f);
    }

    #[test]
    fn the_covariance_stays_symmetric_positive_and_finite_through_a_gps_dropout() {
        let mut f = aligned();
        let pos0 = Vec3::new(1.0, 2.0, 0.0);
        for k in 0..30_000 {
            let t = k as Real * DT;
            f.predict(&still());
            let dropout = (10.0..20.0).contains(&t);
            if k % 100 == 0 && !dropout {
                f.fuse_gps([pos0.x, pos0.y], &Vec3::zeros(), 0.05);
            }
            if k % 20 == 0 {
                f.fuse_baro(0.0);
                f.fuse_mag(&mag_level_east());
            }
            if k % 250 == 0 {
                assert_healthy_covariance(&f);
            }
            if (10.6..20.0).contains(&t) {
                assert!(!f.health().position_valid, "position valid at {t}");
                assert!(f.health().height_valid && f.health().heading_valid);
            }
        }
        assert!(f.health().position_valid);
        // The horizontal variance grew during the dropout and shrank after it.
        assert!(f.covariance()[(0, 0)] < 0.1, "{}", f.covariance()[(0, 0)]);
    }

    #[test]
    fn gps_fusion_converges_from_a_wrong_start() {
        let mut f = Ekf::new(EkfConfig::default());
        // Aligned 1 m off in x and with a 0.3 m/s velocity error to remove.
        f.align(
            &still().specific_force,
            &Vec3::zeros(),
            &mag_level_east(),
            &Vec3::new(1.0, -0.5, 0.0),
        );
        f.v = Vec3::new(0.3, 0.0, 0.0);
        for k in 0..20_000 {
            f.predict(&still());
            if k % 100 == 0 {
                f.fuse_gps([0.0, 0.0], &Vec3::zeros(), 0.0);
            }
            if k % 20 == 0 {
                f.fuse_baro(0.0);
            }
        }
        let e = f.estimate();
        assert!(e.position.norm() < 0.02, "{}", e.position);
        assert!(e.velocity.norm() < 0.01, "{}", e.velocity);
        assert!(f.covariance()[(0, 0)] < 0.05);
        assert_healthy_covariance(&f);
    }

    #[test]
    fn test_ratios_are_below_one_for_consistent_fixes_and_above_for_a_jump() {
        let mut f = aligned();
        assert!(f.innovations().position_test_ratio.is_nan());
        for k in 0..2_000 {
            f.predict(&still());
            if k % 100 == 0 {
                f.fuse_gps([1.0, 2.0], &Vec3::zeros(), 0.0);
                f.fuse_baro(0.0);
                f.fuse_mag(&mag_level_east());
            }
        }
        let i = *f.innovations();
        for r in [
            i.position_test_ratio,
            i.velocity_test_ratio,
            i.height_test_ratio,
            i.heading_test_ratio,
        ] {
            assert!((0.0..1.0).contains(&r), "{i:?}");
        }
        f.predict(&still());
        assert!(!f.fuse_gps([21.0, 2.0], &Vec3::zeros(), 0.0));
        assert!(f.innovations().position_test_ratio > 1.0);
        assert!((f.innovations().gps_position_m[0] - 20.0).abs() < 0.1);
    }

    #[test]
    fn a_gross_gps_jump_is_gated_then_resets_the_position() {
        let mut f = aligned();
        for k in 0..5_000 {
            f.predict(&still());
            if k % 100 == 0 {
                f.fuse_gps([1.0, 2.0], &Vec3::zeros(), 0.0);
            }
        }
        assert_eq!(f.gps_resets(), 0);
        let mut accepted_early = false;
        for k in 0..3_000 {
            f.predict(&still());
            if k % 100 == 0 {
                let fused = f.fuse_gps([51.0, 2.0], &Vec3::zeros(), 0.0);
                accepted_early |= fused && k < 900;
            }
        }
        assert!(!accepted_early, "the jump passed the gate");
        assert_eq!(f.gps_resets(), 1);
        assert!((f.estimate().position.x - 51.0).abs() < 0.1);
        assert_healthy_covariance(&f);
    }
}
