//! MAVLink mission items: the raw item (command, frame, params 1–7), the command and frame
//! numbers accepted, and the one translation between a raw item and the controller's
//! [`MissionItem`], used by the mission files and by the MAVLink mission protocol.

use std::fmt;

use supertwist_control::{ItemKind, MissionItem, Real, Vec3, YawSetting, MAX_MISSION_ITEMS};

use crate::frames::{self, GeoPoint, LocalFrame};

/// Largest horizontal distance of a target from home, m. Documented choice: 50 km, far beyond
/// the range of a 1.3 kg quadrotor, close enough to catch a mission planned for another place.
pub const MAX_DISTANCE_FROM_HOME_M: f64 = 50_000.0;
/// Lowest target altitude relative to home, m (a documented choice: −1 km, valleys allowed).
pub const MIN_LOCAL_Z_M: f64 = -1_000.0;
/// Highest target altitude relative to home, m (a documented choice: 10 km).
pub const MAX_LOCAL_Z_M: f64 = 10_000.0;
/// Largest hold time of a waypoint, s (one hour).
pub const MAX_HOLD_S: f64 = 3_600.0;
/// Largest acceptance radius, m.
pub const MAX_ACCEPTANCE_RADIUS_M: f64 = 1_000.0;

/// `MAV_CMD_NAV_WAYPOINT`.
pub const CMD_WAYPOINT: u16 = 16;
/// `MAV_CMD_NAV_RETURN_TO_LAUNCH`.
pub const CMD_RTL: u16 = 20;
/// `MAV_CMD_NAV_LAND`.
pub const CMD_LAND: u16 = 21;
/// `MAV_CMD_NAV_TAKEOFF`.
pub const CMD_TAKEOFF: u16 = 22;

/// `MAV_CMD_NAV_LOITER_TIME`: hold at a point for param1 s.
pub const CMD_LOITER_TIME: u16 = 19;
/// `MAV_CMD_NAV_DELAY`: hold where the previous item ends for param1 s.
pub const CMD_DELAY: u16 = 93;
/// `MAV_CMD_CONDITION_YAW`: the heading of the next navigation item.
pub const CMD_CONDITION_YAW: u16 = 115;
/// `MAV_CMD_DO_JUMP`: go back to item param1, param2 times.
pub const CMD_DO_JUMP: u16 = 177;
/// `MAV_CMD_DO_CHANGE_SPEED`: the cruise speed (param2, m/s) from this item on.
pub const CMD_CHANGE_SPEED: u16 = 178;

/// Camera and gimbal commands accepted in a mission and logged (supertwist carries no
/// payload): their numbers and names.
pub const PAYLOAD_COMMANDS: &[(u16, &str)] = &[
    (195, "DO_SET_ROI_LOCATION"),
    (197, "DO_SET_ROI_NONE"),
    (202, "DO_DIGICAM_CONFIGURE"),
    (203, "DO_DIGICAM_CONTROL"),
    (204, "DO_MOUNT_CONFIGURE"),
    (205, "DO_MOUNT_CONTROL"),
    (206, "DO_SET_CAM_TRIGG_DIST"),
    (214, "DO_SET_CAM_TRIGG_INTERVAL"),
    (530, "SET_CAMERA_MODE"),
    (531, "SET_CAMERA_ZOOM"),
    (532, "SET_CAMERA_FOCUS"),
    (1000, "DO_GIMBAL_MANAGER_PITCHYAW"),
    (1001, "DO_GIMBAL_MANAGER_CONFIGURE"),
    (2000, "IMAGE_START_CAPTURE"),
    (2001, "IMAGE_STOP_CAPTURE"),
    (2500, "VIDEO_START_CAPTURE"),
    (2501, "VIDEO_STOP_CAPTURE"),
];

/// The commands a mission may hold, for messages.
pub const SUPPORTED_COMMANDS: &str = "16 NAV_WAYPOINT, 19 NAV_LOITER_TIME, 20 \
    NAV_RETURN_TO_LAUNCH, 21 NAV_LAND, 22 NAV_TAKEOFF, 93 NAV_DELAY, 115 CONDITION_YAW, 177 \
    DO_JUMP, 178 DO_CHANGE_SPEED, and the camera and gimbal commands 195, 197, 202-206, 214, \
    530-532, 1000, 1001, 2000, 2001, 2500, 2501 (logged)";

/// Highest speed DO_CHANGE_SPEED may set, m/s. Documented choice: 20 m/s, beyond what the
/// controller's default limits fly, so the controller's own check names the limit in force.
pub const MAX_CHANGE_SPEED_MPS: f64 = 20.0;

/// `MAV_FRAME_GLOBAL` (AMSL altitude, degrees).
pub const FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_LOCAL_NED`.
pub const FRAME_LOCAL_NED: u8 = 1;
/// `MAV_FRAME_MISSION` (no coordinates).
pub const FRAME_MISSION: u8 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`.
pub const FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// `MAV_FRAME_LOCAL_ENU`.
pub const FRAME_LOCAL_ENU: u8 = 4;
/// `MAV_FRAME_GLOBAL_INT`.
pub const FRAME_GLOBAL_INT: u8 = 5;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT`.
pub const FRAME_GLOBAL_RELATIVE_ALT_INT: u8 = 6;
/// `MAV_FRAME_GLOBAL_TERRAIN_ALT`.
pub const FRAME_GLOBAL_TERRAIN_ALT: u8 = 10;
/// `MAV_FRAME_GLOBAL_TERRAIN_ALT_INT`.
pub const FRAME_GLOBAL_TERRAIN_ALT_INT: u8 = 11;

/// A mission item as MAVLink carries it, with coordinates already in degrees (global frames) or
/// metres (local frames), whatever the wire encoding was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawItem {
    /// MAV_CMD number.
    pub command: u16,
    /// MAV_FRAME number.
    pub frame: u8,
    /// param1..param4 (NaN = unset).
    pub params: [f64; 4],
    /// param5: latitude (deg) in global frames, metres (north for LOCAL_NED, east for
    /// LOCAL_ENU) in local frames.
    pub x: f64,
    /// param6: longitude (deg) or metres (east for LOCAL_NED, north for LOCAL_ENU).
    pub y: f64,
    /// param7: altitude (m): AMSL, above home, or down (LOCAL_NED) / up (LOCAL_ENU).
    pub z: f64,
}

/// What kind of problem an item has (so the MAVLink layer can pick its MAV_MISSION_RESULT).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemKind {
    /// The command is not one of the four supported.
    UnsupportedCommand,
    /// The frame is not supported (terrain, or unknown).
    UnsupportedFrame,
    /// Param n (1..=7) is out of range.
    InvalidParam(u8),
}

/// Why one mission item cannot be used: the field, its value and what was expected.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemProblem {
    /// Category of the problem.
    pub kind: ProblemKind,
    /// Field name as the file calls it (`command`, `frame`, `param1`, `latitude`, ...).
    pub field: &'static str,
    /// The offending value, printed.
    pub value: String,
    /// What was expected.
    pub expected: String,
}

impl fmt::Display for ItemProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "field `{}`: got {}, expected {}",
            self.field, self.value, self.expected
        )
    }
}

fn problem(
    kind: ProblemKind,
    field: &'static str,
    value: impl fmt::Display,
    expected: impl Into<String>,
) -> ItemProblem {
    ItemProblem {
        kind,
        field,
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// Name of a supported command, for messages.
pub fn command_name(command: u16) -> &'static str {
    match command {
        CMD_WAYPOINT => "NAV_WAYPOINT",
        CMD_TAKEOFF => "NAV_TAKEOFF",
        CMD_LAND => "NAV_LAND",
        CMD_RTL => "NAV_RETURN_TO_LAUNCH",
        CMD_LOITER_TIME => "NAV_LOITER_TIME",
        CMD_DELAY => "NAV_DELAY",
        CMD_CONDITION_YAW => "CONDITION_YAW",
        CMD_DO_JUMP => "DO_JUMP",
        CMD_CHANGE_SPEED => "DO_CHANGE_SPEED",
        c => match PAYLOAD_COMMANDS.iter().find(|(n, _)| *n == c) {
            Some((_, name)) => name,
            None => mavlink_command_name(c),
        },
    }
}

/// Names of common commands that are refused, so that the refusal says what was sent.
fn mavlink_command_name(c: u16) -> &'static str {
    match c {
        17 => "NAV_LOITER_UNLIM",
        18 => "NAV_LOITER_TURNS",
        31 => "NAV_LOITER_TO_ALT",
        80 => "NAV_ROI",
        82 => "NAV_SPLINE_WAYPOINT",
        84 => "NAV_VTOL_TAKEOFF",
        85 => "NAV_VTOL_LAND",
        112 => "CONDITION_DELAY",
        113 => "CONDITION_CHANGE_ALT",
        114 => "CONDITION_DISTANCE",
        176 => "DO_SET_MODE",
        179 => "DO_SET_HOME",
        181 => "DO_SET_RELAY",
        183 => "DO_SET_SERVO",
        189 => "DO_LAND_START",
        _ => "unknown command",
    }
}

/// How an item's coordinates are to be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Coords {
    Amsl,
    Relative,
    LocalNed,
    LocalEnu,
    None,
}

fn coords_of(frame: u8, command: u16) -> Result<Coords, ItemProblem> {
    match frame {
        FRAME_GLOBAL | FRAME_GLOBAL_INT => Ok(Coords::Amsl),
        FRAME_GLOBAL_RELATIVE_ALT | FRAME_GLOBAL_RELATIVE_ALT_INT => Ok(Coords::Relative),
        FRAME_LOCAL_NED => Ok(Coords::LocalNed),
        FRAME_LOCAL_ENU => Ok(Coords::LocalEnu),
        FRAME_MISSION if command == CMD_RTL => Ok(Coords::None),
        FRAME_GLOBAL_TERRAIN_ALT | FRAME_GLOBAL_TERRAIN_ALT_INT => Err(problem(
            ProblemKind::UnsupportedFrame,
            "frame",
            format!("{frame} (terrain-relative altitude)"),
            "0/5 (AMSL), 3/6 (relative to home), 1 (local NED) or 4 (local ENU): terrain \
             altitude is refused because supertwist has no terrain model",
        )),
        _ => Err(problem(
            ProblemKind::UnsupportedFrame,
            "frame",
            frame,
            "0/5 (AMSL), 3/6 (relative to home), 1 (local NED), 4 (local ENU), or 2 for RTL",
        )),
    }
}

/// A hold (loiter) time from param1, s: NaN is 0; otherwise within 0..[`MAX_HOLD_S`]. `what`
/// names it in the error ("a hold time").
fn hold_of(p1: f64, what: &str) -> Result<f64, ItemProblem> {
    let hold = if p1.is_nan() { 0.0 } else { p1 };
    if !(0.0..=MAX_HOLD_S).contains(&hold) {
        return Err(problem(
            ProblemKind::InvalidParam(1),
            "param1",
            p1,
            format!("{what} in seconds within 0..{MAX_HOLD_S}"),
        ));
    }
    Ok(hold)
}

fn yaw_of(p4: f64, default: YawSetting) -> Result<YawSetting, ItemProblem> {
    if p4.is_nan() {
        return Ok(default);
    }
    if !p4.is_finite() || p4.abs() > 360.0 {
        return Err(problem(
            ProblemKind::InvalidParam(4),
            "param4",
            p4,
            "a yaw in degrees within -360..360 (NED: 0 north, clockwise), or NaN/null for the default",
        ));
    }
    Ok(YawSetting::Heading(
        frames::yaw_ned_to_enu(p4.to_radians()) as Real
    ))
}

/// Converts one MAVLink mission item into a [`MissionItem`] about `home`. `prev_xy` is the
/// horizontal target of the previous item (home's (0, 0) for the first), used by take-off and
/// land items without coordinates.
pub fn item_from_raw(
    raw: &RawItem,
    home: &LocalFrame,
    prev_xy: [f64; 2],
) -> Result<MissionItem, ItemProblem> {
    let kind = match raw.command {
        CMD_WAYPOINT => ItemKind::Waypoint,
        CMD_TAKEOFF => ItemKind::Takeoff,
        CMD_LAND => ItemKind::Land,
        CMD_RTL => ItemKind::ReturnToLaunch,
        CMD_LOITER_TIME => ItemKind::Waypoint,
        c => {
            return Err(problem(
                ProblemKind::UnsupportedCommand,
                "command",
                format!("{c} ({})", command_name(c)),
                format!("one of {SUPPORTED_COMMANDS}"),
            ))
        }
    };
    let coords = coords_of(raw.frame, raw.command)?;
    let mut item = MissionItem {
        kind,
        target: Vec3::zeros(),
        yaw: YawSetting::Hold,
        acceptance_radius_m: None,
        hold_s: 0.0,
        speed_mps: None,
    };
    if kind == ItemKind::ReturnToLaunch {
        // RTL has no parameters; its target is home.
        return Ok(item);
    }
    let p = raw.params;
    if raw.command == CMD_LOITER_TIME {
        item.hold_s = hold_of(p[0], "a loiter time")? as Real;
        item.yaw = yaw_of(p[3], YawSetting::FaceTravel)?;
    } else if kind == ItemKind::Waypoint {
        item.hold_s = hold_of(p[0], "a hold time")? as Real;
        let r = if p[1].is_nan() { 0.0 } else { p[1] };
        if !(0.0..=MAX_ACCEPTANCE_RADIUS_M).contains(&r) {
            return Err(problem(
                ProblemKind::InvalidParam(2),
                "param2",
                p[1],
                format!("an acceptance radius in metres within 0..{MAX_ACCEPTANCE_RADIUS_M} (0 = default)"),
            ));
        }
        item.acceptance_radius_m = if r > 0.0 { Some(r as Real) } else { None };
        item.yaw = yaw_of(p[3], YawSetting::FaceTravel)?;
    } else {
        item.yaw = yaw_of(p[3], YawSetting::Hold)?;
    }

    // Coordinates may be unset (NaN, or 0,0 in a global frame) for take-off and land, and 0,0
    // in a global frame for a waypoint (as ArduPilot reads it): the vehicle's position then
    // (where the previous item ends). A waypoint without a latitude stays an error.
    let optional_xy = match kind {
        ItemKind::Takeoff | ItemKind::Land => true,
        ItemKind::Waypoint => {
            matches!(coords, Coords::Amsl | Coords::Relative) && raw.x == 0.0 && raw.y == 0.0
        }
        _ => false,
    };
    let xy_unset = match coords {
        Coords::Amsl | Coords::Relative => {
            raw.x.is_nan() || raw.y.is_nan() || (raw.x == 0.0 && raw.y == 0.0)
        }
        _ => raw.x.is_nan() || raw.y.is_nan(),
    };
    if !raw.z.is_finite() {
        return Err(problem(
            ProblemKind::InvalidParam(7),
            "altitude",
            raw.z,
            "a finite altitude in metres",
        ));
    }
    let enu = match coords {
        Coords::Amsl | Coords::Relative => {
            let (lat, lon) = if xy_unset && optional_xy {
                let g = home.to_geodetic([prev_xy[0], prev_xy[1], 0.0]);
                (g.lat_deg, g.lon_deg)
            } else {
                if !raw.x.is_finite() || raw.x.abs() >= 90.0 {
                    return Err(problem(
                        ProblemKind::InvalidParam(5),
                        "latitude",
                        raw.x,
                        "degrees strictly between -90 and 90",
                    ));
                }
                if !raw.y.is_finite() || raw.y.abs() > 180.0 {
                    return Err(problem(
                        ProblemKind::InvalidParam(6),
                        "longitude",
                        raw.y,
                        "degrees within -180..180",
                    ));
                }
                (raw.x, raw.y)
            };
            let alt = if coords == Coords::Amsl {
                raw.z
            } else {
                home.home().alt_m + raw.z
            };
            if (alt - home.home().alt_m).abs() > 2.0 * MAX_LOCAL_Z_M {
                return Err(problem(
                    ProblemKind::InvalidParam(7),
                    "altitude",
                    raw.z,
                    format!(
                        "an altitude within {MIN_LOCAL_Z_M}..{MAX_LOCAL_Z_M} m of home ({} m AMSL)",
                        home.home().alt_m
                    ),
                ));
            }
            let mut enu = home.to_enu(GeoPoint {
                lat_deg: lat,
                lon_deg: lon,
                alt_m: alt,
            });
            if xy_unset && optional_xy {
                enu[0] = prev_xy[0];
                enu[1] = prev_xy[1];
            }
            enu
        }
        Coords::LocalNed | Coords::LocalEnu => {
            let (e, n, u) = if coords == Coords::LocalNed {
                (raw.y, raw.x, -raw.z)
            } else {
                (raw.x, raw.y, raw.z)
            };
            if xy_unset && optional_xy {
                [prev_xy[0], prev_xy[1], u]
            } else {
                for (v, field, n) in [(raw.x, "x", 5u8), (raw.y, "y", 6u8)] {
                    if !v.is_finite() {
                        return Err(problem(
                            ProblemKind::InvalidParam(n),
                            field,
                            v,
                            "a finite local coordinate in metres",
                        ));
                    }
                }
                [e, n, u]
            }
        }
        Coords::None => [0.0, 0.0, 0.0],
    };
    let horizontal = (enu[0] * enu[0] + enu[1] * enu[1]).sqrt();
    if horizontal.is_nan() || horizontal > MAX_DISTANCE_FROM_HOME_M {
        return Err(problem(
            ProblemKind::InvalidParam(5),
            "position",
            format!(
                "a target {horizontal:.0} m from home ({:.7}, {:.7})",
                home.home().lat_deg,
                home.home().lon_deg
            ),
            format!(
                "within {MAX_DISTANCE_FROM_HOME_M} m of home (was the mission planned for another home?)"
            ),
        ));
    }
    if !(MIN_LOCAL_Z_M..=MAX_LOCAL_Z_M).contains(&enu[2]) {
        return Err(problem(
            ProblemKind::InvalidParam(7),
            "altitude",
            format!("{} ({:.1} m relative to home)", raw.z, enu[2]),
            format!("a target within {MIN_LOCAL_Z_M}..{MAX_LOCAL_Z_M} m of home's altitude"),
        ));
    }
    item.target = Vec3::new(enu[0] as Real, enu[1] as Real, enu[2] as Real);
    Ok(item)
}

/// Converts a whole list; on failure returns the index of the first bad item and its problem.
/// See [`convert_mission`] for what each command becomes.
pub fn items_from_raw(
    raws: &[RawItem],
    home: &LocalFrame,
) -> Result<Vec<MissionItem>, (usize, ItemProblem)> {
    convert_mission(raws, home).map(|c| c.items)
}

/// A converted mission: the controller's items and, for each, where it came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConvertedMission {
    /// The controller's items.
    pub items: Vec<MissionItem>,
    /// For each item, the index of the raw item it came from (DO_JUMP repeats indices).
    pub seq: Vec<u16>,
    /// For each item, the index of the last raw item up to the next navigation item (the
    /// commands that follow it): what a ground station is told was reached.
    pub reached_seq: Vec<u16>,
    /// Camera and gimbal items, logged: (index of the controller item they follow, or `None`
    /// before the first; raw index; command name).
    pub payload: Vec<(Option<usize>, u16, &'static str)>,
}

/// Whether a command is a navigation item (one controller item each), not a DO or CONDITION
/// command.
pub fn is_nav(command: u16) -> bool {
    matches!(
        command,
        CMD_WAYPOINT | CMD_TAKEOFF | CMD_LAND | CMD_RTL | CMD_LOITER_TIME | CMD_DELAY
    )
}

/// Converts a mission as a ground station sends it into the controller's items:
/// - NAV_WAYPOINT, NAV_TAKEOFF, NAV_LAND, NAV_RETURN_TO_LAUNCH: one item each (lat/lon 0,0 on
///   a take-off, land or waypoint is where the previous item ends, home for the first);
/// - NAV_LOITER_TIME: a waypoint holding param1 s; NAV_DELAY: a hold of param1 s where the
///   previous item ends;
/// - DO_CHANGE_SPEED: the cruise speed (param2, m/s; ≤ 0 or NaN: unchanged) of every later
///   item;
/// - CONDITION_YAW: the heading (param1, degrees from north, absolute only) of the next item;
/// - DO_JUMP: the items from param1 on flown again, param2 times (unrolled; at most
///   [`MAX_MISSION_ITEMS`] items in all, a repeat count of −1 is refused);
/// - camera and gimbal commands ([`PAYLOAD_COMMANDS`]): kept in [`ConvertedMission::payload`].
///
/// Anything else is refused with the item, the command's name and number and the list of
/// supported commands.
pub fn convert_mission(
    raws: &[RawItem],
    home: &LocalFrame,
) -> Result<ConvertedMission, (usize, ItemProblem)> {
    if raws.len() > u16::MAX as usize || raws.len() > 4 * MAX_MISSION_ITEMS {
        return Err((
            0,
            problem(
                ProblemKind::InvalidParam(1),
                "items",
                raws.len(),
                format!("at most {} items", 4 * MAX_MISSION_ITEMS),
            ),
        ));
    }
    // Check every item once, in order, so that a bad one is reported even if no jump reaches
    // it.
    for (i, r) in raws.iter().enumerate() {
        check_command(r, raws.len()).map_err(|p| (i, p))?;
    }
    let mut out = ConvertedMission::default();
    let mut prev = [0.0, 0.0, 0.0];
    let mut speed: Option<Real> = None;
    let mut yaw: Option<YawSetting> = None;
    let mut jumps = vec![0u32; raws.len()];
    let mut pc = 0usize;
    let mut steps = 0usize;
    while pc < raws.len() {
        steps += 1;
        let r = &raws[pc];
        let too_many = || {
            (
                pc,
                problem(
                    ProblemKind::InvalidParam(2),
                    "items",
                    "a mission whose DO_JUMPs unroll",
                    format!("at most {MAX_MISSION_ITEMS} items flown in all"),
                ),
            )
        };
        if steps > 64 * MAX_MISSION_ITEMS {
            return Err(too_many());
        }
        match r.command {
            CMD_DO_JUMP => {
                let repeat = r.params[1] as u32;
                if jumps[pc] < repeat {
                    jumps[pc] += 1;
                    pc = r.params[0] as usize;
                    continue;
                }
            }
            CMD_CHANGE_SPEED => {
                let v = r.params[1];
                if v.is_finite() && v > 0.0 {
                    speed = Some(v as Real);
                }
            }
            CMD_CONDITION_YAW => {
                yaw = Some(yaw_of(r.params[0], YawSetting::Hold).map_err(|mut p| {
                    p.field = "param1";
                    (pc, p)
                })?);
            }
            c if !is_nav(c) => {
                let name = command_name(c);
                out.payload
                    .push((out.items.len().checked_sub(1), pc as u16, name));
            }
            c => {
                if out.items.len() >= MAX_MISSION_ITEMS {
                    return Err(too_many());
                }
                let mut item = if c == CMD_DELAY {
                    MissionItem {
                        kind: ItemKind::Waypoint,
                        target: Vec3::new(prev[0] as Real, prev[1] as Real, prev[2] as Real),
                        yaw: YawSetting::Hold,
                        acceptance_radius_m: None,
                        hold_s: r.params[0] as Real,
                        speed_mps: None,
                    }
                } else {
                    item_from_raw(r, home, [prev[0], prev[1]]).map_err(|p| (pc, p))?
                };
                if item.kind == ItemKind::ReturnToLaunch {
                    prev = [0.0, 0.0, 0.0];
                } else {
                    prev = [
                        item.target.x as f64,
                        item.target.y as f64,
                        item.target.z as f64,
                    ];
                }
                if item.speed_mps.is_none() {
                    item.speed_mps = speed;
                }
                if let Some(y) = yaw.take() {
                    item.yaw = y;
                }
                out.items.push(item);
                out.seq.push(pc as u16);
                out.reached_seq.push(pc as u16);
            }
        }
        if let Some(last) = out.reached_seq.last_mut() {
            if !is_nav(r.command) {
                *last = pc as u16;
            }
        }
        pc += 1;
    }
    Ok(out)
}

/// The checks of one item of a mission of `len` items that do not depend on where it is flown:
/// a supported command, and the parameters of the commands that are not navigation items.
pub fn check_command(r: &RawItem, len: usize) -> Result<(), ItemProblem> {
    let p = r.params;
    match r.command {
        CMD_WAYPOINT | CMD_TAKEOFF | CMD_LAND | CMD_RTL | CMD_LOITER_TIME => Ok(()),
        CMD_DELAY => {
            if p[0].is_finite() && (0.0..=MAX_HOLD_S).contains(&p[0]) {
                Ok(())
            } else {
                Err(problem(
                    ProblemKind::InvalidParam(1),
                    "param1",
                    p[0],
                    format!("a delay in seconds within 0..{MAX_HOLD_S} (NAV_DELAY by time of day is not supported)"),
                ))
            }
        }
        CMD_DO_JUMP => {
            if !(p[0].is_finite() && p[0] >= 0.0 && p[0].fract() == 0.0 && (p[0] as usize) < len) {
                return Err(problem(
                    ProblemKind::InvalidParam(1),
                    "param1",
                    p[0],
                    format!("the index of an item of this mission (0..{len})"),
                ));
            }
            if !(p[1].is_finite() && p[1] >= 0.0 && p[1].fract() == 0.0 && p[1] <= 1000.0) {
                return Err(problem(
                    ProblemKind::InvalidParam(2),
                    "param2",
                    p[1],
                    "a repeat count within 0..1000 (-1, repeat for ever, is refused)",
                ));
            }
            Ok(())
        }
        CMD_CHANGE_SPEED => {
            if p[1].is_nan() || p[1] <= 0.0 || p[1] <= MAX_CHANGE_SPEED_MPS {
                Ok(())
            } else {
                Err(problem(
                    ProblemKind::InvalidParam(2),
                    "param2",
                    p[1],
                    format!("a speed in m/s within 0..{MAX_CHANGE_SPEED_MPS} (-1: unchanged)"),
                ))
            }
        }
        CMD_CONDITION_YAW => {
            if p[3] == 1.0 {
                Err(problem(
                    ProblemKind::InvalidParam(4),
                    "param4",
                    p[3],
                    "0 (absolute heading): a relative CONDITION_YAW is not supported",
                ))
            } else {
                Ok(())
            }
        }
        c if PAYLOAD_COMMANDS.iter().any(|(n, _)| *n == c) => Ok(()),
        c => Err(problem(
            ProblemKind::UnsupportedCommand,
            "command",
            format!("{c} ({})", command_name(c)),
            format!("one of {SUPPORTED_COMMANDS}"),
        )),
    }
}

/// The MAVLink form of a [`MissionItem`]: frame `GLOBAL_RELATIVE_ALT` (3), lat/lon in degrees,
/// altitude above home. [`YawSetting::Hold`] and [`YawSetting::FaceTravel`] are written as a NaN
/// yaw (the default for the item's kind).
pub fn item_to_raw(item: &MissionItem, home: &LocalFrame) -> RawItem {
    let target = [
        item.target.x as f64,
        item.target.y as f64,
        item.target.z as f64,
    ];
    let yaw = match item.yaw {
        YawSetting::Heading(h) => frames::yaw_enu_to_ned(h as f64).to_degrees(),
        _ => f64::NAN,
    };
    match item.kind {
        ItemKind::ReturnToLaunch => RawItem {
            command: CMD_RTL,
            frame: FRAME_MISSION,
            params: [0.0; 4],
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        kind => {
            let g = home.to_geodetic(target);
            let command = match kind {
                ItemKind::Waypoint => CMD_WAYPOINT,
                ItemKind::Takeoff => CMD_TAKEOFF,
                _ => CMD_LAND,
            };
            let params = if kind == ItemKind::Waypoint {
                [
                    item.hold_s as f64,
                    item.acceptance_radius_m.map_or(0.0, |r| r as f64),
                    0.0,
                    yaw,
                ]
            } else {
                [0.0, 0.0, 0.0, yaw]
            };
            RawItem {
                command,
                frame: FRAME_GLOBAL_RELATIVE_ALT,
                params,
                x: g.lat_deg,
                y: g.lon_deg,
                z: g.alt_m - home.home().alt_m,
            }
        }
    }
}

#[cfg(test)]
mod convert_tests {
    use super::*;

    fn home() -> LocalFrame {
        LocalFrame::new(GeoPoint::DEFAULT_HOME).unwrap()
    }

    fn raw(command: u16, frame: u8, params: [f64; 4], x: f64, y: f64, z: f64) -> RawItem {
        RawItem {
            command,
            frame,
            params,
            x,
            y,
            z,
        }
    }

    fn local_wp(e: f64, n: f64) -> RawItem {
        raw(CMD_WAYPOINT, FRAME_LOCAL_ENU, [0.0; 4], e, n, 5.0)
    }

    #[test]
    fn do_items_shape_the_items_they_belong_to_and_keep_their_numbers() {
        let m = [
            raw(
                CMD_TAKEOFF,
                FRAME_GLOBAL_RELATIVE_ALT,
                [0.0; 4],
                0.0,
                0.0,
                5.0,
            ),
            raw(
                CMD_CHANGE_SPEED,
                FRAME_MISSION,
                [1.0, 3.0, -1.0, 0.0],
                0.0,
                0.0,
                0.0,
            ),
            raw(
                CMD_CONDITION_YAW,
                FRAME_MISSION,
                [90.0, 0.0, 1.0, 0.0],
                0.0,
                0.0,
                0.0,
            ),
            local_wp(10.0, 0.0),
            raw(2000, FRAME_MISSION, [0.0; 4], 0.0, 0.0, 0.0),
            raw(
                CMD_DELAY,
                FRAME_MISSION,
                [4.0, -1.0, -1.0, -1.0],
                0.0,
                0.0,
                0.0,
            ),
            raw(CMD_RTL, FRAME_MISSION, [0.0; 4], 0.0, 0.0, 0.0),
        ];
        let c = convert_mission(&m, &home()).unwrap();
        assert_eq!(c.items.len(), 4);
        assert_eq!(c.seq, vec![0, 3, 5, 6]);
        assert_eq!(c.reached_seq, vec![2, 4, 5, 6]);
        assert_eq!(c.payload, vec![(Some(1), 4, "IMAGE_START_CAPTURE")]);
        // The take-off at 0,0 is over home.
        assert!(c.items[0].target.x.abs() < 1e-9 && c.items[0].target.y.abs() < 1e-9);
        assert_eq!(c.items[0].speed_mps, None);
        assert_eq!(c.items[1].speed_mps, Some(3.0));
        // 90° from north (NED) is east: ENU heading 0.
        let YawSetting::Heading(h) = c.items[1].yaw else {
            panic!("{:?}", c.items[1].yaw)
        };
        assert!(h.abs() < 1e-9);
        // The delay holds where the waypoint ends.
        assert_eq!(c.items[2].hold_s, 4.0);
        assert_eq!(c.items[2].target, c.items[1].target);
    }

    #[test]
    fn do_jump_repeats_its_items_and_is_bounded() {
        let m = [
            local_wp(0.0, 5.0),
            local_wp(5.0, 5.0),
            raw(
                CMD_DO_JUMP,
                FRAME_MISSION,
                [0.0, 2.0, 0.0, 0.0],
                0.0,
                0.0,
                0.0,
            ),
            raw(CMD_RTL, FRAME_MISSION, [0.0; 4], 0.0, 0.0, 0.0),
        ];
        let c = convert_mission(&m, &home()).unwrap();
        assert_eq!(c.seq, vec![0, 1, 0, 1, 0, 1, 3]);
        let mut forever = m;
        forever[2].params[1] = -1.0;
        let (i, p) = convert_mission(&forever, &home()).unwrap_err();
        assert_eq!((i, p.field), (2, "param2"));
        let mut huge = m;
        huge[2].params[1] = 1000.0;
        let (_, p) = convert_mission(&huge, &home()).unwrap_err();
        assert!(p.expected.contains("at most"), "{p}");
    }

    #[test]
    fn unsupported_commands_are_named_with_the_supported_list() {
        let m = [raw(183, FRAME_MISSION, [0.0; 4], 0.0, 0.0, 0.0)];
        let (i, p) = convert_mission(&m, &home()).unwrap_err();
        assert_eq!(i, 0);
        assert_eq!(p.kind, ProblemKind::UnsupportedCommand);
        assert!(p.value.contains("183 (DO_SET_SERVO)"), "{p}");
        assert!(p.expected.contains("178 DO_CHANGE_SPEED"), "{p}");
        let rel = [raw(
            CMD_CONDITION_YAW,
            FRAME_MISSION,
            [30.0, 0.0, 1.0, 1.0],
            0.0,
            0.0,
            0.0,
        )];
        assert_eq!(
            convert_mission(&rel, &home()).unwrap_err().1.field,
            "param4"
        );
    }
}
