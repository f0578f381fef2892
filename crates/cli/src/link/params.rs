//! The parameter table a ground station sees (PARAM_REQUEST_LIST / READ / SET) and the ULog
//! log records: the STA gains λ and α per channel, the sliding-surface slopes k, the sigmoid
//! steepness ε of the translational channels, and the tilt, rate and speed limits.
//!
//! Names follow PX4's style (upper case, ≤ 16 characters, a group prefix): `STA_LAM_<ch>`,
//! `STA_ALP_<ch>`, `STA_K_<ch>`, `STA_EPS_<ch>` with `<ch>` one of X, Y, Z, ROLL, PITCH, YAW;
//! `LIM_*` for [`supertwist_control::Limits`]. Angles are shown in degrees (as PX4's
//! `MPC_TILTMAX_AIR`), everything else in SI units. Values are `float` (MAV_PARAM_TYPE_REAL32).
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
        "LIM_ACC_RAD",
        acceptance_radius_m,
        1.0,
        "waypoint acceptance radius, m"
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
    fn values_lists_every_parameter() {
        let v = values(&ControllerConfig::default());
        assert_eq!(v.len(), PARAMS.len());
        assert_eq!(v[0], ("STA_LAM_X", 10.0));
    }
}
