//! Mission files: QGroundControl `.plan` (JSON) and `QGC WPL 110` text, read into the
//! controller's [`MissionItem`]s in local ENU metres about a home point.
//!
//! Also the one translation between MAVLink mission items (command, frame, params 1–7) and
//! [`MissionItem`], used by the files here and by the MAVLink mission protocol (`supertwist_cli::link`).
//!
//! # What is accepted
//! - Commands: `MAV_CMD_NAV_WAYPOINT` (16), `NAV_TAKEOFF` (22), `NAV_LAND` (21),
//!   `NAV_RETURN_TO_LAUNCH` (20). Anything else is refused, naming the command.
//! - Frames: `GLOBAL` (0) and `GLOBAL_INT` (5), altitude AMSL; `GLOBAL_RELATIVE_ALT` (3) and
//!   `GLOBAL_RELATIVE_ALT_INT` (6), altitude above home; `LOCAL_NED` (1, metres north, east,
//!   down of home) and `LOCAL_ENU` (4, metres east, north, up of home); `MISSION` (2) only for
//!   commands without coordinates (RTL, as QGroundControl writes it). Terrain frames (10, 11)
//!   are refused: there is no terrain model.
//! - Params as MAVLink defines them: waypoint param1 hold time (s), param2 acceptance radius (m,
//!   0 = default), param4 yaw (deg, NED: 0 north, clockwise). A NaN (JSON `null`) yaw means the
//!   default heading behaviour: face the direction of travel on waypoints, hold on take-off and
//!   land. Take-off and land at latitude/longitude 0/0 or NaN mean "where the vehicle is": the
//!   previous item's horizontal target (home for the first item).
//!
//! # Documented conventions and limits
//! - In `QGC WPL 110` files, line `seq 0` is the home position (ArduPilot and Mission Planner
//!   write it so; QGroundControl does the same on export), not a mission item.
//! - `.plan` files take the home from `mission.plannedHomePosition`.
//! - A home given by the caller (the scenario's) wins over the file's.
//! - A scenario reads a mission file with `Scenario::set_mission_from_file` (its
//!   `[mission] file = "…"`, relative to the scenario file, and `supertwist run --mission`).
//! - At most [`MAX_MISSION_ITEMS`](supertwist_control::MAX_MISSION_ITEMS) items, files of at
//!   most [`MAX_FILE_BYTES`] bytes, targets at most [`MAX_DISTANCE_FROM_HOME_M`] from home
//!   horizontally and within [`MIN_LOCAL_Z_M`]..[`MAX_LOCAL_Z_M`] vertically.
//! - Autocontinue = 0 is accepted and ignored (the mission always continues).

// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
//!
//! # Files
//! [`mavlink_item`] the raw MAVLink item and its translation; `plan` and `wpl` the two
//! formats; `error` [`MissionFileError`]; this file the loading. Nothing here knows the
//! scenario: the scenario's side (`[mission] file`, `supertwist run --mission`) is in
//! `crate::scenario`.

// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

use std::path::Path;

use crate::frames::{GeoPoint, LocalFrame};
use supertwist_control::MissionItem;

mod error;
pub mod mavlink_item;
mod plan;
mod wpl;

use error::{Ctx, FileItems};
pub use error::{Location, MissionFileError};
pub use mavlink_item::{
    command_name, convert_mission, item_from_raw, item_to_raw, items_from_raw, ConvertedMission,
    ItemProblem, ProblemKind, RawItem, CMD_LAND, CMD_RTL, CMD_TAKEOFF, CMD_WAYPOINT, FRAME_GLOBAL,
    FRAME_GLOBAL_INT, FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_RELATIVE_ALT_INT,
    FRAME_GLOBAL_TERRAIN_ALT, FRAME_GLOBAL_TERRAIN_ALT_INT, FRAME_LOCAL_ENU, FRAME_LOCAL_NED,
    FRAME_MISSION, MAX_ACCEPTANCE_RADIUS_M, MAX_DISTANCE_FROM_HOME_M, MAX_HOLD_S, MAX_LOCAL_Z_M,
    MIN_LOCAL_Z_M,
};

/// Largest mission file accepted, bytes (1 MiB; a full 256-item `.plan` is about 100 KiB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The two accepted file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionFormat {
    /// QGroundControl `.plan` JSON.
    Plan,
    /// `QGC WPL 110` text.
    Wpl,
}

/// A mission read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct ParsedMission {
    /// The format the file was in.
    pub format: MissionFormat,
    /// Items in local ENU about [`ParsedMission::home`].
    pub items: Vec<MissionItem>,
    /// The items as MAVLink carries them (for a ground station to download).
    pub raw: Vec<RawItem>,
    /// The home the file declares (plannedHomePosition, or WPL line seq 0), if any.
    pub file_home: Option<GeoPoint>,
    /// The home the items are relative to: the caller's, else the file's.
    pub home: GeoPoint,
    /// The camera and gimbal items, accepted and not flown: (the item they follow, or `None`
    /// before the first; index in the file's item list; command name).
    pub payload: Vec<(Option<usize>, u16, &'static str)>,
}

/// Reads a mission file (format detected from its content), converting about `home` if given,
/// else about the file's own home. The file is limited to [`MAX_FILE_BYTES`] and must be UTF-8.
pub fn load_mission_file(
    path: &Path,
    home: Option<GeoPoint>,
) -> Result<ParsedMission, MissionFileError> {
    load(path, home, None)
}

/// As [`load_mission_file`], with `fallback` as the home when neither `home` nor the file gives
/// one (instead of an error).
pub fn load_mission_file_or(
    path: &Path,
    home: Option<GeoPoint>,
    fallback: GeoPoint,
) -> Result<ParsedMission, MissionFileError> {
    load(path, home, Some(fallback))
}

fn load(
    path: &Path,
    home: Option<GeoPoint>,
    fallback_home: Option<GeoPoint>,
) -> Result<ParsedMission, MissionFileError> {
    use std::io::Read;
    let origin = path.display().to_string();
    let ctx = Ctx {
        origin: &origin,
        fallback_home,
    };
    let unreadable = |e: std::io::Error| {
        ctx.err(
            Location::File,
            "",
            format!("an unreadable file ({e})"),
            "a readable mission file",
        )
    };
    // A directory, a FIFO or a device (`/dev/stdin`) would fail or block the open or the read.
    if !std::fs::metadata(path).map_err(unreadable)?.is_file() {
        return Err(ctx.err(
            Location::File,
            "",
            "something that is not a regular file",
            "a readable mission file",
        ));
    }
    let file = std::fs::File::open(path).map_err(unreadable)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| {
            ctx.err(
                Location::File,
                "",
                format!("a read error ({e})"),
                "a readable mission file",
            )
        })?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ctx.err(
            Location::File,
            "",
            format!("a file larger than {MAX_FILE_BYTES} bytes"),
            format!("at most {MAX_FILE_BYTES} bytes"),
        ));
    }
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => {
            let line = bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            return Err(ctx.err(
                Location::Line(line),
                "",
                format!(
                    "bytes that are not UTF-8 (at byte offset {})",
                    e.valid_up_to()
                ),
                "a UTF-8 text file",
            ));
        }
    };
    parse_text(text, &ctx, home)
}

/// Parses mission text (format detected: `QGC WPL` header, else JSON `.plan`). `origin` names
/// the file in error messages.
pub fn parse_mission(
    text: &str,
    origin: &str,
    home: Option<GeoPoint>,
) -> Result<ParsedMission, MissionFileError> {
    let ctx = Ctx {
        origin,
        fallback_home: None,
    };
    parse_text(text, &ctx, home)
}

fn parse_text(
    text: &str,
    ctx: &Ctx,
    home: Option<GeoPoint>,
) -> Result<ParsedMission, MissionFileError> {
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(ctx.err(
            Location::File,
            "",
            format!("{} bytes", text.len()),
            format!("at most {MAX_FILE_BYTES} bytes"),
        ));
    }
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    let first = body.trim_start();
    if first.starts_with("QGC WPL") {
        let items = wpl::parse_wpl(body, ctx)?;
        finish(MissionFormat::Wpl, items, home, ctx)
    } else if first.starts_with('{') {
        let items = plan::parse_plan(body, ctx)?;
        finish(MissionFormat::Plan, items, home, ctx).map_err(plan::item_field_names)
    } else {
        let line = first.lines().next().unwrap_or("");
        Err(ctx.err(
            Location::Line(1),
            "",
            format!("`{line}`"),
            "a QGroundControl .plan (JSON object) or a `QGC WPL 110` text file",
        ))
    }
}

/// The parsed items converted about the home in force: the caller's, else the file's, else the
/// fallback.
fn finish(
    format: MissionFormat,
    items: FileItems,
    home: Option<GeoPoint>,
    ctx: &Ctx,
) -> Result<ParsedMission, MissionFileError> {
    let FileItems {
        raw,
        locations,
        file_home,
    } = items;
    let home_point = match (home, file_home.or(ctx.fallback_home)) {
        (Some(h), _) => h,
        (None, Some(h)) => h,
        (None, None) => {
            return Err(ctx.err(
                Location::File,
                "home",
                "no home position",
                "a home position in the file (plannedHomePosition, or WPL seq 0) or given by the scenario",
            ))
        }
    };
    let frame = LocalFrame::new(home_point)
        .map_err(|e| ctx.err(Location::File, "home", e, "a valid home position"))?;
    let converted = convert_mission(&raw, &frame).map_err(|(i, p)| {
        let loc = locations.get(i).copied().unwrap_or(Location::File);
        ctx.err(loc, p.field, p.value, p.expected)
    })?;
    Ok(ParsedMission {
        format,
        items: converted.items,
        payload: converted.payload,
        raw,
        file_home,
        home: home_point,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use supertwist_control::{ItemKind, Real, YawSetting, MAX_MISSION_ITEMS};

    const HOME: GeoPoint = GeoPoint::DEFAULT_HOME;

    fn plan(items: &str) -> String {
        format!(
            r#"{{
  "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
  "geoFence": {{"circles": [], "polygons": [], "version": 2}},
  "rallyPoints": {{"points": [], "version": 2}},
  "mission": {{
    "cruiseSpeed": 15, "firmwareType": 12, "hoverSpeed": 5, "vehicleType": 2, "version": 2,
    "globalPlanAltitudeMode": 1,
    "plannedHomePosition": [47.397742, 8.545594, 488.0],
    "items": [{items}]
  }}
}}"#
        )
    }

    const QGC_ITEMS: &str = r#"
      {"AMSLAltAboveTerrain": null, "Altitude": 10, "AltitudeMode": 1, "autoContinue": true,
       "command": 22, "doJumpId": 1, "frame": 3, "params": [0, 0, 0, null, 47.397742, 8.545594, 10],
       "type": "SimpleItem"},
      {"AMSLAltAboveTerrain": null, "Altitude": 10, "AltitudeMode": 1, "autoContinue": true,
       "command": 16, "doJumpId": 2, "frame": 3, "params": [0, 0, 0, null, 47.3986, 8.545594, 10],
       "type": "SimpleItem"},
      {"autoContinue": true, "command": 16, "doJumpId": 3, "frame": 0,
       "params": [2.5, 1.5, 0, 90, 47.3986, 8.5468, 500], "type": "SimpleItem"},
      {"autoContinue": true, "command": 20, "doJumpId": 4, "frame": 2,
       "params": [0, 0, 0, 0, 0, 0, 0], "type": "SimpleItem"}"#;

    #[test]
    fn qgc_plan_parses_into_enu_about_planned_home() {
        let m = parse_mission(&plan(QGC_ITEMS), "a.plan", None).unwrap();
        assert_eq!(m.format, MissionFormat::Plan);
        assert_eq!(m.file_home, Some(HOME));
        assert_eq!(m.items.len(), 4);
        let t = &m.items[0];
        assert_eq!(t.kind, ItemKind::Takeoff);
        assert!((t.target.z - 10.0).abs() < 1e-6 && t.target.x.abs() < 1e-6);
        assert_eq!(t.yaw, YawSetting::Hold);
        let w = &m.items[1];
        assert_eq!(w.kind, ItemKind::Waypoint);
        assert_eq!(w.yaw, YawSetting::FaceTravel);
        // 0.000858 deg north ≈ 95.4 m.
        assert!(
            w.target.x.abs() < 1e-6 && (w.target.y - 95.4).abs() < 0.3,
            "{:?}",
            w.target
        );
        assert!((w.target.z - 10.0).abs() < 0.01);
        let a = &m.items[2];
        // AMSL 500 m is 12 m above the 488 m home; yaw 90 deg NED (east) is ENU 0.
        assert!((a.target.z - 12.0).abs() < 0.01, "{:?}", a.target);
        assert!(a.target.x > 80.0);
        assert_eq!(a.hold_s, 2.5);
        assert_eq!(a.acceptance_radius_m, Some(1.5));
        match a.yaw {
            YawSetting::Heading(h) => assert!(h.abs() < 1e-9),
            y => panic!("{y:?}"),
        }
        assert_eq!(m.items[3].kind, ItemKind::ReturnToLaunch);
    }

    #[test]
    fn given_home_wins_over_file_home() {
        let other = GeoPoint {
            lat_deg: 47.3986,
            ..HOME
        };
        let m = parse_mission(&plan(QGC_ITEMS), "a.plan", Some(other)).unwrap();
        assert_eq!(m.home, other);
        assert!(m.items[1].target.y.abs() < 1e-6);
    }

    #[test]
    fn complex_item_is_refused_naming_its_index() {
        let items = format!(
            "{QGC_ITEMS}, {{\"type\": \"ComplexItem\", \"complexItemType\": \"survey\", \"version\": 5}}"
        );
        let e = parse_mission(&plan(&items), "survey.plan", None).unwrap_err();
        assert_eq!(e.location, Location::Item(4));
        let s = e.to_string();
        assert!(
            s.starts_with("survey.plan: mission item 4: field `type`"),
            "{s}"
        );
        assert!(s.contains("ComplexItem (survey)"), "{s}");
    }

    #[test]
    fn terrain_frame_is_refused_clearly() {
        let items = r#"{"command": 16, "frame": 10, "params": [0,0,0,null,47.3986,8.5456,10], "type": "SimpleItem"}"#;
        let e = parse_mission(&plan(items), "t.plan", None).unwrap_err();
        assert_eq!(e.location, Location::Item(0));
        assert_eq!(e.field, "frame");
        assert!(e.to_string().contains("no terrain model"), "{e}");
    }

    #[test]
    fn plan_errors_name_the_field() {
        let cases = [
            (
                r#"{"command": 183, "frame": 2, "params": [1,1500,0,0,0,0,0], "type": "SimpleItem"}"#,
                "command",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [0,0,0,null,47.3986,8.5456], "type": "SimpleItem"}"#,
                "params",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [0,0,0,"x",47.3986,8.5456,3], "type": "SimpleItem"}"#,
                "params[3]",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [-1,0,0,null,47.3986,8.5456,3], "type": "SimpleItem"}"#,
                "params[0]",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [0,0,0,null,null,8.5456,3], "type": "SimpleItem"}"#,
                "params[4]",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [0,0,0,null,48.5,8.5456,3], "type": "SimpleItem"}"#,
                "params[4]",
            ),
            (
                r#"{"command": 16, "frame": 3, "params": [0,0,0,null,47.3986,8.5456,1e6], "type": "SimpleItem"}"#,
                "params[6]",
            ),
            (
                r#"{"command": -3, "frame": 3, "params": [0,0,0,null,47.3986,8.5456,3], "type": "SimpleItem"}"#,
                "command",
            ),
            (
                r#"{"frame": 3, "params": [0,0,0,null,47.3986,8.5456,3], "type": "SimpleItem"}"#,
                "command",
            ),
            (r#"7"#, ""),
        ];
        for (item, field) in cases {
            let e = parse_mission(&plan(item), "e.plan", None).unwrap_err();
            assert_eq!(e.location, Location::Item(0), "{e}");
            assert_eq!(e.field, field, "{e}");
        }
    }

    #[test]
    fn plan_level_errors() {
        let e = parse_mission(
            "{\"fileType\": \"Plan\", \"mission\": {\"items\": [] ",
            "x.plan",
            None,
        )
        .unwrap_err();
        assert!(matches!(e.location, Location::LineColumn(1, _)), "{e}");
        let e = parse_mission("{\"fileType\": \"Fence\"}", "x.plan", None).unwrap_err();
        assert_eq!(e.field, "fileType");
        let e = parse_mission("{\"mission\": {\"items\": []}}", "x.plan", None).unwrap_err();
        assert_eq!(e.field, "home", "{e}");
        let ok = parse_mission("{\"mission\": {\"items\": []}}", "x.plan", Some(HOME)).unwrap();
        assert!(ok.items.is_empty());
        let e = parse_mission(
            "{\"mission\": {\"items\": [], \"plannedHomePosition\": [91, 0, 0]}}",
            "x.plan",
            None,
        )
        .unwrap_err();
        assert_eq!(e.field, "mission.plannedHomePosition");
        let e = parse_mission("hello", "x.txt", None).unwrap_err();
        assert!(e.to_string().contains("QGC WPL 110"), "{e}");
    }

    const WPL: &str = "QGC WPL 110\n\
0\t1\t0\t16\t0\t0\t0\t0\t47.397742\t8.545594\t488.000000\t1\n\
1\t0\t3\t22\t0.000000\t0.000000\t0.000000\tnan\t0\t0\t5.000000\t1\n\
2\t0\t3\t16\t1.000000\t0.000000\t0.000000\t0.000000\t47.3986\t8.545594\t5.000000\t1\n\
3\t0\t1\t16\t0\t0\t0\tnan\t10\t-5\t-7\t1\n\
4\t0\t3\t21\t0\t0\t0\tnan\t0\t0\t0\t1\n";

    #[test]
    fn wpl_parses_with_lf_and_crlf_identically() {
        let lf = parse_mission(WPL, "m.waypoints", None).unwrap();
        let crlf = parse_mission(&WPL.replace('\n', "\r\n"), "m.waypoints", None).unwrap();
        // (RawItem holds NaN params, so compare the items and the printed raw items.)
        assert_eq!(lf.items, crlf.items);
        assert_eq!(format!("{:?}", lf.raw), format!("{:?}", crlf.raw));
        assert_eq!(lf.format, MissionFormat::Wpl);
        assert_eq!(lf.file_home, Some(HOME));
        assert_eq!(lf.items.len(), 4);
        assert_eq!(lf.items[0].kind, ItemKind::Takeoff);
        assert!((lf.items[0].target.z - 5.0).abs() < 1e-9);
        // Yaw 0 deg NED (north) is ENU π/2.
        match lf.items[1].yaw {
            YawSetting::Heading(h) => {
                assert!((h - std::f64::consts::FRAC_PI_2 as Real).abs() < 1e-9)
            }
            y => panic!("{y:?}"),
        }
        // Local NED: 10 m north, 5 m west, 7 m up.
        let l = &lf.items[2];
        assert_eq!(
            [l.target.x, l.target.y, l.target.z],
            [-5.0 as Real, 10.0, 7.0]
        );
        // Land without coordinates lands below the previous target.
        let land = &lf.items[3];
        assert_eq!(land.kind, ItemKind::Land);
        assert_eq!([land.target.x, land.target.y], [-5.0 as Real, 10.0]);
    }

    #[test]
    fn wpl_space_separated_is_accepted() {
        let spaced = WPL.replace('\t', "  ");
        assert_eq!(parse_mission(&spaced, "m", None).unwrap().items.len(), 4);
    }

    #[test]
    fn wpl_errors_name_line_and_field() {
        let bad_header = WPL.replace("QGC WPL 110", "QGC WPL 120");
        let e = parse_mission(&bad_header, "m.txt", None).unwrap_err();
        assert_eq!(
            (e.location, e.field.as_str()),
            (Location::Line(1), "header")
        );
        let cases = [
            ("2\t0\t3\t16", "2\t0\t11\t16", 4, "frame"),
            ("3\t0\t1\t16\t0", "5\t0\t1\t16\t0", 5, "seq"),
            ("\t47.3986\t", "\tnorth\t", 4, "latitude/x"),
            (
                "4\t0\t3\t21\t0\t0\t0\tnan\t0\t0\t0\t1",
                "4\t0\t3\t21\t0\t0",
                6,
                "",
            ),
            ("4\t0\t3\t21", "4\t0\t3\t183", 6, "command"),
            ("2\t0\t3\t16\t1.000000", "2\t0\t3\t16\tinf", 4, "param1"),
        ];
        for (from, to, line, field) in cases {
            let text = WPL.replace(from, to);
            assert_ne!(text, WPL, "{from}");
            let e = parse_mission(&text, "m.txt", None).unwrap_err();
            assert_eq!(e.location, Location::Line(line), "{e}");
            assert_eq!(e.field, field, "{e}");
            assert!(e.to_string().starts_with(&format!("m.txt:{line}")), "{e}");
        }
    }

    #[test]
    fn too_many_items_are_refused() {
        let mut text = String::from("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.39\t8.54\t488\t1\n");
        for i in 1..=MAX_MISSION_ITEMS + 1 {
            text.push_str(&format!("{i}\t0\t3\t16\t0\t0\t0\t0\t47.39\t8.54\t10\t1\n"));
        }
        let e = parse_mission(&text, "big", None).unwrap_err();
        assert!(e.to_string().contains("at most 256"), "{e}");
        let items: Vec<String> = (0..=MAX_MISSION_ITEMS)
            .map(|_| r#"{"command": 16, "frame": 3, "params": [0,0,0,null,47.39,8.54,3], "type": "SimpleItem"}"#.to_string())
            .collect();
        let e = parse_mission(&plan(&items.join(",")), "big.plan", None).unwrap_err();
        assert!(e.to_string().contains("at most 256"), "{e}");
    }

    #[test]
    fn far_away_mission_is_refused() {
        let items = r#"{"command": 16, "frame": 3, "params": [0,0,0,null,-33.9,151.2,3], "type": "SimpleItem"}"#;
        let e = parse_mission(&plan(items), "syd.plan", None).unwrap_err();
        assert!(e.to_string().contains("another home"), "{e}");
    }

    #[test]
    fn load_refuses_huge_and_non_utf8_files() {
        let dir = std::env::temp_dir().join(format!("st-mission-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let huge = dir.join("huge.plan");
        std::fs::write(&huge, vec![b' '; (MAX_FILE_BYTES + 10) as usize]).unwrap();
        let e = load_mission_file(&huge, None).unwrap_err();
        assert!(e.to_string().contains("bytes"), "{e}");
        let bin = dir.join("bin.waypoints");
        std::fs::write(&bin, b"QGC WPL 110\n\xff\xfe\n").unwrap();
        let e = load_mission_file(&bin, None).unwrap_err();
        assert_eq!(e.location, Location::Line(2), "{e}");
        let ok = dir.join("ok.waypoints");
        std::fs::write(&ok, WPL).unwrap();
        assert_eq!(load_mission_file(&ok, None).unwrap().items.len(), 4);
        let e = load_mission_file(&dir.join("missing.plan"), None).unwrap_err();
        assert!(e.to_string().contains("missing.plan"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_or_device_is_refused_without_reading_it() {
        for p in [std::env::temp_dir(), std::path::PathBuf::from("/dev/null")] {
            let e = load_mission_file(&p, Some(HOME)).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
    }

    #[test]
    fn raw_round_trip_through_mission_item() {
        let frame = LocalFrame::new(HOME).unwrap();
        let m = parse_mission(&plan(QGC_ITEMS), "a.plan", None).unwrap();
        let raws: Vec<RawItem> = m.items.iter().map(|i| item_to_raw(i, &frame)).collect();
        let back = items_from_raw(&raws, &frame).unwrap();
        for (a, b) in m.items.iter().zip(&back) {
            assert_eq!(a.kind, b.kind);
            assert!((a.target - b.target).norm() < 1e-6, "{a:?} {b:?}");
            assert_eq!(a.hold_s, b.hold_s);
            assert_eq!(a.acceptance_radius_m, b.acceptance_radius_m);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        #[test]
        fn arbitrary_text_never_panics(s in ".{0,400}") {
            let _ = parse_mission(&s, "fuzz", None);
            let _ = parse_mission(&format!("QGC WPL 110\n{s}"), "fuzz", Some(HOME));
            let _ = parse_mission(&format!("{{\"mission\": {{\"items\": [{s}]}}}}"), "fuzz", Some(HOME));
        }

        #[test]
        fn arbitrary_wpl_lines_never_panic(
            fields in proptest::collection::vec(
                prop_oneof![
                    Just("nan".to_string()), Just("inf".to_string()), Just("-0".to_string()),
                    Just("1e308".to_string()), Just("65536".to_string()),
                    any::<i32>().prop_map(|v| v.to_string()),
                    any::<f64>().prop_map(|v| v.to_string()),
                    (0u8..12).prop_map(|v| v.to_string()),
                    Just("16".to_string()), Just("22".to_string()), Just("21".to_string()),
                ],
                0..14
            ),
            seq in 0u32..3
        ) {
            let line = format!("{seq}\t{}", fields.join("\t"));
            let text = format!("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.39\t8.54\t488\t1\n{line}\n");
            let _ = parse_mission(&text, "fuzz", None);
        }

        #[test]
        fn arbitrary_raw_items_never_panic(
            command in prop_oneof![Just(16u16), Just(20), Just(21), Just(22), any::<u16>()],
            frame in 0u8..12,
            p in proptest::array::uniform4(prop_oneof![Just(f64::NAN), Just(f64::INFINITY), any::<f64>(), -400.0f64..400.0]),
            x in prop_oneof![Just(f64::NAN), any::<f64>(), 47.0f64..48.0, -100.0f64..100.0],
            y in prop_oneof![Just(f64::NAN), any::<f64>(), 8.0f64..9.0, -100.0f64..100.0],
            z in prop_oneof![Just(f64::NAN), any::<f64>(), -100.0f64..1000.0],
        ) {
            let frame_home = LocalFrame::new(HOME).unwrap();
            if let Ok(item) = item_from_raw(&RawItem { command, frame, params: p, x, y, z }, &frame_home, [0.0, 0.0]) {
                // Whatever is accepted is finite and within the documented bounds.
                prop_assert!(item.target.iter().all(|c| c.is_finite()));
                prop_assert!(((item.target.x * item.target.x + item.target.y * item.target.y) as f64).sqrt() <= MAX_DISTANCE_FROM_HOME_M);
                prop_assert!(item.hold_s >= 0.0);
            }
        }
    }
}
