//! The engine allocates nothing per step: a run's allocation count does not grow with its
//! number of steps (counted by a global allocator wrapper around the system allocator).

mod counting_alloc;

use counting_alloc::{allocations, fewest_allocations, Counting};

use supertwist_sim::{run, NullSink, RunOptions, Scenario};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_of_a_run(duration_s: f64) -> u64 {
    // Hover in GPS fixed in turbulence, with pilot keyframes and a CSV-free sink: every per-step
    // path (wind filters, stick script, schedule, metrics, status checks) runs, and nothing
    // happens that records an event.
    let text = format!(
        "[sim]\nduration_s = {duration_s}\ninitial_position_m = [0.0, 0.0, 3.0]\ninitial_mode = \"gps_fixed\"\n\
         [[pilot]]\nt_s = 0.0\n[[pilot]]\nt_s = 100.0\nroll = 0.5\n\
         [[wind]]\nkind = \"dryden\"\nsigma_mps = [0.3, 0.3, 0.1]\n"
    );
    let s = Scenario::from_toml_str(&text, "alloc.toml").unwrap();
    let before = allocations();
    let r = run(&s, &mut NullSink, RunOptions::default());
    let after = allocations();
    assert!(r.status.is_completed(), "{}", r.status);
    after - before
}

#[test]
fn allocation_count_does_not_grow_with_steps() {
    let short = fewest_allocations(|| allocations_of_a_run(1.0));
    let long = fewest_allocations(|| allocations_of_a_run(6.0));
    assert_eq!(short, long, "1 s run: {short} allocations, 6 s run: {long}");
}
