//! A small test plant: the Euler-angle double integrators of eq. (7) (M(Θ) = I) with Coriolis
//! and gyroscopic terms as `docs/conventions.md`, plus the translation of eq. (7) (thrust along
//! R(Θ) e3, gravity, a disturbance force), driven by rotor speeds
//! through the *true* parameters. Written here, not taken from the model crate, so that the
//! control crate's tests stand alone.
#![allow(dead_code)]

use supertwist_control::{Estimate, NominalParams, Real, Vec3};

/// The plant's true parameters and state.
pub struct Plant {
    /// True vehicle parameters (may differ from the controller's nominal ones).
    pub p: NominalParams,
    /// (φ, θ, ψ), rad.
    pub euler: Vec3,
    /// (φ̇, θ̇, ψ̇), rad/s.
    pub rate: Vec3,
    /// Horizontal position (x, y), m.
    pub xy: [Real; 2],
    /// Horizontal velocity, m/s.
    pub vxy: [Real; 2],
    /// Altitude z, m.
    pub z: Real,
    /// Climb rate, m/s.
    pub vz: Real,
    /// External disturbance torque, N m.
    pub torque_dist: Vec3,
    /// External disturbance force (world frame), N.
    pub force_dist: Vec3,
}

impl Plant {
    /// At rest, level, at altitude `z`.
    pub fn new(p: NominalParams, z: Real) -> Self {
        Self {
            p,
            euler: Vec3::zeros(),
            rate: Vec3::zeros(),
            xy: [0.0; 2],
            vxy: [0.0; 2],
            z,
            vz: 0.0,
            torque_dist: Vec3::zeros(),
            force_dist: Vec3::zeros(),
        }
    }

    /// The estimate the controller sees (perfect).
    pub fn estimate(&self) -> Estimate {
        Estimate {
            position: Vec3::new(self.xy[0], self.xy[1], self.z),
            velocity: Vec3::new(self.vxy[0], self.vxy[1], self.vz),
            euler: self.euler,
            euler_rate: self.rate,
            position_valid: true,
            altitude_valid: true,
        }
    }

    /// Advances `dt` with rotor speeds `w` held, in `n` semi-implicit Euler substeps.
    pub fn step(&mut self, w: &[Real; 4], dt: Real, n: usize) {
        let p = &self.p;
        let f = w.map(|x| p.thrust_coeff * x * x);
        let u1 = f.iter().sum::<Real>();
        let u2 = p.arm_length * (f[3] - f[1]);
        let u3 = p.arm_length * (f[2] - f[0]);
        let u4 = p.torque_coeff * (-w[0] * w[0] + w[1] * w[1] - w[2] * w[2] + w[3] * w[3]);
        let wr = w[0] - w[1] + w[2] - w[3];
        let h = dt / n as Real;
        for _ in 0..n {
            let (pd, td, yd) = (self.rate.x, self.rate.y, self.rate.z);
            let acc = Vec3::new(
                (u2 + (p.iyy - p.izz) * td * yd - p.rotor_inertia * td * wr + self.torque_dist.x)
                    / p.ixx,
                (u3 + (p.izz - p.ixx) * pd * yd + p.rotor_inertia * pd * wr + self.torque_dist.y)
                    / p.iyy,
                (u4 + (p.ixx - p.iyy) * pd * td + self.torque_dist.z) / p.izz,
            );
            let (sf, cf) = (self.euler.x.sin(), self.euler.x.cos());
            let (st, ct) = (self.euler.y.sin(), self.euler.y.cos());
            let (sp, cp) = (self.euler.z.sin(), self.euler.z.cos());
            let thrust_axis = Vec3::new(sf * sp + cf * st * cp, -sf * cp + cf * st * sp, cf * ct);
            let a_lin = (thrust_axis * u1 + self.force_dist) / p.mass - Vec3::z() * p.gravity;
            self.rate += acc * h;
            self.euler += self.rate * h;
            for i in 0..2 {
                self.vxy[i] += a_lin[i] * h;
                self.xy[i] += self.vxy[i] * h;
            }
            self.vz += a_lin.z * h;
            self.z += self.vz * h;
        }
    }
}

/// True parameters 15 % off the nominal ones (heavier, more inertia, weaker rotors, less J).
pub fn perturbed(p: &NominalParams) -> NominalParams {
    NominalParams {
        mass: p.mass * 1.15,
        ixx: p.ixx * 1.15,
        iyy: p.iyy * 1.15,
        izz: p.izz * 1.15,
        rotor_inertia: p.rotor_inertia * 0.85,
        thrust_coeff: p.thrust_coeff * 0.95,
        torque_coeff: p.torque_coeff * 1.1,
        ..*p
    }
}

/// The default configuration with the paper's attitude law: this plant's rotors follow their
/// commands at once, and the default law's motor lead, which inverts a 50 rad/s motor, would
/// over-lead them (`crates/control/src/motor_lead.rs`, # Limits).
pub fn ideal_motor_config() -> supertwist_control::ControllerConfig {
    supertwist_control::ControllerConfig {
        attitude_law: supertwist_control::AttitudeLaw::Paper,
        ..supertwist_control::ControllerConfig::default()
    }
}
