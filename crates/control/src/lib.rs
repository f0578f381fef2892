//! # supertwist-control
//!
//! The multi-mode super-twisting flight controller of the paper (`shared/paper.md`), as code that
//! can run on a flight controller: `#![no_std]`, no allocation, no clock, no I/O. Every update
//! takes `dt` explicitly (PX4's `lib/` pattern: the law is a plain struct, gains are pushed in).
//!
//! Layers, top to bottom:
//! - [`Controller`] ([`controller`]): one `update(&Inputs) -> Command` per control step; the
//!   [`Telemetry`] is pulled on demand.
//! - [`mode`]: the mode vocabulary (numbers, requirements, reasons).
//! - [`manager`]: the mode manager, the switching signal ρ(t), refusals and degradations.
//! - [`modes`]: one file per flight mode; a mode only produces a [`Setpoint`].
//! - [`stack`]: the one shared controller stack that executes any [`Setpoint`]: position x/y
//!   (eq. 23–29), altitude (eq. 19–22) or manual thrust (eq. 18), attitude (eq. 9–17, always
//!   running), then the [`mixer`].
//! - [`sta`]: the super-twisting primitive (eq. 17, and its sigmoid variant eq. 21–22).
//! - [`pid`]: a PX4-style cascaded PID the stack runs in place of the paper's laws with
//!   `law = "pid"`, for comparison.
//!
//! Conventions (frames, rotor numbering, signs) are in `docs/conventions.md` of the repository.
#![no_std]
#![warn(missing_docs)]

pub mod controller;
pub mod estimate;
pub mod gain_conditions;
pub mod laws;
pub mod manager;
pub mod math;
pub mod mission;
pub mod mixer;
pub mod mode;
pub mod modes;
pub mod motor_lead;
pub mod nav;
pub mod params;
pub mod pid;
pub mod setpoint;
pub mod sta;
pub mod stack;
pub mod telemetry;
pub mod trajectory;

pub use controller::{Command, Controller, Inputs};
pub use estimate::{Estimate, Sticks};
pub use mission::{ItemKind, MissionError, MissionItem, YawSetting, MAX_MISSION_ITEMS};
pub use mode::{FlightMode, ModeReason};
pub use params::{
    AttitudeLaw, ConfigError, ControlLaw, ControllerConfig, Gains, Limits, NominalParams, PidGains,
};
pub use setpoint::{AxisRef, HorizontalSetpoint, Setpoint, VerticalSetpoint};
pub use telemetry::{Event, Events, Telemetry};

/// The controller's scalar type.
///
/// `f64` by default; `f32` with the `f32` feature, for single-precision FPUs such as the
/// Cortex-M4F of `thumbv7em-none-eabihf`, where f64 is emulated in software and about ten times
/// slower. A feature was chosen over a generic `T: RealField` so that the laws read like the
/// paper's equations (plain literals, no `T::from_f64`) and so that a flight build carries one
/// monomorphisation. The feature is meant for the firmware build of this crate alone: the
/// simulator (`sim`) uses the default `f64`.
#[cfg(not(feature = "f32"))]
pub type Real = f64;
/// The controller's scalar type (`f32` build). See the `f64` variant for the rationale.
#[cfg(feature = "f32")]
pub type Real = f32;

/// 3-vector of [`Real`].
pub type Vec3 = nalgebra::Vector3<Real>;
