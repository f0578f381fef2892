//! Speed of the closed loop.
//!
//! - `closed_loop_step`: one plant step (paper dynamics, Euler, 1 ms) plus one controller
//!   update, hovering in GPS fixed. Goal (issue 4): ≤ 150 ns median.
//! - `closed_loop_step_ekf`: the same step with the navigation filter in the loop
//!   (`[estimator] kind = "ekf"`: the IMU and magnetometer models, a 10 Hz GPS of 0.3 m noise
//!   and 50 ms latency, a 50 Hz barometer of 0.1 m, the filter's prediction, fusions and
//!   estimate), hovering in GPS fixed on the filter's estimate.
//! - `engine_hover_10k_steps`: the same hover through the engine for 10 s (10 000 steps): the
//!   difference to 10 000 × `closed_loop_step` is the engine's own cost per step (row, metrics,
//!   status checks, pilot script, schedule).
//! - `forest_fire_run`: the whole default mission (80 000 steps) through the engine, with the
//!   metrics and the `NullSink` (no log written).
//!
//! Run with `cargo bench -p supertwist-sim --bench closed_loop`.

use nalgebra::Vector3;
use supertwist_control::{Controller, FlightMode, Inputs, Sticks};
use supertwist_model::{Dynamics, Integrator, Plant, State, Wind};
use supertwist_sim::scenario::sensors::EstimatorKind;
use supertwist_sim::sensors::truth_estimate;
use supertwist_sim::{run, NullSink, RunOptions, Scenario, SensorModel, SensorSuite};

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn closed_loop_step(bencher: divan::Bencher) {
    let scenario = Scenario::default();
    let params = scenario.vehicle.clone();
    let start = State::hover(&params, Vector3::new(0.0, 0.0, 5.0), 0.0);
    let mut plant = Plant::new(
        params,
        Dynamics::Paper,
        Integrator::Euler,
        Wind::none(),
        start,
    )
    .expect("valid default plant");
    let mut controller = Controller::new(scenario.controller_config(), FlightMode::GpsFixed);
    controller.arm();
    let dt = 1e-3;
    let mut step = move || {
        let out = controller.update(&Inputs {
            estimate: truth_estimate(plant.state()),
            sticks: Sticks::default(),
            mode_request: None,
            dt,
        });
        plant.step(&out.rotor_speed_cmd, dt)
    };
    // Settle the loop first (motors and integrators).
    for _ in 0..2000 {
        step();
    }
    bencher.bench_local(move || divan::black_box(step()));
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn closed_loop_step_ekf(bencher: divan::Bencher) {
    let scenario = Scenario::default();
    let params = scenario.vehicle.clone();
    let start = State::hover(&params, Vector3::new(0.0, 0.0, 5.0), 0.0);
    let mut plant = Plant::new(
        params.clone(),
        Dynamics::Paper,
        Integrator::Euler,
        Wind::none(),
        start,
    )
    .expect("valid default plant");
    let mut section = scenario.sensors.clone();
    section.gps.rate_hz = 10.0;
    section.gps.noise_m = 0.3;
    section.gps.velocity_noise_mps = 0.1;
    section.gps.latency_s = 0.05;
    section.baro.rate_hz = 50.0;
    section.baro.noise_m = 0.1;
    let dt = 1e-3;
    let mut sensors =
        SensorSuite::with_estimator(&section, EstimatorKind::Ekf, params.gravity, 0, dt);
    let mut controller = Controller::new(scenario.controller_config(), FlightMode::GpsFixed);
    controller.arm();
    let mut estimate = truth_estimate(plant.state());
    let mut k: u64 = 0;
    let mut step = move || {
        sensors.estimate(k as f64 * dt, plant.state(), &mut estimate);
        k += 1;
        let out = controller.update(&Inputs {
            estimate,
            sticks: Sticks::default(),
            mode_request: None,
            dt,
        });
        plant.step(&out.rotor_speed_cmd, dt)
    };
    // Settle the loop and the filter first.
    for _ in 0..5000 {
        step();
    }
    bencher.bench_local(move || divan::black_box(step()));
}

#[divan::bench(sample_count = 20, sample_size = 1)]
fn engine_hover_10k_steps(bencher: divan::Bencher) {
    let scenario = Scenario::from_toml_str(
        "[sim]\nduration_s = 10.0\ninitial_position_m = [0.0, 0.0, 5.0]\ninitial_mode = \"gps_fixed\"\n",
        "hover.toml",
    )
    .expect("valid hover scenario");
    bencher.bench_local(|| {
        let r = run(&scenario, &mut NullSink, RunOptions::default());
        divan::black_box(r.steps)
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn forest_fire_run(bencher: divan::Bencher) {
    let scenario = Scenario::forest_fire();
    bencher.bench_local(|| {
        let r = run(&scenario, &mut NullSink, RunOptions::default());
        divan::black_box(r.steps)
    });
}
