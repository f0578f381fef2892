//! `supertwist campaign` on a small campaign (8 runs of a 10 s scenario) writes every output —
//! campaign.csv (one row per run), campaign.json (success rate, percentiles, worst runs with
//! replay commands), envelope.csv, both figures in SVG and PNG, report.html, scenario.toml, and
//! with --keep-logs every run's log — prints plain progress lines when not on a terminal, and
//! the replay command of a run reproduces it as a full `supertwist run`.

mod common;
use common::*;

pub const SMALL: &str = r#"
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
[sensors.gps]
rate_hz = 10.0
[campaign]
runs = 8
seed = 3
[campaign.plant]
mass = { uniform = [-0.2, 0.2] }
[campaign.wind]
gust_speed_mps = { uniform = [0.0, 3.0] }
[campaign.sensors]
baro_bias_m = { normal = [0.0, 0.1] }
"#;

#[test]
fn a_small_campaign_writes_every_output_and_its_runs_replay() {
    let dir = scratch("campaign-small");
    write(&dir, "small.toml", SMALL);
    let (out, err) = supertwist_ok(
        &dir,
        &["campaign", "small.toml", "--out", "c", "--keep-logs"],
    );
    assert!(out.contains("8 runs"), "{out}");
    assert!(err.contains("campaign: 8/8 runs (100 %)"), "{err}");
    let c = dir.join("c");
    for f in [
        "campaign.csv",
        "campaign.json",
        "envelope.csv",
        "campaign_histograms.svg",
        "campaign_histograms.png",
        "campaign_envelope.svg",
        "campaign_envelope.png",
        "report.html",
        "scenario.toml",
        ".supertwist",
    ] {
        let p = c.join(f);
        assert!(p.is_file() && p.metadata().unwrap().len() > 0, "{f}");
    }
    for i in 0..8 {
        let log = std::fs::read_to_string(c.join(format!("runs/run-{i:06}.csv"))).unwrap();
        assert_eq!(
            log.lines().count(),
            10_002,
            "run {i}: header and 10 001 rows"
        );
    }
    let csv = std::fs::read_to_string(c.join("campaign.csv")).unwrap();
    assert_eq!(csv.lines().count(), 9, "{csv}");
    assert!(csv.starts_with("index,seed,status,fail_t_s,cause,vehicle.mass,"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(json["runs_in_results"], 8);
    let rate = json["success_rate"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&rate));
    assert_eq!(json["metrics"]["max_error_m"]["n"], 8);
    let worst = json["worst_runs"].as_array().unwrap();
    assert_eq!(worst.len(), 8);
    let html = std::fs::read_to_string(c.join("report.html")).unwrap();
    assert!(
        html.contains("Success rate") && html.contains("<svg"),
        "report"
    );
    assert!(
        html.contains("--variant 3:"),
        "replay commands in the report"
    );

    // Replay the worst run from its command.
    let cmd = worst[0]["command"].as_str().unwrap();
    assert!(
        cmd.starts_with("supertwist run small.toml --variant 3:"),
        "{cmd}"
    );
    let args: Vec<&str> = cmd.split(' ').skip(1).collect();
    let o = supertwist(&dir, &[&args[..], &["--out", "replay", "-q"]].concat());
    let index = worst[0]["index"].as_u64().unwrap() as usize;
    let row: Vec<&str> = csv.lines().nth(index + 1).unwrap().split(',').collect();
    let status = row[2];
    assert_eq!(o.status.success(), status == "completed", "{:?}", text(&o));
    let s = summary(&dir.join("replay"));
    assert_eq!(s["status"], status);
    // The replayed run's largest position error is the campaign's, to the bit.
    let replay_max = s["metrics"]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|seg| seg["max_error_m"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "max_error_m").unwrap();
    assert_eq!(format!("{replay_max:?}"), row[col]);
}

#[test]
fn a_foreign_directory_is_refused_and_bad_options_are_named() {
    let dir = scratch("campaign-refuse");
    write(&dir, "small.toml", SMALL);
    std::fs::create_dir_all(dir.join("mine")).unwrap();
    write(&dir.join("mine"), "thesis.tex", "mine");
    let o = supertwist(
        &dir,
        &["campaign", "small.toml", "--runs", "2", "--out", "mine"],
    );
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("refusing") && err.contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_dir(dir.join("mine")).unwrap().count(),
        1,
        "nothing written"
    );
    let o = supertwist(&dir, &["campaign", "small.toml", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("3/2"));
    let o = supertwist(&dir, &["run", "small.toml", "--variant", "x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("S:INDEX"), "{:?}", text(&o));
}
