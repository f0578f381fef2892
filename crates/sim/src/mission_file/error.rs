//! Where a mission file is wrong and why ([`MissionFileError`]), and the context the format
//! parsers build their errors with.

use std::fmt;

use supertwist_control::MAX_MISSION_ITEMS;

use super::mavlink_item::RawItem;
use crate::frames::GeoPoint;

/// Where in a file a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole.
    File,
    /// A line (1-based), for text files.
    Line(usize),
    /// A mission item (0-based index in `mission.items`), for `.plan` files.
    Item(usize),
    /// A line and column (1-based) of a JSON syntax error.
    LineColumn(usize, usize),
}

/// A mission file that cannot be used: names the file, where, the field, the value and what was
/// expected.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionFileError {
    /// The file name (or other origin) as the user gave it.
    pub origin: String,
    /// Where in the file.
    pub location: Location,
    /// The field (`frame`, `params[3]`, `mission.plannedHomePosition`, ...); empty for syntax
    /// errors.
    pub field: String,
    /// The offending value, printed (shortened to 80 characters).
    pub value: String,
    /// What was expected.
    pub expected: String,
}

impl fmt::Display for MissionFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        match self.location {
            Location::File => {}
            Location::Line(l) => write!(f, ":{l}")?,
            Location::Item(i) => write!(f, ": mission item {i}")?,
            Location::LineColumn(l, c) => write!(f, ":{l}:{c}")?,
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        write!(f, ": got {}, expected {}", self.value, self.expected)
    }
}

impl std::error::Error for MissionFileError {}

fn shorten(s: &str) -> String {
    let mut out: String = s.chars().take(80).collect();
    if s.chars().count() > 80 {
        out.push('…');
    }
    out
}

pub(super) struct Ctx<'a> {
    pub origin: &'a str,
    /// The home used when neither the caller nor the file gives one.
    pub fallback_home: Option<GeoPoint>,
}

impl Ctx<'_> {
    /// An error at `location`.
    pub(super) fn err(
        &self,
        location: Location,
        field: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> MissionFileError {
        MissionFileError {
            origin: self.origin.to_string(),
            location,
            field: field.into(),
            value: shorten(&value.to_string()),
            expected: expected.into(),
        }
    }
}

impl Ctx<'_> {
    /// The error of a file with more than [`MAX_MISSION_ITEMS`] items, at `loc`.
    pub(super) fn too_many(&self, loc: Location) -> MissionFileError {
        self.err(
            loc,
            "",
            format!("more than {MAX_MISSION_ITEMS} mission items"),
            format!("at most {MAX_MISSION_ITEMS} items (MAX_MISSION_ITEMS of the controller)"),
        )
    }
}

/// What a format parser read: the raw items, where each one is in the file, and the file's
/// home if it declares one.
pub(super) struct FileItems {
    /// The items as MAVLink carries them.
    pub raw: Vec<RawItem>,
    /// Where each item is (same length as `raw`).
    pub locations: Vec<Location>,
    /// The home the file declares.
    pub file_home: Option<GeoPoint>,
}
