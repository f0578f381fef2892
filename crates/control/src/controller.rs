//! The top-level controller: mode manager + modes + shared stack + mixer, one `update` per step.
//!
//! The interface follows PX4's rate controller, where status is pulled when it is published:
//! [`Controller::update`] returns a [`Command`] (the rotor-speed commands and the update's
//! [`Events`], a few tens of bytes), and the [`Telemetry`] is read on demand with
//! [`Controller::telemetry`] or [`Controller::fill_telemetry`] (a logger row, a ground-station
//! message) from the state the update left.
//!
//! One [`Controller::update`]:
//! 1. sanitises the inputs (see below);
//! 2. runs the [`ModeManager`] on the mode request, the requirements available and the RC link
//!    (refusals, degradations, RC-loss failsafe);
//! 3. if the active mode changed (or the controller was just armed), **activates** it: the mode
//!    captures its hold points from the current state and the previous setpoint;
//! 4. runs the active mode, which returns a [`Setpoint`];
//! 5. at a switch in flight, calls [`ControlStack::preload_for_continuity`] with that first
//!    setpoint **before** the stack update, so U1..U4 are continuous across the switch
//!    (bumpless transfer; for manual thrust the mode itself starts Th_r at the value that
//!    reproduces the previous U1);
//! 6. runs the [`ControlStack`] (laws and mixer) and returns the [`Command`].
//!
//! Nothing allocates; the mission lives in a fixed [`MissionStore`].
//!
//! # Degenerate inputs (never a panic)
//! - `dt` not finite or ≤ 0: nothing advances (no integrator, trajectory or timer); the previous
//!   rotor commands are repeated. Mode requests are still taken; a resulting switch is carried
//!   out at the next valid update. `dt` above [`MAX_DT_S`] is clamped to it.
//! - Non-finite horizontal position or velocity: treated as no position fix (the last finite
//!   values stand in). Non-finite altitude or climb rate: no altitude estimate. The manager then
//!   degrades as for a lost sensor.
//! - Non-finite attitude or attitude rate: the laws cannot run; the previous rotor commands are
//!   repeated (as for a bad `dt`) until the estimate is finite again.
//! - Sticks: clamped to their ranges; non-finite sticks or `valid == false` are replaced by centred
//!   sticks (throttle 0.5) and count as an RC outage for the failsafe.
//! - If the stack still produced a non-finite rotor command (absurd but finite inputs, e.g.
//!   1e300 m/s), the stack is reset, the previous rotor commands are repeated and the mode is
//!   re-activated from the state at the next update.

use crate::{
    estimate::{Estimate, Sticks},
    manager::ModeManager,
    math::{valid_dt, vec_finite},
    mission::{MissionError, MissionItem, MissionStore},
    mode::{Availability, FlightMode},
    modes::{ModeInput, Modes, Previous},
    params::{ConfigError, ControllerConfig},
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    stack::ControlStack,
    telemetry::{Events, Telemetry},
    Real, Vec3,
};

/// Largest `dt` an update integrates, s. Documented choice: 0.1 s (10 Hz); a longer gap (a
/// scheduling hiccup) is integrated as 0.1 s so integrators and trajectories do not jump.
pub const MAX_DT_S: Real = 0.1;

/// Inputs of one controller update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// State estimate.
    pub estimate: Estimate,
    /// Pilot sticks.
    pub sticks: Sticks,
    /// A mode request arriving this update (the switching signal ρ(t)), if any.
    pub mode_request: Option<FlightMode>,
    /// Time since the previous update, s (> 0).
    pub dt: Real,
}

/// What one controller update returns: the rotor commands and what happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Rotor-speed commands ω_1..ω_4, rad/s, within [ω_min, ω_max] (0 when disarmed).
    pub rotor_speed_cmd: [Real; 4],
    /// Events of this update (mode changes, refusals, mission progress, disarm).
    pub events: Events,
}

/// The multi-mode flight controller.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    armed: bool,
    /// The next armed update is the first since arming: activate without a previous output.
    fresh: bool,
    /// The manager changed mode; activate (with preload) at the next update that runs the laws.
    pending_activation: bool,
    /// [`ControlStack::configure`] has run with `config`.
    configured: bool,
    /// Disarmed by a detected landing at the last update; the stack is reset at the next one.
    just_disarmed: bool,
    manager: ModeManager,
    modes: Modes,
    mission: MissionStore,
    stack: ControlStack,
    last_setpoint: Setpoint,
    last_good: Estimate,
    last_rotor: [Real; 4],
}

impl Controller {
    /// A disarmed controller in `initial_mode`. Requirements are checked from the first update
    /// on (an unavailable initial mode degrades there, with the reason reported).
    ///
    /// A `const fn`: a flight build places the controller (about 25 KB, mostly the mission
    /// storage) in a `static` instead of building it on a small stack, e.g.
    /// `static CTL: Mutex<RefCell<Controller>> = Mutex::new(RefCell::new(Controller::new(
    /// ControllerConfig::DEFAULT, FlightMode::Manual)));`. The stack is configured at the first
    /// update (the tilt limit's sine is not a `const`).
    pub const fn new(config: ControllerConfig, initial_mode: FlightMode) -> Self {
        Self {
            configured: false,
            armed: false,
            fresh: true,
            pending_activation: false,
            just_disarmed: false,
            manager: ModeManager::new(initial_mode),
            modes: Modes::new(),
            mission: MissionStore::new(),
            stack: ControlStack::UNCONFIGURED,
            last_setpoint: Setpoint::level(0.0),
            last_good: Estimate::AT_REST,
            last_rotor: [0.0; 4],
            config,
        }
    }

    /// Puts the controller back into the state [`Controller::new`]`(config, initial_mode)`
    /// builds, in place: each part is reset where it lies and the mission storage is emptied,
    /// not rebuilt, so no temporary of the controller's size goes on the stack. For a flight
    /// build whose controller is a `static` (built by the `const fn` [`Controller::new`]) and
    /// gets its configuration at run time.
    pub fn init(&mut self, config: ControllerConfig, initial_mode: FlightMode) {
        self.configured = false;
        self.armed = false;
        self.fresh = true;
        self.pending_activation = false;
        self.just_disarmed = false;
        self.manager = ModeManager::new(initial_mode);
        self.modes = Modes::new();
        self.mission.clear();
        self.stack = ControlStack::UNCONFIGURED;
        self.last_setpoint = Setpoint::level(0.0);
        self.last_good = Estimate::AT_REST;
        self.last_rotor = [0.0; 4];
        self.config = config;
    }

    /// The configuration in use.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Replaces the configuration (gains pushed in flight, e.g. by a ground station) after
    /// [`ControllerConfig::validate`]; an invalid one is refused and the old one kept. The STA
    /// integral states are kept; the gains and the mixer are pushed into the stack here, not at
    /// every update.
    pub fn set_config(&mut self, config: ControllerConfig) -> Result<(), ConfigError> {
        config.validate()?;
        if config.law != self.config.law {
            // A change of law in flight: the new law's integrators are preloaded at the next
            // update, as at a mode switch.
            self.pending_activation = true;
        }
        self.config = config;
        self.stack.configure(&self.config);
        self.configured = true;
        Ok(())
    }

    /// Loads a mission (validated, then copied into fixed on-board storage; on error the previous
    /// mission is kept). The autonomous mode restarts from the first item; if it is flying, it
    /// re-plans from the current state at the next update.
    pub fn set_mission(&mut self, items: &[MissionItem]) -> Result<(), MissionError> {
        self.mission.set(items)?;
        self.modes.mission_changed();
        if self.manager.active() == FlightMode::Autonomous {
            self.pending_activation = true;
        }
        Ok(())
    }

    /// The loaded mission.
    pub fn mission(&self) -> &[MissionItem] {
        self.mission.items()
    }

    /// Arms the motors. The active mode is activated from the state at the next update (no
    /// preload: the stack starts from zero integrals).
    pub fn arm(&mut self) {
        if !self.armed {
            self.armed = true;
            self.fresh = true;
            self.just_disarmed = false;
            self.stack.reset();
        }
    }

    /// Disarms the motors (rotor commands go to 0, the stack is reset).
    pub fn disarm(&mut self) {
        self.armed = false;
        self.just_disarmed = false;
        self.stack.reset();
        self.last_rotor = [0.0; 4];
    }

    /// Motors armed.
    pub fn is_armed(&self) -> bool {
        self.armed
    }

    /// The active mode.
    pub fn mode(&self) -> FlightMode {
        self.manager.active()
    }

    /// The mode the user wants (differs from [`Controller::mode`] while degraded).
    pub fn intended_mode(&self) -> FlightMode {
        self.manager.intended()
    }

    /// The shared stack (read-only: its last output, gains, saturation).
    pub fn stack(&self) -> &ControlStack {
        &self.stack
    }

    /// The setpoint the stack executed at the last update.
    pub fn last_setpoint(&self) -> &Setpoint {
        &self.last_setpoint
    }

    /// Replaces non-finite parts of the estimate (see the module doc); the bool is "attitude
    /// usable".
    fn sanitize_estimate(&mut self, e: &Estimate) -> (Estimate, bool) {
        let mut s = *e;
        let g = &mut self.last_good;
        let xy_ok = e.position.x.is_finite()
            && e.position.y.is_finite()
            && e.velocity.x.is_finite()
            && e.velocity.y.is_finite();
        if xy_ok {
            g.position.x = e.position.x;
            g.position.y = e.position.y;
            g.velocity.x = e.velocity.x;
            g.velocity.y = e.velocity.y;
        } else {
            s.position.x = g.position.x;
            s.position.y = g.position.y;
            s.velocity.x = g.velocity.x;
            s.velocity.y = g.velocity.y;
            s.position_valid = false;
        }
        if e.position.z.is_finite() && e.velocity.z.is_finite() {
            g.position.z = e.position.z;
            g.velocity.z = e.velocity.z;
        } else {
            s.position.z = g.position.z;
            s.velocity.z = g.velocity.z;
            s.altitude_valid = false;
        }
        let att_ok = vec_finite(&e.euler) && vec_finite(&e.euler_rate);
        (s, att_ok)
    }

    fn sanitize_sticks(st: &Sticks) -> (Sticks, bool) {
        let finite = st.roll.is_finite()
            && st.pitch.is_finite()
            && st.yaw.is_finite()
            && st.throttle.is_finite();
        if st.valid && finite {
            (
                Sticks {
                    roll: st.roll.clamp(-1.0, 1.0),
                    pitch: st.pitch.clamp(-1.0, 1.0),
                    yaw: st.yaw.clamp(-1.0, 1.0),
                    throttle: st.throttle.clamp(0.0, 1.0),
                    valid: true,
                },
                true,
            )
        } else {
            (
                Sticks {
                    valid: false,
                    ..Sticks::default()
                },
                false,
            )
        }
    }

    /// One control step: the rotor commands and the events of this update. The telemetry of
    /// the step is read afterwards with [`Self::telemetry`] when it is wanted.
    pub fn update(&mut self, inputs: &Inputs) -> Command {
        if !self.configured {
            self.stack.configure(&self.config);
            self.configured = true;
        }
        if self.just_disarmed {
            self.just_disarmed = false;
            self.stack.reset();
        }
        let mut events = Events::default();
        let dt_ok = valid_dt(inputs.dt);
        let dt = if dt_ok { inputs.dt.min(MAX_DT_S) } else { 0.0 };
        let (est, attitude_ok) = self.sanitize_estimate(&inputs.estimate);
        let (sticks, rc_valid) = Self::sanitize_sticks(&inputs.sticks);
        let avail = Availability {
            position_fix: est.position_valid,
            altitude_estimate: est.altitude_valid,
            mission: !self.mission.is_empty(),
        };
        let decision = self
            .manager
            .update(inputs.mode_request, &avail, rc_valid, dt, &mut events);
        if decision.changed {
            self.pending_activation = true;
        }

        if !self.armed || !dt_ok || !attitude_ok {
            let rotor = if self.armed {
                self.last_rotor
            } else {
                [0.0; 4]
            };
            return self.command(rotor, events);
        }

        let mode = decision.active;
        let input = ModeInput {
            config: &self.config,
            estimate: &est,
            sticks: &sticks,
            mission: self.mission.items(),
            rc_failsafe: decision.rc_failsafe,
            dt,
        };
        let activate = self.pending_activation || self.fresh;
        let preload = self.pending_activation && !self.fresh;
        if activate {
            let last = self.stack.last();
            let prev = Previous {
                setpoint: self.last_setpoint,
                u_cmd: last.u_cmd,
                euler_ref: last.euler_ref,
            };
            let prev = if self.fresh { None } else { Some(&prev) };
            self.modes.activate(mode, &input, prev);
        }
        let mode_out = self.modes.update(mode, &input);
        let sp = mode_out.setpoint;
        if preload {
            self.stack.preload_for_continuity(&self.config, &est, &sp);
        }
        self.pending_activation = false;
        self.fresh = false;
        self.stack.update(&self.config, &est, &sp, dt);
        let rotor = self.stack.last().rotor_speed_cmd;

        if !rotor.iter().all(|w| w.is_finite()) {
            // Absurd inputs overflowed somewhere: start the laws and the mode afresh.
            self.stack.reset();
            self.fresh = true;
            return self.command(self.last_rotor, events);
        }
        self.last_setpoint = sp;
        self.last_rotor = rotor;

        events.waypoint_reached = mode_out.events.reached;
        events.mission_complete = mode_out.events.completed;
        if mode_out.events.landed {
            events.disarmed = true;
            self.armed = false;
            self.last_rotor = [0.0; 4];
            // The stack is reset at the next update, so that this step's telemetry still shows
            // the laws' last output.
            self.just_disarmed = true;
            return self.command([0.0; 4], events);
        }
        self.command(rotor, events)
    }

    #[inline]
    fn command(&self, rotor: [Real; 4], events: Events) -> Command {
        Command {
            rotor_speed_cmd: rotor,
            events,
        }
    }

    /// The telemetry of the last update (see [`Self::fill_telemetry`]).
    pub fn telemetry(&self) -> Telemetry {
        let mut t = Telemetry::initial(self.manager.active());
        self.fill_telemetry(&mut t);
        t
    }

    /// Fills `t` with the telemetry of the last update: mode, references, the laws' σ, integrals,
    /// known parts and virtual controls, U before and after mixing, mission progress. References
    /// are the last setpoint's where it has them (and the vehicle is armed), else the last
    /// estimate's position and velocity.
    pub fn fill_telemetry(&self, t: &mut Telemetry) {
        let est = &self.last_good;
        let mut pos = est.position;
        let mut vel = est.velocity;
        let mut acc = Vec3::zeros();
        if self.armed || self.just_disarmed {
            if let HorizontalSetpoint::Position { x, y } = self.last_setpoint.horizontal {
                pos.x = x.pos;
                pos.y = y.pos;
                vel.x = x.vel;
                vel.y = y.vel;
                acc.x = x.acc;
                acc.y = y.acc;
            }
            if let VerticalSetpoint::Altitude(z) = self.last_setpoint.vertical {
                pos.z = z.pos;
                vel.z = z.vel;
                acc.z = z.acc;
            }
        }
        let out = self.stack.last();
        let mode = self.manager.active();
        let (mission_index, mission_complete) = self.modes.mission_progress();
        *t = Telemetry {
            mode,
            intended_mode: self.manager.intended(),
            mode_reason: self.modes.reported_reason(mode, self.manager.reason()),
            armed: self.armed,
            position_ref: pos,
            velocity_ref: vel,
            acceleration_ref: acc,
            euler_ref: out.euler_ref,
            sigma: out.sigma,
            sta_integral: out.sta_integral,
            known: out.known,
            virtual_control: out.virtual_control,
            u_cmd: out.u_cmd,
            u_mixed: out.u_mixed,
            saturated: out.saturated,
            mission_index,
            mission_complete,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The controller is mostly its mission storage: 256 items inline. A flight controller keeps
    /// it in a `static`; this bound (a sixth of an STM32F405's 192 KiB) catches a layout change
    /// that would grow it unnoticed.
    /// A controller placed in a `static` (built at compile time) behaves as one built at run
    /// time.
    #[test]
    fn a_static_controller_flies_like_one_built_at_run_time() {
        static BUILT: Controller = Controller::new(ControllerConfig::DEFAULT, FlightMode::Altitude);
        let mut a = BUILT.clone();
        let mut b = Controller::new(ControllerConfig::default(), FlightMode::Altitude);
        a.arm();
        b.arm();
        let mut inputs = Inputs {
            estimate: Estimate {
                position: Vec3::new(0.0, 0.0, 2.0),
                ..Estimate::AT_REST
            },
            sticks: Sticks::default(),
            mode_request: None,
            dt: 0.001,
        };
        for k in 0..200 {
            inputs.estimate.euler.x = 0.01 * libm::sin(k as f64 * 0.05) as Real;
            let (ca, cb) = (a.update(&inputs), b.update(&inputs));
            assert_eq!(ca, cb, "step {k}");
            assert!(ca.rotor_speed_cmd.iter().all(|w| *w > 0.0));
        }
        assert_eq!(a.telemetry(), b.telemetry());
    }

    /// `init` in place gives the controller that `new` builds, whatever flew before: the same
    /// commands and telemetry afterwards.
    #[test]
    fn init_in_place_is_new() {
        let inputs = |k: usize| Inputs {
            estimate: Estimate {
                position: Vec3::new(0.0, 0.0, 2.0),
                euler: Vec3::new(0.01 * libm::sin(k as f64 * 0.05) as Real, 0.0, 0.0),
                ..Estimate::AT_REST
            },
            sticks: Sticks::default(),
            mode_request: None,
            dt: 0.001,
        };
        let mut used = Controller::new(ControllerConfig::default(), FlightMode::Autonomous);
        let mission = [crate::MissionItem::waypoint(
            5.0,
            0.0,
            3.0,
            crate::YawSetting::Hold,
        )];
        used.set_mission(&mission).unwrap();
        used.arm();
        for k in 0..300 {
            used.update(&inputs(k));
        }
        used.init(ControllerConfig::default(), FlightMode::Altitude);
        assert!(used.mission().is_empty() && !used.is_armed());
        let mut fresh = Controller::new(ControllerConfig::default(), FlightMode::Altitude);
        used.arm();
        fresh.arm();
        for k in 0..200 {
            assert_eq!(
                used.update(&inputs(k)),
                fresh.update(&inputs(k)),
                "step {k}"
            );
        }
        assert_eq!(used.telemetry(), fresh.telemetry());
    }

    #[test]
    fn controller_fits_in_32_kib() {
        let size = core::mem::size_of::<Controller>();
        let mission = core::mem::size_of::<MissionStore>();
        assert!(size <= 32 * 1024, "Controller is {size} B");
        assert!(
            size - mission <= 4 * 1024,
            "Controller without its mission is {} B",
            size - mission
        );
    }
}
