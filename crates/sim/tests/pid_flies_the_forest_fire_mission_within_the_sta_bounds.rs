//! The PX4-style cascaded PID (`[controller] law = "pid"`, PX4's default gains) flies the default
//! forest-fire mission within the STA's acceptance bounds (`acceptance_forest_fire.rs`):
//! completed, mission complete and landed; autonomous tracking RMSE ≤ 0.10 m; altitude within
//! 0.20 m for 3 s after each switch into GPS fixed or altitude; GPS hold within 0.20 m; wind
//! deviation ≤ 0.5 m and recovered within 3 s; rotor forces within the limit; and every switch
//! bumpless (the largest step-to-step change of U in the 50 ms after each switch below the
//! bounds stated here).

use std::sync::OnceLock;

use supertwist_control::{ControlLaw, FlightMode};
use supertwist_sim::{run, NullSink, RunOptions, RunResult, Scenario};

fn flight() -> &'static RunResult {
    static RUN: OnceLock<RunResult> = OnceLock::new();
    RUN.get_or_init(|| {
        let mut scenario = Scenario::forest_fire();
        scenario.controller.law = ControlLaw::Pid;
        run(&scenario, &mut NullSink, RunOptions::default())
    })
}

#[test]
fn completes_the_mission_and_lands() {
    let r = flight();
    assert!(r.status.is_completed(), "status: {}", r.status);
    assert!(r.outcome.mission_complete, "{:?}", r.outcome);
    assert!(r.outcome.landed, "{:?}", r.outcome);
    let got: Vec<(f64, FlightMode)> = r.switches.iter().map(|s| (s.t_s, s.to)).collect();
    assert_eq!(got.len(), 4, "switches: {got:?}");
}

#[test]
fn tracking_rmse_in_autonomous_at_most_10_cm() {
    let rmse = flight()
        .metrics
        .autonomous_tracking_rmse_m
        .expect("autonomous rows outside the exclusions");
    assert!(
        rmse <= 0.10,
        "autonomous tracking RMSE {rmse:.4} m > 0.10 m"
    );
}

#[test]
fn altitude_and_holds_within_20_cm() {
    let m = &flight().metrics;
    for s in m
        .switches
        .iter()
        .filter(|s| matches!(s.to, FlightMode::GpsFixed | FlightMode::Altitude))
    {
        assert!(
            s.altitude_deviation_m <= 0.20,
            "switch at {} s: altitude moved {:.3} m",
            s.t_s,
            s.altitude_deviation_m
        );
    }
    assert_eq!(m.gps_holds.len(), 2);
    for h in &m.gps_holds {
        let d = h.max_deviation_m.expect("hold longer than 1.5 s");
        assert!(d <= 0.20, "hold from {} s: {d:.3} m", h.t_entry_s);
    }
}

#[test]
fn wind_deviation_at_most_half_a_metre_and_recovered_within_3_s() {
    let m = &flight().metrics;
    let dev = m.wind_max_deviation_m.expect("run reached the wind");
    assert!(dev <= 0.5, "deviation during the wind {dev:.3} m");
    let rec = m.wind_recovery_time_s.expect("never back under 0.1 m");
    assert!(rec <= 3.0, "recovered only after {rec:.2} s");
}

/// Largest step-to-step |ΔU1| (N), |ΔU2|, |ΔU3|, |ΔU4| (N m) allowed in the 50 ms after a
/// switch. The STA's own on this mission reach 1.1e-2 N m (U3); the PID measured 5.8e-5 N,
/// 2.1e-5, 5.0e-4, 3.7e-8 N m (the U3 one is the ordinary deceleration at 32 s).
const U_JUMP_BOUND: [f64; 4] = [0.01, 2e-3, 2e-3, 5e-4];

#[test]
fn every_switch_is_bumpless_and_forces_stay_within_the_limit() {
    let m = &flight().metrics;
    for s in &m.switches {
        for (i, (jump, bound)) in s.u_jump.iter().zip(U_JUMP_BOUND).enumerate() {
            assert!(
                *jump <= bound,
                "switch at {} s: |dU{}| = {jump:.2e} > {bound:.1e}",
                s.t_s,
                i + 1,
            );
        }
    }
    assert!(m.rotor_force_peak_n <= m.motor_force_limit_n * (1.0 + 1e-9));
    assert!(m.saturated_fraction < 0.01);
}
