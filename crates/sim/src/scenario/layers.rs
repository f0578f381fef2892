//! Scenario layering: a file that starts with `base = "forest_fire"` (a built-in name) or
//! `base = "path/to/file.toml"` (relative to the file) is a delta over that base.
//!
//! The layers merge on the TOML level, before the scenario is deserialised:
//! - a table merges field by field (a field the delta sets replaces the base's, the others are
//!   kept);
//! - an array of tables (`[[mission.items]]`, `[[modes]]`, `[[pilot]]`, `[[wind]]`) replaces the
//!   base's array, unless the delta names it in a top-level `append = ["wind", ...]`: then the
//!   delta's entries follow the base's;
//! - every other value replaces the base's;
//! - `name` is not inherited: a delta without one is named after its file.
//!
//! Bases chain (a base may have a base), up to [`MAX_BASE_DEPTH`] files; a cycle is an error
//! that names the chain. Each layer is also read on its own, so that a wrong field or type is
//! reported with the file, line and column where it was written.

use std::path::{Path, PathBuf};

use toml::de::DeTable;
use toml::{Table, Value};

use super::error::ScenarioError;
use super::parse::{locate_toml_error, read_text, FOREST_FIRE_ORIGIN, FOREST_FIRE_TOML};
use super::schema::Scenario;
use super::{shape, spans};

/// The key naming a scenario's base.
pub const BASE_KEY: &str = "base";
/// The key listing the arrays of tables a delta appends to instead of replacing.
pub const APPEND_KEY: &str = "append";
/// The arrays of tables that `append` may name.
pub const ARRAYS_OF_TABLES: [&str; 4] = ["mission.items", "modes", "pilot", "wind"];
/// Built-in bases: (name, TOML text, origin in errors).
pub const BUILT_IN_BASES: [(&str, &str, &str); 1] =
    [("forest_fire", FOREST_FIRE_TOML, FOREST_FIRE_ORIGIN)];
/// Longest chain of bases followed (the file itself not counted).
pub const MAX_BASE_DEPTH: usize = 16;

/// One file of a chain, for locating errors of the merged scenario.
#[derive(Clone, Debug)]
pub(super) struct Layer {
    /// The name in errors (the path, or the built-in's origin).
    pub origin: String,
    /// Its text, with the `base` and `append` keys blanked out (same byte offsets).
    pub text: String,
}

/// A layered scenario resolved to one TOML document.
pub(super) struct Resolved {
    /// The merged document, as TOML text.
    pub merged: String,
    /// The bases, nearest first (the file itself is not included).
    pub bases: Vec<Layer>,
    /// The file, with `base` and `append` blanked out.
    pub own: String,
}

/// True if `text` is a TOML document with a top-level `base` key.
pub(super) fn has_base(text: &str) -> bool {
    text.parse::<Table>()
        .map(|t| t.contains_key(BASE_KEY))
        .unwrap_or(false)
}

/// Resolves the chain of `text` (named `origin`, relative bases found beside it) into one
/// document.
pub(super) fn resolve(text: &str, origin: &str) -> Result<Resolved, ScenarioError> {
    let mut chain = vec![chain_id_of_origin(origin)];
    let mut names = vec![origin.to_string()];
    let mut bases = Vec::new();
    let mut merged = resolve_table(text, origin, &mut chain, &mut names, &mut bases)?;
    let own: Table = text
        .parse()
        .map_err(|e| locate_toml_error(text, origin, &e))?;
    if !own.contains_key("name") {
        merged.remove("name");
    }
    let merged = toml::to_string(&merged).map_err(|e| {
        ScenarioError::document(
            origin,
            format!("the merged scenario cannot be written: {e}"),
        )
    })?;
    bases.reverse();
    Ok(Resolved {
        merged,
        bases,
        own: blank_layer_keys(text),
    })
}

/// The merged table of `text` and its bases; `bases` gets each base, farthest last.
fn resolve_table(
    text: &str,
    origin: &str,
    chain: &mut Vec<String>,
    names: &mut Vec<String>,
    bases: &mut Vec<Layer>,
) -> Result<Table, ScenarioError> {
    let mut table: Table = text
        .parse()
        .map_err(|e| locate_toml_error(text, origin, &e))?;
    check_layer_fields(text, origin)?;
    let base = table.remove(BASE_KEY);
    let append = table.remove(APPEND_KEY);
    let appends = appends_of(append.as_ref(), text, origin)?;
    let Some(base) = base else {
        if append.is_some() {
            return Err(at_key(
                text,
                origin,
                APPEND_KEY,
                "`append` needs a `base` to append to",
            ));
        }
        return Ok(table);
    };
    let Some(spec) = base.as_str() else {
        return Err(ScenarioError {
            expected: Some(
                format!(
                    "a string: a built-in name ({}) or a path relative to this file",
                    built_in_names()
                )
                .into(),
            ),
            got: Some(base.to_string()),
            ..at_key(text, origin, BASE_KEY, "the base is not a string")
        });
    };
    let (b_origin, b_text, id) = load_base(spec, origin).map_err(|message| ScenarioError {
        got: Some(format!("\"{spec}\"")),
        expected: Some(
            format!(
                "a built-in name ({}) or a readable scenario file relative to this file",
                built_in_names()
            )
            .into(),
        ),
        ..at_key(text, origin, BASE_KEY, &message)
    })?;
    if let Some(i) = chain.iter().position(|c| *c == id) {
        let mut shown: Vec<&str> = names[i..].iter().map(String::as_str).collect();
        shown.push(&b_origin);
        return Err(at_key(
            text,
            origin,
            BASE_KEY,
            &format!("the chain of bases is a cycle: {}", shown.join(" -> ")),
        ));
    }
    if chain.len() > MAX_BASE_DEPTH {
        return Err(ScenarioError {
            expected: Some(format!("at most {MAX_BASE_DEPTH} bases in a chain").into()),
            ..at_key(
                text,
                origin,
                BASE_KEY,
                &format!("the chain of bases is too long: {}", names.join(" -> ")),
            )
        });
    }
    chain.push(id);
    names.push(b_origin.clone());
    let mut merged = resolve_table(&b_text, &b_origin, chain, names, bases)?;
    bases.push(Layer {
        origin: b_origin,
        text: blank_layer_keys(&b_text),
    });
    merge(&mut merged, table, &appends, "");
    Ok(merged)
}

/// Merges `delta` into `base`: tables field by field, the arrays named in `appends` extended,
/// everything else replaced.
fn merge(base: &mut Table, delta: Table, appends: &[String], path: &str) {
    for (k, v) in delta {
        let p = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(d)) => merge(b, d, appends, &p),
            (Some(Value::Array(b)), Value::Array(d)) if appends.contains(&p) => b.extend(d),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The arrays named by `append` (checked against [`ARRAYS_OF_TABLES`]).
fn appends_of(v: Option<&Value>, text: &str, origin: &str) -> Result<Vec<String>, ScenarioError> {
    let Some(v) = v else { return Ok(Vec::new()) };
    let expected = Some(format!(
        "an array of the names {}",
        ARRAYS_OF_TABLES
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let bad = |got: String| ScenarioError {
        expected: expected.clone().map(Into::into),
        got: Some(got),
        ..at_key(
            text,
            origin,
            APPEND_KEY,
            "not an array of tables to append to",
        )
    };
    let Some(items) = v.as_array() else {
        return Err(bad(v.to_string()));
    };
    items
        .iter()
        .map(|i| match i.as_str() {
            Some(s) if ARRAYS_OF_TABLES.contains(&s) => Ok(s.to_string()),
            _ => Err(bad(i.to_string())),
        })
        .collect()
}

fn built_in_names() -> String {
    BUILT_IN_BASES
        .iter()
        .map(|b| format!("\"{}\"", b.0))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The identity of a file in a chain: its canonical path, or the built-in's name.
fn chain_id_of_origin(origin: &str) -> String {
    if let Some(b) = BUILT_IN_BASES.iter().find(|b| b.2 == origin) {
        return format!("built-in:{}", b.0);
    }
    std::fs::canonicalize(origin)
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| origin.to_string())
}

/// (origin, text, chain identity) of the base `spec` named in the file `from`.
fn load_base(spec: &str, from: &str) -> Result<(String, String, String), String> {
    if let Some(b) = BUILT_IN_BASES.iter().find(|b| b.0 == spec) {
        return Ok((
            b.2.to_string(),
            b.1.to_string(),
            format!("built-in:{}", b.0),
        ));
    }
    let dir = Path::new(from).parent().unwrap_or(Path::new(""));
    let path: PathBuf = dir.join(spec);
    let origin = path.display().to_string();
    let text = read_text(&path, &origin).map_err(|e| format!("cannot read the base: {e}"))?;
    let id = chain_id_of_origin(&origin);
    Ok((origin, text, id))
}

/// Each layer alone must deserialise (every field has a default), so that a wrong field or
/// type is reported where it was written.
fn check_layer_fields(text: &str, origin: &str) -> Result<(), ScenarioError> {
    let blanked = blank_layer_keys(text);
    match toml::from_str::<Scenario>(&blanked) {
        Ok(_) => Ok(()),
        Err(e) => Err(shape::section_as_array(&blanked, origin)
            .unwrap_or_else(|| locate_toml_error(&blanked, origin, &e))),
    }
}

/// `text` with its top-level `base` and `append` entries replaced by spaces (newlines kept), so
/// that it reads as a plain scenario with the same byte offsets.
pub(super) fn blank_layer_keys(text: &str) -> String {
    let (doc, _) = DeTable::parse_recoverable(text);
    let mut bytes = text.as_bytes().to_vec();
    for key in [BASE_KEY, APPEND_KEY] {
        let Some(value) = doc.get_ref().get(key) else {
            continue;
        };
        let span = value.span();
        let line_start = text[..span.start].rfind('\n').map_or(0, |i| i + 1);
        for b in &mut bytes[line_start..span.end.min(text.len())] {
            if *b != b'\n' && *b != b'\r' {
                *b = b' ';
            }
        }
    }
    // Only ASCII bytes were replaced by spaces, within whole lines.
    String::from_utf8(bytes).unwrap_or_else(|_| text.to_string())
}

/// True if the TOML `text` itself holds the value at the dotted `path` (`a.b[2].c`), not only
/// one of its ancestors.
pub(super) fn writes(text: &str, path: &str) -> bool {
    let Ok(table) = text.parse::<Table>() else {
        return false;
    };
    let mut value: Option<&Value> = None;
    for part in path.split('.') {
        let (key, rest) = part.split_once('[').unwrap_or((part, ""));
        let next = match value {
            None => table.get(key),
            Some(v) => v.as_table().and_then(|t| t.get(key)),
        };
        let Some(mut v) = next else { return false };
        for index in rest.split('[') {
            let Some(i) = index.trim_end_matches(']').parse::<usize>().ok() else {
                continue;
            };
            match v.as_array().and_then(|a| a.get(i)) {
                Some(x) => v = x,
                None => return false,
            }
        }
        value = Some(v);
    }
    value.is_some()
}

/// An error located at the top-level `key` of `text`.
fn at_key(text: &str, origin: &str, key: &str, message: &str) -> ScenarioError {
    let (doc, _) = DeTable::parse_recoverable(text);
    let (line, column) = spans::span_of_path(&doc, key)
        .map(|s| spans::line_col(text, s.start))
        .unwrap_or((1, 1));
    ScenarioError {
        line,
        column,
        field: key.into(),
        ..ScenarioError::document(origin, message)
    }
}

impl Scenario {
    /// A warning for a scenario that flies nothing: no mission, no mode schedule and no stick
    /// keyframes, so the vehicle keeps its initial mode with centred sticks for the whole run.
    /// `None` when any of the three is given.
    pub fn idle_warning(&self) -> Option<String> {
        if !self.mission.items.is_empty() || !self.modes.is_empty() || !self.pilot.is_empty() {
            return None;
        }
        let start = if self.sim.initial_position_m[2] > 0.0 {
            "with centred sticks from its initial height"
        } else {
            "with centred sticks, so it never leaves the ground"
        };
        Some(format!(
            "scenario `{}` has no mission, no mode schedule ([[modes]]) and no stick input \
             ([[pilot]]): the vehicle stays in {} mode {start}, for the whole {} s. To fly the \
             paper's mission with your changes, add `base = \"forest_fire\"` at the top of the \
             file.",
            self.name,
            self.sim.initial_mode.flight_mode().name(),
            self.duration_s()
        ))
    }
}
