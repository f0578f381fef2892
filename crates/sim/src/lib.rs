//! # supertwist-sim
//!
//! Couples the plant (`supertwist-model`) and the controller (`supertwist-control`): scenarios
//! (TOML), the engine loop, pilot stick scripts, the mode schedule ρ(t), the sensor-model hook,
//! streamed logs and metrics.
//!
//! ```no_run
//! use supertwist_sim::{run, NullSink, RunOptions, Scenario};
//!
//! let scenario = Scenario::forest_fire();
//! let result = run(&scenario, &mut NullSink, RunOptions::default());
//! println!("{}: tracking RMSE {:?} m", result.status, result.metrics.autonomous_tracking_rmse_m);
//! ```
#![warn(missing_docs)]

pub mod acceptance;
pub mod campaign;
pub mod chattering;
pub mod commander;
pub mod engine;
pub mod frames;
pub mod imu;
pub mod log;
pub mod magnetometer;
pub mod metrics;
pub mod mission_file;
pub mod pilot;
pub mod scenario;
pub mod schedule;
pub mod sensors;
pub mod status;
pub mod summary;

pub use engine::{run, run_with_sensors, EventRecord, RunOptions, RunResult, Simulation};
pub use log::{
    CsvLayout, CsvSink, EstimateRow, LogRow, LogSink, MemorySink, NavState, NavStatus, NullSink,
    SensorSamples,
};
pub use metrics::{Metrics, SwitchRecord};
pub use scenario::SensorsSection;
pub use scenario::{Scenario, ScenarioError, FOREST_FIRE_TOML};
pub use sensors::{SensorModel, SensorSuite, TrueState};
pub use status::RunStatus;
