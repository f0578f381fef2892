//! The steppable engine is the run: driving a `Simulation` step by step gives the rows of
//! `run` bit for bit, and the same result; a mode request or sticks injected between steps reach
//! the next controller update, in place of the scenario's schedule and script.

use supertwist_control::{FlightMode, Sticks};
use supertwist_sim::{
    run, LogRow, LogSink, MemorySink, RunOptions, RunStatus, Scenario, Simulation,
};

fn csv(r: &LogRow) -> Vec<u8> {
    let mut v = Vec::new();
    r.write_csv(&mut v).unwrap();
    v
}

/// Take-off, a switch to GPS fixed, a decimated controller (every 2 steps).
fn scenario() -> Scenario {
    Scenario::from_toml_str(
        "[sim]\nduration_s = 4.0\ncontroller_every = 2\ninitial_mode = \"autonomous\"\n\
         [[mission.items]]\nkind = \"takeoff\"\nz = 2.0\n\
         [[modes]]\nt_s = 3.0\nmode = \"gps_fixed\"\n",
        "steps.toml",
    )
    .unwrap()
}

#[test]
fn stepping_by_hand_gives_the_rows_and_result_of_run() {
    let s = scenario();
    let mut sink = MemorySink::with_capacity(5000);
    let r = run(&s, &mut sink, RunOptions::default());
    assert!(r.status.is_completed(), "{}", r.status);

    let mut sim = Simulation::new(&s).unwrap();
    let mut rows = vec![*sim.row()];
    let mut updates = u64::from(sim.controller_updated());
    let end = loop {
        if let Some(status) = sim.step() {
            rows.push(*sim.row());
            break status;
        }
        rows.push(*sim.row());
        updates += u64::from(sim.controller_updated());
    };
    assert_eq!(end, RunStatus::Completed);
    assert!(sim.is_finished());
    // Stepping past the end does nothing.
    assert_eq!(sim.step(), Some(RunStatus::Completed));
    assert_eq!(sim.step_index(), 4000);
    assert_eq!(rows.len(), sink.rows.len());
    assert!(rows.iter().zip(&sink.rows).all(|(a, b)| csv(a) == csv(b)));
    // Every other step is a controller update (0, 2, ..., 3998; the last step's is counted
    // with the final row).
    assert_eq!(updates, 2000);
    let mut h = sim.finish();
    let mut r2 = r.clone();
    for x in [&mut h, &mut r2] {
        x.wall_s = 0.0;
        x.steps_per_s = 0.0;
        x.rows_logged = 0;
        x.metrics.steps_per_s = 0.0;
    }
    assert_eq!(h, r2);
}

#[test]
fn an_injected_mode_request_wins_over_the_schedule_at_the_next_update() {
    let s = scenario();
    let mut sim = Simulation::new(&s).unwrap();
    // The schedule's GPS-fixed request is due at step 3000 (3 s): stop one step before it.
    while sim.step_index() < 2999 {
        sim.step();
    }
    assert_eq!(sim.controller().mode(), FlightMode::Autonomous);
    // The schedule asks for GPS fixed at 3 s; the injected altitude request replaces it.
    sim.request_mode(FlightMode::Altitude);
    sim.step();
    assert!(sim.controller_updated());
    assert_eq!(sim.controller().mode(), FlightMode::Altitude);
    let ev = sim.events().last().unwrap();
    assert!(ev.text.contains("superseded by `altitude`"), "{}", ev.text);
    let sw = sim.switches().last().unwrap();
    assert_eq!(
        (sw.from, sw.to),
        (FlightMode::Autonomous, FlightMode::Altitude)
    );
}

#[test]
fn injected_sticks_replace_the_script_until_cleared() {
    let s = Scenario::from_toml_str(
        "[sim]\nduration_s = 3.0\ninitial_position_m = [0.0, 0.0, 3.0]\ninitial_mode = \"altitude\"\n",
        "sticks.toml",
    )
    .unwrap();
    let mut sim = Simulation::new(&s).unwrap();
    sim.set_sticks(Some(Sticks {
        roll: 0.5,
        ..Sticks::default()
    }));
    while sim.time() < 1.0 {
        sim.step();
    }
    let banked = sim.row().euler[0];
    assert!(banked > 0.1, "roll {banked} rad with the roll stick right");
    sim.set_sticks(None);
    while sim.time() < 2.5 {
        sim.step();
    }
    let level = sim.row().euler[0];
    assert!(
        level.abs() < 0.05,
        "roll {level} rad with the script's centred sticks"
    );
}

/// Records the run's switch and event records as they are handed over.
struct Recorder(Vec<(f64, String)>, usize);

impl LogSink for Recorder {
    fn record(&mut self, _row: &LogRow) -> std::io::Result<()> {
        self.1 += 1;
        Ok(())
    }

    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        self.0.push((t_s, text.to_string()));
        Ok(())
    }
}

#[test]
fn the_sink_gets_every_record_in_time_order_whatever_the_decimation() {
    let s = scenario();
    let mut rec = Recorder(Vec::new(), 0);
    let r = run(
        &s,
        &mut rec,
        RunOptions {
            log_every: 1000,
            progress: None,
            ..Default::default()
        },
    );
    assert_eq!(rec.1, 5, "rows 0, 1000, 2000, 3000, 4000");
    let texts: Vec<&str> = rec.0.iter().map(|(_, t)| t.as_str()).collect();
    assert_eq!(texts.len(), r.switches.len() + r.events.len(), "{texts:?}");
    assert!(
        texts.contains(&"mode autonomous -> gps_fixed (requested)"),
        "{texts:?}"
    );
    assert!(rec.0.windows(2).all(|w| w[0].0 <= w[1].0));
}
