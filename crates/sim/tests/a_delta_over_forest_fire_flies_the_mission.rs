//! A scenario of a few lines over `base = "forest_fire"` (mass +30 %, one gust) is the paper's
//! mission with those changes: tables merge field by field, `[[wind]]` replaces the base's
//! array (or extends it with `append`), and the flight ends with the mission complete and
//! landed. A chain of bases that loops back is refused with the chain named.

use supertwist_sim::{run, NullSink, RunOptions, Scenario};

const DELTA: &str = r#"base = "forest_fire"
[vehicle]
mass = 1.638
[[wind]]
kind = "gust"
velocity = [2.0, 0.0, 0.0]
start_s = 20.0
duration_s = 2.0
"#;

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("supertwist-layers-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_delta_over_forest_fire_flies_the_mission_to_complete_and_landed() {
    let base = Scenario::forest_fire();
    let s = Scenario::from_toml_str(DELTA, "heavy.toml").unwrap();
    assert_eq!(s.name, "heavy");
    assert_eq!(s.vehicle.mass, 1.638);
    assert_ne!(s.vehicle.mass, base.vehicle.mass);
    // Untouched fields of the merged table are the base's.
    assert_eq!(s.vehicle.ixx, base.vehicle.ixx);
    assert_eq!(s.mission, base.mission);
    assert_eq!(s.modes, base.modes);
    assert_eq!(s.pilot, base.pilot);
    // The delta's [[wind]] replaces the base's.
    assert_eq!(s.wind.len(), 1);
    let r = run(&s, &mut NullSink, RunOptions::default());
    assert!(r.status.is_completed(), "{}", r.status);
    assert!(r.outcome.mission_complete, "{:?}", r.outcome);
    assert!(r.outcome.landed, "{:?}", r.outcome);
    assert_eq!(r.outcome.items_reached, r.outcome.items_total);
    assert!(!r.outcome.ended_airborne);
}

#[test]
fn append_extends_the_bases_array_of_tables() {
    let base = Scenario::forest_fire();
    let text = DELTA.replacen("\n", "\nappend = [\"wind\"]\n", 1);
    let s = Scenario::from_toml_str(&text, "heavy.toml").unwrap();
    assert_eq!(s.wind.len(), base.wind.len() + 1);
    assert_eq!(s.wind[..base.wind.len()], base.wind[..]);
    let bad = DELTA.replacen("\n", "\nappend = [\"vehicle\"]\n", 1);
    let e = Scenario::from_toml_str(&bad, "bad.toml").unwrap_err();
    assert_eq!((e.line, e.field.as_str()), (2, "append"), "{e}");
}

#[test]
fn bases_chain_relative_to_the_file_and_errors_point_at_the_file_written() {
    let dir = scratch("chain");
    std::fs::write(
        dir.join("mid.toml"),
        "base = \"forest_fire\"\n[vehicle]\nixx = 0.008\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("top.toml"),
        "base = \"mid.toml\"\n[vehicle]\nmass = 1.5\n",
    )
    .unwrap();
    let s = Scenario::from_file(&dir.join("top.toml")).unwrap();
    assert_eq!((s.vehicle.mass, s.vehicle.ixx), (1.5, 0.008));
    std::fs::write(
        dir.join("neg.toml"),
        "base = \"mid.toml\"\n\n[vehicle]\nmass = -1.0\n",
    )
    .unwrap();
    let e = Scenario::from_file(&dir.join("neg.toml")).unwrap_err();
    assert!(e.origin.ends_with("neg.toml"), "{e}");
    assert_eq!((e.line, e.field.as_str()), (4, "vehicle.mass"), "{e}");
    // A bad value written in the base is reported in the base.
    std::fs::write(
        dir.join("bad_mid.toml"),
        "base = \"forest_fire\"\n[vehicle]\nixx = 0.02\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("over.toml"),
        "base = \"bad_mid.toml\"\n[vehicle]\nmass = 1.5\n",
    )
    .unwrap();
    let e = Scenario::from_file(&dir.join("over.toml")).unwrap_err();
    assert!(e.origin.ends_with("bad_mid.toml"), "{e}");
    assert_eq!((e.line, e.field.as_str()), (3, "vehicle.ixx"), "{e}");
}

#[test]
fn a_cycle_of_bases_is_refused_with_the_chain_named() {
    let dir = scratch("cycle");
    std::fs::write(dir.join("a.toml"), "base = \"b.toml\"\n").unwrap();
    std::fs::write(dir.join("b.toml"), "base = \"a.toml\"\n").unwrap();
    let e = Scenario::from_file(&dir.join("a.toml")).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("cycle"), "{text}");
    assert!(
        text.contains("a.toml -> ") && text.contains("b.toml -> "),
        "{text}"
    );
    let missing = Scenario::from_toml_str("base = \"no_such.toml\"\n", "m.toml").unwrap_err();
    assert_eq!(missing.field, "base", "{missing}");
}
