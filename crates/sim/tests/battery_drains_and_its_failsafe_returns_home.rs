//! The battery model in the engine: on by default it drains over the forest-fire flight
//! (charge, voltage and current in the log) and leaves the flight itself bit-identical to a run
//! without it; with `sag` a nearly empty pack lowers the rotors' top speed; and its low levels
//! act as PX4's commander does: a warning at the low level (on the ground: warning only), then
//! at the critical level a return to launch that lands at home, mid-mission.

use supertwist_sim::{
    run, scenario::LowBatteryAction, LogRow, MemorySink, NullSink, RunOptions, Scenario,
};

fn rows(s: &Scenario) -> Vec<LogRow> {
    let mut sink = MemorySink::with_capacity(s.steps() as usize + 1);
    let r = run(s, &mut sink, RunOptions::default());
    assert!(r.status.is_completed(), "{}", r.status);
    sink.rows
}

#[test]
fn the_default_battery_drains_and_does_not_change_the_flight() {
    let with = rows(&Scenario::forest_fire());
    let mut off = Scenario::forest_fire();
    off.battery.enabled = false;
    let without = rows(&off);
    assert_eq!(with.len(), without.len());
    for (a, b) in with.iter().zip(&without) {
        assert!(b.battery_soc.is_nan() && b.battery_v.is_nan() && b.battery_a.is_nan());
        let a = LogRow {
            battery_v: f64::NAN,
            battery_a: f64::NAN,
            battery_soc: f64::NAN,
            ..*a
        };
        // Same flight, bit for bit (NaN fields compared by their bits).
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "t = {}", a.t);
    }
    let first = with.first().unwrap();
    let last = with.last().unwrap();
    assert_eq!(first.battery_soc, 1.0);
    assert!(with
        .windows(2)
        .all(|w| w[1].battery_soc <= w[0].battery_soc));
    // 80 s, mostly at hover (≈ 17–18 A from a 5 Ah pack): 6–10 % drawn.
    let drawn = first.battery_soc - last.battery_soc;
    println!("drawn {:.2} % over the flight", 100.0 * drawn);
    assert!((0.04..0.12).contains(&drawn), "{drawn}");
    let hover = with.iter().find(|r| (r.t - 40.0).abs() < 1e-9).unwrap();
    println!(
        "at 40 s: {:.2} V, {:.1} A",
        hover.battery_v, hover.battery_a
    );
    assert!(
        (14.0..16.8).contains(&hover.battery_v),
        "{}",
        hover.battery_v
    );
    assert!(
        (12.0..25.0).contains(&hover.battery_a),
        "{}",
        hover.battery_a
    );
}

#[test]
fn a_sagging_empty_pack_lowers_the_rotors_top_speed() {
    // A heavier vehicle (1.5 kg: hover at 625 rad/s) climbing out with an empty pack.
    let mut s = Scenario::forest_fire();
    s.vehicle.mass = 1.5;
    s.battery.sag = true;
    s.battery.initial_soc = 0.0;
    s.battery.low_action = LowBatteryAction::Warning;
    let mut sink = MemorySink::with_capacity(s.steps() as usize + 1);
    run(&s, &mut sink, RunOptions::default());
    let sag = sink.rows;
    let top = sag.iter().flat_map(|r| r.w).fold(0.0f64, f64::max);
    // An empty 4S pack under load is below 13.1 V of 16.8 V: ω_max ≈ 0.78 · 880 rad/s.
    println!("fastest rotor with a sagging empty pack: {top:.1} rad/s");
    assert!(top < 0.78 * s.vehicle.omega_max, "{top}");
    let free = rows(&Scenario {
        battery: supertwist_sim::scenario::BatterySection {
            sag: false,
            ..s.battery
        },
        ..s.clone()
    });
    let free_top = free.iter().flat_map(|r| r.w).fold(0.0f64, f64::max);
    println!("without sag: {free_top:.1} rad/s");
    assert!(free_top > top + 10.0, "{free_top} vs {top}");
}

#[test]
fn the_critical_level_returns_to_launch_mid_mission() {
    let mut s = Scenario::forest_fire();
    s.modes.clear();
    s.battery.capacity_ah = 1.0;
    s.battery.initial_soc = 0.13;
    s.battery.low_action = LowBatteryAction::Return;
    let r = run(&s, &mut NullSink, RunOptions::default());
    assert!(r.status.is_completed(), "{}", r.status);
    let texts: Vec<(f64, &str)> = r.events.iter().map(|e| (e.t_s, e.text.as_str())).collect();
    println!("{texts:?}");
    let low = texts
        .iter()
        .find(|(_, t)| t.starts_with("battery low"))
        .expect("a low-battery warning");
    assert_eq!(low.0, 0.0, "warned on the ground at start");
    assert_eq!(
        low.1, "battery low (13 % left)",
        "on the ground: a warning only"
    );
    let critical = texts
        .iter()
        .find(|(_, t)| t.starts_with("battery critical"))
        .expect("a critical-battery warning");
    assert!(
        critical.1.ends_with("returning to launch"),
        "{}",
        critical.1
    );
    assert!((6.0..30.0).contains(&critical.0), "at {} s", critical.0);
    assert!(r.outcome.landed, "{:?}", r.outcome);
    assert!(!r.outcome.mission_complete, "the mission was cut short");
    assert!(r.outcome.items_reached < r.outcome.items_total);
    let mut sink = MemorySink::with_capacity(s.steps() as usize + 1);
    run(&s, &mut sink, RunOptions::default());
    let at_warning = sink.rows.iter().find(|row| row.t >= critical.0).unwrap();
    assert!(
        at_warning.pos[0].hypot(at_warning.pos[1]) > 3.0,
        "the warning came away from home: {:?}",
        at_warning.pos
    );
    let end = sink.rows.last().unwrap();
    let d = end.pos[0].hypot(end.pos[1]);
    println!(
        "landed {d:.2} m from home, {:.1} % left",
        100.0 * end.battery_soc
    );
    assert!(d < 1.0 && end.on_ground && !end.armed, "{:?}", end.pos);
}
