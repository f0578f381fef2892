//! How a run ends: [`RunStatus`], and the check of the plant's state after each step that ends
//! it (crash, divergence, flyaway). The conditions are listed in [`crate::engine`].

use serde::Serialize;
use supertwist_control::FlightMode;
use supertwist_model::{State, StepReport};

use crate::scenario::schema::Scenario;

/// A position farther than this from home is divergence, m.
pub const DIVERGED_DISTANCE_M: f64 = 1.0e4;
/// A speed above this is divergence, m/s (about 9 times the top speed of the default vehicle).
pub const DIVERGED_SPEED_MPS: f64 = 100.0;
/// An Euler-angle rate above this is divergence, rad/s (about 30 turns per second).
pub const DIVERGED_RATE_RADS: f64 = 200.0;

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// The run reached its duration.
    Completed,
    /// Ground impact above the touchdown limit, or a tilt beyond 90°.
    Crashed {
        /// Simulation time, s.
        t_s: f64,
        /// What happened.
        cause: String,
    },
    /// A NaN or infinity, or a state past its bounds.
    Diverged {
        /// Simulation time, s.
        t_s: f64,
        /// What happened.
        cause: String,
    },
    /// A position error above the flyaway distance in a position mode.
    Flyaway {
        /// Simulation time, s.
        t_s: f64,
        /// What happened.
        cause: String,
    },
    /// The log sink failed.
    IoError {
        /// Simulation time, s.
        t_s: f64,
        /// The I/O error.
        cause: String,
    },
    /// The scenario did not validate (only for scenarios built in code; parsed ones are
    /// validated on parsing). Nothing was run.
    Invalid {
        /// Always 0.
        t_s: f64,
        /// The validation error.
        cause: String,
    },
}

impl RunStatus {
    /// `completed`, `crashed`, `diverged`, `flyaway`, `io_error` or `invalid`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Completed => "completed",
            RunStatus::Crashed { .. } => "crashed",
            RunStatus::Diverged { .. } => "diverged",
            RunStatus::Flyaway { .. } => "flyaway",
            RunStatus::IoError { .. } => "io_error",
            RunStatus::Invalid { .. } => "invalid",
        }
    }

    /// True for [`RunStatus::Completed`].
    pub fn is_completed(&self) -> bool {
        matches!(self, RunStatus::Completed)
    }

    /// Time and cause of a failure (`None` when completed).
    pub fn failure(&self) -> Option<(f64, &str)> {
        match self {
            RunStatus::Completed => None,
            RunStatus::Crashed { t_s, cause }
            | RunStatus::Diverged { t_s, cause }
            | RunStatus::Flyaway { t_s, cause }
            | RunStatus::IoError { t_s, cause }
            | RunStatus::Invalid { t_s, cause } => Some((*t_s, cause)),
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.failure() {
            None => write!(f, "completed"),
            Some((t, cause)) => write!(f, "{} at t = {t:.3} s: {cause}", self.name()),
        }
    }
}

/// Status check of the state `s` after the plant step that reached time `t_s` (s): the status
/// that ends the run, if any. `mode` and `pos_ref` are the controller's latest.
pub(crate) fn check_state(
    t_s: f64,
    s: &State,
    report: &StepReport,
    mode: FlightMode,
    pos_ref: &[f64; 3],
    scenario: &Scenario,
) -> Option<RunStatus> {
    let crashed = |cause| Some(RunStatus::Crashed { t_s, cause });
    let diverged = |cause| Some(RunStatus::Diverged { t_s, cause });
    let vectors = [
        ("position", &s.position),
        ("velocity", &s.velocity),
        ("euler", &s.euler),
        ("euler_rate", &s.euler_rate),
    ];
    for (name, v) in vectors {
        if !v.iter().all(|x| x.is_finite()) {
            return diverged(format!("{name} is not finite: {:?}", v.as_slice()));
        }
    }
    if !s.rotor_speed.iter().all(|w| w.is_finite()) {
        return diverged(format!("rotor speed is not finite: {:?}", s.rotor_speed));
    }
    if let Some(td) = report.touchdown {
        if td.crashed {
            return crashed(format!(
                "touchdown at {:.2} m/s, above the limit {:.2} m/s",
                td.speed_mps, scenario.vehicle.max_touchdown_speed
            ));
        }
    }
    // cos φ cos θ < 0: the body z axis points down. Within ±1.5 rad both cosines are positive
    // (cos 1.5 = 0.07), so the two cosines are taken only beyond that (the same verdict, without
    // two library calls in every step).
    let level_enough = s.euler.x.abs() < 1.5 && s.euler.y.abs() < 1.5;
    if !level_enough && s.euler.x.cos() * s.euler.y.cos() < 0.0 {
        return crashed(format!(
            "tilt beyond 90° (roll {:.1}°, pitch {:.1}°)",
            s.euler.x.to_degrees(),
            s.euler.y.to_degrees()
        ));
    }
    if s.position.norm() > DIVERGED_DISTANCE_M {
        return diverged(format!(
            "position {:.0} m from home, beyond {DIVERGED_DISTANCE_M} m",
            s.position.norm()
        ));
    }
    if s.velocity.norm() > DIVERGED_SPEED_MPS {
        return diverged(format!(
            "speed {:.1} m/s, beyond {DIVERGED_SPEED_MPS} m/s",
            s.velocity.norm()
        ));
    }
    if s.euler_rate.amax() > DIVERGED_RATE_RADS {
        return diverged(format!(
            "Euler-angle rate {:.1} rad/s, beyond {DIVERGED_RATE_RADS} rad/s",
            s.euler_rate.amax()
        ));
    }
    if matches!(mode, FlightMode::GpsFixed | FlightMode::Autonomous) {
        let e = ((s.position.x - pos_ref[0]).powi(2)
            + (s.position.y - pos_ref[1]).powi(2)
            + (s.position.z - pos_ref[2]).powi(2))
        .sqrt();
        if e > scenario.sim.flyaway_distance_m {
            return Some(RunStatus::Flyaway {
                t_s,
                cause: format!(
                    "position error {e:.1} m in {}, above {} m",
                    mode.name(),
                    scenario.sim.flyaway_distance_m
                ),
            });
        }
    }
    None
}

/// What a flight achieved, separate from how the run ended ([`RunStatus`]): a run can reach its
/// duration ("completed") with the vehicle still in the air, mid-mission. Built from the run's
/// events and its last state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Outcome {
    /// The controller reported the mission complete (its last item done).
    pub mission_complete: bool,
    /// The run ended on the ground after a detected landing (the "landed and disarmed" event).
    pub landed: bool,
    /// Mission items reached: the highest index reached + 1 (all of them once complete).
    pub items_reached: usize,
    /// Items in the mission flown (0 without a mission).
    pub items_total: usize,
    /// The last state was off the ground.
    pub ended_airborne: bool,
}

impl Outcome {
    /// The mission (if any) was completed and the vehicle landed: what a campaign counts as a
    /// success, together with status `completed`. A run without a mission succeeds when it
    /// did not end in the air.
    pub fn is_success(&self) -> bool {
        if self.items_total == 0 {
            !self.ended_airborne
        } else {
            self.mission_complete && self.landed
        }
    }

    /// The mission exists and was not completed.
    pub fn mission_incomplete(&self) -> bool {
        self.items_total > 0 && !self.mission_complete
    }

    /// One class name for counting: `mission_complete_landed` (with status completed, a
    /// success), `mission_complete_not_landed`, `mission_incomplete_airborne`,
    /// `mission_incomplete_on_ground`, `no_mission_airborne`, `no_mission_on_ground`.
    pub fn class(&self) -> &'static str {
        match (self.items_total > 0, self.mission_complete) {
            (true, true) if self.landed => "mission_complete_landed",
            (true, true) => "mission_complete_not_landed",
            (true, false) if self.ended_airborne => "mission_incomplete_airborne",
            (true, false) => "mission_incomplete_on_ground",
            (false, _) if self.ended_airborne => "no_mission_airborne",
            (false, _) => "no_mission_on_ground",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.items_total == 0 {
            write!(f, "no mission")?;
        } else if self.mission_complete {
            write!(f, "mission complete ({0}/{0} items)", self.items_total)?;
        } else {
            write!(
                f,
                "mission NOT complete ({}/{} items)",
                self.items_reached, self.items_total
            )?;
        }
        if self.landed {
            write!(f, ", landed")
        } else if self.ended_airborne {
            write!(f, ", ended in the air")
        } else {
            write!(f, ", on the ground (no landing detected)")
        }
    }
}
