//! The per-step log record and the sink it streams into.
//!
//! The engine fills one [`LogRow`] per logged step (on the stack, no allocation) and hands it to a
//! [`LogSink`]. The CSV columns are [`LogRow::CSV_HEADER`], in SI units, angles in rad.
//!
//! # Columns of `log.csv`
//!
//! | column | unit | meaning |
//! |---|---|---|
//! | `t` | s | simulation time of the row |
//! | `mode` | — | active flight mode: `manual`, `altitude`, `gps_fixed`, `autonomous` |
//! | `x, y, z` | m | true position, world ENU, about home |
//! | `vx, vy, vz` | m/s | true velocity, world ENU |
//! | `roll, pitch, yaw` | rad | true Euler angles φ, θ, ψ (Z-Y-X, eq. 1) |
//! | `roll_rate, pitch_rate, yaw_rate` | rad/s | true Euler-angle rates φ̇, θ̇, ψ̇ |
//! | `x_ref, y_ref, z_ref` | m | the controller's position reference (the current position in attitude-only modes) |
//! | `roll_ref, pitch_ref, yaw_ref` | rad | attitude references fed to the attitude STA |
//! | `u1` | N | commanded total thrust U1, before mixing (Figure 6) |
//! | `u2, u3, u4` | N m | commanded roll, pitch, yaw moments U2..U4, before mixing |
//! | `f1..f4` | N | actual rotor forces b ω_i², after the motor dynamics (Figure 7) |
//! | `w1..w4` | rad/s | actual rotor speeds ω_i |
//! | `wind_x, wind_y, wind_z` | m/s | wind velocity at the vehicle, world ENU, over the step that ended at `t` |
//! | `sigma_x .. sigma_yaw` | channel units | sliding variables σ of x, y, z (m/s), φ, θ, ψ (rad/s) |
//! | `saturated` | 0/1 | the mixer saturated a rotor command at this controller update |
//! | `armed` | 0/1 | the motors are armed (the controller disarms after a detected landing) |
//! | `on_ground` | 0/1 | the plant is in ground contact (landed) after this step |
//! | `known_x .. known_yaw` | m/s², rad/s² | each law's known part f̂ᵢ of its perturbation, applied as feed-forward (0 for a channel not active) |
//! | `v_x .. v_yaw` | m/s², rad/s² | each law's virtual control Vᵢ = STAᵢ(σᵢ) + f̂ᵢ (σ̇ᵢ = f̄ᵢ − Vᵢ; 0 for a channel not active) |
//! | `rate_sp_roll, rate_sp_pitch, rate_sp_yaw` | rad/s | Euler-rate setpoint of the attitude STA: the estimated Euler rates plus σ_φ, σ_θ, σ_ψ, the rates at which σ vanishes (σ = ż + k z, z = Θ_r − Θ, eqs. 10, 12, 14) |
//! | `w_cmd1..w_cmd4` | rad/s | the controller's rotor-speed commands (its mixer on U1..U4, after saturation): the thrust and torque setpoints as the rotors get them |
//! | `stick_roll, stick_pitch, stick_yaw` | −1..1 | pilot sticks at the latest controller update |
//! | `stick_throttle` | 0..1 | throttle stick at the latest controller update |
//! | `rc_valid` | 0/1 | the RC link was alive at the latest controller update |
//! | `item` | — | index (from 0) of the active mission item; the next one is `item + 1` |
//! | `battery_v` | V | battery terminal voltage under load (NaN: `[battery] enabled = false`) |
//! | `battery_a` | A | battery current over the step that ended at `t` (NaN when disabled) |
//! | `battery_soc` | 0..1 | battery state of charge, the remaining fraction (NaN when disabled) |
//!
//! Written only where they carry information ([`CsvLayout`]):
//!
//! | column | unit | meaning |
//! |---|---|---|
//! | `est_x, est_y, est_z`, `est_vx, est_vy, est_vz` | m, m/s | the controller's estimate of position and velocity, ENU (only when it can differ from the truth: `[estimator] kind = "ekf"` or a sensor model on) |
//! | `est_roll, est_pitch, est_yaw`, `est_roll_rate, est_pitch_rate, est_yaw_rate` | rad, rad/s | its estimate of Φ, Θ, Ψ and their rates |
//! | `est_pos_valid, est_alt_valid` | 0/1 | its position fix and altitude estimate are valid (what the mode requirements see) |
//! | `gps_t` | s | measurement time of the GPS fix held by the receiver model (NaN before the first) |
//! | `gps_x, gps_y` | m | that fix's horizontal position, ENU about home |
//! | `gps_vx, gps_vy, gps_vz` | m/s | that fix's velocity, ENU |
//! | `gps_valid` | 0/1 | the receiver has a valid fix (no dropout) |
//! | `baro_z` | m | barometer altitude above home (held between samples) |
//! | `mag_x, mag_y, mag_z` | µT | magnetometer body field, FLU (NaN without the navigation filter's magnetometer) |
//! | `gyro_x, gyro_y, gyro_z` | rad/s | IMU angular rate, body FLU (NaN without the filter's IMU) |
//! | `accel_x, accel_y, accel_z` | m/s² | IMU specific force, body FLU (NaN without the filter's IMU) |
//!
//! Row `t` pairs the true state at `t` with the controller output computed at the latest
//! controller update at or before `t` (at `t` itself when the controller runs every step).

use std::io::{self, Write};

use supertwist_control::FlightMode;

/// One logged instant. Arrays are (x, y, z) world ENU, (φ, θ, ψ) or rotor 1..4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRow {
    /// Simulation time, s.
    pub t: f64,
    /// Active flight mode.
    pub mode: FlightMode,
    /// True position, m (`x, y, z`).
    pub pos: [f64; 3],
    /// True velocity, m/s (`vx, vy, vz`).
    pub vel: [f64; 3],
    /// True Euler angles, rad (`roll, pitch, yaw`).
    pub euler: [f64; 3],
    /// True Euler-angle rates, rad/s (`roll_rate, pitch_rate, yaw_rate`).
    pub euler_rate: [f64; 3],
    /// Position reference, m (`x_ref, y_ref, z_ref`).
    pub pos_ref: [f64; 3],
    /// Attitude reference fed to the attitude STA, rad (`roll_ref, pitch_ref, yaw_ref`).
    pub euler_ref: [f64; 3],
    /// Commanded U1 (N), U2, U3, U4 (N m) before mixing (`u1..u4`, the paper's Figure 6).
    pub u: [f64; 4],
    /// Actual rotor forces after motor dynamics, N (`f1..f4`, Figure 7).
    pub f: [f64; 4],
    /// Actual rotor speeds, rad/s (`w1..w4`).
    pub w: [f64; 4],
    /// Wind velocity at the vehicle, m/s ENU (`wind_x, wind_y, wind_z`).
    pub wind: [f64; 3],
    /// Sliding variables σ of [x, y, z, φ, θ, ψ] (`sigma_x .. sigma_yaw`).
    pub sigma: [f64; 6],
    /// The mixer saturated this step (`saturated`, 0 or 1).
    pub saturated: bool,
    /// The motors are armed (`armed`, 0 or 1).
    pub armed: bool,
    /// The plant is in ground contact after this step (`on_ground`, 0 or 1).
    pub on_ground: bool,
    /// Known part f̂ᵢ of each channel's perturbation, m/s² (x, y, z) or rad/s² (φ, θ, ψ)
    /// (`known_x .. known_yaw`).
    pub known: [f64; 6],
    /// Virtual control Vᵢ = STAᵢ(σᵢ) + f̂ᵢ of each channel, units of `known` (`v_x .. v_yaw`).
    pub virtual_control: [f64; 6],
    /// STA integral states vᵢ of each channel, units of `known` (ULog `rate_ctrl_status` only;
    /// not in `log.csv`, zero when parsed from it).
    pub sta_integral: [f64; 6],
    /// Euler-rate setpoint of the attitude STA (estimated Θ̇ + σ_{φ,θ,ψ}), rad/s
    /// (`rate_sp_roll, rate_sp_pitch, rate_sp_yaw`).
    pub rate_sp: [f64; 3],
    /// The controller's rotor-speed commands, rad/s (`w_cmd1..w_cmd4`).
    pub w_cmd: [f64; 4],
    /// Sticks roll, pitch, yaw (−1..1) and throttle (0..1) at the latest controller update
    /// (`stick_roll .. stick_throttle`).
    pub sticks: [f64; 4],
    /// The RC link was alive at the latest controller update (`rc_valid`, 0 or 1).
    pub rc_valid: bool,
    /// Index of the active mission item (`item`).
    pub mission_index: u16,
    /// The mode the user wants (differs from `mode` while a failsafe holds; ULog only, the
    /// active mode when parsed from `log.csv`).
    pub intended_mode: FlightMode,
    /// The controller's estimate (`est_*`, written only with [`CsvLayout::estimate`]).
    pub est: EstimateRow,
    /// The latest sample of each sensor model (`gps_*`, `baro_z`, `mag_*`, `gyro_*`,
    /// `accel_*`, written only with [`CsvLayout::sensors`]).
    pub sensors: SensorSamples,
    /// Battery terminal voltage, V (`battery_v`; NaN without a battery).
    pub battery_v: f64,
    /// Battery current, A (`battery_a`; NaN without a battery).
    pub battery_a: f64,
    /// Battery state of charge, 0..1 (`battery_soc`; NaN without a battery).
    pub battery_soc: f64,
}

/// The controller's estimate in a row: what the laws and the mode requirements saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateRow {
    /// Position, m, ENU (`est_x, est_y, est_z`).
    pub pos: [f64; 3],
    /// Velocity, m/s, ENU (`est_vx, est_vy, est_vz`).
    pub vel: [f64; 3],
    /// Euler angles φ, θ, ψ, rad (`est_roll, est_pitch, est_yaw`).
    pub euler: [f64; 3],
    /// Euler-angle rates, rad/s (`est_roll_rate, est_pitch_rate, est_yaw_rate`).
    pub euler_rate: [f64; 3],
    /// The position fix is valid (`est_pos_valid`).
    pub position_valid: bool,
    /// The altitude estimate is valid (`est_alt_valid`).
    pub altitude_valid: bool,
}

impl EstimateRow {
    /// All zero, flags false.
    pub const ZERO: EstimateRow = EstimateRow {
        pos: [0.0; 3],
        vel: [0.0; 3],
        euler: [0.0; 3],
        euler_rate: [0.0; 3],
        position_valid: false,
        altitude_valid: false,
    };
}

/// The latest sample of each sensor model, as held at a row's time. A time of NaN means the
/// model is off (or has given no sample yet); its values are then NaN too. Frames: ENU world,
/// FLU body. Two samples are equal when bit for bit identical (NaN equals NaN), so that rows of
/// runs without sensor models compare equal.
#[derive(Clone, Copy, Debug)]
pub struct SensorSamples {
    /// Measurement time of the GPS fix held, s (`gps_t`).
    pub gps_t: f64,
    /// Its horizontal position, m (`gps_x, gps_y`).
    pub gps_pos: [f64; 2],
    /// Its velocity, m/s (`gps_vx, gps_vy, gps_vz`).
    pub gps_vel: [f64; 3],
    /// The receiver has a valid fix: not in a dropout, a fix measured after the last one
    /// delivered (`gps_valid`).
    pub gps_valid: bool,
    /// Time of the latest barometer sample, s (ULog only).
    pub baro_t: f64,
    /// Barometer altitude above home, m (`baro_z`).
    pub baro_z: f64,
    /// Time of the latest magnetometer sample, s (ULog only).
    pub mag_t: f64,
    /// Magnetometer body field, µT (`mag_x, mag_y, mag_z`).
    pub mag: [f64; 3],
    /// Time of the latest IMU sample, s (ULog only).
    pub imu_t: f64,
    /// IMU angular rate, rad/s (`gyro_x, gyro_y, gyro_z`).
    pub gyro: [f64; 3],
    /// IMU specific force, m/s² (`accel_x, accel_y, accel_z`).
    pub accel: [f64; 3],
    /// The navigation filter's status (ULog `estimator_status` only; not in `log.csv`).
    pub nav: NavStatus,
}

/// The navigation filter's status after the latest controller update, with `[estimator] kind =
/// "ekf"` (ULog `estimator_status`; see [`supertwist_control::nav::Innovations`] for the test
/// ratios).
#[derive(Clone, Copy, Debug)]
pub struct NavStatus {
    /// Filter time, s (NaN: no filter, or not aligned yet).
    pub t: f64,
    /// Largest test ratio of the latest GPS position innovation (> 1: rejected).
    pub position_test_ratio: f64,
    /// Largest test ratio of the latest GPS velocity innovation.
    pub velocity_test_ratio: f64,
    /// Test ratio of the latest barometer innovation.
    pub height_test_ratio: f64,
    /// Largest test ratio of the latest magnetometer innovation.
    pub heading_test_ratio: f64,
    /// 1σ horizontal position accuracy √(P_xx + P_yy), m.
    pub horizontal_accuracy_m: f64,
    /// 1σ vertical position accuracy √P_zz, m.
    pub vertical_accuracy_m: f64,
    /// Health: aligned, position valid, height valid, heading valid.
    pub health: [bool; 4],
    /// Position and velocity resets on a gross GPS jump so far.
    pub gps_resets: u32,
    /// The filter's state (ULog `estimator_states`), in its own frames: position (m) and
    /// velocity (m/s) ENU, Euler angles (rad, ENU/FLU, eq. 1), gyro bias (rad/s) and
    /// accelerometer bias (m/s²) in body FLU.
    pub state: NavState,
    /// Diagonal of the error-state covariance, in the filter's order δp (m², ENU), δv
    /// ((m/s)², ENU), δθ (rad², world ENU), δb_g ((rad/s)², FLU), δb_a ((m/s²)², FLU).
    pub variances: [f64; 15],
}

/// The navigation filter's nominal state (see [`NavStatus::state`]); NaN without a filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    /// Position, m, ENU.
    pub pos: [f64; 3],
    /// Velocity, m/s, ENU.
    pub vel: [f64; 3],
    /// Euler angles (roll, pitch, yaw), rad, ENU/FLU.
    pub euler: [f64; 3],
    /// Gyro bias, rad/s, body FLU.
    pub gyro_bias: [f64; 3],
    /// Accelerometer bias, m/s², body FLU.
    pub accel_bias: [f64; 3],
}

impl NavState {
    /// Every value NaN.
    pub const NONE: NavState = NavState {
        pos: [f64::NAN; 3],
        vel: [f64::NAN; 3],
        euler: [f64::NAN; 3],
        gyro_bias: [f64::NAN; 3],
        accel_bias: [f64::NAN; 3],
    };

    fn bits(&self) -> [u64; 15] {
        let mut out = [0; 15];
        let all = [
            self.pos,
            self.vel,
            self.euler,
            self.gyro_bias,
            self.accel_bias,
        ];
        for (k, v) in all.iter().flatten().enumerate() {
            out[k] = v.to_bits();
        }
        out
    }
}

impl NavStatus {
    /// No filter: every value NaN, every flag false.
    pub const NONE: NavStatus = NavStatus {
        t: f64::NAN,
        position_test_ratio: f64::NAN,
        velocity_test_ratio: f64::NAN,
        height_test_ratio: f64::NAN,
        heading_test_ratio: f64::NAN,
        horizontal_accuracy_m: f64::NAN,
        vertical_accuracy_m: f64::NAN,
        health: [false; 4],
        gps_resets: 0,
        state: NavState::NONE,
        variances: [f64::NAN; 15],
    };

    fn bits(&self) -> [u64; 7] {
        [
            self.t,
            self.position_test_ratio,
            self.velocity_test_ratio,
            self.height_test_ratio,
            self.heading_test_ratio,
            self.horizontal_accuracy_m,
            self.vertical_accuracy_m,
        ]
        .map(f64::to_bits)
    }
}

impl PartialEq for NavStatus {
    /// Bitwise on the numbers (NaN equals NaN), exact on the flags.
    fn eq(&self, other: &Self) -> bool {
        self.bits() == other.bits()
            && self.health == other.health
            && self.gps_resets == other.gps_resets
            && self.state.bits() == other.state.bits()
            && self.variances.map(f64::to_bits) == other.variances.map(f64::to_bits)
    }
}

impl PartialEq for SensorSamples {
    fn eq(&self, other: &Self) -> bool {
        let bits = |s: &SensorSamples| {
            let [p0, p1] = s.gps_pos;
            let [v0, v1, v2] = s.gps_vel;
            let [m0, m1, m2] = s.mag;
            let [g0, g1, g2] = s.gyro;
            let [a0, a1, a2] = s.accel;
            [
                s.gps_t, p0, p1, v0, v1, v2, s.baro_t, s.baro_z, s.mag_t, m0, m1, m2, s.imu_t, g0,
                g1, g2, a0, a1, a2,
            ]
            .map(f64::to_bits)
        };
        self.gps_valid == other.gps_valid && bits(self) == bits(other) && self.nav == other.nav
    }
}

impl SensorSamples {
    /// No sensor model: every time and value NaN.
    pub const NONE: SensorSamples = SensorSamples {
        gps_t: f64::NAN,
        gps_pos: [f64::NAN; 2],
        gps_vel: [f64::NAN; 3],
        gps_valid: false,
        baro_t: f64::NAN,
        baro_z: f64::NAN,
        mag_t: f64::NAN,
        mag: [f64::NAN; 3],
        imu_t: f64::NAN,
        gyro: [f64::NAN; 3],
        accel: [f64::NAN; 3],
        nav: NavStatus::NONE,
    };
}

/// Which optional column groups a `log.csv` has (its header tells; [`CsvLayout::from_header`]).
/// The base columns and the controller's are always written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CsvLayout {
    /// The `est_*` columns: the estimate can differ from the truth.
    pub estimate: bool,
    /// The sensor columns: a sensor model is on.
    pub sensors: bool,
}

/// Columns always written after the paper's: the controller's (see the module docs).
pub const CONTROLLER_COLUMNS: &str = "known_x,known_y,known_z,known_roll,known_pitch,known_yaw,v_x,v_y,v_z,v_roll,v_pitch,v_yaw,rate_sp_roll,rate_sp_pitch,rate_sp_yaw,w_cmd1,w_cmd2,w_cmd3,w_cmd4,stick_roll,stick_pitch,stick_yaw,stick_throttle,rc_valid,item,battery_v,battery_a,battery_soc";
/// The estimate's columns ([`CsvLayout::estimate`]).
pub const ESTIMATE_COLUMNS: &str = "est_x,est_y,est_z,est_vx,est_vy,est_vz,est_roll,est_pitch,est_yaw,est_roll_rate,est_pitch_rate,est_yaw_rate,est_pos_valid,est_alt_valid";
/// The sensor columns ([`CsvLayout::sensors`]).
pub const SENSOR_COLUMNS: &str = "gps_t,gps_x,gps_y,gps_vx,gps_vy,gps_vz,gps_valid,baro_z,mag_x,mag_y,mag_z,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z";

impl CsvLayout {
    /// Every layout, for matching a header.
    const ALL: [CsvLayout; 4] = [
        CsvLayout {
            estimate: false,
            sensors: false,
        },
        CsvLayout {
            estimate: true,
            sensors: false,
        },
        CsvLayout {
            estimate: false,
            sensors: true,
        },
        CsvLayout {
            estimate: true,
            sensors: true,
        },
    ];

    /// The header line (without newline) of this layout.
    pub fn header(&self) -> String {
        let mut h = String::from(LogRow::CSV_HEADER);
        if self.estimate {
            h.push(',');
            h.push_str(ESTIMATE_COLUMNS);
        }
        if self.sensors {
            h.push(',');
            h.push_str(SENSOR_COLUMNS);
        }
        h
    }

    /// Number of columns of this layout.
    pub fn columns(&self) -> usize {
        CSV_COLUMNS
            + if self.estimate {
                ESTIMATE_COLUMN_COUNT
            } else {
                0
            }
            + if self.sensors { SENSOR_COLUMN_COUNT } else { 0 }
    }

    /// The layout of a header line (with or without its line ending); the error says what
    /// was expected.
    pub fn from_header(line: &str) -> Result<CsvLayout, String> {
        let line = line.trim_end_matches(['\n', '\r']);
        Self::ALL
            .into_iter()
            .find(|l| l.header() == line)
            .ok_or_else(|| {
                format!(
                    "the header is not one that supertwist writes: expected `{}`, optionally followed by the estimate columns `{ESTIMATE_COLUMNS}` and the sensor columns `{SENSOR_COLUMNS}`",
                    LogRow::CSV_HEADER
                )
            })
    }
}

/// Number of [`ESTIMATE_COLUMNS`].
pub const ESTIMATE_COLUMN_COUNT: usize = 14;
/// Number of [`SENSOR_COLUMNS`].
pub const SENSOR_COLUMN_COUNT: usize = 17;

impl LogRow {
    /// CSV header, in the column order of [`LogRow::write_csv`].
    /// The paper's columns come first (`t` .. `on_ground`), then [`CONTROLLER_COLUMNS`]; the
    /// optional groups of a [`CsvLayout`] follow these.
    pub const CSV_HEADER: &'static str = "t,mode,x,y,z,vx,vy,vz,roll,pitch,yaw,roll_rate,pitch_rate,yaw_rate,x_ref,y_ref,z_ref,roll_ref,pitch_ref,yaw_ref,u1,u2,u3,u4,f1,f2,f3,f4,w1,w2,w3,w4,wind_x,wind_y,wind_z,sigma_x,sigma_y,sigma_z,sigma_roll,sigma_pitch,sigma_yaw,saturated,armed,on_ground,known_x,known_y,known_z,known_roll,known_pitch,known_yaw,v_x,v_y,v_z,v_roll,v_pitch,v_yaw,rate_sp_roll,rate_sp_pitch,rate_sp_yaw,w_cmd1,w_cmd2,w_cmd3,w_cmd4,stick_roll,stick_pitch,stick_yaw,stick_throttle,rc_valid,item,battery_v,battery_a,battery_soc";
}

/// Where the engine streams log rows. Implementations must not allocate per row.
pub trait LogSink {
    /// Receives one row. An error stops the run (status `io_error`), keeping what was written.
    fn record(&mut self, row: &LogRow) -> std::io::Result<()>;

    /// Receives one of the run's records as it happens, before the row of its time: a mode
    /// switch (`mode <from> -> <to> (<reason>)`) or an event (the text of an
    /// [`EventRecord`](crate::EventRecord): a refused request, a reached item, ...). Every
    /// record kept by the run is passed, whatever the row decimation. An error stops the run
    /// as for [`LogSink::record`]. The default ignores it.
    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        let _ = (t_s, text);
        Ok(())
    }

    /// Receives consecutive rows at once, as [`LogSink::record`] of each in order (the default).
    /// A sink that keeps a copy of the latest row can take it once per batch: a writer thread
    /// hands its sink the rows in chunks.
    fn record_all(&mut self, rows: &[LogRow]) -> std::io::Result<()> {
        rows.iter().try_for_each(|row| self.record(row))
    }
}

/// A sink that drops every row (benchmarks, campaigns).
pub struct NullSink;

impl LogSink for NullSink {
    fn record(&mut self, _row: &LogRow) -> std::io::Result<()> {
        Ok(())
    }
}

/// A sink that keeps every row in memory, pre-sized by the caller (figures, tests).
pub struct MemorySink {
    /// The rows recorded so far.
    pub rows: Vec<LogRow>,
}

impl MemorySink {
    /// A sink with room for `capacity` rows (no reallocation below it).
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            rows: Vec::with_capacity(capacity),
        }
    }
}

impl LogSink for MemorySink {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// Number of columns of [`LogRow::CSV_HEADER`] (the default [`CsvLayout`]).
pub const CSV_COLUMNS: usize = 72;

impl LogRow {
    /// A row of zeros at t = 0 in manual mode (the engine's scratch row before the first fill).
    pub const ZERO: LogRow = LogRow {
        t: 0.0,
        mode: FlightMode::Manual,
        pos: [0.0; 3],
        vel: [0.0; 3],
        euler: [0.0; 3],
        euler_rate: [0.0; 3],
        pos_ref: [0.0; 3],
        euler_ref: [0.0; 3],
        u: [0.0; 4],
        f: [0.0; 4],
        w: [0.0; 4],
        wind: [0.0; 3],
        sigma: [0.0; 6],
        saturated: false,
        armed: false,
        on_ground: false,
        known: [0.0; 6],
        virtual_control: [0.0; 6],
        sta_integral: [0.0; 6],
        rate_sp: [0.0; 3],
        w_cmd: [0.0; 4],
        sticks: [0.0, 0.0, 0.0, 0.5],
        rc_valid: true,
        mission_index: 0,
        intended_mode: FlightMode::Manual,
        est: EstimateRow::ZERO,
        sensors: SensorSamples::NONE,
        battery_v: 0.0,
        battery_a: 0.0,
        battery_soc: 0.0,
    };

    /// Euclidean distance between the true position and its reference, m.
    pub fn position_error(&self) -> f64 {
        let d = [
            self.pos[0] - self.pos_ref[0],
            self.pos[1] - self.pos_ref[1],
            self.pos[2] - self.pos_ref[2],
        ];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// Writes the row as one CSV line (with its newline), in the order of [`Self::CSV_HEADER`].
    ///
    /// Numbers are written as Rust's `Display` writes them (shortest round-trip digits, no
    /// exponent; see [`format_f64`]), so [`Self::parse_csv_line`] gives back the identical row.
    /// Nothing is allocated.
    pub fn write_csv<W: Write>(&self, w: &mut W) -> io::Result<()> {
        self.write_csv_as(CsvLayout::default(), w)
    }

    /// As [`Self::write_csv`], with the columns of `layout`.
    pub fn write_csv_as<W: Write>(&self, layout: CsvLayout, w: &mut W) -> io::Result<()> {
        let mut buf = [0u8; F64_MAX_LEN];
        self.for_each_csv_field(layout, |field| match field {
            Field::Num(v) => w.write_all(format_f64(v, &mut buf)),
            Field::Text(t) => w.write_all(t),
        })
    }

    /// Appends the row as one CSV line (with its newline) to `out`: the same bytes as
    /// [`Self::write_csv`]. Allocates only if `out` lacks room for the line (at most
    /// [`CSV_LINE_MAX_LEN`] bytes).
    pub fn append_csv(&self, out: &mut Vec<u8>) {
        self.append_csv_as(CsvLayout::default(), out)
    }

    /// As [`Self::append_csv`], with the columns of `layout`.
    pub fn append_csv_as(&self, layout: CsvLayout, out: &mut Vec<u8>) {
        let mut buf = [0u8; F64_MAX_LEN];
        let mut digits = zmij::Buffer::new();
        let _ = self.for_each_csv_field(layout, |field| -> io::Result<()> {
            match field {
                Field::Num(v) => match plain_decimal(v, &mut digits) {
                    Some(text) => out.extend_from_slice(text),
                    None => out.extend_from_slice(format_f64(v, &mut buf)),
                },
                Field::Text(t) => out.extend_from_slice(t),
            }
            Ok(())
        });
    }

    /// The pieces of the CSV line in order: numbers, and the text between them (the mode name,
    /// commas, flags, the newline).
    fn for_each_csv_field<E>(
        &self,
        layout: CsvLayout,
        mut put: impl FnMut(Field<'_>) -> Result<(), E>,
    ) -> Result<(), E> {
        put(Field::Num(self.t))?;
        put(Field::Text(b","))?;
        put(Field::Text(self.mode.name().as_bytes()))?;
        let nums = |put: &mut dyn FnMut(Field<'_>) -> Result<(), E>,
                    vs: &mut dyn Iterator<Item = f64>|
         -> Result<(), E> {
            for v in vs {
                put(Field::Text(b","))?;
                put(Field::Num(v))?;
            }
            Ok(())
        };
        nums(
            &mut put,
            &mut self
                .pos
                .iter()
                .chain(&self.vel)
                .chain(&self.euler)
                .chain(&self.euler_rate)
                .chain(&self.pos_ref)
                .chain(&self.euler_ref)
                .chain(&self.u)
                .chain(&self.f)
                .chain(&self.w)
                .chain(&self.wind)
                .chain(&self.sigma)
                .copied(),
        )?;
        let flag = |b: bool| if b { b",1" } else { b",0" };
        put(Field::Text(flag(self.saturated)))?;
        put(Field::Text(flag(self.armed)))?;
        put(Field::Text(flag(self.on_ground)))?;
        nums(
            &mut put,
            &mut self
                .known
                .iter()
                .chain(&self.virtual_control)
                .chain(&self.rate_sp)
                .chain(&self.w_cmd)
                .chain(&self.sticks)
                .copied(),
        )?;
        put(Field::Text(flag(self.rc_valid)))?;
        nums(&mut put, &mut [f64::from(self.mission_index)].into_iter())?;
        nums(
            &mut put,
            &mut [self.battery_v, self.battery_a, self.battery_soc].into_iter(),
        )?;
        if layout.estimate {
            let e = &self.est;
            nums(
                &mut put,
                &mut e
                    .pos
                    .iter()
                    .chain(&e.vel)
                    .chain(&e.euler)
                    .chain(&e.euler_rate)
                    .copied(),
            )?;
            put(Field::Text(flag(e.position_valid)))?;
            put(Field::Text(flag(e.altitude_valid)))?;
        }
        if layout.sensors {
            let s = &self.sensors;
            nums(
                &mut put,
                &mut [s.gps_t]
                    .iter()
                    .chain(&s.gps_pos)
                    .chain(&s.gps_vel)
                    .copied(),
            )?;
            put(Field::Text(flag(s.gps_valid)))?;
            nums(
                &mut put,
                &mut [s.baro_z]
                    .iter()
                    .chain(&s.mag)
                    .chain(&s.gyro)
                    .chain(&s.accel)
                    .copied(),
            )?;
        }
        put(Field::Text(b"\n"))
    }

    /// The row as a `log.csv` of `layout` gives it back ([`Self::parse_csv_line_as`]): the
    /// fields without a column replaced as parsing fills them.
    pub fn as_written(&self, layout: CsvLayout) -> LogRow {
        let mut r = *self;
        r.sta_integral = [0.0; 6];
        r.intended_mode = r.mode;
        if !layout.estimate {
            r.est = EstimateRow::ZERO;
        }
        if layout.sensors {
            let s = &mut r.sensors;
            (s.baro_t, s.mag_t, s.imu_t) = (f64::NAN, f64::NAN, f64::NAN);
        } else {
            r.sensors = SensorSamples::NONE;
        }
        r
    }

    /// Parses one data line of `log.csv` (as written by [`Self::write_csv`], without or with its
    /// line ending). The error names the column and the text that did not parse.
    pub fn parse_csv_line(line: &str) -> Result<LogRow, String> {
        Self::parse_csv_line_as(CsvLayout::default(), line)
    }

    /// As [`Self::parse_csv_line`], for a file of `layout` ([`CsvLayout::from_header`]).
    /// Fields without a column are zero ([`LogRow::sta_integral`], the estimate of a layout
    /// without it, its flags false), NaN (the sensor samples of a layout without them, and the
    /// sample times of the barometer, magnetometer and IMU) or the active mode
    /// ([`LogRow::intended_mode`]); [`Self::as_written`] gives a row as it reads back.
    pub fn parse_csv_line_as(layout: CsvLayout, line: &str) -> Result<LogRow, String> {
        let line = line.trim_end_matches(['\n', '\r']);
        let header = layout.header();
        let names: Vec<&str> = header.split(',').collect();
        let fields: Vec<&str> = line.split(',').collect();
        let expected = layout.columns();
        if fields.len() != expected {
            return Err(format!(
                "expected {expected} comma-separated columns, found {}",
                fields.len()
            ));
        }
        let num = |i: usize| -> Result<f64, String> {
            fields[i]
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("column `{}`: `{}` is not a number", names[i], fields[i]))
        };
        let flag = |i: usize| -> Result<bool, String> {
            match fields[i].trim() {
                "0" => Ok(false),
                "1" => Ok(true),
                other => Err(format!("column `{}`: `{other}` is not 0 or 1", names[i])),
            }
        };
        let mode = FlightMode::from_name(fields[1].trim()).ok_or_else(|| {
            format!(
                "column `mode`: `{}` is not one of manual, altitude, gps_fixed, autonomous",
                fields[1]
            )
        })?;
        let mut row = LogRow {
            t: num(0)?,
            mode,
            intended_mode: mode,
            ..LogRow::ZERO
        };
        let mut i = 2;
        let read = |arr: &mut [f64], i: &mut usize| -> Result<(), String> {
            for v in arr.iter_mut() {
                *v = num(*i)?;
                *i += 1;
            }
            Ok(())
        };
        for arr in [
            &mut row.pos[..],
            &mut row.vel,
            &mut row.euler,
            &mut row.euler_rate,
            &mut row.pos_ref,
            &mut row.euler_ref,
            &mut row.u,
            &mut row.f,
            &mut row.w,
            &mut row.wind,
            &mut row.sigma,
        ] {
            read(arr, &mut i)?;
        }
        row.saturated = flag(i)?;
        row.armed = flag(i + 1)?;
        row.on_ground = flag(i + 2)?;
        i += 3;
        for arr in [
            &mut row.known[..],
            &mut row.virtual_control,
            &mut row.rate_sp,
            &mut row.w_cmd,
            &mut row.sticks,
        ] {
            read(arr, &mut i)?;
        }
        row.rc_valid = flag(i)?;
        let item = num(i + 1)?;
        if !(item >= 0.0 && item <= f64::from(u16::MAX) && item.fract() == 0.0) {
            return Err(format!(
                "column `item`: `{}` is not a mission item index",
                fields[i + 1]
            ));
        }
        row.mission_index = item as u16;
        i += 2;
        row.battery_v = num(i)?;
        row.battery_a = num(i + 1)?;
        row.battery_soc = num(i + 2)?;
        i += 3;
        if layout.estimate {
            let e = &mut row.est;
            for arr in [&mut e.pos, &mut e.vel, &mut e.euler, &mut e.euler_rate] {
                read(arr, &mut i)?;
            }
            e.position_valid = flag(i)?;
            e.altitude_valid = flag(i + 1)?;
            i += 2;
        }
        if layout.sensors {
            let s = &mut row.sensors;
            s.gps_t = num(i)?;
            i += 1;
            read(&mut s.gps_pos, &mut i)?;
            read(&mut s.gps_vel, &mut i)?;
            s.gps_valid = flag(i)?;
            s.baro_z = num(i + 1)?;
            i += 2;
            for arr in [&mut s.mag, &mut s.gyro, &mut s.accel] {
                read(arr, &mut i)?;
            }
        }
        debug_assert_eq!(i, expected);
        Ok(row)
    }
}

/// A piece of a CSV line.
enum Field<'a> {
    Num(f64),
    Text(&'a [u8]),
}

/// Longest text of an f64 written by [`format_f64`]: the smallest subnormal, `-0.` then 323
/// zeros and a digit, is 327 bytes.
pub const F64_MAX_LEN: usize = 340;

/// Longest CSV line of a [`LogRow`]: every number at its longest, plus the mode and flags.
pub const CSV_LINE_MAX_LEN: usize =
    (CSV_COLUMNS + ESTIMATE_COLUMN_COUNT + SENSOR_COLUMN_COUNT) * (F64_MAX_LEN + 1) + 16;

/// The text of `v` as [`format_f64`] writes it, when `zmij` already writes it in plain decimal
/// notation (the common case: 1e-5 ≤ |v| < 1e16), straight from `digits`; `None` otherwise.
fn plain_decimal(v: f64, digits: &mut zmij::Buffer) -> Option<&[u8]> {
    if !v.is_finite() || v == 0.0 {
        return None;
    }
    let text = digits.format_finite(v).as_bytes();
    // An exponent (`e-7`, `e300`) is within the last six bytes.
    if text.iter().rev().take(6).any(|&c| c == b'e') {
        return None;
    }
    // As Display, but for the `.0` of a whole number.
    Some(text.strip_suffix(b".0").unwrap_or(text))
}

/// Writes `v` into `buf` as `format!("{v}")` does (Rust's `Display`: the shortest digits that
/// parse back to `v`, in plain decimal notation, `NaN`, `inf`, `-inf`, `-0`) and returns the
/// text. The digits come from `zmij` (shortest round-trip, like `ryu`), several times faster
/// than the generic formatting path; only their placement is done here. The text always parses
/// back to exactly `v`. It is byte-identical to `Display` except when two shortest candidates
/// are equally near `v` (a tie): `zmij` then takes the even last digit, `Display` the upper one.
pub fn format_f64(v: f64, buf: &mut [u8; F64_MAX_LEN]) -> &[u8] {
    if !v.is_finite() || v == 0.0 {
        let text: &[u8] = if v.is_nan() {
            b"NaN"
        } else if v == f64::INFINITY {
            b"inf"
        } else if v == f64::NEG_INFINITY {
            b"-inf"
        } else if v.is_sign_negative() {
            b"-0"
        } else {
            b"0"
        };
        buf[..text.len()].copy_from_slice(text);
        return &buf[..text.len()];
    }
    let mut digits_buf = zmij::Buffer::new();
    if let Some(text) = plain_decimal(v, &mut digits_buf) {
        buf[..text.len()].copy_from_slice(text);
        return &buf[..text.len()];
    }
    let text = digits_buf.format_finite(v).as_bytes();
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    // `d.ddde±x`: collect the digits and where the decimal point falls among them.
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(i) => {
            let e = std::str::from_utf8(&text[i + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0);
            (&text[..i], e)
        }
        None => (text, 0),
    };
    let mut digits = [0u8; 40];
    let mut n = 0;
    let mut point = None;
    for &c in mantissa {
        if c == b'.' {
            point = Some(n);
        } else if n < digits.len() {
            digits[n] = c;
            n += 1;
        }
    }
    let mut point = point.unwrap_or(n) as i32 + exponent;
    let mut start = 0;
    while start + 1 < n && digits[start] == b'0' {
        start += 1;
        point -= 1;
    }
    let mut end = n;
    while end > start + 1 && digits[end - 1] == b'0' {
        end -= 1;
    }
    let digits = &digits[start..end];
    let mut len = 0;
    let mut put = |bytes: &[u8]| {
        buf[len..len + bytes.len()].copy_from_slice(bytes);
        len += bytes.len();
    };
    if negative {
        put(b"-");
    }
    if point <= 0 {
        put(b"0.");
        for _ in 0..-point {
            put(b"0");
        }
        put(digits);
    } else if point as usize >= digits.len() {
        put(digits);
        for _ in 0..point as usize - digits.len() {
            put(b"0");
        }
    } else {
        let (int, frac) = digits.split_at(point as usize);
        put(int);
        put(b".");
        put(frac);
    }
    &buf[..len]
}

/// A sink that writes `log.csv`: [`LogRow::CSV_HEADER`], then one line per row.
///
/// Rows are formatted ([`LogRow::append_csv`]) into one large buffer, pre-sized, that goes to
/// the writer whenever it is nearly full; nothing is allocated per row.
pub struct CsvSink<W: Write> {
    out: W,
    buf: Vec<u8>,
    layout: CsvLayout,
}

impl<W: Write> CsvSink<W> {
    /// Size of the buffer, bytes: 1 MiB, so that a large log is written in few system calls.
    pub const BUFFER_BYTES: usize = 1 << 20;

    /// Wraps `w` and writes the header line (the default [`CsvLayout`]).
    pub fn new(w: W) -> io::Result<Self> {
        Self::with_layout(w, CsvLayout::default())
    }

    /// Wraps `w` and writes the header line of `layout`; rows get its columns.
    pub fn with_layout(w: W, layout: CsvLayout) -> io::Result<Self> {
        let mut buf = Vec::with_capacity(Self::BUFFER_BYTES);
        buf.extend_from_slice(layout.header().as_bytes());
        buf.push(b'\n');
        Ok(Self {
            out: w,
            buf,
            layout,
        })
    }

    /// Writes what is buffered, flushes, and gives back the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: Write> LogSink for CsvSink<W> {
    fn record(&mut self, row: &LogRow) -> io::Result<()> {
        if self.buf.len() + CSV_LINE_MAX_LEN > self.buf.capacity() {
            self.out.write_all(&self.buf)?;
            self.buf.clear();
        }
        row.append_csv_as(self.layout, &mut self.buf);
        Ok(())
    }
}

/// The log's columns as numbers, for columnar copies (the Python package's `Flight.log`).
impl LogRow {
    /// Calls `put` once per column of [`Self::CSV_HEADER`], in its order, with the column's
    /// value as a number: the mode as its [`FlightMode`] number (0 manual .. 3 autonomous), a
    /// flag as 0 or 1, NaN for a text it does not know. It walks the same fields as
    /// [`Self::write_csv`], so it follows the columns whatever they are (the default
    /// [`CsvLayout`]: the estimate and sensor groups are not included). Nothing is allocated.
    pub fn for_each_value(&self, put: impl FnMut(f64)) {
        self.for_each_value_in(CsvLayout::default(), put);
    }

    /// [`Self::for_each_value`] over the columns of `layout` (its [`CsvLayout::header`]).
    pub fn for_each_value_in(&self, layout: CsvLayout, mut put: impl FnMut(f64)) {
        let _ = self.for_each_csv_field(layout, |field| -> Result<(), ()> {
            match field {
                Field::Num(v) => put(v),
                Field::Text(t) => {
                    // Separators and the newline, possibly with a flag after the comma.
                    let rest = t.strip_prefix(b",").unwrap_or(t);
                    match rest {
                        b"" | b"\n" => {}
                        b"0" => put(0.0),
                        b"1" => put(1.0),
                        name => put(std::str::from_utf8(name)
                            .ok()
                            .and_then(FlightMode::from_name)
                            .map_or(f64::NAN, |m| f64::from(m as u8))),
                    }
                }
            }
            Ok(())
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Text as `Display` writes it.
    fn display(v: f64) -> String {
        format!("{v}")
    }

    fn fast(v: f64) -> String {
        let mut buf = [0u8; F64_MAX_LEN];
        String::from_utf8(format_f64(v, &mut buf).to_vec()).unwrap()
    }

    #[test]
    fn fast_float_text_parses_back_exactly_and_is_display_but_for_ties() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            1e-7,
            123456.789,
            1e15,
            1e16,
            1e21,
            1e22,
            1e23,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.001,
            0.000123,
            12.5,
            9.81,
            574.0,
        ];
        for v in special {
            assert_eq!(fast(v), display(v), "{v:e}");
        }
        // Random bit patterns (every exponent) and values of the sizes a log holds: the text
        // parses back to the same bits, and differs from `Display` at most in the last digit of
        // a tie.
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        let mut ties = 0;
        for i in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = if i % 2 == 0 {
                f64::from_bits(x)
            } else {
                (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
            };
            let (f, d) = (fast(v), display(v));
            if v.is_nan() {
                assert_eq!(f, "NaN");
                continue;
            }
            assert_eq!(f.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{f}");
            if f != d {
                ties += 1;
                assert_eq!(f.len(), d.len(), "{f} vs {d}");
                assert_eq!(f[..f.len() - 1], d[..d.len() - 1], "{f} vs {d}");
            }
        }
        assert!(ties < 2_000, "{ties} ties in 200,000");
    }

    #[test]
    fn the_csv_sink_writes_the_same_bytes_as_write_csv() {
        let mut rows = Vec::new();
        let mut expected = format!("{}\n", LogRow::CSV_HEADER).into_bytes();
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            let mut r = LogRow::ZERO;
            r.t = t;
            r.pos = [t.sin(), -t.cos() * 1e-9, 1e20 * t];
            r.f = [f64::NAN, f64::INFINITY, -0.0, 3.1 + t];
            r.sigma[5] = 5e-324;
            r.armed = k % 3 == 0;
            r.write_csv(&mut expected).unwrap();
            rows.push(r);
        }
        let mut sink = CsvSink::new(Vec::new()).unwrap();
        for r in &rows {
            sink.record(r).unwrap();
        }
        assert_eq!(sink.finish().unwrap(), expected);
        // And each line parses back to its row (NaN aside, compared by bits).
        let text = String::from_utf8(expected).unwrap();
        for (line, r) in text.lines().skip(1).zip(&rows) {
            let back = LogRow::parse_csv_line(line).unwrap();
            assert_eq!(back.t.to_bits(), r.t.to_bits());
            assert_eq!(back.pos.map(f64::to_bits), r.pos.map(f64::to_bits));
            assert_eq!(back.f[1..], r.f[1..]);
            assert!(back.f[0].is_nan());
            assert_eq!(back.sigma[5], 5e-324);
        }
    }

    #[test]
    fn every_column_has_one_value_and_the_mode_its_number() {
        let row = LogRow {
            t: 2.5,
            mode: FlightMode::GpsFixed,
            armed: true,
            ..LogRow::ZERO
        };
        let mut values = Vec::new();
        row.for_each_value(|v| values.push(v));
        assert_eq!(values.len(), CSV_COLUMNS);
        let names: Vec<&str> = LogRow::CSV_HEADER.split(',').collect();
        let at = |n: &str| values[names.iter().position(|c| *c == n).unwrap()];
        assert_eq!(at("t"), 2.5);
        assert_eq!(at("mode"), 2.0);
        assert_eq!(at("armed"), 1.0);
        assert_eq!(at("on_ground"), 0.0);
        for layout in CsvLayout::ALL {
            let mut n = 0;
            row.for_each_value_in(layout, |_| n += 1);
            assert_eq!(n, layout.columns(), "{layout:?}");
        }
    }

    #[test]
    fn header_has_one_name_per_column() {
        assert_eq!(LogRow::CSV_HEADER.split(',').count(), CSV_COLUMNS);
        assert_eq!(ESTIMATE_COLUMNS.split(',').count(), ESTIMATE_COLUMN_COUNT);
        assert_eq!(SENSOR_COLUMNS.split(',').count(), SENSOR_COLUMN_COUNT);
        for layout in CsvLayout::ALL {
            let header = layout.header();
            assert_eq!(header.split(',').count(), layout.columns());
            assert_eq!(CsvLayout::from_header(&header), Ok(layout));
            let mut names: Vec<&str> = header.split(',').collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), layout.columns(), "no name twice");
        }
        let err = CsvLayout::from_header("t,mode,x").unwrap_err();
        assert!(err.contains("est_x") && err.contains("gps_t"), "{err}");
    }

    #[test]
    fn every_layout_parses_back_to_its_row() {
        let mut row = LogRow::ZERO;
        row.t = 12.345;
        row.mode = FlightMode::Autonomous;
        row.known = [0.1, -0.2, 9.81, 1e-7, 2.5, -3.0];
        row.virtual_control = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        row.rate_sp = [0.01, -0.02, 0.03];
        row.w_cmd = [500.0, 501.5, 502.25, 503.125];
        row.sticks = [0.1, -0.1, 0.25, 0.75];
        row.rc_valid = false;
        row.mission_index = 7;
        row.est = EstimateRow {
            pos: [1.0, 2.0, 3.0],
            vel: [0.1, 0.2, 0.3],
            euler: [0.01, 0.02, 0.03],
            euler_rate: [0.001, 0.002, 0.003],
            position_valid: true,
            altitude_valid: false,
        };
        row.sensors = SensorSamples {
            gps_t: 12.3,
            gps_pos: [1.1, 2.1],
            gps_vel: [0.11, 0.21, 0.31],
            gps_valid: true,
            baro_t: 12.34,
            baro_z: 3.05,
            mag_t: 12.34,
            mag: [20.0, 1.0, -45.0],
            imu_t: 12.345,
            gyro: [0.1, 0.2, 0.3],
            accel: [0.0, 0.1, 9.8],
            nav: NavStatus::NONE,
        };
        for layout in CsvLayout::ALL {
            let mut line = Vec::new();
            row.write_csv_as(layout, &mut line).unwrap();
            let mut appended = Vec::new();
            row.append_csv_as(layout, &mut appended);
            assert_eq!(line, appended);
            let text = String::from_utf8(line).unwrap();
            assert_eq!(text.split(',').count(), layout.columns());
            let back = LogRow::parse_csv_line_as(layout, &text).unwrap();
            assert_eq!(back.known, row.known);
            assert_eq!(back.virtual_control, row.virtual_control);
            assert_eq!(back.rate_sp, row.rate_sp);
            assert_eq!(back.w_cmd, row.w_cmd);
            assert_eq!(back.sticks, row.sticks);
            assert_eq!((back.rc_valid, back.mission_index), (false, 7));
            assert_eq!(back.sta_integral, [0.0; 6], "not in the CSV");
            assert_eq!(back.intended_mode, row.mode);
            assert_eq!(back, row.as_written(layout));
            if layout.estimate {
                assert_eq!(back.est, row.est);
            } else {
                assert_eq!(back.est, EstimateRow::ZERO);
            }
            if layout.sensors {
                assert_eq!(back.sensors.gps_pos, row.sensors.gps_pos);
                assert_eq!(back.sensors.gps_vel, row.sensors.gps_vel);
                assert_eq!(back.sensors.gps_t, row.sensors.gps_t);
                assert_eq!(back.sensors.baro_z, row.sensors.baro_z);
                assert_eq!(back.sensors.mag, row.sensors.mag);
                assert_eq!(back.sensors.gyro, row.sensors.gyro);
                assert_eq!(back.sensors.accel, row.sensors.accel);
                assert!(back.sensors.gps_valid);
            } else {
                assert!(back.sensors.gps_t.is_nan());
            }
            // A line of another layout is refused by its column count.
            let other = CsvLayout {
                estimate: !layout.estimate,
                ..layout
            };
            assert!(LogRow::parse_csv_line_as(other, &text).is_err());
        }
    }

    #[test]
    fn an_item_column_that_is_not_an_index_is_refused() {
        let mut buf = Vec::new();
        LogRow::ZERO.write_csv(&mut buf).unwrap();
        let line = String::from_utf8(buf).unwrap();
        let at = LogRow::CSV_HEADER
            .split(',')
            .position(|c| c == "item")
            .unwrap();
        let mut fields: Vec<&str> = line.trim_end().split(',').collect();
        fields[at] = "2.5";
        let bad = fields.join(",");
        let err = LogRow::parse_csv_line(&bad).unwrap_err();
        assert!(err.contains("column `item`"), "{err}");
    }

    #[test]
    fn a_line_with_a_bad_number_names_its_column() {
        let mut buf = Vec::new();
        LogRow::ZERO.write_csv(&mut buf).unwrap();
        let line = String::from_utf8(buf).unwrap().replacen(",0,", ",zz,", 1);
        let err = LogRow::parse_csv_line(&line).unwrap_err();
        assert!(err.contains("column `x`") && err.contains("zz"), "{err}");
    }
}
