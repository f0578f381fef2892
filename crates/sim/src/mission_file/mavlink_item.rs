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
        _ => "unsupported",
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
    let kind =
        match raw.command {
            CMD_WAYPOINT => ItemKind::Waypoint,
            CMD_TAKEOFF => ItemKind::Takeoff,
            CMD_LAND => ItemKind::Land,
            CMD_RTL => ItemKind::ReturnToLaunch,
            c => return Err(problem(
                ProblemKind::UnsupportedCommand,
                "command",
                c,
                "16 (NAV_WAYPOINT), 22 (NAV_TAKEOFF), 21 (NAV_LAND) or 20 (NAV_RETURN_TO_LAUNCH)",
            )),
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
    if kind == ItemKind::Waypoint {
        let hold = if p[0].is_nan() { 0.0 } else { p[0] };
        if !(0.0..=MAX_HOLD_S).contains(&hold) {
            return Err(problem(
                ProblemKind::InvalidParam(1),
                "param1",
                p[0],
                format!("a hold time in seconds within 0..{MAX_HOLD_S}"),
            ));
        }
        item.hold_s = hold as Real;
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

    // Coordinates may be unset for take-off and land: the vehicle's position then.
    let optional_xy = matches!(kind, ItemKind::Takeoff | ItemKind::Land);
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
pub fn items_from_raw(
    raws: &[RawItem],
    home: &LocalFrame,
) -> Result<Vec<MissionItem>, (usize, ItemProblem)> {
    if raws.len() > MAX_MISSION_ITEMS {
        return Err((
            MAX_MISSION_ITEMS,
            problem(
                ProblemKind::InvalidParam(1),
                "items",
                raws.len(),
                format!("at most {MAX_MISSION_ITEMS} items"),
            ),
        ));
    }
    let mut out = Vec::with_capacity(raws.len());
    let mut prev = [0.0, 0.0];
    for (i, r) in raws.iter().enumerate() {
        let item = item_from_raw(r, home, prev).map_err(|p| (i, p))?;
        if item.kind != ItemKind::ReturnToLaunch {
            prev = [item.target.x as f64, item.target.y as f64];
        } else {
            prev = [0.0, 0.0];
        }
        out.push(item);
    }
    Ok(out)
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
