//! A PX4-style cascaded PID that executes the same [`Setpoint`]s as the paper's laws, beside
//! them in the one [`crate::stack::ControlStack`] (`[controller] law = "pid"`).
//!
//! It follows PX4's multicopter controllers, from their sources, in this project's frames
//! (world ENU, body FLU: the thrust axis is body +z):
//! 1. **Position** (PX4 `PositionControl::_positionControl`): v_sp = v_ff + K_p (p_sp − p) on
//!    each axis the setpoint controls, the horizontal part limited to `MPC_XY_VEL_MAX` with the
//!    position part given priority over the feed-forward (`ControlMath::constrainXY`), the
//!    vertical part to the climb/descent limits.
//! 2. **Velocity PID** (`PositionControl::_velocityControl`): a_sp = a_ff + K_v e_v + ∫ − K_d v̇,
//!    with v̇ the low-passed derivative of the measured velocity (D on the measurement). The
//!    vertical integrator is bounded by g and stops while the thrust is at a limit in the
//!    direction of the error; the horizontal one has PX4's tracking anti-windup (Rundqwist,
//!    gain 2/K_v) when the thrust vector was cut.
//! 3. **Thrust vector** (`_accelerationControl`, with PX4's default `MPC_ACC_DECOUPLE`): the body
//!    z axis is (a_x, a_y, g) normalised, limited to the tilt limit (`ControlMath::limitTilt`);
//!    the collective thrust m (g + a_z)/cos(tilt), at least `MPC_THR_MIN`; then the vertical
//!    thrust gets priority within `MPC_THR_MAX` while keeping `MPC_THR_XY_MARG` for the
//!    horizontal. The hover thrust is m g of the nominal parameters.
//! 4. **Attitude setpoint** (`ControlMath::bodyzToAttitude`): the attitude with that body z axis
//!    whose nose is nearest the yaw setpoint. Stick attitudes ([`HorizontalSetpoint::Attitude`])
//!    are taken as Z-Y-X Euler angles with the setpoint's yaw, clamped to the tilt limit.
//! 5. **Attitude P** (`AttitudeControl::update`): body-rate setpoint from the quaternion error,
//!    roll/pitch before yaw (`MC_YAW_WEIGHT`), the yaw-rate setpoint fed forward, rates clamped.
//! 6. **Body-rate PID** (`RateControl::update`): τ = K_p e_ω + ∫ − K_d ω̇ + K_ff ω_sp in normalised
//!    torque, D on the low-passed derivative of the measured body rate; the integrator stops in
//!    the direction the mixer saturated, is reduced for large errors (PX4's i-factor) and is
//!    bounded by `MC_*_INT_LIM`. Torques are scaled to N m by the axis' authority
//!    ([`gains`], # Units).
//! 7. **The same mixer** ([`crate::mixer::Mixer`]) and its saturation priority (thrust, then
//!    roll/pitch, then yaw) as the paper's laws.
//!
//! Manual thrust ([`VerticalSetpoint::Thrust`]) is eq. (18) as for the paper's laws, so that the
//! manual mode's throttle and its bumpless entry mean the same under both laws. The body rates
//! are computed from the estimate's Euler-angle rates. The `attitude_law` setting (the STA's
//! motor lead) does not apply to this law.
//!
//! # Bumpless transfer
//! [`PidStack::preload`] does what [`crate::stack::ControlStack::preload_for_continuity`] does for
//! the STA: at a switch, before the first update of the new setpoint, the velocity integrators
//! are preloaded so that the thrust vector (U1 and the thrust axis of the previous attitude
//! setpoint) is unchanged, then the rate integrators so that U2..U4 are. The modes capture their
//! setpoints at the current state, as for the STA. Inactive integrators (x/y under an attitude
//! setpoint, z under manual thrust) are zero.
//!
//! # Telemetry
//! The stack's output has the same fields as the STA's, with the PID's analogues (see
//! [`crate::stack::StackOutput`]): σ holds the velocity errors v_sp − v (m/s) and the body-rate
//! errors ω_sp − ω (rad/s) — the STA's σ = ż + k z is also a velocity/rate error; the
//! "integrals" hold the velocity integrators (m/s²) and the rate integrators as angular
//! accelerations (rad/s²).

pub mod attitude;
pub mod gains;

pub use gains::{ControlLaw, PidGains};

use crate::{
    estimate::Estimate,
    laws::{self, thrust},
    math::{self, valid_dt, Trig},
    mixer::Mixer,
    params::ControllerConfig,
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    sta::Saturation,
    stack::StackOutput,
    Real, Vec3,
};
use attitude::{body_z, body_z_to_attitude, limit_tilt, quat_from_euler};

/// A low-passed finite-difference derivative of a measured 3-vector.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Derivative {
    prev: Vec3,
    value: Vec3,
    valid: bool,
}

impl Derivative {
    const NEW: Derivative = Derivative {
        prev: Vec3::new(0.0, 0.0, 0.0),
        value: Vec3::new(0.0, 0.0, 0.0),
        valid: false,
    };

    /// The filter after sample `x` taken `dt` s after the previous one, first-order low pass at
    /// `cutoff_hz`. The first sample gives 0; an invalid `dt` leaves it as it was.
    fn step(&self, x: &Vec3, dt: Real, cutoff_hz: Real) -> Derivative {
        if !self.valid || !math::vec_finite(&self.value) {
            return Derivative {
                prev: *x,
                value: Vec3::zeros(),
                valid: math::vec_finite(x),
            };
        }
        if !valid_dt(dt) || !math::vec_finite(x) {
            return *self;
        }
        let tau = 1.0 / (2.0 * math::PI * cutoff_hz);
        let a = dt / (tau + dt);
        let raw = (x - self.prev) / dt;
        Derivative {
            prev: *x,
            value: self.value + (raw - self.value) * a,
            valid: true,
        }
    }
}

/// What one evaluation of the laws gives, before the mixer and without changing any state.
#[derive(Clone, Copy, Debug)]
struct Eval {
    u_cmd: [Real; 4],
    sigma: [Real; 6],
    known: [Real; 6],
    v: [Real; 6],
    active: [bool; 3],
    euler_ref: Vec3,
    /// Acceleration setpoint without the integrators, m/s² (for the preload).
    acc_raw: Vec3,
    /// The velocity error to integrate (after the anti-windup), m/s.
    int_err: Vec3,
    /// cos of the attitude setpoint's tilt, guarded (attitude setpoints; 1 otherwise).
    cos_sp: Real,
    /// Body-rate error, rad/s.
    rate_err: Vec3,
    /// Normalised torque without the integrators (for the preload).
    torque_raw: Vec3,
    vel_deriv: Derivative,
    rate_deriv: Derivative,
}

/// The PID stack's state: the integrators, the derivative filters, and what
/// [`PidStack::configure`] derived from the configuration (torque scale, thrust range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidStack {
    /// Velocity integrators x, y, z, m/s².
    vel_int: Vec3,
    /// Body-rate integrators roll, pitch, yaw, normalised torque.
    rate_int: Vec3,
    vel_deriv: Derivative,
    rate_deriv: Derivative,
    /// N m per unit of normalised torque, roll, pitch, yaw.
    torque_scale: Vec3,
    /// Largest collective thrust 4 b ω_max², N.
    thrust_max: Real,
}

impl Default for PidStack {
    fn default() -> Self {
        let mut s = Self::UNCONFIGURED;
        s.configure(&ControllerConfig::default());
        s
    }
}

#[inline]
fn finite_or_zero(x: Real) -> Real {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// PX4's `ControlMath::constrainXY`: v0 + v1 limited to norm `max`, giving priority to `v0`
/// (the position part) over `v1` (the feed-forward).
pub fn constrain_xy(v0: [Real; 2], v1: [Real; 2], max: Real) -> [Real; 2] {
    let norm = |v: [Real; 2]| math::sqrt(v[0] * v[0] + v[1] * v[1]);
    let sum = [v0[0] + v1[0], v0[1] + v1[1]];
    let n0 = norm(v0);
    if norm(sum) <= max {
        sum
    } else if n0 >= max || norm([v1[0] - v0[0], v1[1] - v0[1]]) < 0.001 {
        // The position part alone reaches the limit, or the two are the same vector.
        [v0[0] / n0 * max, v0[1] / n0 * max]
    } else if n0 < 0.001 {
        let n1 = norm(v1);
        [v1[0] / n1 * max, v1[1] / n1 * max]
    } else {
        // |v0 + s v1| = max for s in [0, 1].
        let a = v1[0] * v1[0] + v1[1] * v1[1];
        let b = 2.0 * (v0[0] * v1[0] + v0[1] * v1[1]);
        let c = n0 * n0 - max * max;
        let s = (-b + math::sqrt((b * b - 4.0 * a * c).max(0.0))) / (2.0 * a);
        [v0[0] + s * v1[0], v0[1] + s * v1[1]]
    }
}

impl PidStack {
    /// A stack at rest that [`Self::configure`] has not configured yet (no torque scale): a
    /// `const` for a controller in a `static`.
    pub const UNCONFIGURED: PidStack = PidStack {
        vel_int: Vec3::new(0.0, 0.0, 0.0),
        rate_int: Vec3::new(0.0, 0.0, 0.0),
        vel_deriv: Derivative::NEW,
        rate_deriv: Derivative::NEW,
        torque_scale: Vec3::new(0.0, 0.0, 0.0),
        thrust_max: 0.0,
    };

    /// Pushes the configuration in: the torque authority of each axis and the thrust range, from
    /// the nominal parameters. The integrators are kept.
    pub fn configure(&mut self, cfg: &ControllerConfig) {
        let p = &cfg.vehicle;
        let w_min = p.omega_min.max(0.0);
        let w_max = p.omega_max.max(w_min);
        let dw2 = w_max * w_max - w_min * w_min;
        self.torque_scale = Vec3::new(
            p.arm_length * p.thrust_coeff * dw2,
            p.arm_length * p.thrust_coeff * dw2,
            2.0 * p.torque_coeff * dw2,
        );
        self.thrust_max = 4.0 * p.thrust_coeff * w_max * w_max;
    }

    /// Zeroes the integrators and the derivative filters.
    pub fn reset(&mut self) {
        self.vel_int = Vec3::zeros();
        self.rate_int = Vec3::zeros();
        self.vel_deriv = Derivative::NEW;
        self.rate_deriv = Derivative::NEW;
    }

    /// N m per unit of PX4's normalised torque, roll, pitch, yaw (the axis' full differential
    /// authority).
    pub fn torque_scale(&self) -> Vec3 {
        self.torque_scale
    }

    /// The velocity integrators (m/s²) and the rate integrators (normalised torque).
    pub fn integrators(&self) -> (Vec3, Vec3) {
        (self.vel_int, self.rate_int)
    }

    /// One step: executes `sp` on `est` with `cfg` (the one last given to [`Self::configure`]),
    /// mixes with `mixer`, and advances the integrators and filters.
    pub fn update(
        &mut self,
        cfg: &ControllerConfig,
        mixer: &Mixer,
        est: &Estimate,
        sp: &Setpoint,
        dt: Real,
    ) -> StackOutput {
        let g = &cfg.pid;
        let e = self.evaluate(cfg, est, sp, dt);
        let mix = mixer.mix(e.u_cmd);
        let ok = valid_dt(dt);
        let ki = [g.xy_vel_i, g.xy_vel_i, g.z_vel_i];
        for (i, ki) in ki.into_iter().enumerate() {
            if !e.active[i] {
                self.vel_int[i] = 0.0;
            } else if ok {
                let next = self.vel_int[i] + e.int_err[i] * ki * dt;
                if next.is_finite() {
                    self.vel_int[i] = next;
                }
            }
        }
        let gz = cfg.vehicle.gravity;
        self.vel_int.z = self.vel_int.z.clamp(-gz, gz);
        if ok {
            for i in 0..3 {
                let mut err = e.rate_err[i];
                match mix.saturation[i + 1] {
                    Saturation::High => err = err.min(0.0),
                    Saturation::Low => err = err.max(0.0),
                    Saturation::None => {}
                }
                // PX4's i-factor: less integration for large errors (0.1 at 400°/s).
                let f = err / (400.0 * math::PI / 180.0);
                let factor = (1.0 - f * f).max(0.0);
                let next = self.rate_int[i] + factor * g.rate_i[i] * err * dt;
                if next.is_finite() {
                    let lim = g.rate_int_limit[i];
                    self.rate_int[i] = next.clamp(-lim, lim);
                }
            }
        }
        self.vel_deriv = e.vel_deriv;
        self.rate_deriv = e.rate_deriv;
        let p = &cfg.vehicle;
        let inertia = [p.ixx, p.iyy, p.izz];
        StackOutput {
            rotor_speed_cmd: mix.rotor_speed,
            u_cmd: e.u_cmd,
            u_mixed: mix.u,
            saturated: mix.saturated(),
            sigma: e.sigma,
            sta_integral: [
                self.vel_int.x,
                self.vel_int.y,
                self.vel_int.z,
                self.rate_int.x * self.torque_scale.x / inertia[0],
                self.rate_int.y * self.torque_scale.y / inertia[1],
                self.rate_int.z * self.torque_scale.z / inertia[2],
            ],
            known: e.known,
            virtual_control: e.v,
            euler_ref: e.euler_ref,
        }
    }

    /// Bumpless transfer (module docs): called at a switch with the new mode's first setpoint,
    /// before [`Self::update`], with the stack's previous output `last` and step `dt`. Preloads
    /// the integrators so that the update gives `last.u_cmd` again: the velocity integrators
    /// for the previous thrust vector (U1 along the thrust axis of `last.euler_ref`), then the
    /// rate integrators for U2..U4. Exact (to rounding) unless a bound is hit: the vertical
    /// integrator's ±g, the rate integrators' limits, the tilt limit or the thrust range.
    pub fn preload(
        &mut self,
        cfg: &ControllerConfig,
        est: &Estimate,
        sp: &Setpoint,
        last: &StackOutput,
        dt: Real,
    ) {
        let p = &cfg.vehicle;
        let (m, grav) = (p.mass, p.gravity);
        let target = last.u_cmd;
        let axis = Trig::of(&last.euler_ref).thrust_axis();
        let e0 = self.evaluate(cfg, est, sp, dt);
        let position = matches!(sp.horizontal, HorizontalSetpoint::Position { .. });
        let altitude = matches!(sp.vertical, VerticalSetpoint::Altitude(_));
        self.vel_int = Vec3::zeros();
        if position && axis.z > 1e-3 {
            self.vel_int.x = grav * axis.x / axis.z - e0.acc_raw.x;
            self.vel_int.y = grav * axis.y / axis.z - e0.acc_raw.y;
        }
        if altitude {
            let vertical = if position { axis.z } else { e0.cos_sp };
            let a_z = target[0] * vertical / m - grav;
            self.vel_int.z = (a_z - e0.acc_raw.z).clamp(-grav, grav);
        }
        let e1 = self.evaluate(cfg, est, sp, dt);
        let g = &cfg.pid;
        for i in 0..3 {
            let scale = self.torque_scale[i];
            let want = if scale > 0.0 {
                target[i + 1] / scale
            } else {
                0.0
            };
            let lim = g.rate_int_limit[i];
            let v = want - e1.torque_raw[i];
            self.rate_int[i] = if v.is_finite() {
                v.clamp(-lim, lim)
            } else {
                0.0
            };
        }
    }

    fn evaluate(&self, cfg: &ControllerConfig, est: &Estimate, sp: &Setpoint, dt: Real) -> Eval {
        let (p, lim, g) = (&cfg.vehicle, &cfg.limits, &cfg.pid);
        let (m, grav) = (p.mass, p.gravity);
        let trig = Trig::of(&est.euler);
        let vel_deriv = self
            .vel_deriv
            .step(&est.velocity, dt, g.vel_deriv_cutoff_hz);
        let omega = attitude::body_rates(&trig, &est.euler_rate);
        let rate_deriv = self.rate_deriv.step(&omega, dt, g.rate_deriv_cutoff_hz);
        let vel_dot = vel_deriv.value;
        let yaw_sp = if sp.yaw.pos.is_finite() {
            sp.yaw.pos
        } else {
            est.euler.z
        };
        let tilt_max = if sp.landing {
            laws::position::land_tilt_limit(lim)
        } else {
            laws::position::tilt_limit(lim)
        };
        let thr_min = g.thr_min * self.thrust_max;
        let thr_max = g.thr_max * self.thrust_max;

        let mut sigma = [0.0; 6];
        let mut known = [0.0; 6];
        let mut v = [0.0; 6];
        let mut active = [false; 3];
        let mut acc_raw = Vec3::zeros();
        let mut vel_err = Vec3::zeros();

        // 1–2. Position P and velocity PID on the axes the setpoint controls.
        let xy = match sp.horizontal {
            HorizontalSetpoint::Position { x, y } => Some((x, y)),
            HorizontalSetpoint::Attitude { .. } => None,
        };
        if let Some((x, y)) = xy {
            let v_pos = [
                g.xy_p * (x.pos - est.position.x),
                g.xy_p * (y.pos - est.position.y),
            ];
            let v_sp = constrain_xy(
                v_pos,
                [finite_or_zero(x.vel), finite_or_zero(y.vel)],
                g.xy_vel_max_mps,
            );
            let ff = [finite_or_zero(x.acc), finite_or_zero(y.acc)];
            for i in 0..2 {
                let e = v_sp[i] - est.velocity[i];
                vel_err[i] = e;
                acc_raw[i] = ff[i] + g.xy_vel_p * e - g.xy_vel_d * vel_dot[i];
                sigma[i] = e;
                known[i] = ff[i];
                active[i] = true;
            }
        }
        let z_ref = match sp.vertical {
            VerticalSetpoint::Altitude(z) => Some(z),
            VerticalSetpoint::Thrust { .. } => None,
        };
        if let Some(z) = z_ref {
            let vz_sp = (finite_or_zero(z.vel) + g.z_p * (z.pos - est.position.z))
                .clamp(-lim.descent_rate_max_mps, lim.climb_rate_max_mps);
            let e = vz_sp - est.velocity.z;
            let ff = finite_or_zero(z.acc);
            vel_err.z = e;
            acc_raw.z = ff + g.z_vel_p * e - g.z_vel_d * vel_dot.z;
            sigma[2] = e;
            known[2] = ff + grav;
            active[2] = true;
        }
        let acc_sp = acc_raw + self.vel_int;
        let mut int_err = vel_err;

        // 3–4. Thrust vector and attitude setpoint.
        let tilt_cos = trig.cf * trig.ct;
        let mut cos_sp = 1.0;
        let (u1, q_sp, euler_ref) = if xy.is_some() {
            let bz = limit_tilt(Vec3::new(acc_sp.x, acc_sp.y, grav).normalize(), tilt_max);
            let mut t = match z_ref {
                Some(_) => {
                    let collective = (m * (grav + acc_sp.z) / bz.z).max(thr_min);
                    let mut t = bz * collective;
                    if (t.z <= thr_min && vel_err.z <= 0.0) || (t.z >= thr_max && vel_err.z >= 0.0)
                    {
                        int_err.z = 0.0;
                    }
                    // Vertical priority, keeping a horizontal margin.
                    let n_xy = math::sqrt(t.x * t.x + t.y * t.y);
                    let alloc = n_xy.min(g.thr_xy_margin * self.thrust_max);
                    t.z =
                        t.z.min(math::sqrt((thr_max * thr_max - alloc * alloc).max(0.0)));
                    let xy_max = math::sqrt((thr_max * thr_max - t.z * t.z).max(0.0));
                    if n_xy > xy_max && n_xy > 0.0 {
                        t.x *= xy_max / n_xy;
                        t.y *= xy_max / n_xy;
                    }
                    t
                }
                None => {
                    let th_r = match sp.vertical {
                        VerticalSetpoint::Thrust { th_r } => finite_or_zero(th_r),
                        VerticalSetpoint::Altitude(_) => 0.0,
                    };
                    bz * thrust::manual_thrust_at_tilt(p, lim, est, tilt_cos, th_r).u1
                }
            };
            // Tracking anti-windup of the horizontal integrators (only when the thrust was cut).
            let produced = [t.x / m, t.y / m];
            let asked = acc_sp.x * acc_sp.x + acc_sp.y * acc_sp.y;
            if asked > produced[0] * produced[0] + produced[1] * produced[1] {
                let arw = 2.0 / g.xy_vel_p;
                int_err.x -= arw * (acc_sp.x - produced[0]);
                int_err.y -= arw * (acc_sp.y - produced[1]);
            }
            if !math::vec_finite(&t) {
                t = Vec3::zeros();
            }
            let q_sp = body_z_to_attitude(t, yaw_sp);
            let (r, pi, y) = q_sp.euler_angles();
            (t.norm(), q_sp, Vec3::new(r, pi, y))
        } else {
            let (roll, pitch) = match sp.horizontal {
                HorizontalSetpoint::Attitude { roll, pitch } => (roll, pitch),
                HorizontalSetpoint::Position { .. } => (0.0, 0.0),
            };
            let r = laws::clamp(finite_or_zero(roll), -tilt_max, tilt_max);
            let q = laws::clamp(finite_or_zero(pitch), -tilt_max, tilt_max);
            let euler = Vec3::new(r, q, yaw_sp);
            let q_sp = quat_from_euler(&euler);
            cos_sp = laws::guard_tilt_cos(body_z(&q_sp).z, lim);
            let u1 = match sp.vertical {
                VerticalSetpoint::Altitude(_) => {
                    let u1 = (m * (grav + acc_sp.z) / cos_sp).clamp(thr_min, thr_max);
                    if (u1 <= thr_min && vel_err.z <= 0.0) || (u1 >= thr_max && vel_err.z >= 0.0) {
                        int_err.z = 0.0;
                    }
                    u1
                }
                VerticalSetpoint::Thrust { th_r } => {
                    thrust::manual_thrust_at_tilt(p, lim, est, tilt_cos, finite_or_zero(th_r)).u1
                }
            };
            (u1, q_sp, euler)
        };
        for i in 0..3 {
            if active[i] {
                v[i] = acc_sp[i];
            }
        }
        if active[2] {
            v[2] += grav;
        }

        // 5. Attitude P → body-rate setpoint.
        let q = quat_from_euler(&est.euler);
        let rate_sp = attitude::rate_setpoint(
            &q,
            &q_sp,
            g.att_p,
            g.yaw_weight,
            finite_or_zero(sp.yaw.vel),
            g.rate_max_rads,
        );

        // 6. Body-rate PID → normalised torque → N m.
        let ang_acc = rate_deriv.value;
        let rate_err = rate_sp - omega;
        let inertia = [p.ixx, p.iyy, p.izz];
        let mut torque_raw = Vec3::zeros();
        let mut u = [u1, 0.0, 0.0, 0.0];
        for i in 0..3 {
            torque_raw[i] =
                g.rate_p[i] * rate_err[i] - g.rate_d[i] * ang_acc[i] + g.rate_ff[i] * rate_sp[i];
            let tau = (torque_raw[i] + self.rate_int[i]) * self.torque_scale[i];
            u[i + 1] = tau;
            sigma[3 + i] = rate_err[i];
            known[3 + i] = g.rate_ff[i] * rate_sp[i] * self.torque_scale[i] / inertia[i];
            v[3 + i] = tau / inertia[i];
        }
        Eval {
            u_cmd: u,
            sigma,
            known,
            v,
            active,
            euler_ref,
            acc_raw,
            int_err,
            cos_sp,
            rate_err,
            torque_raw,
            vel_deriv,
            rate_deriv,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constrain_xy_gives_the_position_part_priority() {
        // Fits: the sum.
        assert_eq!(constrain_xy([1.0, 0.0], [0.0, 1.0], 5.0), [1.0, 1.0]);
        // The position part alone exceeds the limit: it, scaled.
        let v = constrain_xy([10.0, 0.0], [0.0, 3.0], 5.0);
        assert!((v[0] - 5.0).abs() < 1e-6 && v[1].abs() < 1e-6);
        // In between: as much feed-forward as fits.
        let v = constrain_xy([3.0, 0.0], [0.0, 10.0], 5.0);
        assert!(
            (v[0] - 3.0).abs() < 1e-6 && (v[1] - 4.0).abs() < 1e-5,
            "{v:?}"
        );
    }

    #[test]
    fn hover_on_the_setpoint_gives_weight_and_no_torque() {
        let cfg = ControllerConfig {
            law: ControlLaw::Pid,
            ..ControllerConfig::default()
        };
        let mut pid = PidStack::default();
        let mixer = Mixer::new(&cfg.vehicle);
        let est = Estimate {
            position: Vec3::new(1.0, 2.0, 5.0),
            euler: Vec3::new(0.0, 0.0, 0.7),
            ..Estimate::default()
        };
        let sp = Setpoint {
            horizontal: HorizontalSetpoint::Position {
                x: crate::AxisRef::hold(1.0),
                y: crate::AxisRef::hold(2.0),
            },
            vertical: VerticalSetpoint::Altitude(crate::AxisRef::hold(5.0)),
            yaw: crate::AxisRef::hold(0.7),
            landing: false,
        };
        for _ in 0..10 {
            let out = pid.update(&cfg, &mixer, &est, &sp, 0.001);
            let w = cfg.vehicle.mass * cfg.vehicle.gravity;
            assert!((out.u_cmd[0] - w).abs() < 1e-9, "{:?}", out.u_cmd);
            assert!(
                out.u_cmd[1..].iter().all(|u| u.abs() < 1e-9),
                "{:?}",
                out.u_cmd
            );
            assert!((out.euler_ref.z - 0.7).abs() < 1e-9);
        }
    }

    #[test]
    fn derivative_filter_starts_at_zero_and_follows_a_ramp() {
        let mut d = Derivative::NEW;
        d = d.step(&Vec3::new(5.0, 0.0, 0.0), 0.001, 30.0);
        assert_eq!(d.value, Vec3::zeros());
        for k in 1..2000 {
            d = d.step(
                &Vec3::new(5.0 + 2.0 * k as Real * 0.001, 0.0, 0.0),
                0.001,
                30.0,
            );
        }
        // f32: the finite difference of 2 mm steps at 9 m keeps about 3 digits.
        let tol = if core::mem::size_of::<Real>() == 4 {
            2e-2
        } else {
            1e-6
        };
        assert!((d.value.x - 2.0).abs() < tol, "{}", d.value.x);
    }
}
