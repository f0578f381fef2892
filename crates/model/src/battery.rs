//! A lithium-polymer battery pack: charge, open-circuit voltage over state of charge, internal
//! resistance, and the current the rotors draw.
//!
//! # Model
//! Per step of length dt, with rotor speeds ω_i (rad/s):
//! - mechanical power of the rotors P_m = Σ c |ω_i|³ (the reaction torque c ω_i² of eq. (5)
//!   times the rotor speed), W;
//! - electrical power drawn P = P_m / η + P_avionics, W (η: motor and ESC efficiency);
//! - terminal voltage V = V_oc(SoC) − R I and P = V I give R I² − V_oc I + P = 0, whose smaller
//!   root is the current I = (V_oc − √(V_oc² − 4 R P)) / (2 R), A (P beyond the pack's largest
//!   power V_oc²/4R is clamped there, I = V_oc / 2R);
//! - state of charge SoC ← SoC − I dt / (3600 C), C the capacity in Ah, clamped at 0.
//!
//! V_oc(SoC) is [`LIPO_CELL_OCV_V`] per cell, linear between its points, times the cell count.
//! Nothing is allocated; [`Battery::step`] is a table look-up, a square root and a few products.
//!
//! # Defaults: a 4S 5000 mAh pack
//! The vehicle of Table I (1.26 kg, 0.23 m arms, 10-inch propellers) is flown on 4S packs of
//! 4000–5200 mAh. At the hover speed 572.8 rad/s its four rotors take 4 c ω³ ≈ 184 W of shaft
//! power; with η = 0.7 that is ≈ 264 W, ≈ 17.6 A at 15 V, and a 5 Ah pack lasts ≈ 15 min in hover
//! to empty (≈ 12 min to PX4's 15 % low-battery warning), the endurance such vehicles are sold
//! with.
//! - cell open-circuit voltage: [`LIPO_CELL_OCV_V`], the resting-voltage chart of a LiPo cell
//!   as pack makers publish it (4.20 V full, 3.27 V empty);
//! - internal resistance: 5 mΩ per cell, PX4's former default `BAT_R_INTERNAL` (0.005 Ω), i.e.
//!   20 mΩ for the pack;
//! - efficiency 0.7 (a documented choice: ≈ 0.8 motor × ≈ 0.9 ESC at hover load);
//! - avionics 5 W (documented choice: flight controller, GPS, receiver and telemetry radio).

use serde::{Deserialize, Serialize};

use crate::ParamError;

/// Open-circuit (resting) voltage of one LiPo cell, V, at state of charge 0 %, 5 %, …, 100 %:
/// the resting-voltage chart that LiPo pack makers publish (4.20 V full, 3.27 V empty, the flat
/// plateau near 3.8 V between 20 % and 60 %).
pub const LIPO_CELL_OCV_V: [f64; 21] = [
    3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91, 3.95, 3.98,
    4.02, 4.08, 4.11, 4.15, 4.20,
];

/// The pack's physical parameters (SI units). See the module documentation for the defaults'
/// sources.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct BatteryParams {
    /// Cells in series, 1..=14. Default 4 (a 4S pack).
    pub cells: u32,
    /// Capacity C, Ah (> 0). Default 5.0.
    pub capacity_ah: f64,
    /// Internal resistance R of the whole pack, Ω (≥ 0). Default 0.02 (PX4's former
    /// `BAT_R_INTERNAL` default of 5 mΩ per cell, times 4).
    pub internal_resistance_ohm: f64,
    /// Efficiency η from electrical power to rotor shaft power, in (0, 1]. Default 0.7
    /// (documented choice: motor ≈ 0.8 times ESC ≈ 0.9).
    pub efficiency: f64,
    /// Constant electrical power of everything but the motors, W (≥ 0). Default 5
    /// (documented choice: flight controller, GPS, receiver, telemetry radio).
    pub avionics_power_w: f64,
    /// State of charge at t = 0, in [0, 1]. Default 1 (fully charged).
    pub initial_soc: f64,
}

impl Default for BatteryParams {
    fn default() -> Self {
        Self {
            cells: 4,
            capacity_ah: 5.0,
            internal_resistance_ohm: 0.02,
            efficiency: 0.7,
            avionics_power_w: 5.0,
            initial_soc: 1.0,
        }
    }
}

impl BatteryParams {
    /// Checks every value; the error names the field, its value and the accepted range.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(1..=14).contains(&self.cells) {
            return Err(ParamError::new(
                "cells",
                self.cells as f64,
                "a whole number of cells in 1..=14",
            ));
        }
        let check = |field: &str, v: f64, ok: bool, expected: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(ParamError::new(field, v, expected))
            }
        };
        check(
            "capacity_ah",
            self.capacity_ah,
            self.capacity_ah > 0.0,
            "a finite number > 0 Ah",
        )?;
        check(
            "internal_resistance_ohm",
            self.internal_resistance_ohm,
            self.internal_resistance_ohm >= 0.0,
            "a finite number ≥ 0 Ω",
        )?;
        check(
            "efficiency",
            self.efficiency,
            self.efficiency > 0.0 && self.efficiency <= 1.0,
            "a number in (0, 1]",
        )?;
        check(
            "avionics_power_w",
            self.avionics_power_w,
            self.avionics_power_w >= 0.0,
            "a finite number ≥ 0 W",
        )?;
        check(
            "initial_soc",
            self.initial_soc,
            (0.0..=1.0).contains(&self.initial_soc),
            "a number in [0, 1]",
        )
    }

    /// Open-circuit voltage of the pack at state of charge `soc` (clamped to [0, 1]), V.
    pub fn open_circuit_voltage(&self, soc: f64) -> f64 {
        cell_ocv(soc) * self.cells as f64
    }

    /// Open-circuit voltage of the full pack, V (4.2 V per cell).
    pub fn full_voltage(&self) -> f64 {
        self.open_circuit_voltage(1.0)
    }
}

/// Open-circuit voltage of one cell at `soc` ([`LIPO_CELL_OCV_V`], linear between points), V.
pub fn cell_ocv(soc: f64) -> f64 {
    let n = LIPO_CELL_OCV_V.len() - 1;
    let s = if soc.is_nan() {
        0.0
    } else {
        soc.clamp(0.0, 1.0)
    } * n as f64;
    let i = (s.floor() as usize).min(n - 1);
    let f = s - i as f64;
    LIPO_CELL_OCV_V[i] + f * (LIPO_CELL_OCV_V[i + 1] - LIPO_CELL_OCV_V[i])
}

/// The pack's state, stepped with the rotor speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Battery {
    params: BatteryParams,
    soc: f64,
    current_a: f64,
    voltage_v: f64,
    consumed_ah: f64,
}

impl Battery {
    /// A pack at its initial state of charge, at rest (no current). Rejects invalid parameters.
    pub fn new(params: BatteryParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            soc: params.initial_soc,
            current_a: 0.0,
            voltage_v: params.open_circuit_voltage(params.initial_soc),
            consumed_ah: 0.0,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BatteryParams {
        &self.params
    }

    /// State of charge, 0..1.
    pub fn soc(&self) -> f64 {
        self.soc
    }

    /// Current drawn over the last step, A (≥ 0).
    pub fn current_a(&self) -> f64 {
        self.current_a
    }

    /// Terminal voltage under the last step's load, V_oc(SoC) − R I, V.
    pub fn voltage_v(&self) -> f64 {
        self.voltage_v
    }

    /// Charge drawn since t = 0, Ah.
    pub fn consumed_ah(&self) -> f64 {
        self.consumed_ah
    }

    /// Terminal voltage over the full pack's open-circuit voltage, 0..1: the fraction of its top
    /// speed a motor reaches (a motor's no-load speed is proportional to its voltage).
    pub fn voltage_fraction(&self) -> f64 {
        (self.voltage_v / self.params.full_voltage()).clamp(0.0, 1.0)
    }

    /// Electrical power the pack delivers for `rotor_speed` (rad/s) with reaction-torque factor
    /// `torque_coeff` c (N m s²/rad²): Σ c |ω|³ / η + avionics, W.
    pub fn power_w(&self, rotor_speed: &[f64; 4], torque_coeff: f64) -> f64 {
        let shaft: f64 = rotor_speed
            .iter()
            .map(|w| torque_coeff * (w * w * w).abs())
            .sum();
        shaft / self.params.efficiency + self.params.avionics_power_w
    }

    /// Draws the power of `rotor_speed` for `dt` s (see the module documentation). A
    /// non-finite or negative power or `dt` draws nothing.
    pub fn step(&mut self, rotor_speed: &[f64; 4], torque_coeff: f64, dt: f64) {
        let p = self.power_w(rotor_speed, torque_coeff);
        let p = if p.is_finite() && p > 0.0 { p } else { 0.0 };
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        let voc = self.params.open_circuit_voltage(self.soc);
        let r = self.params.internal_resistance_ohm;
        let i = if r > 0.0 {
            let disc = voc * voc - 4.0 * r * p;
            if disc > 0.0 {
                (voc - disc.sqrt()) / (2.0 * r)
            } else {
                voc / (2.0 * r)
            }
        } else if voc > 0.0 {
            p / voc
        } else {
            0.0
        };
        let drawn_ah = i * dt / 3600.0;
        self.consumed_ah += drawn_ah;
        self.soc = (self.soc - drawn_ah / self.params.capacity_ah).max(0.0);
        self.current_a = i;
        self.voltage_v = (voc - r * i).max(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn ocv_table_is_monotonic_and_spans_empty_to_full() {
        for w in LIPO_CELL_OCV_V.windows(2) {
            assert!(w[1] > w[0]);
        }
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(near(cell_ocv(1.0), 4.20));
        assert!(near(cell_ocv(0.0), 3.27));
        assert!(near(cell_ocv(2.0), 4.20));
        assert!(near(cell_ocv(f64::NAN), 3.27));
        // 52.5 % is halfway between the 50 % and 55 % points.
        assert!(near(cell_ocv(0.525), 0.5 * (3.84 + 3.85)));
    }

    #[test]
    fn current_solves_power_balance_at_the_terminal_voltage() {
        let mut b = Battery::new(BatteryParams::default()).unwrap();
        let w = [600.0, 580.0, 560.0, 590.0];
        let c = Params::default().torque_coeff;
        let p = b.power_w(&w, c);
        b.step(&w, c, 0.001);
        assert!((b.voltage_v() * b.current_a() - p).abs() < 1e-9 * p);
        assert!(b.voltage_v() < BatteryParams::default().full_voltage());
    }

    #[test]
    fn default_pack_hovers_this_vehicle_for_about_fifteen_minutes() {
        let vehicle = Params::default();
        let hover = [vehicle.hover_rotor_speed(); 4];
        let mut b = Battery::new(BatteryParams::default()).unwrap();
        let mut t = 0.0;
        while b.soc() > 0.0 && t < 3600.0 {
            b.step(&hover, vehicle.torque_coeff, 0.1);
            t += 0.1;
        }
        assert!((780.0..1080.0).contains(&t), "empty after {t} s");
        // Charge conservation: what was drawn is the capacity.
        assert!((b.consumed_ah() - 5.0).abs() < 0.05, "{}", b.consumed_ah());
    }

    #[test]
    fn an_impossible_load_is_clamped_at_the_largest_power() {
        let p = BatteryParams {
            internal_resistance_ohm: 1.0,
            ..BatteryParams::default()
        };
        let mut b = Battery::new(p).unwrap();
        b.step(&[1e4; 4], 1.0, 0.001);
        let voc = p.full_voltage();
        assert!((b.current_a() - voc / 2.0).abs() < 1e-9);
        assert!((b.voltage_v() - voc / 2.0).abs() < 1e-9);
        b.step(&[f64::NAN; 4], 1.0, f64::NAN);
        assert!(b.soc().is_finite() && b.current_a() == 0.0);
    }

    #[test]
    fn invalid_parameters_name_their_field() {
        let e = BatteryParams {
            efficiency: 1.5,
            ..BatteryParams::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "efficiency");
        let e = BatteryParams {
            cells: 0,
            ..BatteryParams::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "cells");
    }
}
