//! The navigation filter ([`supertwist_control::nav::Ekf`]): one prediction and one GPS fusion.
//!
//! - `predict`: one IMU sample, as the filter runs it (the nominal state every sample, the
//!   covariance every `covariance_every` = 4 samples): the mean cost per 1 kHz sample.
//! - `predict_with_covariance`: one IMU sample with `covariance_every` = 1 (the 15 × 15
//!   covariance prediction P ← F P Fᵀ + Q at every sample): the cost of one covariance step.
//! - `fuse_gps`: one GPS fix (horizontal position and 3-D velocity, five scalar updates) with
//!   its 50 ms latency read from the delayed-state buffer.
//!
//! The scalar type is the crate's `Real`: `cargo bench -p supertwist-control --bench
//! nav_filter` measures f64; `cargo bench -p supertwist-control --bench nav_filter --features
//! f32` measures f32 (the `f32` feature switches the whole crate).

use divan::{black_box, Bencher};
use supertwist_control::nav::{Ekf, EkfConfig, ImuSample};
use supertwist_control::{Real, Vec3};

fn main() {
    divan::main();
}

const G: Real = 9.81;

/// A slow level turn: a small constant rate and the specific force of hover.
fn sample() -> ImuSample {
    ImuSample {
        specific_force: Vec3::new(0.01, -0.02, G),
        angular_rate: Vec3::new(0.001, -0.002, 0.05),
        dt: 1e-3,
    }
}

fn aligned(covariance_every: u32) -> Ekf {
    let mut f = Ekf::new(EkfConfig {
        covariance_every,
        ..EkfConfig::default()
    });
    f.align(
        &Vec3::new(0.0, 0.0, G),
        &Vec3::zeros(),
        &Vec3::new(0.0, 20.0, -45.0),
        &Vec3::new(1.0, 2.0, 5.0),
    );
    // Fill the delayed-state buffer and settle the covariance.
    for k in 0..2000 {
        f.predict(&sample());
        if k % 100 == 0 {
            let p = f.estimate().position;
            f.fuse_gps([p.x, p.y], &Vec3::zeros(), 0.05);
        }
        if k % 20 == 0 {
            f.fuse_baro(5.0);
        }
    }
    f
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn predict(bencher: Bencher) {
    let mut f = aligned(4);
    let s = sample();
    bencher.bench_local(|| f.predict(black_box(&s)));
}

#[divan::bench(sample_count = 200, sample_size = 1000)]
fn predict_with_covariance(bencher: Bencher) {
    let mut f = aligned(1);
    let s = sample();
    bencher.bench_local(|| f.predict(black_box(&s)));
}

#[divan::bench(sample_count = 200, sample_size = 100)]
fn fuse_gps(bencher: Bencher) {
    let mut f = aligned(4);
    let p = f.estimate().position;
    let v = f.estimate().velocity;
    bencher.bench_local(|| black_box(f.fuse_gps(black_box([p.x, p.y]), black_box(&v), 0.05)));
}
