//! QGroundControl `.plan` files (JSON): `mission.plannedHomePosition` and the SimpleItems of
//! `mission.items`.

use supertwist_control::MAX_MISSION_ITEMS;

use super::error::{Ctx, FileItems, Location, MissionFileError};
use super::mavlink_item::RawItem;
use crate::frames::GeoPoint;

/// Reads the items of a `.plan` JSON document.
pub(super) fn parse_plan(text: &str, ctx: &Ctx) -> Result<FileItems, MissionFileError> {
    use serde_json::Value;
    let root: Value = serde_json::from_str(text).map_err(|e| {
        ctx.err(
            Location::LineColumn(e.line(), e.column()),
            "",
            format!("invalid JSON ({e})"),
            "a QGroundControl .plan JSON document",
        )
    })?;
    let f = Location::File;
    let obj = root.as_object().ok_or_else(|| {
        ctx.err(
            f,
            "",
            "a JSON value that is not an object",
            "a .plan object",
        )
    })?;
    if let Some(ft) = obj.get("fileType") {
        if ft.as_str() != Some("Plan") {
            return Err(ctx.err(f, "fileType", ft, "\"Plan\""));
        }
    }
    let mission = obj
        .get("mission")
        .ok_or_else(|| ctx.err(f, "mission", "no such field", "a `mission` object"))?;
    let mission = mission
        .as_object()
        .ok_or_else(|| ctx.err(f, "mission", mission, "an object"))?;
    let file_home = match mission.get("plannedHomePosition") {
        None | Some(Value::Null) => None,
        Some(v) => {
            let arr = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
                ctx.err(
                    f,
                    "mission.plannedHomePosition",
                    v,
                    "[latitude, longitude, altitude AMSL]",
                )
            })?;
            let mut c = [0.0; 3];
            for (i, x) in arr.iter().enumerate() {
                c[i] = x.as_f64().ok_or_else(|| {
                    ctx.err(
                        f,
                        format!("mission.plannedHomePosition[{i}]"),
                        x,
                        "a number",
                    )
                })?;
            }
            let h = GeoPoint {
                lat_deg: c[0],
                lon_deg: c[1],
                alt_m: c[2],
            };
            h.validate().map_err(|e| {
                ctx.err(f, "mission.plannedHomePosition", e, "a valid home position")
            })?;
            Some(h)
        }
    };
    let items_v = mission.get("items").ok_or_else(|| {
        ctx.err(
            f,
            "mission.items",
            "no such field",
            "an array of mission items",
        )
    })?;
    let items = items_v
        .as_array()
        .ok_or_else(|| ctx.err(f, "mission.items", items_v, "an array of mission items"))?;
    if items.len() > MAX_MISSION_ITEMS {
        return Err(ctx.too_many(f));
    }
    let mut raw = Vec::with_capacity(items.len());
    let mut locations = Vec::with_capacity(items.len());
    for (i, it) in items.iter().enumerate() {
        let loc = Location::Item(i);
        let o = it
            .as_object()
            .ok_or_else(|| ctx.err(loc, "", it, "a mission item object"))?;
        match o.get("type").and_then(Value::as_str) {
            Some("SimpleItem") => {}
            Some("ComplexItem") => {
                let kind = o
                    .get("complexItemType")
                    .and_then(Value::as_str)
                    .unwrap_or("unknown");
                return Err(ctx.err(
                    loc,
                    "type",
                    format!("a ComplexItem ({kind})"),
                    "a SimpleItem: complex items (surveys, corridor and structure scans) are not \
                     supported; convert them to waypoints in QGroundControl first",
                ));
            }
            _ => {
                return Err(ctx.err(
                    loc,
                    "type",
                    o.get("type")
                        .map_or("no type".to_string(), |t| t.to_string()),
                    "\"SimpleItem\"",
                ))
            }
        }
        let int_field = |name: &'static str, max: u64| -> Result<u64, MissionFileError> {
            let v = o
                .get(name)
                .ok_or_else(|| ctx.err(loc, name, "no such field", "an integer"))?;
            v.as_u64()
                .filter(|x| *x <= max)
                .ok_or_else(|| ctx.err(loc, name, v, format!("an integer within 0..{max}")))
        };
        let command = int_field("command", u16::MAX as u64)? as u16;
        let frame = int_field("frame", u8::MAX as u64)? as u8;
        let pv = o.get("params").ok_or_else(|| {
            ctx.err(
                loc,
                "params",
                "no such field",
                "an array of 7 numbers or nulls",
            )
        })?;
        let pa = pv
            .as_array()
            .filter(|a| a.len() == 7)
            .ok_or_else(|| ctx.err(loc, "params", pv, "an array of 7 numbers or nulls"))?;
        let mut p = [0.0f64; 7];
        for (k, x) in pa.iter().enumerate() {
            p[k] = match x {
                Value::Null => f64::NAN,
                Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
                other => {
                    return Err(ctx.err(loc, format!("params[{k}]"), other, "a number or null"))
                }
            };
        }
        raw.push(RawItem {
            command,
            frame,
            params: [p[0], p[1], p[2], p[3]],
            x: p[4],
            y: p[5],
            z: p[6],
        });
        locations.push(loc);
    }
    Ok(FileItems {
        raw,
        locations,
        file_home,
    })
}

/// A `.plan` item's fields are `params[k]`: renames the fields of an item error
/// ([`Location::Item`]) from the MAVLink names the item conversion uses.
pub(super) fn item_field_names(mut e: MissionFileError) -> MissionFileError {
    // Item fields of a .plan are params[k].
    if let Location::Item(_) = e.location {
        e.field = match e.field.as_str() {
            "param1" => "params[0]".into(),
            "param2" => "params[1]".into(),
            "param4" => "params[3]".into(),
            "latitude" | "x" | "position" => "params[4]".into(),
            "longitude" | "y" => "params[5]".into(),
            "altitude" => "params[6]".into(),
            other => other.to_string(),
        };
    }
    e
}
