//! The checks of a scenario's values: ranges, ordering, limits. Errors carry the field path;
//! parsing adds the file, line and column.

use std::fmt;

use supertwist_control::MAX_MISSION_ITEMS;
use supertwist_model::Wind;

use super::error::{at_most, ScenarioError};
use super::limits::{
    MAX_DISTANCE_M, MAX_DT_S, MAX_KEYFRAMES, MAX_STEPS, MAX_WIND_COMPONENTS, MIN_DT_S,
};
use super::mission::resolve_item;
use super::schema::{ItemKindName, MissionItemSpec, MissionSection, Scenario, SimSection};
use crate::pilot::StickKeyframe;
use crate::schedule::ModeRequest;

impl Scenario {
    /// Checks every value. Errors carry the field path; [`Scenario::from_toml_str`] adds the
    /// file, line and column.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        validate_name(&self.name)?;
        self.vehicle.validate().map_err(|e| {
            let mut err = ScenarioError::value(
                format!("vehicle.{}", e.field),
                "invalid vehicle parameter",
                e.value,
                e.expected,
            );
            err.alternative = e.alternative.map(|(field, value, expected)| {
                Box::new(super::error::Alternative {
                    field: format!("vehicle.{field}"),
                    got: value.to_string(),
                    expected,
                })
            });
            err
        })?;
        self.controller.validate().map_err(|e| {
            ScenarioError::value(
                format!("controller.{}", e.path()),
                "value out of range",
                e.value,
                e.expected.to_string(),
            )
        })?;
        validate_sim(&self.sim)?;
        validate_mission(&self.mission, &self.sim)?;
        validate_modes(&self.modes)?;
        validate_pilot(&self.pilot)?;
        at_most(
            "wind",
            "wind components",
            self.wind.len(),
            MAX_WIND_COMPONENTS,
        )?;
        Wind::new(self.wind.clone()).validate().map_err(|e| {
            ScenarioError::value(e.field, "invalid wind component", e.value, e.expected)
        })?;
        self.sensors.validate()?;
        self.campaign.validate()?;
        Ok(())
    }
}

pub(super) fn validate_name(name: &str) -> Result<(), ScenarioError> {
    let ok = !name.is_empty()
        && name.chars().count() <= 64
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::value(
            "name",
            "not a usable scenario name",
            format!("{name:?}"),
            "1 to 64 of A-Z a-z 0-9 _ - . (not starting with `.`)",
        ))
    }
}

fn check(
    ok: bool,
    field: impl FnOnce() -> String,
    got: impl fmt::Display,
    expected: &str,
) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::value(
            field(),
            "value out of range",
            got,
            expected.trim_end(),
        ))
    }
}

fn positive(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v > 0.0,
        || field.into(),
        v,
        &format!("a finite number > 0 {unit}"),
    )
}

fn non_negative(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v >= 0.0,
        || field.into(),
        v,
        &format!("a finite number ≥ 0 {unit}"),
    )
}

fn finite(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite(),
        || field.into(),
        v,
        &format!("a finite number {unit}"),
    )
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v >= lo && v <= hi,
        || field.into(),
        v,
        &format!("a number in [{lo}, {hi}] {unit}"),
    )
}

fn validate_sim(s: &SimSection) -> Result<(), ScenarioError> {
    check(
        s.dt_s.is_finite() && s.dt_s >= MIN_DT_S && s.dt_s <= MAX_DT_S,
        || "sim.dt_s".into(),
        s.dt_s,
        &format!("a step in (0, {MAX_DT_S}] s of at least {MIN_DT_S:e} s"),
    )?;
    positive("sim.duration_s", s.duration_s, "s")?;
    check(
        s.duration_s >= s.dt_s,
        || "sim.duration_s".into(),
        s.duration_s,
        &format!("at least one step, dt = {} s", s.dt_s),
    )?;
    let steps = s.duration_s / s.dt_s;
    check(
        steps <= MAX_STEPS as f64,
        || "sim.duration_s".into(),
        s.duration_s,
        &format!(
            "at most {MAX_STEPS} steps of dt = {} s, i.e. ≤ {} s",
            s.dt_s,
            MAX_STEPS as f64 * s.dt_s
        ),
    )?;
    check(
        (1..=10_000).contains(&s.controller_every),
        || "sim.controller_every".into(),
        s.controller_every,
        "an integer in [1, 10000]",
    )?;
    check(
        s.controller_every as f64 * s.dt_s <= MAX_DT_S,
        || "sim.controller_every".into(),
        s.controller_every,
        &format!("a controller step controller_every · dt ≤ {MAX_DT_S} s"),
    )?;
    for (i, &v) in s.initial_position_m.iter().enumerate() {
        in_range(
            &format!("sim.initial_position_m[{i}]"),
            v,
            if i == 2 { 0.0 } else { -MAX_DISTANCE_M },
            MAX_DISTANCE_M,
            "m",
        )?;
    }
    finite("sim.initial_yaw_deg", s.initial_yaw_deg, "°")?;
    positive("sim.flyaway_distance_m", s.flyaway_distance_m, "m")?;
    Ok(())
}

fn validate_mission(m: &MissionSection, sim: &SimSection) -> Result<(), ScenarioError> {
    in_range("mission.home_lat", m.home_lat, -90.0, 90.0, "°")?;
    in_range("mission.home_lon", m.home_lon, -180.0, 180.0, "°")?;
    in_range("mission.home_alt", m.home_alt, -1.0e4, 1.0e5, "m")?;
    if m.items.len() > MAX_MISSION_ITEMS {
        return Err(ScenarioError::value(
            format!("mission.items[{MAX_MISSION_ITEMS}]"),
            "too many mission items",
            m.items.len(),
            format!("at most {MAX_MISSION_ITEMS} (the controller's on-board capacity)"),
        ));
    }
    let mut prev = sim.initial_position_m;
    for (i, it) in m.items.iter().enumerate() {
        let p = format!("mission.items[{i}]");
        validate_item(it, &p)?;
        if let Some(alt) = it.alt {
            // Before the conversion, which an absurd altitude would blame on lat or lon.
            in_range(
                &format!("{p}.alt"),
                alt,
                m.home_alt - MAX_DISTANCE_M,
                m.home_alt + MAX_DISTANCE_M,
                &format!("m, within {MAX_DISTANCE_M} m of mission.home_alt"),
            )?;
        }
        let (resolved, next) = resolve_item(it, m, prev);
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            let v = resolved.target[k];
            let field = if it.lat.is_some() || it.lon.is_some() || it.alt.is_some() {
                // ENU x is east (longitude), y north (latitude).
                format!("{p}.{}", ["lon", "lat", "alt"][k])
            } else {
                format!("{p}.{name}")
            };
            check(
                v.is_finite() && v.abs() <= MAX_DISTANCE_M,
                || field,
                v,
                &format!("a position within {MAX_DISTANCE_M} m of home (ENU {name} in m)"),
            )?;
        }
        if it.kind == ItemKindName::Waypoint || it.kind == ItemKindName::Takeoff {
            let field = if it.alt.is_some() { "alt" } else { "z" };
            check(
                resolved.target.z >= 0.0,
                || format!("{p}.{field}"),
                resolved.target.z,
                "a height ≥ 0 m above home (the ground)",
            )?;
        }
        prev = next;
    }
    Ok(())
}

fn validate_item(it: &MissionItemSpec, p: &str) -> Result<(), ScenarioError> {
    let local = [it.x, it.y, it.z];
    let geo = [it.lat, it.lon, it.alt];
    let has_local = local.iter().any(Option::is_some);
    let has_geo = geo.iter().any(Option::is_some);
    if has_local && has_geo {
        let field = if it.lat.is_some() {
            "lat"
        } else if it.lon.is_some() {
            "lon"
        } else {
            "alt"
        };
        return Err(ScenarioError::value(
            format!("{p}.{field}"),
            "local (x, y, z) and geodetic (lat, lon, alt) coordinates mixed in one item",
            "both",
            "either x, y, z or lat, lon, alt",
        ));
    }
    let (names, vals) = if has_geo {
        (["lat", "lon", "alt"], geo)
    } else {
        (["x", "y", "z"], local)
    };
    // Which coordinates each kind needs (n) and admits (a).
    let (need, admit): ([bool; 3], [bool; 3]) = match it.kind {
        ItemKindName::Waypoint => ([true; 3], [true; 3]),
        ItemKindName::Takeoff => ([false, false, true], [false, false, true]),
        ItemKindName::Land => ([false; 3], [true, true, false]),
        ItemKindName::Rtl => ([false; 3], [false; 3]),
    };
    let kind = match it.kind {
        ItemKindName::Waypoint => "waypoint",
        ItemKindName::Takeoff => "takeoff",
        ItemKindName::Land => "land",
        ItemKindName::Rtl => "rtl",
    };
    for k in 0..3 {
        if need[k] && vals[k].is_none() {
            return Err(ScenarioError::value(
                format!("{p}.{}", names[k]),
                format!("a {kind} item needs `{}`", names[k]),
                "nothing",
                "a number",
            ));
        }
        if !admit[k] && vals[k].is_some() {
            return Err(ScenarioError::value(
                format!("{p}.{}", names[k]),
                format!("a {kind} item takes no `{}`", names[k]),
                vals[k].unwrap_or_default(),
                match it.kind {
                    ItemKindName::Takeoff => "only z (or alt) on a takeoff",
                    ItemKindName::Land => "only x, y (or lat, lon) on a land",
                    _ => "no position on an rtl",
                },
            ));
        }
        if let Some(v) = vals[k] {
            finite(&format!("{p}.{}", names[k]), v, "")?;
        }
    }
    if has_geo {
        if let Some(lat) = it.lat {
            in_range(&format!("{p}.lat"), lat, -90.0, 90.0, "°")?;
        }
        if let Some(lon) = it.lon {
            in_range(&format!("{p}.lon"), lon, -180.0, 180.0, "°")?;
        }
    }
    if it.yaw.is_some() && it.yaw_deg.is_some() {
        return Err(ScenarioError::value(
            format!("{p}.yaw_deg"),
            "`yaw` and `yaw_deg` both given",
            "both",
            "either yaw = \"hold\" | \"face_travel\" or yaw_deg = <heading in degrees>",
        ));
    }
    if let Some(v) = it.yaw_deg {
        finite(&format!("{p}.yaw_deg"), v, "°")?;
    }
    if let Some(v) = it.acceptance_radius_m {
        positive(&format!("{p}.acceptance_radius_m"), v, "m")?;
    }
    non_negative(&format!("{p}.hold_s"), it.hold_s, "s")?;
    if let Some(v) = it.speed_mps {
        positive(&format!("{p}.speed_mps"), v, "m/s")?;
    }
    Ok(())
}

/// A time `t` (s, ≥ 0) of an entry of a list sorted by time, after the previous entry's `prev`
/// (`what` names an entry).
fn sorted_time(field: &str, t: f64, prev: f64, what: &str) -> Result<(), ScenarioError> {
    non_negative(field, t, "s")?;
    check(
        t >= prev,
        || field.into(),
        t,
        &format!("≥ the previous {what}'s time {prev} s ({what}s sorted by time)"),
    )
}

fn validate_modes(modes: &[ModeRequest]) -> Result<(), ScenarioError> {
    at_most("modes", "mode requests", modes.len(), MAX_KEYFRAMES)?;
    let mut prev = 0.0;
    for (i, m) in modes.iter().enumerate() {
        sorted_time(&format!("modes[{i}].t_s"), m.t_s, prev, "request")?;
        prev = m.t_s;
    }
    Ok(())
}

fn validate_pilot(keys: &[StickKeyframe]) -> Result<(), ScenarioError> {
    at_most("pilot", "stick keyframes", keys.len(), MAX_KEYFRAMES)?;
    let mut prev = 0.0;
    for (i, k) in keys.iter().enumerate() {
        let p = format!("pilot[{i}]");
        sorted_time(&format!("{p}.t_s"), k.t_s, prev, "keyframe")?;
        prev = k.t_s;
        in_range(&format!("{p}.roll"), k.roll, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.pitch"), k.pitch, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.yaw"), k.yaw, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.throttle"), k.throttle, 0.0, 1.0, "(stick)")?;
    }
    Ok(())
}
