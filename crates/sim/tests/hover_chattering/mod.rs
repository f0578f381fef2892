//! Shared by the attitude-law hover tests: the forest-fire mission flown with a given motor,
//! nominal motor model and attitude law, and its GPS-fixed hover's chattering measure.

use supertwist_control::AttitudeLaw;
use supertwist_sim::chattering::WindowChattering;
use supertwist_sim::{run, NullSink, RunOptions, RunResult, Scenario};

/// One degree, rad.
pub const DEG: f64 = std::f64::consts::PI / 180.0;

/// Flies the forest-fire mission with plant motor ω_n `plant`, nominal ω_n `nominal` (rad/s)
/// and the attitude law `law`.
pub fn fly(plant: f64, nominal: f64, law: AttitudeLaw) -> RunResult {
    let mut s = Scenario::forest_fire();
    s.vehicle.motor_natural_freq = plant;
    s.controller.vehicle.motor_natural_freq = nominal;
    s.controller.attitude_law = law;
    run(&s, &mut NullSink, RunOptions::default())
}

/// The run's hover window (33–37.5 s), after checking that the run completed.
pub fn hover(r: &RunResult) -> &WindowChattering {
    assert!(r.status.is_completed(), "status: {}", r.status);
    let h = r
        .metrics
        .chattering
        .hover
        .as_ref()
        .expect("the mission has a GPS-fixed hover");
    assert!(
        h.t_start_s < 33.5 && h.t_end_s > 37.5,
        "hover window {}..{} s",
        h.t_start_s,
        h.t_end_s
    );
    h
}

/// The larger of the roll and pitch HF RMS, rad.
pub fn roll_pitch(h: &WindowChattering) -> f64 {
    h.euler_hf_rms_rad[0].max(h.euler_hf_rms_rad[1])
}

/// The larger of the U2 and U3 HF RMS, N m.
pub fn torque(h: &WindowChattering) -> f64 {
    h.u_hf_rms[1].max(h.u_hf_rms[2])
}

/// Asserts that the hover's larger roll/pitch HF RMS is at most `deg` degrees.
pub fn assert_roll_pitch_within(h: &WindowChattering, deg: f64) {
    assert!(
        roll_pitch(h) <= deg * DEG,
        "roll/pitch {} rad",
        roll_pitch(h)
    );
}

/// Asserts that the hover's larger U2/U3 HF RMS is at most `n_m` N m.
pub fn assert_torque_within(h: &WindowChattering, n_m: f64) {
    assert!(torque(h) <= n_m, "U2/U3 {} N m", torque(h));
}

/// Asserts that every rotor speed's hover HF RMS is at most `rads` rad/s.
pub fn assert_rotors_within(h: &WindowChattering, rads: f64) {
    for (i, &w) in h.rotor_speed_hf_rms_rads.iter().enumerate() {
        assert!(w <= rads, "rotor {} HF RMS {w} rad/s", i + 1);
    }
}

/// Asserts that the run's autonomous tracking RMSE is at most `m` metres.
pub fn assert_tracking_within(r: &RunResult, m: f64) {
    let rmse = r
        .metrics
        .autonomous_tracking_rmse_m
        .expect("autonomous rows");
    assert!(rmse <= m, "tracking RMSE {rmse} m");
}
