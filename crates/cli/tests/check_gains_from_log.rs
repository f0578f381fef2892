//! `supertwist check-gains --from-log DIR` reads DIR/log.csv back, estimates δ_i per channel
//! from the flight (saying how many samples it skipped under the |σ| floor), and says whether
//! the gains met the conditions on that flight; a missing or foreign log is an error naming it.

mod common;
use common::*;

#[test]
fn bounds_are_estimated_from_a_logged_flight() {
    let dir = scratch("from-log");
    write(&dir, "takeoff.toml", TAKEOFF_3S);
    supertwist_ok(&dir, &["run", "takeoff.toml", "--out", "o"]);

    let o = supertwist(&dir, &["check-gains", "--from-log", "o"]);
    let (out, _) = text(&o);
    let failed = out.contains("NOT met");
    assert_eq!(o.status.code(), Some(if failed { 4 } else { 0 }), "{out}");
    assert!(out.contains("estimated from"), "{out}");
    assert!(out.contains("log.csv"), "{out}");
    assert!(
        out.contains("takeoff_3s"),
        "gains from o/scenario.toml: {out}"
    );
    assert!(out.contains("below the |σ| floor"), "{out}");
    assert!(out.contains("Verdict on this flight"), "{out}");
}

#[test]
fn a_missing_or_foreign_log_is_named() {
    let dir = scratch("from-log-bad");
    let o = supertwist(&dir, &["check-gains", "--from-log", "nowhere"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("log.csv"), "{err}");

    let od = dir.join("foreign");
    std::fs::create_dir_all(&od).unwrap();
    write(&od, "log.csv", "a,b,c\n1,2,3\n");
    let o = supertwist(&dir, &["check-gains", "--from-log", "foreign"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("log.csv:1"), "{err}");
}
