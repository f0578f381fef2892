//! The shape of a scenario document against the shape of the scenario it was read into.
//!
//! serde, left to itself, accepts two things a scenario must not:
//! - a fixed-length array given longer than its length (`lambda = [1, 2, 3, 4, 5, 6, 7]`): the
//!   first N elements are read and the rest silently dropped;
//! - a section given as an array of its fields in order (`sim = [0.002, 5.0]`, or `[[sim]]`):
//!   serde reads a struct from a sequence as well as from a table.
//!
//! Both are found by walking the document beside the scenario serialised back to TOML, which has
//! every field in its one accepted form (each type serialises to the form it is documented to be
//! read from; a type that accepted two forms would need its own rule here).

use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::error::{clip, ScenarioError};
use super::schema::Scenario;
use super::spans;

/// A value whose shape the scenario does not take in.
struct Mismatch {
    field: String,
    span: Range<usize>,
    message: String,
    got: String,
    expected: String,
}

/// Checks the document `text` (already parsed successfully into `scenario`) against the scenario
/// serialised back. Errors name the field, its line and column.
pub(super) fn check_parsed(
    text: &str,
    origin: &str,
    scenario: &Scenario,
) -> Result<(), ScenarioError> {
    let reference = match toml::Table::try_from(scenario) {
        Ok(t) => t,
        Err(e) => {
            // An integer beyond i64 (serde reads up to u64::MAX) is the one known cause.
            if let Some(m) = DeTable::parse(text)
                .ok()
                .and_then(|doc| wide_integer(doc.get_ref(), ""))
            {
                return Err(located(text, origin, m));
            }
            return Err(ScenarioError {
                origin: origin.into(),
                line: 0,
                column: 0,
                field: String::new(),
                message: clip(
                    &format!("the scenario cannot be written back as TOML: {e}"),
                    400,
                ),
                got: None,
                expected: None,
                alternative: None,
            });
        }
    };
    let Ok(doc) = DeTable::parse(text) else {
        return Ok(());
    };
    match walk_table(doc.get_ref(), &reference, "", true) {
        Some(m) => Err(located(text, origin, m)),
        None => Ok(()),
    }
}

/// For a document that serde refused: if a section is given as an array (`[[sim]]`), an error
/// that says so (serde's own message would name the section's first field's type instead).
pub(super) fn section_as_array(text: &str, origin: &str) -> Option<ScenarioError> {
    let reference = toml::Table::try_from(Scenario::default()).ok()?;
    let doc = DeTable::parse(text).ok()?;
    walk_table(doc.get_ref(), &reference, "", false).map(|m| located(text, origin, m))
}

/// The first integer of the document beyond i64, which TOML cannot hold and the scenario as run
/// could not be written back with.
fn wide_integer(doc: &DeTable<'_>, path: &str) -> Option<Mismatch> {
    fn value(v: &Spanned<DeValue<'_>>, path: String) -> Option<Mismatch> {
        match v.get_ref() {
            DeValue::Integer(i) if i64::from_str_radix(i.as_str(), i.radix()).is_err() => {
                Some(Mismatch {
                    message: "integer out of range".into(),
                    got: i.as_str().to_string(),
                    expected: "an integer in [0, 2^63 - 1] (TOML integers are signed 64-bit)"
                        .into(),
                    field: path,
                    span: v.span(),
                })
            }
            DeValue::Table(t) => wide_integer(t, &path),
            DeValue::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, x)| value(x, format!("{path}[{i}]"))),
            _ => None,
        }
    }
    doc.iter().find_map(|(k, v)| {
        let key: &str = k.get_ref();
        value(
            v,
            if path.is_empty() {
                key.to_string()
            } else {
                format!("{path}.{key}")
            },
        )
    })
}

fn located(text: &str, origin: &str, m: Mismatch) -> ScenarioError {
    let (line, column) = spans::line_col(text, m.span.start);
    ScenarioError {
        origin: origin.into(),
        line,
        column,
        field: clip(&m.field, 120),
        message: m.message,
        got: Some(clip(&m.got, 60)),
        expected: Some(m.expected.into()),
        alternative: None,
    }
}

/// The first mismatch of `doc` against `reference`, in document order. `lengths`: also compare
/// array lengths (only against the scenario actually read, where every array has its length).
fn walk_table(
    doc: &DeTable<'_>,
    reference: &toml::Table,
    path: &str,
    lengths: bool,
) -> Option<Mismatch> {
    for (k, v) in doc.iter() {
        let key: &str = k.get_ref();
        let Some(r) = reference.get(key) else {
            continue;
        };
        let p = if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        };
        if let Some(m) = walk_value(v, r, p, lengths) {
            return Some(m);
        }
    }
    None
}

fn walk_value(
    v: &Spanned<DeValue<'_>>,
    r: &toml::Value,
    path: String,
    lengths: bool,
) -> Option<Mismatch> {
    match (v.get_ref(), r) {
        (DeValue::Table(t), toml::Value::Table(rt)) => walk_table(t, rt, &path, lengths),
        (DeValue::Array(a), toml::Value::Table(_)) => Some(Mismatch {
            message: "invalid type: array, expected a table of named fields".into(),
            got: format!("an array of {} element(s)", a.len()),
            expected: match path.strip_suffix(']').and_then(|p| p.rsplit_once('[')) {
                Some((base, _)) => format!("a [[{base}]] table with `name = value` lines"),
                None => format!("a [{path}] table with `name = value` lines"),
            },
            field: path,
            span: v.span(),
        }),
        (DeValue::Array(a), toml::Value::Array(ra)) => {
            if lengths && a.len() > ra.len() {
                let extra = &a[ra.len()];
                return Some(Mismatch {
                    message: format!(
                        "invalid length {}, expected an array of length {}",
                        a.len(),
                        ra.len()
                    ),
                    got: format!("an extra element at index {}", ra.len()),
                    expected: format!("exactly {} elements", ra.len()),
                    field: path,
                    span: extra.span(),
                });
            }
            a.iter()
                .zip(ra)
                .enumerate()
                .find_map(|(i, (x, y))| walk_value(x, y, format!("{path}[{i}]"), lengths))
        }
        _ => None,
    }
}
