//! The topics written: PX4's uORB names, field names and types (a subset of the fields of
//! PX4's `msg/*.msg`, v1.14, in PX4's units and frames), and how often each is logged.
//!
//! The intervals follow the spirit of PX4's default logger profile (`logged_topics.cpp`,
//! `SDLOG_PROFILE` default plus its rate-controller bit): body rates and their setpoints at
//! 250 Hz, attitude, torque, thrust and actuators at 100 Hz, position at 50 Hz, status at 10 Hz.
//! [`LogRates::Full`] logs every row instead.

use super::format::Format;

/// Id (ULog `msg_id`, also the index in [`TOPICS`]) of a topic.
pub type TopicId = u16;

/// `vehicle_local_position`.
pub const LOCAL_POSITION: TopicId = 0;
/// `vehicle_local_position_setpoint`.
pub const LOCAL_POSITION_SETPOINT: TopicId = 1;
/// `vehicle_global_position`.
pub const GLOBAL_POSITION: TopicId = 2;
/// `vehicle_attitude`.
pub const ATTITUDE: TopicId = 3;
/// `vehicle_attitude_setpoint`.
pub const ATTITUDE_SETPOINT: TopicId = 4;
/// `vehicle_angular_velocity`.
pub const ANGULAR_VELOCITY: TopicId = 5;
/// `vehicle_rates_setpoint`.
pub const RATES_SETPOINT: TopicId = 6;
/// `vehicle_torque_setpoint`.
pub const TORQUE_SETPOINT: TopicId = 7;
/// `vehicle_thrust_setpoint`.
pub const THRUST_SETPOINT: TopicId = 8;
/// `actuator_motors`.
pub const ACTUATOR_MOTORS: TopicId = 9;
/// `actuator_outputs`.
pub const ACTUATOR_OUTPUTS: TopicId = 10;
/// `esc_status`.
pub const ESC_STATUS: TopicId = 11;
/// `vehicle_status`.
pub const STATUS: TopicId = 12;
/// `vehicle_land_detected`.
pub const LAND_DETECTED: TopicId = 13;
/// `battery_status`.
pub const BATTERY_STATUS: TopicId = 14;

/// Number of `actuator_outputs.output` slots (PX4's).
pub const ACTUATOR_SLOTS: usize = 16;
/// Number of `actuator_motors.control` slots (PX4's).
pub const MOTOR_SLOTS: usize = 12;
/// Number of `esc_status.esc` slots (PX4 v1.14's).
pub const ESC_SLOTS: usize = 8;

/// A logged topic: its format and its logging interval in PX4's default profile.
#[derive(Clone, Copy, Debug)]
pub struct Topic {
    /// Message format (name and fields).
    pub format: Format,
    /// Interval between samples with [`LogRates::Px4Default`], µs (0: every row).
    pub interval_us: u64,
}

/// How often topics are logged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LogRates {
    /// Each topic at its [`Topic::interval_us`] (PX4's default logger profile); the default.
    #[default]
    Px4Default,
    /// Every topic at every row the sink receives (the `--log-every` rate).
    Full,
}

/// Nested formats (types used inside topics), written as 'F' messages before the topics.
pub const NESTED: [Format; 1] = [Format {
    name: "esc_report",
    fields: &[("uint64_t", "timestamp"), ("int32_t", "esc_rpm")],
}];

const fn topic(
    name: &'static str,
    interval_us: u64,
    fields: &'static [(&'static str, &'static str)],
) -> Topic {
    Topic {
        format: Format { name, fields },
        interval_us,
    }
}

/// 250 Hz.
const FAST_US: u64 = 4_000;
/// 100 Hz.
const ATTITUDE_US: u64 = 10_000;
/// 50 Hz.
const POSITION_US: u64 = 20_000;
/// 10 Hz.
const STATUS_US: u64 = 100_000;

/// Every topic, indexed by [`TopicId`].
pub const TOPICS: [Topic; 15] = [
    topic(
        "vehicle_local_position",
        POSITION_US,
        &[
            ("uint64_t", "timestamp"),
            ("float", "x"),
            ("float", "y"),
            ("float", "z"),
            ("float", "vx"),
            ("float", "vy"),
            ("float", "vz"),
            ("float", "heading"),
            ("double", "ref_lat"),
            ("double", "ref_lon"),
            ("float", "ref_alt"),
            ("uint64_t", "ref_timestamp"),
            ("bool", "xy_valid"),
            ("bool", "z_valid"),
            ("bool", "v_xy_valid"),
            ("bool", "v_z_valid"),
            ("bool", "xy_global"),
            ("bool", "z_global"),
        ],
    ),
    topic(
        "vehicle_local_position_setpoint",
        POSITION_US,
        &[
            ("uint64_t", "timestamp"),
            ("float", "x"),
            ("float", "y"),
            ("float", "z"),
            ("float", "yaw"),
            ("float", "vx"),
            ("float", "vy"),
            ("float", "vz"),
            ("float[3]", "acceleration"),
        ],
    ),
    topic(
        "vehicle_global_position",
        POSITION_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("double", "lat"),
            ("double", "lon"),
            ("float", "alt"),
        ],
    ),
    topic(
        "vehicle_attitude",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[4]", "q"),
        ],
    ),
    topic(
        "vehicle_attitude_setpoint",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("float", "roll_body"),
            ("float", "pitch_body"),
            ("float", "yaw_body"),
            ("float", "yaw_sp_move_rate"),
            ("float[4]", "q_d"),
            ("float[3]", "thrust_body"),
        ],
    ),
    topic(
        "vehicle_angular_velocity",
        FAST_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "vehicle_rates_setpoint",
        FAST_US,
        &[
            ("uint64_t", "timestamp"),
            ("float", "roll"),
            ("float", "pitch"),
            ("float", "yaw"),
            ("float[3]", "thrust_body"),
        ],
    ),
    topic(
        "vehicle_torque_setpoint",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "vehicle_thrust_setpoint",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "actuator_motors",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint16_t", "reversible_flags"),
            ("float[12]", "control"),
        ],
    ),
    topic(
        "actuator_outputs",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint32_t", "noutputs"),
            ("float[16]", "output"),
        ],
    ),
    topic(
        "esc_status",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint16_t", "counter"),
            ("uint8_t", "esc_count"),
            ("uint8_t", "esc_connectiontype"),
            ("uint8_t", "esc_online_flags"),
            ("uint8_t", "esc_armed_flags"),
            ("esc_report[8]", "esc"),
        ],
    ),
    topic(
        "vehicle_status",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "nav_state_timestamp"),
            ("uint8_t", "nav_state"),
            ("uint8_t", "nav_state_user_intention"),
            ("uint8_t", "arming_state"),
            ("uint8_t", "vehicle_type"),
            ("bool", "failsafe"),
            ("bool", "failsafe_and_user_took_over"),
            ("bool", "is_vtol"),
            ("bool", "is_vtol_tailsitter"),
            ("bool", "in_transition_mode"),
            ("bool", "in_transition_to_fw"),
            ("uint8_t", "system_type"),
        ],
    ),
    topic(
        "vehicle_land_detected",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("bool", "landed"),
            ("bool", "ground_contact"),
        ],
    ),
    // PX4 `msg/BatteryStatus.msg` (v1.14/v1.15, with the filtered voltage and current that
    // Flight Review's power plot reads), the fields the simulated pack has; 1 Hz.
    topic(
        "battery_status",
        1_000_000,
        &[
            ("uint64_t", "timestamp"),
            ("bool", "connected"),
            ("float", "voltage_v"),
            ("float", "voltage_filtered_v"),
            ("float", "current_a"),
            ("float", "current_filtered_a"),
            ("float", "current_average_a"),
            ("float", "discharged_mah"),
            ("float", "remaining"),
            ("float", "temperature"),
            ("uint8_t", "cell_count"),
            ("uint8_t", "source"),
            ("uint8_t", "id"),
            ("uint8_t", "warning"),
        ],
    ),
];

/// Payload sizes (after the msg_id) of every topic, indexed by [`TopicId`].
pub fn payload_sizes() -> [usize; TOPICS.len()] {
    let mut s = [0; TOPICS.len()];
    for (i, t) in TOPICS.iter().enumerate() {
        s[i] = t.format.size(&NESTED);
    }
    s
}
