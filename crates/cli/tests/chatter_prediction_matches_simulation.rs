//! The harmonic-balance prediction of the attitude limit cycle (`supertwist chatter-predict`)
//! matches the simulated forest-fire hover over motor bandwidths ω_n ∈ {25, 35, 50, 100, 200}
//! rad/s: for ω_n ≥ 35 the frequency within 10 % and the roll and U2 high-frequency RMS within
//! 20 %; at ω_n = 25 rad/s (a cycle degrees wide) the frequency and the roll RMS within 30 %.

use supertwist_cli::chatter_predict::{predict_row, simulate};
use supertwist_sim::Scenario;

fn within(pred: f64, sim: f64, tol: f64, what: &str, wn: f64) {
    let rel = (pred / sim - 1.0).abs();
    assert!(
        rel <= tol,
        "ω_n = {wn}: {what} predicted {pred:.5}, simulated {sim:.5} ({:.0} % off, tolerance {:.0} %)",
        100.0 * rel,
        100.0 * tol
    );
}

#[test]
fn prediction_against_simulation_over_five_motor_bandwidths() {
    let scenario = Scenario::forest_fire();
    for wn in [25.0, 35.0, 50.0, 100.0, 200.0] {
        let row = predict_row(&scenario, wn);
        let cycle = row.predicted[0].expect("a roll limit cycle is predicted");
        let m = simulate(&scenario, wn).expect("the mission has a GPS-fixed hover");
        let f_sim = m.frequency_hz.expect("the hover oscillates");
        let (tol_f, tol_a) = if wn < 30.0 {
            (0.30, 0.30)
        } else {
            (0.10, 0.20)
        };
        within(cycle.frequency_hz(), f_sim, tol_f, "frequency (Hz)", wn);
        within(
            row.angle_hf_rms[0].unwrap(),
            m.angle_hf_rms[0],
            tol_a,
            "roll HF RMS (rad)",
            wn,
        );
        if wn >= 30.0 {
            within(
                row.torque_hf_rms[0].unwrap(),
                m.torque_hf_rms[0],
                tol_a,
                "U2 HF RMS (N m)",
                wn,
            );
        }
    }
}
