//! The package's exceptions: `ScenarioError`, `MissionError`, `CampaignError`, each a
//! `ValueError` whose text is the CLI's message for the same input.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    supertwist,
    ScenarioError,
    PyValueError,
    "A scenario that could not be read, parsed or accepted. str(e) is the message `supertwist` \
     prints after `supertwist: error: `; the attributes origin, line, column (1-based, 0 when \
     unknown), field (dotted path), got and expected (or None) give its parts."
);
create_exception!(
    supertwist,
    MissionError,
    PyValueError,
    "A mission (a list of items or a mission file) that could not be read or accepted."
);
create_exception!(
    supertwist,
    CampaignError,
    PyValueError,
    "A campaign that cannot run (runs, jobs, shard) or shards that do not merge."
);

/// The `ScenarioError` of `e`, with its parts as attributes.
pub fn scenario_error(py: Python<'_>, e: &supertwist_sim::ScenarioError) -> PyErr {
    new_error(
        py,
        e.to_string(),
        &e.origin,
        (e.line, e.column),
        &e.field,
        e.got.as_deref(),
        e.expected.as_deref(),
    )
}

/// A `ScenarioError` found on the Python side (a dict value with no TOML form, an option of
/// `Simulation`): no location, written as the sim crate writes its errors
/// (``<origin>: field `<field>`: <message> (got <got>, expected <expected>)``).
pub fn scenario_value_error(
    py: Python<'_>,
    origin: &str,
    field: &str,
    message: &str,
    got: Option<&str>,
    expected: Option<&str>,
) -> PyErr {
    let mut text = format!("{origin}: ");
    if !field.is_empty() {
        text.push_str(&format!("field `{field}`: "));
    }
    text.push_str(message);
    match (got, expected) {
        (Some(g), Some(e)) => text.push_str(&format!(" (got {g}, expected {e})")),
        (Some(g), None) => text.push_str(&format!(" (got {g})")),
        (None, Some(e)) => text.push_str(&format!(" (expected {e})")),
        (None, None) => {}
    }
    new_error(py, text, origin, (0, 0), field, got, expected)
}

/// A `ScenarioError` with a message only (field and location unknown).
pub fn scenario_message(py: Python<'_>, origin: &str, message: String) -> PyErr {
    scenario_value_error(py, origin, "", &message, None, None)
}

fn new_error(
    py: Python<'_>,
    text: String,
    origin: &str,
    (line, column): (u32, u32),
    field: &str,
    got: Option<&str>,
    expected: Option<&str>,
) -> PyErr {
    let err = ScenarioError::new_err(text);
    let v = err.value(py);
    let _ = v.setattr("origin", origin);
    let _ = v.setattr("line", line);
    let _ = v.setattr("column", column);
    let _ = v.setattr("field", field);
    let _ = v.setattr("got", got);
    let _ = v.setattr("expected", expected);
    err
}
