//! The IMU model: body-frame specific force and angular rate with white noise, a bias and a
//! bias random walk (`[sensors.imu]`'s raw fields; defaults of the ICM-42688-P datasheet).
//!
//! The true values are those the plant actually went through between two samples: with the
//! true states at t₀ and t₁ = t₀ + Δt, the acceleration a = (v₁ − v₀)/Δt, the specific force
//! f = R₀ᵀ (a − g) (g = (0, 0, −gravity), R₀ the attitude at t₀) and the angular rate
//! ω = Log(R₀ᵀ R₁)/Δt. A filter integrating them exactly recovers the plant's motion, so the
//! estimate's error is the sensors' and the filter's, not a model mismatch. Per sample, with a
//! density n, the white noise has the standard deviation n/√Δt, and the bias walks by
//! N(0, (w √Δt)²) for a walk w.

use nalgebra::{Rotation3, Vector3};
use rand_chacha::ChaCha8Rng;
use supertwist_control::nav::ImuSample;
use supertwist_control::Vec3;
use supertwist_model::State;

use crate::scenario::ImuSection;
use crate::sensors::gauss;

/// The raw IMU of `[sensors.imu]`; one sample per call, allocation-free.
#[derive(Clone, Debug)]
pub struct ImuModel {
    cfg: ImuSection,
    gravity: f64,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    previous: Option<(f64, Vector3<f64>, Rotation3<f64>)>,
    rng: ChaCha8Rng,
}

/// The attitude of a state's Euler angles (Z-Y-X of eq. 1), body to world.
pub fn rotation_of(state: &State) -> Rotation3<f64> {
    Rotation3::from_euler_angles(state.euler.x, state.euler.y, state.euler.z)
}

impl ImuModel {
    /// The IMU of `cfg` in a world of gravity `gravity` (m/s²), drawing from `rng`.
    pub fn new(cfg: &ImuSection, gravity: f64, rng: ChaCha8Rng) -> Self {
        Self {
            cfg: cfg.clone(),
            gravity,
            gyro_bias: Vector3::from(cfg.gyro_bias_rads),
            accel_bias: Vector3::from(cfg.accel_bias_mps2),
            previous: None,
            rng,
        }
    }

    /// The current biases: gyro rad/s, accelerometer m/s² (body).
    pub fn biases(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.gyro_bias, self.accel_bias)
    }

    /// The mean specific force a still vehicle in `truth`'s attitude measures over
    /// `average_s` seconds (≥ 1 ms), with the bias and the white noise of that mean
    /// (density / √average_s), m/s² (for the filter's alignment).
    pub fn at_rest(&mut self, truth: &State, average_s: f64) -> Vec3 {
        let f = rotation_of(truth).transpose() * Vector3::new(0.0, 0.0, self.gravity);
        let s = self.cfg.accel_noise_density / average_s.max(1e-3).sqrt();
        let r = &mut self.rng;
        Vec3::new(
            f.x + self.accel_bias.x + gauss(r, s),
            f.y + self.accel_bias.y + gauss(r, s),
            f.z + self.accel_bias.z + gauss(r, s),
        )
    }

    /// The mean angular rate a still vehicle measures over `average_s` seconds (≥ 1 ms): the
    /// gyro bias with the white noise of that mean (density / √average_s), rad/s (for the
    /// filter's alignment).
    pub fn gyro_at_rest(&mut self, average_s: f64) -> Vec3 {
        let s = self.cfg.gyro_noise_density / average_s.max(1e-3).sqrt();
        let r = &mut self.rng;
        Vec3::new(
            self.gyro_bias.x + gauss(r, s),
            self.gyro_bias.y + gauss(r, s),
            self.gyro_bias.z + gauss(r, s),
        )
    }

    /// The sample covering the motion from the previous call to this one (at `t_s`, s, with
    /// the true state `truth`); `None` at the first call or when time did not advance.
    pub fn sample(&mut self, t_s: f64, truth: &State) -> Option<ImuSample> {
        let r1 = rotation_of(truth);
        let prev = self.previous.replace((t_s, truth.velocity, r1));
        let (t0, v0, r0) = prev?;
        let dt = t_s - t0;
        if dt <= 0.0 {
            return None;
        }
        let a = (truth.velocity - v0) / dt;
        let f = r0.transpose() * (a + Vector3::new(0.0, 0.0, self.gravity));
        let w = (r0.transpose() * r1).scaled_axis() / dt;
        let c = &self.cfg;
        let sqrt_dt = dt.sqrt();
        let r = &mut self.rng;
        for k in 0..3 {
            self.gyro_bias[k] += gauss(r, c.gyro_bias_walk * sqrt_dt);
            self.accel_bias[k] += gauss(r, c.accel_bias_walk * sqrt_dt);
        }
        let (sg, sa) = (
            c.gyro_noise_density / sqrt_dt,
            c.accel_noise_density / sqrt_dt,
        );
        let mut specific_force = Vec3::zeros();
        let mut angular_rate = Vec3::zeros();
        for k in 0..3 {
            specific_force[k] = f[k] + self.accel_bias[k] + gauss(r, sa);
            angular_rate[k] = w[k] + self.gyro_bias[k] + gauss(r, sg);
        }
        Some(ImuSample {
            specific_force,
            angular_rate,
            dt,
        })
    }
}
