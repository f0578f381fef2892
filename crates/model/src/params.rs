//! The plant's true physical parameters: the paper's Table I plus the values the paper omits.
//!
//! Every field is a plain public value with its unit and its source. `Default` is Table I for the
//! values the paper gives and a documented choice for the others. The scenario TOML embeds this
//! struct directly as its `[vehicle]` section, so a missing key takes its default and an unknown
//! key is an error.

use serde::{Deserialize, Serialize};

/// A parameter (or initial-state value) outside its accepted range.
///
/// `field` names the value as a user would write it (`"mass"`, `"inertia"`, `"wind[1].ramp_s"`,
/// `"initial.position[2]"`), `value` is what was given and `expected` the accepted range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid value for `{field}`: {value} (expected {expected})")]
pub struct ParamError {
    /// Name of the offending field, as written in the scenario file.
    pub field: String,
    /// The rejected value (in the field's own unit).
    pub value: f64,
    /// The accepted range, in words (e.g. "a finite number > 0 kg").
    pub expected: String,
    /// Another field of the same check with its value and the range it would need, given the
    /// others: (field, value, expected). A scenario blames it when its file writes it and not
    /// `field`.
    pub alternative: Option<(String, f64, String)>,
}

impl ParamError {
    /// Builds an error for `field` holding `value`, which should have been `expected`.
    pub fn new(field: impl Into<String>, value: f64, expected: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value,
            expected: expected.into(),
            alternative: None,
        }
    }

    /// The same error, with `field` = `value` (needing `expected`) as the alternative culprit.
    pub fn or(mut self, field: &str, value: f64, expected: impl Into<String>) -> Self {
        self.alternative = Some((field.into(), value, expected.into()));
        self
    }
}

/// Physical parameters of the quadrotor plant (SI units).
///
/// Table I of the paper gives m, d, I_x, I_y, I_z, J, b, c and g. The paper's simulation also
/// uses rotor-speed limits, second-order motor dynamics and aerodynamic coefficients without
/// giving them; the values chosen here are documented on each field.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Mass m, kg. Table I: 1.26.
    pub mass: f64,
    /// Arm length d, centre of mass to rotor shaft, m. Table I: 0.23.
    pub arm_length: f64,
    /// Principal moment of inertia I_x about body x, kg m². Table I: 5.5e-3.
    pub ixx: f64,
    /// Principal moment of inertia I_y about body y, kg m². Table I: 5.5e-3.
    pub iyy: f64,
    /// Principal moment of inertia I_z about body z, kg m². Table I: 11e-3.
    pub izz: f64,
    /// Rotor inertia J (gyroscopic term of eq. (4)), kg m². Table I: 1.46e-3.
    pub rotor_inertia: f64,
    /// Thrust factor b of F_i = b ω_i², N s²/rad². Table I: 9.4168e-6.
    pub thrust_coeff: f64,
    /// Reaction-torque (drag) factor c of the rotor torque c ω_i², N m s²/rad². Table I:
    /// 2.4483e-7. (Eq. (5) writes U4 = c Σ(−1)^i F_i, which is off in units; the torque is
    /// c ω_i², see `rotor::wrench`.)
    pub torque_coeff: f64,
    /// Gravitational acceleration g, m/s², acting along world −z. Table I: 9.81.
    pub gravity: f64,
    /// Lowest rotor speed ω_min, rad/s: commands are saturated to it (armed motors idle).
    /// Documented choice: 100 rad/s, an idle speed that keeps the ESCs spinning and gives about
    /// 3 % of hover thrust. Same value as the controller's nominal default.
    pub omega_min: f64,
    /// Highest rotor speed ω_max, rad/s: commands and the actual speed are saturated to it.
    /// Documented choice: 880 rad/s, a thrust-to-weight ratio (880/572.8)² ≈ 2.36, typical of a
    /// 1.3 kg camera quadrotor. Same value as the controller's nominal default.
    pub omega_max: f64,
    /// Natural frequency ω_n of the second-order motor response from commanded to actual rotor
    /// speed, rad/s. Documented choice: 50 rad/s. With `motor_damping` = 1 this is two real
    /// poles with 20 ms time constants, i.e. a 10–90 % rise time of 67 ms: the mechanical
    /// time constant of a 10-inch propeller on a ~900 KV motor (20–40 ms) in series with the
    /// ESC's command filtering. The paper uses second-order motors but gives no values.
    pub motor_natural_freq: f64,
    /// Damping ratio ζ of the second-order motor response, dimensionless. Documented choice:
    /// 1.0 (critically damped): an open-loop ESC and a propeller load have no mechanism that
    /// makes the speed overshoot, so the two poles are real.
    pub motor_damping: f64,
    /// Air density ρ of A = ½ρC W|W|, kg/m³. Documented choice: 1.225, ISA sea level.
    pub air_density: f64,
    /// Translational drag coefficients C_x, C_y, C_z along world x, y, z, m² (drag coefficient
    /// times reference area). Documented choice: [0.1, 0.1, 0.15]. A 1.3 kg quadrotor shows
    /// ≈ 0.05–0.1 m² of frontal area with C_d ≈ 1; 0.1 m² gives 1.5 N of drag at 5 m/s and a
    /// top speed near 11 m/s at 30° of tilt. Seen from above the rotor disks (≈ 0.2 m²) add
    /// area, hence the larger vertical value.
    pub drag_coeff: [f64; 3],
    /// Rotational drag coefficients C_p, C_q, C_r of T_aero = ½ρC_rot ⊙ Ω|Ω| about body x, y, z,
    /// m⁵ (torque N m = kg/m³ · m⁵ · rad²/s²). Documented choice: [2.5e-4, 2.5e-4, 7e-5]. Roll
    /// and pitch: two rotor disks at the arm tips moving normal to their plane, each with
    /// C_d·A ≈ 0.01 m², give 2 · 0.01 · d³ ≈ 2.4e-4. Yaw: four arms of 2 cm height moving
    /// edgewise (C_d ≈ 1.2) give C_d · h · d⁴ ≈ 6.7e-5. Both rounded up.
    pub rotational_drag_coeff: [f64; 3],
    /// Largest speed |v| at ground contact that is a landing, m/s; a faster touchdown is a crash.
    /// Documented choice: 1.0 m/s, the impact speed of a 5 cm drop, which the skids and frame
    /// of a 1.3 kg quadrotor absorb; the controller's landing descent of 0.7 m/s has 30 % margin.
    pub max_touchdown_speed: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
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
            motor_natural_freq: 50.0,
            motor_damping: 1.0,
            air_density: 1.225,
            drag_coeff: [0.1, 0.1, 0.15],
            rotational_drag_coeff: [2.5e-4, 2.5e-4, 7e-5],
            max_touchdown_speed: 1.0,
        }
    }
}

impl Params {
    /// Rotor speed at which the four rotors together carry the weight, √(m g / 4b), rad/s.
    /// With Table I: ≈ 572.8 rad/s.
    pub fn hover_rotor_speed(&self) -> f64 {
        (self.mass * self.gravity / (4.0 * self.thrust_coeff)).sqrt()
    }

    /// Largest force of one rotor, b ω_max², N.
    pub fn max_rotor_force(&self) -> f64 {
        self.thrust_coeff * self.omega_max * self.omega_max
    }

    /// Thrust-to-weight ratio at full rotor speed, 4 b ω_max² / (m g), dimensionless.
    pub fn thrust_to_weight(&self) -> f64 {
        4.0 * self.max_rotor_force() / (self.mass * self.gravity)
    }

    /// Body inertia diagonal [I_x, I_y, I_z], kg m².
    pub fn inertia(&self) -> [f64; 3] {
        [self.ixx, self.iyy, self.izz]
    }

    /// Checks every value for physical sense. The first offending field is reported with its
    /// value and its accepted range.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("mass", self.mass, "kg")?;
        positive("arm_length", self.arm_length, "m")?;
        positive("ixx", self.ixx, "kg m²")?;
        positive("iyy", self.iyy, "kg m²")?;
        positive("izz", self.izz, "kg m²")?;
        non_negative("rotor_inertia", self.rotor_inertia, "kg m²")?;
        positive("thrust_coeff", self.thrust_coeff, "N s²/rad²")?;
        non_negative("torque_coeff", self.torque_coeff, "N m s²/rad²")?;
        positive("gravity", self.gravity, "m/s²")?;
        // Triangle inequality of a rigid body's principal moments.
        let i = self.inertia();
        for k in 0..3 {
            let (a, b) = (i[(k + 1) % 3], i[(k + 2) % 3]);
            if i[k] > a + b {
                return Err(ParamError::new(
                    ["ixx", "iyy", "izz"][k],
                    i[k],
                    format!("at most the sum of the other two moments ({} kg m²)", a + b),
                ));
            }
        }
        let hover = self.hover_rotor_speed();
        non_negative("omega_min", self.omega_min, "rad/s")?;
        if self.omega_min >= hover {
            return Err(ParamError::new(
                "omega_min",
                self.omega_min,
                format!("below the hover rotor speed {hover:.1} rad/s (idle must let the vehicle descend)"),
            ));
        }
        finite("omega_max", self.omega_max)?;
        if self.omega_max <= hover {
            // Hover needs 4 b ω² = m g: the largest mass these rotors hold up.
            let max_mass = 4.0 * self.thrust_coeff * self.omega_max * self.omega_max / self.gravity;
            return Err(ParamError::new(
                "omega_max",
                self.omega_max,
                format!("above the hover rotor speed {hover:.1} rad/s"),
            )
            .or(
                "mass",
                self.mass,
                format!(
                    "below {max_mass:.3} kg, the most that rotors limited to omega_max = {} rad/s \
                     can hover (raise vehicle.omega_max for a heavier vehicle)",
                    self.omega_max
                ),
            ));
        }
        positive("motor_natural_freq", self.motor_natural_freq, "rad/s")?;
        positive("motor_damping", self.motor_damping, "(dimensionless)")?;
        non_negative("air_density", self.air_density, "kg/m³")?;
        for (k, &v) in self.drag_coeff.iter().enumerate() {
            non_negative(&format!("drag_coeff[{k}]"), v, "m²")?;
        }
        for (k, &v) in self.rotational_drag_coeff.iter().enumerate() {
            non_negative(&format!("rotational_drag_coeff[{k}]"), v, "m⁵")?;
        }
        positive("max_touchdown_speed", self.max_touchdown_speed, "m/s")?;
        Ok(())
    }
}

fn finite(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "a finite number"))
    }
}

fn positive(field: &str, v: f64, unit: &str) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            v,
            format!("a finite number > 0 {unit}"),
        ))
    }
}

fn non_negative(field: &str, v: f64, unit: &str) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            v,
            format!("a finite number ≥ 0 {unit}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_give_the_stated_hover_and_thrust_to_weight() {
        let p = Params::default();
        p.validate().unwrap();
        assert!((p.hover_rotor_speed() - 572.8).abs() < 0.1);
        assert!((p.thrust_to_weight() - 2.36).abs() < 0.01);
    }

    #[test]
    fn error_message_names_field_value_and_range() {
        let p = Params {
            omega_max: 500.0,
            ..Params::default()
        };
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "omega_max");
        assert_eq!(e.value, 500.0);
        let msg = e.to_string();
        assert!(
            msg.contains("omega_max") && msg.contains("500") && msg.contains("572.8"),
            "{msg}"
        );
    }
}
