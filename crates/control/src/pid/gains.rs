//! The PID law's gains and limits (`[controller.pid]` in a scenario), each under its PX4
//! parameter name.
//!
//! # Units and how PX4's defaults transfer
//! - The position and velocity gains are PX4's acceleration-based ones (`MPC_*_ACC`,
//!   m/s² per m/s): they carry no vehicle property and transfer as they are.
//! - The rate gains are PX4's, in PX4's **normalised torque** (1 = the axis' full differential
//!   authority). The stack scales them to N m with this vehicle's authority from the nominal
//!   parameters (Table I): roll and pitch d·b·(ω_max² − ω_min²) = 1.66 N m, yaw
//!   2c·(ω_max² − ω_min²) = 0.37 N m, which over Table I's inertia is 301 rad/s² (roll, pitch)
//!   and 34 rad/s² (yaw). So MC_ROLLRATE_P = 0.15 is 45 (rad/s²)/(rad/s) on this vehicle.
//! - Thrust limits are fractions of the largest collective thrust 4 b ω_max² (29.2 N), as PX4's
//!   normalised thrust; the hover thrust (PX4's `MPC_THR_HOVER`) is not a parameter here: it is
//!   m g of the nominal parameters (0.42 of full thrust).
//!
//! Where a value differs from PX4's default, its doc comment says why (measured on the
//! forest-fire mission and the control crate's closed-loop tests).

use crate::{
    params::{ConfigError, Expected},
    Real,
};

/// Gains and limits of the cascaded PID ([`crate::pid`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct PidGains {
    /// Horizontal position P gain, (m/s)/m. PX4 `MPC_XY_P`, default 0.95.
    pub xy_p: Real,
    /// Vertical position P gain, (m/s)/m. PX4 `MPC_Z_P`, default 1.0.
    pub z_p: Real,
    /// Horizontal velocity P gain, (m/s²)/(m/s). PX4 `MPC_XY_VEL_P_ACC`, default 1.8.
    pub xy_vel_p: Real,
    /// Horizontal velocity I gain, (m/s²)/m. PX4 `MPC_XY_VEL_I_ACC`, default 0.4.
    pub xy_vel_i: Real,
    /// Horizontal velocity D gain (on the measured acceleration), dimensionless (m/s² per m/s²).
    /// PX4 `MPC_XY_VEL_D_ACC`, default 0.2.
    pub xy_vel_d: Real,
    /// Vertical velocity P gain, (m/s²)/(m/s). PX4 `MPC_Z_VEL_P_ACC`, default 4.0.
    pub z_vel_p: Real,
    /// Vertical velocity I gain, (m/s²)/m. PX4 `MPC_Z_VEL_I_ACC`, default 2.0.
    pub z_vel_i: Real,
    /// Vertical velocity D gain, dimensionless. PX4 `MPC_Z_VEL_D_ACC`, default 0.
    pub z_vel_d: Real,
    /// Largest horizontal velocity setpoint, m/s. PX4 `MPC_XY_VEL_MAX`, default 12.
    pub xy_vel_max_mps: Real,
    /// Cut-off of the low-pass filter on the velocity derivative that the velocity D term uses,
    /// Hz. PX4 `MPC_VELD_LP`, default 5 (older PX4 releases; newer ones take the
    /// estimator's acceleration instead, which the [`crate::Estimate`] here does not carry).
    pub vel_deriv_cutoff_hz: Real,
    /// Smallest collective thrust in the position loop, fraction of 4 b ω_max². PX4
    /// `MPC_THR_MIN`, default 0.12.
    pub thr_min: Real,
    /// Largest collective thrust in the position loop, fraction of 4 b ω_max². PX4
    /// `MPC_THR_MAX`, default 1.
    pub thr_max: Real,
    /// Horizontal thrust kept in reserve when the vertical loop is given priority, fraction of
    /// 4 b ω_max². PX4 `MPC_THR_XY_MARG`, default 0.3.
    pub thr_xy_margin: Real,
    /// Attitude P gains roll, pitch, yaw, (rad/s)/rad. PX4 `MC_ROLL_P`, `MC_PITCH_P`,
    /// `MC_YAW_P`, defaults 6.5, 6.5, 2.8.
    pub att_p: [Real; 3],
    /// Weight of yaw against roll/pitch in the attitude error, in [0, 1]. PX4 `MC_YAW_WEIGHT`,
    /// default 0.4. The yaw P gain is divided by it, as PX4 does, so that a pure yaw error gets
    /// `MC_YAW_P`.
    pub yaw_weight: Real,
    /// Largest body-rate setpoints roll, pitch, yaw, rad/s. PX4 `MC_ROLLRATE_MAX`,
    /// `MC_PITCHRATE_MAX` (220°/s), `MC_YAWRATE_MAX` (200°/s).
    pub rate_max_rads: [Real; 3],
    /// Body-rate P gains roll, pitch, yaw, normalised torque per rad/s. PX4 `MC_ROLLRATE_P`,
    /// `MC_PITCHRATE_P`, `MC_YAWRATE_P`, defaults 0.15, 0.15, 0.2.
    pub rate_p: [Real; 3],
    /// Body-rate I gains, normalised torque per rad. PX4 `MC_ROLLRATE_I`, `MC_PITCHRATE_I`,
    /// `MC_YAWRATE_I`, defaults 0.2, 0.2, 0.1.
    pub rate_i: [Real; 3],
    /// Body-rate D gains (on the measured angular acceleration), normalised torque per rad/s².
    /// PX4 `MC_ROLLRATE_D`, `MC_PITCHRATE_D`, `MC_YAWRATE_D`, defaults 0.003, 0.003, 0.
    pub rate_d: [Real; 3],
    /// Body-rate feed-forward, normalised torque per rad/s of setpoint. PX4 `MC_ROLLRATE_FF`,
    /// `MC_PITCHRATE_FF`, `MC_YAWRATE_FF`, default 0.
    pub rate_ff: [Real; 3],
    /// Bound of each rate integrator, normalised torque. PX4 `MC_RR_INT_LIM`, `MC_PR_INT_LIM`,
    /// `MC_YR_INT_LIM`, default 0.3.
    pub rate_int_limit: [Real; 3],
    /// Cut-off of the low-pass filter on the body-rate derivative that the rate D term uses,
    /// Hz. PX4 `IMU_DGYRO_CUTOFF`, default 30.
    pub rate_deriv_cutoff_hz: Real,
}

impl Default for PidGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

const DEG: Real = crate::math::PI / 180.0;

impl PidGains {
    /// PX4's defaults (the field docs give each one); the [`Default`].
    pub const DEFAULT: PidGains = PidGains {
        xy_p: 0.95,
        z_p: 1.0,
        xy_vel_p: 1.8,
        xy_vel_i: 0.4,
        xy_vel_d: 0.2,
        z_vel_p: 4.0,
        z_vel_i: 2.0,
        z_vel_d: 0.0,
        xy_vel_max_mps: 12.0,
        vel_deriv_cutoff_hz: 5.0,
        thr_min: 0.12,
        thr_max: 1.0,
        thr_xy_margin: 0.3,
        att_p: [6.5, 6.5, 2.8],
        yaw_weight: 0.4,
        rate_max_rads: [220.0 * DEG, 220.0 * DEG, 200.0 * DEG],
        rate_p: [0.15, 0.15, 0.2],
        rate_i: [0.2, 0.2, 0.1],
        rate_d: [0.003, 0.003, 0.0],
        rate_ff: [0.0; 3],
        rate_int_limit: [0.3; 3],
        rate_deriv_cutoff_hz: 30.0,
    };

    /// Checks every value: gains finite and ≥ 0 (P gains > 0), limits > 0, thrust fractions
    /// 0 ≤ thr_min < thr_max ≤ 1, yaw weight in (0, 1], filter cut-offs > 0. Errors name the
    /// field below `[controller]` (`pid.rate_p[1]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let err = |field: &'static str, index: Option<usize>, value: Real, expected: Expected| {
            Err(ConfigError {
                section: "pid",
                field,
                index,
                value,
                expected,
            })
        };
        let positive = |field, index, v: Real, unit| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                err(field, index, v, Expected::Positive(unit))
            }
        };
        let non_negative = |field, index, v: Real, unit| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                err(field, index, v, Expected::NonNegative(unit))
            }
        };
        positive("xy_p", None, self.xy_p, "(m/s)/m")?;
        positive("z_p", None, self.z_p, "(m/s)/m")?;
        positive("xy_vel_p", None, self.xy_vel_p, "(m/s²)/(m/s)")?;
        non_negative("xy_vel_i", None, self.xy_vel_i, "(m/s²)/m")?;
        non_negative("xy_vel_d", None, self.xy_vel_d, "")?;
        positive("z_vel_p", None, self.z_vel_p, "(m/s²)/(m/s)")?;
        non_negative("z_vel_i", None, self.z_vel_i, "(m/s²)/m")?;
        non_negative("z_vel_d", None, self.z_vel_d, "")?;
        positive("xy_vel_max_mps", None, self.xy_vel_max_mps, "m/s")?;
        positive("vel_deriv_cutoff_hz", None, self.vel_deriv_cutoff_hz, "Hz")?;
        if !(self.thr_min.is_finite() && (0.0..1.0).contains(&self.thr_min)) {
            return err(
                "thr_min",
                None,
                self.thr_min,
                Expected::Range("a fraction of full thrust in [0, 1)"),
            );
        }
        if !(self.thr_max.is_finite() && self.thr_max > self.thr_min && self.thr_max <= 1.0) {
            return err(
                "thr_max",
                None,
                self.thr_max,
                Expected::Range("a fraction of full thrust in (thr_min, 1]"),
            );
        }
        if !(self.thr_xy_margin.is_finite() && (0.0..1.0).contains(&self.thr_xy_margin)) {
            return err(
                "thr_xy_margin",
                None,
                self.thr_xy_margin,
                Expected::Range("a fraction of full thrust in [0, 1)"),
            );
        }
        if !(self.yaw_weight.is_finite() && self.yaw_weight > 0.0 && self.yaw_weight <= 1.0) {
            return err(
                "yaw_weight",
                None,
                self.yaw_weight,
                Expected::Range("a number in (0, 1]"),
            );
        }
        for i in 0..3 {
            let at = Some(i);
            positive("att_p", at, self.att_p[i], "(rad/s)/rad")?;
            positive("rate_max_rads", at, self.rate_max_rads[i], "rad/s")?;
            positive(
                "rate_p",
                at,
                self.rate_p[i],
                "(normalised torque per rad/s)",
            )?;
            non_negative("rate_i", at, self.rate_i[i], "")?;
            non_negative("rate_d", at, self.rate_d[i], "")?;
            non_negative("rate_ff", at, self.rate_ff[i], "")?;
            positive(
                "rate_int_limit",
                at,
                self.rate_int_limit[i],
                "(normalised torque)",
            )?;
        }
        positive(
            "rate_deriv_cutoff_hz",
            None,
            self.rate_deriv_cutoff_hz,
            "Hz",
        )?;
        Ok(())
    }
}

/// Which control law the one stack runs (`[controller] law` in a scenario).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum ControlLaw {
    /// The paper's super-twisting sliding-mode laws ([`crate::stack`]); the default.
    #[default]
    Sta,
    /// The PX4-style cascaded PID ([`crate::pid`]).
    Pid,
}

impl ControlLaw {
    /// The default law: [`ControlLaw::Sta`].
    pub const DEFAULT: ControlLaw = ControlLaw::Sta;
    /// Every law, in the order `supertwist compare` lists them.
    pub const ALL: [ControlLaw; 2] = [ControlLaw::Sta, ControlLaw::Pid];

    /// The scenario spelling: `sta` or `pid`.
    pub const fn name(self) -> &'static str {
        match self {
            ControlLaw::Sta => "sta",
            ControlLaw::Pid => "pid",
        }
    }

    /// The law of a scenario spelling (`sta`, `pid`), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == name)
    }
}
