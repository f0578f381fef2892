//! The engine loop: plant and controller coupled at the scenario's rates.
//!
//! # One run
//! With plant step dt, N = `sim.controller_every` and K = ⌈duration / dt⌉, for k = 0, 1, …, K
//! (t = k dt):
//! 1. if k is a multiple of N: the [`SensorModel`] turns the true state into the estimate; the
//!    battery's levels are checked ([`crate::commander`]: a warning, or a return or landing
//!    asked of the controller); the mode request due at k (the schedule, [`crate::schedule`])
//!    and the sticks at t (the pilot script, [`crate::pilot`]) are read; the controller updates
//!    with step N dt;
//! 2. the row of step k (true state at t, the latest controller output, actual rotor forces and
//!    speeds, the wind of the last step) goes to the metrics, and to the log sink if k is a
//!    multiple of `log_every` or k = K;
//! 3. unless k = K, the plant steps from t to t + dt with the held rotor commands (with
//!    `[battery] sag`, under the rotor-speed limit of the battery's voltage), the battery
//!    ([`supertwist_model::battery`]) draws the power of the new rotor speeds over dt; then the
//!    run status is checked on the new state.
//!
//! The controller is armed at t = 0, after its mission is loaded. A run is deterministic: the
//! same scenario gives the same rows, bit for bit (the only clock read is for `wall_s`).
//!
//! Switch and event records go to the sink's [`LogSink::event`] as they happen, before the row
//! of their instant, whatever the row decimation.
//!
//! # Stepping
//! The loop body is a [`Simulation`]: [`Simulation::new`] does step 0's controller update and
//! row, each [`Simulation::step`] does 3 then 1 and 2's row (the log sink stays with the caller).
//! [`run_with_sensors`] is a loop around it; other drivers (the ground-station link of
//! `supertwist link`, which paces the run in real time) inject mode requests and sticks between
//! steps ([`Simulation::request_mode`], [`Simulation::set_sticks`]) and act on the controller
//! ([`Simulation::controller_mut`]).
//!
//! # Run status
//! The run stops at the first step where one of these holds; the row at that instant is still
//! logged, so the log covers the run up to its end:
//! - **crashed**: a touchdown faster than `vehicle.max_touchdown_speed`, or a tilt beyond 90°
//!   (cos φ cos θ < 0, the thrust axis pointing below the horizon);
//! - **diverged**: a NaN or infinite state or controller output, or a state past the bounds
//!   [`DIVERGED_DISTANCE_M`](crate::status::DIVERGED_DISTANCE_M),
//!   [`DIVERGED_SPEED_MPS`](crate::status::DIVERGED_SPEED_MPS),
//!   [`DIVERGED_RATE_RADS`](crate::status::DIVERGED_RATE_RADS);
//! - **flyaway**: in GPS fixed or autonomous, a position error |p − p_ref| above
//!   `sim.flyaway_distance_m` (20 m by default);
//! - **io_error**: the log sink failed.
//!
//! # Allocation
//! Nothing is allocated per step: the row lives on the stack, the schedule, script and metrics
//! walk pre-built data. Switches and events are pushed into pre-reserved vectors only when they
//! happen (at most [`MAX_EVENTS`] of each are kept).

use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;
use supertwist_control::{
    Command, Controller, Estimate, Event, Events, FlightMode, Inputs, ItemKind, MissionItem, Real,
    Sticks, Telemetry, Vec3, YawSetting,
};
use supertwist_model::{Battery, Plant, State, Wind};

use crate::commander::{BatteryMonitor, BatteryWarning, FailsafeAction};

use crate::log::{EstimateRow, LogRow, LogSink, SensorSamples};
use crate::metrics::{Metrics, MetricsAccumulator, SwitchRecord};
use crate::pilot::StickScript;
use crate::scenario::schema::Scenario;
use crate::schedule::{due_step, ModeSchedule};
use crate::sensors::{SensorModel, SensorSuite, TrueState};
use crate::status::{check_state, Outcome, RunStatus};

/// Largest number of switch records and of event records kept; later ones are counted only
/// (the switch records are kept by the metrics, with the same bound).
pub const MAX_EVENTS: usize = crate::metrics::MAX_RECORDS;
/// The progress callback is called about this many times over a run.
pub const PROGRESS_CALLS: u64 = 200;

/// Options of a run that are not part of the scenario.
pub struct RunOptions<'a> {
    /// Log one row every this many plant steps (≥ 1; 0 is read as 1). The last row of the run
    /// is always logged.
    pub log_every: usize,
    /// Called with (simulation time s, duration s) about [`PROGRESS_CALLS`] times, and once at
    /// the end.
    pub progress: Option<&'a mut dyn FnMut(f64, f64)>,
    /// End the run at the controller update that reports "landed and disarmed", before the
    /// scenario's duration (which is then an upper bound): `supertwist run --mission FILE`
    /// without a `duration_s`. The row of that update is the run's last.
    pub stop_when_landed: bool,
    /// Lean rows ([`Simulation::lean`]): the rows carry no sensor samples and the metrics no
    /// chattering. For callers that read neither: a campaign's runs that keep no log.
    pub lean: bool,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            log_every: 1,
            progress: None,
            stop_when_landed: false,
            lean: false,
        }
    }
}

/// Something that happened: a refused request, a waypoint reached, the mission completed, a
/// disarm, a mode request superseded by a later one at the same update.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Time, s.
    pub t_s: f64,
    /// What happened, in words.
    pub text: String,
}

/// Everything a run produced besides its log rows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// How the run ended.
    #[serde(flatten)]
    pub status: RunStatus,
    /// Plant steps taken.
    pub steps: u64,
    /// Simulation time at the end, s.
    pub end_time_s: f64,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// Plant steps per wall-clock second.
    pub steps_per_s: f64,
    /// Rows handed to the log sink.
    pub rows_logged: u64,
    /// Rotor force limit b ω_max² of the plant, N.
    pub motor_force_limit_n: f64,
    /// Mode switches, in order.
    pub switches: Vec<SwitchRecord>,
    /// Events, in order.
    pub events: Vec<EventRecord>,
    /// Switch and event records not kept (beyond [`MAX_EVENTS`]).
    pub records_dropped: u64,
    /// Windows (start, end) of the interval and gust winds, s, for shading figures.
    pub wind_intervals: Vec<(f64, f64)>,
    /// The run's metrics.
    pub metrics: Metrics,
    /// What the flight achieved (mission, landing), separate from `status`.
    pub outcome: Outcome,
}

impl SensorSuite {
    /// The suite of a scenario: its `[sensors]`, seeded with `[sim] seed`, for its controller
    /// step `dt_s · controller_every`. (Here, where scenario and sensors meet, so that the
    /// sensor models need not know the scenario.)
    pub fn for_scenario(scenario: &Scenario) -> Self {
        let dt = scenario.sim.dt_s * scenario.sim.controller_every.max(1) as f64;
        Self::with_estimator(
            &scenario.sensors,
            scenario.estimator.kind,
            scenario.vehicle.gravity,
            scenario.sim.seed,
            dt,
        )
    }
}

/// Runs `scenario` with perfect sensors ([`TrueState`]), streaming rows into `sink`.
pub fn run(scenario: &Scenario, sink: &mut dyn LogSink, options: RunOptions) -> RunResult {
    run_with_sensors(scenario, &mut TrueState, sink, options)
}

/// Bounded push: keeps at most [`MAX_EVENTS`] records.
fn push<T>(v: &mut Vec<T>, item: T, dropped: &mut u64) {
    if v.len() < MAX_EVENTS {
        v.push(item);
    } else {
        *dropped += 1;
    }
}

/// The initial true state of a scenario: landed at z = 0, hovering at rest above.
pub fn initial_state(scenario: &Scenario) -> State {
    let p = scenario.sim.initial_position_m;
    let position = Vector3::new(p[0], p[1], p[2]);
    let yaw = scenario.sim.initial_yaw_deg.to_radians();
    if p[2] > 0.0 {
        State::hover(&scenario.vehicle, position, yaw)
    } else {
        State::landed_at(position, yaw)
    }
}

/// What a row takes from the controller's side besides its telemetry: the estimate and the
/// sticks of its latest update, its rotor commands. (The sensor samples are written into the
/// row by the sensor model itself.)
struct RowInputs<'r> {
    estimate: &'r Estimate,
    sticks: Option<Sticks>,
    cmd: &'r Command,
}

fn fill_row(
    row: &mut LogRow,
    t: f64,
    plant: &Plant,
    tel: &Telemetry,
    wind: &Vector3<f64>,
    inputs: &RowInputs,
    battery: Option<&Battery>,
) {
    let s = plant.state();
    row.t = t;
    row.mode = tel.mode;
    row.pos = [s.position.x, s.position.y, s.position.z];
    row.vel = [s.velocity.x, s.velocity.y, s.velocity.z];
    row.euler = [s.euler.x, s.euler.y, s.euler.z];
    row.euler_rate = [s.euler_rate.x, s.euler_rate.y, s.euler_rate.z];
    row.pos_ref = [tel.position_ref.x, tel.position_ref.y, tel.position_ref.z];
    row.euler_ref = [tel.euler_ref.x, tel.euler_ref.y, tel.euler_ref.z];
    row.u = tel.u_cmd;
    row.f = plant.rotor_forces();
    row.w = s.rotor_speed;
    row.wind = [wind.x, wind.y, wind.z];
    row.sigma = tel.sigma;
    row.saturated = tel.saturated;
    row.armed = tel.armed;
    row.on_ground = s.on_ground;
    row.known = tel.known;
    row.virtual_control = tel.virtual_control;
    row.sta_integral = tel.sta_integral;
    let e = inputs.estimate;
    row.rate_sp = [
        e.euler_rate.x + tel.sigma[3],
        e.euler_rate.y + tel.sigma[4],
        e.euler_rate.z + tel.sigma[5],
    ];
    row.w_cmd = inputs.cmd.rotor_speed_cmd;
    if let Some(st) = inputs.sticks {
        row.sticks = [st.roll, st.pitch, st.yaw, st.throttle];
        row.rc_valid = st.valid;
    }
    row.mission_index = tel.mission_index;
    row.intended_mode = tel.intended_mode;
    row.est = EstimateRow {
        pos: [e.position.x, e.position.y, e.position.z],
        vel: [e.velocity.x, e.velocity.y, e.velocity.z],
        euler: [e.euler.x, e.euler.y, e.euler.z],
        euler_rate: [e.euler_rate.x, e.euler_rate.y, e.euler_rate.z],
        position_valid: e.position_valid,
        altitude_valid: e.altitude_valid,
    };
    (row.battery_v, row.battery_a, row.battery_soc) = match battery {
        Some(b) => (b.voltage_v(), b.current_a(), b.soc()),
        None => (f64::NAN, f64::NAN, f64::NAN),
    };
}

/// Runs `scenario` with the given sensor model (the estimator hook), streaming rows into `sink`.
///
/// This is the loop of the module documentation around a [`Simulation`]: the row of step k is
/// logged (every `log_every` steps and at the end), then [`Simulation::step`] advances to k + 1.
pub fn run_with_sensors(
    scenario: &Scenario,
    sensors: &mut dyn SensorModel,
    sink: &mut dyn LogSink,
    options: RunOptions,
) -> RunResult {
    let mut sim = match Simulation::with_sensors(scenario, sensors) {
        Ok(s) => s,
        Err(status) => return Simulation::invalid_result(scenario, status),
    };
    if options.stop_when_landed {
        sim.stop_when_landed();
    }
    if options.lean {
        sim.lean();
    }
    let rows_logged = match drive(&mut sim, sink, options, |_| {
        Ok::<(), std::convert::Infallible>(())
    }) {
        Ok(rows) => rows,
        Err(never) => match never {},
    };
    let mut result = sim.finish();
    result.rows_logged = rows_logged;
    result
}

/// The loop of [`run_with_sensors`] on a built simulation: the row of step k goes to `sink`
/// (every `log_every` steps and at the end) with the records before it, then
/// [`Simulation::step`] advances to k + 1. `after_update` runs whenever the controller has just
/// updated (also for the update at construction), before the row is logged; `supertwist pil`
/// exchanges with its firmware there. An error from it ends the loop and is returned; a sink
/// error ends the run with [`RunStatus::IoError`]. Returns the rows logged.
pub fn drive<'a, E>(
    sim: &mut Simulation<'a>,
    sink: &mut dyn LogSink,
    mut options: RunOptions,
    mut after_update: impl FnMut(&mut Simulation<'a>) -> Result<(), E>,
) -> Result<u64, E> {
    let log_every = options.log_every.max(1) as u64;
    let progress_every = (sim.steps() / PROGRESS_CALLS).max(1);
    let duration = sim.scenario().duration_s();
    let mut rows_logged = 0;
    let (mut switches_sent, mut events_sent) = (0, 0);
    // The next multiples of `log_every` and `progress_every` at or after the current step (k
    // moves by one per step): compared, not divided, in every step.
    let k0 = sim.step_index();
    let mut next_log = k0.div_ceil(log_every) * log_every;
    let mut next_progress = k0.div_ceil(progress_every) * progress_every;
    if sim.controller_updated() {
        after_update(sim)?;
    }
    loop {
        let k = sim.step_index();
        let last = sim.is_finished();
        let logged = sim
            .forward_records(sink, &mut switches_sent, &mut events_sent)
            .and_then(|()| {
                if k == next_log || last {
                    sink.record(sim.row())?;
                    rows_logged += 1;
                }
                Ok(())
            });
        if let Err(e) = logged {
            sim.stop(RunStatus::IoError {
                t_s: sim.time(),
                cause: e.to_string(),
            });
            break;
        }
        if last {
            break;
        }
        if k == next_log {
            next_log += log_every;
        }
        if k == next_progress {
            next_progress += progress_every;
            if let Some(p) = options.progress.as_mut() {
                p(sim.time(), duration);
            }
        }
        sim.step();
        if sim.controller_updated() {
            after_update(sim)?;
        }
    }
    if let Some(p) = options.progress.as_mut() {
        p(sim.time(), duration);
    }
    Ok(rows_logged)
}

/// Where a [`Simulation`]'s estimate comes from.
enum Sensors<'a> {
    /// Perfect sensors, owned.
    Truth(TrueState),
    /// The caller's model.
    Model(&'a mut dyn SensorModel),
}

impl Sensors<'_> {
    fn write_samples(&self, out: &mut SensorSamples) {
        match self {
            Sensors::Truth(s) => s.write_samples(out),
            Sensors::Model(s) => s.write_samples(out),
        }
    }

    fn estimate(&mut self, t: f64, truth: &State, out: &mut Estimate) {
        match self {
            Sensors::Truth(s) => s.estimate(t, truth, out),
            Sensors::Model(s) => s.estimate(t, truth, out),
        }
    }
}

/// One run of a scenario, advanced one plant step at a time: the loop body of
/// [`run_with_sensors`], for callers that interleave the run with something else (the
/// ground-station link of `supertwist link`, which paces it in real time and injects the ground
/// station's mode requests and sticks).
///
/// After [`Simulation::new`] the simulation stands at step 0: the controller has run its first
/// update and [`Simulation::row`] is the row of t = 0. Each [`Simulation::step`] moves the plant
/// from step k to k + 1, checks the run status, runs the controller if step k + 1 is one of its
/// updates, and fills the row of step k + 1 (which also goes to the metrics). The run ends at the
/// scenario's duration or at the first failure ([`Simulation::is_finished`]);
/// [`Simulation::finish`] gives its [`RunResult`]. Nothing is allocated per step.
///
/// Driven by [`run_with_sensors`] it gives exactly the rows and results of the loop documented
/// at the top of this module (the determinism test pins it).
pub struct Simulation<'a> {
    scenario: &'a Scenario,
    sensors: Sensors<'a>,
    plant: Plant,
    controller: Controller,
    /// Plant step, s.
    dt: f64,
    /// Controller update every this many plant steps (≥ 1).
    every: u64,
    /// Controller step, s.
    dt_ctrl: f64,
    /// Last step of the run, ⌈duration / dt⌉.
    n: u64,
    schedule: ModeSchedule,
    script: StickScript<'a>,
    metrics: MetricsAccumulator,
    estimate: Estimate,
    /// The controller's last command (zero before its first update).
    cmd: Command,
    /// The controller's telemetry after its last update.
    telemetry: Telemetry,
    updated: bool,
    row: LogRow,
    wind: Vector3<f64>,
    failed: Option<RunStatus>,
    k: u64,
    result: RunResult,
    mode_request: Option<FlightMode>,
    sticks: Option<Sticks>,
    wall: Instant,
    /// The inputs of the latest controller update (for [`Simulation::controller_inputs`]).
    inputs: Option<Inputs>,
    /// End the run at the update that reports landed and disarmed.
    stop_when_landed: bool,
    /// Write the sensor samples into each row (false after [`Simulation::lean`]).
    sensor_samples: bool,
    /// The battery pack (`[battery] enabled`), stepped after every plant step.
    battery: Option<Battery>,
    /// `[battery] sag`: the pack's voltage limits the rotors' top speed.
    battery_sag: bool,
    /// The low-battery levels and failsafe (PX4's commander).
    monitor: BatteryMonitor,
    /// The latest battery warning and how many there were.
    battery_warning: Option<BatteryWarning>,
    battery_warnings: u32,
    /// The controller flies the failsafe's one-item mission: its progress is not the
    /// scenario's mission's (neither counted in the outcome nor recorded).
    failsafe_mission: bool,
}

impl<'a> Simulation<'a> {
    /// A simulation of `scenario` with perfect sensors ([`TrueState`]). Validates the scenario,
    /// builds the plant and the controller, loads the mission, arms the controller and runs step
    /// 0. The error is a [`RunStatus::Invalid`] naming what was wrong.
    pub fn new(scenario: &'a Scenario) -> Result<Self, RunStatus> {
        Self::build(scenario, Sensors::Truth(TrueState))
    }

    /// As [`Simulation::new`], with the given sensor model (the estimator hook).
    pub fn with_sensors(
        scenario: &'a Scenario,
        sensors: &'a mut dyn SensorModel,
    ) -> Result<Self, RunStatus> {
        Self::build(scenario, Sensors::Model(sensors))
    }

    /// The result of a run that did not start: `status` (invalid), nothing run.
    fn invalid_result(scenario: &Scenario, status: RunStatus) -> RunResult {
        RunResult {
            status,
            ..Self::empty_result(scenario)
        }
    }

    fn empty_result(scenario: &Scenario) -> RunResult {
        RunResult {
            status: RunStatus::Completed,
            steps: 0,
            end_time_s: 0.0,
            wall_s: 0.0,
            steps_per_s: 0.0,
            rows_logged: 0,
            motor_force_limit_n: scenario.vehicle.max_rotor_force(),
            switches: Vec::new(),
            events: Vec::with_capacity(64),
            records_dropped: 0,
            wind_intervals: scenario.wind_intervals(),
            metrics: Metrics::default(),
            outcome: Outcome {
                items_total: scenario.mission.items.len(),
                ..Outcome::default()
            },
        }
    }

    fn build(scenario: &'a Scenario, sensors: Sensors<'a>) -> Result<Self, RunStatus> {
        let wall = Instant::now();
        let invalid = |cause: String| RunStatus::Invalid { t_s: 0.0, cause };
        scenario.validate().map_err(|e| invalid(e.to_string()))?;
        let sim = &scenario.sim;
        let plant = Plant::new(
            scenario.vehicle.clone(),
            sim.dynamics,
            sim.integrator,
            Wind::new(scenario.wind.clone()),
            initial_state(scenario),
        )
        .map_err(|e| invalid(e.to_string()))?;
        let battery = if scenario.battery.enabled {
            Some(
                Battery::new(scenario.battery.params())
                    .map_err(|e| invalid(format!("battery.{}: {e}", e.field)))?,
            )
        } else {
            None
        };
        let mut controller =
            Controller::new(scenario.controller_config(), sim.initial_mode.flight_mode());
        controller
            .set_mission(&scenario.mission_items())
            .map_err(|e| invalid(format!("mission rejected by the controller: {e:?}")))?;
        controller.arm();

        let dt = sim.dt_s;
        let every = sim.controller_every.max(1);
        let schedule_entries: Vec<(u64, FlightMode)> = scenario
            .modes
            .iter()
            .map(|m| (due_step(m.t_s, dt, every), m.mode.flight_mode()))
            .collect();
        let result = Self::empty_result(scenario);
        let metrics =
            MetricsAccumulator::new(dt, result.motor_force_limit_n, &result.wind_intervals)
                .with_switch_capacity(2 * scenario.modes.len() + 16);
        let mut s = Simulation {
            scenario,
            sensors,
            plant,
            controller,
            dt,
            every,
            dt_ctrl: dt * every as f64,
            n: scenario.steps(),
            schedule: ModeSchedule::new(&schedule_entries),
            script: StickScript::new(&scenario.pilot),
            metrics,
            estimate: Estimate::default(),
            // Replaced by the update of step 0 below (0 is a multiple of `every`).
            cmd: Command {
                rotor_speed_cmd: [0.0; 4],
                events: Events::default(),
            },
            telemetry: Telemetry::initial(sim.initial_mode.flight_mode()),
            updated: false,
            row: LogRow::ZERO,
            wind: Vector3::zeros(),
            failed: None,
            k: 0,
            result,
            mode_request: None,
            sticks: None,
            wall,
            inputs: None,
            stop_when_landed: false,
            sensor_samples: true,
            battery,
            battery_sag: scenario.battery.sag,
            monitor: BatteryMonitor::new(&scenario.battery),
            battery_warning: None,
            battery_warnings: 0,
            failsafe_mission: false,
        };
        s.update_and_observe();
        Ok(s)
    }

    /// Ends the run at the controller update that reports "landed and disarmed" (from then on
    /// [`Simulation::is_finished`]); the scenario's duration stays the upper bound.
    pub fn stop_when_landed(&mut self) {
        self.stop_when_landed = true;
    }

    /// From the current row on, the rows carry no sensor samples (`LogRow::sensors` stays
    /// [`SensorSamples::NONE`]), and the metrics measure no chattering (`Metrics::chattering`
    /// stays empty). Every other column and metric is unchanged. For callers that read neither,
    /// a campaign's runs without a kept log: about 550 instructions (8 %) less per plant step.
    pub fn lean(&mut self) {
        self.sensor_samples = false;
        self.row.sensors = SensorSamples::NONE;
        self.metrics.drop_chattering();
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// Simulation time of the current step, s (k dt).
    pub fn time(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// The current plant step k (0 after [`Simulation::new`]).
    pub fn step_index(&self) -> u64 {
        self.k
    }

    /// The last step of the run, ⌈duration / dt⌉: the run ends there unless it fails earlier
    /// (or lands, with [`Simulation::stop_when_landed`]: then the step of the landing).
    pub fn steps(&self) -> u64 {
        self.n
    }

    /// The plant step dt, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The plant (true state, rotor forces).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The controller, to arm or disarm it, load a mission or push a configuration between
    /// steps. What it does takes effect at its next update.
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// The latest controller command: rotor speeds and events (of the update at or before the
    /// current step).
    pub fn last_command(&self) -> &Command {
        &self.cmd
    }

    /// The controller's telemetry after its latest update.
    pub fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }

    /// True if the controller updated at the current step, so that the events of
    /// [`Simulation::last_command`] are new (they belong to that update only).
    pub fn controller_updated(&self) -> bool {
        self.updated
    }

    /// The estimate the controller got at its latest update (from the sensor model).
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// The row of the current step (true state, latest controller output, rotor forces, wind).
    pub fn row(&self) -> &LogRow {
        &self.row
    }

    /// The wind of the last plant step, m/s ENU.
    pub fn wind(&self) -> [f64; 3] {
        [self.wind.x, self.wind.y, self.wind.z]
    }

    /// Switches recorded so far (kept by the metrics, which measure their U jumps).
    pub fn switches(&self) -> &[SwitchRecord] {
        self.metrics.switch_records()
    }

    /// Events recorded so far.
    pub fn events(&self) -> &[EventRecord] {
        &self.result.events
    }

    /// Hands the switch and event records made since the counts `switches_sent` and
    /// `events_sent` to [`LogSink::event`] (switches first, as the controller reports a switch
    /// before the events of the same update), and advances the counts. Allocates only when
    /// there is a switch to describe.
    pub fn forward_records(
        &self,
        sink: &mut dyn LogSink,
        switches_sent: &mut usize,
        events_sent: &mut usize,
    ) -> std::io::Result<()> {
        for s in self.switches().get(*switches_sent..).unwrap_or(&[]) {
            let text = format!("mode {} -> {} ({})", s.from.name(), s.to.name(), s.reason);
            sink.event(s.t_s, &text)?;
            *switches_sent += 1;
        }
        for e in self.result.events.get(*events_sent..).unwrap_or(&[]) {
            sink.event(e.t_s, &e.text)?;
            *events_sent += 1;
        }
        Ok(())
    }

    /// Asks for `mode` at the next controller update. It replaces the scenario's schedule
    /// there: a scheduled request due at the same update is reported as superseded. A later
    /// call before that update replaces an earlier one.
    pub fn request_mode(&mut self, mode: FlightMode) {
        self.mode_request = Some(mode);
    }

    /// Sticks for the controller updates from the next one on, in place of the scenario's
    /// pilot script; `None` goes back to the script.
    pub fn set_sticks(&mut self, sticks: Option<Sticks>) {
        self.sticks = sticks;
    }

    /// The sticks override set by [`Simulation::set_sticks`], if any.
    pub fn sticks_override(&self) -> Option<Sticks> {
        self.sticks
    }

    /// The inputs of the latest controller update (estimate, sticks, mode request, dt), exactly
    /// as the controller got them; `None` only if the run failed before its first update.
    pub fn controller_inputs(&self) -> Option<&Inputs> {
        self.inputs.as_ref()
    }

    /// Replaces the rotor-speed commands (rad/s) the plant is driven with from the next
    /// [`Simulation::step`] on, until the controller's next update: for processor-in-the-loop
    /// runs, where another controller, fed [`Simulation::controller_inputs`], flies the plant.
    /// The controller's telemetry (and so the log's U, σ and references) stays its own.
    pub fn set_rotor_speed_cmd(&mut self, cmd: [f64; 4]) {
        self.cmd.rotor_speed_cmd = cmd;
    }

    /// True once the run has ended: the last step was reached or the run failed (crash,
    /// divergence, flyaway, [`Simulation::stop`]). The current row is then the run's last.
    pub fn is_finished(&self) -> bool {
        self.k == self.n || self.failed.is_some()
    }

    /// How the run stands: its failure if it failed, else completed.
    pub fn status(&self) -> RunStatus {
        self.failed.clone().unwrap_or(RunStatus::Completed)
    }

    /// Ends the run with `status` (e.g. [`RunStatus::IoError`] from a failed log sink) unless it
    /// has already failed.
    pub fn stop(&mut self, status: RunStatus) {
        self.failed.get_or_insert(status);
    }

    /// One plant step from the current step k to k + 1, the status check on the new state, the
    /// controller update if k + 1 is one, and the row of k + 1. Returns the final status once
    /// the run has ended (then further calls do nothing and return it again), else `None`.
    pub fn step(&mut self) -> Option<RunStatus> {
        self.advance(true)
    }

    /// As [`Simulation::step`], with the plant driven by `rotor_speed_cmd` (rad/s, saturated by
    /// the plant to [ω_min, ω_max]) instead of the controller, which does not run: an external
    /// controller (a Python policy) flies the plant. At the steps where the controller would
    /// update, the sensor model still refreshes [`Simulation::estimate`], so the external
    /// controller sees what the built-in one would; the schedule, the pilot script and mode
    /// requests are not read, and [`Simulation::telemetry`] (so the row's mode, references, U
    /// and σ) stays that of the controller's last update. The run status is checked as for
    /// [`Simulation::step`] (a flyaway is measured against that last reference). Later
    /// [`Simulation::step`] calls hand the plant back to the controller.
    pub fn step_with_rotor_commands(&mut self, rotor_speed_cmd: [f64; 4]) -> Option<RunStatus> {
        if !self.is_finished() {
            self.cmd.rotor_speed_cmd = rotor_speed_cmd;
        }
        self.advance(false)
    }

    /// One plant step (see [`Simulation::step`]); the controller runs at its updates only if
    /// `run_controller`, else only the estimate is refreshed there.
    fn advance(&mut self, run_controller: bool) -> Option<RunStatus> {
        if self.is_finished() {
            return Some(self.status());
        }
        let cmd = self.cmd.rotor_speed_cmd;
        let (mode, pos_ref) = (self.telemetry.mode, self.row.pos_ref);
        if let (true, Some(b)) = (self.battery_sag, self.battery.as_ref()) {
            self.plant
                .set_rotor_speed_limit_fraction(b.voltage_fraction());
        }
        let report = self.plant.step(&cmd, self.dt);
        if let Some(b) = self.battery.as_mut() {
            b.step(
                &self.plant.state().rotor_speed,
                self.scenario.vehicle.torque_coeff,
                self.dt,
            );
        }
        self.wind = report.wind;
        self.k += 1;
        let t_s = self.time();
        if let Some(status) = check_state(
            t_s,
            self.plant.state(),
            &report,
            mode,
            &pos_ref,
            self.scenario,
        ) {
            self.failed = Some(status);
        }
        if run_controller {
            self.update_and_observe();
        } else {
            self.estimate_and_observe();
        }
        self.is_finished().then(|| self.status())
    }

    /// Step `k` is a controller update (every `every`-th step; no division when that is every
    /// step, the usual case).
    #[inline]
    fn update_due(&self, k: u64) -> bool {
        self.every == 1 || k.is_multiple_of(self.every)
    }

    /// The estimate of the current step if a controller update is due (and the run has not
    /// failed), without the controller, then the row of the step, which goes to the metrics.
    fn estimate_and_observe(&mut self) {
        let t = self.time();
        self.updated = false;
        if self.failed.is_none() && self.update_due(self.k) {
            self.sensors
                .estimate(t, self.plant.state(), &mut self.estimate);
        }
        self.observe(t);
    }

    /// The controller update of the current step if it is due (and the run has not failed),
    /// then the row of the step, which goes to the metrics.
    fn update_and_observe(&mut self) {
        let k = self.k;
        let t = self.time();
        self.updated = false;
        if self.failed.is_none() && self.update_due(k) {
            self.update_controller(k, t);
            self.updated = true;
        }
        self.observe(t);
    }

    /// The row of the step at `t` s, from the plant, the telemetry and the estimate as they
    /// stand, which goes to the metrics.
    fn observe(&mut self, t: f64) {
        let inputs = RowInputs {
            estimate: &self.estimate,
            sticks: self.inputs.as_ref().map(|i| i.sticks),
            cmd: &self.cmd,
        };
        fill_row(
            &mut self.row,
            t,
            &self.plant,
            &self.telemetry,
            &self.wind,
            &inputs,
            self.battery.as_ref(),
        );
        if self.sensor_samples {
            self.sensors.write_samples(&mut self.row.sensors);
        }
        self.metrics.observe(&self.row);
    }

    fn update_controller(&mut self, k: u64, t: f64) {
        self.sensors
            .estimate(t, self.plant.state(), &mut self.estimate);
        self.battery_failsafe(t);
        let result = &mut self.result;
        let scheduled = self.schedule.poll(k);
        let request = match (self.mode_request.take(), scheduled) {
            (Some(m), Some((_, superseded))) => Some((m, superseded + 1)),
            (Some(m), None) => Some((m, 0)),
            (None, s) => s,
        };
        if let Some((mode, superseded)) = request {
            if superseded > 0 {
                push(
                    &mut result.events,
                    EventRecord {
                        t_s: t,
                        text: format!(
                            "{superseded} earlier mode request(s) superseded by `{}` at the same update",
                            mode.name()
                        ),
                    },
                    &mut result.records_dropped,
                );
            }
        }
        let sticks = match self.sticks {
            Some(s) => s,
            None => self.script.at(t),
        };
        let inputs = Inputs {
            estimate: self.estimate,
            sticks,
            mode_request: request.map(|r| r.0),
            dt: self.dt_ctrl,
        };
        self.inputs = Some(inputs);
        let cmd = self.controller.update(&inputs);
        self.controller.fill_telemetry(&mut self.telemetry);
        let tel = &self.telemetry;
        for event in cmd.events.iter() {
            let outcome = &mut result.outcome;
            if self.failsafe_mission
                && matches!(event, Event::WaypointReached(_) | Event::MissionComplete)
            {
                // The failsafe's return or landing is not the scenario's mission.
                continue;
            }
            match event {
                Event::WaypointReached(i) => {
                    outcome.items_reached = outcome.items_reached.max(usize::from(i) + 1);
                }
                Event::MissionComplete => {
                    outcome.mission_complete = true;
                    outcome.items_reached = outcome.items_total;
                }
                Event::Disarmed => {
                    outcome.landed = true;
                    if self.stop_when_landed {
                        // The row of this step is the last one.
                        self.n = k;
                    }
                }
                _ => {}
            }
            if let Event::ModeChanged { from, to, reason } = event {
                self.metrics.controller_switch(t, from, to, reason.text());
            } else {
                push(
                    &mut result.events,
                    EventRecord {
                        t_s: t,
                        text: event.to_string(),
                    },
                    &mut result.records_dropped,
                );
            }
        }
        let finite = cmd.rotor_speed_cmd.iter().all(|w| w.is_finite())
            && tel.u_cmd.iter().all(|u| u.is_finite());
        if !finite {
            self.failed = Some(RunStatus::Diverged {
                t_s: t,
                cause: format!(
                    "controller output is not finite (rotor commands {:?}, U {:?})",
                    cmd.rotor_speed_cmd, tel.u_cmd
                ),
            });
        }
        self.cmd = cmd;
    }

    /// The low-battery levels (see [`crate::commander`]): a new level is recorded as an event;
    /// a return or a landing is asked of the controller as a one-item mission (`rtl` or `land`
    /// here) flown in autonomous mode, requested at this update. From then on the controller's
    /// reached items and mission completion belong to that mission, not the scenario's: they
    /// are neither recorded nor counted in the outcome (its landing is).
    fn battery_failsafe(&mut self, t: f64) {
        let Some(b) = self.battery.as_ref() else {
            return;
        };
        let in_flight = self.controller.is_armed() && !self.plant.state().on_ground;
        let Some(w) = self.monitor.update(b.soc(), in_flight) else {
            return;
        };
        let p = self.plant.state().position;
        let item = |kind, target: Vector3<f64>| MissionItem {
            kind,
            target: Vec3::new(target.x as Real, target.y as Real, target.z as Real),
            yaw: YawSetting::Hold,
            acceptance_radius_m: None,
            hold_s: 0.0,
            speed_mps: None,
        };
        let mission = match w.action {
            FailsafeAction::Warn => None,
            FailsafeAction::Return => {
                Some(item(ItemKind::ReturnToLaunch, Vector3::new(0.0, 0.0, p.z)))
            }
            FailsafeAction::Land => Some(item(ItemKind::Land, Vector3::new(p.x, p.y, 0.0))),
        };
        let mut text = w.text();
        if let Some(m) = mission {
            match self.controller.set_mission(&[m]) {
                Ok(()) => {
                    self.mode_request = Some(FlightMode::Autonomous);
                    self.failsafe_mission = true;
                }
                Err(e) => text = format!("{text} refused by the controller: {e:?}"),
            }
        }
        push(
            &mut self.result.events,
            EventRecord { t_s: t, text },
            &mut self.result.records_dropped,
        );
        self.battery_warning = Some(w);
        self.battery_warnings += 1;
    }

    /// The battery pack, if `[battery] enabled`.
    pub fn battery(&self) -> Option<&Battery> {
        self.battery.as_ref()
    }

    /// The latest low-battery warning (see [`crate::commander`]) and the number of warnings so
    /// far (a driver compares it to see a new one).
    pub fn battery_warning(&self) -> (Option<BatteryWarning>, u32) {
        (self.battery_warning, self.battery_warnings)
    }

    /// The run's result: status (completed if it has not failed, also when called before the
    /// end), steps, times, switches, events, metrics. `rows_logged` is 0: the caller logs.
    pub fn finish(self) -> RunResult {
        let k = self.k;
        let dt = self.dt;
        let on_ground = self.plant.state().on_ground;
        let mut result = self.result;
        // "Landed" needs the landing to hold at the end: a re-armed take-off after it does not
        // count.
        result.outcome.landed &= on_ground && !self.controller.is_armed();
        result.outcome.ended_airborne = !on_ground;
        result.status = self.failed.unwrap_or(RunStatus::Completed);
        result.steps = k;
        result.end_time_s = k as f64 * dt;
        result.wall_s = self.wall.elapsed().as_secs_f64();
        result.steps_per_s = if result.wall_s > 0.0 {
            k as f64 / result.wall_s
        } else {
            0.0
        };
        let (metrics, switches, switches_dropped) =
            self.metrics.finish_with_switches(result.steps_per_s);
        result.metrics = metrics;
        result.switches = switches;
        result.records_dropped += switches_dropped + result.metrics.records_dropped;
        result
    }
}
