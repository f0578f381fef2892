//! `check-gains --from-log` on a flight that takes off and lands gives finite bounds and
//! margins, none of its maxima falls within 0.5 s of a ground contact, and its exit code (0 or
//! 4) agrees with the printed verdict.

mod common;
use common::*;

const HOP: &str = r#"
name = "hop"

[sim]
duration_s = 20.0
initial_mode = "autonomous"

[[mission.items]]
kind = "takeoff"
z = 1.5

[[mission.items]]
kind = "waypoint"
x = 3.0
y = 2.0
z = 1.5

[[mission.items]]
kind = "land"
"#;

/// (t, on_ground) of every row of `dir/log.csv`, by the header's column names.
fn ground_contacts(dir: &std::path::Path) -> Vec<(f64, bool)> {
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, g) = (col("t"), col("on_ground"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[t].parse().unwrap(), matches!(f[g], "1" | "true"))
        })
        .collect()
}

#[test]
fn maxima_fall_in_the_air_and_the_exit_code_is_the_verdict() {
    let dir = scratch("check-gains-ground");
    write(&dir, "hop.toml", HOP);
    supertwist_ok(&dir, &["run", "hop.toml", "--out", "o"]);
    let rows = ground_contacts(&dir.join("o"));
    let contacts: Vec<f64> = rows.iter().filter(|r| r.1).map(|r| r.0).collect();
    assert!(
        contacts.iter().any(|&t| t < 1.0) && contacts.iter().any(|&t| t > 5.0),
        "the hop starts and ends on the ground"
    );

    let o = supertwist(&dir, &["check-gains", "--from-log", "o"]);
    let (out, err) = text(&o);
    assert!(!out.contains("inf") && !out.contains("nan"), "{out}");
    let failed = out.contains("NOT met");
    assert_eq!(
        o.status.code(),
        Some(if failed { 4 } else { 0 }),
        "{out}{err}"
    );
    assert!(out.contains("What the verdict means"), "{out}");

    // The estimate table: channel, p50, p99, max, t max, max |f̄| | used, floor, ground, excl.
    let mut seen = 0;
    for line in out.lines().filter(|l| l.contains(" | ")) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let name_len = if f[0] == "x" || f[0] == "y" || f[0] == "z" {
            1
        } else {
            2
        };
        if f.len() != name_len + 10 || f[name_len + 5] != "|" {
            continue; // the conditions table
        }
        seen += 1;
        let t_max: f64 = f[name_len + 3].parse().unwrap();
        let near = contacts
            .iter()
            .map(|c| (c - t_max).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near > 0.5,
            "{line}: max at {t_max} s, {near} s from a contact"
        );
        let ground: usize = f[name_len + 8].parse().unwrap();
        assert!(ground > 0, "{line}: samples near the ground are counted");
    }
    assert_eq!(seen, 6, "{out}");
}

#[test]
fn small_bounds_pass_with_exit_zero_and_large_ones_exit_four() {
    let dir = scratch("check-gains-exit");
    let (out, _) = supertwist_ok(
        &dir,
        &["check-gains", "--delta", "0.01,0.01,0.01,0.01,0.01,0.01"],
    );
    assert!(out.contains("met on all 6 channels"), "{out}");
    let o = supertwist(&dir, &["check-gains", "--delta", "50,50,50,50,50,50"]);
    assert_eq!(o.status.code(), Some(4));
    assert!(text(&o).0.contains("NOT met"));
}
