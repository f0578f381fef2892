//! The default scenario written out in full, with a comment on every field.
//!
//! The scenario is serialised with `toml` (which keeps the declaration order of the fields), then
//! each `key = value` line gets the comment of its field path from [`COMMENTS`] on the line
//! above, with the field's default (the value it takes when left out). A field of an array of
//! tables (`[[pilot]]`, ...) is commented at its first occurrence only.

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;

use super::schema::{MissionItemSpec, Scenario};
use crate::pilot::StickKeyframe;
use crate::schedule::ModeRequest;

/// Comment of each field, by path with array indices dropped (`pilot.t_s`, `wind.velocity`).
pub(crate) const COMMENTS: &[(&str, &str)] = &[
    ("name", "Name of the scenario (names the output folder out/<name>/): A-Z a-z 0-9 _ - ., at most 64 characters. Default: the file's stem (else \"scenario\")"),
    // [vehicle]: the model crate's Params.
    ("vehicle", "The plant's TRUE physical parameters (the controller has its own nominal ones below). Table I of the paper, plus documented choices for what it omits"),
    ("vehicle.mass", "Mass m, kg (Table I)"),
    ("vehicle.arm_length", "Arm length d, centre of mass to rotor shaft, m (Table I)"),
    ("vehicle.ixx", "Moment of inertia I_x, kg m² (Table I)"),
    ("vehicle.iyy", "Moment of inertia I_y, kg m² (Table I)"),
    ("vehicle.izz", "Moment of inertia I_z, kg m² (Table I)"),
    ("vehicle.rotor_inertia", "Rotor inertia J (gyroscopic term), kg m² (Table I)"),
    ("vehicle.thrust_coeff", "Thrust factor b of F_i = b ω_i², N s²/rad² (Table I)"),
    ("vehicle.torque_coeff", "Reaction-torque factor c of c ω_i², N m s²/rad² (Table I)"),
    ("vehicle.gravity", "Gravity g, m/s², along world −z (Table I)"),
    ("vehicle.omega_min", "Lowest rotor speed ω_min, rad/s (idle of armed motors; documented choice)"),
    ("vehicle.omega_max", "Highest rotor speed ω_max, rad/s; the rotor force limit is b ω_max² (documented choice: thrust-to-weight ≈ 2.36)"),
    ("vehicle.motor_natural_freq", "Natural frequency ω_n of the second-order motor response, rad/s (documented choice)"),
    ("vehicle.motor_damping", "Damping ratio ζ of the motor response (documented choice: critically damped)"),
    ("vehicle.air_density", "Air density ρ of the drag ½ρC W|W|, kg/m³ (ISA sea level)"),
    ("vehicle.drag_coeff", "Translational drag C_x, C_y, C_z (drag coefficient times area), m², world axes"),
    ("vehicle.rotational_drag_coeff", "Rotational drag C_p, C_q, C_r of ½ρC_rot Ω|Ω|, m⁵, body axes"),
    ("vehicle.max_touchdown_speed", "Largest ground-contact speed that is a landing, m/s; faster is a crash"),
    // [controller]
    ("controller", "The controller's configuration (its nominal view of the vehicle, gains, limits)"),
    ("controller.nominal", "What the controller believes of the vehicle (Table I by default); differs from [vehicle] to study model error"),
    ("controller.nominal.mass", "Nominal mass m, kg"),
    ("controller.nominal.arm_length", "Nominal arm length d, m"),
    ("controller.nominal.ixx", "Nominal inertia I_x, kg m²"),
    ("controller.nominal.iyy", "Nominal inertia I_y, kg m²"),
    ("controller.nominal.izz", "Nominal inertia I_z, kg m²"),
    ("controller.nominal.rotor_inertia", "Nominal rotor inertia J, kg m²"),
    ("controller.nominal.thrust_coeff", "Nominal thrust factor b, N s²/rad²"),
    ("controller.nominal.torque_coeff", "Nominal reaction-torque factor c, N m s²/rad²"),
    ("controller.nominal.gravity", "Gravity g, m/s²"),
    ("controller.nominal.omega_min", "Lowest rotor speed the mixer commands, rad/s"),
    ("controller.nominal.omega_max", "Highest rotor speed the mixer commands, rad/s"),
    ("controller.nominal.motor_natural_freq", "Nominal motor natural frequency ω_n, rad/s, for the predictive and actuator-aware attitude laws (the plant's default)"),
    ("controller.nominal.motor_damping", "Nominal motor damping ratio ζ (the plant's default: critically damped)"),
    ("controller.nominal.drag_accel_coeff", "Drag feed-forward ½ρC/m per axis x, y, z, 1/m (0: drag left to the STA, as the paper)"),
    ("controller.attitude_law", "Attitude law: \"predictive\" (the default: the paper's STA with the nominal motor model inverted on the rotor commands, and fed the σ of an actuator without the lead's residual lag, a Smith predictor on the modelled rotor speeds: no limit cycle with the motors), \"actuator_aware\" (the lead alone) or \"paper\" (eq. 17 as printed, which limit-cycles against the motors' lag)"),
    ("controller.law", "Control law the stack runs: \"sta\" (the paper's super-twisting laws; the default) or \"pid\" (a PX4-style cascaded PID with the gains of [controller.pid], for comparison)"),
    ("controller.pid", "Gains and limits of the PID law (law = \"pid\"), each PX4's default under its PX4 name; rate gains in PX4's normalised torque (1 = the axis' full authority)"),
    ("controller.pid.xy_p", "Horizontal position P gain, (m/s)/m (PX4 MPC_XY_P)"),
    ("controller.pid.z_p", "Vertical position P gain, (m/s)/m (PX4 MPC_Z_P)"),
    ("controller.pid.xy_vel_p", "Horizontal velocity P gain, (m/s²)/(m/s) (PX4 MPC_XY_VEL_P_ACC)"),
    ("controller.pid.xy_vel_i", "Horizontal velocity I gain, (m/s²)/m (PX4 MPC_XY_VEL_I_ACC)"),
    ("controller.pid.xy_vel_d", "Horizontal velocity D gain on the measured acceleration (PX4 MPC_XY_VEL_D_ACC)"),
    ("controller.pid.z_vel_p", "Vertical velocity P gain, (m/s²)/(m/s) (PX4 MPC_Z_VEL_P_ACC)"),
    ("controller.pid.z_vel_i", "Vertical velocity I gain, (m/s²)/m (PX4 MPC_Z_VEL_I_ACC)"),
    ("controller.pid.z_vel_d", "Vertical velocity D gain on the measured acceleration (PX4 MPC_Z_VEL_D_ACC)"),
    ("controller.pid.xy_vel_max_mps", "Largest horizontal velocity setpoint, m/s (PX4 MPC_XY_VEL_MAX)"),
    ("controller.pid.vel_deriv_cutoff_hz", "Low-pass cut-off of the velocity derivative for the D term, Hz (PX4 MPC_VELD_LP)"),
    ("controller.pid.thr_min", "Smallest collective thrust of the position loop, fraction of 4 b ω_max² (PX4 MPC_THR_MIN)"),
    ("controller.pid.thr_max", "Largest collective thrust of the position loop, fraction of 4 b ω_max² (PX4 MPC_THR_MAX)"),
    ("controller.pid.thr_xy_margin", "Horizontal thrust kept when the vertical has priority, fraction of 4 b ω_max² (PX4 MPC_THR_XY_MARG)"),
    ("controller.pid.att_p", "Attitude P gains roll, pitch, yaw, (rad/s)/rad (PX4 MC_ROLL_P, MC_PITCH_P, MC_YAW_P)"),
    ("controller.pid.yaw_weight", "Weight of yaw against roll/pitch in the attitude error, (0, 1] (PX4 MC_YAW_WEIGHT)"),
    ("controller.pid.rate_max_rads", "Largest body-rate setpoints roll, pitch, yaw, rad/s (PX4 MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX)"),
    ("controller.pid.rate_p", "Body-rate P gains, normalised torque per rad/s (PX4 MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P)"),
    ("controller.pid.rate_i", "Body-rate I gains, normalised torque per rad (PX4 MC_ROLLRATE_I, MC_PITCHRATE_I, MC_YAWRATE_I)"),
    ("controller.pid.rate_d", "Body-rate D gains on the measured angular acceleration, normalised torque per rad/s² (PX4 MC_ROLLRATE_D, MC_PITCHRATE_D, MC_YAWRATE_D)"),
    ("controller.pid.rate_ff", "Body-rate feed-forward, normalised torque per rad/s (PX4 MC_ROLLRATE_FF, MC_PITCHRATE_FF, MC_YAWRATE_FF)"),
    ("controller.pid.rate_int_limit", "Bound of each rate integrator, normalised torque (PX4 MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM)"),
    ("controller.pid.rate_deriv_cutoff_hz", "Low-pass cut-off of the body-rate derivative for the D term, Hz (PX4 IMU_DGYRO_CUTOFF)"),
    ("controller.gains", "Gains of the channels [x, y, z, roll, pitch, yaw] (the paper's i = 1, 3, 5, 7, 9, 11)"),
    ("controller.gains.lambda", "STA proportional gains λ_i (the paper's Section V)"),
    ("controller.gains.alpha", "STA integral gains α_i (the paper's Section V)"),
    ("controller.gains.k", "Sliding-surface slopes k_i of σ = ż + k z, 1/s (not in the paper: documented choice)"),
    ("controller.gains.epsilon", "Sigmoid steepness ε_i of tanh(εσ) for x, y, z (unused for the angles; documented choice)"),
    ("controller.gains.integral_limit", "Anti-windup bound of each STA integral state (m/s² for x, y, z; rad/s² for the angles)"),
    ("controller.limits", "Limits of the modes and laws"),
    ("controller.limits.tilt_max_rad", "Largest roll/pitch reference, rad (35°, PX4 MPC_MAN_TILT_MAX)"),
    ("controller.limits.yaw_rate_max_rads", "Largest yaw rate from the yaw stick, rad/s (150°/s)"),
    ("controller.limits.climb_rate_max_mps", "Largest climb rate from the throttle stick in altitude mode, m/s"),
    ("controller.limits.descent_rate_max_mps", "Largest descent rate from the throttle stick, m/s"),
    ("controller.limits.throttle_deadzone", "Throttle deadzone around mid-stick in altitude mode, fraction of full stick"),
    ("controller.limits.cruise_speed_mps", "Cruise speed of the autonomous mode, m/s"),
    ("controller.limits.accel_max_mps2", "Horizontal acceleration limit of the autonomous trajectory, m/s²"),
    ("controller.limits.takeoff_speed_mps", "Climb speed of take-off items, m/s"),
    ("controller.limits.land_speed_mps", "Descent speed of land items, m/s"),
    ("controller.limits.acceptance_radius_m", "Default waypoint acceptance radius, m"),
    ("controller.limits.land_tilt_max_rad", "Largest roll/pitch reference while a landing descends, rad (20°; PX4 MPC_TILTMAX_LND, 12° there)"),
    ("controller.limits.rtl_return_alt_m", "Return altitude of a return to launch, m above home: a lower vehicle climbs to it first (PX4 RTL_RETURN_ALT; 0: no climb)"),
    ("controller.limits.min_tilt_cos", "Smallest cos φ cos θ the thrust laws divide by"),
    // [sim]
    ("sim", "How the plant and the controller are run"),
    ("sim.dt_s", "Plant step, s, in (0, 0.1] (the paper: 1 ms)"),
    ("sim.duration_s", "Length of the run, s (at most 10 000 000 steps)"),
    ("sim.integrator", "Plant integrator: \"euler\" (the paper's ode1) or \"rk4\""),
    ("sim.dynamics", "Plant dynamics: \"paper\" (eq. 8) or \"rigid_body\" (full Newton–Euler, eq. 3–6)"),
    ("sim.seed", "Seed of the run's random sources (sensor models); Dryden wind has its own seed"),
    ("sim.controller_every", "The controller runs every N plant steps, with step N·dt (1: every step, as the paper)"),
    ("sim.initial_position_m", "Initial position x, y, z, m, ENU about home; z = 0 starts landed, z > 0 hovering"),
    ("sim.initial_yaw_deg", "Initial heading, degrees (0 = east, counter-clockwise positive)"),
    ("sim.initial_mode", "The controller's mode at t = 0: \"manual\", \"altitude\", \"gps_fixed\" or \"autonomous\""),
    ("sim.flyaway_distance_m", "A position error above this in GPS fixed or autonomous ends the run as a flyaway, m"),
    // [mission]
    ("mission", "Home point (origin of the local ENU frame) and the autonomous mission"),
    ("mission.home_lat", "Home latitude, degrees (WGS84)"),
    ("mission.home_lon", "Home longitude, degrees (WGS84)"),
    ("mission.home_alt", "Home altitude, m (same datum as the items' alt)"),
    ("mission.file", "A QGroundControl .plan or QGC WPL 110 mission file, relative to this file, flown instead of [[mission.items]] (a home left at 0, 0, 0 takes the file's)"),
    ("mission.items", "One mission item, flown in order. Position either local x, y, z (m, ENU about home) or geodetic lat, lon (degrees), alt (m), never mixed"),
    ("mission.items.kind", "\"takeoff\" (z only), \"waypoint\" (x, y, z), \"land\" (x, y optional) or \"rtl\" (no position)"),
    ("mission.items.x", "East position, m"),
    ("mission.items.y", "North position, m"),
    ("mission.items.z", "Height above home, m (≥ 0)"),
    ("mission.items.lat", "Latitude, degrees (instead of x, y)"),
    ("mission.items.lon", "Longitude, degrees (instead of x, y)"),
    ("mission.items.alt", "Altitude, m, on the home datum (instead of z)"),
    ("mission.items.yaw", "Heading: \"hold\" (keep the current one) or \"face_travel\"; or give yaw_deg instead"),
    ("mission.items.yaw_deg", "Heading to turn to, degrees (0 = east, counter-clockwise)"),
    ("mission.items.acceptance_radius_m", "Acceptance radius, m (default: controller.limits.acceptance_radius_m)"),
    ("mission.items.hold_s", "Time to hold at the target once reached, s"),
    ("mission.items.speed_mps", "Cruise speed of the leg to this item, m/s (default: controller.limits.cruise_speed_mps)"),
    // [[modes]]
    ("modes", "The switching signal ρ(t): at t_s the mode is requested (the controller may refuse it if a requirement is missing)"),
    ("modes.t_s", "Time of the request, s (sorted)"),
    ("modes.mode", "\"manual\", \"altitude\", \"gps_fixed\" or \"autonomous\""),
    // [[pilot]]
    ("pilot", "Pilot stick keyframe. Sticks move linearly between keyframes, hold the first's values before it and the last's after it"),
    ("pilot.t_s", "Time of the keyframe, s (sorted)"),
    ("pilot.roll", "Roll stick, −1..1 (+1 = right = bank right, positive φ)"),
    ("pilot.pitch", "Pitch stick, −1..1 (+1 = forward = nose down, positive θ)"),
    ("pilot.yaw", "Yaw stick, −1..1 (+1 = right = clockwise seen from above)"),
    ("pilot.throttle", "Throttle stick, 0..1 (0.5 = centre: hold altitude in altitude mode)"),
    ("pilot.rc_valid", "RC link alive from this keyframe on (false simulates RC loss; a step, not interpolated)"),
    // [[wind]]
    ("wind", "Wind component (all components add up). Velocities are of the air, m/s ENU: [-3, 0, 0] blows toward the west"),
    ("wind.kind", "\"constant\", \"interval\" (trapezoid over [start_s, end_s]), \"gust\" (1 − cos) or \"dryden\" (turbulence)"),
    ("wind.velocity", "Air velocity x, y, z, m/s, world ENU (peak value for a gust)"),
    ("wind.start_s", "Time the component starts, s"),
    ("wind.end_s", "Time an interval ends, s (its ramp down ends here)"),
    ("wind.ramp_s", "Ramp up and down of an interval, s, within (end − start)/2 (default 0: a step)"),
    ("wind.duration_s", "Length of a gust, s"),
    ("wind.sigma_mps", "Dryden RMS intensities per axis, m/s (default [1.46, 1.46, 0.77], MIL-F-8785C light)"),
    ("wind.length_m", "Dryden scale lengths per axis, m (default [67.4, 67.4, 10])"),
    ("wind.airspeed_mps", "Dryden airspeed converting lengths to time, m/s (default 5)"),
    ("wind.seed", "Dryden noise seed (default 0)"),
    // [sensors]: the sensor suite (crate::sensors). Every default is a perfect sensor.
    ("sensors", "Sensor models of the controller's estimate (seeded from sim.seed). Every default is a perfect sensor"),
    ("sensors.gps", "GPS: horizontal position and velocity, sampled, delayed and held; dropouts invalidate the position fix (GPS fixed and autonomous then degrade to altitude)"),
    ("sensors.gps.rate_hz", "Fix rate, Hz (0: a fix every controller update; a real receiver gives 5-10 Hz)"),
    ("sensors.gps.noise_m", "Standard deviation of the noise on x and on y of each fix, m"),
    ("sensors.gps.velocity_noise_mps", "Standard deviation of the noise on the horizontal velocity vx and vy, m/s (per update, or per fix with velocity_from_fix)"),
    ("sensors.gps.velocity_from_fix", "The horizontal velocity comes with each fix (held, delayed) instead of from the navigation filter at every update"),
    ("sensors.gps.latency_s", "Delay from a fix's measurement to its delivery, s (at most 2)"),
    ("sensors.gps.dropouts_s", "Scheduled dropouts [[start_s, end_s], ...] (sorted): fixes measured inside are lost and the position fix is invalid"),
    ("sensors.gps.dropout_rate_per_s", "Random dropouts: mean number of onsets per second (Poisson)"),
    ("sensors.gps.dropout_duration_s", "Duration of a random dropout, uniform in [min, max], s"),
    ("sensors.baro", "Barometer: altitude and climb rate, sampled and held, no latency"),
    ("sensors.baro.rate_hz", "Sample rate, Hz (0: every controller update)"),
    ("sensors.baro.noise_m", "Standard deviation of the altitude noise, m"),
    ("sensors.baro.bias_m", "Constant altitude bias (reads this much high), m"),
    ("sensors.baro.climb_rate_noise_mps", "Standard deviation of the climb-rate noise, m/s"),
    ("sensors.imu", "Attitude estimate: Euler angles and their rates, every controller update"),
    ("sensors.imu.euler_noise_rad", "Standard deviation of the noise on roll, pitch, yaw, rad"),
    ("sensors.imu.euler_bias_rad", "Constant bias on roll, pitch, yaw, rad"),
    ("sensors.imu.rate_noise_rads", "Standard deviation of the noise on the roll, pitch, yaw rates, rad/s"),
    ("sensors.imu.gyro_noise_density", "Raw IMU (estimator ekf): gyro white-noise density, rad/s/√Hz (default: ICM-42688-P datasheet)"),
    ("sensors.imu.gyro_bias_rads", "Raw IMU (estimator ekf): gyro bias at t = 0, rad/s, body FLU"),
    ("sensors.imu.gyro_bias_walk", "Raw IMU (estimator ekf): gyro bias random walk, rad/s/√s"),
    ("sensors.imu.accel_noise_density", "Raw IMU (estimator ekf): accelerometer white-noise density, m/s²/√Hz (default: ICM-42688-P datasheet)"),
    ("sensors.imu.accel_bias_mps2", "Raw IMU (estimator ekf): accelerometer bias at t = 0, m/s², body FLU"),
    ("sensors.imu.accel_bias_walk", "Raw IMU (estimator ekf): accelerometer bias random walk, m/s²/√s"),
    ("sensors.gps.correlated_noise_m", "Stationary standard deviation of a Gauss–Markov (correlated) error on x and y, m, added to noise_m"),
    ("sensors.gps.correlation_time_s", "Correlation time of that error, s"),
    ("sensors.mag", "Magnetometer (estimator ekf): body field = Rᵀ B + hard iron + noise; the filter fuses its heading"),
    ("sensors.mag.rate_hz", "Sample rate, Hz (0: every controller update)"),
    ("sensors.mag.noise_ut", "Standard deviation of the noise on each axis, µT"),
    ("sensors.mag.hard_iron_ut", "Hard-iron offset, µT, body frame (not estimated: biases the heading)"),
    ("sensors.mag.field_ut", "Earth's field, µT, world ENU"),
    // [estimator]
    ("estimator", "What the controller sees: \"truth\" (the [sensors] outputs as they are) or \"ekf\" (the navigation filter's output only)"),
    ("estimator.kind", "\"truth\" (default) or \"ekf\""),
    // [log]
    ("log", "How the logs are written (log.csv's rate is --log-every / --log-full)"),
    ("log.ulog_rates", "\"px4_default\" (default: PX4's logger rates, 250 Hz body rates down to 5 Hz status topics) or \"full\" (every log.ulg topic at every plant step)"),
    // [battery]
    ("battery", "The battery pack (a LiPo: open-circuit voltage over state of charge, internal resistance, current from the rotors' shaft power over an efficiency) and the low-battery failsafe"),
    ("battery.enabled", "Simulate the pack (false: battery columns NaN, battery unknown on the link, no failsafe)"),
    ("battery.cells", "Cells in series (default: a 4S pack)"),
    ("battery.capacity_ah", "Capacity, Ah"),
    ("battery.internal_resistance_ohm", "Internal resistance of the pack, Ω (PX4's former BAT_R_INTERNAL, 5 mΩ per cell)"),
    ("battery.efficiency", "Electrical-to-shaft efficiency of motors and ESCs, (0, 1] (documented choice)"),
    ("battery.avionics_power_w", "Power of everything but the motors, W (documented choice)"),
    ("battery.initial_soc", "State of charge at t = 0, 0..1"),
    ("battery.sag", "The terminal voltage limits the rotors' top speed (false: the battery never changes the flight)"),
    ("battery.low_threshold", "Remaining charge of the low level: a warning (PX4 BAT_LOW_THR)"),
    ("battery.critical_threshold", "Remaining charge of the critical level (PX4 BAT_CRIT_THR)"),
    ("battery.emergency_threshold", "Remaining charge of the emergency level (PX4 BAT_EMERGEN_THR)"),
    ("battery.low_action", "What the low levels do (PX4 COM_LOW_BAT_ACT): \"warning\", \"return\" or \"land\" at critical, or \"return_then_land\" (return at critical, land at emergency)"),
    // [campaign]: Monte-Carlo campaigns (crate::campaign).
    ("campaign", "Monte-Carlo campaign (supertwist campaign): what varies from run to run. A distribution is { uniform = [lo, hi] } or { normal = [mean, sd] } (truncated at 3 sd); one left out does not vary"),
    ("campaign.runs", "Number of runs when --runs is not given"),
    ("campaign.seed", "Campaign seed S when --seed is not given; run i's seed derives from (S, i) only"),
    ("campaign.envelope_dt_s", "Time grid of the trajectory envelope (min/max of x, y, z over the runs), s"),
    ("campaign.success_max_error_m", "A run succeeds when it completes and its largest position error is at most this, m (default: completed is success)"),
    ("campaign.worst_runs", "Number of worst runs listed in campaign.json, each with the command that replays it"),
    ("campaign.plant", "Relative errors u of the plant's TRUE parameters (value times 1 + u); the controller keeps its nominal ones"),
    ("campaign.plant.mass", "Mass"),
    ("campaign.plant.inertia", "Inertias I_x, I_y, I_z (one draw each; I_z clamped to I_x + I_y)"),
    ("campaign.plant.thrust_coeff", "Thrust factor b"),
    ("campaign.plant.torque_coeff", "Reaction-torque factor c"),
    ("campaign.plant.drag", "Translational and rotational drag coefficients (one draw each)"),
    ("campaign.plant.motor_freq", "Motor natural frequency"),
    ("campaign.plant.motor_damping", "Motor damping ratio"),
    ("campaign.wind", "Random wind added to [[wind]]; directions uniform over the horizon"),
    ("campaign.wind.constant_speed_mps", "Speed of a constant horizontal wind, m/s"),
    ("campaign.wind.gust_speed_mps", "Peak speed of each 1 - cos gust, m/s (no gusts when left out)"),
    ("campaign.wind.gusts", "Number of gusts per run, each at a uniformly random time"),
    ("campaign.wind.gust_duration_s", "Length of each gust, uniform in [min, max], s"),
    ("campaign.wind.dryden_intensity", "Dryden turbulence: a draw k gives sigma = k [1.46, 1.46, 0.77] m/s (MIL-F-8785C light)"),
    ("campaign.sensors", "Sensor errors: each draw replaces the [sensors] value of the run"),
    ("campaign.sensors.gps_rate_hz", "sensors.gps.rate_hz, Hz"),
    ("campaign.sensors.gps_noise_m", "sensors.gps.noise_m, m"),
    ("campaign.sensors.gps_velocity_noise_mps", "sensors.gps.velocity_noise_mps, m/s"),
    ("campaign.sensors.gps_latency_s", "sensors.gps.latency_s, s"),
    ("campaign.sensors.gps_dropout_rate_per_s", "sensors.gps.dropout_rate_per_s, 1/s"),
    ("campaign.sensors.baro_noise_m", "sensors.baro.noise_m, m"),
    ("campaign.sensors.baro_bias_m", "sensors.baro.bias_m, m"),
    ("campaign.sensors.baro_climb_rate_noise_mps", "sensors.baro.climb_rate_noise_mps, m/s"),
    ("campaign.sensors.euler_noise_rad", "sensors.imu.euler_noise_rad, one draw for all three, rad"),
    ("campaign.sensors.euler_bias_rad", "sensors.imu.euler_bias_rad, one draw per angle, rad"),
    ("campaign.sensors.rate_noise_rads", "sensors.imu.rate_noise_rads, one draw for all three, rad/s"),
    ("campaign.initial", "Offsets of the initial state"),
    ("campaign.initial.horizontal_m", "Offset of x and of y (one draw each), m"),
    ("campaign.initial.height_m", "Offset of z, m (clamped at the ground)"),
    ("campaign.initial.yaw_deg", "Offset of the initial heading, degrees"),
    ("campaign.switching", "Random switching signal rho(t): random modes held for random dwell times (Theorem 3)"),
    ("campaign.switching.enabled", "Random switching on (replaces the [[modes]] requests from start_s on)"),
    ("campaign.switching.modes", "Modes drawn from, never the one just requested"),
    ("campaign.switching.dwell_s", "Dwell time of each request, uniform in [min, max], s"),
    ("campaign.switching.start_s", "Time of the first random request, s"),
    ("campaign.switching.end_s", "No random request from this time on, s (default: the end of the run)"),
];

/// The table path of a header line `[a.b]` or `[[a.b]]`, and whether it is an array of tables.
fn header(line: &str) -> Option<(String, bool)> {
    let t = line.trim();
    if let Some(inner) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
        return Some((inner.trim().to_string(), true));
    }
    t.strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .map(|inner| (inner.trim().to_string(), false))
}

/// `key` of a `key = value` line.
fn key_of(line: &str) -> Option<&str> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim();
    (!k.is_empty() && !k.starts_with('#') && !k.starts_with('[')).then_some(k)
}

fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// `path → value text` of every `key = value` line of a serialised scenario.
fn values_by_path(text: &str) -> HashMap<String, String> {
    let mut table = String::new();
    let mut out = HashMap::new();
    for line in text.lines() {
        if let Some((h, _)) = header(line) {
            table = h;
        } else if let (Some(k), Some((_, v))) = (key_of(line), line.split_once('=')) {
            out.entry(join(&table, k))
                .or_insert_with(|| v.trim().to_string());
        }
    }
    out
}

/// The defaults a left-out field takes, by path.
fn defaults() -> HashMap<String, String> {
    let mut s = Scenario::default();
    s.modes.push(ModeRequest::default());
    s.pilot.push(StickKeyframe::default());
    s.mission.items.push(MissionItemSpec::default());
    values_by_path(&s.to_toml_string())
}

/// Comment of a field path, if it has one.
pub(crate) fn comment(path: &str) -> Option<&'static str> {
    COMMENTS.iter().find(|(p, _)| *p == path).map(|(_, c)| *c)
}

/// Example values for the fields that may be absent from the written scenario, shown
/// commented out.
const EXAMPLES: &[(&str, &str)] = &[
    ("mission.file", "\"survey.plan\""),
    ("mission.items.lat", "20.7"),
    ("mission.items.lon", "-103.4"),
    ("mission.items.alt", "1565.0"),
    ("mission.items.yaw", "\"face_travel\""),
    ("mission.items.yaw_deg", "90.0"),
    ("mission.items.acceptance_radius_m", "0.5"),
    ("mission.items.speed_mps", "1.5"),
    ("mission.items.x", "10.0"),
    ("mission.items.y", "0.0"),
    ("mission.items.z", "5.0"),
    ("wind.velocity", "[-3.0, 0.0, 0.0]"),
    ("wind.start_s", "71.0"),
    ("wind.end_s", "75.0"),
    ("wind.ramp_s", "0.25"),
    ("wind.duration_s", "2.0"),
    ("wind.sigma_mps", "[1.46, 1.46, 0.77]"),
    ("wind.length_m", "[67.4, 67.4, 10.0]"),
    ("wind.airspeed_mps", "5.0"),
    ("wind.seed", "0"),
    ("campaign.success_max_error_m", "2.0"),
    ("campaign.plant.mass", "{ uniform = [-0.2, 0.2] }"),
    ("campaign.plant.inertia", "{ uniform = [-0.2, 0.2] }"),
    ("campaign.plant.thrust_coeff", "{ uniform = [-0.2, 0.2] }"),
    ("campaign.plant.torque_coeff", "{ uniform = [-0.2, 0.2] }"),
    ("campaign.plant.drag", "{ uniform = [-0.5, 0.5] }"),
    ("campaign.plant.motor_freq", "{ uniform = [-0.2, 0.2] }"),
    ("campaign.plant.motor_damping", "{ uniform = [-0.2, 0.2] }"),
    (
        "campaign.wind.constant_speed_mps",
        "{ uniform = [0.0, 3.0] }",
    ),
    ("campaign.wind.gust_speed_mps", "{ uniform = [0.0, 3.0] }"),
    ("campaign.wind.dryden_intensity", "{ uniform = [0.0, 1.0] }"),
    ("campaign.sensors.gps_rate_hz", "{ uniform = [5.0, 10.0] }"),
    ("campaign.sensors.gps_noise_m", "{ uniform = [0.0, 0.3] }"),
    (
        "campaign.sensors.gps_velocity_noise_mps",
        "{ uniform = [0.0, 0.1] }",
    ),
    ("campaign.sensors.gps_latency_s", "{ uniform = [0.0, 0.2] }"),
    (
        "campaign.sensors.gps_dropout_rate_per_s",
        "{ uniform = [0.0, 0.02] }",
    ),
    ("campaign.sensors.baro_noise_m", "{ uniform = [0.0, 0.1] }"),
    ("campaign.sensors.baro_bias_m", "{ normal = [0.0, 0.2] }"),
    (
        "campaign.sensors.baro_climb_rate_noise_mps",
        "{ uniform = [0.0, 0.1] }",
    ),
    (
        "campaign.sensors.euler_noise_rad",
        "{ uniform = [0.0, 0.005] }",
    ),
    (
        "campaign.sensors.euler_bias_rad",
        "{ uniform = [-0.01, 0.01] }",
    ),
    (
        "campaign.sensors.rate_noise_rads",
        "{ uniform = [0.0, 0.01] }",
    ),
    ("campaign.initial.horizontal_m", "{ uniform = [-1.0, 1.0] }"),
    ("campaign.initial.height_m", "{ uniform = [0.0, 0.5] }"),
    ("campaign.initial.yaw_deg", "{ uniform = [-30.0, 30.0] }"),
    ("campaign.switching.end_s", "70.0"),
];

/// After the last table of `table`, lists its documented fields that did not appear, commented
/// out with an example value, so a user sees every field.
fn list_unseen(out: &mut String, table: &str, seen: &HashSet<String>) {
    let prefix = format!("{table}.");
    let unseen: Vec<(&str, &str)> = COMMENTS
        .iter()
        .filter(|(p, _)| {
            p.strip_prefix(&prefix)
                .is_some_and(|k| !k.contains('.') && !seen.contains(*p))
                // Not a sub-table (those have fields of their own).
                && !COMMENTS.iter().any(|(q, _)| q.starts_with(&format!("{p}.")))
        })
        .copied()
        .collect();
    if unseen.is_empty() {
        return;
    }
    let _ = writeln!(out, "\n# Further fields of [{table}], not used above:");
    for (p, c) in unseen {
        let key = &p[prefix.len()..];
        let example = EXAMPLES
            .iter()
            .find(|(e, _)| *e == p)
            .map_or("...", |(_, v)| *v);
        let _ = writeln!(out, "#   {key} = {example}   # {c}.");
    }
}

/// Writes `scenario` as commented TOML.
pub(crate) fn write(scenario: &Scenario) -> String {
    let plain = scenario.to_toml_string();
    let mut defaults = defaults();
    // The name's default depends on the file name; its comment says so.
    defaults.remove("name");
    let mut out = String::new();
    out.push_str(
        "# supertwist scenario: the built-in default, the paper's forest-fire mission (Section V).\n\
         #\n\
         # Every field is optional: a field left out takes the default given in its comment.\n\
         # Units are SI (angles in the file in degrees where the name ends in _deg, else rad).\n\
         # Copy this file, change what you need, and run it with `supertwist run FILE`.\n\n",
    );
    let mut table = String::new();
    let mut seen: HashSet<String> = HashSet::new();
    for line in plain.lines() {
        if let Some((h, is_array)) = header(line) {
            if h != table {
                list_unseen(&mut out, &table, &seen);
            }
            table = h;
            if seen.insert(table.clone()) {
                if let Some(c) = comment(&table) {
                    let _ = writeln!(out, "\n# {c}.");
                } else {
                    out.push('\n');
                }
            } else if is_array {
                out.push('\n');
            }
            out.push_str(line);
            out.push('\n');
            continue;
        }
        if let Some(k) = key_of(line) {
            let path = join(&table, k);
            if seen.insert(path.clone()) {
                let c = comment(&path).unwrap_or("(undocumented field)");
                match defaults.get(&path) {
                    Some(d) => {
                        let _ = writeln!(out, "# {c}. Default {d}.");
                    }
                    None => {
                        let _ = writeln!(out, "# {c}.");
                    }
                }
            }
        }
        if !line.trim().is_empty() {
            out.push_str(line);
            out.push('\n');
        }
    }
    list_unseen(&mut out, &table, &seen);
    out
}

/// Field paths (indices dropped) of every `key = value` line of the serialised scenario that
/// has no comment in [`COMMENTS`]. Empty when every field is documented.
#[cfg(test)]
pub(crate) fn uncommented(scenario: &Scenario) -> Vec<String> {
    let mut missing = Vec::new();
    let mut table = String::new();
    for line in scenario.to_toml_string().lines() {
        if let Some((h, _)) = header(line) {
            table = h;
        } else if let Some(k) = key_of(line) {
            let p = join(&table, k);
            if comment(&p).is_none() && !missing.contains(&p) {
                missing.push(p);
            }
        }
    }
    missing
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_key_lines_are_recognised() {
        assert_eq!(
            header("[[mission.items]]"),
            Some(("mission.items".into(), true))
        );
        assert_eq!(header("[sim]"), Some(("sim".into(), false)));
        assert_eq!(key_of("dt_s = 0.001"), Some("dt_s"));
        assert_eq!(key_of("# x = 1"), None);
    }

    #[test]
    fn every_field_of_every_section_and_wind_kind_has_a_comment() {
        let mut s = Scenario::forest_fire();
        s.mission.items.push(MissionItemSpec {
            x: Some(1.0),
            y: Some(1.0),
            z: Some(1.0),
            lat: Some(0.0),
            lon: Some(0.0),
            alt: Some(0.0),
            yaw: Some(crate::scenario::YawName::Hold),
            yaw_deg: Some(0.0),
            acceptance_radius_m: Some(1.0),
            speed_mps: Some(1.0),
            ..MissionItemSpec::default()
        });
        s.pilot.push(StickKeyframe::default());
        s.modes.push(ModeRequest::default());
        let winds = "[[wind]]\nkind = \"constant\"\nvelocity = [1.0, 0.0, 0.0]\n\
                     [[wind]]\nkind = \"gust\"\nvelocity = [1.0, 0.0, 0.0]\nstart_s = 1.0\nduration_s = 2.0\n\
                     [[wind]]\nkind = \"dryden\"\n\
                     [[wind]]\nkind = \"interval\"\nvelocity = [1.0, 0.0, 0.0]\nstart_s = 1.0\nend_s = 2.0\n";
        s.wind = Scenario::from_toml_str(winds, "w.toml").unwrap().wind;
        assert_eq!(uncommented(&s), Vec::<String>::new());
    }

    #[test]
    fn commented_default_parses_back_to_the_forest_fire_scenario() {
        let text = Scenario::default_commented_toml();
        let back = Scenario::from_toml_str(&text, "default.toml").unwrap();
        assert_eq!(back, Scenario::forest_fire());
        // One comment line above the first occurrence of each key.
        assert!(
            text.contains(
                "# Plant step, s, in (0, 0.1] (the paper: 1 ms). Default 0.001.\ndt_s = 0.001"
            ),
            "{text}"
        );
    }
}
