//! What PX4's commander does beside the controllers: the low-battery levels and their
//! failsafe ([`BatteryMonitor`]), and auto-disarm on the ground ([`AutoDisarm`]).
//!
//! The flight controller (`supertwist-control`) knows modes, missions and landing; like PX4's
//! `commander`, which sits beside the controllers, this layer watches the battery and, at a
//! warning level, asks the controller for a return or a landing through its ordinary inputs (a
//! mission and a mode request). The engine runs it at every controller update
//! ([`crate::Simulation`]); `supertwist link` reports what it did to the ground station.
//!
//! Levels, as PX4's `battery_status.warning`: none, low (remaining ≤ `BAT_LOW_THR`),
//! critical (≤ `BAT_CRIT_THR`), emergency (≤ `BAT_EMERGEN_THR`). The remaining charge only
//! falls, so a level, once reached, stays (no hysteresis is needed). Each new level is reported
//! once; its action ([`LowBatteryAction`], PX4's `COM_LOW_BAT_ACT`) is taken once, and only in
//! flight (armed and off the ground).

use crate::scenario::{BatterySection, LowBatteryAction};

/// A battery warning level (PX4's `battery_status.warning`, MAVLink's MAV_BATTERY_CHARGE_STATE
/// minus one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub enum BatteryLevel {
    /// Above the low threshold.
    #[default]
    Ok,
    /// At or below `low_threshold`.
    Low,
    /// At or below `critical_threshold`.
    Critical,
    /// At or below `emergency_threshold`.
    Emergency,
}

impl BatteryLevel {
    /// The level's name, as a STATUSTEXT says it.
    pub fn name(self) -> &'static str {
        match self {
            BatteryLevel::Ok => "ok",
            BatteryLevel::Low => "low",
            BatteryLevel::Critical => "critical",
            BatteryLevel::Emergency => "emergency",
        }
    }
}

/// What the failsafe asks of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailsafeAction {
    /// Warn only.
    Warn,
    /// Return to launch and land there.
    Return,
    /// Land where the vehicle is.
    Land,
}

/// A new battery level and what it does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryWarning {
    /// The level reached.
    pub level: BatteryLevel,
    /// The remaining charge, 0..1.
    pub remaining: f64,
    /// What the vehicle does (an action is downgraded to [`FailsafeAction::Warn`] on the
    /// ground or disarmed).
    pub action: FailsafeAction,
}

impl BatteryWarning {
    /// The one text of the warning, for the run's events and the ground station's STATUSTEXT,
    /// e.g. "battery critical (6 % left): returning to launch" (short enough for one
    /// STATUSTEXT chunk of 50 bytes).
    pub fn text(&self) -> String {
        let what = match self.action {
            FailsafeAction::Warn => "",
            FailsafeAction::Return => ": returning to launch",
            FailsafeAction::Land => ": landing",
        };
        format!(
            "battery {} ({:.0} % left){what}",
            self.level.name(),
            100.0 * self.remaining
        )
    }
}

/// The low-battery monitor: PX4's battery warning levels and `COM_LOW_BAT_ACT`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryMonitor {
    low: f64,
    critical: f64,
    emergency: f64,
    action: LowBatteryAction,
    level: BatteryLevel,
    /// The last action taken (not repeated).
    acted: Option<FailsafeAction>,
}

impl BatteryMonitor {
    /// A monitor with the thresholds and action of `[battery]`, at level ok.
    pub fn new(section: &BatterySection) -> Self {
        Self {
            low: section.low_threshold,
            critical: section.critical_threshold,
            emergency: section.emergency_threshold,
            action: section.low_action,
            level: BatteryLevel::Ok,
            acted: None,
        }
    }

    /// The level reached so far.
    pub fn level(&self) -> BatteryLevel {
        self.level
    }

    /// The level of a remaining charge.
    pub fn level_of(&self, remaining: f64) -> BatteryLevel {
        if remaining <= self.emergency {
            BatteryLevel::Emergency
        } else if remaining <= self.critical {
            BatteryLevel::Critical
        } else if remaining <= self.low {
            BatteryLevel::Low
        } else {
            BatteryLevel::Ok
        }
    }

    /// One update with the remaining charge (0..1); `in_flight` is armed and off the ground.
    /// Returns the warning when a new (lower) level is reached.
    pub fn update(&mut self, remaining: f64, in_flight: bool) -> Option<BatteryWarning> {
        let level = self.level_of(remaining);
        if level <= self.level {
            return None;
        }
        self.level = level;
        use LowBatteryAction as A;
        let action = match (self.action, level) {
            (_, BatteryLevel::Ok | BatteryLevel::Low) | (A::Warning, _) => FailsafeAction::Warn,
            (A::Return, _) => FailsafeAction::Return,
            (A::Land, _) => FailsafeAction::Land,
            (A::ReturnThenLand, BatteryLevel::Critical) => FailsafeAction::Return,
            (A::ReturnThenLand, BatteryLevel::Emergency) => FailsafeAction::Land,
        };
        // In flight only, and once: a return asked again at the emergency level (`return`)
        // keeps the return already flown.
        let action = if in_flight && Some(action) != self.acted {
            action
        } else {
            FailsafeAction::Warn
        };
        if action != FailsafeAction::Warn {
            self.acted = Some(action);
        }
        Some(BatteryWarning {
            level,
            remaining,
            action,
        })
    }
}

/// Time on the ground after a touchdown before the vehicle disarms itself, s: PX4's
/// `COM_DISARM_LAND` default (2 s).
pub const DISARM_LAND_S: f64 = 2.0;

/// Time armed on the ground without taking off before the vehicle disarms itself, s: PX4's
/// `COM_DISARM_PRFLT` default (10 s).
pub const DISARM_PREFLIGHT_S: f64 = 10.0;

/// Why [`AutoDisarm`] disarms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DisarmReason {
    /// [`DISARM_LAND_S`] on the ground after a touchdown.
    Landed,
    /// [`DISARM_PREFLIGHT_S`] armed on the ground without taking off.
    NoTakeoff,
}

impl DisarmReason {
    /// The one text of the disarm, for the run's events and a STATUSTEXT.
    pub fn text(self) -> String {
        match self {
            DisarmReason::Landed => {
                format!("landed: disarmed after {DISARM_LAND_S} s on the ground")
            }
            DisarmReason::NoTakeoff => {
                format!("disarmed: no take-off within {DISARM_PREFLIGHT_S} s of arming")
            }
        }
    }
}

/// Auto-disarm as PX4's commander does it (`COM_DISARM_LAND`, `COM_DISARM_PRFLT`), on the
/// plant's ground contact: armed, it disarms [`DISARM_LAND_S`] after a touchdown, and
/// [`DISARM_PREFLIGHT_S`] after arming if it has not left the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AutoDisarm {
    watch: Option<ArmWatch>,
}

/// While armed: when it was armed, whether it has left the ground since, and since when it is
/// on the ground (`None` in the air).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ArmWatch {
    armed_at_s: f64,
    flew: bool,
    ground_since_s: Option<f64>,
}

impl AutoDisarm {
    /// One update at time `now_s` (s); returns the reason when the vehicle is to be disarmed
    /// now (then the watch restarts at the next arming).
    pub fn update(&mut self, armed: bool, on_ground: bool, now_s: f64) -> Option<DisarmReason> {
        if !armed {
            self.watch = None;
            return None;
        }
        let w = self.watch.get_or_insert(ArmWatch {
            armed_at_s: now_s,
            flew: false,
            ground_since_s: None,
        });
        if !on_ground {
            w.flew = true;
            w.ground_since_s = None;
            return None;
        }
        let since = *w.ground_since_s.get_or_insert(now_s);
        let reason = if w.flew && now_s - since >= DISARM_LAND_S - 1e-9 {
            DisarmReason::Landed
        } else if !w.flew && now_s - w.armed_at_s >= DISARM_PREFLIGHT_S - 1e-9 {
            DisarmReason::NoTakeoff
        } else {
            return None;
        };
        self.watch = None;
        Some(reason)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `f(t) -> (armed, on_ground)` at 100 Hz for `s` seconds; the first disarm time.
    fn first_disarm(
        d: &mut AutoDisarm,
        s: f64,
        f: impl Fn(f64) -> (bool, bool),
    ) -> Option<(f64, DisarmReason)> {
        (0..(s * 100.0) as u32).find_map(|k| {
            let t = k as f64 * 0.01;
            let (armed, ground) = f(t);
            d.update(armed, ground, t).map(|r| (t, r))
        })
    }

    #[test]
    fn disarms_ten_seconds_after_arming_on_the_ground() {
        let mut d = AutoDisarm::default();
        let (t, r) = first_disarm(&mut d, 30.0, |t| (t >= 1.0, true)).unwrap();
        assert_eq!(r, DisarmReason::NoTakeoff);
        assert!((t - 11.0).abs() < 1e-9, "{t}");
    }

    #[test]
    fn disarms_two_seconds_after_touchdown_and_not_in_flight() {
        let mut d = AutoDisarm::default();
        // Armed at 0, airborne 2..20 s (far beyond the pre-flight timeout), down at 20 s.
        let (t, r) = first_disarm(&mut d, 40.0, |t| (true, !(2.0..20.0).contains(&t))).unwrap();
        assert_eq!(r, DisarmReason::Landed);
        assert!((t - 22.0).abs() < 1e-9, "{t}");
        // A touch and go (0.5 s on the ground) does not disarm.
        let mut d = AutoDisarm::default();
        let bounce = |t: f64| (true, t < 1.0 || (5.0..5.5).contains(&t));
        assert_eq!(first_disarm(&mut d, 10.0, bounce), None);
        // Disarming by hand resets the watch.
        let mut d = AutoDisarm::default();
        let manual = |t: f64| (!(5.0..6.0).contains(&t), true);
        let (t, _) = first_disarm(&mut d, 30.0, manual).unwrap();
        assert!((t - 16.0).abs() < 1e-9, "{t}");
    }

    fn monitor(action: LowBatteryAction) -> BatteryMonitor {
        BatteryMonitor::new(&BatterySection {
            low_action: action,
            ..BatterySection::default()
        })
    }

    #[test]
    fn levels_warn_once_then_return_then_land() {
        let mut m = monitor(LowBatteryAction::ReturnThenLand);
        assert_eq!(m.update(0.5, true), None);
        let w = m.update(0.15, true).unwrap();
        assert_eq!(
            (w.level, w.action),
            (BatteryLevel::Low, FailsafeAction::Warn)
        );
        assert_eq!(m.update(0.10, true), None, "reported once");
        let w = m.update(0.07, true).unwrap();
        assert_eq!(
            (w.level, w.action),
            (BatteryLevel::Critical, FailsafeAction::Return)
        );
        assert_eq!(w.text(), "battery critical (7 % left): returning to launch");
        assert!(w.text().len() <= 50);
        let w = m.update(0.049, true).unwrap();
        assert_eq!(
            (w.level, w.action),
            (BatteryLevel::Emergency, FailsafeAction::Land)
        );
        assert_eq!(m.update(0.0, true), None);
    }

    #[test]
    fn on_the_ground_or_with_warning_only_nothing_is_flown() {
        let mut m = monitor(LowBatteryAction::Land);
        let w = m.update(0.06, false).unwrap();
        assert_eq!(w.action, FailsafeAction::Warn);
        let mut m = monitor(LowBatteryAction::Warning);
        assert_eq!(m.update(0.01, true).unwrap().action, FailsafeAction::Warn);
        let mut m = monitor(LowBatteryAction::Return);
        assert_eq!(m.update(0.06, true).unwrap().action, FailsafeAction::Return);
        assert_eq!(
            m.update(0.01, true).unwrap().action,
            FailsafeAction::Warn,
            "the return is not asked twice"
        );
    }
}
