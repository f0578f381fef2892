//! Autonomous mode (Section III-D): follows the mission with a reference trajectory that is C² in
//! position (position, velocity and acceleration continuous), fed forward to the position and
//! altitude laws through [`AxisRef`]'s velocity and acceleration.
//!
//! How the trajectory is built (see [`crate::trajectory`]):
//! - Between items the vehicle flies rest-to-rest straight [`Line`] legs with smoothstep speed
//!   ramps: cruise speed [`crate::Limits::cruise_speed_mps`] (or the item's `speed_mps`), peak
//!   acceleration [`crate::Limits::accel_max_mps2`], the cruise speed shortened on short legs.
//!   A waypoint leg's speed is also capped so its vertical component stays within the climb and
//!   descent rate limits. Legs join at rest, so the whole reference is C².
//! - Take-off: a vertical leg from the current x/y to the item's z at
//!   [`crate::Limits::takeoff_speed_mps`].
//! - Implied take-off (PX4's, when a mission starts on the ground with a waypoint): a waypoint
//!   begun within [`IMPLIED_TAKEOFF_HEIGHT_M`] of the ground (z = 0, home's height) and above
//!   the vehicle, more than its acceptance radius away horizontally, is flown as a vertical
//!   climb to the waypoint's height over the launch point at the take-off speed, then the leg.
//! - Land: a horizontal leg to the item's x/y at the current altitude (skipped if already within
//!   the acceptance radius), then a descent at [`crate::Limits::land_speed_mps`] (a [`Shaper`]
//!   with the reference kept within [`super::land::LAND_LEASH_M`] of the vehicle) until the
//!   [`LandDetector`] fires; the item's z is the ground height. Return-to-launch: the same, to
//!   home (0, 0) at the current altitude, ground at z = 0.
//! - An item is reached when its leg has ended and the vehicle is within the acceptance radius
//!   (3-D distance); then it holds for `hold_s` and moves on. Each reached item is reported in
//!   [`ModeEvents::reached`], the end of the mission in [`ModeEvents::completed`]. After the last
//!   item (not a landing) the vehicle holds there.
//! - Yaw per item, smooth (a rest-to-rest [`Quintic`] fitted to [`AUTO_YAW_RATE_RADS`] and
//!   [`AUTO_YAW_ACCEL_RADS2`], by the shorter way round), turning while the leg is flown: `Hold`
//!   keeps the heading the item starts with, `FaceTravel` faces the leg's horizontal direction
//!   (held on legs shorter than [`FACE_TRAVEL_MIN_M`] horizontally), `Heading(ψ)` turns to ψ.
//!
//! Entry and re-entry (the paper's stage 5 resumes the inspection after manual flight): the
//! reference starts from [`super::capture::capture_position`] (the previous reference if tracked, else the
//! measured state with the previous thrust's acceleration), a C² [`Stop3`] junction brings
//! it to rest within the acceleration limit, and the current item's leg is re-planned from that
//! rest point straight to the item's target (PX4 also resumes at the current item from where the
//! vehicle is). Progress (the item index) is kept across exits; an interrupted hold restarts.

use super::{
    capture::{capture_position, capture_yaw},
    land::{leash_descent, LandDetector},
    FlightTask, ModeEvents, ModeInput, ModeOutput, Previous, POSITION_SHAPER_TAU_S,
};
use crate::{
    math,
    mission::{ItemKind, MissionItem, YawSetting},
    mode::FlightMode,
    setpoint::{AxisRef, HorizontalSetpoint, Setpoint, VerticalSetpoint},
    trajectory::{Line, Quintic, RefState3, Shaper, Stop3},
    Real, Vec3,
};

/// Yaw rate limit of the automatic heading changes, rad/s. Documented choice: 1 rad/s (57°/s,
/// below the manual 150°/s, so a camera pans smoothly).
pub const AUTO_YAW_RATE_RADS: Real = 1.0;
/// Yaw acceleration limit of the automatic heading changes, rad/s². Documented choice: 2 rad/s².
pub const AUTO_YAW_ACCEL_RADS2: Real = 2.0;
/// Jerk with which an entry junction unwinds the acceleration it starts with, m/s³. Documented
/// choice: 4 m/s³ (1.5 m/s² unwound in 0.4 s, speed overshoot 0.3 m/s).
pub const JUNCTION_JERK_MPS3: Real = 4.0;
/// A waypoint begun below this height above the ground (z = 0) climbs vertically to its
/// height first, m. Documented choice: 1 m, the land detector's "near the ground"
/// ([`super::land::LAND_NEAR_GROUND_M`]): the vehicle is on or just off the ground.
pub const IMPLIED_TAKEOFF_HEIGHT_M: Real = super::land::LAND_NEAR_GROUND_M;
/// `FaceTravel` holds the heading on legs shorter than this horizontally, m (documented choice:
/// the direction of a very short leg is mostly position noise).
pub const FACE_TRAVEL_MIN_M: Real = 1.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// C² stop from the entry state.
    Junction,
    /// Flying `leg`.
    Leg,
    /// Leg ended; waiting to be within the acceptance radius of `target`.
    Accept,
    /// Holding at `target` for the item's hold time.
    Hold,
    /// Landing descent.
    Descend,
    /// Mission done; holding at `target`.
    Complete,
    /// Landed.
    Landed,
}

/// The autonomous mode's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Autonomous {
    index: usize,
    phase: Phase,
    t: Real,
    stop: Stop3,
    leg: Line,
    approach: bool,
    target: Vec3,
    ground_z: Real,
    descent: Shaper,
    land: LandDetector,
    yaw_q: Quintic,
    yaw_t: Real,
    yaw_now: AxisRef,
    ref_now: RefState3,
    complete: bool,
    events: ModeEvents,
    /// The current leg is the vertical climb of an implied take-off; the item's own leg
    /// follows.
    climb_first: bool,
}

impl Default for Autonomous {
    fn default() -> Self {
        Self::new()
    }
}

impl Autonomous {
    /// An autonomous mode at the start of its mission (activate it before use).
    pub const fn new() -> Self {
        let rest = RefState3::ORIGIN;
        Self {
            index: 0,
            phase: Phase::Complete,
            t: 0.0,
            stop: Stop3::AT_ORIGIN,
            leg: Line::at(rest.pos),
            approach: false,
            target: rest.pos,
            ground_z: 0.0,
            descent: Shaper::new(rest),
            land: LandDetector::new(),
            yaw_q: Quintic::at(AxisRef::hold(0.0)),
            yaw_t: 0.0,
            yaw_now: AxisRef::hold(0.0),
            ref_now: rest,
            complete: false,
            events: ModeEvents::NONE,
            climb_first: false,
        }
    }

    /// Restarts the mission from its first item (after a new mission is loaded). If the mode is
    /// active, the caller activates it again.
    pub fn restart(&mut self) {
        self.index = 0;
        self.complete = false;
        self.phase = Phase::Complete;
        self.t = 0.0;
    }

    /// Index of the active item (the last one after completion).
    pub fn mission_index(&self) -> u16 {
        self.index as u16
    }

    /// The mission has been completed.
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// Events of the last update.
    pub fn events(&self) -> ModeEvents {
        self.events
    }

    /// The position reference of the last update.
    pub fn reference(&self) -> RefState3 {
        self.ref_now
    }

    fn radius(item: &MissionItem, input: &ModeInput<'_>) -> Real {
        item.acceptance_radius_m
            .unwrap_or(input.config.limits.acceptance_radius_m)
            .max(1e-3)
    }

    /// Plans item `index` from the rest point `from`.
    fn begin_item(&mut self, input: &ModeInput<'_>, from: Vec3) {
        let Some(item) = input.mission.get(self.index).copied() else {
            self.finish(from);
            return;
        };
        let lim = &input.config.limits;
        let a = lim.accel_max_mps2;
        self.approach = false;
        self.climb_first = false;
        self.t = 0.0;
        let (leg_end, speed) = match item.kind {
            ItemKind::Takeoff => {
                let end = Vec3::new(from.x, from.y, item.target.z);
                let v = item.speed_mps.unwrap_or(if end.z >= from.z {
                    lim.takeoff_speed_mps
                } else {
                    lim.land_speed_mps
                });
                (end, v)
            }
            ItemKind::Waypoint
                if from.z < IMPLIED_TAKEOFF_HEIGHT_M
                    && item.target.z > from.z + Self::radius(&item, input)
                    && math::sqrt(
                        (item.target.x - from.x) * (item.target.x - from.x)
                            + (item.target.y - from.y) * (item.target.y - from.y),
                    ) > Self::radius(&item, input) =>
            {
                self.climb_first = true;
                (
                    Vec3::new(from.x, from.y, item.target.z),
                    lim.takeoff_speed_mps,
                )
            }
            ItemKind::Waypoint => {
                let d = item.target - from;
                let n = d.norm();
                let mut v = item.speed_mps.unwrap_or(lim.cruise_speed_mps);
                if n > 1e-6 {
                    let dz = d.z / n;
                    if dz > 1e-6 {
                        v = v.min(lim.climb_rate_max_mps / dz);
                    } else if dz < -1e-6 {
                        v = v.min(lim.descent_rate_max_mps / -dz);
                    }
                }
                (item.target, v)
            }
            ItemKind::Land | ItemKind::ReturnToLaunch => {
                let (gx, gy, gz) = if item.kind == ItemKind::Land {
                    (item.target.x, item.target.y, item.target.z)
                } else {
                    (0.0, 0.0, 0.0)
                };
                self.ground_z = gz;
                let end = Vec3::new(gx, gy, from.z);
                let dxy = math::sqrt((gx - from.x) * (gx - from.x) + (gy - from.y) * (gy - from.y));
                let ret_alt = lim.rtl_return_alt_m;
                if item.kind == ItemKind::ReturnToLaunch
                    && dxy > Self::radius(&item, input)
                    && from.z < ret_alt - Self::radius(&item, input)
                {
                    // PX4's RTL: climb to the return altitude over where it is, then go home.
                    self.climb_first = true;
                    self.leg = Line::new(
                        from,
                        Vec3::new(from.x, from.y, ret_alt),
                        lim.takeoff_speed_mps,
                        a,
                    );
                    self.target = self.leg.end_point();
                    self.phase = Phase::Leg;
                    self.plan_yaw(YawSetting::Hold, Vec3::zeros());
                    return;
                }
                if dxy <= Self::radius(&item, input) {
                    self.plan_yaw(item.yaw, Vec3::zeros());
                    self.start_descent(from);
                    return;
                }
                self.approach = true;
                (end, item.speed_mps.unwrap_or(lim.cruise_speed_mps))
            }
        };
        self.leg = Line::new(from, leg_end, speed, a);
        self.target = self.leg.end_point();
        self.phase = Phase::Leg;
        let travel = leg_end - from;
        self.plan_yaw(item.yaw, travel);
    }

    fn plan_yaw(&mut self, setting: YawSetting, travel: Vec3) {
        let y0 = AxisRef {
            pos: math::wrap_pi(self.yaw_now.pos),
            ..self.yaw_now
        };
        let hxy = math::sqrt(travel.x * travel.x + travel.y * travel.y);
        let target = match setting {
            YawSetting::Hold => y0.pos,
            YawSetting::FaceTravel if hxy >= FACE_TRAVEL_MIN_M => math::atan2(travel.y, travel.x),
            YawSetting::FaceTravel => y0.pos,
            YawSetting::Heading(h) => h,
        };
        let end = y0.pos + math::wrap_pi(target - y0.pos);
        self.yaw_q = Quintic::fitted(
            y0,
            AxisRef::hold(end),
            AUTO_YAW_RATE_RADS,
            AUTO_YAW_ACCEL_RADS2,
            0.0,
        );
        self.yaw_t = 0.0;
    }

    fn start_descent(&mut self, from: Vec3) {
        self.phase = Phase::Descend;
        self.t = 0.0;
        self.target = from;
        self.descent = Shaper::new(RefState3::rest(from));
        self.land.reset();
    }

    fn finish(&mut self, at: Vec3) {
        if !self.complete {
            self.events.completed = true;
        }
        self.complete = true;
        self.phase = Phase::Complete;
        self.target = at;
        self.t = 0.0;
    }

    fn next_item(&mut self, input: &ModeInput<'_>) {
        let at = self.target;
        if self.index + 1 >= input.mission.len() {
            self.finish(at);
        } else {
            self.index += 1;
            self.begin_item(input, at);
        }
    }

    /// Handles the phase ends at the current time; true if the phase changed (evaluate again).
    fn advance(&mut self, input: &ModeInput<'_>) -> bool {
        match self.phase {
            Phase::Junction => {
                if self.t >= self.stop.duration() {
                    let at = self.stop.end().pos;
                    if self.complete || input.mission.is_empty() {
                        self.complete = true;
                        self.phase = Phase::Complete;
                        self.target = at;
                        self.t = 0.0;
                    } else {
                        self.begin_item(input, at);
                    }
                    return true;
                }
                false
            }
            Phase::Leg => {
                if self.t >= self.leg.duration() {
                    let end = self.leg.end_point();
                    if self.climb_first {
                        // The implied take-off's climb is done: fly the item's leg from here.
                        self.begin_item(input, end);
                    } else if self.approach {
                        self.start_descent(end);
                    } else {
                        self.phase = Phase::Accept;
                        self.target = end;
                        self.t = 0.0;
                    }
                    return true;
                }
                false
            }
            Phase::Accept => {
                if self.events.reached.is_some() {
                    return false;
                }
                let Some(item) = input.mission.get(self.index).copied() else {
                    self.finish(self.target);
                    return true;
                };
                let dist = (input.estimate.position - self.target).norm();
                if dist <= Self::radius(&item, input) {
                    self.events.reached = Some(self.index as u16);
                    if item.hold_s > 0.0 {
                        self.phase = Phase::Hold;
                        self.t = 0.0;
                    } else {
                        self.next_item(input);
                    }
                    return true;
                }
                false
            }
            Phase::Hold => {
                let hold = input.mission.get(self.index).map_or(0.0, |i| i.hold_s);
                if self.t >= hold {
                    self.next_item(input);
                    return true;
                }
                false
            }
            Phase::Descend | Phase::Complete | Phase::Landed => false,
        }
    }

    fn compute_reference(&mut self, input: &ModeInput<'_>) -> RefState3 {
        match self.phase {
            Phase::Junction => self.stop.sample(self.t),
            Phase::Leg => self.leg.sample(self.t),
            Phase::Accept | Phase::Hold | Phase::Complete => RefState3::rest(self.target),
            Phase::Descend => {
                let est = input.estimate;
                let v = input.config.limits.land_speed_mps.max(0.0);
                self.descent.step(
                    Vec3::new(0.0, 0.0, -v),
                    POSITION_SHAPER_TAU_S,
                    input.config.limits.accel_max_mps2,
                    input.dt,
                );
                leash_descent(&mut self.descent, est);
                let z_ref = self.descent.state.pos.z;
                if self.land.update(est, z_ref, Some(self.ground_z), input.dt) {
                    self.phase = Phase::Landed;
                    self.events.reached = Some(self.index as u16);
                    self.events.landed = true;
                    if !self.complete {
                        self.events.completed = true;
                    }
                    self.complete = true;
                }
                self.descent.state
            }
            Phase::Landed => self.descent.state,
        }
    }
}

impl FlightTask for Autonomous {
    const MODE: FlightMode = FlightMode::Autonomous;

    fn activate(&mut self, input: &ModeInput<'_>, previous: Option<&Previous>) {
        let start = capture_position(input, previous);
        self.stop = Stop3::new(
            &start,
            input.config.limits.accel_max_mps2,
            JUNCTION_JERK_MPS3,
        );
        self.ref_now = start;
        self.phase = Phase::Junction;
        self.t = 0.0;
        let y0 = capture_yaw(input, previous);
        self.yaw_now = y0;
        self.yaw_q = Quintic::stop(y0, AUTO_YAW_ACCEL_RADS2);
        self.yaw_t = 0.0;
        self.events = ModeEvents::default();
        if self.index >= input.mission.len() {
            self.index = input.mission.len().saturating_sub(1);
        }
    }

    fn update(&mut self, input: &ModeInput<'_>) -> ModeOutput {
        self.events = ModeEvents::default();
        let dt = input.dt.max(0.0);
        self.t += dt;
        self.yaw_t += dt;
        for _ in 0..4 {
            if !self.advance(input) {
                break;
            }
        }
        let r = self.compute_reference(input);
        self.ref_now = r;
        self.yaw_now = self.yaw_q.sample(self.yaw_t);
        ModeOutput {
            setpoint: Setpoint {
                horizontal: HorizontalSetpoint::Position {
                    x: r.axis(0),
                    y: r.axis(1),
                },
                vertical: VerticalSetpoint::Altitude(r.axis(2)),
                yaw: AxisRef {
                    pos: math::wrap_pi(self.yaw_now.pos),
                    ..self.yaw_now
                },
                landing: matches!(self.phase, Phase::Descend | Phase::Landed),
            },
            events: self.events,
        }
    }
}
