//! The parameter table a ground station sees (PARAM_REQUEST_LIST / READ / SET) and the ULog
//! log records: the STA gains λ and α per channel, the sliding-surface slopes k, the sigmoid
//! steepness ε of the translational channels, and the tilt, rate and speed limits.
//!
//! Names follow PX4's style (upper case, ≤ 16 characters, a group prefix): `STA_LAM_<ch>`,
//! `STA_ALP_<ch>`, `STA_K_<ch>`, `STA_EPS_<ch>` with `<ch>` one of X, Y, Z, ROLL, PITCH, YAW;
//! `LIM_*` for [`supertwist_control::Limits`]; the PID law's gains (`[controller.pid]`) under
//! PX4's own names (`MPC_XY_P`, `MC_ROLLRATE_P`, ...). Angles are shown in degrees (as PX4's
//! `MPC_TILTMAX_AIR`), the PID's rate gains in PX4's normalised torque, everything else in SI
//! units. Values are `float` (MAV_PARAM_TYPE_REAL32).
//!
//! A value is accepted when the configuration with it passes
//! [`ControllerConfig::validate`], the control crate's one statement of the ranges (the same the
//! scenario file is checked against): every value finite and of the sign the laws need, so a
//! typo cannot make a law divide by zero or flip a sign. They do not check the paper's gain
//! conditions (`supertwist check-gains` does).

use supertwist_control::{ControllerConfig, Real};

/// Longest parameter name MAVLink carries (PARAM_VALUE.param_id is char\[16\]).
pub const MAX_NAME_LEN: usize = 16;

/// One parameter: its name, unit and where it lives in the [`ControllerConfig`].
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// MAVLink name (≤ 16 characters).
    pub name: &'static str,
    /// Unit and meaning.
    pub doc: &'static str,
    get: fn(&ControllerConfig) -> f64,
    set: fn(&mut ControllerConfig, f64),
}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name, self.doc)
    }
}

impl ParamSpec {
    /// The value in `config`, in the displayed unit.
    pub fn get(&self, config: &ControllerConfig) -> f32 {
        (self.get)(config) as f32
    }
}

macro_rules! gain {
    ($name:literal, $field:ident, $i:literal, $doc:literal) => {
        ParamSpec {
            name: $name,
            doc: $doc,
            get: |c| c.gains.$field[$i] as f64,
            set: |c, v| c.gains.$field[$i] = v as Real,
        }
    };
}

macro_rules! limit {
    ($name:literal, $field:ident, $scale:expr, $doc:literal) => {
        ParamSpec {
            name: $name,
            doc: $doc,
            get: |c| c.limits.$field as f64 * $scale,
            set: |c, v| c.limits.$field = (v / $scale) as Real,
        }
    };
}

/// A field of the PID law's gains (`[controller.pid]`), scalar or one element of an array,
/// shown in `$scale` times its unit.
macro_rules! pid {
    ($name:literal, $field:ident, $doc:literal) => {
        ParamSpec {
            name: $name,
            doc: $doc,
            get: |c| c.pid.$field as f64,
            set: |c, v| c.pid.$field = v as Real,
        }
    };
    ($name:literal, $field:ident [$i:literal], $scale:expr, $doc:literal) => {
        ParamSpec {
            name: $name,
            doc: $doc,
            get: |c| c.pid.$field[$i] as f64 * $scale,
            set: |c, v| c.pid.$field[$i] = (v / $scale) as Real,
        }
    };
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Every parameter, in the order PARAM_REQUEST_LIST sends them (`param_index`).
pub const PARAMS: &[ParamSpec] = &[
    gain!("STA_LAM_X", lambda, 0, "STA proportional gain λ1 (x)"),
    gain!("STA_LAM_Y", lambda, 1, "STA proportional gain λ3 (y)"),
    gain!("STA_LAM_Z", lambda, 2, "STA proportional gain λ5 (z)"),
    gain!("STA_LAM_ROLL", lambda, 3, "STA proportional gain λ7 (φ)"),
    gain!("STA_LAM_PITCH", lambda, 4, "STA proportional gain λ9 (θ)"),
    gain!("STA_LAM_YAW", lambda, 5, "STA proportional gain λ11 (ψ)"),
    gain!("STA_ALP_X", alpha, 0, "STA integral gain α1 (x)"),
    gain!("STA_ALP_Y", alpha, 1, "STA integral gain α3 (y)"),
    gain!("STA_ALP_Z", alpha, 2, "STA integral gain α5 (z)"),
    gain!("STA_ALP_ROLL", alpha, 3, "STA integral gain α7 (φ)"),
    gain!("STA_ALP_PITCH", alpha, 4, "STA integral gain α9 (θ)"),
    gain!("STA_ALP_YAW", alpha, 5, "STA integral gain α11 (ψ)"),
    gain!("STA_K_X", k, 0, "sliding-surface slope k1 (x), 1/s"),
    gain!("STA_K_Y", k, 1, "sliding-surface slope k3 (y), 1/s"),
    gain!("STA_K_Z", k, 2, "sliding-surface slope k5 (z), 1/s"),
    gain!("STA_K_ROLL", k, 3, "sliding-surface slope k7 (φ), 1/s"),
    gain!("STA_K_PITCH", k, 4, "sliding-surface slope k9 (θ), 1/s"),
    gain!("STA_K_YAW", k, 5, "sliding-surface slope k11 (ψ), 1/s"),
    gain!("STA_EPS_X", epsilon, 0, "sigmoid steepness ε (x), eq. 22"),
    gain!("STA_EPS_Y", epsilon, 1, "sigmoid steepness ε (y), eq. 22"),
    gain!("STA_EPS_Z", epsilon, 2, "sigmoid steepness ε (z), eq. 22"),
    limit!(
        "LIM_TILT_DEG",
        tilt_max_rad,
        DEG,
        "largest tilt reference, deg"
    ),
    limit!(
        "LIM_YAWRATE_DEG",
        yaw_rate_max_rads,
        DEG,
        "largest yaw-stick rate, deg/s"
    ),
    limit!(
        "LIM_CLIMB",
        climb_rate_max_mps,
        1.0,
        "largest stick climb rate, m/s"
    ),
    limit!(
        "LIM_DESCENT",
        descent_rate_max_mps,
        1.0,
        "largest stick descent rate, m/s"
    ),
    limit!(
        "LIM_CRUISE",
        cruise_speed_mps,
        1.0,
        "autonomous cruise speed, m/s"
    ),
    limit!(
        "LIM_ACCEL",
        accel_max_mps2,
        1.0,
        "trajectory acceleration limit, m/s²"
    ),
    limit!(
        "LIM_TKO_SPD",
        takeoff_speed_mps,
        1.0,
        "take-off climb speed, m/s"
    ),
    limit!(
        "LIM_LND_SPD",
        land_speed_mps,
        1.0,
        "landing descent speed, m/s"
    ),
    limit!(
        "MPC_TILTMAX_LND",
        land_tilt_max_rad,
        DEG,
        "largest tilt reference while landing, deg (PX4's name)"
    ),
    limit!(
        "LIM_ACC_RAD",
        acceptance_radius_m,
        1.0,
        "waypoint acceptance radius, m"
    ),
    limit!(
        "RTL_RETURN_ALT",
        rtl_return_alt_m,
        1.0,
        "return-to-launch altitude above home, m (a lower vehicle climbs to it first)"
    ),
    // The PID law ([controller.pid], used with law = "pid"), under PX4's own names and units.
    pid!("MPC_XY_P", xy_p, "PID: horizontal position P gain, (m/s)/m"),
    pid!("MPC_Z_P", z_p, "PID: vertical position P gain, (m/s)/m"),
    pid!(
        "MPC_XY_VEL_P_ACC",
        xy_vel_p,
        "PID: horizontal velocity P gain, (m/s²)/(m/s)"
    ),
    pid!(
        "MPC_XY_VEL_I_ACC",
        xy_vel_i,
        "PID: horizontal velocity I gain, (m/s²)/m"
    ),
    pid!(
        "MPC_XY_VEL_D_ACC",
        xy_vel_d,
        "PID: horizontal velocity D gain"
    ),
    pid!(
        "MPC_Z_VEL_P_ACC",
        z_vel_p,
        "PID: vertical velocity P gain, (m/s²)/(m/s)"
    ),
    pid!(
        "MPC_Z_VEL_I_ACC",
        z_vel_i,
        "PID: vertical velocity I gain, (m/s²)/m"
    ),
    pid!("MPC_Z_VEL_D_ACC", z_vel_d, "PID: vertical velocity D gain"),
    pid!(
        "MPC_XY_VEL_MAX",
        xy_vel_max_mps,
        "PID: largest horizontal velocity, m/s"
    ),
    pid!(
        "MPC_VELD_LP",
        vel_deriv_cutoff_hz,
        "PID: velocity-derivative low pass, Hz"
    ),
    pid!(
        "MPC_THR_MIN",
        thr_min,
        "PID: smallest collective thrust, fraction of full"
    ),
    pid!(
        "MPC_THR_MAX",
        thr_max,
        "PID: largest collective thrust, fraction of full"
    ),
    pid!(
        "MPC_THR_XY_MARG",
        thr_xy_margin,
        "PID: horizontal thrust margin, fraction of full"
    ),
    pid!(
        "MC_ROLL_P",
        att_p[0],
        1.0,
        "PID: roll attitude P gain, (rad/s)/rad"
    ),
    pid!(
        "MC_PITCH_P",
        att_p[1],
        1.0,
        "PID: pitch attitude P gain, (rad/s)/rad"
    ),
    pid!(
        "MC_YAW_P",
        att_p[2],
        1.0,
        "PID: yaw attitude P gain, (rad/s)/rad"
    ),
    pid!(
        "MC_YAW_WEIGHT",
        yaw_weight,
        "PID: yaw weight in the attitude error, (0, 1]"
    ),
    pid!(
        "MC_ROLLRATE_MAX",
        rate_max_rads[0],
        DEG,
        "PID: largest roll rate, deg/s"
    ),
    pid!(
        "MC_PITCHRATE_MAX",
        rate_max_rads[1],
        DEG,
        "PID: largest pitch rate, deg/s"
    ),
    pid!(
        "MC_YAWRATE_MAX",
        rate_max_rads[2],
        DEG,
        "PID: largest yaw rate, deg/s"
    ),
    pid!(
        "MC_ROLLRATE_P",
        rate_p[0],
        1.0,
        "PID: roll-rate P gain, normalised torque per rad/s"
    ),
    pid!("MC_ROLLRATE_I", rate_i[0], 1.0, "PID: roll-rate I gain"),
    pid!("MC_ROLLRATE_D", rate_d[0], 1.0, "PID: roll-rate D gain"),
    pid!(
        "MC_ROLLRATE_FF",
        rate_ff[0],
        1.0,
        "PID: roll-rate feed-forward"
    ),
    pid!(
        "MC_RR_INT_LIM",
        rate_int_limit[0],
        1.0,
        "PID: roll-rate integrator limit"
    ),
    pid!(
        "MC_PITCHRATE_P",
        rate_p[1],
        1.0,
        "PID: pitch-rate P gain, normalised torque per rad/s"
    ),
    pid!("MC_PITCHRATE_I", rate_i[1], 1.0, "PID: pitch-rate I gain"),
    pid!("MC_PITCHRATE_D", rate_d[1], 1.0, "PID: pitch-rate D gain"),
    pid!(
        "MC_PITCHRATE_FF",
        rate_ff[1],
        1.0,
        "PID: pitch-rate feed-forward"
    ),
    pid!(
        "MC_PR_INT_LIM",
        rate_int_limit[1],
        1.0,
        "PID: pitch-rate integrator limit"
    ),
    pid!(
        "MC_YAWRATE_P",
        rate_p[2],
        1.0,
        "PID: yaw-rate P gain, normalised torque per rad/s"
    ),
    pid!("MC_YAWRATE_I", rate_i[2], 1.0, "PID: yaw-rate I gain"),
    pid!("MC_YAWRATE_D", rate_d[2], 1.0, "PID: yaw-rate D gain"),
    pid!(
        "MC_YAWRATE_FF",
        rate_ff[2],
        1.0,
        "PID: yaw-rate feed-forward"
    ),
    pid!(
        "MC_YR_INT_LIM",
        rate_int_limit[2],
        1.0,
        "PID: yaw-rate integrator limit"
    ),
    pid!(
        "IMU_DGYRO_CUTOFF",
        rate_deriv_cutoff_hz,
        "PID: body-rate-derivative low pass, Hz"
    ),
];

/// The index and spec of a parameter by name (exact, case-sensitive as MAVLink).
pub fn find(name: &str) -> Option<(usize, &'static ParamSpec)> {
    PARAMS.iter().enumerate().find(|(_, p)| p.name == name)
}

/// Sets a parameter in `config` if the configuration with the new value passes
/// [`ControllerConfig::validate`]; otherwise `config` is unchanged. Returns the value stored (read
/// back, so rounding through f32/Real is what the ground station is told), or a reason naming
/// the parameter, the value and the accepted range.
pub fn set(config: &mut ControllerConfig, name: &str, value: f32) -> Result<f32, String> {
    let (_, spec) = find(name).ok_or_else(|| format!("unknown parameter {name}"))?;
    let mut next = *config;
    (spec.set)(&mut next, value as f64);
    next.validate()
        .map_err(|e| format!("{name}: {value} refused: {e}"))?;
    *config = next;
    Ok(spec.get(config))
}

/// (name, value) of every parameter, e.g. for the ULog parameter section.
pub fn values(config: &ControllerConfig) -> Vec<(&'static str, f32)> {
    PARAMS.iter().map(|p| (p.name, p.get(config))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_short() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert!(p.name.len() <= MAX_NAME_LEN, "{}", p.name);
            assert!(p
                .name
                .bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_'));
            assert_eq!(find(p.name).unwrap().0, i, "duplicate {}", p.name);
        }
    }

    #[test]
    fn set_writes_the_right_field() {
        let mut cfg = ControllerConfig::default();
        assert_eq!(set(&mut cfg, "STA_LAM_X", 12.5), Ok(12.5));
        assert_eq!(cfg.gains.lambda[0], 12.5);
        assert_eq!(set(&mut cfg, "STA_ALP_ROLL", 6.0), Ok(6.0));
        assert_eq!(cfg.gains.alpha[3], 6.0);
        assert_eq!(set(&mut cfg, "STA_K_Z", 3.0), Ok(3.0));
        assert_eq!(cfg.gains.k[2], 3.0);
        let v = set(&mut cfg, "LIM_TILT_DEG", 20.0).unwrap();
        assert!((v - 20.0).abs() < 1e-4);
        assert!((cfg.limits.tilt_max_rad - 20f64.to_radians() as Real).abs() < 1e-6);
        assert_eq!(set(&mut cfg, "LIM_CRUISE", 4.0), Ok(4.0));
        assert_eq!(cfg.limits.cruise_speed_mps, 4.0);
        // Nothing else changed.
        let mut expect = ControllerConfig::default();
        expect.gains.lambda[0] = 12.5;
        expect.gains.alpha[3] = 6.0;
        expect.gains.k[2] = 3.0;
        expect.limits.tilt_max_rad = cfg.limits.tilt_max_rad;
        expect.limits.cruise_speed_mps = 4.0;
        assert_eq!(cfg, expect);
    }

    #[test]
    fn bad_values_and_names_are_refused_without_change() {
        let mut cfg = ControllerConfig::default();
        for v in [f32::NAN, f32::INFINITY, -1.0, 0.0] {
            let e = set(&mut cfg, "STA_LAM_Z", v).unwrap_err();
            assert!(
                e.contains("gains.lambda[2]") && e.contains("out of range"),
                "{e}"
            );
        }
        // A tilt limit the control crate's range refuses, given in degrees.
        let e = set(&mut cfg, "LIM_TILT_DEG", 120.0).unwrap_err();
        assert!(e.contains("limits.tilt_max_rad"), "{e}");
        assert!(set(&mut cfg, "sta_lam_z", 1.0).is_err());
        assert!(set(&mut cfg, "NOPE", 1.0).unwrap_err().contains("unknown"));
        assert_eq!(cfg, ControllerConfig::default());
    }

    #[test]
    fn pid_gains_go_by_their_px4_names_and_units() {
        let mut cfg = ControllerConfig::default();
        assert_eq!(set(&mut cfg, "MC_ROLLRATE_P", 0.12), Ok(0.12));
        assert_eq!(cfg.pid.rate_p[0], 0.12f32 as Real);
        assert_eq!(set(&mut cfg, "MPC_XY_VEL_P_ACC", 2.5), Ok(2.5));
        assert_eq!(cfg.pid.xy_vel_p, 2.5);
        // PX4 shows rate limits in deg/s.
        let (_, spec) = find("MC_YAWRATE_MAX").unwrap();
        assert!((spec.get(&ControllerConfig::default()) - 200.0).abs() < 1e-3);
        let e = set(&mut cfg, "MC_YAW_WEIGHT", 1.5).unwrap_err();
        assert!(e.contains("pid.yaw_weight"), "{e}");
        assert_eq!(
            cfg.pid.yaw_weight,
            ControllerConfig::default().pid.yaw_weight
        );
    }

    #[test]
    fn values_lists_every_parameter() {
        let v = values(&ControllerConfig::default());
        assert_eq!(v.len(), PARAMS.len());
        assert_eq!(v[0], ("STA_LAM_X", 10.0));
    }
}
