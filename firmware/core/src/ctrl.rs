//! Every use of the control crate's `Controller`: construction in place, the mission, one update.
//!
//! Kept in one small module so that changes of the controller's API touch only this file.

use core::hint::black_box;
use core::sync::atomic::{compiler_fence, Ordering};

use supertwist_control::{
    AttitudeLaw, Controller, ControllerConfig, Estimate, FlightMode, Inputs, ItemKind,
    MissionError, MissionItem, Sticks, Vec3, YawSetting,
};
use supertwist_pil_proto::{config_index as ci, step_flags, MissionItemWire, StepIn, StepOut};

use crate::Platform;

/// The controller type the device runs.
pub type Ctrl = Controller;

/// The controller as the `static` holds it before `Start`: built at compile time
/// (`Controller::new` is a `const fn`), so that it is never built on the stack.
pub const UNBUILT: Ctrl = Controller::new(ControllerConfig::DEFAULT, FlightMode::Manual);

/// Re-initialises the controller in place (`Controller::init`) with the `Config` payload's
/// values and initial mode. The device measures the stack this takes
/// (`Stats::construct_stack_bytes`).
pub fn build<'a>(
    c: &'a mut Ctrl,
    config: &[f32; supertwist_pil_proto::CONFIG_FLOATS],
    initial_mode: u8,
) -> &'a mut Ctrl {
    let cfg = controller_config(config);
    let mode = FlightMode::from_number(initial_mode).unwrap_or(FlightMode::Manual);
    c.init(cfg, mode);
    c
}

/// Loads the mission and arms, as the simulator does at t = 0. The error is the index of the
/// item the controller refused.
pub fn load_mission_and_arm(c: &mut Ctrl, items: &[MissionItem]) -> Result<(), u16> {
    c.set_mission(items).map_err(|e| match e {
        MissionError::TooManyItems { count } => count as u16,
        MissionError::InvalidItem { index } => index as u16,
    })?;
    c.arm();
    Ok(())
}

/// The controller's configuration from the `Config` payload (layout: `config_index`).
pub fn controller_config(v: &[f32; supertwist_pil_proto::CONFIG_FLOATS]) -> ControllerConfig {
    let six = |at: usize| -> [f32; 6] {
        let mut a = [0.0; 6];
        a.copy_from_slice(&v[at..at + 6]);
        a
    };
    let mut cfg = ControllerConfig::default();
    let n = &mut cfg.vehicle;
    let p = ci::VEHICLE;
    n.mass = v[p];
    n.arm_length = v[p + 1];
    n.ixx = v[p + 2];
    n.iyy = v[p + 3];
    n.izz = v[p + 4];
    n.rotor_inertia = v[p + 5];
    n.thrust_coeff = v[p + 6];
    n.torque_coeff = v[p + 7];
    n.gravity = v[p + 8];
    n.omega_min = v[p + 9];
    n.omega_max = v[p + 10];
    n.drag_accel_coeff = [v[p + 11], v[p + 12], v[p + 13]];
    let g = &mut cfg.gains;
    g.lambda = six(ci::LAMBDA);
    g.alpha = six(ci::ALPHA);
    g.k = six(ci::K);
    g.epsilon = six(ci::EPSILON);
    g.integral_limit = six(ci::INTEGRAL_LIMIT);
    let l = &mut cfg.limits;
    let p = ci::LIMITS;
    l.tilt_max_rad = v[p];
    l.yaw_rate_max_rads = v[p + 1];
    l.climb_rate_max_mps = v[p + 2];
    l.descent_rate_max_mps = v[p + 3];
    l.throttle_deadzone = v[p + 4];
    l.cruise_speed_mps = v[p + 5];
    l.accel_max_mps2 = v[p + 6];
    l.takeoff_speed_mps = v[p + 7];
    l.land_speed_mps = v[p + 8];
    l.acceptance_radius_m = v[p + 9];
    l.min_tilt_cos = v[p + 10];
    l.rtl_return_alt_m = v[ci::RTL_RETURN_ALT];
    l.land_tilt_max_rad = v[ci::LAND_TILT];
    cfg.attitude_law = if v[ci::ATTITUDE_LAW] == 0.0 {
        AttitudeLaw::Paper
    } else if v[ci::ATTITUDE_LAW] == 1.0 {
        AttitudeLaw::ActuatorAware
    } else {
        AttitudeLaw::Predictive
    };
    cfg.vehicle.motor_natural_freq = v[ci::MOTOR];
    cfg.vehicle.motor_damping = v[ci::MOTOR + 1];
    cfg
}

/// A mission item from the wire; `None` for an unknown kind or yaw kind.
pub fn mission_item(w: &MissionItemWire) -> Option<MissionItem> {
    let kind = match w.kind {
        0 => ItemKind::Takeoff,
        1 => ItemKind::Waypoint,
        2 => ItemKind::Land,
        3 => ItemKind::ReturnToLaunch,
        _ => return None,
    };
    let yaw = match w.yaw_kind {
        0 => YawSetting::Hold,
        1 => YawSetting::FaceTravel,
        2 => YawSetting::Heading(w.yaw_rad),
        _ => return None,
    };
    Some(MissionItem {
        kind,
        target: Vec3::new(w.target[0], w.target[1], w.target[2]),
        yaw,
        acceptance_radius_m: w.acceptance_radius_m,
        hold_s: w.hold_s,
        speed_mps: w.speed_mps,
    })
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// One controller update on the `Step` inputs; `ticks` in the reply is the tick count of the
/// `update` call alone (compiler fences and `black_box` keep the conversions outside it).
pub fn update<P: Platform>(c: &mut Ctrl, s: &StepIn, platform: &mut P) -> StepOut {
    let inputs = Inputs {
        estimate: Estimate {
            position: v3(s.position),
            velocity: v3(s.velocity),
            euler: v3(s.euler),
            euler_rate: v3(s.euler_rate),
            position_valid: s.position_valid,
            altitude_valid: s.altitude_valid,
        },
        sticks: Sticks {
            roll: s.sticks[0],
            pitch: s.sticks[1],
            yaw: s.sticks[2],
            throttle: s.sticks[3],
            valid: s.sticks_valid,
        },
        mode_request: s.mode_request.and_then(FlightMode::from_number),
        dt: s.dt,
    };
    let inputs = black_box(inputs);
    compiler_fence(Ordering::SeqCst);
    let t0 = platform.ticks();
    compiler_fence(Ordering::SeqCst);
    let out = c.update(&inputs);
    let out = black_box(out);
    compiler_fence(Ordering::SeqCst);
    let t1 = platform.ticks();
    compiler_fence(Ordering::SeqCst);
    // Telemetry is pulled after the timed update, as a flight stack publishing it would.
    let tel = &c.telemetry();
    let ev = &out.events;
    let mut flags = 0;
    let mut set = |on: bool, bit: u8| {
        if on {
            flags |= bit;
        }
    };
    set(tel.armed, step_flags::ARMED);
    set(tel.saturated, step_flags::SATURATED);
    set(tel.mission_complete, step_flags::MISSION_COMPLETE);
    set(ev.mode_changed.is_some(), step_flags::MODE_CHANGED);
    set(ev.refused.is_some(), step_flags::REFUSED);
    set(ev.waypoint_reached.is_some(), step_flags::WAYPOINT_REACHED);
    set(ev.disarmed, step_flags::DISARMED);
    StepOut {
        rotor_speed_cmd: out.rotor_speed_cmd,
        mode: tel.mode.number(),
        flags,
        mission_index: tel.mission_index,
        ticks: t1.wrapping_sub(t0),
    }
}
