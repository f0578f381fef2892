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
