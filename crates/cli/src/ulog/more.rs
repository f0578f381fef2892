//! The sink's sensor, pilot, mission and controller-status topics (see [`super::sink`] for
//! the vehicle topics).
//!
//! | topic | from the row |
//! |---|---|
//! | `vehicle_gps_position` | with a GPS model: each new fix (its measurement time as `timestamp_sample`, its x, y and velocity; the model measures no height, `alt` is the true altitude AMSL), `fix_type` 3 (0 in a dropout); without: the true position at 10 Hz, `fix_type` 3. `eph`/`epv` the model's 1σ noise (0 for a perfect receiver), `satellites_used` a nominal 10 (no constellation is modelled), `hdop`, `vdop`, `heading` NaN (not modelled), `time_utc_usec` = [`SIM_START_UTC_US`] + t |
//! | `sensor_combined` | 100 Hz: the IMU model's sample (FRD) with the navigation filter; else an ideal IMU: the true body rates and the specific force Rᵀ(a − g) over the last row interval, a = Δv/Δt (as the IMU model takes it) |
//! | `vehicle_air_data` | each new barometer sample (10 Hz of the truth without a model): altitude AMSL = home + z; pressure, temperature and density of that altitude in the ISA |
//! | `sensor_baro` | the same barometer samples as raw pressure (Pa) and temperature (°C) |
//! | `vehicle_magnetometer` | each new magnetometer sample (µT / 100 = gauss, FRD) with the filter; else the ideal body field Rᵀ B at 10 Hz, B the scenario's `[sensors.mag] field_ut` |
//! | `vehicle_angular_acceleration` | 250 Hz (with the body rates: Flight Review's spectra need ≥ 100 Hz): the change of the body rates (FRD) over the last row interval |
//! | `manual_control_setpoint` | 10 Hz and on a change of the RC link: the sticks of the latest controller update in PX4's convention (roll, pitch as ours, yaw = −ours since PX4's is clockwise, throttle 2 t − 1 ∈ [−1, 1]), `valid` = RC link alive, `data_source` RC; also under PX4 ≤ v1.13's names (`x` pitch, `y` roll, `z` throttle t ∈ [0, 1], `r` yaw), which Flight Review's stick plot and 3D view read |
//! | `manual_control_switches` | 5 Hz and on a change: `mode_slot` = 1 + the mode the pilot asks for (the scenario's mode schedule is the pilot's mode switch: manual 1, altitude 2, GPS fixed 3, autonomous 4), `arm_switch` on while armed, kill and the others off |
//! | `position_setpoint_triplet` | 5 Hz and at an item change: in autonomous mode the previous, current and next mission items (lat/lon deg, alt m AMSL; type position, take-off or land); invalid in the other modes |
//! | `failsafe_flags` | 5 Hz and on a change: each mode's requirements as PX4's `mode_req_*` bit masks (bit = nav_state), and which the estimate does not meet now (`local_position_invalid`, …), RC loss, a missing mission |
//! | `estimator_status` | 10 Hz, with the navigation filter: its latest GPS position, velocity, barometer and magnetometer test ratios ν² / (gate² S) (the latest fusion's, not low-pass filtered as EKF2's; NaN before the first), `pos_horiz_accuracy` √(P_xx + P_yy), `pos_vert_accuracy` √P_zz; `control_mode_flags` EKF2's bits tilt and yaw aligned (0, 1), GNSS position (2), 3-D magnetometer (5), in air (7), baro height (9), GNSS velocity (44) while the matching health is valid; `solution_status_flags` attitude (0), horizontal and vertical velocity (1, 2), horizontal position relative and absolute (3, 4), vertical position (5); `filter_fault_flags` 0; `reset_count_pos_ne` the GPS resets; `time_slip` 0 (the filter runs in lock-step); the legacy LPE `health_flags` and `timeout_flags` 0, as EKF2 leaves them; EKF2's pre-v1.14 `vibe` (IMU coning, Δθ and Δv vibration, low-passed 0.99 per IMU sample, from the IMU model's samples or the ideal rates and specific force) and `innovation_check_flags` (bits 0–2 velocity, horizontal and vertical position, 3–5 magnetometer: the latest test ratio over 1), which older Flight Review main pages read |
//! | `estimator_states` | 10 Hz, with the navigation filter: its state in EKF2's (v1.14) 24 slots, converted to NED/FRD — quaternion 0–3, velocity 4–6, position 7–9, gyro bias (rad/s) 10–12, accelerometer bias (m/s²) 13–15, the magnetic-field and wind slots 16–23 NaN (not states of this filter), `n_states` 16 (0 before alignment) — and the diagonal of its error-state covariance in the same slots (the attitude error δθ as the quaternion's vector-part variance δθ²/4, `q_w` NaN); `timestamp_sample` the filter time |
//! | `input_rc` | 2 Hz and on a change of the RC link: a simulated receiver of the sticks ([`rc_channel_values`]: channels 1–4 roll, pitch, throttle, yaw in PX4's default map as 1000–2000 µs, 5 the mode switch), `rssi` and `link_quality` 100 while the link is alive and 0 while lost, `rc_lost` = link lost, `rc_failsafe` false, frame counts of the samples written, `rssi_dbm` NaN (not modelled), `input_source` UNKNOWN |
//! | `rate_ctrl_status` | 50 Hz: the attitude STA integrals vᵢ (rad/s²) as a fraction of the largest torque, vᵢ Iᵢ / τ_maxᵢ, FRD (what PX4's rate-integral terms are) |

use std::io::{self, Write};

use supertwist_control::FlightMode;
use supertwist_sim::LogRow;

use super::sink::{ratio, UlogSink};
use super::topics::{self as t, TopicId};
use super::writer::Data;
use super::{micros, nav_state};
use crate::frames;
use crate::frames::GeoPoint;

/// UTC time of the simulation's t = 0 written in `vehicle_gps_position.time_utc_usec`, µs:
/// 2025-01-01T00:00:00Z, a fixed documented choice (runs stay deterministic; the simulation has
/// no calendar).
pub const SIM_START_UTC_US: u64 = 1_735_689_600_000_000;

/// Nominal number of satellites reported (no constellation is modelled).
pub const NOMINAL_SATELLITES: u8 = 10;

/// PX4 `position_setpoint` types.
pub mod setpoint_type {
    /// SETPOINT_TYPE_POSITION.
    pub const POSITION: u8 = 0;
    /// SETPOINT_TYPE_TAKEOFF.
    pub const TAKEOFF: u8 = 3;
    /// SETPOINT_TYPE_LAND.
    pub const LAND: u8 = 4;
}

/// Values derived from successive rows, and what was last written of the change-driven topics.
#[derive(Clone, Copy, Debug, Default)]
pub struct Derived {
    /// The previous row.
    prev: Option<Previous>,
    /// Ideal specific force over the last row interval, body FLU, m/s².
    accel_flu: [f64; 3],
    /// Angular acceleration over the last row interval, body FRD, rad/s².
    ang_acc_frd: [f64; 3],
    /// Row interval, s.
    dt_s: f64,
    gps_written: Option<u64>,
    baro_written: Option<u64>,
    raw_baro_written: Option<u64>,
    mag_written: Option<u64>,
    rc_written: Option<bool>,
    switches_written: Option<(u8, bool)>,
    switch_changes: u32,
    triplet_written: Option<(u16, bool)>,
    failsafe_written: Option<u8>,
    /// Link state of the last `input_rc` sample (true: alive).
    receiver_written: Option<bool>,
    /// Last time the link was alive, µs.
    receiver_last_signal_us: u64,
    /// `input_rc` samples written, and those written with the link lost.
    receiver_frames: (u16, u16),
    /// EKF2's (pre-v1.14) IMU vibration metrics, `estimator_status.vibe`: low-passed (0.99 per
    /// IMU sample) |Δθ × Δθ_prev| (rad², coning), |Δθ − Δθ_prev| (rad) and |Δv − Δv_prev|
    /// (m/s) over consecutive IMU samples.
    vibe: [f64; 3],
    /// The previous IMU sample's time (s) and, from the second sample on, its Δθ (rad) and Δv
    /// (m/s), body FRD.
    imu_prev: Option<(f64, Option<ImuDeltas>)>,
}

/// PX4 `input_rc.input_source`: RC_INPUT_SOURCE_UNKNOWN (a simulated receiver).
pub const RC_INPUT_SOURCE_UNKNOWN: u8 = 0;

/// Channels of the simulated receiver: sticks on 1–4 in PX4's default map (`RC_MAP_ROLL` 1,
/// `RC_MAP_PITCH` 2, `RC_MAP_THROTTLE` 3, `RC_MAP_YAW` 4) and the mode switch on 5.
pub const RC_CHANNELS: u8 = 5;

/// Pulse widths (µs) of the simulated receiver's channels, PX4's `RC1..5` default range
/// 1000–2000 µs: roll, pitch and yaw (PX4's clockwise yaw) 1500 + 500 s, throttle
/// 1000 + 1000 t, the mode switch at the centre of its slot's sixth of the range (PX4's six
/// flight-mode slots).
pub fn rc_channel_values(sticks: [f64; 4], mode_slot: u8) -> [u16; RC_CHANNELS as usize] {
    let [r, p, y, thr] = sticks;
    let pwm = |v: f64| v.clamp(1000.0, 2000.0).round() as u16;
    let slot = f64::from(mode_slot.clamp(1, 6));
    [
        pwm(1500.0 + 500.0 * r),
        pwm(1500.0 + 500.0 * p),
        pwm(1000.0 + 1000.0 * thr),
        pwm(1500.0 - 500.0 * y),
        pwm(1000.0 + (2.0 * slot - 1.0) * 1000.0 / 12.0),
    ]
}

/// One IMU sample's Δθ (rad) and Δv (m/s), body FRD.
type ImuDeltas = ([f64; 3], [f64; 3]);

/// What [`Derived`] keeps of the previous row.
#[derive(Clone, Copy, Debug)]
struct Previous {
    /// Time, s.
    t: f64,
    /// Velocity, m/s, ENU.
    vel: [f64; 3],
    /// Body rates, rad/s, FRD.
    rates_frd: [f64; 3],
    /// (sin, cos) of the Euler angles.
    sin_cos: [(f64, f64); 3],
}

/// R(Θ)ᵀ v (eq. 1): a world (ENU) vector in the body frame (FLU), from the (sin, cos) pairs of
/// the Euler angles Θ.
fn to_body(sin_cos: [(f64, f64); 3], v: [f64; 3]) -> [f64; 3] {
    let r = supertwist_model::kinematics::rotation_of_sin_cos(sin_cos);
    [0, 1, 2].map(|j| r[(0, j)] * v[0] + r[(1, j)] * v[1] + r[(2, j)] * v[2])
}

/// Pressure (Pa), temperature (°C) and density (kg/m³) of the ISA troposphere at altitude `h`
/// (m AMSL).
pub fn isa(h: f64) -> (f64, f64, f64) {
    let temp_k = 288.15 - 0.0065 * h;
    let p = 101_325.0 * (temp_k / 288.15).powf(5.255_88);
    (p, temp_k - 273.15, p / (287.053 * temp_k))
}

impl Derived {
    /// The body rates of `row` (FRD, rad/s): those [`Derived::observe`] took of it.
    fn rates_frd(&self, row: &LogRow) -> [f64; 3] {
        match self.prev {
            Some(p) if p.t == row.t => p.rates_frd,
            _ => frames::body_rates_frd(row.euler, row.euler_rate),
        }
    }

    /// Takes in the next row (before its topics are written).
    pub fn observe(&mut self, row: &LogRow, gravity: f64) {
        // Each row's angles are taken sin and cos of once: for its body rates here, and for
        // the specific force of the next row (in the body frame of this one).
        let sin_cos = row.euler.map(f64::sin_cos);
        let w = frames::flu_to_frd(frames::body_rates_flu_of_sin_cos(
            sin_cos[0],
            sin_cos[1],
            row.euler_rate,
        ));
        if let Some(p) = self.prev {
            let dt = row.t - p.t;
            if dt > 0.0 {
                let a = [0, 1, 2].map(|k| (row.vel[k] - p.vel[k]) / dt);
                self.accel_flu = to_body(p.sin_cos, [a[0], a[1], a[2] + gravity]);
                self.ang_acc_frd = [0, 1, 2].map(|k| (w[k] - p.rates_frd[k]) / dt);
                self.dt_s = dt;
            }
        } else {
            self.accel_flu = to_body(sin_cos, [0.0, 0.0, gravity]);
        }
        self.prev = Some(Previous {
            t: row.t,
            vel: row.vel,
            rates_frd: w,
            sin_cos,
        });
        self.observe_imu(row, w);
    }

    /// Updates [`Derived::vibe`] at a new IMU sample: the sensor model's when it is on, else the
    /// ideal rates and specific force of this row.
    fn observe_imu(&mut self, row: &LogRow, rates_frd: [f64; 3]) {
        let s = &row.sensors;
        let (t, gyro, accel) = if s.imu_t.is_finite() {
            (
                s.imu_t,
                frames::flu_to_frd(s.gyro),
                frames::flu_to_frd(s.accel),
            )
        } else {
            (row.t, rates_frd, frames::flu_to_frd(self.accel_flu))
        };
        let Some((t0, prev)) = self.imu_prev else {
            self.imu_prev = Some((t, None));
            return;
        };
        let dt = t - t0;
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        let dang = gyro.map(|g| g * dt);
        let dvel = accel.map(|a| a * dt);
        if let Some((dang0, dvel0)) = prev {
            let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let cross = [
                dang[1] * dang0[2] - dang[2] * dang0[1],
                dang[2] * dang0[0] - dang[0] * dang0[2],
                dang[0] * dang0[1] - dang[1] * dang0[0],
            ];
            let metric = [
                norm(cross),
                norm([0, 1, 2].map(|k| dang[k] - dang0[k])),
                norm([0, 1, 2].map(|k| dvel[k] - dvel0[k])),
            ];
            for (v, m) in self.vibe.iter_mut().zip(metric) {
                *v = 0.99 * *v + 0.01 * m;
            }
        }
        self.imu_prev = Some((t, Some((dang, dvel))));
    }
}

/// EKF2's (pre-v1.14) `estimator_status.innovation_check_flags`: a bit per measurement whose
/// latest test ratio failed its gate (> 1): velocity (0), horizontal position (1), vertical
/// position (2), magnetometer X, Y, Z (3–5, the filter's one heading test for all three).
fn innovation_check_flags(n: &supertwist_sim::log::NavStatus) -> u16 {
    let failed = |r: f64| u16::from(r > 1.0);
    failed(n.velocity_test_ratio)
        | (failed(n.position_test_ratio) << 1)
        | (failed(n.height_test_ratio) << 2)
        | (failed(n.heading_test_ratio) * 0b111) << 3
}

/// `mode_slot` of a mode: 1 + its number (manual 1 … autonomous 4).
fn mode_slot(mode: FlightMode) -> u8 {
    1 + nav_state(mode)
}

/// PX4 `manual_control_switches` positions.
const SWITCH_ON: u8 = 1;
const SWITCH_OFF: u8 = 3;

/// `mode_req_*` masks: bit n = nav_state n (MANUAL 0, ALTCTL 1, POSCTL 2, AUTO_MISSION 3).
const REQ_ALL: u32 = 0b1111;
const REQ_ALT: u32 = 0b1110;
const REQ_POS: u32 = 0b1100;
const REQ_MISSION: u32 = 0b1000;
const REQ_MANUAL: u32 = 0b0111;

/// Appends one `position_setpoint` (valid, type, position; the rest not set).
fn position_setpoint<W: Write>(
    d: Data<'_, W>,
    ts: u64,
    valid: bool,
    ty: u8,
    g: GeoPoint,
) -> Data<'_, W> {
    d.u64(ts)
        .bytes(&[u8::from(valid), ty])
        .f32s(&[f64::NAN; 3])
        .f64(g.lat_deg)
        .f64(g.lon_deg)
        .f32(g.alt_m)
        .f32(f64::NAN)
        .bytes(&[0])
        .f32(0.0)
        .f32(f64::NAN)
        .f32(-1.0)
}

impl<W: Write> UlogSink<W> {
    fn failsafe_bits(&self, row: &LogRow) -> u8 {
        let (pos, alt) = if self.cfg.estimate_differs {
            (row.est.position_valid, row.est.altitude_valid)
        } else {
            (true, true)
        };
        u8::from(!pos) | u8::from(!alt) << 1 | u8::from(!row.rc_valid) << 2
    }

    /// For a sensor topic whose model is on: whether the row holds a sample not yet written
    /// (`Some`); `None` for other topics (written at their interval).
    pub(super) fn new_sample(&self, id: TopicId, row: &LogRow) -> Option<bool> {
        let s = &row.sensors;
        let (t, written) = match id {
            t::GPS_POSITION => (s.gps_t, self.derived.gps_written),
            t::AIR_DATA => (s.baro_t, self.derived.baro_written),
            t::SENSOR_BARO => (s.baro_t, self.derived.raw_baro_written),
            t::MAGNETOMETER => (s.mag_t, self.derived.mag_written),
            _ => return None,
        };
        t.is_finite().then(|| written != Some(micros(t)))
    }

    /// Whether a change-driven topic changed since it was last written.
    pub(super) fn changed(&self, id: TopicId, row: &LogRow) -> bool {
        let d = &self.derived;
        match id {
            t::MANUAL_CONTROL => d.rc_written != Some(row.rc_valid),
            t::MANUAL_SWITCHES => {
                d.switches_written != Some((mode_slot(row.intended_mode), row.armed))
            }
            t::SETPOINT_TRIPLET => {
                d.triplet_written != Some((row.mission_index, row.mode == FlightMode::Autonomous))
            }
            t::FAILSAFE_FLAGS => d.failsafe_written != Some(self.failsafe_bits(row)),
            t::INPUT_RC => d.receiver_written != Some(row.rc_valid),
            _ => false,
        }
    }

    /// Writes the topics of this module.
    pub(super) fn write_more(&mut self, id: TopicId, row: &LogRow, t_us: u64) -> io::Result<()> {
        let tsec = row.t;
        let ts = t_us;
        let s = row.sensors;
        match id {
            t::GPS_POSITION => {
                let model = s.gps_t.is_finite();
                let (sample_t, xy, vel, valid) = if model {
                    (s.gps_t, s.gps_pos, s.gps_vel, s.gps_valid)
                } else {
                    (row.t, [row.pos[0], row.pos[1]], row.vel, true)
                };
                self.derived.gps_written = Some(micros(sample_t));
                let g = self.local.to_geodetic([xy[0], xy[1], row.pos[2]]);
                let v = frames::enu_to_ned(vel);
                let [eph, epv] = self.cfg.gps_accuracy_m;
                let deg7 = |d: f64| (d * 1e7).round() as i32;
                let mm = (g.alt_m * 1e3).round() as i32;
                self.writer
                    .data(id, tsec)
                    .u64(micros(sample_t))
                    .u32(0)
                    .i32(deg7(g.lat_deg))
                    .i32(deg7(g.lon_deg))
                    .i32(mm)
                    .i32(mm)
                    .f32(0.0)
                    .f32(0.0)
                    .bytes(&[if valid { 3 } else { 0 }])
                    .f32(eph)
                    .f32(epv)
                    .f32s(&[f64::NAN, f64::NAN])
                    .i32(0)
                    .u16(0)
                    .bytes(&[0])
                    .i32(0)
                    .f32(v[0].hypot(v[1]))
                    .f32s(&v)
                    .f32(v[1].atan2(v[0]))
                    .bytes(&[u8::from(valid)])
                    .i32(0)
                    .u64(SIM_START_UTC_US + micros(sample_t))
                    .bytes(&[NOMINAL_SATELLITES])
                    .f32s(&[f64::NAN, f64::NAN])
                    .end()
            }
            t::SENSOR_COMBINED => {
                let (gyro, accel) = if s.imu_t.is_finite() {
                    (frames::flu_to_frd(s.gyro), frames::flu_to_frd(s.accel))
                } else {
                    (
                        self.derived.rates_frd(row),
                        frames::flu_to_frd(self.derived.accel_flu),
                    )
                };
                let dt_us = micros(self.derived.dt_s).min(u64::from(u32::MAX)) as u32;
                self.writer
                    .data(id, tsec)
                    .f32s(&gyro)
                    .u32(dt_us)
                    .i32(0)
                    .f32s(&accel)
                    .u32(dt_us)
                    .bytes(&[0, 0, 1, 1])
                    .end()
            }
            t::AIR_DATA => {
                let (sample_t, z) = if s.baro_t.is_finite() {
                    (s.baro_t, s.baro_z)
                } else {
                    (row.t, row.pos[2])
                };
                self.derived.baro_written = Some(micros(sample_t));
                let h = self.home.alt_m + z;
                let (p, temp, rho) = isa(h);
                self.writer
                    .data(id, tsec)
                    .u64(micros(sample_t))
                    .u32(0)
                    .f32s(&[h, temp, p, rho])
                    .bytes(&[1])
                    .end()
            }
            t::SENSOR_BARO => {
                let (sample_t, z) = if s.baro_t.is_finite() {
                    (s.baro_t, s.baro_z)
                } else {
                    (row.t, row.pos[2])
                };
                self.derived.raw_baro_written = Some(micros(sample_t));
                let (p, temp, _) = isa(self.home.alt_m + z);
                self.writer
                    .data(id, tsec)
                    .u64(micros(sample_t))
                    .u32(0)
                    .f32s(&[p, temp])
                    .u32(0)
                    .end()
            }
            t::MAGNETOMETER => {
                let (sample_t, flu) = if s.mag_t.is_finite() {
                    (s.mag_t, s.mag)
                } else {
                    (
                        row.t,
                        to_body(row.euler.map(f64::sin_cos), self.cfg.mag_field_ut),
                    )
                };
                self.derived.mag_written = Some(micros(sample_t));
                let ga = frames::flu_to_frd(flu).map(|b| b / 100.0);
                self.writer
                    .data(id, tsec)
                    .u64(micros(sample_t))
                    .u32(0)
                    .f32s(&ga)
                    .bytes(&[1])
                    .end()
            }
            t::ESTIMATOR_STATUS => {
                let n = s.nav;
                let [aligned, pos, hgt, hdg] = n.health;
                let bit = |on: bool, b: u32| u64::from(on) << b;
                let mode = bit(aligned, 0)
                    | bit(aligned && hdg, 1)
                    | bit(pos, 2)
                    | bit(hdg, 5)
                    | bit(!row.on_ground, 7)
                    | bit(hgt, 9)
                    | bit(pos, 44);
                let solution = bit(aligned, 0)
                    | bit(pos, 1)
                    | bit(hgt, 2)
                    | bit(pos, 3)
                    | bit(pos, 4)
                    | bit(hgt, 5);
                self.writer
                    .data(id, tsec)
                    .u64(ts)
                    .u64(mode)
                    .u32(0)
                    .f32s(&[
                        n.horizontal_accuracy_m,
                        n.vertical_accuracy_m,
                        n.heading_test_ratio,
                        n.velocity_test_ratio,
                        n.position_test_ratio,
                        n.height_test_ratio,
                    ])
                    .u16(solution as u16)
                    .bytes(&[(n.gps_resets % 256) as u8])
                    // The filter runs in lock-step with the simulation: no time slip.
                    .f32(0.0)
                    // The legacy LPE health and timeout flags, which EKF2 leaves 0.
                    .bytes(&[0, 0])
                    .f32s(&self.derived.vibe)
                    .u16(innovation_check_flags(&n))
                    .end()
            }
            t::ESTIMATOR_STATES => {
                let n = s.nav;
                let x = &n.state;
                let var = &n.variances;
                // EKF2's (v1.14) 24 slots: q (FRD to NED) 0–3, velocity NED 4–6, position NED
                // 7–9, gyro bias FRD 10–12, accelerometer bias FRD 13–15; the Earth and body
                // magnetic fields 16–21 and the wind 22–23 are not states of this filter (NaN).
                let mut states = [f64::NAN; 24];
                let q = frames::quat_ned_from_euler_enu(x.euler);
                let blocks = [
                    q.to_vec(),
                    frames::enu_to_ned(x.vel).to_vec(),
                    frames::enu_to_ned(x.pos).to_vec(),
                    frames::flu_to_frd(x.gyro_bias).to_vec(),
                    frames::flu_to_frd(x.accel_bias).to_vec(),
                ];
                for (slot, v) in states.iter_mut().zip(blocks.iter().flatten()) {
                    *slot = *v;
                }
                // Variances in the same slots: ENU → NED swaps x and y (FLU → FRD keeps the
                // variances); the attitude error δθ (rad², world) as the variance of the
                // quaternion's vector part, δθ²/4 (q ≈ [1, δθ/2]); q_w has none (NaN).
                let swap = |k: usize| [var[k + 1], var[k], var[k + 2]];
                let mut cov = [f64::NAN; 24];
                let att = swap(6).map(|v| v / 4.0);
                let cov_blocks = [
                    (1, att),
                    (4, swap(3)),
                    (7, swap(0)),
                    (10, [var[9], var[10], var[11]]),
                    (13, [var[12], var[13], var[14]]),
                ];
                for (at, v) in cov_blocks {
                    cov[at..at + 3].copy_from_slice(&v);
                }
                let n_states = if n.t.is_finite() { 16 } else { 0 };
                self.writer
                    .data(id, tsec)
                    .u64(micros(n.t))
                    .f32s(&states)
                    .bytes(&[n_states])
                    .f32s(&cov)
                    .end()
            }
            t::INPUT_RC => {
                let alive = row.rc_valid;
                let d = &mut self.derived;
                d.receiver_written = Some(alive);
                if alive {
                    d.receiver_last_signal_us = ts;
                }
                d.receiver_frames.0 = d.receiver_frames.0.wrapping_add(1);
                if !alive {
                    d.receiver_frames.1 = d.receiver_frames.1.wrapping_add(1);
                }
                let values = rc_channel_values(row.sticks, mode_slot(row.intended_mode));
                let mut w = self
                    .writer
                    .data(id, tsec)
                    .u64(d.receiver_last_signal_us)
                    .bytes(&[RC_CHANNELS])
                    .i32(if alive { 100 } else { 0 })
                    .bytes(&[0, u8::from(!alive)])
                    .u16(d.receiver_frames.1)
                    .u16(d.receiver_frames.0)
                    .u16(0)
                    .bytes(&[RC_INPUT_SOURCE_UNKNOWN]);
                for k in 0..18 {
                    w = w.u16(values.get(k).copied().unwrap_or(0));
                }
                w.bytes(&[if alive { 100 } else { 0 }]).f32(f64::NAN).end()
            }
            t::ANGULAR_ACCELERATION => {
                let a = self.derived.ang_acc_frd;
                self.writer.data(id, tsec).u64(ts).f32s(&a).end()
            }
            t::MANUAL_CONTROL => {
                self.derived.rc_written = Some(row.rc_valid);
                let [r, p, y, thr] = row.sticks;
                let moving = [r, p, y].iter().any(|v| v.abs() > 0.05);
                self.writer
                    .data(id, tsec)
                    .u64(ts)
                    .bytes(&[u8::from(row.rc_valid), 1])
                    .f32s(&[r, p, -y, 2.0 * thr - 1.0, 0.0])
                    .f32s(&[0.0; 6])
                    .bytes(&[u8::from(moving)])
                    .f32s(&[p, r, thr, -y])
                    .end()
            }
            t::MANUAL_SWITCHES => {
                let key = (mode_slot(row.intended_mode), row.armed);
                if self.derived.switches_written.is_some_and(|k| k != key) {
                    self.derived.switch_changes += 1;
                }
                self.derived.switches_written = Some(key);
                let arm = if row.armed { SWITCH_ON } else { SWITCH_OFF };
                self.writer
                    .data(id, tsec)
                    .u64(ts)
                    .bytes(&[key.0, arm, SWITCH_OFF, SWITCH_OFF, SWITCH_OFF, SWITCH_OFF])
                    .bytes(&[0, 0, 0, 0])
                    .u32(self.derived.switch_changes)
                    .end()
            }
            t::SETPOINT_TRIPLET => {
                let auto = row.mode == FlightMode::Autonomous;
                self.derived.triplet_written = Some((row.mission_index, auto));
                let i = usize::from(row.mission_index);
                let sp = [i.checked_sub(1), Some(i), Some(i + 1)].map(|index| {
                    match index.and_then(|k| self.cfg.mission.get(k)).filter(|_| auto) {
                        Some((target, ty)) => (true, *ty, self.local.to_geodetic(*target)),
                        None => (false, setpoint_type::POSITION, self.home),
                    }
                });
                let mut d = self.writer.data(id, tsec);
                for (valid, ty, g) in sp {
                    d = position_setpoint(d, ts, valid, ty, g);
                }
                d.end()
            }
            t::FAILSAFE_FLAGS => {
                let bits = self.failsafe_bits(row);
                self.derived.failsafe_written = Some(bits);
                let (pos_lost, alt_lost, rc_lost) = (bits & 1, bits >> 1 & 1, bits >> 2 & 1);
                let no_mission = u8::from(self.cfg.mission.is_empty());
                self.writer
                    .data(id, tsec)
                    .u32(REQ_ALL)
                    .u32(REQ_ALL)
                    .u32(REQ_ALT)
                    .u32(REQ_POS)
                    .u32(REQ_MISSION)
                    .u32(REQ_MISSION)
                    .u32(REQ_MANUAL)
                    .bytes(&[
                        0, 0, alt_lost, pos_lost, pos_lost, pos_lost, no_mission, rc_lost, 0, 0,
                    ])
                    .end()
            }
            t::RATE_CTRL_STATUS => {
                let v = &row.sta_integral;
                let (i, m) = (self.scale.inertia, self.scale.torque_nm);
                let flu = [0, 1, 2].map(|k| ratio(v[3 + k] * i[k], m[k]));
                let frd = frames::flu_to_frd(flu);
                self.writer.data(id, tsec).f32s(&frd).f32(0.0).end()
            }
            _ => Ok(()),
        }
    }
}
