//! The default forest-fire flight reproduces its stored metrics: a refactor or a speed-up that
//! changes behaviour by more than 1e-9 in any metric fails here.
//!
//! The reference `tests/data/forest_fire_metrics.json` was written from the flight itself. A
//! change that is meant to alter the flight regenerates it with
//! `SUPERTWIST_BLESS=1 cargo test -p supertwist-sim --test forest_fire_metrics_match_the_reference`
//! and says why in its commit.

use serde_json::Value;
use supertwist_sim::{run, NullSink, RunOptions, Scenario};

const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/forest_fire_metrics.json"
);
/// Largest difference allowed between a metric and its reference (absolute, in its unit).
const TOLERANCE: f64 = 1e-9;

/// Compares two JSON trees; numbers within `TOLERANCE`, the rest exactly. Returns the paths that
/// differ.
fn diff(path: &str, got: &Value, want: &Value, out: &mut Vec<String>) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            if (g - w).abs() > TOLERANCE {
                out.push(format!("{path}: {g} against reference {w}"));
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            for (k, wv) in w {
                if k == "steps_per_s" || k == "wall_s" {
                    continue; // wall-clock speed, not behaviour
                }
                match g.get(k) {
                    Some(gv) => diff(&format!("{path}.{k}"), gv, wv, out),
                    None => out.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (Value::Array(g), Value::Array(w)) => {
            if g.len() != w.len() {
                out.push(format!("{path}: {} entries against {}", g.len(), w.len()));
            }
            for (i, (gv, wv)) in g.iter().zip(w).enumerate() {
                diff(&format!("{path}[{i}]"), gv, wv, out);
            }
        }
        (g, w) if g == w => {}
        (g, w) => out.push(format!("{path}: {g} against reference {w}")),
    }
}

#[test]
fn forest_fire_metrics_match_the_stored_reference() {
    let result = run(
        &Scenario::forest_fire(),
        &mut NullSink,
        RunOptions::default(),
    );
    let got = serde_json::to_value(&result).unwrap();
    if std::env::var_os("SUPERTWIST_BLESS").is_some() {
        std::fs::write(REFERENCE, serde_json::to_string_pretty(&got).unwrap()).unwrap();
    }
    let want: Value = serde_json::from_str(&std::fs::read_to_string(REFERENCE).unwrap()).unwrap();
    let mut out = Vec::new();
    diff("", &got, &want, &mut out);
    assert!(out.is_empty(), "the flight changed:\n{}", out.join("\n"));
}
