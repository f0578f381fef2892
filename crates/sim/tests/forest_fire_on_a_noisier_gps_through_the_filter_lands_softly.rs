//! The forest-fire mission on the navigation filter (`[estimator] kind = "ekf"`) with a coarser
//! GPS than `forest_fire_sensors.toml` — 10 Hz, 0.5 m white position noise, 0.1 s latency — and
//! a 50 Hz barometer of 0.2 m noise completes, touches down at ≤ 0.5 m/s, and tracks its
//! autonomous reference with a true RMSE ≤ 0.3 m (issue 11's second acceptance case).

mod repo_scenarios;

use supertwist_sim::{run_with_sensors, MemorySink, RunOptions, Scenario, SensorSuite};

fn scenario() -> Scenario {
    let mut s = repo_scenarios::load("forest_fire_sensors.toml");
    s.sensors.gps.rate_hz = 10.0;
    s.sensors.gps.noise_m = 0.5;
    s.sensors.gps.latency_s = 0.1;
    s.sensors.baro.rate_hz = 50.0;
    s.sensors.baro.noise_m = 0.2;
    // A touchdown faster than 0.5 m/s ends the run as a crash.
    s.vehicle.max_touchdown_speed = 0.5;
    s
}

/// Noise draws `[sim] seed` 0 to 4: each completes, lands softly and tracks within 0.3 m.
#[test]
fn the_mission_on_a_half_metre_gps_completes_lands_softly_and_tracks_within_0_3_m() {
    for seed in 0..5 {
        fly(seed);
    }
}

fn fly(seed: u64) {
    let mut s = scenario();
    s.sim.seed = seed;
    let mut sensors = SensorSuite::for_scenario(&s);
    let mut sink = MemorySink::with_capacity(100_000);
    let r = run_with_sensors(&s, &mut sensors, &mut sink, RunOptions::default());
    let e = sensors.estimate_errors().expect("the ekf estimator is on");
    let rmse = r.metrics.autonomous_tracking_rmse_m.unwrap();
    // The touchdown: the speed of the last airborne row before the vehicle is on the ground
    // after the flight.
    let rows = &sink.rows;
    let first_ground = rows
        .iter()
        .position(|row| row.t > 60.0 && row.on_ground)
        .expect("a touchdown");
    let v = rows[first_ground - 1].vel;
    let touchdown = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    println!(
        "seed {seed}: status {} rmse {rmse:.4} m touchdown {touchdown:.3} m/s at {:.2} s; estimate errors: \
         pos {:.4} m vel {:.4} m/s att {:.4}° (max {:.3}°)",
        r.status,
        rows[first_ground].t,
        e.position_rms_m(),
        e.velocity_rms_mps(),
        e.attitude_rms_rad().to_degrees(),
        e.attitude_max.to_degrees()
    );
    assert!(r.status.is_completed(), "seed {seed}: {}", r.status);
    assert!(rows.last().unwrap().on_ground, "seed {seed}: not landed");
    assert!(
        r.events.iter().any(|e| e.text == "landed and disarmed"),
        "seed {seed}: no landing detected"
    );
    assert!(
        touchdown <= 0.5,
        "seed {seed}: touchdown at {touchdown} m/s"
    );
    assert!(rmse <= 0.3, "seed {seed}: tracking RMSE {rmse} m");
}
