//! Hold points captured at a mode's entry (PX4's `FlightTask::activate(last_setpoint)`,
//! ArduPilot's "keep the vertical target if it is already active"), so that the references are
//! continuous across a switch.

use super::{ModeInput, Previous};
use crate::{
    estimate::Estimate,
    math,
    params::ControllerConfig,
    setpoint::{AxisRef, HorizontalSetpoint, VerticalSetpoint},
    trajectory::RefState3,
    Real, Vec3,
};

/// A previous reference is kept at entry (instead of capturing the measured state) only if the
/// vehicle tracks it within this distance, m (documented choice: 1 m).
pub const CAPTURE_POS_TOL_M: Real = 1.0;
/// ... and within this velocity, m/s (documented choice: 1 m/s).
pub const CAPTURE_VEL_TOL_MPS: Real = 1.0;
/// ... and, for yaw, within this angle, rad (documented choice: 0.5 rad).
pub const CAPTURE_YAW_TOL_RAD: Real = 0.5;

/// World acceleration implied by thrust `u1` (N) at attitude `euler` with mass `mass` (kg) and
/// gravity `g` (m/s²): R(Θ) e₃ U1/m − g e₃ (eq. 8 without drag).
pub fn thrust_acceleration(u1: Real, euler: &Vec3, mass: Real, g: Real) -> Vec3 {
    let f = u1 / mass.max(1e-6);
    let axis = math::Trig::of(euler).thrust_axis();
    Vec3::new(f * axis.x, f * axis.y, f * axis.z - g)
}

fn clamp_norm(v: Vec3, max: Real) -> Vec3 {
    let n = v.norm();
    if n > max && n > 0.0 {
        v * (max / n)
    } else {
        v
    }
}
/// The acceleration the vehicle had under the previous command (bounded by `a_max`), used as
/// the initial acceleration of captured references so the feed-forward is continuous.
fn previous_acceleration(cfg: &ControllerConfig, est: &Estimate, previous: &Previous) -> Vec3 {
    let a = thrust_acceleration(
        previous.u_cmd[0],
        &est.euler,
        cfg.vehicle.mass,
        cfg.vehicle.gravity,
    );
    if math::vec_finite(&a) {
        clamp_norm(a, cfg.limits.accel_max_mps2.max(0.0))
    } else {
        Vec3::zeros()
    }
}

/// The 3-D reference a position-holding mode starts from at entry.
///
/// Per part: if the previous setpoint had a position reference (x/y, or z) that the vehicle
/// tracks within [`CAPTURE_POS_TOL_M`] / [`CAPTURE_VEL_TOL_MPS`], it is kept (with its velocity
/// and acceleration: the reference stays continuous, ArduPilot's "keep the vertical target");
/// otherwise the measured position and velocity are captured, with the acceleration the previous
/// thrust and attitude gave (zero at the first activation).
pub fn capture_position(input: &ModeInput<'_>, previous: Option<&Previous>) -> RefState3 {
    let est = input.estimate;
    let mut s = RefState3 {
        pos: est.position,
        vel: est.velocity,
        acc: Vec3::zeros(),
    };
    let Some(prev) = previous else {
        return s;
    };
    let a = previous_acceleration(input.config, est, prev);
    s.acc = a;
    let close = |r: &AxisRef, p: Real, v: Real| {
        r.pos.is_finite()
            && r.vel.is_finite()
            && r.acc.is_finite()
            && math::abs(r.pos - p) <= CAPTURE_POS_TOL_M
            && math::abs(r.vel - v) <= CAPTURE_VEL_TOL_MPS
    };
    if let HorizontalSetpoint::Position { x, y } = prev.setpoint.horizontal {
        if close(&x, est.position.x, est.velocity.x) && close(&y, est.position.y, est.velocity.y) {
            s.pos.x = x.pos;
            s.pos.y = y.pos;
            s.vel.x = x.vel;
            s.vel.y = y.vel;
            s.acc.x = x.acc;
            s.acc.y = y.acc;
        }
    }
    if let VerticalSetpoint::Altitude(z) = prev.setpoint.vertical {
        if close(&z, est.position.z, est.velocity.z) {
            s.pos.z = z.pos;
            s.vel.z = z.vel;
            s.acc.z = z.acc;
        }
    }
    s
}

/// The yaw reference at entry: the previous one if the vehicle tracks it within
/// [`CAPTURE_YAW_TOL_RAD`] (continuous reference), else the measured heading and rate.
pub fn capture_yaw(input: &ModeInput<'_>, previous: Option<&Previous>) -> AxisRef {
    let est = input.estimate;
    if let Some(prev) = previous {
        let y = prev.setpoint.yaw;
        if y.pos.is_finite()
            && y.vel.is_finite()
            && y.acc.is_finite()
            && math::abs(math::wrap_pi(y.pos - est.euler.z)) <= CAPTURE_YAW_TOL_RAD
        {
            return AxisRef {
                pos: math::wrap_pi(y.pos),
                ..y
            };
        }
    }
    AxisRef {
        pos: est.euler.z,
        vel: est.euler_rate.z,
        acc: 0.0,
    }
}
