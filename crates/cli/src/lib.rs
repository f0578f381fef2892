//! # supertwist (the command's library half)
//!
//! The parts of the `supertwist` command that need no running simulation, kept in a library so
//! that they can be unit-tested on synthetic [`LogRow`](supertwist_sim::LogRow)s:
//! - [`output`]: the output directory (the `.supertwist` marker, refusing foreign directories)
//!   and atomic writes (temp file in the same directory, then rename);
//! - [`pipeline`]: a log sink whose writing runs on a thread of its own;
//! - [`tee`]: the log sink that streams CSV and keeps a decimated copy in memory for figures;
//! - [`figures`]: the paper's Figures 1–7 in SVG and PNG (plotters);
//! - [`chart`]: what the run and campaign figures share (font, axis style, rendering, min/max
//!   decimation);
//! - [`report`]: the self-contained `report.html`;
//! - [`perturbation`]: the estimate of δ_i of Assumption 1 (eq. 31) from a logged flight;
//! - [`run`]: `supertwist run` (scenario loading, the run, every output);
//! - [`check_gains`]: `supertwist check-gains` (conditions 32 and 36, margins, verdict);
//! - [`link`]: the MAVLink 2 vehicle endpoint and `supertwist link` ([`link::session`]);
//! - [`ulog`]: PX4 ULog `log.ulg` for Flight Review, PlotJuggler and pyulog;
//! - [`campaign`]: `supertwist campaign` and `campaign merge` (Monte-Carlo campaigns);
//! - [`pil`]: `supertwist pil`, processor in the loop on an emulated STM32F405.
//!
//! [`frames`] (ENU ↔ NED, geodetic ↔ local) and [`mission_file`] (`.plan`, `QGC WPL 110`) live in
//! the sim crate, so that a scenario's `mission.file` can be read there; they are re-exported
//! here under their old paths.
//!
//! The binary (`src/main.rs`) parses the command line and calls these.
#![warn(missing_docs)]

pub mod campaign;
pub mod chart;
pub mod chatter_predict;
pub mod check_gains;
pub mod figures;
pub mod link;
pub mod output;
pub mod perturbation;
pub mod pil;
pub mod pipeline;
pub mod report;
pub mod run;
pub mod tee;
pub mod ulog;

pub use supertwist_sim::{frames, mission_file};
