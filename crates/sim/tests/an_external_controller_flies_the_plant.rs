//! `Simulation::step_with_rotor_commands` lets an external controller fly the plant: the
//! built-in controller does not run (its telemetry stays), the estimate is still refreshed at
//! the controller's update steps, the status checks still end the run, nothing is allocated
//! per step, and `step` hands the plant back to the controller.

mod counting_alloc;

use counting_alloc::{allocations, fewest_allocations, Counting};
use supertwist_sim::{RunStatus, Scenario, SensorSuite, Simulation};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn hover(extra: &str) -> Scenario {
    let text = format!(
        "[sim]\nduration_s = 2.0\ninitial_position_m = [0.0, 0.0, 2.0]\ncontroller_every = 4\n{extra}"
    );
    Scenario::from_toml_str(&text, "external.toml").unwrap()
}

#[test]
fn hover_commands_hold_the_hover_and_the_controller_does_not_run() {
    let s = hover("");
    let w = s.vehicle.hover_rotor_speed();
    let mut sim = Simulation::new(&s).unwrap();
    let telemetry = *sim.telemetry();
    let mut status = None;
    while status.is_none() {
        status = sim.step_with_rotor_commands([w; 4]);
        // The estimate is the state of the latest update step (every 4 plant steps).
        let k = sim.step_index();
        if k.is_multiple_of(4) {
            assert_eq!(sim.estimate().position, sim.plant().state().position);
        }
        assert!(!sim.controller_updated());
    }
    assert_eq!(status, Some(RunStatus::Completed));
    assert_eq!(*sim.telemetry(), telemetry);
    let p = sim.plant().state().position;
    assert!((p.z - 2.0).abs() < 1e-9 && p.x.abs() < 1e-9, "{p:?}");
    assert_eq!(sim.last_command().rotor_speed_cmd, [w; 4]);
}

#[test]
fn idle_commands_fall_and_crash_and_step_hands_back_to_the_controller() {
    let s = hover("");
    let mut sim = Simulation::new(&s).unwrap();
    let mut status = None;
    while status.is_none() {
        status = sim.step_with_rotor_commands([0.0; 4]);
    }
    assert_eq!(status.unwrap().name(), "crashed");

    // Half a second of falling, then the controller catches the vehicle (gps_fixed hold).
    let s = hover("initial_mode = \"gps_fixed\"\n");
    let mut sim = Simulation::new(&s).unwrap();
    for _ in 0..300 {
        assert!(sim.step_with_rotor_commands([0.0; 4]).is_none());
    }
    let z = sim.plant().state().position.z;
    assert!(z < 1.8, "{z}");
    while sim.step().is_none() {}
    assert!(sim.status().is_completed(), "{}", sim.status());
    // The last step, 2000, is a controller update: the controller flies again.
    assert_eq!(sim.step_index(), 2000);
    assert!(sim.controller_updated());
}

fn allocations_of_external_steps(steps: usize) -> u64 {
    let s = hover("[sensors.gps]\nrate_hz = 10.0\nnoise_m = 0.05\n");
    let w = s.vehicle.hover_rotor_speed();
    let mut sensors = SensorSuite::for_scenario(&s);
    let mut sim = Simulation::with_sensors(&s, &mut sensors).unwrap();
    let before = allocations();
    for _ in 0..steps {
        sim.step_with_rotor_commands([w; 4]);
    }
    allocations() - before
}

#[test]
fn external_steps_allocate_nothing() {
    let short = fewest_allocations(|| allocations_of_external_steps(100));
    let long = fewest_allocations(|| allocations_of_external_steps(1900));
    assert_eq!(short, long);
}
