//! The acceptance quantities of a flight: each with its meaning, unit, value and bound.
//!
//! The bounds are those the default forest-fire mission is held to (the integration test
//! `acceptance_forest_fire.rs`); the report's headline table and `summary.json`'s `acceptance`
//! list are made from [`criteria`]. A quantity the flight does not exercise (no wind, no GPS
//! hold) has no value and no verdict.

use serde::Serialize;
use supertwist_control::FlightMode;

use crate::metrics::{
    Metrics, ENTRY_EXCLUSION_S, HOLD_SETTLE_S, RECOVERY_THRESHOLD_M, SWITCH_WINDOW_S,
    WIND_EXCLUSION_AFTER_S,
};

/// Autonomous tracking RMSE bound, m.
pub const TRACKING_RMSE_MAX_M: f64 = 0.10;
/// Altitude deviation bound after a switch into GPS fixed or altitude, m.
pub const SWITCH_ALTITUDE_MAX_M: f64 = 0.20;
/// GPS-hold deviation bound, m.
pub const HOLD_DEVIATION_MAX_M: f64 = 0.20;
/// Position-error bound inside a wind window, m.
pub const WIND_DEVIATION_MAX_M: f64 = 0.5;
/// Wind recovery-time bound, s.
pub const WIND_RECOVERY_MAX_S: f64 = 3.0;
/// Saturated share of the flight, bound (exclusive), %.
pub const SATURATED_MAX_PERCENT: f64 = 1.0;

/// One acceptance quantity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion {
    /// Short name, e.g. "tracking RMSE (autonomous)".
    pub quantity: &'static str,
    /// What it measures, in a sentence.
    pub meaning: String,
    /// Unit of `value` and `bound`.
    pub unit: &'static str,
    /// The flight's value (`None`: the flight does not exercise it).
    pub value: Option<f64>,
    /// The bound, as text with its relation ("≤ 0.10").
    pub bound: String,
    /// Whether the value meets the bound (`None` without a value).
    pub met: Option<bool>,
}

fn at_most(
    quantity: &'static str,
    meaning: String,
    unit: &'static str,
    value: Option<f64>,
    bound: f64,
) -> Criterion {
    Criterion {
        quantity,
        meaning,
        unit,
        value,
        bound: format!("≤ {bound}"),
        met: value.map(|v| v <= bound),
    }
}

/// The acceptance quantities of `m`, in the order of the report's headline table.
pub fn criteria(m: &Metrics) -> Vec<Criterion> {
    let into_hold = m
        .switches
        .iter()
        .filter(|s| matches!(s.to, FlightMode::GpsFixed | FlightMode::Altitude))
        .map(|s| s.altitude_deviation_m)
        .fold(None, |a: Option<f64>, d| Some(a.map_or(d, |a| a.max(d))));
    let saturated = 100.0 * m.saturated_fraction;
    vec![
        at_most(
            "tracking RMSE (autonomous)",
            format!(
                "RMS of the 3-D distance between the vehicle and the reference trajectory in \
                 autonomous mode, leaving out {ENTRY_EXCLUSION_S} s after each entry and each \
                 wind window plus {WIND_EXCLUSION_AFTER_S} s"
            ),
            "m",
            m.autonomous_tracking_rmse_m,
            TRACKING_RMSE_MAX_M,
        ),
        at_most(
            "altitude change after a switch",
            format!(
                "largest |z − z at the switch| in the {SWITCH_WINDOW_S} s after a switch into \
                 GPS fixed or altitude: the mode switch holds altitude"
            ),
            "m",
            into_hold,
            SWITCH_ALTITUDE_MAX_M,
        ),
        at_most(
            "GPS-hold deviation",
            format!(
                "largest distance from the held point in GPS fixed, from {HOLD_SETTLE_S} s \
                 after entry"
            ),
            "m",
            m.gps_hold_max_deviation_m,
            HOLD_DEVIATION_MAX_M,
        ),
        at_most(
            "deviation in the wind",
            "largest distance from the reference inside a wind window".to_string(),
            "m",
            m.wind_max_deviation_m,
            WIND_DEVIATION_MAX_M,
        ),
        at_most(
            "recovery after the wind",
            format!(
                "time from the end of a wind window until the error stays under \
                 {RECOVERY_THRESHOLD_M} m"
            ),
            "s",
            if m.wind.is_empty() {
                None
            } else {
                // A window that never recovered counts as unbounded.
                Some(m.wind_recovery_time_s.unwrap_or(f64::INFINITY))
            },
            WIND_RECOVERY_MAX_S,
        ),
        Criterion {
            quantity: "peak rotor force",
            meaning: "largest actual rotor thrust F_i, against the rotor limit b·ω_max²"
                .to_string(),
            unit: "N",
            value: (m.samples > 0).then_some(m.rotor_force_peak_n),
            bound: format!("≤ {:.3}", m.motor_force_limit_n),
            met: (m.samples > 0)
                .then_some(m.rotor_force_peak_n <= m.motor_force_limit_n * (1.0 + 1e-9)),
        },
        Criterion {
            quantity: "time saturated",
            meaning: "share of the flight with a rotor at its limit or the mixer saturated"
                .to_string(),
            unit: "%",
            value: (m.samples > 0).then_some(saturated),
            bound: format!("< {SATURATED_MAX_PERCENT}"),
            met: (m.samples > 0).then_some(saturated < SATURATED_MAX_PERCENT),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::WindMetrics;

    #[test]
    fn unexercised_quantities_have_no_verdict_and_exceeded_bounds_fail() {
        let mut m = Metrics {
            samples: 10,
            motor_force_limit_n: 7.0,
            rotor_force_peak_n: 3.0,
            autonomous_tracking_rmse_m: Some(0.2),
            ..Metrics::default()
        };
        let c = criteria(&m);
        assert_eq!(c[0].met, Some(false), "0.2 m > 0.10 m");
        assert_eq!(c[2].value, None);
        assert_eq!(c[2].met, None, "no hold flown");
        assert_eq!(c[4].met, None, "no wind");
        assert_eq!(c[5].met, Some(true));
        m.wind.push(WindMetrics {
            start_s: 1.0,
            end_s: 2.0,
            max_deviation_m: 0.1,
            recovery_time_s: None,
        });
        m.wind_max_deviation_m = Some(0.1);
        let c = criteria(&m);
        assert_eq!(c[3].met, Some(true));
        assert_eq!(c[4].met, Some(false), "never recovered");
    }
}
