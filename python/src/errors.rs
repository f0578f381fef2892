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
    let err = ScenarioError::new_err(e.to_string());
    let v = err.value(py);
    let _ = v.setattr("origin", &*e.origin);
    let _ = v.setattr("line", e.line);
    let _ = v.setattr("column", e.column);
    let _ = v.setattr("field", &e.field);
    let _ = v.setattr("got", e.got.clone());
    let _ = v.setattr("expected", e.expected.clone());
    err
}

/// A `ScenarioError` with a message only (origin, field and location unknown).
pub fn scenario_message(py: Python<'_>, origin: &str, message: String) -> PyErr {
    scenario_error(
        py,
        &supertwist_sim::ScenarioError {
            origin: origin.into(),
            line: 0,
            column: 0,
            field: String::new(),
            message,
            got: None,
            expected: None,
        },
    )
}
