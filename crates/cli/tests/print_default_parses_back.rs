//! `supertwist scenario --print-default` prints the full commented default scenario, which
//! parses back to the built-in forest-fire mission; `scenario --check` accepts it.

mod common;
use common::*;

#[test]
fn the_printed_default_parses_back_to_the_built_in_mission() {
    let dir = scratch("print-default");
    let (out, _) = supertwist_ok(&dir, &["scenario", "--print-default"]);
    assert!(out.contains('#'), "the default is commented");
    let parsed = supertwist_sim::Scenario::from_toml_str(&out, "printed default").unwrap();
    assert_eq!(parsed, supertwist_sim::Scenario::forest_fire());

    let path = write(&dir, "default.toml", &out);
    let (out, _) = supertwist_ok(&dir, &["scenario", "--check", path.to_str().unwrap()]);
    assert!(out.contains("ok"), "{out}");
}

#[test]
fn scenario_without_an_action_is_a_usage_error() {
    let dir = scratch("scenario-usage");
    let o = supertwist(&dir, &["scenario"]);
    assert_eq!(o.status.code(), Some(2));
}
