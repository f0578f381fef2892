//! Scenario files: TOML, serde, every field optional, errors that name file, line, column and field.
//!
//! A scenario has these sections (all optional; see each struct for its fields and defaults):
//!
//! | section | type | what |
//! |---|---|---|
//! | `name` | string | the scenario's name, used for the output folder |
//! | `[vehicle]` | [`Params`](supertwist_model::Params) | the plant's true parameters (Table I by default) |
//! | `[controller.nominal]`, `[controller.gains]`, `[controller.limits]`, `[controller.pid]`, `[controller] law` | [`ControllerConfig`](supertwist_control::ControllerConfig) | the controller's configuration (the control crate's type, read with its `serde` feature) |
//! | `[sim]` | [`SimSection`] | step, duration, integrator, dynamics, seed, initial state |
//! | `[mission]`, `[[mission.items]]` | [`MissionSection`] | home point and the autonomous mission |
//! | `[[modes]]` | [`ModeRequest`](crate::schedule::ModeRequest) | the switching signal ρ(t) |
//! | `[[pilot]]` | [`StickKeyframe`](crate::pilot::StickKeyframe) | the pilot's stick keyframes |
//! | `[[wind]]` | [`WindComponent`](supertwist_model::WindComponent) | the plant's wind components |
//! | `[sensors]` | [`SensorsSection`] | GPS, barometer and IMU models of the estimate (perfect by default) |
//! | `[battery]` | [`BatterySection`] | the battery pack and the low-battery failsafe |
//! | `[campaign]` | [`CampaignSection`](crate::campaign::CampaignSection) | distributions of a Monte-Carlo campaign |
//!
//! Parsing has two stages. serde (with `deny_unknown_fields`) checks names and types; then
//! [`Scenario::validate`] checks values (ranges, ordering, limits). Either way the
//! [`ScenarioError`] names the file, the line and column of the offending key or value, the
//! field path, the value and what was expected.
//!
//! # Limits
//! Explicit, so that no input can make a run hang or exhaust memory:
//! - file size at most [`MAX_FILE_BYTES`] (1 MiB), checked before reading the file whole;
//! - at most [`MAX_STEPS`] plant steps (duration / dt);
//! - at most [`MAX_MISSION_ITEMS`](supertwist_control::MAX_MISSION_ITEMS) mission items (the controller's on-board capacity);
//! - at most [`MAX_KEYFRAMES`] `[[modes]]` entries and as many `[[pilot]]` keyframes;
//! - at most [`MAX_WIND_COMPONENTS`] `[[wind]]` components;
//! - dt between [`MIN_DT_S`] (1 µs) and [`MAX_DT_S`] (0.1 s), and a duration of at least one
//!   step;
//! - every mission position within [`MAX_DISTANCE_M`] of home;
//! - integers (seeds) at most 2⁶³ − 1: TOML integers are signed 64-bit, and the scenario as run
//!   must be written back;
//! - every fixed-length array exactly its length, and every section a table (serde alone would
//!   ignore extra elements and read a section from an array of its fields in order).
//!
//! Memory while parsing is bounded by the file size: the worst 1 MiB file found (350 000 empty
//! inline tables) peaks at about 150 MB of heap before a count limit refuses it, and a larger
//! file is refused after reading at most `MAX_FILE_BYTES + 1` bytes (both measured by
//! `tests/scenario_parse_memory_is_bounded.rs`). Nesting deeper than the TOML parser's recursion
//! limit is refused by the parser.
//!
//! # Files
//! [`schema`] the sections and their defaults; [`sensors`] the `[sensors]` section; `limits`
//! the documented limits; `error` [`ScenarioError`]; `parse` reading a file, `validate` the
//! checks of values, `mission` the mission items and mission files, `shape` the document's
//! shape against the parsed scenario, [`spans`] locations in the document, `commented` the
//! default scenario written out with comments.

pub mod battery;
mod commented;
pub(crate) mod error;
pub mod layers;
pub(crate) mod limits;
mod mission;
mod parse;
pub mod schema;
pub mod sensors;
mod shape;
pub mod spans;
mod validate;

pub use battery::{BatterySection, LowBatteryAction};
pub use error::ScenarioError;
pub use limits::{
    MAX_DISTANCE_M, MAX_DT_S, MAX_FILE_BYTES, MAX_KEYFRAMES, MAX_STEPS, MAX_WIND_COMPONENTS,
    MIN_DT_S,
};
pub use mission::item_spec;
pub use parse::{FOREST_FIRE_ORIGIN, FOREST_FIRE_TOML};
pub use schema::{
    ItemKindName, LogSection, MissionItemSpec, MissionSection, Scenario, SimSection, UlogRates,
    YawName,
};
pub use sensors::{
    BaroSection, EstimatorKind, EstimatorSection, GpsSection, ImuSection, MagSection,
    SensorsSection,
};
