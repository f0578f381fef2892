//! The top-level controller: mode manager + modes + shared stack + mixer, one `update` per step.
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
//! 6. runs the [`ControlStack`] (laws and mixer) and reports the [`Telemetry`].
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
    manager::{ModeManager, RcFailsafe},
    mission::{MissionError, MissionItem},
    modes::{
        Altitude, Autonomous, Availability, FlightMode, FlightTask, GpsFixed, Manual, MissionStore,
        ModeInput, Previous,
    },
    params::ControllerConfig,
    setpoint::{HorizontalSetpoint, Setpoint, VerticalSetpoint},
    stack::{ControlStack, StackOutput},
    telemetry::{Events, ModeReason, Telemetry},
    trajectory::vec_finite,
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

/// Output of one controller update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// Rotor-speed commands ω_1..ω_4, rad/s, within [ω_min, ω_max] (0 when disarmed).
    pub rotor_speed_cmd: [Real; 4],
    /// The controller's telemetry of itself.
    pub telemetry: Telemetry,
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
    manager: ModeManager,
    manual: Manual,
    altitude: Altitude,
    gps_fixed: GpsFixed,
    autonomous: Autonomous,
    mission: MissionStore,
    stack: ControlStack,
    last_setpoint: Setpoint,
    last_good: Estimate,
    last_rotor: [Real; 4],
}

impl Controller {
    /// A disarmed controller in `initial_mode`. Requirements are checked from the first update
    /// on (an unavailable initial mode degrades there, with the reason reported).
    pub fn new(config: ControllerConfig, initial_mode: FlightMode) -> Self {
        Self {
            config,
            armed: false,
            fresh: true,
            pending_activation: false,
            manager: ModeManager::new(initial_mode),
            manual: Manual::new(),
            altitude: Altitude::new(),
            gps_fixed: GpsFixed::new(),
            autonomous: Autonomous::new(),
            mission: MissionStore::new(),
            stack: ControlStack::new(),
            last_setpoint: Setpoint::level(0.0),
            last_good: Estimate::default(),
            last_rotor: [0.0; 4],
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Replaces the configuration (gains pushed in flight, e.g. by a ground station). The STA
    /// integral states are kept. A configuration that does not pass
    /// [`ControllerConfig::validate`] is refused, and the one in force is kept.
    pub fn set_config(
        &mut self,
        config: ControllerConfig,
    ) -> Result<(), crate::params::ConfigError> {
        config.validate()?;
        self.config = config;
        Ok(())
    }

    /// Loads a mission (validated, then copied into fixed on-board storage; on error the previous
    /// mission is kept). The autonomous mode restarts from the first item; if it is flying, it
    /// re-plans from the current state at the next update.
    pub fn set_mission(&mut self, items: &[MissionItem]) -> Result<(), MissionError> {
        self.mission.set(items)?;
        self.autonomous.restart();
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
            self.stack.reset();
        }
    }

    /// Disarms the motors (rotor commands go to 0, the stack is reset).
    pub fn disarm(&mut self) {
        self.armed = false;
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

    /// One control step.
    pub fn update(&mut self, inputs: &Inputs) -> Output {
        let mut events = Events::default();
        let dt_ok = inputs.dt.is_finite() && inputs.dt > 0.0;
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
            let sp = self.last_setpoint;
            let out = *self.stack.last();
            return self.output(rotor, &est, &sp, &out, events);
        }

        self.altitude
            .set_failsafe_land(decision.rc_failsafe == RcFailsafe::Land);
        let mode = decision.active;
        let input = ModeInput {
            config: &self.config,
            estimate: &est,
            sticks: &sticks,
            mission: self.mission.items(),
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
            match mode {
                FlightMode::Manual => self.manual.activate(&input, prev),
                FlightMode::Altitude => self.altitude.activate(&input, prev),
                FlightMode::GpsFixed => self.gps_fixed.activate(&input, prev),
                FlightMode::Autonomous => self.autonomous.activate(&input, prev),
            }
        }
        let sp = match mode {
            FlightMode::Manual => self.manual.update(&input),
            FlightMode::Altitude => self.altitude.update(&input),
            FlightMode::GpsFixed => self.gps_fixed.update(&input),
            FlightMode::Autonomous => self.autonomous.update(&input),
        };
        if preload {
            self.stack.preload_for_continuity(&self.config, &est, &sp);
        }
        self.pending_activation = false;
        self.fresh = false;
        let out = self.stack.update(&self.config, &est, &sp, dt);

        if !out.rotor_speed_cmd.iter().all(|w| w.is_finite()) {
            // Absurd inputs overflowed somewhere: start the laws and the mode afresh.
            self.stack.reset();
            self.fresh = true;
            let rotor = self.last_rotor;
            let out = *self.stack.last();
            return self.output(rotor, &est, &sp, &out, events);
        }
        self.last_setpoint = sp;
        self.last_rotor = out.rotor_speed_cmd;

        let mut landed = false;
        if mode == FlightMode::Autonomous {
            let ev = self.autonomous.events();
            events.waypoint_reached = ev.reached;
            events.mission_complete = ev.completed;
            landed = ev.landed;
        } else if mode == FlightMode::Altitude && self.altitude.landed() {
            landed = true;
        }
        let mut rotor = out.rotor_speed_cmd;
        if landed {
            events.disarmed = true;
            self.disarm();
            rotor = [0.0; 4];
        }
        self.output(rotor, &est, &sp, &out, events)
    }

    fn output(
        &self,
        rotor: [Real; 4],
        est: &Estimate,
        sp: &Setpoint,
        out: &StackOutput,
        events: Events,
    ) -> Output {
        let mut pos = est.position;
        let mut vel = est.velocity;
        let mut acc = Vec3::zeros();
        if self.armed || events.disarmed {
            if let HorizontalSetpoint::Position { x, y } = sp.horizontal {
                pos.x = x.pos;
                pos.y = y.pos;
                vel.x = x.vel;
                vel.y = y.vel;
                acc.x = x.acc;
                acc.y = y.acc;
            }
            if let VerticalSetpoint::Altitude(z) = sp.vertical {
                pos.z = z.pos;
                vel.z = z.vel;
                acc.z = z.acc;
            }
        }
        let mode = self.manager.active();
        let complete = self.autonomous.is_complete();
        let mut reason = self.manager.reason();
        if mode == FlightMode::Autonomous
            && complete
            && matches!(reason, ModeReason::Requested | ModeReason::Initial)
        {
            reason = ModeReason::MissionComplete;
        }
        Output {
            rotor_speed_cmd: rotor,
            telemetry: Telemetry {
                mode,
                intended_mode: self.manager.intended(),
                mode_reason: reason,
                armed: self.armed,
                position_ref: pos,
                velocity_ref: vel,
                acceleration_ref: acc,
                euler_ref: out.euler_ref,
                sigma: out.sigma,
                sta_integral: out.sta_integral,
                u_cmd: out.u_cmd,
                u_mixed: out.u_mixed,
                saturated: out.saturated,
                mission_index: self.autonomous.mission_index(),
                mission_complete: complete,
                events,
            },
        }
    }
}
