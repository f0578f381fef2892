//! The topics written: PX4's uORB names, field names and types (a subset of the fields of
//! PX4's `msg/*.msg`, v1.14, in PX4's units and frames), and how often each is logged.
//!
//! The intervals follow PX4's default logger profile (`logged_topics.cpp`, `SDLOG_PROFILE`
//! default plus its rate-controller bit): body rates, their setpoints, the torque setpoint
//! and the angular acceleration at 250 Hz, attitude and the IMU (`sensor_combined`) at
//! 100 Hz, position, thrust and the rate-controller status at 50 Hz, status, actuators, GPS, barometer,
//! magnetometer, sticks and the filter's status and states at 10 Hz, switches, the mission
//! triplet and the failsafe flags at 5 Hz, the RC receiver (`input_rc`) at 2 Hz. A sensor whose
//! model is on is written at each of its samples instead.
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
/// `vehicle_gps_position`.
pub const GPS_POSITION: TopicId = 14;
/// `sensor_combined`.
pub const SENSOR_COMBINED: TopicId = 15;
/// `vehicle_air_data`.
pub const AIR_DATA: TopicId = 16;
/// `vehicle_magnetometer`.
pub const MAGNETOMETER: TopicId = 17;
/// `vehicle_angular_acceleration`.
pub const ANGULAR_ACCELERATION: TopicId = 18;
/// `manual_control_setpoint`.
pub const MANUAL_CONTROL: TopicId = 19;
/// `manual_control_switches`.
pub const MANUAL_SWITCHES: TopicId = 20;
/// `position_setpoint_triplet`.
pub const SETPOINT_TRIPLET: TopicId = 21;
/// `failsafe_flags`.
pub const FAILSAFE_FLAGS: TopicId = 22;
/// `rate_ctrl_status`.
pub const RATE_CTRL_STATUS: TopicId = 23;
/// `vehicle_local_position_groundtruth` (written when the estimate can differ from the truth).
pub const LOCAL_POSITION_GROUNDTRUTH: TopicId = 24;
/// `vehicle_attitude_groundtruth` (idem).
pub const ATTITUDE_GROUNDTRUTH: TopicId = 25;
/// `vehicle_angular_velocity_groundtruth` (idem).
pub const ANGULAR_VELOCITY_GROUNDTRUTH: TopicId = 26;
/// `sensor_baro`.
pub const SENSOR_BARO: TopicId = 27;
/// `battery_status`.
pub const BATTERY_STATUS: TopicId = 28;
/// `estimator_status` (written with the navigation filter, `[estimator] kind = "ekf"`).
pub const ESTIMATOR_STATUS: TopicId = 29;
/// `input_rc`.
pub const INPUT_RC: TopicId = 30;
/// `estimator_states`.
pub const ESTIMATOR_STATES: TopicId = 31;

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
pub const NESTED: [Format; 2] = [
    Format {
        name: "esc_report",
        fields: &[("uint64_t", "timestamp"), ("int32_t", "esc_rpm")],
    },
    Format {
        name: "position_setpoint",
        fields: &[
            ("uint64_t", "timestamp"),
            ("bool", "valid"),
            ("uint8_t", "type"),
            ("float", "vx"),
            ("float", "vy"),
            ("float", "vz"),
            ("double", "lat"),
            ("double", "lon"),
            ("float", "alt"),
            ("float", "yaw"),
            ("bool", "yaw_valid"),
            ("float", "loiter_radius"),
            ("float", "acceptance_radius"),
            ("float", "cruising_speed"),
        ],
    },
];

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
/// 5 Hz.
const SLOW_US: u64 = 200_000;

/// Every topic, indexed by [`TopicId`].
pub const TOPICS: [Topic; 32] = [
    topic("vehicle_local_position", POSITION_US, LOCAL_POSITION_FIELDS),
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
    topic("vehicle_attitude", ATTITUDE_US, ATTITUDE_FIELDS),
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
    topic("vehicle_angular_velocity", FAST_US, ANGULAR_VELOCITY_FIELDS),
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
        FAST_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "vehicle_thrust_setpoint",
        POSITION_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "actuator_motors",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint16_t", "reversible_flags"),
            ("float[12]", "control"),
        ],
    ),
    topic(
        "actuator_outputs",
        STATUS_US,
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
            // PX4 ≤ v1.13's RC-loss flag (v1.14 moved it to failsafe_flags), which Flight
            // Review's RC-quality plot still reads.
            ("bool", "rc_signal_lost"),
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
    topic(
        "vehicle_gps_position",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint32_t", "device_id"),
            ("int32_t", "lat"),
            ("int32_t", "lon"),
            ("int32_t", "alt"),
            ("int32_t", "alt_ellipsoid"),
            ("float", "s_variance_m_s"),
            ("float", "c_variance_rad"),
            ("uint8_t", "fix_type"),
            ("float", "eph"),
            ("float", "epv"),
            ("float", "hdop"),
            ("float", "vdop"),
            ("int32_t", "noise_per_ms"),
            ("uint16_t", "automatic_gain_control"),
            ("uint8_t", "jamming_state"),
            ("int32_t", "jamming_indicator"),
            ("float", "vel_m_s"),
            ("float", "vel_n_m_s"),
            ("float", "vel_e_m_s"),
            ("float", "vel_d_m_s"),
            ("float", "cog_rad"),
            ("bool", "vel_ned_valid"),
            ("int32_t", "timestamp_time_relative"),
            ("uint64_t", "time_utc_usec"),
            ("uint8_t", "satellites_used"),
            ("float", "heading"),
            ("float", "heading_offset"),
        ],
    ),
    topic(
        "sensor_combined",
        ATTITUDE_US,
        &[
            ("uint64_t", "timestamp"),
            ("float[3]", "gyro_rad"),
            ("uint32_t", "gyro_integral_dt"),
            ("int32_t", "accelerometer_timestamp_relative"),
            ("float[3]", "accelerometer_m_s2"),
            ("uint32_t", "accelerometer_integral_dt"),
            ("uint8_t", "accelerometer_clipping"),
            ("uint8_t", "gyro_clipping"),
            ("uint8_t", "accel_calibration_count"),
            ("uint8_t", "gyro_calibration_count"),
        ],
    ),
    topic(
        "vehicle_air_data",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint32_t", "baro_device_id"),
            ("float", "baro_alt_meter"),
            ("float", "baro_temp_celcius"),
            ("float", "baro_pressure_pa"),
            ("float", "rho"),
            ("uint8_t", "calibration_count"),
        ],
    ),
    topic(
        "vehicle_magnetometer",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint32_t", "device_id"),
            ("float[3]", "magnetometer_ga"),
            ("uint8_t", "calibration_count"),
        ],
    ),
    topic(
        "vehicle_angular_acceleration",
        FAST_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[3]", "xyz"),
        ],
    ),
    topic(
        "manual_control_setpoint",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("bool", "valid"),
            ("uint8_t", "data_source"),
            ("float", "roll"),
            ("float", "pitch"),
            ("float", "yaw"),
            ("float", "throttle"),
            ("float", "flaps"),
            ("float", "aux1"),
            ("float", "aux2"),
            ("float", "aux3"),
            ("float", "aux4"),
            ("float", "aux5"),
            ("float", "aux6"),
            ("bool", "sticks_moving"),
            // The same sticks under PX4 ≤ v1.13's names, which Flight Review's stick plot and
            // 3D view still read: x pitch, y roll, z throttle in [0, 1], r yaw.
            ("float", "x"),
            ("float", "y"),
            ("float", "z"),
            ("float", "r"),
        ],
    ),
    topic(
        "manual_control_switches",
        SLOW_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint8_t", "mode_slot"),
            ("uint8_t", "arm_switch"),
            ("uint8_t", "return_switch"),
            ("uint8_t", "loiter_switch"),
            ("uint8_t", "offboard_switch"),
            ("uint8_t", "kill_switch"),
            ("uint8_t", "gear_switch"),
            ("uint8_t", "transition_switch"),
            ("uint8_t", "photo_switch"),
            ("uint8_t", "video_switch"),
            ("uint32_t", "switch_changes"),
        ],
    ),
    topic(
        "position_setpoint_triplet",
        SLOW_US,
        &[
            ("uint64_t", "timestamp"),
            ("position_setpoint", "previous"),
            ("position_setpoint", "current"),
            ("position_setpoint", "next"),
        ],
    ),
    topic(
        "failsafe_flags",
        SLOW_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint32_t", "mode_req_angular_velocity"),
            ("uint32_t", "mode_req_attitude"),
            ("uint32_t", "mode_req_local_alt"),
            ("uint32_t", "mode_req_local_position"),
            ("uint32_t", "mode_req_global_position"),
            ("uint32_t", "mode_req_mission"),
            ("uint32_t", "mode_req_manual_control"),
            ("bool", "angular_velocity_invalid"),
            ("bool", "attitude_invalid"),
            ("bool", "local_altitude_invalid"),
            ("bool", "local_position_invalid"),
            ("bool", "local_velocity_invalid"),
            ("bool", "global_position_invalid"),
            ("bool", "auto_mission_missing"),
            ("bool", "manual_control_signal_lost"),
            ("bool", "gcs_connection_lost"),
            ("bool", "mission_failure"),
        ],
    ),
    topic(
        "rate_ctrl_status",
        POSITION_US,
        &[
            ("uint64_t", "timestamp"),
            ("float", "rollspeed_integ"),
            ("float", "pitchspeed_integ"),
            ("float", "yawspeed_integ"),
            ("float", "wheel_rate_integ"),
        ],
    ),
    topic(
        "vehicle_local_position_groundtruth",
        POSITION_US,
        LOCAL_POSITION_FIELDS,
    ),
    topic("vehicle_attitude_groundtruth", ATTITUDE_US, ATTITUDE_FIELDS),
    topic(
        "vehicle_angular_velocity_groundtruth",
        FAST_US,
        ANGULAR_VELOCITY_FIELDS,
    ),
    topic(
        "sensor_baro",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint32_t", "device_id"),
            ("float", "pressure"),
            ("float", "temperature"),
            ("uint32_t", "error_count"),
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
    // PX4 `msg/EstimatorStatus.msg` (v1.14), the fields the filter has: the GPS, barometer and
    // magnetometer test ratios, the position accuracies, EKF2's control-mode and
    // solution-status bits, the GPS reset count; 10 Hz.
    topic(
        "estimator_status",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("uint64_t", "control_mode_flags"),
            ("uint32_t", "filter_fault_flags"),
            ("float", "pos_horiz_accuracy"),
            ("float", "pos_vert_accuracy"),
            ("float", "hdg_test_ratio"),
            ("float", "vel_test_ratio"),
            ("float", "pos_test_ratio"),
            ("float", "hgt_test_ratio"),
            ("uint16_t", "solution_status_flags"),
            ("uint8_t", "reset_count_pos_ne"),
            ("float", "time_slip"),
            ("uint8_t", "health_flags"),
            ("uint8_t", "timeout_flags"),
            // Pre-v1.14 fields that Flight Review's main page still reads.
            ("float[3]", "vibe"),
            ("uint16_t", "innovation_check_flags"),
        ],
    ),
    // PX4 `msg/InputRc.msg` (v1.14): the simulated receiver of the pilot's sticks; 2 Hz and
    // on a change of the link.
    topic(
        "input_rc",
        500_000,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_last_signal"),
            ("uint8_t", "channel_count"),
            ("int32_t", "rssi"),
            ("bool", "rc_failsafe"),
            ("bool", "rc_lost"),
            ("uint16_t", "rc_lost_frame_count"),
            ("uint16_t", "rc_total_frame_count"),
            ("uint16_t", "rc_ppm_frame_length"),
            ("uint8_t", "input_source"),
            ("uint16_t[18]", "values"),
            ("int8_t", "link_quality"),
            ("float", "rssi_dbm"),
        ],
    ),
    // PX4 `msg/EstimatorStates.msg` (v1.14): the navigation filter's state in EKF2's 24-slot
    // layout and the diagonal of its covariance; 10 Hz, with the filter.
    topic(
        "estimator_states",
        STATUS_US,
        &[
            ("uint64_t", "timestamp"),
            ("uint64_t", "timestamp_sample"),
            ("float[24]", "states"),
            ("uint8_t", "n_states"),
            ("float[24]", "covariances"),
        ],
    ),
];

/// Fields of `vehicle_local_position` (and its groundtruth twin).
const LOCAL_POSITION_FIELDS: &[(&str, &str)] = &[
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
];

/// Fields of `vehicle_attitude` (and its groundtruth twin).
const ATTITUDE_FIELDS: &[(&str, &str)] = &[
    ("uint64_t", "timestamp"),
    ("uint64_t", "timestamp_sample"),
    ("float[4]", "q"),
];

/// Fields of `vehicle_angular_velocity` (and its groundtruth twin).
const ANGULAR_VELOCITY_FIELDS: &[(&str, &str)] = &[
    ("uint64_t", "timestamp"),
    ("uint64_t", "timestamp_sample"),
    ("float[3]", "xyz"),
];

/// Payload sizes (after the msg_id) of every topic, indexed by [`TopicId`].
pub fn payload_sizes() -> [usize; TOPICS.len()] {
    let mut s = [0; TOPICS.len()];
    for (i, t) in TOPICS.iter().enumerate() {
        s[i] = t.format.size(&NESTED);
    }
    s
}
