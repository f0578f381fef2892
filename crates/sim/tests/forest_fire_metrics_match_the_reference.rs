//! The default forest-fire flight reproduces its stored metrics, and so does the same flight with
//! the paper's attitude law (`attitude_law = "paper"`, the default before the actuator-aware
//! law): a refactor or a speed-up that changes behaviour by more than 1e-9 in any metric fails
//! here.
//!
//! The references `tests/data/forest_fire_metrics*.json` were written from the flights
//! themselves. A change that is meant to alter a flight regenerates them with
//! `SUPERTWIST_BLESS=1 cargo test -p supertwist-sim --test forest_fire_metrics_match_the_reference`
//! and says why in its commit.

use serde_json::Value;
use supertwist_control::AttitudeLaw;
use supertwist_sim::{run, NullSink, RunOptions, Scenario};

const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/forest_fire_metrics.json"
);
/// The flight of the paper's attitude law, unchanged since it was the default.
const REFERENCE_PAPER_LAW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/forest_fire_metrics_paper_law.json"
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

fn check(scenario: &Scenario, reference: &str) {
    let result = run(scenario, &mut NullSink, RunOptions::default());
    let got = serde_json::to_value(&result).unwrap();
    if std::env::var_os("SUPERTWIST_BLESS").is_some() {
        std::fs::write(reference, serde_json::to_string_pretty(&got).unwrap()).unwrap();
    }
    let want: Value = serde_json::from_str(&std::fs::read_to_string(reference).unwrap()).unwrap();
    let mut out = Vec::new();
    diff("", &got, &want, &mut out);
    assert!(out.is_empty(), "the flight changed:\n{}", out.join("\n"));
}

#[test]
fn forest_fire_metrics_match_the_stored_reference() {
    check(&Scenario::forest_fire(), REFERENCE);
}

#[test]
fn the_paper_law_flies_as_it_did_when_it_was_the_default() {
    let mut s = Scenario::forest_fire();
    s.controller.attitude_law = AttitudeLaw::Paper;
    check(&s, REFERENCE_PAPER_LAW);
}
