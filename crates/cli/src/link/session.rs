//! `supertwist link`: a scenario's [`Simulation`] flown as a MAVLink 2 vehicle, paced in real
//! time (or faster), so that QGroundControl, pymavlink or MAVSDK can watch and fly it.
//!
//! # One tick
//! Every [`TICK_S`] of simulated time (rounded to whole plant steps), with `t` the simulated
//! time:
//! 1. [`UdpTransport::poll`] feeds the datagrams received since the last tick to the [`Link`];
//! 2. the link's [`Action`]s are applied to the simulation by [`Vehicle::apply`] (mode requests
//!    and sticks are injected into the next controller update, the rest goes to the controller);
//!    refusals are answered with [`Link::complete`] and [`ActionResult::Denied`];
//! 3. the simulation steps to `t + tick`; after every controller update the link gets its
//!    events ([`Link::note_events`]);
//! 4. [`Link::tick`] with the vehicle's [`VehicleSnapshot`], then [`UdpTransport::flush`].
//!
//! # Pacing
//! Tick k is due at the wall-clock instant t₀ + k·tick/speed ([`Ticker`]): absolute deadlines, so
//! that a late tick (a slow step, a scheduling hiccup) is caught up by the following ones and
//! the run never drifts from `speed` × real time. Speed 0 runs as fast as the machine can (no
//! waiting), for tests that need no real-time client.
//!
//! # What the ground station's commands do
//! The controller knows modes, arming and missions; the link's commands map onto them:
//! - SET_MODE / DO_SET_MODE (PX4 modes): MANUAL, ALTCTL, POSCTL and AUTO.MISSION are the
//!   controller's mode requests (it may refuse, with the reason); AUTO.LOITER is GPS fixed at
//!   the current point; AUTO.TAKEOFF, AUTO.RTL and AUTO.LAND are the commands below;
//! - ARM / DISARM: arms, or disarms on the ground (disarming in flight is refused, land first,
//!   unless forced with param2 = 21196);
//! - MISSION_START: reloads the mission (from its first item) and asks for autonomous mode;
//! - NAV_TAKEOFF, NAV_LAND, NAV_RETURN_TO_LAUNCH (armed only): fly a one-item mission (take off
//!   to the altitude and hold there, land where the vehicle is, return home and land) in
//!   autonomous mode. The mission a ground station downloads stays the uploaded one, and
//!   MISSION_START or a switch to autonomous flies it again;
//! - MISSION_SET_CURRENT n: the mission from item n on (reported with its own numbers);
//! - MANUAL_CONTROL: the pilot's sticks, in place of the scenario's script, until none has come
//!   for [`RC_TIMEOUT_S`]: then the sticks are reported invalid (RC lost), and the controller's
//!   failsafe acts;
//! - PARAM_SET: the controller's new configuration.
//!
//! The vehicle starts disarmed when the scenario starts it on the ground (arm it from the ground
//! station); a scenario that starts it in the air starts armed. The scenario's mode schedule
//! and pilot script still apply.

use std::{
    net::SocketAddr,
    time::{Duration, Instant},
};

use anyhow::{bail, Context, Result};
use supertwist_control::{
    Events, FlightMode, ItemKind, MissionItem, ModeReason, Sticks, Vec3, YawSetting,
};
use supertwist_sim::{
    commander::{AutoDisarm, BatteryLevel, FailsafeAction},
    scenario::MAX_STEPS,
    LogRow, LogSink, RunResult, RunStatus, Scenario, Simulation,
};

use super::{
    px4_mode::Px4Mode,
    telemetry::BatterySnapshot,
    transport::{TransportStats, UdpTransport},
    Action, ActionResult, ItemNumbers, Link, LinkConfig, LinkStats, PendingAction, Severity,
    VehicleSnapshot,
};

/// Simulated time between two link ticks, s. Documented choice: 10 ms (100 Hz), four times the
/// fastest telemetry stream (ATTITUDE at 25 Hz) and the rate at which PX4's MAVLink module runs.
pub const TICK_S: f64 = 0.01;

/// Simulated time without MANUAL_CONTROL after which the sticks are reported invalid (RC lost),
/// s. Documented choice: 1 s (PX4's COM_RC_LOSS_T is 0.5 s; a ground station's joystick is
/// sent at 10–50 Hz over a link less steady than a radio).
pub const RC_TIMEOUT_S: f64 = 1.0;

/// Default duration of a link session, s of simulated time: one hour. A scenario's own duration
/// (80 s for the forest fire) is too short for flying from a ground station.
pub const DEFAULT_DURATION_S: f64 = 3600.0;

/// Options of `supertwist link`.
#[derive(Clone, Debug)]
pub struct LinkArgs {
    /// The ground station's address (where telemetry is sent).
    pub gcs: SocketAddr,
    /// Simulated seconds per wall-clock second (1 = real time); 0 = as fast as possible.
    pub speed: f64,
    /// Simulated duration, s (`None`: [`DEFAULT_DURATION_S`]).
    pub duration_s: Option<f64>,
    /// Print mode changes and events on stderr as they happen.
    pub verbose: bool,
}

/// What a link session produced.
#[derive(Debug)]
pub struct LinkOutcome {
    /// The simulation's result (status, steps, switches, events, metrics).
    pub result: RunResult,
    /// The link's counters (received, rejected, queued, dropped).
    pub link: LinkStats,
    /// The transport's counters (datagrams in and out).
    pub transport: TransportStats,
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that started after their deadline (the machine was slower than `speed`).
    pub late_ticks: u64,
    /// Most frames ever waiting to be sent at the end of a tick.
    pub max_frames_waiting: usize,
    /// Most actions ever waiting for the engine after a poll.
    pub max_actions_waiting: usize,
    /// Peak resident memory of the process (VmHWM), KiB, where the system tells it (Linux).
    pub peak_rss_kib: Option<u64>,
    /// Wall-clock time of the session, s.
    pub wall_s: f64,
}

impl LinkOutcome {
    /// One line for the terminal.
    pub fn summary_line(&self, name: &str) -> String {
        let r = &self.result;
        let l = &self.link;
        format!(
            "{name}: {status}; {t:.1} s simulated in {wall:.1} s; link: {dg} datagrams in \
             ({msgs} messages), rejected {rej} (bad CRC {crc}, unknown {unk}, unparsable {unp}, \
             garbage bytes {gb}, not for us {nfu}, ignored {ign}), {out} datagrams out, dropped \
             {fd} frames and {ad} actions; {late} of {ticks} ticks late; peak memory {mem}",
            status = r.status,
            t = r.end_time_s,
            wall = self.wall_s,
            msgs = l.rx.messages,
            dg = self.transport.datagrams_in,
            rej = l.rejected(),
            crc = l.rx.bad_crc,
            unk = l.rx.unknown_messages,
            unp = l.rx.unparsable,
            gb = l.rx.garbage_bytes,
            nfu = l.not_for_us,
            ign = l.ignored,
            out = self.transport.datagrams_out,
            fd = l.frames_dropped,
            ad = l.actions_dropped,
            late = self.late_ticks,
            ticks = self.ticks,
            mem = self
                .peak_rss_kib
                .map_or("unknown".to_string(), |k| format!("{k} KiB")),
        )
    }
}

/// Deadlines of a paced loop: tick k is due at `start + k · period`, computed from k each time
/// (never by adding periods or sleeping a period), so lateness does not accumulate.
#[derive(Clone, Debug)]
pub struct Ticker {
    start: Instant,
    period_s: f64,
    k: u64,
    late: u64,
}

impl Ticker {
    /// A ticker whose tick 0 is `start` and whose ticks are `period_s` apart (s, > 0).
    pub fn new(start: Instant, period_s: f64) -> Self {
        Self {
            start,
            period_s,
            k: 0,
            late: 0,
        }
    }

    /// The wall-clock instant tick `k` is due.
    pub fn deadline(&self, k: u64) -> Instant {
        self.start + Duration::from_secs_f64(k as f64 * self.period_s)
    }

    /// The index of the next tick.
    pub fn next_tick(&self) -> u64 {
        self.k + 1
    }

    /// Ticks that were already due when waited for.
    pub fn late_ticks(&self) -> u64 {
        self.late
    }

    /// Moves to the next tick; returns how long to wait for it from `now` (zero, and counted as
    /// late, if it is already due).
    pub fn advance(&mut self, now: Instant) -> Duration {
        self.k += 1;
        let due = self.deadline(self.k);
        match due.checked_duration_since(now) {
            Some(d) if !d.is_zero() => d,
            _ => {
                self.late += 1;
                Duration::ZERO
            }
        }
    }

    /// Moves to the next tick and sleeps until it is due.
    pub fn wait(&mut self) {
        let d = self.advance(Instant::now());
        if !d.is_zero() {
            std::thread::sleep(d);
        }
    }
}

/// Which mission the controller is flying.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flying {
    /// The uploaded mission from item `offset` on (MISSION_SET_CURRENT): the controller's item
    /// i is the ground station's item `offset + i`.
    Uploaded { offset: u16 },
    /// A one-item mission of a command (take-off, land, return to launch): not reported as
    /// mission progress.
    Command,
}

/// The glue between the link's [`Action`]s and the [`Simulation`]: what the ground station's
/// commands do (see the module documentation), and the [`VehicleSnapshot`] it is told.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The mission as the ground station knows it.
    mission: Vec<MissionItem>,
    /// The ground station's numbers of its items.
    numbers: ItemNumbers,
    flying: Flying,
    /// When the last MANUAL_CONTROL came, s of simulated time.
    sticks_at: Option<f64>,
    rc_lost: bool,
    max_thrust_n: f64,
    home: crate::frames::GeoPoint,
    last_index: u16,
    /// The ground station's last mode request as a PX4 mode (reported in HEARTBEAT).
    task: Option<Px4Mode>,
    /// Auto-disarm on the ground (PX4's commander).
    auto_disarm: AutoDisarm,
    /// Battery warnings already reported.
    battery_warnings_seen: u32,
    /// The failing pre-arm check last reported (a new one is sent as STATUSTEXT).
    prearm_reported: Option<&'static str>,
}

/// Why the vehicle cannot be armed now (PX4's pre-arm checks), `None` when it can.
pub fn prearm_failure(sim: &Simulation) -> Option<&'static str> {
    let est = sim.estimate();
    if !est.position_valid {
        Some("no position fix")
    } else if !est.altitude_valid {
        Some("no altitude estimate")
    } else if sim
        .battery_warning()
        .0
        .is_some_and(|w| w.level >= BatteryLevel::Low)
    {
        Some("battery low")
    } else {
        None
    }
}

impl Vehicle {
    /// The vehicle of a simulation that has just been built: its mission is the scenario's.
    pub fn new(sim: &Simulation) -> Self {
        let scenario = sim.scenario();
        Self {
            mission: sim.controller().mission().to_vec(),
            numbers: ItemNumbers::identity(sim.controller().mission().len()),
            flying: Flying::Uploaded { offset: 0 },
            sticks_at: None,
            rc_lost: false,
            max_thrust_n: 4.0 * scenario.vehicle.max_rotor_force(),
            home: scenario.home(),
            last_index: 0,
            task: None,
            auto_disarm: AutoDisarm::default(),
            battery_warnings_seen: 0,
            prearm_reported: None,
        }
    }

    /// What PX4's commander does beside the controller, once per tick: reports a newly failing
    /// pre-arm check ("Preflight Fail: ..."), new battery warnings (STATUSTEXT) and follows the
    /// engine's low-battery return or landing (named AUTO.RTL or AUTO.LAND), and disarms on the
    /// ground ([`supertwist_sim::commander::DISARM_LAND_S`] after a touchdown,
    /// [`supertwist_sim::commander::DISARM_PREFLIGHT_S`] after arming without
    /// taking off).
    pub fn commander(&mut self, sim: &mut Simulation, link: &mut Link, now_s: f64) {
        let prearm = prearm_failure(sim);
        if prearm != self.prearm_reported {
            self.prearm_reported = prearm;
            if let (Some(why), false) = (prearm, sim.controller().is_armed()) {
                link.statustext(
                    Severity::MAV_SEVERITY_WARNING,
                    &format!("Preflight Fail: {why}"),
                );
            }
        }
        let (warning, count) = sim.battery_warning();
        if count != self.battery_warnings_seen {
            self.battery_warnings_seen = count;
            if let Some(w) = warning {
                let severity = match w.level {
                    BatteryLevel::Ok | BatteryLevel::Low => Severity::MAV_SEVERITY_WARNING,
                    BatteryLevel::Critical => Severity::MAV_SEVERITY_CRITICAL,
                    BatteryLevel::Emergency => Severity::MAV_SEVERITY_EMERGENCY,
                };
                link.statustext(severity, &w.text());
                let task = match w.action {
                    FailsafeAction::Warn => None,
                    FailsafeAction::Return => Some(Px4Mode::AutoRtl),
                    FailsafeAction::Land => Some(Px4Mode::AutoLand),
                };
                if task.is_some() {
                    self.flying = Flying::Command;
                    self.task = task;
                }
            }
        }
        let armed = sim.controller().is_armed();
        let on_ground = sim.plant().state().on_ground;
        if let Some(reason) = self.auto_disarm.update(armed, on_ground, now_s) {
            sim.controller_mut().disarm();
            link.statustext(Severity::MAV_SEVERITY_INFO, &reason.text());
        }
    }

    /// The mission the ground station uploaded (or the scenario's).
    pub fn mission(&self) -> &[MissionItem] {
        &self.mission
    }

    fn load(
        &mut self,
        sim: &mut Simulation,
        items: &[MissionItem],
        flying: Flying,
    ) -> Result<(), String> {
        sim.controller_mut()
            .set_mission(items)
            .map_err(|e| format!("the controller refused the mission: {e:?}"))?;
        self.flying = flying;
        Ok(())
    }

    /// Flies a one-item mission for a command, in autonomous mode.
    fn command_mission(
        &mut self,
        sim: &mut Simulation,
        what: &str,
        item: MissionItem,
    ) -> Option<ActionResult> {
        if !sim.controller().is_armed() {
            return Some(ActionResult::Denied(format!("{what}: disarmed, arm first")));
        }
        if let Err(e) = self.load(sim, &[item], Flying::Command) {
            return Some(ActionResult::Failed(e));
        }
        sim.request_mode(FlightMode::Autonomous);
        None
    }

    /// Applies one action at simulated time `now_s`. Returns the answer when the action is
    /// refused or failed; `None` lets the link acknowledge it as accepted (a mode request is
    /// answered by the link from the controller's events).
    pub fn apply(
        &mut self,
        sim: &mut Simulation,
        now_s: f64,
        action: Action,
    ) -> Option<ActionResult> {
        let task = match &action {
            Action::SetMode(m) => Some(Px4Mode::reported(*m, None)),
            Action::Hold => Some(Px4Mode::AutoLoiter),
            Action::Takeoff { .. } => Some(Px4Mode::AutoTakeoff),
            Action::Land => Some(Px4Mode::AutoLand),
            Action::ReturnToLaunch => Some(Px4Mode::AutoRtl),
            Action::Reposition { .. } => Some(Px4Mode::AutoLoiter),
            Action::MissionStart => Some(Px4Mode::AutoMission),
            _ => None,
        };
        let result = self.apply_action(sim, now_s, action);
        if result.is_none() && task.is_some() {
            self.task = task;
        }
        result
    }

    fn apply_action(
        &mut self,
        sim: &mut Simulation,
        now_s: f64,
        action: Action,
    ) -> Option<ActionResult> {
        let here = sim.plant().state().position;
        let item = |kind, target: [f64; 3]| MissionItem {
            kind,
            target: Vec3::new(target[0], target[1], target[2]),
            yaw: YawSetting::Hold,
            acceptance_radius_m: None,
            hold_s: 0.0,
            speed_mps: None,
        };
        match action {
            Action::Hold => {
                // GPS fixed holds the point where it is entered (already in GPS fixed: the
                // point it holds).
                sim.request_mode(FlightMode::GpsFixed);
                None
            }
            Action::SetMode(m) => {
                if m == FlightMode::Autonomous && self.flying == Flying::Command {
                    // Back to the mission the ground station knows.
                    let mission = self.mission.clone();
                    if let Err(e) = self.load(sim, &mission, Flying::Uploaded { offset: 0 }) {
                        return Some(ActionResult::Failed(e));
                    }
                }
                sim.request_mode(m);
                None
            }
            Action::Arm { force } => {
                if let (false, Some(why)) = (force, prearm_failure(sim)) {
                    return Some(ActionResult::Denied(format!("Preflight Fail: {why}")));
                }
                sim.controller_mut().arm();
                None
            }
            Action::Reposition { target, speed_mps } => {
                let mut wp = item(ItemKind::Waypoint, target);
                wp.speed_mps = speed_mps.map(|v| v as _);
                self.command_mission(sim, "reposition", wp)
            }
            Action::Disarm { force } => {
                if !force && sim.controller().is_armed() && !sim.plant().state().on_ground {
                    return Some(ActionResult::Denied("in flight: land first".into()));
                }
                sim.controller_mut().disarm();
                None
            }
            Action::Takeoff { alt_m } => self.command_mission(
                sim,
                "takeoff",
                item(ItemKind::Takeoff, [here.x, here.y, alt_m]),
            ),
            Action::Land => {
                self.command_mission(sim, "land", item(ItemKind::Land, [here.x, here.y, 0.0]))
            }
            Action::ReturnToLaunch => self.command_mission(
                sim,
                "return to launch",
                item(ItemKind::ReturnToLaunch, [0.0, 0.0, here.z]),
            ),
            Action::MissionStart => {
                if self.mission.is_empty() {
                    return Some(ActionResult::Denied("no mission loaded".into()));
                }
                let mission = self.mission.clone();
                if let Err(e) = self.load(sim, &mission, Flying::Uploaded { offset: 0 }) {
                    return Some(ActionResult::Failed(e));
                }
                sim.request_mode(FlightMode::Autonomous);
                None
            }
            Action::SetMission(items, numbers) => {
                if self.flying == Flying::Command {
                    // Keep flying the command; only check the mission.
                    let mut probe = sim.controller().clone();
                    if let Err(e) = probe.set_mission(&items) {
                        return Some(ActionResult::Denied(format!(
                            "the controller refused the mission: {e:?}"
                        )));
                    }
                } else if let Err(e) = self.load(sim, &items, Flying::Uploaded { offset: 0 }) {
                    return Some(ActionResult::Denied(e));
                }
                self.mission = items;
                self.numbers = numbers;
                None
            }
            Action::SetCurrent(seq) => {
                // The first flown item at or after the ground station's item `seq`.
                let Some(i) = self.numbers.seq.iter().position(|s| *s >= seq) else {
                    return Some(ActionResult::Denied(format!(
                        "item {seq} does not exist or is not followed by a navigation item ({} \
                         items flown)",
                        self.mission.len()
                    )));
                };
                let rest = self.mission[i..].to_vec();
                let offset = i as u16;
                if let Err(e) = self.load(sim, &rest, Flying::Uploaded { offset }) {
                    return Some(ActionResult::Failed(e));
                }
                None
            }
            Action::ClearMission => {
                self.mission.clear();
                self.numbers = ItemNumbers::default();
                if let Err(e) = self.load(sim, &[], Flying::Uploaded { offset: 0 }) {
                    return Some(ActionResult::Failed(e));
                }
                None
            }
            Action::Sticks(s) => {
                sim.set_sticks(Some(s));
                self.sticks_at = Some(now_s);
                self.rc_lost = false;
                None
            }
            Action::SetParam { config, .. } => match sim.controller_mut().set_config(*config) {
                Ok(()) => None,
                Err(e) => Some(ActionResult::Failed(e.to_string())),
            },
        }
    }

    /// Reports the sticks invalid (RC lost) once no MANUAL_CONTROL has come for
    /// [`RC_TIMEOUT_S`] after the ground station started sending it.
    pub fn rc_watchdog(&mut self, sim: &mut Simulation, now_s: f64) {
        if let Some(at) = self.sticks_at {
            if !self.rc_lost && now_s - at > RC_TIMEOUT_S {
                self.rc_lost = true;
                sim.set_sticks(Some(Sticks {
                    valid: false,
                    ..Sticks::default()
                }));
            }
        }
    }

    /// The controller's events as the ground station numbers its mission: reached items of the
    /// uploaded mission shifted by the current offset; a command's one-item mission reports no
    /// mission progress.
    pub fn events_for_link(&self, ev: &Events) -> Events {
        let mut e = *ev;
        match self.flying {
            Flying::Uploaded { offset } => {
                e.waypoint_reached = ev.waypoint_reached.map(|i| {
                    let k = i.saturating_add(offset) as usize;
                    self.numbers.reached_seq.get(k).copied().unwrap_or(k as u16)
                });
            }
            Flying::Command => {
                e.waypoint_reached = None;
                e.mission_complete = false;
            }
        }
        e
    }

    /// What the link reports of the simulation now.
    pub fn snapshot(&mut self, sim: &Simulation) -> VehicleSnapshot {
        let row: &LogRow = sim.row();
        let tel = sim.telemetry();
        let est = sim.estimate();
        let (index, complete) = match self.flying {
            Flying::Uploaded { offset } => {
                let k = tel.mission_index.saturating_add(offset) as usize;
                let seq = match self.numbers.seq.get(k) {
                    Some(s) => *s,
                    None => self.numbers.reached_seq.last().map_or(k as u16, |s| s + 1),
                };
                (seq, tel.mission_complete)
            }
            Flying::Command => (self.last_index, false),
        };
        self.last_index = index;
        let failsafe = matches!(
            tel.mode_reason,
            ModeReason::RcLost | ModeReason::NoPositionFix | ModeReason::NoAltitudeEstimate
        );
        VehicleSnapshot {
            time_s: sim.time(),
            position_enu: row.pos,
            velocity_enu: row.vel,
            euler: row.euler,
            euler_rate: row.euler_rate,
            mode: tel.mode,
            intended_mode: tel.intended_mode,
            armed: sim.controller().is_armed(),
            landed: sim.plant().state().on_ground,
            failsafe,
            position_valid: est.position_valid,
            altitude_valid: est.altitude_valid,
            throttle: if self.max_thrust_n > 0.0 {
                (row.u[0] / self.max_thrust_n).clamp(0.0, 1.0)
            } else {
                0.0
            },
            mission_index: index,
            mission_complete: complete,
            home: self.home,
            battery: sim.battery().map(|b| BatterySnapshot {
                voltage_v: b.voltage_v(),
                current_a: b.current_a(),
                remaining: b.soc(),
                consumed_ah: b.consumed_ah(),
                cells: b.params().cells,
                warning: sim.battery_warning().0.map_or(0, |w| w.level as u8),
            }),
            prearm_failure: prearm_failure(sim),
            task: match (self.task, self.flying) {
                // A finished take-off holds there, as PX4's AUTO.LOITER after AUTO.TAKEOFF.
                (Some(Px4Mode::AutoTakeoff), Flying::Command) if tel.mission_complete => {
                    Some(Px4Mode::AutoLoiter)
                }
                (t, _) => t,
            },
        }
    }
}

/// Prints the run's records on stderr (`--verbose`).
struct Printer;

impl LogSink for Printer {
    fn record(&mut self, _row: &LogRow) -> std::io::Result<()> {
        Ok(())
    }

    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        eprintln!("t = {t_s:8.2} s: {text}");
        Ok(())
    }
}

/// The peak resident memory of this process, KiB (Linux `/proc/self/status` VmHWM).
pub fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The scenario of a session: `scenario` with the session's duration.
pub fn session_scenario(scenario: &Scenario, duration_s: Option<f64>) -> Result<Scenario> {
    let mut s = scenario.clone();
    let d = duration_s.unwrap_or(DEFAULT_DURATION_S);
    let max = MAX_STEPS as f64 * s.sim.dt_s;
    if !(d.is_finite() && d > 0.0 && d <= max) {
        bail!(
            "--duration {d}: expected a positive number of seconds, at most {max} s \
             ({MAX_STEPS} steps of dt = {} s)",
            s.sim.dt_s
        );
    }
    s.sim.duration_s = d;
    Ok(s)
}

/// Runs a link session until the simulated duration ends or the flight fails. Errors only for
/// an invalid scenario or home, and socket failures.
pub fn run_link(scenario: &Scenario, args: &LinkArgs) -> Result<LinkOutcome> {
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        bail!(
            "--speed {}: expected a number ≥ 0 (1 = real time, 0 = as fast as possible)",
            args.speed
        );
    }
    let wall = Instant::now();
    let scenario = session_scenario(scenario, args.duration_s)?;
    let mut sim = Simulation::new(&scenario).map_err(|s| match s {
        RunStatus::Invalid { cause, .. } => anyhow::anyhow!("invalid scenario: {cause}"),
        other => anyhow::anyhow!("the simulation did not start: {other}"),
    })?;
    let starts_landed = scenario.sim.initial_position_m[2] <= 0.0;
    if starts_landed {
        sim.controller_mut().disarm();
    }
    let mut vehicle = Vehicle::new(&sim);
    let mut link = Link::new(
        LinkConfig {
            home: scenario.home(),
            ..LinkConfig::default()
        },
        *sim.controller().config(),
    )
    .map_err(|e| anyhow::anyhow!("home of the scenario: {e}"))?;
    link.set_mission_items(vehicle.mission());
    let mut transport = UdpTransport::new(args.gcs)
        .with_context(|| format!("cannot open a UDP socket toward {}", args.gcs))?;
    if let Ok(a) = transport.local_addr() {
        eprintln!(
            "supertwist link: vehicle 1/1 ({}) on udp port {}, sending to {}, speed {}, {} s \
             simulated{}",
            scenario.name,
            a.port(),
            args.gcs,
            if args.speed == 0.0 {
                "as fast as possible".to_string()
            } else {
                format!("{}x", args.speed)
            },
            scenario.duration_s(),
            if starts_landed {
                "; disarmed on the ground"
            } else {
                ""
            }
        );
    }

    let dt = scenario.sim.dt_s;
    let steps_per_tick = ((TICK_S / dt).round() as u64).max(1);
    let tick_s = steps_per_tick as f64 * dt;
    let mut ticker = (args.speed > 0.0).then(|| Ticker::new(Instant::now(), tick_s / args.speed));
    let mut printer = Printer;
    let (mut switches_sent, mut events_sent) = (0, 0);
    let mut outcome_counts = (0u64, 0usize, 0usize);
    // The first controller update ran when the simulation was built.
    link.note_events(
        sim.time(),
        &vehicle.events_for_link(&sim.last_command().events),
    );
    loop {
        let now = sim.time();
        transport
            .poll(now, &mut link)
            .context("reading the UDP socket")?;
        outcome_counts.2 = outcome_counts.2.max(link.actions_waiting());
        while let Some(PendingAction { token, action }) = link.next_action() {
            if let Some(result) = vehicle.apply(&mut sim, now, action) {
                link.complete(token, result);
            }
        }
        vehicle.rc_watchdog(&mut sim, now);
        vehicle.commander(&mut sim, &mut link, now);
        for _ in 0..steps_per_tick {
            let end = sim.step();
            if sim.controller_updated() {
                link.note_events(
                    sim.time(),
                    &vehicle.events_for_link(&sim.last_command().events),
                );
            }
            if end.is_some() {
                break;
            }
        }
        if args.verbose {
            let _ = sim.forward_records(&mut printer, &mut switches_sent, &mut events_sent);
        }
        link.tick(&vehicle.snapshot(&sim));
        outcome_counts.1 = outcome_counts.1.max(link.frames_waiting());
        transport.flush(&mut link);
        outcome_counts.0 += 1;
        if sim.is_finished() {
            break;
        }
        if let Some(t) = ticker.as_mut() {
            t.wait();
        }
    }
    let result = sim.finish();
    Ok(LinkOutcome {
        result,
        link: *link.stats(),
        transport: transport.stats(),
        ticks: outcome_counts.0,
        late_ticks: ticker.map_or(0, |t| t.late_ticks()),
        max_frames_waiting: outcome_counts.1,
        max_actions_waiting: outcome_counts.2,
        peak_rss_kib: peak_rss_kib(),
        wall_s: wall.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadlines_are_absolute_and_a_late_tick_does_not_shift_the_next() {
        let t0 = Instant::now();
        let mut t = Ticker::new(t0, 0.01);
        // On time: wait the rest of the period.
        let d = t.advance(t0 + Duration::from_millis(3));
        assert_eq!(d, Duration::from_millis(7));
        // 25 ms late for tick 2 (due at 20 ms): no wait, counted late.
        assert_eq!(t.advance(t0 + Duration::from_millis(45)), Duration::ZERO);
        assert_eq!(t.late_ticks(), 1);
        // Ticks 3 and 4 are still due at 30 and 40 ms (run at once), tick 5 at 50 ms: lateness
        // is caught up, not carried.
        assert_eq!(t.advance(t0 + Duration::from_millis(46)), Duration::ZERO);
        assert_eq!(t.advance(t0 + Duration::from_millis(47)), Duration::ZERO);
        assert_eq!(
            t.advance(t0 + Duration::from_millis(48)),
            Duration::from_millis(2)
        );
        assert_eq!(t.late_ticks(), 3);
        assert_eq!(t.deadline(5) - t0, Duration::from_millis(50));
    }

    #[test]
    fn a_million_ticks_do_not_drift() {
        let t0 = Instant::now();
        let t = Ticker::new(t0, 1e-3 / 3.0);
        let k = 3_000_000;
        let err = (t.deadline(k) - t0).as_secs_f64() - 1000.0;
        assert!(err.abs() < 1e-6, "{err} s after {k} ticks");
    }

    fn sim_of(text: &str) -> Scenario {
        Scenario::from_toml_str(text, "link.toml").unwrap()
    }

    #[test]
    fn commands_map_onto_the_controller() {
        let s = sim_of("[sim]\ninitial_position_m = [0.0, 0.0, 0.0]\n");
        let mut sim = Simulation::new(&s).unwrap();
        sim.controller_mut().disarm();
        let mut v = Vehicle::new(&sim);
        // Take-off while disarmed is refused with the reason.
        match v.apply(&mut sim, 0.0, Action::Takeoff { alt_m: 3.0 }) {
            Some(ActionResult::Denied(r)) => assert!(r.contains("arm first"), "{r}"),
            other => panic!("{other:?}"),
        }
        // MISSION_START without a mission is refused.
        assert!(matches!(
            v.apply(&mut sim, 0.0, Action::MissionStart),
            Some(ActionResult::Denied(_))
        ));
        assert_eq!(v.apply(&mut sim, 0.0, Action::Arm { force: false }), None);
        assert!(sim.controller().is_armed());
        // Take-off flies a one-item mission in autonomous mode and hides it from the ground
        // station's mission.
        assert_eq!(v.apply(&mut sim, 0.0, Action::Takeoff { alt_m: 3.0 }), None);
        assert_eq!(sim.controller().mission().len(), 1);
        assert!(v.mission().is_empty());
        for _ in 0..6000 {
            sim.step();
        }
        assert_eq!(sim.controller().mode(), FlightMode::Autonomous);
        let z = sim.plant().state().position.z;
        assert!((z - 3.0).abs() < 0.3, "took off to {z} m");
        // Disarming in flight is refused.
        assert!(matches!(
            v.apply(&mut sim, 6.0, Action::Disarm { force: false }),
            Some(ActionResult::Denied(_))
        ));
        let e = Events {
            waypoint_reached: Some(0),
            mission_complete: true,
            ..Events::default()
        };
        let shown = v.events_for_link(&e);
        assert_eq!(
            (shown.waypoint_reached, shown.mission_complete),
            (None, false)
        );
    }

    #[test]
    fn a_failed_pre_arm_check_refuses_arming_unless_forced_and_reposition_flies_and_holds() {
        let s =
            sim_of("[sim]\ninitial_position_m = [0.0, 0.0, 0.0]\n[battery]\ninitial_soc = 0.1\n");
        let mut sim = Simulation::new(&s).unwrap();
        sim.controller_mut().disarm();
        let mut v = Vehicle::new(&sim);
        assert_eq!(prearm_failure(&sim), Some("battery low"));
        assert_eq!(v.snapshot(&sim).prearm_failure, Some("battery low"));
        match v.apply(&mut sim, 0.0, Action::Arm { force: false }) {
            Some(ActionResult::Denied(r)) => assert_eq!(r, "Preflight Fail: battery low"),
            other => panic!("{other:?}"),
        }
        assert!(!sim.controller().is_armed());
        // A reposition needs the vehicle armed.
        let goto = Action::Reposition {
            target: [6.0, 8.0, 4.0],
            speed_mps: Some(2.0),
        };
        assert!(matches!(
            v.apply(&mut sim, 0.0, goto.clone()),
            Some(ActionResult::Denied(_))
        ));
        assert_eq!(v.apply(&mut sim, 0.0, Action::Arm { force: true }), None);
        assert!(sim.controller().is_armed());
        assert_eq!(v.apply(&mut sim, 0.0, goto), None);
        for _ in 0..20_000 {
            sim.step();
        }
        let p = sim.plant().state().position;
        assert!(
            ((p.x - 6.0).powi(2) + (p.y - 8.0).powi(2) + (p.z - 4.0).powi(2)).sqrt() < 0.3,
            "holds at {p:?}"
        );
        let snap = v.snapshot(&sim);
        assert_eq!(
            Px4Mode::reported(snap.mode, snap.task),
            Px4Mode::AutoLoiter,
            "a reposition is reported as AUTO.LOITER"
        );
        let b = snap.battery.expect("a battery");
        assert!(b.remaining < 0.1 && b.current_a > 5.0, "{b:?}");
        assert_eq!(b.warning, 1, "low");
    }

    #[test]
    fn set_current_numbers_reached_items_as_the_ground_station_does() {
        let s = sim_of(
            "[sim]\ninitial_position_m = [0.0, 0.0, 2.0]\n\
             [[mission.items]]\nx = 1.0\ny = 0.0\nz = 2.0\n\
             [[mission.items]]\nx = 2.0\ny = 0.0\nz = 2.0\n\
             [[mission.items]]\nx = 3.0\ny = 0.0\nz = 2.0\n",
        );
        let mut sim = Simulation::new(&s).unwrap();
        let mut v = Vehicle::new(&sim);
        assert_eq!(v.mission().len(), 3);
        assert_eq!(v.apply(&mut sim, 0.0, Action::SetCurrent(2)), None);
        assert_eq!(sim.controller().mission().len(), 1);
        let e = Events {
            waypoint_reached: Some(0),
            ..Events::default()
        };
        assert_eq!(v.events_for_link(&e).waypoint_reached, Some(2));
        assert!(matches!(
            v.apply(&mut sim, 0.0, Action::SetCurrent(3)),
            Some(ActionResult::Denied(_))
        ));
    }

    #[test]
    fn sticks_time_out_into_rc_loss() {
        let s = sim_of("");
        let mut sim = Simulation::new(&s).unwrap();
        let mut v = Vehicle::new(&sim);
        let sticks = Sticks {
            roll: 0.3,
            ..Sticks::default()
        };
        v.apply(&mut sim, 1.0, Action::Sticks(sticks));
        assert_eq!(sim.sticks_override(), Some(sticks));
        v.rc_watchdog(&mut sim, 1.0 + RC_TIMEOUT_S * 0.9);
        assert_eq!(sim.sticks_override(), Some(sticks));
        v.rc_watchdog(&mut sim, 1.0 + RC_TIMEOUT_S * 1.1);
        assert!(!sim.sticks_override().unwrap().valid);
    }

    #[test]
    fn session_duration_is_bounded() {
        let s = Scenario::default();
        assert_eq!(
            session_scenario(&s, None).unwrap().duration_s(),
            DEFAULT_DURATION_S
        );
        assert!(session_scenario(&s, Some(0.0)).is_err());
        assert!(session_scenario(&s, Some(f64::NAN)).is_err());
        assert!(session_scenario(&s, Some(1e9)).is_err());
    }
}
