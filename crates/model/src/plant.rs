//! The plant: state, integrator, wind and ground contact, stepped with held rotor commands.
//!
//! # Ground contact
//! The ground is the plane z = 0 and the vehicle is a point on it (the centre of mass sits at
//! z = 0 when landed). The contact is deliberately simple:
//!
//! - **Resting.** While `on_ground`, if the vertical acceleration the dynamics give at the
//!   start of the step (thrust, gravity, vertical drag) is ≤ 0, the ground holds the vehicle:
//!   position kept, velocity zero, attitude level with the yaw kept, rates zero. Friction and
//!   the skids react every horizontal force and every torque. Only the motors evolve.
//! - **Take-off.** As soon as that vertical acceleration is > 0 (thrust exceeds weight), the
//!   contact releases and the step is integrated in free flight. There is no other threshold,
//!   so a hover command takes off at exactly the rotor speed that carries the weight.
//! - **Touchdown.** In flight, a step that ends with z < 0 is a touchdown: its speed |v| at the
//!   end of the step is reported, z is set to 0 and the vehicle is resting (velocity zero,
//!   attitude level, yaw kept). A touchdown faster than `Params::max_touchdown_speed` is a
//!   crash; the plant reports it and keeps running (the simulator decides what to do).
//!
//! Tip-over, bouncing and sliding are not modelled.

use crate::dynamics::{
    advance, paper_rhs, rigid_rhs, saturate_rotors, Coeffs, PAPER_N, PAPER_ROTOR, RIGID_N,
    RIGID_ROTOR,
};
use crate::kinematics::{body_rate_to_euler_rate, euler_near, euler_rate_to_body, quaternion};
use crate::{rotor, ParamError, Params, State, Wind};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Which equations of motion the plant integrates.
///
/// Both share mixing ([`rotor::wrench`]), the motors, aerodynamics ([`crate::aero`]), wind,
/// gravity and ground contact; they differ in the attitude:
///
/// - [`Dynamics::Paper`]: eq. (8) exactly, i.e. eq. (6) with M(Θ) = I. The Euler-angle rates
///   Θ̇ stand in for the body rates in Euler's equation:
///   Θ̈ = I⁻¹ (T_prop − T_aero − T_gyro − Θ̇ × IΘ̇), and ẍ = R(Θ) e3 U1/m − g e3 − F_aero/m.
/// - [`Dynamics::RigidBody`]: eq. (3)–(4) without simplification. I Ω̇ = T_prop − T_aero −
///   T_gyro − Ω × IΩ with the true body rates Ω; attitude as a unit quaternion
///   (q̇ = ½ q ⊗ (0, Ω), renormalised every step); m v̇ = R(q) F_prop − F_aero − m g e3 (eq. (3)'s
///   body-frame Newton equation written in the world frame). `State::euler`/`euler_rate` are
///   derived from q and Ω after every step (Θ̇ = M(Θ)⁻¹ Ω, singular at θ = ±π/2).
///
/// **Paper slip, eq. (7) yaw line:** eq. (7) prints ψ̈ = (U4 + (I_x − I_y) φ̇ θ̇ ω̇)/I_z, with a
/// stray ω̇ multiplying the inertia coupling; eq. (8) drops it, and Euler's equation gives
/// (I_x − I_y) p q, which both dynamics use. A rotor spin-up reaction torque −J ω̇_r is in
/// neither eq. (3)–(6) nor eq. (8) and is not modelled (with Table I's J = 1.46e-3 kg m² it
/// would dwarf U4). Pinned by `tests/rotor_sign_conventions.rs`.
///
/// Motors, per rotor: ω̈ = ω_n² (ω_cmd − ω) − 2 ζ ω_n ω̇, with ω_cmd held over the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Dynamics {
    /// The paper's eq. (8): eq. (6) with M(Θ) = I (Euler-angle rates used as body rates).
    Paper,
    /// Full Newton–Euler rigid body of eq. (3)–(4): quaternion attitude, true body rates.
    RigidBody,
}

/// Fixed-step integration scheme. The input (rotor command, wind) is held over the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Explicit Euler, the paper's Simulink `ode1` (used at 1 ms). Global error O(dt).
    Euler,
    /// Classical fourth-order Runge–Kutta. Global error O(dt⁴).
    Rk4,
}

/// A ground contact made during a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touchdown {
    /// Speed |v| at contact, m/s.
    pub speed_mps: f64,
    /// True if `speed_mps` exceeds `Params::max_touchdown_speed`.
    pub crashed: bool,
}

/// What happened during one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Wind velocity at the vehicle, held over this step, m/s ENU.
    pub wind: Vector3<f64>,
    /// True if the vehicle rests on the ground after the step.
    pub on_ground: bool,
    /// Set on the step in which the vehicle touches the ground.
    pub touchdown: Option<Touchdown>,
}

/// The quadrotor plant.
#[derive(Clone, Debug)]
pub struct Plant {
    params: Params,
    coeffs: Coeffs,
    dynamics: Dynamics,
    integrator: Integrator,
    wind: Wind,
    state: State,
    time: f64,
    /// `rigid_body` only: attitude, body to world (authoritative; `state.euler` follows it).
    attitude: UnitQuaternion<f64>,
    /// `rigid_body` only: body rates Ω, rad/s (authoritative; `state.euler_rate` follows).
    body_rate: Vector3<f64>,
}

impl Plant {
    /// A plant with `params`, integrating `dynamics` with `integrator`, in `wind`, starting
    /// from `initial` at t = 0. Rejects invalid parameters or wind, and an initial state that
    /// is not finite, is below the ground (z < 0), claims ground contact away from z = 0, or
    /// has a rotor speed outside [0, ω_max].
    pub fn new(
        params: Params,
        dynamics: Dynamics,
        integrator: Integrator,
        wind: Wind,
        initial: State,
    ) -> Result<Plant, ParamError> {
        params.validate()?;
        wind.validate()?;
        validate_state(&params, &initial)?;
        let attitude = quaternion(&initial.euler);
        let body_rate = euler_rate_to_body(&initial.euler) * initial.euler_rate;
        let mut plant = Plant {
            coeffs: Coeffs::new(&params),
            params,
            dynamics,
            integrator,
            wind,
            state: initial,
            time: 0.0,
            attitude,
            body_rate,
        };
        if plant.state.on_ground {
            plant.hold_on_ground();
        }
        Ok(plant)
    }

    /// Advances the plant by `dt` seconds (> 0) with `rotor_speed_cmd` (rad/s per rotor, each
    /// saturated to [ω_min, ω_max]; NaN reads as ω_min) held over the step. Allocation-free.
    #[inline]
    pub fn step(&mut self, rotor_speed_cmd: &[f64; 4], dt: f64) -> StepReport {
        debug_assert!(dt > 0.0 && dt.is_finite(), "dt must be positive and finite");
        let (lo, hi) = (self.coeffs.w_min, self.coeffs.w_max);
        let sat = |i: usize| rotor_speed_cmd[i].max(lo).min(hi);
        let cmd = [sat(0), sat(1), sat(2), sat(3)];
        let wind = self.wind.step(self.time, &self.state.position, dt);
        let was_on_ground = self.state.on_ground;
        let position = self.state.position;
        let stays = match self.dynamics {
            Dynamics::Paper => self.step_paper(&cmd, &wind, dt),
            Dynamics::RigidBody => self.step_rigid(&cmd, &wind, dt),
        };
        self.time += dt;
        let mut touchdown = None;
        if was_on_ground {
            // (A lift-off step that still ends below z = 0, e.g. an RK4 stage with thrust
            // just above weight, stays on the ground.)
            if stays || self.state.position.z < 0.0 {
                self.state.position = position;
                self.hold_on_ground();
            } else {
                self.state.on_ground = false;
            }
        } else if self.state.position.z < 0.0 {
            let speed = self.state.velocity.norm();
            touchdown = Some(Touchdown {
                speed_mps: speed,
                crashed: speed > self.params.max_touchdown_speed,
            });
            self.state.position.z = 0.0;
            self.hold_on_ground();
        }
        StepReport {
            wind,
            on_ground: self.state.on_ground,
            touchdown,
        }
    }

    /// One `paper` step; returns true if a resting vehicle stays on the ground.
    #[inline(always)]
    fn step_paper(&mut self, cmd: &[f64; 4], wind: &Vector3<f64>, dt: f64) -> bool {
        let s = &self.state;
        let mut x = [0.0; PAPER_N];
        x[0..3].copy_from_slice(s.position.as_slice());
        x[3..6].copy_from_slice(s.velocity.as_slice());
        x[6..9].copy_from_slice(s.euler.as_slice());
        x[9..12].copy_from_slice(s.euler_rate.as_slice());
        x[12..16].copy_from_slice(&s.rotor_speed);
        x[16..20].copy_from_slice(&s.rotor_accel);
        let k = &self.coeffs;
        let f = |x: &[f64; PAPER_N]| paper_rhs(k, x, cmd, wind);
        let k1 = f(&x);
        let stays = s.on_ground && k1[5] <= 0.0;
        let mut y = advance(self.integrator, &x, &k1, dt, f);
        saturate_rotors(k, &mut y, PAPER_ROTOR);
        let s = &mut self.state;
        s.position = Vector3::new(y[0], y[1], y[2]);
        s.velocity = Vector3::new(y[3], y[4], y[5]);
        s.euler = Vector3::new(y[6], y[7], y[8]);
        s.euler_rate = Vector3::new(y[9], y[10], y[11]);
        s.rotor_speed = [y[12], y[13], y[14], y[15]];
        s.rotor_accel = [y[16], y[17], y[18], y[19]];
        stays
    }

    /// One `rigid_body` step; returns true if a resting vehicle stays on the ground.
    #[inline(always)]
    fn step_rigid(&mut self, cmd: &[f64; 4], wind: &Vector3<f64>, dt: f64) -> bool {
        let s = &self.state;
        let q = self.attitude.quaternion();
        let mut x = [0.0; RIGID_N];
        x[0..3].copy_from_slice(s.position.as_slice());
        x[3..6].copy_from_slice(s.velocity.as_slice());
        x[6..10].copy_from_slice(&[q.w, q.i, q.j, q.k]);
        x[10..13].copy_from_slice(self.body_rate.as_slice());
        x[13..17].copy_from_slice(&s.rotor_speed);
        x[17..21].copy_from_slice(&s.rotor_accel);
        let k = &self.coeffs;
        let f = |x: &[f64; RIGID_N]| rigid_rhs(k, x, cmd, wind);
        let k1 = f(&x);
        let stays = s.on_ground && k1[5] <= 0.0;
        let mut y = advance(self.integrator, &x, &k1, dt, f);
        saturate_rotors(k, &mut y, RIGID_ROTOR);
        self.attitude = UnitQuaternion::new_normalize(Quaternion::new(y[6], y[7], y[8], y[9]));
        self.body_rate = Vector3::new(y[10], y[11], y[12]);
        let s = &mut self.state;
        s.position = Vector3::new(y[0], y[1], y[2]);
        s.velocity = Vector3::new(y[3], y[4], y[5]);
        s.euler = euler_near(&self.attitude, &s.euler);
        s.euler_rate = body_rate_to_euler_rate(&s.euler, &self.body_rate);
        s.rotor_speed = [y[13], y[14], y[15], y[16]];
        s.rotor_accel = [y[17], y[18], y[19], y[20]];
        stays
    }

    /// Puts the vehicle at rest on the ground: still, level, yaw kept, z = 0 kept.
    fn hold_on_ground(&mut self) {
        let s = &mut self.state;
        s.on_ground = true;
        s.velocity = Vector3::zeros();
        s.euler = Vector3::new(0.0, 0.0, s.euler.z);
        s.euler_rate = Vector3::zeros();
        if self.dynamics == Dynamics::RigidBody {
            self.attitude = quaternion(&s.euler);
            self.body_rate = Vector3::zeros();
        }
    }

    /// The true state after the last step.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Time since the start, s (the sum of the steps taken).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The plant's parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The dynamics being integrated.
    pub fn dynamics(&self) -> Dynamics {
        self.dynamics
    }

    /// The integration scheme.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The wind field (with its turbulence filters' current state).
    pub fn wind(&self) -> &Wind {
        &self.wind
    }

    /// Attitude as a unit quaternion, body (FLU) to world (ENU). For `paper`, the rotation of
    /// the Euler angles R(Θ); for `rigid_body`, the integrated quaternion.
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        match self.dynamics {
            Dynamics::Paper => quaternion(&self.state.euler),
            Dynamics::RigidBody => self.attitude,
        }
    }

    /// Body rates Ω = (p, q, r), rad/s. For `rigid_body`, the integrated rates; for `paper`,
    /// M(Θ) Θ̇, the angular velocity of its attitude trajectory (which eq. (8) approximates by
    /// Θ̇ in its moment balance).
    pub fn body_rate(&self) -> Vector3<f64> {
        match self.dynamics {
            Dynamics::Paper => euler_rate_to_body(&self.state.euler) * self.state.euler_rate,
            Dynamics::RigidBody => self.body_rate,
        }
    }

    /// Rotor thrusts F_i = b ω_i² of the actual rotor speeds, N.
    pub fn rotor_forces(&self) -> [f64; 4] {
        rotor::rotor_forces(self.params.thrust_coeff, &self.state.rotor_speed)
    }

    /// Actual wrench [U1 (N), U2, U3, U4 (N m)] of eq. (5) from the actual rotor speeds.
    pub fn wrench(&self) -> [f64; 4] {
        let p = &self.params;
        rotor::wrench(
            p.thrust_coeff,
            p.torque_coeff,
            p.arm_length,
            &self.state.rotor_speed,
        )
    }

    /// Largest force of one rotor, b ω_max², N.
    pub fn max_rotor_force(&self) -> f64 {
        self.params.max_rotor_force()
    }

    /// Lowers the highest rotor speed the motors reach from the next step on to `fraction` of
    /// `Params::omega_max` (clamped to [ω_min / ω_max, 1]; NaN reads as 1): a sagging battery
    /// voltage, since a motor's top speed is proportional to its voltage.
    pub fn set_rotor_speed_limit_fraction(&mut self, fraction: f64) {
        let p = &self.params;
        let f = if fraction.is_nan() { 1.0 } else { fraction };
        self.coeffs.w_max = (f.min(1.0) * p.omega_max).max(p.omega_min);
    }

    /// The highest rotor speed the motors reach now, rad/s (`Params::omega_max` unless lowered
    /// by [`Plant::set_rotor_speed_limit_fraction`]).
    pub fn rotor_speed_limit(&self) -> f64 {
        self.coeffs.w_max
    }
}

fn validate_state(params: &Params, s: &State) -> Result<(), ParamError> {
    let vectors = [
        ("position", &s.position),
        ("velocity", &s.velocity),
        ("euler", &s.euler),
        ("euler_rate", &s.euler_rate),
    ];
    for (name, v) in vectors {
        for i in 0..3 {
            if !v[i].is_finite() {
                return Err(ParamError::new(
                    format!("initial.{name}[{i}]"),
                    v[i],
                    "a finite number",
                ));
            }
        }
    }
    if s.position.z < 0.0 {
        return Err(ParamError::new(
            "initial.position[2]",
            s.position.z,
            "≥ 0 m (the ground is the plane z = 0)",
        ));
    }
    if s.on_ground && s.position.z != 0.0 {
        return Err(ParamError::new(
            "initial.position[2]",
            s.position.z,
            "0 m for a vehicle on the ground",
        ));
    }
    for i in 0..4 {
        let w = s.rotor_speed[i];
        if !(w.is_finite() && (0.0..=params.omega_max).contains(&w)) {
            return Err(ParamError::new(
                format!("initial.rotor_speed[{i}]"),
                w,
                format!("in [0, omega_max = {}] rad/s", params.omega_max),
            ));
        }
        if !s.rotor_accel[i].is_finite() {
            return Err(ParamError::new(
                format!("initial.rotor_accel[{i}]"),
                s.rotor_accel[i],
                "a finite number",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_a_start_below_ground() {
        let p = Params::default();
        let s = State::hover(&p, Vector3::new(0.0, 0.0, -1.0), 0.0);
        let e = Plant::new(p, Dynamics::Paper, Integrator::Euler, Wind::none(), s).unwrap_err();
        assert_eq!(e.field, "initial.position[2]");
    }

    #[test]
    fn rigid_body_keeps_euler_fields_consistent_with_its_quaternion() {
        let p = Params::default();
        let mut s = State::hover(&p, Vector3::new(0.0, 0.0, 50.0), 0.3);
        s.euler_rate = Vector3::new(0.5, -0.4, 2.0);
        let mut plant =
            Plant::new(p, Dynamics::RigidBody, Integrator::Rk4, Wind::none(), s).unwrap();
        for _ in 0..3000 {
            plant.step(&[572.0, 575.0, 571.0, 574.0], 1e-3);
        }
        let st = plant.state();
        let q = quaternion(&st.euler);
        assert!(q.angle_to(&plant.attitude()) < 1e-9);
        let w = euler_rate_to_body(&st.euler) * st.euler_rate;
        assert!((w - plant.body_rate()).norm() < 1e-9);
        // ψ is continuous: yaw rate ≈ 2 rad/s over 3 s passes ±π without wrapping.
        assert!(st.euler.z > 3.5, "{}", st.euler.z);
    }
}
