//! Test support: a small rigid-body quadrotor plant (eq. 5 and eq. 8 without drag, Euler-angle
//! rotational dynamics with the Coriolis terms, a flat ground at z = 0) closed around the
//! [`Controller`]. The `model` crate is not a dependency of `control`, so the tests carry this.
#![allow(dead_code)]

use supertwist_control::{
    math, Controller, ControllerConfig, Estimate, Events, FlightMode, Inputs, NominalParams, Real,
    Sticks, Telemetry, Vec3,
};

/// One closed-loop step as the tests see it: the controller's command and events, and its
/// telemetry pulled right after the update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// Rotor-speed commands, rad/s.
    pub rotor_speed_cmd: [Real; 4],
    /// Events of the update.
    pub events: Events,
    /// Telemetry after the update.
    pub telemetry: Telemetry,
}

/// One controller update and the telemetry after it.
pub fn update(ctl: &mut Controller, inputs: &Inputs) -> Output {
    let cmd = ctl.update(inputs);
    Output {
        rotor_speed_cmd: cmd.rotor_speed_cmd,
        events: cmd.events,
        telemetry: ctl.telemetry(),
    }
}

/// The default configuration with the paper's attitude law: this plant's rotors follow their
/// commands at once, and the default law's motor lead, which inverts a 50 rad/s motor, would
/// over-lead them (`crates/control/src/motor_lead.rs`, # Limits).
pub fn ideal_motor_config() -> ControllerConfig {
    ControllerConfig {
        attitude_law: supertwist_control::AttitudeLaw::Paper,
        ..ControllerConfig::default()
    }
}

/// Control and plant step, s (the paper's 1 ms).
pub const DT: Real = 0.001;

/// The plant: position, velocity (world ENU), Euler angles and their rates.
#[derive(Clone, Copy, Debug)]
pub struct Plant {
    pub pos: Vec3,
    pub vel: Vec3,
    pub euler: Vec3,
    pub rate: Vec3,
    pub p: NominalParams,
    /// Extra world acceleration (a wind force over the mass), m/s².
    pub disturbance: Vec3,
}

impl Plant {
    pub fn at_rest(pos: Vec3) -> Self {
        Self {
            pos,
            vel: Vec3::zeros(),
            euler: Vec3::zeros(),
            rate: Vec3::zeros(),
            p: NominalParams::default(),
            disturbance: Vec3::zeros(),
        }
    }

    /// U1..U4 of rotor speeds, eq. (5) with the conventions' yaw sign.
    pub fn forces(&self, w: &[Real; 4]) -> [Real; 4] {
        let f = w.map(|w| self.p.thrust_coeff * w * w);
        let c = self.p.torque_coeff;
        [
            f.iter().sum(),
            self.p.arm_length * (f[3] - f[1]),
            self.p.arm_length * (f[2] - f[0]),
            c * (-w[0] * w[0] + w[1] * w[1] - w[2] * w[2] + w[3] * w[3]),
        ]
    }

    pub fn step(&mut self, w: &[Real; 4], dt: Real) {
        let u = self.forces(w);
        let p = &self.p;
        let (sf, cf) = (math::sin(self.euler.x), math::cos(self.euler.x));
        let (st, ct) = (math::sin(self.euler.y), math::cos(self.euler.y));
        let (sp, cp) = (math::sin(self.euler.z), math::cos(self.euler.z));
        let f = u[0] / p.mass;
        let acc = Vec3::new(
            f * (cp * st * cf + sp * sf),
            f * (sp * st * cf - cp * sf),
            f * ct * cf - p.gravity,
        ) + self.disturbance;
        let r = self.rate;
        let ang = Vec3::new(
            (u[1] + (p.iyy - p.izz) * r.y * r.z) / p.ixx,
            (u[2] + (p.izz - p.ixx) * r.x * r.z) / p.iyy,
            (u[3] + (p.ixx - p.iyy) * r.x * r.y) / p.izz,
        );
        self.vel += acc * dt;
        self.pos += self.vel * dt;
        self.rate += ang * dt;
        self.euler += self.rate * dt;
        if self.pos.z <= 0.0 {
            self.pos.z = 0.0;
            if self.vel.z <= 0.0 {
                // Resting on flat ground: no sinking, no sliding, level.
                self.vel = Vec3::zeros();
                self.euler.x = 0.0;
                self.euler.y = 0.0;
                self.rate = Vec3::new(0.0, 0.0, 0.0);
            }
        }
    }
}

/// A controller closed around a [`Plant`].
pub struct Sim {
    pub ctl: Controller,
    pub plant: Plant,
    pub t: Real,
    pub sticks: Sticks,
    pub position_valid: bool,
    pub altitude_valid: bool,
    pub last: Option<Output>,
}

impl Sim {
    /// Plant at rest at `pos`, controller armed in `mode` ([`ideal_motor_config`]).
    pub fn new(mode: FlightMode, pos: Vec3) -> Self {
        let mut ctl = Controller::new(ideal_motor_config(), mode);
        ctl.arm();
        Self {
            ctl,
            plant: Plant::at_rest(pos),
            t: 0.0,
            sticks: Sticks::default(),
            position_valid: true,
            altitude_valid: true,
            last: None,
        }
    }

    pub fn estimate(&self) -> Estimate {
        Estimate {
            position: self.plant.pos,
            velocity: self.plant.vel,
            euler: Vec3::new(
                self.plant.euler.x,
                self.plant.euler.y,
                math::wrap_pi(self.plant.euler.z),
            ),
            euler_rate: self.plant.rate,
            position_valid: self.position_valid,
            altitude_valid: self.altitude_valid,
        }
    }

    /// One control step then one plant step.
    pub fn step(&mut self, request: Option<FlightMode>) -> Output {
        let inputs = Inputs {
            estimate: self.estimate(),
            sticks: self.sticks,
            mode_request: request,
            dt: DT,
        };
        let out = update(&mut self.ctl, &inputs);
        self.plant.step(&out.rotor_speed_cmd, DT);
        self.t += DT;
        self.last = Some(out);
        out
    }

    /// Runs `seconds` without requests, calling `f` after each step.
    pub fn run(&mut self, seconds: Real, mut f: impl FnMut(&Sim, &Output)) {
        let n = (seconds / DT).round() as usize;
        for _ in 0..n {
            let out = self.step(None);
            f(self, &out);
        }
    }

    /// Steps until `pred` holds or `max_s` passes; returns whether it held.
    pub fn run_until(&mut self, max_s: Real, mut pred: impl FnMut(&Sim, &Output) -> bool) -> bool {
        let n = (max_s / DT).round() as usize;
        for _ in 0..n {
            let out = self.step(None);
            if pred(self, &out) {
                return true;
            }
        }
        false
    }
}
