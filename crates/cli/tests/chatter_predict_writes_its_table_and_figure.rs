//! `supertwist chatter-predict --simulate --out DIR` prints one row per ω_n with the predicted
//! and simulated values, and writes chatter_prediction.csv and its figure; a bad ω_n is a
//! usage error.

mod common;
use common::*;

#[test]
fn the_table_csv_and_figure_are_written() {
    let dir = scratch("chatter-predict");
    let (out, _) = supertwist_ok(
        &dir,
        &[
            "chatter-predict",
            "--omega-n",
            "50,100",
            "--simulate",
            "--out",
            "o",
        ],
    );
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("50.0 |") || l.trim_start().starts_with("100.0 |"))
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    for r in &rows {
        assert!(!r.contains(" - "), "every column has a value: {r}");
    }
    let csv = std::fs::read_to_string(dir.join("o/chatter_prediction.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.starts_with("motor_natural_freq_rad_s,pred_frequency_hz,sim_frequency_hz"));
    for ext in ["svg", "png"] {
        let f = dir.join(format!("o/chatter_prediction.{ext}"));
        assert!(
            std::fs::metadata(&f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
    let o = supertwist(&dir, &["chatter-predict", "--omega-n", "50,-3"]);
    assert_eq!(o.status.code(), Some(2));
}
