//! `[battery]`: the pack ([`supertwist_model::battery`]) and the low-battery failsafe
//! ([`crate::commander`]).

use serde::{Deserialize, Serialize};
use supertwist_model::BatteryParams;

use super::error::ScenarioError;

/// What the vehicle does when its battery runs low: PX4's `COM_LOW_BAT_ACT`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LowBatteryAction {
    /// `warning` (PX4 0): warn at every level, act on none.
    Warning,
    /// `return`: return to launch at the critical level.
    Return,
    /// `land` (PX4 2): land where the vehicle is at the critical level.
    Land,
    /// `return_then_land` (PX4 3): return to launch at the critical level, land where the
    /// vehicle is at the emergency level. The default (documented choice: PX4's own default is
    /// `warning`; a ground-station user expects the vehicle to come back).
    #[default]
    ReturnThenLand,
}

/// `[battery]`: the battery pack and its failsafe. Every field has a default: a 4S 5000 mAh
/// pack, full, whose state is simulated and reported (log, ULog, MAVLink) without acting on the
/// flight (`sag = false`), with PX4's warning levels.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct BatterySection {
    /// Simulate the pack. Default true. With `false` the log's battery columns are NaN, the
    /// link reports the battery unknown and no failsafe acts.
    pub enabled: bool,
    /// Cells in series, 1..=14. Default 4.
    pub cells: u32,
    /// Capacity, Ah (> 0). Default 5.0.
    pub capacity_ah: f64,
    /// Internal resistance of the pack, Ω (≥ 0). Default 0.02 (PX4's former `BAT_R_INTERNAL`,
    /// 5 mΩ per cell).
    pub internal_resistance_ohm: f64,
    /// Electrical-to-shaft efficiency of motors and ESCs, (0, 1]. Default 0.7.
    pub efficiency: f64,
    /// Power drawn by everything but the motors, W (≥ 0). Default 5.
    pub avionics_power_w: f64,
    /// State of charge at t = 0, [0, 1]. Default 1.
    pub initial_soc: f64,
    /// The pack's terminal voltage limits the rotors' top speed (ω_max times V / V_full).
    /// Default false: the battery is observed and never changes the flight.
    pub sag: bool,
    /// Remaining charge at which the pilot is warned, (0, 1). Default 0.15 (PX4 `BAT_LOW_THR`).
    pub low_threshold: f64,
    /// Remaining charge of the critical level, below `low_threshold`. Default 0.07 (PX4
    /// `BAT_CRIT_THR`).
    pub critical_threshold: f64,
    /// Remaining charge of the emergency level, below `critical_threshold`. Default 0.05 (PX4
    /// `BAT_EMERGEN_THR`).
    pub emergency_threshold: f64,
    /// What the vehicle does at those levels (PX4 `COM_LOW_BAT_ACT`): `warning`, `return`,
    /// `land` or `return_then_land`. Default `return_then_land`.
    pub low_action: LowBatteryAction,
}

impl Default for BatterySection {
    fn default() -> Self {
        let p = BatteryParams::default();
        Self {
            enabled: true,
            cells: p.cells,
            capacity_ah: p.capacity_ah,
            internal_resistance_ohm: p.internal_resistance_ohm,
            efficiency: p.efficiency,
            avionics_power_w: p.avionics_power_w,
            initial_soc: p.initial_soc,
            sag: false,
            low_threshold: 0.15,
            critical_threshold: 0.07,
            emergency_threshold: 0.05,
            low_action: LowBatteryAction::default(),
        }
    }
}

impl BatterySection {
    /// The pack's physical parameters.
    pub fn params(&self) -> BatteryParams {
        BatteryParams {
            cells: self.cells,
            capacity_ah: self.capacity_ah,
            internal_resistance_ohm: self.internal_resistance_ohm,
            efficiency: self.efficiency,
            avionics_power_w: self.avionics_power_w,
            initial_soc: self.initial_soc,
        }
    }

    /// Checks every value (also when `enabled` is false, so that switching it on cannot fail).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.params().validate().map_err(|e| {
            ScenarioError::value(
                format!("battery.{}", e.field),
                "invalid battery parameter",
                e.value,
                e.expected,
            )
        })?;
        let levels = [
            ("low_threshold", self.low_threshold, 1.0),
            (
                "critical_threshold",
                self.critical_threshold,
                self.low_threshold,
            ),
            (
                "emergency_threshold",
                self.emergency_threshold,
                self.critical_threshold,
            ),
        ];
        for (field, v, above) in levels {
            if !(v.is_finite() && v > 0.0 && v < above) {
                return Err(ScenarioError::value(
                    format!("battery.{field}"),
                    "value out of range",
                    v,
                    format!("a fraction of the capacity in (0, {above}) (emergency < critical < low < 1)"),
                ));
            }
        }
        Ok(())
    }
}
