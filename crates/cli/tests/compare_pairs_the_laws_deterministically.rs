//! `supertwist compare` pairs its campaign runs deterministically: run i of every law has the
//! same seed and the same sampled plant, wind and sensor values; the records do not depend on
//! the number of threads or on being computed again; the laws do fly differently (the pairing is
//! not one flight copied); a tampered record is refused by the pairing check. End to end, the
//! command writes every output and prints the table, the same compare.csv twice.

mod common;
use common::*;

use supertwist_cli::compare::{self, check_pairing};
use supertwist_sim::Scenario;

const SMALL: &str = r#"
name = "small"
[sim]
duration_s = 10.0
initial_mode = "autonomous"
[[mission.items]]
kind = "takeoff"
z = 2.0
[[mission.items]]
x = 3.0
y = 0.0
z = 2.0
[campaign]
runs = 6
seed = 3
[campaign.plant]
mass = { uniform = [-0.2, 0.2] }
[campaign.wind]
gust_speed_mps = { uniform = [0.0, 3.0] }
"#;

#[test]
fn campaign_runs_are_paired_and_reproducible() {
    let s = Scenario::from_toml_str(SMALL, "small.toml").expect("the scenario parses");
    let laws = [compare::Law::STA, compare::Law::PID];
    let one = compare::campaigns(&s, None, &laws, 3, 6, 1).unwrap();
    let two = compare::campaigns(&s, None, &laws, 3, 6, 2).unwrap();
    assert_eq!(one.len(), 2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(
            a.records,
            b.records,
            "{}: depends on the threads",
            a.law.name()
        );
        assert_eq!(a.summary, b.summary);
    }
    let (sta, pid) = (&one[0], &one[1]);
    assert_eq!(sta.records.len(), 6);
    for (x, y) in sta.records.iter().zip(&pid.records) {
        assert_eq!((x.index, x.seed), (y.index, y.seed));
        assert_eq!(x.sampled, y.sampled, "run {}", x.index);
    }
    // Different plants across runs, different flights across laws.
    assert!(sta.records[0].sampled != sta.records[1].sampled);
    assert!(
        sta.records
            .iter()
            .zip(&pid.records)
            .any(|(x, y)| x.metric("max_error_m") != y.metric("max_error_m")),
        "the two laws flew identically"
    );
    // The check refuses runs that are not paired.
    let mut bad = compare::campaigns(&s, None, &laws, 3, 6, 1).unwrap();
    bad[1].records[2].sampled[0] += 1e-9;
    let e = check_pairing(&bad).unwrap_err().to_string();
    assert!(e.contains("run 2"), "{e}");
}

#[test]
fn compare_writes_every_output_and_the_same_table_twice() {
    let dir = scratch("compare-small");
    write(&dir, "small.toml", SMALL);
    let mut tables = Vec::new();
    for out in ["c1", "c2"] {
        let (stdout, _) = supertwist_ok(
            &dir,
            &[
                "compare",
                "small.toml",
                "--laws",
                "sta,pid",
                "--runs",
                "3",
                "--out",
                out,
            ],
        );
        assert!(
            stdout.contains("tracking RMSE") && stdout.contains("pid"),
            "{stdout}"
        );
        let c = dir.join(out);
        for f in [
            "compare.json",
            "compare.csv",
            "compare_runs.csv",
            "cmp_fig1_aerial_xy.svg",
            "cmp_fig4_pose.png",
            "cmp_fig5_position.svg",
            "cmp_fig6_control_laws.png",
            "cmp_campaign.svg",
            "report.html",
            "scenario.toml",
        ] {
            let p = c.join(f);
            assert!(p.is_file() && p.metadata().unwrap().len() > 0, "{out}/{f}");
        }
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(c.join("compare.json")).unwrap())
                .unwrap();
        assert_eq!(json["laws"][0]["law"], "sta");
        assert_eq!(json["laws"][1]["law"], "pid");
        assert_eq!(json["pairing"]["runs"], 3);
        assert!(json["laws"][1]["campaign"]["success_rate"].is_number());
        let runs = std::fs::read_to_string(c.join("compare_runs.csv")).unwrap();
        assert_eq!(runs.lines().count(), 4, "{runs}");
        tables.push(std::fs::read_to_string(c.join("compare.csv")).unwrap());
    }
    assert_eq!(tables[0], tables[1]);
    // A law that does not exist is a usage error naming it.
    let o = supertwist(&dir, &["compare", "small.toml", "--laws", "sta,lqr"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("lqr"));
}
