//! Reading a scenario: size and UTF-8 checks, the TOML parser and serde, the mission file,
//! the checks of values and of the document's shape, and errors located in the text.

use std::path::Path;

use toml::de::DeTable;

use super::error::{clip, ScenarioError};
use super::limits::MAX_FILE_BYTES;
use super::schema::Scenario;
use super::validate::validate_name;
use super::{commented, layers, mission, shape, spans};

/// The paper's forest-fire mission (Section V), `scenarios/forest_fire.toml`, built in.
pub const FOREST_FIRE_TOML: &str = include_str!("../../../../scenarios/forest_fire.toml");

/// Name under which errors of the built-in scenario are reported.
pub const FOREST_FIRE_ORIGIN: &str = "scenarios/forest_fire.toml (built in)";

impl Scenario {
    /// The built-in default: the paper's forest-fire mission ([`FOREST_FIRE_TOML`]).
    pub fn forest_fire() -> Scenario {
        match Self::from_toml_str(FOREST_FIRE_TOML, FOREST_FIRE_ORIGIN) {
            Ok(s) => s,
            // The built-in file is checked by the crate's tests; reaching this is a build defect.
            Err(e) => panic!("the built-in scenario does not parse: {e}"),
        }
    }

    /// Parses and validates a scenario. `origin` names the text in error messages (the file
    /// name; a relative `base` is found beside it). A text with a top-level `base` is a delta
    /// over that base ([`super::layers`]).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(too_large(origin, text.len() as u64));
        }
        if layers::has_base(text) {
            return Self::from_layers(text, origin);
        }
        let mut scenario: Scenario = match toml::from_str(text) {
            Ok(s) => s,
            Err(e) => {
                return Err(shape::section_as_array(text, origin)
                    .unwrap_or_else(|| locate_toml_error(text, origin, &e)))
            }
        };
        if scenario.name.is_empty() {
            scenario.name = default_name(origin);
        }
        mission::resolve_scenario_file(&mut scenario, origin)
            .map_err(|e| locate_semantic_error(text, origin, e))?;
        scenario
            .validate()
            .map_err(|e| locate_semantic_error(text, origin, e))?;
        shape::check_parsed(text, origin, &scenario)?;
        Ok(scenario)
    }

    /// A delta over its chain of bases: merged on the TOML level, then parsed and validated.
    /// An error of the merged scenario is located in the first file of the chain (this one
    /// first) that writes the field.
    fn from_layers(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let resolved = layers::resolve(text, origin)?;
        let locate = |mut e: ScenarioError| {
            prefer_written(&mut e, |f| layers::writes(&resolved.own, f));
            if e.field.is_empty() || layers::writes(&resolved.own, &e.field) {
                return locate_semantic_error(&resolved.own, origin, e);
            }
            for b in &resolved.bases {
                if layers::writes(&b.text, &e.field) {
                    return locate_semantic_error(&b.text, &b.origin, e);
                }
            }
            locate_semantic_error(&resolved.own, origin, e)
        };
        let mut scenario: Scenario = toml::from_str(&resolved.merged).map_err(|e| {
            locate_toml_error(
                &resolved.merged,
                &format!("{origin} (merged with its base)"),
                &e,
            )
        })?;
        if scenario.name.is_empty() {
            scenario.name = default_name(origin);
        }
        mission::resolve_scenario_file(&mut scenario, origin).map_err(locate)?;
        scenario.validate().map_err(locate)?;
        Ok(scenario)
    }

    /// The scenario `path` resolved over its bases, as TOML (what `supertwist scenario
    /// --resolve` prints): every field written out, no `base`.
    pub fn resolve_file(path: &Path) -> Result<String, ScenarioError> {
        Ok(Self::from_file(path)?.to_toml_string())
    }

    /// Reads, parses and validates a scenario file. The size limit [`MAX_FILE_BYTES`] is checked
    /// before the file is read whole, and the text must be UTF-8.
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let origin = path.display().to_string();
        let text = read_text(path, &origin)?;
        Self::from_toml_str(&text, &origin)
    }

    /// The full default scenario as TOML, every field written out with its value and a comment
    /// (for `supertwist scenario --print-default`). It parses back to [`Scenario::forest_fire`].
    pub fn default_commented_toml() -> String {
        commented::write(&Self::forest_fire())
    }

    /// The scenario as TOML (no comments), e.g. to record what was run. Parses back to `self`.
    pub fn to_toml_string(&self) -> String {
        // Every field serialises (plain numbers, strings, arrays, tables).
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}

/// Reads a scenario file as text: the size limit [`MAX_FILE_BYTES`] is checked before the file
/// is read whole, and the text must be UTF-8.
pub(super) fn read_text(path: &Path, origin: &str) -> Result<String, ScenarioError> {
    use std::io::Read;
    let file = std::fs::File::open(path)
        .map_err(|e| ScenarioError::document(origin, format!("cannot open: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| ScenarioError::document(origin, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(origin, bytes.len() as u64));
    }
    match String::from_utf8(bytes) {
        Ok(t) => Ok(t),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.as_bytes();
            let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
            let (line, column) = spans::line_col(valid, at);
            Err(ScenarioError {
                line,
                column,
                got: Some(format!("byte 0x{:02x}", bytes[at])),
                expected: Some("UTF-8 text".into()),
                ..ScenarioError::document(origin, "the file is not valid UTF-8")
            })
        }
    }
}

fn too_large(origin: &str, len: u64) -> ScenarioError {
    ScenarioError {
        got: Some(if len > MAX_FILE_BYTES {
            format!("more than {MAX_FILE_BYTES} bytes")
        } else {
            format!("{len} bytes")
        }),
        expected: Some(format!("at most {MAX_FILE_BYTES} bytes (1 MiB)").into()),
        ..ScenarioError::document(origin, "the scenario file is too large")
    }
}

fn default_name(origin: &str) -> String {
    let stem = Path::new(origin)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("");
    if validate_name(stem).is_ok() && !stem.is_empty() {
        stem.to_string()
    } else {
        "scenario".into()
    }
}

/// Builds the error message for a toml (syntax or serde) error: its span, and the path of the
/// key under that span.
pub(super) fn locate_toml_error(text: &str, origin: &str, e: &toml::de::Error) -> ScenarioError {
    let (doc, _) = DeTable::parse_recoverable(text);
    let mut message = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return ScenarioError {
            message,
            ..ScenarioError::document(origin, "")
        };
    };
    let mut span = span;
    let mut field = spans::path_at(&doc, span.start);
    // serde reports a bad value of an internally tagged table (`[[wind]]`) at the table: point
    // at the value the message describes.
    if let Some((path, s)) = spans::key_described_by(&doc, &field, &message) {
        span = s;
        field = path;
    }
    let mut start = span.start;
    let snippet = text.get(span.clone()).unwrap_or("").trim();
    // A datetime reaches serde as a one-key map: say what it is.
    if snippet.parse::<toml::value::Datetime>().is_ok() {
        message = message.replacen("invalid type: map", "invalid type: datetime", 1);
    }
    // And a table is what TOML calls a map.
    message = message.replacen("invalid type: map", "invalid type: table", 1);
    // serde reports an unknown field of an internally tagged table (`[[wind]]`) at the table:
    // point at the key itself.
    if let Some(name) = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
    {
        let already = field == name || field.ends_with(&format!(".{name}"));
        if !already && !field.is_empty() {
            let key_path = format!("{field}.{name}");
            if let Some(s) = spans::span_of_path(&doc, &key_path) {
                start = key_span_start(text, s.start);
                field = key_path;
            }
        }
    }
    // A duplicate key is not in the recovered document: name it from its table header.
    if field.is_empty() && message.starts_with("duplicate key") && !snippet.is_empty() {
        let table = enclosing_header(text, start);
        field = if table.is_empty() {
            snippet.to_string()
        } else {
            format!("{table}.{snippet}")
        };
    }
    let bare = snippet.trim_matches('"');
    let got = (!snippet.is_empty()
        && snippet.len() <= 60
        && !snippet.contains('\n')
        && !snippet.starts_with("[[")
        && !message.contains(bare)
        && !field.ends_with(bare))
    .then(|| snippet.to_string());
    // A syntax error names no field: show the line it is on instead.
    let got = got.or_else(|| {
        let before = text.get(..start).unwrap_or("");
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line = text[line_start..].lines().next().unwrap_or("").trim();
        (field.is_empty() && !line.is_empty()).then(|| clip(line, 60))
    });
    let (line, column) = spans::line_col(text, start);
    ScenarioError {
        origin: origin.into(),
        line,
        column,
        field: clip(&field, 120),
        message: clip(&message, 400),
        got,
        expected: None,
        alternative: None,
    }
}

/// Start of the `key = value` line holding byte `value_start` (the key's first character).
fn key_span_start(text: &str, value_start: usize) -> usize {
    let line_start = text[..value_start.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let indent = text[line_start..].len() - text[line_start..].trim_start().len();
    line_start + indent
}

/// The table path of the last `[table]` or `[[table]]` header before byte `offset`.
fn enclosing_header(text: &str, offset: usize) -> String {
    text[..offset.min(text.len())]
        .lines()
        .rev()
        .find_map(|l| {
            let l = l.trim();
            l.strip_prefix("[[")
                .and_then(|r| r.split("]]").next())
                .or_else(|| l.strip_prefix('[').and_then(|r| r.split(']').next()))
        })
        .map(|h| h.trim().to_string())
        .unwrap_or_default()
}

/// Blames the error's alternative field instead of its field when the text writes the
/// alternative and not the field (see [`ScenarioError::alternative`]).
fn prefer_written(e: &mut ScenarioError, writes: impl Fn(&str) -> bool) {
    if let Some(alt) = e.alternative.take() {
        if !writes(&e.field) && writes(&alt.field) {
            e.field = alt.field;
            e.got = Some(alt.got);
            e.expected = Some(alt.expected.into());
        }
    }
}

fn locate_semantic_error(text: &str, origin: &str, mut e: ScenarioError) -> ScenarioError {
    e.origin = origin.into();
    let (doc, _) = DeTable::parse_recoverable(text);
    prefer_written(&mut e, |f| layers::writes(text, f));
    let (line, column) = match spans::span_of_path(&doc, &e.field) {
        Some(span) => spans::line_col(text, span.start),
        // The field and its whole section took their defaults: the error is in the defaults'
        // combination; point at the start of the file.
        None => (1, 1),
    };
    e.line = line;
    e.column = column;
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_text_is_the_default_scenario() {
        let s = Scenario::from_toml_str("", "empty.toml").unwrap();
        assert_eq!(s.name, "empty");
        assert_eq!(
            Scenario {
                name: "empty".into(),
                ..Scenario::default()
            },
            s
        );
    }
}
