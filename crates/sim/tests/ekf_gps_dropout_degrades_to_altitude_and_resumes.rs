//! With the navigation filter in the loop (`[estimator] kind = "ekf"`), a 10 s GPS dropout in
//! GPS fixed makes the filter report the position invalid within its stated time
//! (`EkfConfig::position_timeout_s`, 0.5 s after the last fused fix), the mode degrades to
//! altitude and holds the height, and GPS fixed resumes once the fix is back; the filter's
//! covariance stays symmetric, positive definite and finite throughout.

use supertwist_control::nav::EkfConfig;
use supertwist_control::{Estimate, FlightMode};
use supertwist_model::State;
use supertwist_sim::{
    run_with_sensors, MemorySink, RunOptions, Scenario, SensorModel, SensorSuite,
};

/// The suite, checking the filter's covariance after every update.
struct Checked(SensorSuite, u64);

impl SensorModel for Checked {
    fn estimate(&mut self, t_s: f64, truth: &State, out: &mut Estimate) {
        self.0.estimate(t_s, truth, out);
        let p = self.0.ekf().unwrap().covariance();
        assert!(p.iter().all(|x| x.is_finite()), "non-finite P at {t_s}");
        assert_eq!(*p, p.transpose(), "asymmetric P at {t_s}");
        assert!((0..15).all(|i| p[(i, i)] > 0.0), "P diagonal at {t_s}");
        if self.1.is_multiple_of(100) {
            assert!(p.cholesky().is_some(), "P not positive definite at {t_s}");
        }
        self.1 += 1;
    }
}

#[test]
fn a_ten_second_dropout_in_gps_fixed_degrades_to_altitude_and_gps_fixed_resumes() {
    let s = Scenario::from_toml_str(
        "[sim]\nduration_s = 25.0\ninitial_position_m = [0.0, 0.0, 5.0]\ninitial_mode = \"gps_fixed\"\n\
         [estimator]\nkind = \"ekf\"\n\
         [sensors.gps]\nrate_hz = 10.0\nnoise_m = 0.3\nvelocity_noise_mps = 0.1\nlatency_s = 0.05\n\
         dropouts_s = [[5.0, 15.0]]\n\
         [sensors.baro]\nrate_hz = 50.0\nnoise_m = 0.1\n",
        "ekf_dropout.toml",
    )
    .unwrap();
    let mut sensors = Checked(SensorSuite::for_scenario(&s), 0);
    let mut sink = MemorySink::with_capacity(30_000);
    let r = run_with_sensors(&s, &mut sensors, &mut sink, RunOptions::default());
    assert!(r.status.is_completed(), "{}", r.status);
    let down = r
        .switches
        .iter()
        .find(|w| w.to == FlightMode::Altitude)
        .expect("a degradation");
    assert_eq!(down.from, FlightMode::GpsFixed);
    assert_eq!(down.reason, "requires a position fix");
    // The last fix before the window was measured at 4.9 s and fused at 4.95 s.
    let timeout = EkfConfig::default().position_timeout_s;
    assert!(
        down.t_s > 5.0 && down.t_s <= 4.95 + timeout + 2e-3,
        "degraded at {}",
        down.t_s
    );
    let up = r
        .switches
        .iter()
        .find(|w| w.t_s > down.t_s)
        .expect("a return");
    assert_eq!(
        (up.from, up.to),
        (FlightMode::Altitude, FlightMode::GpsFixed)
    );
    assert!(up.t_s > 15.0 && up.t_s < 17.5, "returned at {}", up.t_s);
    for row in sink.rows.iter().filter(|w| w.t > down.t_s && w.t < up.t_s) {
        assert!(
            (row.pos[2] - 5.0).abs() < 0.5,
            "z {} at {}",
            row.pos[2],
            row.t
        );
    }
    let last = sink.rows.last().unwrap();
    assert_eq!(last.mode, FlightMode::GpsFixed);
    assert!(sensors.0.ekf().unwrap().health().position_valid);
}
