//! The paper's forest-fire mission flown on typical sensors through the navigation filter
//! (`scenarios/forest_fire_sensors.toml`, `[estimator] kind = "ekf"`) completes, lands softly,
//! tracks as closely as the acceptance asks, and the filter's estimate stays close to the truth.

mod repo_scenarios;

use supertwist_sim::{run_with_sensors, MemorySink, RunOptions, Scenario, SensorSuite};

fn scenario() -> Scenario {
    repo_scenarios::load("forest_fire_sensors.toml")
}

#[test]
fn the_mission_completes_on_the_filter_and_its_estimate_tracks_the_truth() {
    let mut s = scenario();
    // A touchdown faster than 0.5 m/s ends the run as a crash.
    s.vehicle.max_touchdown_speed = 0.5;
    let mut sensors = SensorSuite::for_scenario(&s);
    let mut sink = MemorySink::with_capacity(100_000);
    let r = run_with_sensors(&s, &mut sensors, &mut sink, RunOptions::default());
    let e = sensors.estimate_errors().expect("the ekf estimator is on");
    let rmse = r.metrics.autonomous_tracking_rmse_m.unwrap();
    println!(
        "status {} rmse {rmse:.4} m pos {:.4} m vel {:.4} m/s att {:.4}° (max {:.3}°)",
        r.status,
        e.position_rms_m(),
        e.velocity_rms_mps(),
        e.attitude_rms_rad().to_degrees(),
        e.attitude_max.to_degrees()
    );
    assert!(r.status.is_completed(), "{}", r.status);
    assert!(sink.rows.last().unwrap().on_ground, "not landed");
    assert!(rmse <= 0.15, "tracking RMSE {rmse}");
    assert!(e.attitude_rms_rad().to_degrees() <= 0.5);
    assert!(e.velocity_rms_mps() <= 0.1);
}
