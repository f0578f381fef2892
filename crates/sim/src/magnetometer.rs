//! The magnetometer model: body field = Rᵀ B + hard iron + white noise, sampled at its rate
//! (`[sensors.mag]`).

use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use supertwist_control::Vec3;
use supertwist_model::State;

use crate::imu::rotation_of;
use crate::scenario::MagSection;
use crate::sensors::{gauss, T_EPS};

/// The magnetometer of `[sensors.mag]`; allocation-free.
#[derive(Clone, Debug)]
pub struct MagModel {
    cfg: MagSection,
    period_s: f64,
    next_s: f64,
    n: u64,
    rng: ChaCha8Rng,
}

impl MagModel {
    /// The magnetometer of `cfg`, drawing from `rng`.
    pub fn new(cfg: &MagSection, rng: ChaCha8Rng) -> Self {
        Self {
            cfg: cfg.clone(),
            period_s: if cfg.rate_hz > 0.0 {
                1.0 / cfg.rate_hz
            } else {
                0.0
            },
            next_s: 0.0,
            n: 0,
            rng,
        }
    }

    /// The direction of the horizontal field in the world frame, rad, ENU (what the filter
    /// needs to turn a body field into a heading).
    pub fn field_heading_rad(&self) -> f64 {
        self.cfg.field_ut[1].atan2(self.cfg.field_ut[0])
    }

    /// The horizontal field strength, µT.
    pub fn horizontal_field_ut(&self) -> f64 {
        self.cfg.field_ut[0].hypot(self.cfg.field_ut[1])
    }

    /// One body-field measurement of `truth`, µT.
    pub fn measure(&mut self, truth: &State) -> Vec3 {
        self.noisy_field(truth, self.cfg.noise_ut)
    }

    /// The body field in `truth`'s attitude plus the hard-iron offset and white noise of
    /// standard deviation `sigma` µT per axis.
    fn noisy_field(&mut self, truth: &State, sigma: f64) -> Vec3 {
        let b = rotation_of(truth).transpose() * Vector3::from(self.cfg.field_ut);
        let h = self.cfg.hard_iron_ut;
        let r = &mut self.rng;
        Vec3::new(
            b.x + h[0] + gauss(r, sigma),
            b.y + h[1] + gauss(r, sigma),
            b.z + h[2] + gauss(r, sigma),
        )
    }

    /// The mean body field a still vehicle in `truth`'s attitude measures over `average_s`
    /// seconds, with the white noise of that mean (noise / √(samples), at least one sample),
    /// µT (for the filter's alignment).
    pub fn at_rest(&mut self, truth: &State, average_s: f64) -> Vec3 {
        let n = (self.cfg.rate_hz * average_s).max(1.0);
        self.noisy_field(truth, self.cfg.noise_ut / n.sqrt())
    }

    /// A measurement if one is due at `t_s` (s), at the rate's instants n / rate.
    pub fn sample(&mut self, t_s: f64, truth: &State) -> Option<Vec3> {
        if self.next_s > t_s + T_EPS {
            return None;
        }
        if self.period_s > 0.0 {
            while self.next_s <= t_s + T_EPS {
                self.n += 1;
                self.next_s = self.n as f64 * self.period_s;
            }
        }
        Some(self.measure(truth))
    }
}
