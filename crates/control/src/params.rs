//! The controller's configuration: its *nominal* view of the vehicle, its gains and its limits.
//!
//! These are separate from the plant's true parameters (crate `supertwist-model`), so that model
//! error can be studied: the simulator may fly a 1.5 kg plant with a controller that believes
//! 1.26 kg.

use core::fmt;

use crate::Real;

pub use crate::motor_lead::AttitudeLaw;
pub use crate::pid::{ControlLaw, PidGains};

/// The controller's nominal vehicle parameters. Defaults are the paper's Table I.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct NominalParams {
    /// Mass m, kg (Table I: 1.26).
    pub mass: Real,
    /// Arm length d, centre of mass to rotor shaft, m (Table I: 0.23).
    pub arm_length: Real,
    /// Inertia I_x, kg m² (Table I: 5.5e-3).
    pub ixx: Real,
    /// Inertia I_y, kg m² (Table I: 5.5e-3).
    pub iyy: Real,
    /// Inertia I_z, kg m² (Table I: 11e-3).
    pub izz: Real,
    /// Rotor inertia J, kg m² (Table I: 1.46e-3).
    pub rotor_inertia: Real,
    /// Thrust factor b, N s²/rad² (Table I: 9.4168e-6).
    pub thrust_coeff: Real,
    /// Drag (reaction torque) factor c, N m s²/rad² (Table I: 2.4483e-7).
    pub torque_coeff: Real,
    /// Gravity g, m/s² (Table I: 9.81).
    pub gravity: Real,
    /// Lowest rotor speed the mixer may command, rad/s. Documented choice: 100 rad/s, an idle
    /// speed that keeps the ESCs spinning (about 3 % of hover thrust).
    pub omega_min: Real,
    /// Highest rotor speed, rad/s. Documented choice: 880 rad/s, which gives a thrust-to-weight
    /// ratio of (880/572.8)² ≈ 2.36, typical of a 1.3 kg camera quadrotor.
    pub omega_max: Real,
    /// Nominal translational drag, ½ρC per axis divided by mass, 1/m (acceleration =
    /// coefficient × v|v|). Used as feed-forward of A_x, A_y, A_z with still air assumed.
    /// Documented choice: 0 (the paper treats A_i as an unknown perturbation for the STA).
    pub drag_accel_coeff: [Real; 3],
    /// Natural frequency ω_n of the nominal second-order motor response from commanded to
    /// actual rotor speed, rad/s. Default 50 rad/s, the plant's documented default
    /// (`supertwist-model`'s `motor_natural_freq`). Used by [`AttitudeLaw::ActuatorAware`] and
    /// [`AttitudeLaw::Predictive`] (the default).
    pub motor_natural_freq: Real,
    /// Damping ratio ζ of the nominal motor response, dimensionless. Default 1 (critically
    /// damped), the plant's documented default. Used by [`AttitudeLaw::ActuatorAware`] and
    /// [`AttitudeLaw::Predictive`].
    pub motor_damping: Real,
}

impl Default for NominalParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl NominalParams {
    /// Table I of the paper, the rotor-speed range and no nominal drag (the [`Default`]).
    pub const DEFAULT: NominalParams = {
        NominalParams {
            mass: 1.26,
            arm_length: 0.23,
            ixx: 5.5e-3,
            iyy: 5.5e-3,
            izz: 11e-3,
            rotor_inertia: 1.46e-3,
            thrust_coeff: 9.4168e-6,
            torque_coeff: 2.4483e-7,
            gravity: 9.81,
            omega_min: 100.0,
            omega_max: 880.0,
            drag_accel_coeff: [0.0; 3],
            motor_natural_freq: 50.0,
            motor_damping: 1.0,
        }
    };
}

impl NominalParams {
    /// Rotor speed at which the four rotors together carry the weight, rad/s.
    pub fn hover_omega(&self) -> Real {
        crate::math::sqrt(self.mass * self.gravity / (4.0 * self.thrust_coeff))
    }
    /// Largest total thrust the four rotors give at `omega_max`, N.
    pub fn max_thrust(&self) -> Real {
        4.0 * self.thrust_coeff * self.omega_max * self.omega_max
    }
}

/// Gains of the six channels, indexed [x, y, z, φ, θ, ψ] (the paper's i = 1, 3, 5, 7, 9, 11).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct Gains {
    /// STA proportional gains λ_i. Paper, Section V: [10, 10, 5, 15, 15, 5].
    pub lambda: [Real; 6],
    /// STA integral gains α_i. Paper, Section V: [10, 10, 1, 5, 5, 1].
    pub alpha: [Real; 6],
    /// Sliding-surface slopes k_i of σ_i = ż_i + k_i z_i, 1/s. Not given by the paper; see the
    /// `Default` impl for the choice.
    pub k: [Real; 6],
    /// Sigmoid steepness ε_i of sigm(ε, σ) = tanh(εσ), eq. (22), for the channels that use the
    /// sigmoid STA (x, y, z). Unused for φ, θ, ψ, which use sign() as eq. (17). Not given by the
    /// paper; see the `Default` impl.
    pub epsilon: [Real; 6],
    /// Bound on each STA integral state |v_i| (anti-windup), in the channel's V units
    /// (m/s² for x, y, z; rad/s² for φ, θ, ψ).
    pub integral_limit: [Real; 6],
}

/// Limits the modes and laws respect.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct Limits {
    /// Largest tilt reference (roll or pitch), rad. Default 35° as PX4's `MPC_MAN_TILT_MAX`.
    pub tilt_max_rad: Real,
    /// Largest yaw rate commanded by the yaw stick, rad/s. Default 150°/s as PX4's `MPC_MAN_Y_MAX`.
    pub yaw_rate_max_rads: Real,
    /// Largest climb rate commanded by the throttle stick in altitude mode, m/s. Default 3 m/s
    /// (PX4 `MPC_Z_VEL_MAX_UP`).
    pub climb_rate_max_mps: Real,
    /// Largest descent rate commanded by the throttle stick, m/s. Default 1.5 m/s
    /// (PX4 `MPC_Z_VEL_MAX_DN` is 1.5).
    pub descent_rate_max_mps: Real,
    /// Throttle deadzone around mid-stick in altitude mode (fraction of full stick). Default 0.1.
    pub throttle_deadzone: Real,
    /// Cruise speed of the autonomous mode, m/s. Default 2 m/s.
    pub cruise_speed_mps: Real,
    /// Horizontal acceleration limit of the autonomous trajectory, m/s². Default 1.5 m/s².
    pub accel_max_mps2: Real,
    /// Vertical speed for take-off and land items, m/s. Default 1 m/s up, 0.7 m/s down.
    pub takeoff_speed_mps: Real,
    /// Descent speed of a land item, m/s.
    pub land_speed_mps: Real,
    /// Largest tilt reference while a land item or a return-to-launch descends, rad; at most
    /// [`Self::tilt_max_rad`] applies. See [`crate::Setpoint::landing`]. PX4's `MPC_TILTMAX_LND`
    /// (12° by default) under its own name. Documented choice: 20°, measured on
    /// `supertwist campaign scenarios/forest_fire_campaign.toml --runs 1000`, whose final descent
    /// flies in the paper's 3 m/s wind interval plus up to 2 m/s of steady wind, gusts and
    /// turbulence: without the limit (35°) 4 runs touched down above 1 m/s, tilted by up to 24°
    /// after a GPS fix stepped the estimate near the ground; at 12° 2 did, blown off the landing
    /// point by a wind that 12° of tilt cannot hold and sliding back as they touched down; at
    /// 20°, none (with either attitude law that uses the lead).
    pub land_tilt_max_rad: Real,
    /// Default waypoint acceptance radius, m. Default 0.3 m.
    pub acceptance_radius_m: Real,
    /// Smallest value allowed for cos φ cos θ when dividing by it (eq. 18, 20). Default
    /// cos(60°)² = 0.25.
    pub min_tilt_cos: Real,
    /// Return altitude of a return-to-launch, m above home (PX4 `RTL_RETURN_ALT`): a vehicle
    /// lower than this first climbs to it over where it is, then flies home and lands; one
    /// already higher flies home at its altitude. Default 10 m, a documented choice for this
    /// simulator's 5 m missions (PX4 ships 60 m for fields with trees and buildings). 0: no
    /// climb.
    pub rtl_return_alt_m: Real,
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Limits {
    /// The documented defaults of each field (the [`Default`]).
    pub const DEFAULT: Limits = {
        Limits {
            tilt_max_rad: 35.0 * crate::math::PI / 180.0,
            yaw_rate_max_rads: 150.0 * crate::math::PI / 180.0,
            climb_rate_max_mps: 3.0,
            descent_rate_max_mps: 1.5,
            throttle_deadzone: 0.1,
            cruise_speed_mps: 2.0,
            accel_max_mps2: 1.5,
            takeoff_speed_mps: 1.0,
            land_speed_mps: 0.7,
            land_tilt_max_rad: 20.0 * crate::math::PI / 180.0,
            acceptance_radius_m: 0.3,
            min_tilt_cos: 0.25,
            rtl_return_alt_m: 10.0,
        }
    };
}

/// Everything the controller is configured with.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct ControllerConfig {
    /// Nominal vehicle parameters (`nominal` when serialised, as a scenario's
    /// `[controller.nominal]`).
    #[cfg_attr(feature = "serde", serde(rename = "nominal"))]
    pub vehicle: NominalParams,
    /// Gains.
    pub gains: Gains,
    /// Limits.
    pub limits: Limits,
    /// Which attitude law runs: the paper's explicit STA, or the STA with the nominal motor
    /// model taken into account (`attitude_law = "predictive"`, the default, `"actuator_aware"`
    /// or `"paper"`).
    pub attitude_law: AttitudeLaw,
    /// Which control law the stack runs: the paper's super-twisting laws, the default, or the
    /// PX4-style cascaded PID (`law = "sta" | "pid"`).
    pub law: ControlLaw,
    /// Gains and limits of the PID law (`[controller.pid]`, PX4's defaults), used when `law` is
    /// `pid`.
    pub pid: PidGains,
}

impl ControllerConfig {
    /// Every part at its default (the [`Default`]); a `const`, so that a flight build can place
    /// a controller in a `static`.
    pub const DEFAULT: ControllerConfig = ControllerConfig {
        vehicle: NominalParams::DEFAULT,
        gains: Gains::DEFAULT,
        limits: Limits::DEFAULT,
        attitude_law: AttitudeLaw::DEFAULT,
        law: ControlLaw::DEFAULT,
        pid: PidGains::DEFAULT,
    };
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Default for Gains {
    /// λ and α are the paper's (Section V). k, ε and the integral limits are documented choices,
    /// tuned on the forest-fire mission and on the closed-loop tests of the control crate:
    /// - k (1/s): roll and pitch 15 (error time constant 67 ms), yaw 3, altitude 2, x/y 2.
    /// - ε: 1 for x and y, 5 for z. Why so soft for x/y: near σ = 0 the sigmoid STA's
    ///   proportional term λ|σ|^½ tanh(εσ) ≈ λε|σ|^½σ has zero slope, while its integral
    ///   α tanh(εσ) ≈ αεσ does not, so the small-signal loop is an undamped oscillator
    ///   (ω = √(αε)) that only the attitude loop's lag and the |σ|^½ term act on. Its largest
    ///   slope, about 0.89 λ √ε at εσ ≈ 0.7, is the lateral velocity-loop gain, which must stay
    ///   below the attitude loop's bandwidth. With ε = 5 the forest-fire mission rolled ±0.6 rad
    ///   at 1 Hz; with ε = 2 or 3 a 1 m position step still ended in a ±0.1 m limit cycle on a
    ///   plant 15 % off nominal (`tests/closed_loop_position.rs`); ε = 1 settles every case
    ///   tried, on both dynamics and on a plant 20 % heavier with slower motors. The boundary
    ///   layer is |σ| ≲ 1/ε = 1 m/s; inside it the integral removes the steady-state error. The
    ///   altitude loop has no attitude loop inside it (only the motors), so z keeps the steeper
    ///   ε = 5 (boundary layer 0.2 m/s), which removes a mass error faster.
    /// - integral limits: 5 m/s² on x, y, z (half a g of disturbance); 100 rad/s² on φ, θ, ψ (a
    ///   third of the roll authority d·F_max/I_x ≈ 300 rad/s²).
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Gains {
    /// The defaults of [`Gains::default`] (whose documentation gives their reasons).
    pub const DEFAULT: Gains = {
        Gains {
            lambda: [10.0, 10.0, 5.0, 15.0, 15.0, 5.0],
            alpha: [10.0, 10.0, 1.0, 5.0, 5.0, 1.0],
            k: [2.0, 2.0, 2.0, 15.0, 15.0, 3.0],
            epsilon: [1.0, 1.0, 5.0, 0.0, 0.0, 0.0],
            integral_limit: [5.0, 5.0, 5.0, 100.0, 100.0, 100.0],
        }
    };
}

/// What a configuration value should have been ([`ConfigError::expected`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expected {
    /// A finite number > 0, in the unit given (empty: a plain number).
    Positive(&'static str),
    /// A finite number ≥ 0, in the unit given (empty: a plain number).
    NonNegative(&'static str),
    /// A rotor speed below the nominal hover speed, which is given, rad/s.
    BelowHoverOmega(Real),
    /// A finite rotor speed above the nominal hover speed, which is given, rad/s.
    AboveHoverOmega(Real),
    /// A range stated in words, e.g. `a number in [0, 0.5)`.
    Range(&'static str),
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let with_unit = |f: &mut fmt::Formatter<'_>, what: &str, unit: &str| {
            f.write_str(what)?;
            if unit.is_empty() {
                Ok(())
            } else {
                write!(f, " {unit}")
            }
        };
        match *self {
            Expected::Positive(unit) => with_unit(f, "a finite number > 0", unit),
            Expected::NonNegative(unit) => with_unit(f, "a finite number ≥ 0", unit),
            Expected::BelowHoverOmega(w) => {
                write!(f, "below the nominal hover speed {w:.1} rad/s")
            }
            Expected::AboveHoverOmega(w) => {
                write!(
                    f,
                    "a finite number above the nominal hover speed {w:.1} rad/s"
                )
            }
            Expected::Range(text) => f.write_str(text),
        }
    }
}

/// A [`ControllerConfig`] value out of its range: which field, its value and what was expected.
///
/// The field is named as a scenario file spells it below `[controller]`: section (`nominal`,
/// `gains`, `limits`), field, and for the per-channel arrays the index, e.g. `gains.lambda[3]`
/// ([`ConfigError::path`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigError {
    /// `nominal`, `gains`, `limits` or `pid`.
    pub section: &'static str,
    /// The field within the section (`lambda`, `tilt_max_rad`, ...).
    pub field: &'static str,
    /// The element of an array field (channel [x, y, z, φ, θ, ψ], or axis x, y, z).
    pub index: Option<usize>,
    /// The offending value, in the field's unit.
    pub value: Real,
    /// What was expected.
    pub expected: Expected,
}

/// The dotted path of a [`ConfigError`]'s field (`gains.lambda[3]`), for display.
#[derive(Clone, Copy, Debug)]
pub struct FieldPath<'a>(&'a ConfigError);

impl fmt::Display for FieldPath<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.0.section, self.0.field)?;
        match self.0.index {
            Some(i) => write!(f, "[{i}]"),
            None => Ok(()),
        }
    }
}

impl ConfigError {
    /// The field's path below `[controller]`, e.g. `gains.lambda[3]`.
    pub fn path(&self) -> FieldPath<'_> {
        FieldPath(self)
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` = {} is out of range: expected {}",
            self.path(),
            self.value,
            self.expected
        )
    }
}

/// One section's checks: each returns the first value out of range.
struct Checker {
    section: &'static str,
}

impl Checker {
    fn check(
        &self,
        ok: bool,
        field: &'static str,
        index: Option<usize>,
        value: Real,
        expected: Expected,
    ) -> Result<(), ConfigError> {
        if ok {
            Ok(())
        } else {
            Err(ConfigError {
                section: self.section,
                field,
                index,
                value,
                expected,
            })
        }
    }

    fn positive(
        &self,
        field: &'static str,
        index: Option<usize>,
        v: Real,
        unit: &'static str,
    ) -> Result<(), ConfigError> {
        let ok = v.is_finite() && v > 0.0;
        self.check(ok, field, index, v, Expected::Positive(unit))
    }

    fn non_negative(
        &self,
        field: &'static str,
        index: Option<usize>,
        v: Real,
        unit: &'static str,
    ) -> Result<(), ConfigError> {
        let ok = v.is_finite() && v >= 0.0;
        self.check(ok, field, index, v, Expected::NonNegative(unit))
    }
    /// A tilt angle in (0, 1.5) rad.
    fn tilt(&self, field: &'static str, t: Real) -> Result<(), ConfigError> {
        let ok = t.is_finite() && t > 0.0 && t < 1.5;
        let expected = Expected::Range("a number in (0, 1.5) rad (below 86°)");
        self.check(ok, field, None, t, expected)
    }
}

impl NominalParams {
    /// Checks every value: masses, lengths, inertias and coefficients positive (rotor inertia
    /// and drag feed-forward may be 0), and hover possible between `omega_min` and `omega_max`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = Checker { section: "nominal" };
        c.positive("mass", None, self.mass, "kg")?;
        c.positive("arm_length", None, self.arm_length, "m")?;
        c.positive("ixx", None, self.ixx, "kg m²")?;
        c.positive("iyy", None, self.iyy, "kg m²")?;
        c.positive("izz", None, self.izz, "kg m²")?;
        c.non_negative("rotor_inertia", None, self.rotor_inertia, "kg m²")?;
        c.positive("thrust_coeff", None, self.thrust_coeff, "N s²/rad²")?;
        c.positive("torque_coeff", None, self.torque_coeff, "N m s²/rad²")?;
        c.positive("gravity", None, self.gravity, "m/s²")?;
        c.non_negative("omega_min", None, self.omega_min, "rad/s")?;
        let hover = self.hover_omega();
        c.check(
            self.omega_min.is_finite() && self.omega_min < hover,
            "omega_min",
            None,
            self.omega_min,
            Expected::BelowHoverOmega(hover),
        )?;
        c.check(
            self.omega_max.is_finite() && self.omega_max > hover,
            "omega_max",
            None,
            self.omega_max,
            Expected::AboveHoverOmega(hover),
        )?;
        for (i, &v) in self.drag_accel_coeff.iter().enumerate() {
            c.non_negative("drag_accel_coeff", Some(i), v, "1/m")?;
        }
        c.positive("motor_natural_freq", None, self.motor_natural_freq, "rad/s")?;
        c.positive("motor_damping", None, self.motor_damping, "(dimensionless)")?;
        Ok(())
    }
}

impl Gains {
    /// Checks every channel, in order x, y, z, φ, θ, ψ: λ > 0, α ≥ 0, k ≥ 0, integral limit
    /// > 0, and ε > 0 on the sigmoid channels x, y, z (≥ 0 on the others, where it is unused).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = Checker { section: "gains" };
        for i in 0..6 {
            let at = Some(i);
            c.positive("lambda", at, self.lambda[i], "")?;
            c.non_negative("alpha", at, self.alpha[i], "")?;
            c.non_negative("k", at, self.k[i], "1/s")?;
            c.positive(
                "integral_limit",
                at,
                self.integral_limit[i],
                "(channel units)",
            )?;
            if i < 3 {
                c.positive("epsilon", at, self.epsilon[i], "(sigmoid channel)")?;
            } else {
                c.non_negative("epsilon", at, self.epsilon[i], "")?;
            }
        }
        Ok(())
    }
}

impl Limits {
    /// Checks every limit: tilt and land tilt in (0, 1.5) rad, rates and speeds > 0, deadzone in
    /// [0, 0.5), `min_tilt_cos` in (0, 1].
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = Checker { section: "limits" };
        c.tilt("tilt_max_rad", self.tilt_max_rad)?;
        c.positive("yaw_rate_max_rads", None, self.yaw_rate_max_rads, "rad/s")?;
        c.positive("climb_rate_max_mps", None, self.climb_rate_max_mps, "m/s")?;
        c.positive(
            "descent_rate_max_mps",
            None,
            self.descent_rate_max_mps,
            "m/s",
        )?;
        let d = self.throttle_deadzone;
        c.check(
            d.is_finite() && (0.0..0.5).contains(&d),
            "throttle_deadzone",
            None,
            d,
            Expected::Range("a number in [0, 0.5)"),
        )?;
        c.positive("cruise_speed_mps", None, self.cruise_speed_mps, "m/s")?;
        c.positive("accel_max_mps2", None, self.accel_max_mps2, "m/s²")?;
        c.positive("takeoff_speed_mps", None, self.takeoff_speed_mps, "m/s")?;
        c.positive("land_speed_mps", None, self.land_speed_mps, "m/s")?;
        c.tilt("land_tilt_max_rad", self.land_tilt_max_rad)?;
        c.positive("acceptance_radius_m", None, self.acceptance_radius_m, "m")?;
        c.non_negative("rtl_return_alt_m", None, self.rtl_return_alt_m, "m")?;
        let m = self.min_tilt_cos;
        c.check(
            m.is_finite() && m > 0.0 && m <= 1.0,
            "min_tilt_cos",
            None,
            m,
            Expected::Range("a number in (0, 1]"),
        )?;
        Ok(())
    }
}

impl ControllerConfig {
    /// Checks the nominal parameters, the gains, the limits and the PID gains, in that order, and returns the
    /// first value out of range. The one source of the configuration's ranges: the scenario
    /// file, the ground station's parameter protocol and [`crate::Controller::set_config`] all
    /// call it. The ranges keep every value finite and of the sign the laws need (no division
    /// by zero, no flipped sign); they do not check the paper's gain conditions (32) and (36)
    /// ([`crate::gain_conditions`] does).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.vehicle.validate()?;
        self.gains.validate()?;
        self.limits.validate()?;
        self.pid.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid() {
        assert_eq!(ControllerConfig::default().validate(), Ok(()));
    }

    #[test]
    fn an_error_names_the_path_value_and_range() {
        let mut c = ControllerConfig::default();
        c.gains.lambda[3] = -2.0;
        let e = c.validate().unwrap_err();
        assert_eq!((e.section, e.field, e.index), ("gains", "lambda", Some(3)));
        assert_eq!(e.value, -2.0);
        assert_eq!(e.expected, Expected::Positive(""));
        let mut s = ShortText {
            buf: [0; 128],
            len: 0,
        };
        core::fmt::write(&mut s, format_args!("{e}")).unwrap();
        assert_eq!(
            s.as_str(),
            "`gains.lambda[3]` = -2 is out of range: expected a finite number > 0"
        );
    }

    #[test]
    fn both_tilt_limits_are_checked_by_name() {
        for (land, tilt) in [(1.6, 0.6), (0.0, 0.6), (0.3, Real::NAN)] {
            let mut c = ControllerConfig::default();
            c.limits.land_tilt_max_rad = land;
            c.limits.tilt_max_rad = tilt;
            let e = c.validate().unwrap_err();
            let field = if tilt.is_nan() {
                "tilt_max_rad"
            } else {
                "land_tilt_max_rad"
            };
            assert_eq!((e.section, e.field), ("limits", field));
        }
    }

    #[test]
    fn hover_must_lie_between_the_rotor_speed_limits() {
        let mut c = ControllerConfig::default();
        c.vehicle.omega_max = 500.0;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "omega_max");
        assert!(matches!(e.expected, Expected::AboveHoverOmega(w) if w > 500.0));
    }

    #[test]
    fn set_config_refuses_an_invalid_config_and_keeps_the_one_in_force() {
        let mut ctl =
            crate::Controller::new(ControllerConfig::default(), crate::FlightMode::Manual);
        let mut bad = ControllerConfig::default();
        bad.limits.min_tilt_cos = 0.0;
        let e = ctl.set_config(bad).unwrap_err();
        assert_eq!((e.section, e.field), ("limits", "min_tilt_cos"));
        assert_eq!(*ctl.config(), ControllerConfig::default());
        let mut good = ControllerConfig::default();
        good.gains.lambda[0] = 12.0;
        assert_eq!(ctl.set_config(good), Ok(()));
        assert_eq!(*ctl.config(), good);
    }

    /// A fixed buffer to format into (the crate has no allocator).
    struct ShortText {
        buf: [u8; 128],
        len: usize,
    }

    impl ShortText {
        fn as_str(&self) -> &str {
            core::str::from_utf8(&self.buf[..self.len]).unwrap()
        }
    }

    impl fmt::Write for ShortText {
        fn write_str(&mut self, s: &str) -> fmt::Result {
            let end = self.len + s.len();
            if end > self.buf.len() {
                return Err(fmt::Error);
            }
            self.buf[self.len..end].copy_from_slice(s.as_bytes());
            self.len = end;
            Ok(())
        }
    }
}
