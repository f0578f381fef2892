//! The navigation filter's attitude estimate error RMS on `scenarios/forest_fire_sensors.toml`
//! stays within the acceptance's 0.5° on other noise draws than the default (`[sim] seed`), with
//! the velocity error within 0.1 m/s and the mission completed.
//!
//! Each seed draws other GPS, barometer, IMU and magnetometer noise and another pad alignment.
//! The ordinary test flies seeds 0–19 (measured in release with the filter of this commit: RMS
//! 0.280° mean, 0.415° worst, seed 5; velocity 0.032 m/s worst); the ignored one flies seeds
//! 0–99 (0.273° mean, 0.420° worst, seed 34): `cargo test --release -p supertwist-sim --test
//! attitude_estimate_error_stays_within_half_a_degree_across_seeds -- --ignored`.

mod repo_scenarios;

use supertwist_sim::{run_with_sensors, NullSink, RunOptions, Scenario, SensorSuite};

fn scenario(seed: u64) -> Scenario {
    let mut s = repo_scenarios::load("forest_fire_sensors.toml");
    s.sim.seed = seed;
    s
}

/// Flies each seed and checks the bounds; returns the attitude error RMS of each, degrees.
fn check(seeds: &[u64]) -> Vec<f64> {
    let mut failures = Vec::new();
    let mut att = Vec::new();
    for &seed in seeds {
        let s = scenario(seed);
        let mut sensors = SensorSuite::for_scenario(&s);
        let r = run_with_sensors(&s, &mut sensors, &mut NullSink, RunOptions::default());
        let e = sensors.estimate_errors().expect("the ekf estimator is on");
        let a = e.attitude_rms_rad().to_degrees();
        let v = e.velocity_rms_mps();
        println!(
            "seed {seed}: {} attitude {a:.3}° (max {:.3}°) velocity {v:.4} m/s",
            r.status,
            e.attitude_max.to_degrees()
        );
        if !r.status.is_completed() || a > 0.5 || v > 0.1 {
            failures.push(format!(
                "seed {seed}: {} attitude {a:.3}° velocity {v:.4}",
                r.status
            ));
        }
        att.push(a);
    }
    assert!(failures.is_empty(), "{failures:#?}");
    att
}

#[test]
fn seeds_0_to_19_stay_within_half_a_degree() {
    let att = check(&(0..20).collect::<Vec<_>>());
    let worst = att.iter().cloned().fold(0.0, f64::max);
    println!("worst {worst:.3}°");
}

#[test]
#[ignore = "100 flights of 85 s: about 20 s in the test profile on 2 cores"]
fn seeds_0_to_99_stay_within_half_a_degree() {
    let att = check(&(0..100).collect::<Vec<_>>());
    let worst = att.iter().cloned().fold(0.0, f64::max);
    println!("worst {worst:.3}°");
}
