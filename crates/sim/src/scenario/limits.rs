//! The documented limits of a scenario (see the module documentation of [`super`]).

/// Largest scenario file accepted, bytes (1 MiB). A scenario is a few kB; a megabyte holds tens
/// of thousands of keyframes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Largest number of plant steps of one run (duration / dt). Ten million steps is 10 000 s at
/// 1 ms, a few seconds of computing, and bounds the run time of any scenario.
pub const MAX_STEPS: u64 = 10_000_000;

/// Largest number of `[[modes]]` entries, and separately of `[[pilot]]` keyframes.
pub const MAX_KEYFRAMES: usize = 100_000;

/// Largest number of `[[wind]]` components.
pub const MAX_WIND_COMPONENTS: usize = 64;

/// Largest plant step, s. Above 0.1 s explicit Euler on the motor dynamics (ω_n = 50 rad/s) is
/// unstable, and the controller's discretisation meaningless.
pub const MAX_DT_S: f64 = 0.1;

/// Smallest plant step, s (1 µs). A documented choice: far below any physical time constant of
/// the plant, and it keeps the time grid, the step count and every per-step interval derived from
/// the duration (such as a log decimation interval) well away from zero and round-off.
pub const MIN_DT_S: f64 = 1e-6;

/// Largest horizontal or vertical distance of a mission position (or the initial position) from
/// home, m. The local ENU plane is a good approximation of WGS84 within this range, and it is
/// well inside the engine's divergence bound.
pub const MAX_DISTANCE_M: f64 = 10_000.0;
