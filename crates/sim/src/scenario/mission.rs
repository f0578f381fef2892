//! The scenario's mission: its items in the controller's form (geodetic items converted
//! about home), its home point, and mission files (`[mission] file = "…"` and
//! `supertwist run --mission FILE`) read into it.

// `Real` is f64 by default and f32 with control's `f32` feature: the casts are needed there.
#![allow(clippy::unnecessary_cast)]

use std::path::Path;

use supertwist_control::{ItemKind, MissionItem, Vec3, YawSetting};

use super::error::ScenarioError;
use super::schema::{ItemKindName, MissionItemSpec, MissionSection, Scenario, YawName};
use crate::frames::GeoPoint;
use crate::mission_file::{load_mission_file_or, Location, MissionFileError, ParsedMission};

impl Scenario {
    /// The mission in the controller's form, local ENU about home (geodetic items converted on
    /// WGS84). Take-off items keep the horizontal position of the previous item (the initial
    /// position for the first), land items without a position land at the previous item's.
    pub fn mission_items(&self) -> Vec<MissionItem> {
        let mut prev = self.sim.initial_position_m;
        let mut out = Vec::with_capacity(self.mission.items.len());
        for item in &self.mission.items {
            let (m, next) = resolve_item(item, &self.mission, prev);
            out.push(m);
            prev = next;
        }
        out
    }
}

/// Local ENU (m) of a geodetic point about home.
fn geodetic_to_enu(lat: f64, lon: f64, alt: f64, m: &MissionSection) -> [f64; 3] {
    let (e, n, u) = map_3d::geodetic2enu(
        lat.to_radians(),
        lon.to_radians(),
        alt,
        m.home_lat.to_radians(),
        m.home_lon.to_radians(),
        m.home_alt,
        map_3d::Ellipsoid::WGS84,
    );
    [e, n, u]
}

/// The controller's item for `it`, given the previous item's position, and the position this
/// item leaves the vehicle at (for the next take-off or land without position).
pub(super) fn resolve_item(
    it: &MissionItemSpec,
    m: &MissionSection,
    prev: [f64; 3],
) -> (MissionItem, [f64; 3]) {
    let has_geo = it.lat.is_some() || it.lon.is_some() || it.alt.is_some();
    let target = if has_geo {
        // Missing geodetic coordinates take the previous position's (only where the kind
        // admits their absence).
        let lat_lon_alt = [it.lat, it.lon, it.alt];
        let full = geodetic_to_enu(
            lat_lon_alt[0].unwrap_or(m.home_lat),
            lat_lon_alt[1].unwrap_or(m.home_lon),
            lat_lon_alt[2].unwrap_or(m.home_alt),
            m,
        );
        [
            if it.lat.is_some() || it.lon.is_some() {
                full[0]
            } else {
                prev[0]
            },
            if it.lat.is_some() || it.lon.is_some() {
                full[1]
            } else {
                prev[1]
            },
            if it.alt.is_some() { full[2] } else { prev[2] },
        ]
    } else {
        [
            it.x.unwrap_or(prev[0]),
            it.y.unwrap_or(prev[1]),
            it.z.unwrap_or(prev[2]),
        ]
    };
    let (kind, target, next) = match it.kind {
        ItemKindName::Takeoff => (
            ItemKind::Takeoff,
            [prev[0], prev[1], target[2]],
            [prev[0], prev[1], target[2]],
        ),
        ItemKindName::Waypoint => (ItemKind::Waypoint, target, target),
        ItemKindName::Land => (
            ItemKind::Land,
            [target[0], target[1], 0.0],
            [target[0], target[1], 0.0],
        ),
        ItemKindName::Rtl => (
            ItemKind::ReturnToLaunch,
            [0.0, 0.0, prev[2]],
            [0.0, 0.0, 0.0],
        ),
    };
    let yaw = match (it.yaw, it.yaw_deg) {
        (_, Some(deg)) => YawSetting::Heading(deg.to_radians()),
        (Some(YawName::FaceTravel), None) => YawSetting::FaceTravel,
        _ => YawSetting::Hold,
    };
    (
        MissionItem {
            kind,
            target: Vec3::new(target[0], target[1], target[2]),
            yaw,
            acceptance_radius_m: it.acceptance_radius_m,
            hold_s: it.hold_s,
            speed_mps: it.speed_mps,
        },
        next,
    )
}

/// A scenario's mission item for a controller item: local ENU coordinates, only those the item's
/// kind takes (see [`MissionItemSpec`]). A fixed heading is written in degrees.
pub fn item_spec(item: &MissionItem) -> MissionItemSpec {
    let t = [
        item.target.x as f64,
        item.target.y as f64,
        item.target.z as f64,
    ];
    let (kind, x, y, z) = match item.kind {
        ItemKind::Takeoff => (ItemKindName::Takeoff, None, None, Some(t[2])),
        ItemKind::Waypoint => (ItemKindName::Waypoint, Some(t[0]), Some(t[1]), Some(t[2])),
        ItemKind::Land => (ItemKindName::Land, Some(t[0]), Some(t[1]), None),
        ItemKind::ReturnToLaunch => (ItemKindName::Rtl, None, None, None),
    };
    let (yaw, yaw_deg) = match item.yaw {
        YawSetting::Hold => (None, None),
        YawSetting::FaceTravel => (Some(YawName::FaceTravel), None),
        YawSetting::Heading(h) => (None, Some((h as f64).to_degrees())),
    };
    MissionItemSpec {
        kind,
        x,
        y,
        z,
        yaw,
        yaw_deg,
        acceptance_radius_m: item.acceptance_radius_m.map(|r| r as f64),
        hold_s: item.hold_s as f64,
        speed_mps: item.speed_mps.map(|v| v as f64),
        ..MissionItemSpec::default()
    }
}

/// True for a `[mission]` home left at its default (0, 0, 0).
fn home_unset(m: &MissionSection) -> bool {
    m.home_lat == 0.0 && m.home_lon == 0.0 && m.home_alt == 0.0
}

impl Scenario {
    /// The scenario's home as a geodetic point: `mission.home_lat/lon/alt`, except that a home
    /// left at its default (0, 0, 0) with no geodetic mission item means "no home given", and
    /// PX4 SITL's default home [`GeoPoint::DEFAULT_HOME`] is used (a documented choice: ground
    /// stations and log viewers show a familiar place rather than the Gulf of Guinea). Local
    /// coordinates do not depend on it; the link's and the ULog's geodetic positions do.
    pub fn home(&self) -> GeoPoint {
        let m = &self.mission;
        let geodetic_items = m
            .items
            .iter()
            .any(|i| i.lat.is_some() || i.lon.is_some() || i.alt.is_some());
        if home_unset(m) && !geodetic_items {
            GeoPoint::DEFAULT_HOME
        } else {
            GeoPoint {
                lat_deg: m.home_lat,
                lon_deg: m.home_lon,
                alt_m: m.home_alt,
            }
        }
    }

    /// Replaces the mission with the one of a mission file (`.plan` or `QGC WPL 110`, see the
    /// module documentation), as `supertwist run --mission FILE` and `[mission] file` do.
    ///
    /// Home: the scenario's if it sets one; else the file's (plannedHomePosition, or WPL line
    /// seq 0), which becomes the scenario's; else [`GeoPoint::DEFAULT_HOME`]. The file's items
    /// are written into `mission.items` in local ENU coordinates (so that the scenario as run,
    /// [`Scenario::to_toml_string`], needs no file), `mission.file` is cleared, and the
    /// scenario's own checks of the items (distance from home, heights above the ground) are
    /// run, reported against the file's item. On error the scenario is unchanged.
    ///
    /// Returns the parsed file (its `raw` items are the ones a ground station downloads).
    pub fn set_mission_from_file(
        &mut self,
        path: &Path,
    ) -> Result<ParsedMission, MissionFileError> {
        let given = (!home_unset(&self.mission)).then(|| self.home());
        let parsed = load_mission_file_or(path, given, GeoPoint::DEFAULT_HOME)?;
        let mut mission = self.mission.clone();
        mission.home_lat = parsed.home.lat_deg;
        mission.home_lon = parsed.home.lon_deg;
        mission.home_alt = parsed.home.alt_m;
        mission.items = parsed.items.iter().map(item_spec).collect();
        mission.file = None;
        let mut check = self.clone();
        check.mission = mission;
        // Only the mission's own checks concern the file; anything else is the scenario's to
        // report (its validation runs after this in `Scenario::from_toml_str`).
        if let Err(e) = check.validate() {
            if !e.field.starts_with("mission") {
                *self = check;
                return Ok(parsed);
            }
            let prefix = "mission.items[";
            let location = e
                .field
                .strip_prefix(prefix)
                .and_then(|r| r.split(']').next())
                .and_then(|i| i.parse::<usize>().ok())
                .map_or(Location::File, Location::Item);
            return Err(MissionFileError {
                origin: path.display().to_string(),
                location,
                field: e.field.clone(),
                value: e.got.clone().unwrap_or_default(),
                expected: match &e.expected {
                    Some(x) => format!("{x} ({})", e.message),
                    None => e.message.clone(),
                },
            });
        }
        *self = check;
        Ok(parsed)
    }
}

/// Reads the scenario's `mission.file`, if it has one, relative to the directory of the scenario
/// file `origin` (an absolute path is used as it is), into its mission
/// ([`Scenario::set_mission_from_file`]). `mission.file` and `mission.items` exclude each other.
/// The error names the field `mission.file`; the caller locates it in the scenario text.
pub(super) fn resolve_scenario_file(
    scenario: &mut Scenario,
    origin: &str,
) -> Result<(), ScenarioError> {
    let Some(file) = scenario.mission.file.clone() else {
        return Ok(());
    };
    let error = |message: String, got: Option<String>, expected: Option<String>| ScenarioError {
        origin: "".into(),
        line: 0,
        column: 0,
        field: "mission.file".into(),
        message,
        got,
        expected: expected.map(Into::into),
        alternative: None,
    };
    if !scenario.mission.items.is_empty() {
        return Err(error(
            "`mission.file` and `[[mission.items]]` both given".into(),
            Some(format!("a file and {} items", scenario.mission.items.len())),
            Some("either a mission file or [[mission.items]], not both".into()),
        ));
    }
    if file.trim().is_empty() {
        return Err(error(
            "empty mission file name".into(),
            Some("\"\"".into()),
            Some("the path of a .plan or QGC WPL 110 file".into()),
        ));
    }
    let base = Path::new(origin).parent().unwrap_or(Path::new(""));
    let path = base.join(&file);
    scenario
        .set_mission_from_file(&path)
        .map(|_| ())
        .map_err(|e| error(format!("cannot use the mission file: {e}"), None, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geodetic_point_north_of_home_is_positive_y() {
        let m = MissionSection {
            home_lat: 20.0,
            home_lon: -103.0,
            home_alt: 1500.0,
            ..MissionSection::default()
        };
        // One arc-second of latitude ≈ 30.7 m at 20° N.
        let p = geodetic_to_enu(20.0 + 1.0 / 3600.0, -103.0, 1510.0, &m);
        assert!(p[0].abs() < 1e-6, "{p:?}");
        assert!((p[1] - 30.71).abs() < 0.05, "{p:?}");
        assert!((p[2] - 10.0).abs() < 1e-3, "{p:?}");
    }

    #[test]
    fn takeoff_and_land_take_the_previous_horizontal_position() {
        let text = "[sim]\ninitial_position_m = [1.0, 2.0, 0.0]\n[[mission.items]]\nkind = \"takeoff\"\nz = 5.0\n[[mission.items]]\nx = 10.0\ny = 0.0\nz = 5.0\n[[mission.items]]\nkind = \"land\"\n";
        let s = Scenario::from_toml_str(text, "t.toml").unwrap();
        let items = s.mission_items();
        assert_eq!(items[0].target, Vec3::new(1.0, 2.0, 5.0));
        assert_eq!(items[2].kind, ItemKind::Land);
        assert_eq!(items[2].target, Vec3::new(10.0, 0.0, 0.0));
    }

    fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("supertwist-mf-{}-{name}", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    }

    const WPL_NORTH: &str = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.397742\t8.545594\t488\t1\n\
        1\t0\t3\t22\t0\t0\t0\tnan\t0\t0\t5\t1\n\
        2\t0\t3\t16\t2\t0.5\t0\t90\t47.39781\t8.545594\t5\t1\n\
        3\t0\t2\t20\t0\t0\t0\t0\t0\t0\t0\t1\n";

    #[test]
    fn a_scenario_without_home_takes_the_files_and_flies_the_same_items() {
        let path = temp_file("north.waypoints", WPL_NORTH);
        let mut s = Scenario::default();
        assert_eq!(s.home(), GeoPoint::DEFAULT_HOME);
        let parsed = s.set_mission_from_file(&path).unwrap();
        assert_eq!(s.mission.home_lat, 47.397742);
        assert_eq!(s.mission.home_alt, 488.0);
        assert!(s.mission.file.is_none());
        // The scenario's items resolve to the file's, and the TOML parses back to them.
        let items = s.mission_items();
        assert_eq!(items.len(), parsed.items.len());
        for (a, b) in items.iter().zip(&parsed.items) {
            assert_eq!(a.kind, b.kind);
            assert_eq!(
                (a.hold_s, a.acceptance_radius_m),
                (b.hold_s, b.acceptance_radius_m)
            );
            if a.kind != ItemKind::Takeoff && a.kind != ItemKind::ReturnToLaunch {
                assert!((a.target - b.target).norm() < 1e-9, "{a:?} vs {b:?}");
            }
            match (a.yaw, b.yaw) {
                (YawSetting::Heading(x), YawSetting::Heading(y)) => assert!((x - y).abs() < 1e-12),
                (x, y) => assert_eq!(x, y),
            }
        }
        assert!((items[1].target.y - 7.5).abs() < 0.1, "{:?}", items[1]);
        // A heading of 90° NED (east) is 0 rad ENU.
        assert_eq!(items[1].yaw, YawSetting::Heading(0.0));
        let back = Scenario::from_toml_str(&s.to_toml_string(), "back.toml").unwrap();
        assert_eq!(back, s);
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn a_scenario_home_wins_over_the_files() {
        let path = temp_file("north2.waypoints", WPL_NORTH);
        let mut s = Scenario::default();
        s.mission.home_lat = 47.397742;
        s.mission.home_lon = 8.545594;
        s.mission.home_alt = 400.0;
        s.set_mission_from_file(&path).unwrap();
        assert_eq!(s.mission.home_alt, 400.0);
        // Relative altitudes stay relative to the scenario's home (the Earth curves 4 µm in 7.5 m).
        assert!((s.mission_items()[1].target.z - 5.0).abs() < 1e-4);
        // A home far from the file's items: refused, naming the item, the scenario unchanged.
        let mut far = Scenario::default();
        far.mission.home_lat = 47.5;
        far.mission.home_lon = 8.545594;
        let before = far.clone();
        let e = far.set_mission_from_file(&path).unwrap_err();
        assert_eq!(e.location, Location::Item(1), "{e}");
        assert!(e.to_string().contains("mission item 1"), "{e}");
        assert_eq!(far, before);
        let _ = std::fs::remove_file(path);
    }
}
