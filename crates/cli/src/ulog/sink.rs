//! [`UlogSink`]: the engine's [`LogRow`]s as PX4 topics, so that `supertwist run` streams
//! `log.ulg` beside `log.csv`.
//!
//! The vehicle topics carry the controller's estimate where it can differ from the truth
//! ([`UlogConfig::estimate_differs`]: a navigation filter or a sensor model), and the
//! `*_groundtruth` topics then carry the truth, as PX4 SITL logs them; otherwise they carry the
//! truth (which is then the estimate) and no groundtruth topic is subscribed.
//!
//! | topic | from the row |
//! |---|---|
//! | `vehicle_local_position` | position and velocity (NED about home), heading; valid flags = the estimate's position fix (xy) and altitude (z); `ref_lat/lon/alt` = home, `ref_timestamp` 0 (set before the flight) |
//! | `vehicle_local_position_groundtruth`, `vehicle_attitude_groundtruth`, `vehicle_angular_velocity_groundtruth` | the true state, same fields and rates as their estimated twins |
//! | `vehicle_global_position` | position as latitude/longitude (deg) and altitude (m AMSL) |
//! | `vehicle_local_position_setpoint` | position reference and heading reference; `vx..vz`, `acceleration` NaN (PX4's "not set": the row has no velocity or acceleration reference) |
//! | `vehicle_attitude` | attitude quaternion (NED/FRD) |
//! | `vehicle_attitude_setpoint` | attitude reference (Euler and `q_d`), `thrust_body` = (0, 0, −U1 / 4F_max); `yaw_sp_move_rate` NaN (not in the row) |
//! | `vehicle_angular_velocity` | body rates, FRD, rad/s |
//! | `vehicle_rates_setpoint` | the rates the attitude STA drives the vehicle to: with z = Θ_r − Θ, σ = ż + k z = (Θ̇_r + k z) − Θ̇ (eqs. 10, 12, 14) vanishes at the Euler rates Θ̇ + σ_{φ,θ,ψ} (the row's `rate_sp`, from the estimate of the controller's latest update), written as FRD body rates; `thrust_body` as above |
//! | `vehicle_torque_setpoint` | U2..U4 in FRD, normalised by the largest torque about each axis: d (F_max − F_min) for roll and pitch, 2κ (F_max − F_min) for yaw |
//! | `vehicle_thrust_setpoint` | (0, 0, −U1 / 4F_max) |
//! | `actuator_motors` | the controller's rotor-speed commands (the row's `w_cmd`) as (ω − ω_min)/(ω_max − ω_min) ∈ [0, 1]; NaN when disarmed, as PX4 |
//! | `actuator_outputs` | the same commands as PWM, 1000..2000 µs; 900 µs disarmed (PX4's `PWM_MAIN_*` defaults) |
//! | `esc_status` | actual rotor speeds as rpm, four ESCs online, armed flags |
//! | `vehicle_status` | mode (`nav_state`), the user's intended mode, arming, failsafe; `rc_signal_lost` (PX4 ≤ v1.13's RC-loss flag, which Flight Review still reads) = RC link lost |
//! | `vehicle_land_detected` | `landed` = `ground_contact` = the plant's ground contact |
//!
//! The sensor, pilot, mission and controller-status topics are in [`super::more`].
//!
//! F_max, F_min, d, κ = c/b, ω_min, ω_max are the controller's nominal parameters (what PX4 would
//! call its actuator effectiveness).
//!
//! `vehicle_status.failsafe` and `nav_state_user_intention` come from the run's mode switches
//! ([`LogSink::event`]): a switch for "RC lost", "requires a position fix" or "requires an
//! altitude estimate" is a failsafe and keeps the intention; any other switch clears the
//! failsafe and makes its target the intention.
//!
//! The run's records are also written as logged strings at their time: refusals and failsafes at
//! [`LogLevel::Warning`], the rest at [`LogLevel::Notice`].
//!
//! Each topic is written when its interval (see [`super::topics`]) has elapsed, `vehicle_status`,
//! `vehicle_land_detected` and the change-driven topics of [`super::more`] also when they
//! change, a sensor whose model is on at each new sample, and every topic at the last row (in
//! [`UlogSink::finish`]), so the log ends where the run ended. The sink should get every
//! plant step (`supertwist run` feeds it every step, whatever the rate of `log.csv`): the
//! ideal IMU and the angular acceleration are differences of successive rows. Nothing is
//! allocated per row.

use std::io::{self, Write};

use supertwist_control::mixer::Mixer;
use supertwist_control::ModeReason;
use supertwist_control::{FlightMode, NominalParams};
use supertwist_sim::{EstimateRow, LogRow, LogSink};

use super::more::Derived;
use super::topics::{self as t, LogRates, TopicId, ESC_SLOTS, TOPICS};
use super::writer::{ParamValue, UlogWriter};
use super::{micros, nav_state, px4, LogLevel, UlogInfo, MAV_TYPE, SYS_AUTOSTART};
use crate::frames::{self, GeoPoint, LocalFrame};

const N: usize = TOPICS.len();

/// What the sink needs to know of the run beyond its rows (see [`UlogSink::with_config`]).
#[derive(Clone, Debug)]
pub struct UlogConfig {
    /// Home, the origin of the local frame.
    pub home: GeoPoint,
    /// The controller's nominal parameters (its mixer, the normalisation of thrust, torque,
    /// motor commands and STA integrals).
    pub vehicle: NominalParams,
    /// Gravity of the plant, m/s² (the ideal accelerometer's specific force).
    pub gravity_mps2: f64,
    /// Earth magnetic field, µT, ENU (the ideal magnetometer).
    pub mag_field_ut: [f64; 3],
    /// Horizontal and vertical position accuracy of the GPS model (1σ), m: its `eph`, `epv`.
    pub gps_accuracy_m: [f64; 2],
    /// The controller's estimate can differ from the truth (`[estimator] kind = "ekf"` or a
    /// sensor model on): the vehicle topics then carry the estimate and the `*_groundtruth`
    /// topics the truth, as in PX4 SITL.
    pub estimate_differs: bool,
    /// The navigation filter runs (`[estimator] kind = "ekf"`): `estimator_status` is written.
    pub estimator: bool,
    /// The mission items as (target, ENU m about home; PX4 `position_setpoint` type).
    pub mission: Vec<([f64; 3], u8)>,
    /// Logging rates.
    pub rates: LogRates,
}

impl UlogConfig {
    /// Home `home` and nominal parameters `vehicle`; perfect sensors (the estimate is the
    /// truth), standard gravity 9.81 m/s², a field of 20 µT north and 45 µT down, no mission,
    /// PX4's default rates.
    pub fn new(home: GeoPoint, vehicle: &NominalParams) -> Self {
        Self {
            home,
            vehicle: *vehicle,
            gravity_mps2: 9.81,
            mag_field_ut: [0.0, 20.0, -45.0],
            gps_accuracy_m: [0.0, 0.0],
            estimate_differs: false,
            estimator: false,
            mission: Vec::new(),
            rates: LogRates::default(),
        }
    }
}

/// Normalisation constants from the controller's nominal parameters.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scale {
    /// 4 F_max, N.
    pub(super) thrust_n: f64,
    /// Largest roll, pitch, yaw torque, N m.
    pub(super) torque_nm: [f64; 3],
    /// ω_min, ω_max, rad/s.
    pub(super) omega: [f64; 2],
    /// I_x, I_y, I_z, kg m².
    pub(super) inertia: [f64; 3],
}

impl Scale {
    fn of(p: &NominalParams) -> Self {
        let (w_min, w_max) = (p.omega_min.max(0.0), p.omega_max.max(p.omega_min));
        let f_min = p.thrust_coeff * w_min * w_min;
        let f_max = p.thrust_coeff * w_max * w_max;
        let kappa = p.torque_coeff / p.thrust_coeff;
        let span = f_max - f_min;
        Self {
            thrust_n: 4.0 * f_max,
            torque_nm: [p.arm_length * span, p.arm_length * span, 2.0 * kappa * span],
            omega: [w_min, w_max],
            inertia: [p.ixx, p.iyy, p.izz],
        }
    }
}

pub(super) fn ratio(x: f64, full: f64) -> f64 {
    if full > 0.0 {
        x / full
    } else {
        f64::NAN
    }
}

/// Vehicle state derived from the run's mode switches and rows (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
struct Status {
    failsafe: bool,
    intention: Option<FlightMode>,
    mode: Option<FlightMode>,
    nav_since_us: u64,
    written: Option<(u8, u8, bool, u8, bool)>,
    landed_written: Option<bool>,
}

/// Parses a switch record `mode <from> -> <to> (<reason>)` into (from, to, reason).
fn parse_switch(text: &str) -> Option<(FlightMode, FlightMode, &str)> {
    let (from, rest) = text.strip_prefix("mode ")?.split_once(" -> ")?;
    let (to, reason) = rest.split_once(" (")?;
    Some((
        FlightMode::from_name(from)?,
        FlightMode::from_name(to)?,
        reason.strip_suffix(')')?,
    ))
}

/// The sink (see the module documentation).
pub struct UlogSink<W: Write> {
    pub(super) writer: UlogWriter<W>,
    pub(super) local: LocalFrame,
    pub(super) home: GeoPoint,
    mixer: Mixer,
    pub(super) scale: Scale,
    rates: LogRates,
    next_us: [u64; N],
    last_us: [Option<u64>; N],
    last_row: Option<LogRow>,
    status: Status,
    esc_counter: u16,
    pub(super) cfg: UlogConfig,
    pub(super) derived: Derived,
    battery: BatteryLog,
}

impl<W: Write> UlogSink<W> {
    /// A sink writing to `w`: parameters [`MAV_TYPE`], [`SYS_AUTOSTART`] then `params` (e.g.
    /// [`crate::link::params::values`] of the controller configuration), the local frame's
    /// `home`, and the controller's nominal parameters `vehicle` (its mixer and the
    /// normalisation of thrust, torque and motor commands). Logs at PX4's default rates; see
    /// [`Self::with_rates`].
    pub fn new(
        w: W,
        params: &[(&str, f32)],
        home: GeoPoint,
        vehicle: &NominalParams,
    ) -> io::Result<Self> {
        Self::with_config(w, params, UlogConfig::new(home, vehicle))
    }

    /// A sink writing to `w` with parameters [`MAV_TYPE`], [`SYS_AUTOSTART`] then `params`,
    /// for the run described by `cfg`.
    pub fn with_config(w: W, params: &[(&str, f32)], cfg: UlogConfig) -> io::Result<Self> {
        let local = LocalFrame::new(cfg.home)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        let mut all = Vec::with_capacity(params.len() + 2);
        all.push(("MAV_TYPE", ParamValue::Int(MAV_TYPE)));
        all.push(("SYS_AUTOSTART", ParamValue::Int(SYS_AUTOSTART)));
        all.extend(params.iter().map(|(n, v)| (*n, ParamValue::Float(*v))));
        let mut subscribed = [true; N];
        for id in [
            t::LOCAL_POSITION_GROUNDTRUTH,
            t::ATTITUDE_GROUNDTRUTH,
            t::ANGULAR_VELOCITY_GROUNDTRUTH,
        ] {
            subscribed[id as usize] = cfg.estimate_differs;
        }
        subscribed[t::ESTIMATOR_STATUS as usize] = cfg.estimator;
        subscribed[t::ESTIMATOR_STATES as usize] = cfg.estimator;
        Ok(Self {
            writer: UlogWriter::with_subscriptions(w, &all, &UlogInfo::default(), &subscribed)?,
            local,
            home: cfg.home,
            mixer: Mixer::new(&cfg.vehicle),
            scale: Scale::of(&cfg.vehicle),
            rates: cfg.rates,
            next_us: [0; N],
            last_us: [None; N],
            last_row: None,
            status: Status::default(),
            esc_counter: 0,
            derived: Derived::default(),
            cfg,
            battery: BatteryLog::default(),
        })
    }

    /// The same sink with the battery's cell count and warning thresholds (`battery_status`).
    pub fn with_battery(mut self, battery: BatteryLog) -> Self {
        self.battery = battery;
        self
    }

    /// The same sink logging at `rates` ([`LogRates::Full`]: every topic at every row).
    pub fn with_rates(mut self, rates: LogRates) -> Self {
        self.rates = rates;
        self
    }

    /// The writer, for logged strings (refusals, events) and parameter changes.
    pub fn writer(&mut self) -> &mut UlogWriter<W> {
        &mut self.writer
    }

    /// Writes every topic not yet written at the last row's instant, then flushes and returns
    /// the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(row) = self.last_row {
            let t_us = micros(row.t);
            for id in 0..N as TopicId {
                if self.subscribed(id) && self.last_us[id as usize] != Some(t_us) {
                    self.write_topic(id, &row, t_us)?;
                }
            }
        }
        self.writer.into_inner()
    }

    /// Whether topic `id` is due at `t_us` (and books its next time if so).
    fn due(&mut self, id: TopicId, t_us: u64, changed: bool) -> bool {
        let i = id as usize;
        if self.last_us[i] == Some(t_us) {
            return false;
        }
        let iv = match self.rates {
            LogRates::Full => 0,
            LogRates::Px4Default => TOPICS[i].interval_us,
        };
        if iv == 0 || t_us >= self.next_us[i] {
            let next = self.next_us[i] + iv;
            self.next_us[i] = if next > t_us {
                next
            } else {
                t_us - t_us % iv.max(1) + iv
            };
            true
        } else {
            changed
        }
    }

    /// What a `vehicle_status` sample holds: nav_state, the user's intention, failsafe, the
    /// arming state, and the RC link lost.
    fn status_key(&self, row: &LogRow) -> (u8, u8, bool, u8, bool) {
        let intention = self.status.intention.unwrap_or(row.mode);
        let arming = if row.armed {
            px4::ARMING_ARMED
        } else {
            px4::ARMING_DISARMED
        };
        (
            nav_state(row.mode),
            nav_state(intention),
            self.status.failsafe,
            arming,
            !row.rc_valid,
        )
    }

    fn thrust_fraction(&self, row: &LogRow) -> f64 {
        ratio(row.u[0], self.scale.thrust_n)
    }

    /// Motor commands in [0, 1] (NaN when disarmed): the controller's rotor-speed commands
    /// when the row has them, else its mixer on the row's U1..U4.
    fn motor_controls(&self, row: &LogRow) -> [f64; 4] {
        if !row.armed {
            return [f64::NAN; 4];
        }
        let [w_min, w_max] = self.scale.omega;
        let w = if row.w_cmd.iter().all(|w| w.is_finite()) && row.w_cmd != [0.0; 4] {
            row.w_cmd
        } else {
            self.mixer.mix(row.u).rotor_speed
        };
        w.map(|w| ratio(w - w_min, w_max - w_min).clamp(0.0, 1.0))
    }

    /// Whether topic `id` has a subscription in this log.
    pub(super) fn subscribed(&self, id: TopicId) -> bool {
        if id == t::ESTIMATOR_STATUS || id == t::ESTIMATOR_STATES {
            return self.cfg.estimator;
        }
        self.cfg.estimate_differs
            || !matches!(
                id,
                t::LOCAL_POSITION_GROUNDTRUTH
                    | t::ATTITUDE_GROUNDTRUTH
                    | t::ANGULAR_VELOCITY_GROUNDTRUTH
            )
    }

    /// The state the vehicle topics carry: the estimate when it can differ from the truth,
    /// else the truth (always valid).
    fn vehicle_state(&self, row: &LogRow) -> EstimateRow {
        if self.cfg.estimate_differs {
            row.est
        } else {
            EstimateRow {
                pos: row.pos,
                vel: row.vel,
                euler: row.euler,
                euler_rate: row.euler_rate,
                position_valid: true,
                altitude_valid: true,
            }
        }
    }

    fn write_local_position(
        &mut self,
        id: TopicId,
        tsec: f64,
        state: ([f64; 3], [f64; 3], f64, bool, bool),
    ) -> io::Result<()> {
        let (pos, vel, yaw, xy_valid, z_valid) = state;
        let p = frames::enu_to_ned(pos);
        let v = frames::enu_to_ned(vel);
        let h = self.home;
        let (xy, z) = (u8::from(xy_valid), u8::from(z_valid));
        self.writer
            .data(id, tsec)
            .f32s(&p)
            .f32s(&v)
            .f32(frames::yaw_enu_to_ned(yaw))
            .f64(h.lat_deg)
            .f64(h.lon_deg)
            .f32(h.alt_m)
            .u64(0)
            .bytes(&[xy, z, xy, z, xy, z])
            .end()
    }

    fn write_topic(&mut self, id: TopicId, row: &LogRow, t_us: u64) -> io::Result<()> {
        self.last_us[id as usize] = Some(t_us);
        let ts = t_us;
        let tsec = row.t;
        let nan3 = [f64::NAN; 3];
        let EstimateRow {
            pos: est_pos,
            vel: est_vel,
            euler: est_euler,
            euler_rate: est_rate,
            position_valid: pos_valid,
            altitude_valid: alt_valid,
        } = self.vehicle_state(row);
        match id {
            t::LOCAL_POSITION => self.write_local_position(
                id,
                tsec,
                (est_pos, est_vel, est_euler[2], pos_valid, alt_valid),
            ),
            t::LOCAL_POSITION_GROUNDTRUTH => {
                self.write_local_position(id, tsec, (row.pos, row.vel, row.euler[2], true, true))
            }
            t::LOCAL_POSITION_SETPOINT => {
                let p = frames::enu_to_ned(row.pos_ref);
                self.writer
                    .data(id, tsec)
                    .f32s(&p)
                    .f32(frames::yaw_enu_to_ned(row.euler_ref[2]))
                    .f32s(&nan3)
                    .f32s(&nan3)
                    .end()
            }
            t::GLOBAL_POSITION => {
                let g = self.local.to_geodetic(est_pos);
                self.writer
                    .data(id, tsec)
                    .u64(ts)
                    .f64(g.lat_deg)
                    .f64(g.lon_deg)
                    .f32(g.alt_m)
                    .end()
            }
            t::ATTITUDE => {
                let q = frames::quat_ned_from_euler_enu(est_euler);
                self.writer.data(id, tsec).u64(ts).f32s(&q).end()
            }
            t::ATTITUDE_GROUNDTRUTH => {
                let q = frames::quat_ned_from_euler_enu(row.euler);
                self.writer.data(id, tsec).u64(ts).f32s(&q).end()
            }
            t::ATTITUDE_SETPOINT => {
                let e = frames::euler_enu_to_ned(row.euler_ref);
                let q = frames::quat_ned_from_euler_enu(row.euler_ref);
                let thrust = self.thrust_fraction(row);
                self.writer
                    .data(id, tsec)
                    .f32s(&e)
                    .f32(f64::NAN)
                    .f32s(&q)
                    .f32s(&[0.0, 0.0, -thrust])
                    .end()
            }
            t::ANGULAR_VELOCITY => {
                let w = frames::body_rates_frd(est_euler, est_rate);
                self.writer.data(id, tsec).u64(ts).f32s(&w).end()
            }
            t::ANGULAR_VELOCITY_GROUNDTRUTH => {
                let w = frames::body_rates_frd(row.euler, row.euler_rate);
                self.writer.data(id, tsec).u64(ts).f32s(&w).end()
            }
            t::RATES_SETPOINT => {
                let sp = frames::body_rates_frd(est_euler, row.rate_sp);
                let thrust = self.thrust_fraction(row);
                self.writer
                    .data(id, tsec)
                    .f32s(&sp)
                    .f32s(&[0.0, 0.0, -thrust])
                    .end()
            }
            t::TORQUE_SETPOINT => {
                let m = self.scale.torque_nm;
                let flu = [
                    ratio(row.u[1], m[0]),
                    ratio(row.u[2], m[1]),
                    ratio(row.u[3], m[2]),
                ];
                let frd = frames::flu_to_frd(flu);
                self.writer.data(id, tsec).u64(ts).f32s(&frd).end()
            }
            t::THRUST_SETPOINT => {
                let thrust = self.thrust_fraction(row);
                self.writer
                    .data(id, tsec)
                    .u64(ts)
                    .f32s(&[0.0, 0.0, -thrust])
                    .end()
            }
            t::ACTUATOR_MOTORS => {
                let c = self.motor_controls(row);
                let mut d = self.writer.data(id, tsec).u64(ts).u16(0).f32s(&c);
                for _ in c.len()..t::MOTOR_SLOTS {
                    d = d.f32(f64::NAN);
                }
                d.end()
            }
            t::ACTUATOR_OUTPUTS => {
                let c = self.motor_controls(row);
                let pwm = c.map(|c| {
                    if c.is_nan() {
                        px4::PWM_DISARMED_US
                    } else {
                        px4::PWM_MIN_US + c * (px4::PWM_MAX_US - px4::PWM_MIN_US)
                    }
                });
                let mut d = self.writer.data(id, tsec).u32(pwm.len() as u32).f32s(&pwm);
                for _ in pwm.len()..t::ACTUATOR_SLOTS {
                    d = d.f32(0.0);
                }
                d.end()
            }
            t::ESC_STATUS => {
                self.esc_counter = self.esc_counter.wrapping_add(1);
                let armed = if row.armed { 0x0f } else { 0 };
                let mut d = self.writer.data(id, tsec).u16(self.esc_counter).bytes(&[
                    4,
                    px4::ESC_CONNECTION_TYPE_PPM,
                    0x0f,
                    armed,
                ]);
                for w in row.w {
                    let rpm = w * 60.0 / std::f64::consts::TAU;
                    d = d.u64(ts).i32(rpm.round() as i32);
                }
                for _ in row.w.len()..ESC_SLOTS {
                    d = d.u64(0).i32(0);
                }
                d.end()
            }
            t::STATUS => {
                let key = self.status_key(row);
                self.status.written = Some(key);
                let (nav, intention, failsafe, arming, rc_lost) = key;
                self.writer
                    .data(id, tsec)
                    .u64(self.status.nav_since_us)
                    .bytes(&[
                        nav,
                        intention,
                        arming,
                        px4::VEHICLE_TYPE_ROTARY_WING,
                        failsafe as u8,
                        0,
                        0,
                        0,
                        0,
                        0,
                        px4::SYSTEM_TYPE_QUADROTOR,
                        rc_lost as u8,
                    ])
                    .end()
            }
            t::LAND_DETECTED => {
                self.status.landed_written = Some(row.on_ground);
                let g = row.on_ground as u8;
                self.writer.data(id, tsec).bytes(&[g, g]).end()
            }
            t::BATTERY_STATUS => {
                let connected = !row.battery_soc.is_nan();
                let discharged_mah = if connected {
                    self.battery.discharged_mah
                } else {
                    f64::NAN
                };
                self.writer
                    .data(id, tsec)
                    .bytes(&[connected as u8])
                    .f32(row.battery_v)
                    .f32(row.battery_v)
                    .f32(row.battery_a)
                    .f32(row.battery_a)
                    .f32(row.battery_a)
                    .f32(discharged_mah)
                    .f32(row.battery_soc)
                    .f32(f64::NAN)
                    .bytes(&[
                        self.battery.cells,
                        0,
                        0,
                        self.battery.warning(row.battery_soc),
                    ])
                    .end()
            }
            _ => self.write_more(id, row, t_us),
        }
    }
}

/// What `battery_status` needs beyond a row: the cell count, PX4's warning thresholds, and
/// the charge drawn (integrated from the logged rows' current, so as fine as `--log-every`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryLog {
    /// Cells in series.
    pub cells: u8,
    /// Remaining charge of the low, critical and emergency levels (PX4 `BAT_LOW_THR`,
    /// `BAT_CRIT_THR`, `BAT_EMERGEN_THR`).
    pub thresholds: [f64; 3],
    discharged_mah: f64,
    last_t: Option<f64>,
}

impl Default for BatteryLog {
    /// A 4S pack with PX4's default thresholds (0.15, 0.07, 0.05).
    fn default() -> Self {
        Self {
            cells: 4,
            thresholds: [0.15, 0.07, 0.05],
            discharged_mah: 0.0,
            last_t: None,
        }
    }
}

impl BatteryLog {
    /// A pack of `cells` cells warning at these remaining charges (low, critical, emergency).
    pub fn new(cells: u32, thresholds: [f64; 3]) -> Self {
        Self {
            cells: cells.min(u8::MAX as u32) as u8,
            thresholds,
            ..Self::default()
        }
    }

    fn update(&mut self, row: &LogRow) {
        if let Some(t0) = self.last_t {
            let dt = row.t - t0;
            if dt > 0.0 && row.battery_a.is_finite() {
                self.discharged_mah += row.battery_a * dt / 3.6;
            }
        }
        self.last_t = Some(row.t);
    }

    /// PX4's `battery_status.warning`: 0 none, 1 low, 2 critical, 3 emergency.
    fn warning(&self, remaining: f64) -> u8 {
        self.thresholds.iter().filter(|t| remaining <= **t).count() as u8
    }
}

/// Level of a run record: a refusal, an RC loss or a position loss is a warning, the rest
/// (requested switches, reached items, landing) a notice.
pub fn event_level(text: &str) -> LogLevel {
    let warn = ["refused", "RC lost", "requires", "failsafe"];
    if warn.iter().any(|w| text.contains(w)) {
        LogLevel::Warning
    } else {
        LogLevel::Notice
    }
}

impl<W: Write> UlogSink<W> {
    /// [`LogSink::record`] but for the copy of the last row, which the caller makes.
    fn take(&mut self, row: &LogRow) -> io::Result<()> {
        let t_us = micros(row.t);
        self.derived.observe(row, self.cfg.gravity_mps2);
        self.battery.update(row);
        if self.status.mode != Some(row.mode) {
            self.status.mode = Some(row.mode);
            self.status.nav_since_us = t_us;
        }
        for id in 0..N as TopicId {
            if !self.subscribed(id) {
                continue;
            }
            // A sensor topic with its model on is written at each new sample, not by interval.
            if let Some(new) = self.new_sample(id, row) {
                if new && self.last_us[id as usize] != Some(t_us) {
                    self.write_topic(id, row, t_us)?;
                }
                continue;
            }
            let changed = match id {
                t::STATUS => self.status.written != Some(self.status_key(row)),
                t::LAND_DETECTED => self.status.landed_written != Some(row.on_ground),
                _ => self.changed(id, row),
            };
            if self.due(id, t_us, changed) {
                self.write_topic(id, row, t_us)?;
            }
        }
        Ok(())
    }
}

impl<W: Write> LogSink for UlogSink<W> {
    fn record(&mut self, row: &LogRow) -> io::Result<()> {
        self.last_row = Some(*row);
        self.take(row)
    }

    /// As [`LogSink::record`] of each row, with one copy of the last row per batch.
    fn record_all(&mut self, rows: &[LogRow]) -> io::Result<()> {
        let (result, last) = crate::pipeline::take_each(rows, |row| self.take(row));
        if let Some(last) = last {
            self.last_row = Some(*last);
        }
        result
    }

    fn event(&mut self, t_s: f64, text: &str) -> io::Result<()> {
        if let Some((from, to, reason)) = parse_switch(text) {
            let failsafe = [
                ModeReason::RcLost,
                ModeReason::NoPositionFix,
                ModeReason::NoAltitudeEstimate,
            ]
            .iter()
            .any(|r| r.text() == reason);
            self.status.failsafe = failsafe;
            if failsafe {
                self.status.intention.get_or_insert(from);
            } else {
                self.status.intention = Some(to);
            }
        }
        self.writer.write_log(t_s, event_level(text), text)
    }
}
