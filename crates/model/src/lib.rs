//! # supertwist-model
//!
//! The quadrotor plant of the multi-mode super-twisting paper (`/work/shared/paper.md`):
//! eq. (1)–(8) with Table I, second-order motors with saturation, aerodynamic drag, wind
//! (constant, interval, 1 − cos gust, Dryden) and ground contact, integrated by explicit Euler
//! or RK4. It knows nothing of the controller: its input is the four commanded rotor speeds,
//! its output the true [`State`].
//!
//! Frames and signs follow `docs/conventions.md`: world ENU (z up), body FLU, Z-Y-X Euler
//! angles, "+" rotor layout with rotors 1 and 3 counter-clockwise.
//!
//! ```
//! use supertwist_model::{Dynamics, Integrator, Params, Plant, State, Wind};
//! use nalgebra::Vector3;
//!
//! let params = Params::default();
//! let start = State::landed_at(Vector3::zeros(), 0.0);
//! let mut plant = Plant::new(params, Dynamics::Paper, Integrator::Euler, Wind::none(), start)
//!     .unwrap();
//! for _ in 0..2000 {
//!     plant.step(&[600.0; 4], 1e-3); // above the 572.8 rad/s hover speed: take off
//! }
//! assert!(plant.state().position.z > 0.1);
//! ```
//!
//! Paper slips handled here (each documented where it is resolved and pinned by a test):
//! eq. (5) U4 = c Σ(−1)^i F_i is off in units, c ω_i² is used ([`rotor::wrench`]); eq. (7)/(8)
//! print the gyroscopic term with the same sign on roll and pitch, eq. (4) is followed
//! ([`rotor::gyroscopic_torque`]); eq. (7)'s yaw line carries a stray ω̇, dropped
//! ([`Dynamics`]); eq. (6)'s A_i appear as accelerations in eq. (7), they are taken as drag
//! force / m and drag torque / I ([`aero`]).
#![warn(missing_docs)]

pub mod aero;
pub mod battery;
mod dynamics;
pub mod kinematics;
pub mod params;
pub mod plant;
pub mod rotor;
pub mod state;
pub mod wind;

pub use battery::{Battery, BatteryParams};
pub use params::{ParamError, Params};
pub use plant::{Dynamics, Integrator, Plant, StepReport, Touchdown};
pub use state::State;
pub use wind::{Wind, WindComponent};
