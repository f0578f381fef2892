//! The mode manager: the switching signal ρ(t) of eq. (30)–(41), requirements, refusals,
//! degradations and the RC-loss failsafe. It decides *which* mode is active; the
//! [`crate::Controller`] then activates that mode and preloads the stack (bumpless transfer).
//!
//! Rules, applied every update in this order:
//! 1. **Requests** (from a scenario schedule, an RC switch or a ground station) may arrive at any
//!    instant. A request whose [`crate::mode::Requirements`] are met becomes the *intended* mode; otherwise it
//!    is refused with a [`ModeReason`] (readable with [`ModeReason::text`]), reported in
//!    [`Events::refused`], and nothing else changes.
//! 2. **Degradation** (PX4's pattern): the target mode is the intended mode if its requirements
//!    are met, else the first of its [`FlightMode::fallback`] chain that is (GPS fixed or
//!    autonomous → altitude → manual). The reason is the intended mode's first missing
//!    requirement. The intended mode is kept, so the manager **returns** to it when the
//!    requirement is back: after it has been available continuously for [`RETURN_HOLD_S`], so a
//!    flickering GPS does not make the mode flap. Degrading is immediate.
//! 3. **RC loss**: when the RC link has been down for more than [`RC_LOSS_TIMEOUT_S`] and the
//!    target needs a pilot (manual, altitude), the target becomes GPS fixed if available
//!    ([`RcFailsafe::HoldPosition`]), else altitude with hold-then-land ([`RcFailsafe::Land`]),
//!    else manual with centred sticks ([`RcFailsafe::Level`]: level attitude, hover thrust). The
//!    reason is [`ModeReason::RcLost`]. When the link returns, the intended mode comes back at
//!    once (the pilot has the sticks again).
//!
//! At most one mode change is reported per update, in [`Events::mode_changed`].

use crate::{
    math::valid_dt,
    mode::{Availability, FlightMode, ModeReason, RcFailsafe},
    telemetry::Events,
    Real,
};

/// A degraded mode returns to the intended one after the missing requirement has been back for
/// this long, s. Documented choice: 1 s (GPS fixes arrive at 5–10 Hz; this spans several).
pub const RETURN_HOLD_S: Real = 1.0;
/// The RC link is lost after this long without valid sticks, s (issue 5: 0.5 s).
pub const RC_LOSS_TIMEOUT_S: Real = 0.5;

/// The manager's decision for one update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decision {
    /// The active mode after this update.
    pub active: FlightMode,
    /// The active mode changed this update (the new mode must be activated).
    pub changed: bool,
    /// The RC-loss failsafe in force.
    pub rc_failsafe: RcFailsafe,
}

/// The mode manager's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeManager {
    active: FlightMode,
    intended: FlightMode,
    reason: ModeReason,
    candidate: FlightMode,
    candidate_s: Real,
    rc_lost_s: Real,
    rc_failsafe: RcFailsafe,
}

impl ModeManager {
    /// A manager whose active and intended mode is `initial`, reason [`ModeReason::Initial`].
    pub const fn new(initial: FlightMode) -> Self {
        Self {
            active: initial,
            intended: initial,
            reason: ModeReason::Initial,
            candidate: initial,
            candidate_s: 0.0,
            rc_lost_s: 0.0,
            rc_failsafe: RcFailsafe::None,
        }
    }

    /// The active mode.
    pub fn active(&self) -> FlightMode {
        self.active
    }

    /// The mode the user wants (differs from [`ModeManager::active`] while degraded).
    pub fn intended(&self) -> FlightMode {
        self.intended
    }

    /// Why the active mode is active.
    pub fn reason(&self) -> ModeReason {
        self.reason
    }

    /// The RC-loss failsafe in force.
    pub fn rc_failsafe(&self) -> RcFailsafe {
        self.rc_failsafe
    }

    /// The best mode available for `mode`: itself or the first of its fallbacks whose
    /// requirements are met, with the reason `mode` itself is not (if it is not).
    pub fn best_available(
        mode: FlightMode,
        avail: &Availability,
    ) -> (FlightMode, Option<ModeReason>) {
        let why = mode.requirements().first_missing(avail);
        let mut m = mode;
        while m.requirements().first_missing(avail).is_some() {
            match m.fallback() {
                Some(f) => m = f,
                None => break,
            }
        }
        (m, why)
    }

    /// One update. `request` is the switching signal's value this instant (if any), `avail` what
    /// the estimate and mission provide, `rc_valid` whether sticks arrived this update, `dt` the
    /// step (s). Events go into `events`.
    pub fn update(
        &mut self,
        request: Option<FlightMode>,
        avail: &Availability,
        rc_valid: bool,
        dt: Real,
        events: &mut Events,
    ) -> Decision {
        let dt = if valid_dt(dt) { dt } else { 0.0 };
        let mut requested_now = false;
        if let Some(r) = request {
            match r.requirements().first_missing(avail) {
                Some(why) => events.refused = Some((r, why)),
                None => {
                    self.intended = r;
                    requested_now = true;
                }
            }
        }

        if rc_valid {
            self.rc_lost_s = 0.0;
        } else {
            self.rc_lost_s += dt;
        }
        let rc_lost = self.rc_lost_s > RC_LOSS_TIMEOUT_S;

        let (mut target, missing) = Self::best_available(self.intended, avail);
        let mut reason = match missing {
            Some(why) => why,
            None if requested_now => ModeReason::Requested,
            None if target == self.active && self.reason != ModeReason::RcLost => self.reason,
            None => ModeReason::Requested,
        };
        let mut failsafe = RcFailsafe::None;
        if rc_lost && target.requirements().pilot {
            reason = ModeReason::RcLost;
            let gps = FlightMode::GpsFixed
                .requirements()
                .first_missing(avail)
                .is_none();
            let alt = FlightMode::Altitude
                .requirements()
                .first_missing(avail)
                .is_none();
            (target, failsafe) = if gps {
                (FlightMode::GpsFixed, RcFailsafe::HoldPosition)
            } else if alt {
                (FlightMode::Altitude, RcFailsafe::Land)
            } else {
                (FlightMode::Manual, RcFailsafe::Level)
            };
        }
        self.rc_failsafe = failsafe;

        let mut changed = false;
        if target != self.active {
            let active_ok = self.active.requirements().first_missing(avail).is_none();
            let immediate = requested_now
                || !active_ok
                || target.number() < self.active.number()
                || reason == ModeReason::RcLost
                || self.reason == ModeReason::RcLost;
            let go = if immediate {
                true
            } else {
                if self.candidate == target {
                    self.candidate_s += dt;
                } else {
                    self.candidate = target;
                    self.candidate_s = dt;
                }
                self.candidate_s >= RETURN_HOLD_S
            };
            if go {
                events.mode_changed = Some((self.active, target, reason));
                self.active = target;
                self.reason = reason;
                self.candidate_s = 0.0;
                changed = true;
            }
        } else {
            self.candidate = target;
            self.candidate_s = 0.0;
            self.reason = reason;
        }
        Decision {
            active: self.active,
            changed,
            rc_failsafe: failsafe,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Availability = Availability {
        position_fix: true,
        altitude_estimate: true,
        mission: true,
    };

    #[test]
    fn fallback_chain_reaches_manual() {
        let none = Availability {
            position_fix: false,
            altitude_estimate: false,
            mission: false,
        };
        for m in FlightMode::ALL {
            assert_eq!(ModeManager::best_available(m, &none).0, FlightMode::Manual);
            assert_eq!(ModeManager::best_available(m, &ALL), (m, None));
        }
        let no_fix = Availability {
            position_fix: false,
            ..ALL
        };
        assert_eq!(
            ModeManager::best_available(FlightMode::Autonomous, &no_fix),
            (FlightMode::Altitude, Some(ModeReason::NoPositionFix))
        );
    }

    #[test]
    fn return_waits_for_the_hold_time() {
        let mut m = ModeManager::new(FlightMode::GpsFixed);
        let mut ev = Events::default();
        let no_fix = Availability {
            position_fix: false,
            ..ALL
        };
        let d = m.update(None, &no_fix, true, 0.01, &mut ev);
        assert!(d.changed);
        assert_eq!(d.active, FlightMode::Altitude);
        let mut steps = 0;
        loop {
            let mut ev = Events::default();
            let d = m.update(None, &ALL, true, 0.01, &mut ev);
            steps += 1;
            if d.changed {
                assert_eq!(
                    ev.mode_changed,
                    Some((
                        FlightMode::Altitude,
                        FlightMode::GpsFixed,
                        ModeReason::Requested
                    ))
                );
                break;
            }
            assert!(steps < 1000);
        }
        assert!((99..=101).contains(&steps), "returned after {steps} steps");
    }
}
