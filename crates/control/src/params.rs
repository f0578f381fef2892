//! The controller's configuration: its *nominal* view of the vehicle, its gains and its limits.
//!
//! These are separate from the plant's true parameters (crate `supertwist-model`), so that model
//! error can be studied: the simulator may fly a 1.5 kg plant with a controller that believes
//! 1.26 kg.

use crate::Real;

pub use crate::motor_lead::AttitudeLaw;

/// The controller's nominal vehicle parameters. Defaults are the paper's Table I.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// (`supertwist-model`'s `VehicleParams::motor_natural_freq`). Used by
    /// [`AttitudeLaw::ActuatorAware`] only.
    pub motor_natural_freq: Real,
    /// Damping ratio ζ of the nominal motor response, dimensionless. Default 1 (critically
    /// damped), the plant's documented default. Used by [`AttitudeLaw::ActuatorAware`] only.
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
    /// Default waypoint acceptance radius, m. Default 0.3 m.
    pub acceptance_radius_m: Real,
    /// Smallest value allowed for cos φ cos θ when dividing by it (eq. 18, 20). Default
    /// cos(60°)² = 0.25.
    pub min_tilt_cos: Real,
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
            acceptance_radius_m: 0.3,
            min_tilt_cos: 0.25,
        }
    };
}

/// Everything the controller is configured with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Nominal vehicle parameters.
    pub vehicle: NominalParams,
    /// Gains.
    pub gains: Gains,
    /// Limits.
    pub limits: Limits,
    /// Which attitude law runs: the paper's explicit STA, or the STA with the nominal motor
    /// model taken into account.
    pub attitude_law: AttitudeLaw,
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

impl ControllerConfig {
    /// Every part at its default (the [`Default`]); a `const`, so that a flight build can place
    /// a controller in a `static`.
    pub const DEFAULT: ControllerConfig = ControllerConfig {
        vehicle: NominalParams::DEFAULT,
        gains: Gains::DEFAULT,
        limits: Limits::DEFAULT,
        attitude_law: AttitudeLaw::DEFAULT,
    };
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A configuration value out of its range: the field (as the scenario spells it), its value and
/// what was expected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigError {
    /// The field, e.g. `gains.lambda`.
    pub field: &'static str,
    /// The offending value.
    pub value: Real,
    /// What was expected, e.g. "finite and > 0".
    pub expected: &'static str,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{} = {}: expected {}",
            self.field, self.value, self.expected
        )
    }
}

impl ControllerConfig {
    /// Checks that every gain is finite and positive (integral limits not negative), and that the
    /// nominal mass, inertias, thrust factor and arm length are finite and positive.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |field: &'static str, values: &[Real]| {
            for &value in values {
                if !(value.is_finite() && value > 0.0) {
                    return Err(ConfigError {
                        field,
                        value,
                        expected: "finite and > 0",
                    });
                }
            }
            Ok(())
        };
        let g = &self.gains;
        positive("gains.lambda", &g.lambda)?;
        positive("gains.alpha", &g.alpha)?;
        positive("gains.k", &g.k)?;
        positive("gains.epsilon", &g.epsilon[..3])?;
        for &value in &g.integral_limit {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ConfigError {
                    field: "gains.integral_limit",
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        let v = &self.vehicle;
        positive(
            "nominal",
            &[
                v.mass,
                v.arm_length,
                v.ixx,
                v.iyy,
                v.izz,
                v.thrust_coeff,
                v.torque_coeff,
                v.motor_natural_freq,
                v.motor_damping,
            ],
        )
    }
}
