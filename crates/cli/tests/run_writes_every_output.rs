//! `supertwist run` on a short scenario writes the log (exact header, 50 rows per simulated
//! second by default, one per plant step with `--log-full`), the ULog log (magic, version), the summary with its required keys, the 14 figure files, the
//! report referencing every figure and both logs, and the scenario as run; it leaves no temp
//! file behind.

mod common;
use common::*;

#[test]
fn a_short_run_writes_every_output() {
    let dir = scratch("run-outputs");
    write(&dir, "takeoff.toml", TAKEOFF_3S);
    let (out, _) = supertwist_ok(&dir, &["run", "takeoff.toml", "--out", "o"]);
    assert!(out.contains("completed"), "{out}");
    let od = dir.join("o");
    assert!(od.join(".supertwist").is_file(), "the directory is marked");

    // summary.json
    let s = summary(&od);
    for key in [
        "status",
        "steps",
        "wall_s",
        "motor_force_limit_n",
        "metrics",
        "switches",
        "events",
        "log_rows",
        "outcome",
    ] {
        assert!(s.get(key).is_some(), "summary lacks `{key}`: {s}");
    }
    assert_eq!(s["status"], "completed");
    assert!(s.get("failure").is_none());
    let steps = s["steps"].as_u64().unwrap();
    assert_eq!(steps, 3000, "3 s at the default 1 ms");
    assert!(s["motor_force_limit_n"].as_f64().unwrap() > 0.0);

    // log.csv: the exact header, then one row per 20 ms (every 20th 1 ms step) from the
    // initial instant to the last.
    let log = std::fs::read_to_string(od.join("log.csv")).unwrap();
    let mut lines = log.lines();
    assert_eq!(lines.next().unwrap(), supertwist_sim::LogRow::CSV_HEADER);
    let rows: Vec<supertwist_sim::LogRow> = lines
        .map(|l| supertwist_sim::LogRow::parse_csv_line(l).unwrap())
        .collect();
    assert_eq!(rows.len() as u64, steps / 20 + 1); // 50 Hz at 1 ms: every 20th step
    assert_eq!(s["log_rows"].as_u64().unwrap(), steps / 20 + 1);
    assert_eq!(s["log_every"].as_u64().unwrap(), 20);
    assert_eq!(rows[0].t, 0.0);
    assert!(rows
        .windows(2)
        .all(|w| (w[1].t - w[0].t - 0.02).abs() < 1e-9));
    assert!((rows.last().unwrap().t - 3.0).abs() < 1e-9);
    assert!(rows.last().unwrap().pos[2] > 0.5, "the vehicle took off");

    // log.ulg: a ULog file (magic "ULog" 01 12 35, version 1); pyulog reads it in
    // ulog_pyulog_reads_the_run_log.rs.
    let ulg = std::fs::read(od.join("log.ulg")).unwrap();
    assert!(ulg.len() > 16 + 1000, "log.ulg is {} bytes", ulg.len());
    assert_eq!(&ulg[..8], b"ULog\x01\x12\x35\x01");

    // Figures: 7 × (SVG, PNG), non-empty, PNG signature, SVG text.
    for stem in FIGURES {
        let png = std::fs::read(od.join(format!("{stem}.png"))).unwrap();
        assert!(png.len() > 1000, "{stem}.png is {} bytes", png.len());
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
        let svg = std::fs::read_to_string(od.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.trim_start().starts_with("<svg"), "{stem}.svg start");
        assert!(svg.trim_end().ends_with("</svg>"), "{stem}.svg end");
        assert_eq!(svg.matches("<svg").count(), 1);
    }

    // report.html: references every figure and inlines it.
    let html = std::fs::read_to_string(od.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for stem in FIGURES {
        assert!(
            html.contains(&format!("{stem}.png")),
            "report lacks {stem}.png"
        );
        assert!(
            html.contains(&format!("{stem}.svg")),
            "report lacks {stem}.svg"
        );
    }
    assert_eq!(html.matches("<svg").count(), 7, "every figure inlined");
    assert!(html.contains("href=\"log.ulg\""), "report links log.ulg");
    assert!(html.contains("takeoff_3s"));

    // scenario.toml parses back to the scenario that ran.
    let toml = std::fs::read_to_string(od.join("scenario.toml")).unwrap();
    let back = supertwist_sim::Scenario::from_toml_str(&toml, "scenario.toml").unwrap();
    assert_eq!(back.name, "takeoff_3s");
    assert_eq!(back.sim.duration_s, 3.0);

    // Nothing half-written left behind.
    let temps: Vec<String> = std::fs::read_dir(&od)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".tmp-"))
        .collect();
    assert!(temps.is_empty(), "{temps:?}");
    // --log-full: one row per plant step plus the initial instant.
    supertwist_ok(
        &dir,
        &["run", "takeoff.toml", "--out", "full", "--log-full"],
    );
    let full = std::fs::read_to_string(dir.join("full/log.csv")).unwrap();
    assert_eq!(full.lines().count() as u64, 1 + steps + 1);

    std::fs::remove_dir_all(&dir).unwrap();
}
