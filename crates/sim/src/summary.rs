//! `summary.json` of one run, as the CLI's `supertwist run` and the Python package's
//! `supertwist.run` write it (the CLI adds `plant_vs_nominal`, `total_wall_s` and, where they
//! exist, its figure-side keys).

use serde_json::{json, Value};

use crate::{RunResult, Scenario};

/// The engine's [`RunResult`] with the status as a name and, when the run did not complete, a
/// `failure` object `{ "t_s", "cause" }`; `log_rows` (rows in `log.csv`) in place of the
/// engine's row count, `log_every`, the scenario's name, `origin` (where it came from),
/// `duration_s`, the acceptance criteria of the metrics and the version. `wall_s` is the
/// simulation's wall time.
pub fn run_summary(
    result: &RunResult,
    scenario: &Scenario,
    origin: &str,
    log_every: usize,
    log_rows: u64,
) -> serde_json::Result<Value> {
    let mut v = serde_json::to_value(result)?;
    if let Some(map) = v.as_object_mut() {
        // The engine flattens its status into the result; regroup it.
        map.remove("t_s");
        map.remove("cause");
        map.insert("status".into(), json!(result.status.name()));
        if let Some((t_s, cause)) = result.status.failure() {
            map.insert("failure".into(), json!({ "t_s": t_s, "cause": cause }));
        }
        // The engine counted the rows it was given (every step); the CSV has `log_rows`.
        map.remove("rows_logged");
        map.insert("log_rows".into(), json!(log_rows));
        map.insert("log_every".into(), json!(log_every.max(1)));
        map.insert("scenario".into(), json!(scenario.name));
        map.insert("origin".into(), json!(origin));
        map.insert("duration_s".into(), json!(scenario.duration_s()));
        map.insert(
            "acceptance".into(),
            json!(crate::acceptance::criteria(&result.metrics)),
        );
        map.insert(
            "supertwist_version".into(),
            json!(env!("CARGO_PKG_VERSION")),
        );
    }
    Ok(v)
}
