//! The sensor suite allocates nothing per step: with every source on (10 Hz GPS with noise,
//! latency, scheduled and random dropouts; barometer and IMU noise), a run's allocation count
//! does not grow with its number of steps (counted by a global allocator wrapper).

mod counting_alloc;

use counting_alloc::{allocations, fewest_allocations, Counting};

use supertwist_sim::{run_with_sensors, NullSink, RunOptions, Scenario, SensorSuite};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_of_a_run(duration_s: f64) -> u64 {
    // Altitude mode does not need the position fix, so the dropouts switch nothing (a switch
    // record holds a String).
    let text = format!(
        "[sim]\nduration_s = {duration_s}\ninitial_position_m = [0.0, 0.0, 3.0]\ninitial_mode = \"altitude\"\n\
         [sensors.gps]\nrate_hz = 10.0\nnoise_m = 0.1\nvelocity_noise_mps = 0.05\nlatency_s = 0.15\n\
         dropouts_s = [[0.5, 0.7], [2.0, 2.5]]\ndropout_rate_per_s = 2.0\ndropout_duration_s = [0.05, 0.2]\n\
         [sensors.baro]\nrate_hz = 50.0\nnoise_m = 0.05\nbias_m = 0.2\nclimb_rate_noise_mps = 0.05\n\
         [sensors.imu]\neuler_noise_rad = [0.001, 0.001, 0.002]\nrate_noise_rads = [0.01, 0.01, 0.01]\n"
    );
    let s = Scenario::from_toml_str(&text, "alloc.toml").unwrap();
    let mut suite = SensorSuite::for_scenario(&s);
    let before = allocations();
    let r = run_with_sensors(&s, &mut suite, &mut NullSink, RunOptions::default());
    let after = allocations();
    assert!(r.status.is_completed(), "{}", r.status);
    assert!(r.switches.is_empty(), "{:?}", r.switches);
    after - before
}

#[test]
fn allocation_count_does_not_grow_with_steps() {
    let short = fewest_allocations(|| allocations_of_a_run(1.0));
    let long = fewest_allocations(|| allocations_of_a_run(6.0));
    assert_eq!(short, long, "1 s run: {short} allocations, 6 s run: {long}");
}
