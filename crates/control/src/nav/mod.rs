//! Navigation: the filter between the sensors and the control laws.
//!
//! [`Ekf`] ([`ekf`]) is an error-state extended Kalman filter (Solà, "Quaternion kinematics
//! for the error-state Kalman filter", 2017) of position, velocity, attitude and the gyro and
//! accelerometer biases. It predicts from the IMU, fuses GPS position and velocity through a
//! delayed-state buffer ([`buffer`]), the barometer and the magnetometer's body field, and reports
//! its health, which becomes the [`Estimate`](crate::Estimate)'s validity flags
//! ([`Ekf::estimate`]). Like the rest of the crate it is `no_std`, allocation-free and clockless:
//! time advances only by the `dt` of each IMU sample.

pub mod buffer;
pub mod ekf;

pub use buffer::DelayBuffer;
pub use ekf::{Ekf, EkfConfig, Health, ImuSample, Innovations, N_ERR};
