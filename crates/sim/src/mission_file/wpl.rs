//! `QGC WPL 110` text files: a header line, then one tab-separated line per item (line
//! `seq 0` is the home position).

use supertwist_control::MAX_MISSION_ITEMS;

use super::error::{Ctx, FileItems, Location, MissionFileError};
use super::mavlink_item::{RawItem, FRAME_GLOBAL, FRAME_GLOBAL_INT};
use crate::frames::GeoPoint;

const WPL_FIELDS: [&str; 12] = [
    "seq",
    "current",
    "frame",
    "command",
    "param1",
    "param2",
    "param3",
    "param4",
    "latitude/x",
    "longitude/y",
    "altitude/z",
    "autocontinue",
];

/// Reads the items of a `QGC WPL 110` text (from its header on).
pub(super) fn parse_wpl(text: &str, ctx: &Ctx) -> Result<FileItems, MissionFileError> {
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    // Header (the first non-blank line).
    let (hline, header) = loop {
        match lines.next() {
            Some((n, l)) if l.trim().is_empty() => {
                let _ = n;
                continue;
            }
            Some((n, l)) => break (n, l.trim()),
            None => {
                return Err(ctx.err(
                    Location::Line(1),
                    "",
                    "an empty file",
                    "the header `QGC WPL 110`",
                ))
            }
        }
    };
    let mut hwords = header.split_whitespace();
    if hwords.next() != Some("QGC")
        || hwords.next() != Some("WPL")
        || hwords.next() != Some("110")
        || hwords.next().is_some()
    {
        return Err(ctx.err(
            Location::Line(hline),
            "header",
            format!("`{header}`"),
            "`QGC WPL 110`",
        ));
    }
    let mut raw = Vec::new();
    let mut locations = Vec::new();
    let mut file_home = None;
    let mut expected_seq: u64 = 0;
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let loc = Location::Line(n);
        let tabbed: Vec<&str> = line.split('\t').map(str::trim).collect();
        let fields: Vec<&str> = if tabbed.len() == 12 {
            tabbed
        } else {
            line.split_whitespace().collect()
        };
        if fields.len() != 12 {
            return Err(ctx.err(
                loc,
                "",
                format!("{} fields in `{}`", fields.len(), line.trim()),
                "12 tab-separated fields: seq current frame command param1..param4 lat lon alt autocontinue",
            ));
        }
        let int = |i: usize, max: u64| -> Result<u64, MissionFileError> {
            fields[i]
                .parse::<u64>()
                .ok()
                .filter(|v| *v <= max)
                .ok_or_else(|| {
                    ctx.err(
                        loc,
                        WPL_FIELDS[i],
                        format!("`{}`", fields[i]),
                        format!("an integer within 0..{max}"),
                    )
                })
        };
        let num = |i: usize| -> Result<f64, MissionFileError> {
            fields[i]
                .parse::<f64>()
                .map_err(|_| ctx.err(loc, WPL_FIELDS[i], format!("`{}`", fields[i]), "a number"))
        };
        let seq = int(0, u16::MAX as u64)?;
        if seq != expected_seq {
            return Err(ctx.err(
                loc,
                "seq",
                seq,
                format!("{expected_seq} (items numbered from 0, home first, in order)"),
            ));
        }
        expected_seq += 1;
        let _current = int(1, 1)?;
        let frame = int(2, u8::MAX as u64)? as u8;
        let command = int(3, u16::MAX as u64)? as u16;
        let params = [num(4)?, num(5)?, num(6)?, num(7)?];
        let (x, y, z) = (num(8)?, num(9)?, num(10)?);
        let _autocontinue = int(11, 1)?;
        if seq == 0 {
            // Home: only a global frame carries a usable position; 0/0 means "unknown".
            if matches!(frame, FRAME_GLOBAL | FRAME_GLOBAL_INT) && !(x == 0.0 && y == 0.0) {
                let h = GeoPoint {
                    lat_deg: x,
                    lon_deg: y,
                    alt_m: z,
                };
                h.validate()
                    .map_err(|e| ctx.err(loc, "home (seq 0)", e, "a valid home position"))?;
                file_home = Some(h);
            }
            continue;
        }
        if raw.len() >= MAX_MISSION_ITEMS {
            return Err(ctx.too_many(loc));
        }
        raw.push(RawItem {
            command,
            frame,
            params,
            x,
            y,
            z,
        });
        locations.push(loc);
    }
    Ok(FileItems {
        raw,
        locations,
        file_home,
    })
}
