//! With the navigation filter on, `supertwist run` writes the estimate-against-truth figure
//! (`fig_estimate`, with the GPS fixes and barometer samples; a small SVG) and the report's
//! table of estimate errors (`summary.json` `estimate_errors`); on the true state it writes
//! neither.

mod common;

const EKF: &str = r#"
name = "estimate_check"
[sim]
duration_s = 6.0
initial_position_m = [1.0, 2.0, 5.0]
initial_mode = "gps_fixed"
[estimator]
kind = "ekf"
[sensors.gps]
rate_hz = 10.0
noise_m = 0.3
latency_s = 0.05
[sensors.baro]
rate_hz = 50.0
noise_m = 0.1
"#;

#[test]
fn the_filters_run_has_the_figure_and_the_error_table_and_the_truths_has_neither() {
    let dir = common::scratch("report-estimate");
    common::write(&dir, "ekf.toml", EKF);
    let o = common::supertwist(&dir, &["run", "ekf.toml", "--out", "o", "-q"]);
    let (out, err) = common::text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let od = dir.join("o");
    let svg = std::fs::read_to_string(od.join("fig_estimate.svg")).unwrap();
    assert!(od.join("fig_estimate.png").is_file());
    assert!(
        svg.len() < 200_000,
        "fig_estimate.svg is {} bytes",
        svg.len()
    );
    // Two lines per panel (truth, estimate), one polyline each (with the axes' and the legend's),
    // not one element per segment (the 300 rows would give 1800).
    let polylines = svg.matches("<polyline").count();
    assert!((6..=100).contains(&polylines), "{polylines} polylines");
    assert!(svg.contains("GPS fix") && svg.contains("barometer"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(od.join("summary.json")).unwrap()).unwrap();
    let e = &summary["estimate_errors"];
    let rms = |k: &str| e[k]["rms"].as_f64().unwrap();
    let max = |k: &str| e[k]["max"].as_f64().unwrap();
    assert!(rms("position_m") > 1e-3 && rms("position_m") < 0.3, "{e}");
    assert!(
        rms("velocity_mps") > 1e-4 && rms("velocity_mps") < 0.2,
        "{e}"
    );
    assert!(
        rms("attitude_rad") > 1e-5 && rms("attitude_rad") < 0.02,
        "{e}"
    );
    for k in ["position_m", "velocity_mps", "attitude_rad"] {
        assert!(max(k) >= rms(k), "{k}: {e}");
    }
    let html = std::fs::read_to_string(od.join("report.html")).unwrap();
    assert!(html.contains("<h3>Estimate against truth</h3>"));
    assert!(html.contains("id=\"fig_estimate\""));

    let truth = EKF.replace("kind = \"ekf\"", "kind = \"truth\"");
    common::write(
        &dir,
        "truth.toml",
        truth.split("[sensors.gps]").next().unwrap(),
    );
    let o = common::supertwist(&dir, &["run", "truth.toml", "--out", "t", "-q"]);
    assert!(o.status.success());
    let td = dir.join("t");
    assert!(!td.join("fig_estimate.svg").exists());
    let html = std::fs::read_to_string(td.join("report.html")).unwrap();
    assert!(!html.contains("Estimate against truth"));
    std::fs::remove_dir_all(&dir).unwrap();
}
