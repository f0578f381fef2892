//! What the vehicle tells the ground station: the [`VehicleSnapshot`] the engine fills each
//! tick, the MAVLink messages built from it (ENU → NED through [`crate::frames`]), and the rate
//! scheduler in simulated time.

use mavlink::dialects::common::{
    GpsFixType, MavAutopilot, MavBatteryChargeState, MavBatteryFault, MavBatteryFunction,
    MavBatteryMode, MavBatteryType, MavLandedState, MavMessage, MavModeFlag, MavState,
    MavSysStatusSensor, MavSysStatusSensorExtended, MavType, MavVtolState, MissionState,
    ATTITUDE_DATA, BATTERY_STATUS_DATA, CURRENT_MODE_DATA, EXTENDED_SYS_STATE_DATA,
    GLOBAL_POSITION_INT_DATA, GPS_RAW_INT_DATA, HEARTBEAT_DATA, HOME_POSITION_DATA,
    LOCAL_POSITION_NED_DATA, MISSION_CURRENT_DATA, SYS_STATUS_DATA, VFR_HUD_DATA,
};
use supertwist_control::FlightMode;

use super::px4_mode::Px4Mode;

use crate::frames::{self, GeoPoint, LocalFrame, V3};

/// The vehicle's state as the link reports it, filled by the engine before each
/// [`crate::link::Link::tick`]. World quantities are ENU about home, see `docs/conventions.md`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleSnapshot {
    /// Simulated time since start ("boot"), s.
    pub time_s: f64,
    /// Position, m, ENU about home.
    pub position_enu: V3,
    /// Velocity, m/s, ENU.
    pub velocity_enu: V3,
    /// Euler angles (φ, θ, ψ), rad, ENU/FLU convention.
    pub euler: V3,
    /// Euler-angle rates (φ̇, θ̇, ψ̇), rad/s.
    pub euler_rate: V3,
    /// Active flight mode.
    pub mode: FlightMode,
    /// Mode the user asked for (differs from `mode` while degraded).
    pub intended_mode: FlightMode,
    /// Motors armed.
    pub armed: bool,
    /// On the ground (landed or not yet taken off).
    pub landed: bool,
    /// A failsafe is active (RC lost, position lost): HEARTBEAT reports MAV_STATE_CRITICAL.
    pub failsafe: bool,
    /// A horizontal position fix is available (GPS_RAW_INT fix type, SYS_STATUS health).
    pub position_valid: bool,
    /// An altitude estimate is available.
    pub altitude_valid: bool,
    /// Collective thrust as a fraction of the maximum, 0..1 (VFR_HUD throttle).
    pub throttle: f64,
    /// Index of the active mission item.
    pub mission_index: u16,
    /// The mission has been completed.
    pub mission_complete: bool,
    /// Home, the origin of the local frame.
    pub home: GeoPoint,
    /// The ground station's last mode request as a PX4 mode (AUTO sub-mode or hold), if any:
    /// HEARTBEAT names it while the controller flies it (see [`Px4Mode::reported`]).
    pub task: Option<Px4Mode>,
    /// The battery, if simulated (`[battery] enabled`): BATTERY_STATUS and SYS_STATUS.
    pub battery: Option<BatterySnapshot>,
    /// Why the vehicle cannot be armed now (PX4's pre-arm checks: position fix, altitude
    /// estimate, battery), `None` when it can: SYS_STATUS's PREARM_CHECK health bit, and the
    /// reason an arm command is refused with.
    pub prearm_failure: Option<&'static str>,
}

/// The battery as the link reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatterySnapshot {
    /// Terminal voltage, V.
    pub voltage_v: f64,
    /// Current, A.
    pub current_a: f64,
    /// Remaining charge, 0..1.
    pub remaining: f64,
    /// Charge drawn since start, Ah.
    pub consumed_ah: f64,
    /// Cells in series.
    pub cells: u32,
    /// Warning level: 0 ok, 1 low, 2 critical, 3 emergency (PX4's `battery_status.warning`).
    pub warning: u8,
}

impl Default for VehicleSnapshot {
    /// At rest on the ground at [`GeoPoint::DEFAULT_HOME`], disarmed, in manual mode.
    fn default() -> Self {
        Self {
            time_s: 0.0,
            position_enu: [0.0; 3],
            velocity_enu: [0.0; 3],
            euler: [0.0; 3],
            euler_rate: [0.0; 3],
            mode: FlightMode::Manual,
            intended_mode: FlightMode::Manual,
            armed: false,
            landed: true,
            failsafe: false,
            position_valid: true,
            altitude_valid: true,
            throttle: 0.0,
            mission_index: 0,
            mission_complete: false,
            home: GeoPoint::DEFAULT_HOME,
            task: None,
            battery: None,
            prearm_failure: None,
        }
    }
}

/// Message rates, Hz (0 turns a stream off). Defaults: heartbeat 1 Hz (MAVLink's rule),
/// attitude 25 Hz and positions 10 Hz (the minimum of 20 and 10 Hz, PX4's "normal"
/// stream rates are similar), the rest at 1–5 Hz as PX4's normal mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamRates {
    /// HEARTBEAT.
    pub heartbeat_hz: f64,
    /// SYS_STATUS.
    pub sys_status_hz: f64,
    /// ATTITUDE.
    pub attitude_hz: f64,
    /// LOCAL_POSITION_NED.
    pub local_position_hz: f64,
    /// GLOBAL_POSITION_INT.
    pub global_position_hz: f64,
    /// GPS_RAW_INT.
    pub gps_raw_hz: f64,
    /// VFR_HUD.
    pub vfr_hud_hz: f64,
    /// EXTENDED_SYS_STATE.
    pub extended_sys_state_hz: f64,
    /// MISSION_CURRENT (also sent on every change of the active item).
    pub mission_current_hz: f64,
    /// BATTERY_STATUS (only with a simulated battery).
    pub battery_status_hz: f64,
    /// CURRENT_MODE (standard modes protocol; also sent on every change of mode).
    pub current_mode_hz: f64,
}

impl Default for StreamRates {
    fn default() -> Self {
        Self {
            heartbeat_hz: 1.0,
            sys_status_hz: 1.0,
            attitude_hz: 25.0,
            local_position_hz: 10.0,
            global_position_hz: 10.0,
            gps_raw_hz: 5.0,
            vfr_hud_hz: 4.0,
            extended_sys_state_hz: 1.0,
            mission_current_hz: 1.0,
            battery_status_hz: 1.0,
            current_mode_hz: 1.0,
        }
    }
}

/// The telemetry streams, in the order they are scheduled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stream {
    Heartbeat,
    SysStatus,
    Attitude,
    LocalPosition,
    GlobalPosition,
    GpsRaw,
    VfrHud,
    ExtendedSysState,
    MissionCurrent,
    BatteryStatus,
    CurrentMode,
}

impl Stream {
    pub(crate) const ALL: [Stream; 11] = [
        Stream::Heartbeat,
        Stream::SysStatus,
        Stream::Attitude,
        Stream::LocalPosition,
        Stream::GlobalPosition,
        Stream::GpsRaw,
        Stream::VfrHud,
        Stream::ExtendedSysState,
        Stream::MissionCurrent,
        Stream::BatteryStatus,
        Stream::CurrentMode,
    ];

    /// The MAVLink message id the stream sends.
    pub(crate) fn message_id(self) -> u32 {
        use mavlink::{dialects::common::*, MessageData};
        match self {
            Stream::Heartbeat => HEARTBEAT_DATA::ID,
            Stream::SysStatus => SYS_STATUS_DATA::ID,
            Stream::Attitude => ATTITUDE_DATA::ID,
            Stream::LocalPosition => LOCAL_POSITION_NED_DATA::ID,
            Stream::GlobalPosition => GLOBAL_POSITION_INT_DATA::ID,
            Stream::GpsRaw => GPS_RAW_INT_DATA::ID,
            Stream::VfrHud => VFR_HUD_DATA::ID,
            Stream::ExtendedSysState => EXTENDED_SYS_STATE_DATA::ID,
            Stream::MissionCurrent => MISSION_CURRENT_DATA::ID,
            Stream::BatteryStatus => BATTERY_STATUS_DATA::ID,
            Stream::CurrentMode => CURRENT_MODE_DATA::ID,
        }
    }

    /// The configured rate of the stream, Hz.
    pub(crate) fn rate(self, r: &StreamRates) -> f64 {
        match self {
            Stream::Heartbeat => r.heartbeat_hz,
            Stream::SysStatus => r.sys_status_hz,
            Stream::Attitude => r.attitude_hz,
            Stream::LocalPosition => r.local_position_hz,
            Stream::GlobalPosition => r.global_position_hz,
            Stream::GpsRaw => r.gps_raw_hz,
            Stream::VfrHud => r.vfr_hud_hz,
            Stream::ExtendedSysState => r.extended_sys_state_hz,
            Stream::MissionCurrent => r.mission_current_hz,
            Stream::BatteryStatus => r.battery_status_hz,
            Stream::CurrentMode => r.current_mode_hz,
        }
    }
}

/// Highest rate SET_MESSAGE_INTERVAL may set, Hz. Documented choice: 100 Hz, the link's tick
/// rate (`session::TICK_S`): a faster stream could not be sent any faster.
pub const MAX_STREAM_HZ: f64 = 100.0;

fn period_of(hz: f64) -> u64 {
    if hz.is_finite() && hz > 0.0 {
        (1e6 / hz).round().max(1.0) as u64
    } else {
        0
    }
}

/// Due times of the streams in integer microseconds of simulated time (no drift).
#[derive(Clone, Debug)]
pub(crate) struct Scheduler {
    period_us: [u64; Stream::ALL.len()],
    next_us: [u64; Stream::ALL.len()],
}

impl Scheduler {
    pub(crate) fn new(rates: &StreamRates) -> Self {
        let mut period_us = [0u64; Stream::ALL.len()];
        for (i, s) in Stream::ALL.iter().enumerate() {
            period_us[i] = period_of(s.rate(rates));
        }
        Self {
            period_us,
            next_us: [0; Stream::ALL.len()],
        }
    }

    /// Sets one stream's rate (Hz, 0 = off; at most [`MAX_STREAM_HZ`]) from `now_us` on
    /// (SET_MESSAGE_INTERVAL).
    pub(crate) fn set_rate(&mut self, stream: Stream, hz: f64, now_us: u64) {
        if let Some(i) = Stream::ALL.iter().position(|s| *s == stream) {
            self.period_us[i] = period_of(hz.min(MAX_STREAM_HZ));
            self.next_us[i] = now_us;
        }
    }

    /// The stream's period, µs (0: off).
    pub(crate) fn period_us(&self, stream: Stream) -> u64 {
        Stream::ALL
            .iter()
            .position(|s| *s == stream)
            .map_or(0, |i| self.period_us[i])
    }

    /// Calls `f` for each stream due at `now_us`, and schedules its next time. A stream that
    /// fell behind by more than one period (a paused simulation) restarts from now instead of
    /// sending a burst.
    pub(crate) fn due(&mut self, now_us: u64, mut f: impl FnMut(Stream)) {
        for (i, s) in Stream::ALL.iter().enumerate() {
            let p = self.period_us[i];
            if p == 0 || now_us < self.next_us[i] {
                continue;
            }
            f(*s);
            self.next_us[i] += p;
            if self.next_us[i] <= now_us {
                self.next_us[i] = now_us + p;
            }
        }
    }
}

/// MAVLink base mode flags of a mode: always CUSTOM_MODE_ENABLED (custom_mode carries
/// [`FlightMode::number`]), SAFETY_ARMED when armed, and the standard flags that let a generic
/// ground station name the mode: manual and altitude are MANUAL_INPUT + STABILIZE, GPS fixed
/// adds GUIDED, autonomous is STABILIZE + GUIDED + AUTO.
pub fn base_mode(mode: FlightMode, armed: bool) -> MavModeFlag {
    let mut f = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        | MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
    f |= match mode {
        FlightMode::Manual | FlightMode::Altitude => {
            MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        }
        FlightMode::GpsFixed => {
            MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
                | MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED
        }
        FlightMode::Autonomous => {
            MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED | MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED
        }
    };
    if armed {
        f |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    f
}

fn time_boot_ms(s: &VehicleSnapshot) -> u32 {
    (s.time_s.max(0.0) * 1000.0) as u32
}

fn sat_i16(v: f64) -> i16 {
    if v.is_nan() {
        0
    } else {
        v.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16
    }
}

fn sat_i32(v: f64) -> i32 {
    if v.is_nan() {
        0
    } else {
        v.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
    }
}

fn sat_u16(v: f64) -> u16 {
    if v.is_nan() {
        0
    } else {
        v.round().clamp(0.0, u16::MAX as f64) as u16
    }
}

/// HEARTBEAT: quadrotor, autopilot PX4 (so that ground stations decode the mode), base mode
/// flags, custom mode = the PX4 mode (see [`super::px4_mode`]), system status STANDBY (disarmed), ACTIVE (armed) or CRITICAL (failsafe).
pub fn heartbeat(s: &VehicleSnapshot) -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: Px4Mode::reported(s.mode, s.task).custom_mode(),
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_PX4,
        base_mode: base_mode(s.mode, s.armed),
        system_status: if s.failsafe {
            MavState::MAV_STATE_CRITICAL
        } else if s.armed {
            MavState::MAV_STATE_ACTIVE
        } else {
            MavState::MAV_STATE_STANDBY
        },
        mavlink_version: 3,
    })
}

/// SYS_STATUS: the simulated sensors and controllers present, enabled and healthy, as
/// MAVSDK's health checks read them: gyro, accelerometer, magnetometer always healthy (simulated,
/// nothing to calibrate); GPS healthy with a position fix, barometer with an altitude estimate;
/// battery healthy above the critical level; PREARM_CHECK healthy when the vehicle can be armed
/// ([`VehicleSnapshot::prearm_failure`] is `None`). Battery voltage (mV), current (cA) and
/// remaining (%) from the simulated pack, or unknown (UINT16_MAX, −1, −1) without one;
/// `drop_rate_comm` in 0.01 % of received frames rejected.
pub fn sys_status(s: &VehicleSnapshot, rejected_fraction: f64) -> MavMessage {
    use MavSysStatusSensor as S;
    let mut present = S::MAV_SYS_STATUS_SENSOR_3D_GYRO
        | S::MAV_SYS_STATUS_SENSOR_3D_ACCEL
        | S::MAV_SYS_STATUS_SENSOR_3D_MAG
        | S::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
        | S::MAV_SYS_STATUS_SENSOR_GPS
        | S::MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
        | S::MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
        | S::MAV_SYS_STATUS_SENSOR_YAW_POSITION
        | S::MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
        | S::MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
        | S::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        | S::MAV_SYS_STATUS_AHRS
        | S::MAV_SYS_STATUS_PREARM_CHECK;
    if s.battery.is_some() {
        present |= S::MAV_SYS_STATUS_SENSOR_BATTERY;
    }
    let mut health = present;
    if !s.position_valid {
        health.remove(S::MAV_SYS_STATUS_SENSOR_GPS);
    }
    if !s.altitude_valid {
        health.remove(S::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE);
    }
    if s.battery.is_some_and(|b| b.warning >= 2) {
        health.remove(S::MAV_SYS_STATUS_SENSOR_BATTERY);
    }
    if s.prearm_failure.is_some() {
        health.remove(S::MAV_SYS_STATUS_PREARM_CHECK);
    }
    let (voltage, current, remaining) = match &s.battery {
        Some(b) => (
            sat_u16(b.voltage_v * 1000.0).min(u16::MAX - 1),
            sat_i16(b.current_a * 100.0),
            battery_percent(b.remaining),
        ),
        None => (u16::MAX, -1, -1),
    };
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: present,
        onboard_control_sensors_enabled: present,
        onboard_control_sensors_health: health,
        load: 0,
        voltage_battery: voltage,
        current_battery: current,
        drop_rate_comm: sat_u16(rejected_fraction * 10_000.0),
        errors_comm: 0,
        errors_count1: 0,
        errors_count2: 0,
        errors_count3: 0,
        errors_count4: 0,
        battery_remaining: remaining,
        onboard_control_sensors_present_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_enabled_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_health_extended: MavSysStatusSensorExtended::empty(),
    })
}

/// Remaining charge 0..1 as MAVLink's whole percent 0..100.
fn battery_percent(remaining: f64) -> i8 {
    if remaining.is_nan() {
        -1
    } else {
        (remaining * 100.0).round().clamp(0.0, 100.0) as i8
    }
}

/// BATTERY_STATUS of the simulated pack (id 0, a LiPo for all flight systems): per-cell
/// voltages (mV; the pack's voltage split evenly, PX4 also reports cells so when it measures
/// only the pack), current (cA), charge consumed (mAh), remaining (%), charge state from the
/// warning level. `None` without a battery.
pub fn battery_status(s: &VehicleSnapshot) -> Option<MavMessage> {
    let b = s.battery?;
    let mut voltages = [u16::MAX; 10];
    let mut voltages_ext = [0u16; 4];
    let cells = b.cells.max(1) as usize;
    let cell_mv = sat_u16(b.voltage_v / cells as f64 * 1000.0).min(u16::MAX - 1);
    for v in voltages.iter_mut().take(cells.min(10)) {
        *v = cell_mv;
    }
    for v in voltages_ext
        .iter_mut()
        .take(cells.saturating_sub(10).min(4))
    {
        *v = cell_mv;
    }
    let charge_state = match b.warning {
        0 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_OK,
        1 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_LOW,
        2 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_CRITICAL,
        _ => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_EMERGENCY,
    };
    Some(MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
        current_consumed: sat_i32(b.consumed_ah * 1000.0),
        energy_consumed: -1,
        temperature: i16::MAX,
        voltages,
        current_battery: sat_i16(b.current_a * 100.0),
        id: 0,
        battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
        mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
        battery_remaining: battery_percent(b.remaining),
        time_remaining: 0,
        charge_state,
        voltages_ext,
        mode: MavBatteryMode::MAV_BATTERY_MODE_UNKNOWN,
        fault_bitmask: MavBatteryFault::empty(),
    }))
}

/// The MAV_STANDARD_MODE of a mode ([`Px4Mode::standard_mode`]).
fn standard_mode(m: Px4Mode) -> mavlink::dialects::common::MavStandardMode {
    use mavlink::dialects::common::MavStandardMode as S;
    match m.standard_mode() {
        1 => S::MAV_STANDARD_MODE_POSITION_HOLD,
        4 => S::MAV_STANDARD_MODE_ALTITUDE_HOLD,
        5 => S::MAV_STANDARD_MODE_SAFE_RECOVERY,
        6 => S::MAV_STANDARD_MODE_MISSION,
        7 => S::MAV_STANDARD_MODE_LAND,
        8 => S::MAV_STANDARD_MODE_TAKEOFF,
        _ => S::MAV_STANDARD_MODE_NON_STANDARD,
    }
}

/// CURRENT_MODE (standard modes protocol): the reported mode's custom_mode and standard mode,
/// and the mode the user asked for (differs while degraded).
pub fn current_mode(s: &VehicleSnapshot) -> MavMessage {
    let mode = Px4Mode::reported(s.mode, s.task);
    let intended = Px4Mode::reported(s.intended_mode, s.task);
    MavMessage::CURRENT_MODE(CURRENT_MODE_DATA {
        custom_mode: mode.custom_mode(),
        intended_custom_mode: intended.custom_mode(),
        standard_mode: standard_mode(mode),
    })
}

/// AVAILABLE_MODES of mode `index` (0-based) of [`Px4Mode::ALL`]: its 1-based index, the
/// count, its custom_mode, standard mode, PX4 name, and AUTO_MODE for the AUTO modes.
pub fn available_mode(index: usize) -> MavMessage {
    use mavlink::dialects::common::{MavModeProperty, AVAILABLE_MODES_DATA};
    let m = Px4Mode::ALL[index.min(Px4Mode::ALL.len() - 1)];
    MavMessage::AVAILABLE_MODES(AVAILABLE_MODES_DATA {
        custom_mode: m.custom_mode(),
        properties: if m.is_auto() {
            MavModeProperty::MAV_MODE_PROPERTY_AUTO_MODE
        } else {
            MavModeProperty::empty()
        },
        number_modes: Px4Mode::ALL.len() as u8,
        mode_index: index as u8 + 1,
        standard_mode: standard_mode(m),
        mode_name: m.name().into(),
    })
}

/// ATTITUDE: NED/FRD Euler angles (rad) and FRD body rates (rad/s).
pub fn attitude(s: &VehicleSnapshot) -> MavMessage {
    let e = frames::euler_enu_to_ned(s.euler);
    let w = frames::body_rates_frd(s.euler, s.euler_rate);
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: time_boot_ms(s),
        roll: e[0] as f32,
        pitch: e[1] as f32,
        yaw: e[2] as f32,
        rollspeed: w[0] as f32,
        pitchspeed: w[1] as f32,
        yawspeed: w[2] as f32,
    })
}

/// LOCAL_POSITION_NED: position (m) and velocity (m/s) in NED about home.
pub fn local_position(s: &VehicleSnapshot) -> MavMessage {
    let p = frames::enu_to_ned(s.position_enu);
    let v = frames::enu_to_ned(s.velocity_enu);
    MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: time_boot_ms(s),
        x: p[0] as f32,
        y: p[1] as f32,
        z: p[2] as f32,
        vx: v[0] as f32,
        vy: v[1] as f32,
        vz: v[2] as f32,
    })
}

/// GLOBAL_POSITION_INT: WGS84 position (degE7, mm AMSL), altitude above home (mm), NED
/// velocity (cm/s) and heading (cdeg).
pub fn global_position(s: &VehicleSnapshot, local: &LocalFrame) -> MavMessage {
    let g = local.to_geodetic(s.position_enu);
    let v = frames::enu_to_ned(s.velocity_enu);
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: time_boot_ms(s),
        lat: frames::deg_to_e7(g.lat_deg),
        lon: frames::deg_to_e7(g.lon_deg),
        alt: sat_i32(g.alt_m * 1000.0),
        relative_alt: sat_i32((g.alt_m - local.home().alt_m) * 1000.0),
        vx: sat_i16(v[0] * 100.0),
        vy: sat_i16(v[1] * 100.0),
        vz: sat_i16(v[2] * 100.0),
        hdg: sat_u16(frames::compass_deg(s.euler[2]) * 100.0).min(35_999),
    })
}

fn ground_speed(s: &VehicleSnapshot) -> f64 {
    s.velocity_enu[0].hypot(s.velocity_enu[1])
}

/// GPS_RAW_INT: a simulated 3D fix (12 satellites, 1 m accuracy) while the position is valid,
/// NO_FIX otherwise; ground speed (cm/s) and course over ground (cdeg, unknown below 0.1 m/s).
pub fn gps_raw(s: &VehicleSnapshot, local: &LocalFrame) -> MavMessage {
    let g = local.to_geodetic(s.position_enu);
    let speed = ground_speed(s);
    let cog = if speed > 0.1 {
        let course_enu = s.velocity_enu[1].atan2(s.velocity_enu[0]);
        sat_u16(frames::compass_deg(course_enu) * 100.0).min(35_999)
    } else {
        u16::MAX
    };
    let valid = s.position_valid;
    MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
        time_usec: (s.time_s.max(0.0) * 1e6) as u64,
        lat: if valid {
            frames::deg_to_e7(g.lat_deg)
        } else {
            0
        },
        lon: if valid {
            frames::deg_to_e7(g.lon_deg)
        } else {
            0
        },
        alt: if valid { sat_i32(g.alt_m * 1000.0) } else { 0 },
        eph: if valid { 100 } else { u16::MAX },
        epv: if valid { 150 } else { u16::MAX },
        vel: if valid {
            sat_u16(speed * 100.0)
        } else {
            u16::MAX
        },
        cog: if valid { cog } else { u16::MAX },
        fix_type: if valid {
            GpsFixType::GPS_FIX_TYPE_3D_FIX
        } else {
            GpsFixType::GPS_FIX_TYPE_NO_FIX
        },
        satellites_visible: if valid { 12 } else { 0 },
        alt_ellipsoid: if valid { sat_i32(g.alt_m * 1000.0) } else { 0 },
        h_acc: if valid { 1000 } else { 0 },
        v_acc: if valid { 1500 } else { 0 },
        vel_acc: if valid { 100 } else { 0 },
        hdg_acc: 0,
        yaw: 0,
    })
}

/// VFR_HUD: air speed (= ground speed: no wind estimate), ground speed (m/s), AMSL altitude
/// (m), climb rate (m/s), heading (deg), throttle (%).
pub fn vfr_hud(s: &VehicleSnapshot, local: &LocalFrame) -> MavMessage {
    let speed = ground_speed(s) as f32;
    let alt = local.to_geodetic(s.position_enu).alt_m;
    MavMessage::VFR_HUD(VFR_HUD_DATA {
        airspeed: speed,
        groundspeed: speed,
        alt: alt as f32,
        climb: s.velocity_enu[2] as f32,
        heading: (frames::compass_deg(s.euler[2]).round() as i16) % 360,
        throttle: sat_u16(s.throttle.clamp(0.0, 1.0) * 100.0),
    })
}

/// EXTENDED_SYS_STATE: not a VTOL; on the ground or in the air.
pub fn extended_sys_state(s: &VehicleSnapshot) -> MavMessage {
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state: if s.landed {
            MavLandedState::MAV_LANDED_STATE_ON_GROUND
        } else {
            MavLandedState::MAV_LANDED_STATE_IN_AIR
        },
    })
}

/// MISSION_CURRENT: the active item, the mission size and its state.
pub fn mission_current(s: &VehicleSnapshot, total: u16) -> MavMessage {
    let state = if total == 0 {
        MissionState::MISSION_STATE_NO_MISSION
    } else if s.mission_complete {
        MissionState::MISSION_STATE_COMPLETE
    } else if s.mode == FlightMode::Autonomous && s.armed {
        MissionState::MISSION_STATE_ACTIVE
    } else {
        MissionState::MISSION_STATE_NOT_STARTED
    };
    MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
        seq: s.mission_index,
        total,
        mission_state: state,
        mission_mode: (s.mode == FlightMode::Autonomous) as u8,
        mission_id: 0,
        fence_id: 0,
        rally_points_id: 0,
    })
}

/// HOME_POSITION: home (degE7, mm AMSL) at the local origin.
pub fn home_position(s: &VehicleSnapshot) -> MavMessage {
    MavMessage::HOME_POSITION(HOME_POSITION_DATA {
        latitude: frames::deg_to_e7(s.home.lat_deg),
        longitude: frames::deg_to_e7(s.home.lon_deg),
        altitude: sat_i32(s.home.alt_m * 1000.0),
        x: 0.0,
        y: 0.0,
        z: 0.0,
        q: [1.0, 0.0, 0.0, 0.0],
        approach_x: 0.0,
        approach_y: 0.0,
        approach_z: 0.0,
        time_usec: (s.time_s.max(0.0) * 1e6) as u64,
    })
}

/// GPS_GLOBAL_ORIGIN: home, the origin of the local frame.
pub fn gps_global_origin(s: &VehicleSnapshot) -> MavMessage {
    MavMessage::GPS_GLOBAL_ORIGIN(mavlink::dialects::common::GPS_GLOBAL_ORIGIN_DATA {
        latitude: frames::deg_to_e7(s.home.lat_deg),
        longitude: frames::deg_to_e7(s.home.lon_deg),
        altitude: sat_i32(s.home.alt_m * 1000.0),
        time_usec: (s.time_s.max(0.0) * 1e6) as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local() -> LocalFrame {
        LocalFrame::new(GeoPoint::DEFAULT_HOME).unwrap()
    }

    #[test]
    fn heartbeat_carries_mode_number_and_armed_flag() {
        let mut s = VehicleSnapshot {
            mode: FlightMode::GpsFixed,
            ..Default::default()
        };
        let MavMessage::HEARTBEAT(h) = heartbeat(&s) else {
            panic!()
        };
        assert_eq!(h.custom_mode, Px4Mode::Posctl.custom_mode());
        assert_eq!(h.mavtype, MavType::MAV_TYPE_QUADROTOR);
        assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_PX4);
        assert!(h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED));
        assert!(!h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED));
        assert_eq!(h.system_status, MavState::MAV_STATE_STANDBY);
        s.armed = true;
        let MavMessage::HEARTBEAT(h) = heartbeat(&s) else {
            panic!()
        };
        assert!(h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED));
        assert_eq!(h.system_status, MavState::MAV_STATE_ACTIVE);
        s.failsafe = true;
        let MavMessage::HEARTBEAT(h) = heartbeat(&s) else {
            panic!()
        };
        assert_eq!(h.system_status, MavState::MAV_STATE_CRITICAL);
    }

    #[test]
    fn every_mode_has_distinct_flags() {
        let flags: Vec<u8> = FlightMode::ALL
            .iter()
            .map(|m| base_mode(*m, false).bits())
            .collect();
        assert!(base_mode(FlightMode::Autonomous, false)
            .contains(MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED));
        // Manual and altitude share the standard flags; custom_mode tells them apart.
        assert_eq!(flags[0], flags[1]);
        assert_ne!(flags[1], flags[2]);
        assert_ne!(flags[2], flags[3]);
    }

    #[test]
    fn positions_are_ned_and_global() {
        let s = VehicleSnapshot {
            position_enu: [3.0, 4.0, 10.0],
            velocity_enu: [1.0, 2.0, 0.5],
            euler: [0.1, 0.2, 0.0],
            ..Default::default()
        };
        let MavMessage::LOCAL_POSITION_NED(p) = local_position(&s) else {
            panic!()
        };
        assert_eq!(
            [p.x, p.y, p.z, p.vx, p.vy, p.vz],
            [4.0, 3.0, -10.0, 2.0, 1.0, -0.5]
        );
        let MavMessage::GLOBAL_POSITION_INT(g) = global_position(&s, &local()) else {
            panic!()
        };
        assert!((g.relative_alt - 10_000).abs() <= 1, "{}", g.relative_alt);
        assert!((g.alt - 498_000).abs() <= 1);
        assert_eq!((g.vx, g.vy, g.vz), (200, 100, -50));
        assert_eq!(g.hdg, 9_000, "facing east");
        assert!(g.lat > frames::deg_to_e7(GeoPoint::DEFAULT_HOME.lat_deg));
        let MavMessage::ATTITUDE(a) = attitude(&s) else {
            panic!()
        };
        assert!((a.roll - 0.1).abs() < 1e-6 && (a.pitch + 0.2).abs() < 1e-6);
        assert!((a.yaw - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        let MavMessage::VFR_HUD(v) = vfr_hud(&s, &local()) else {
            panic!()
        };
        assert_eq!(v.heading, 90);
        assert!((v.climb - 0.5).abs() < 1e-6);
        let MavMessage::GPS_RAW_INT(r) = gps_raw(&s, &local()) else {
            panic!()
        };
        assert_eq!(r.fix_type, GpsFixType::GPS_FIX_TYPE_3D_FIX);
        // Velocity (1, 2) ENU: course atan2(east 1, north 2) = 26.57° from north.
        assert!((r.cog as f64 - 2657.0).abs() <= 1.0, "{}", r.cog);
    }

    #[test]
    fn lost_fix_shows_in_gps_and_health() {
        let s = VehicleSnapshot {
            position_valid: false,
            ..Default::default()
        };
        let MavMessage::GPS_RAW_INT(r) = gps_raw(&s, &local()) else {
            panic!()
        };
        assert_eq!(r.fix_type, GpsFixType::GPS_FIX_TYPE_NO_FIX);
        let MavMessage::SYS_STATUS(st) = sys_status(&s, 0.0) else {
            panic!()
        };
        assert!(!st
            .onboard_control_sensors_health
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS));
    }

    #[test]
    fn scheduler_meets_rates_without_drift() {
        let mut sch = Scheduler::new(&StreamRates::default());
        let mut counts = [0usize; Stream::ALL.len()];
        // 10 s of ticks at 100 Hz.
        for k in 0..1000u64 {
            sch.due(k * 10_000, |s| {
                counts[Stream::ALL.iter().position(|x| *x == s).unwrap()] += 1
            });
        }
        assert_eq!(counts[0], 10, "heartbeat 1 Hz");
        assert_eq!(counts[2], 250, "attitude 25 Hz");
        assert_eq!(counts[3], 100, "local position 10 Hz");
        assert_eq!(counts[4], 100, "global position 10 Hz");
    }

    #[test]
    fn scheduler_does_not_burst_after_a_pause() {
        let mut sch = Scheduler::new(&StreamRates::default());
        let mut n = 0;
        sch.due(0, |_| n += 1);
        n = 0;
        sch.due(60_000_000, |s| {
            if s == Stream::Attitude {
                n += 1
            }
        });
        assert_eq!(n, 1);
    }
}
