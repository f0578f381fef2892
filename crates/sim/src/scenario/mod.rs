//! Scenario files: TOML, serde, every field optional, errors that name file, line, column and field.
//!
//! A scenario has these sections (all optional; see each struct for its fields and defaults):
//!
//! | section | type | what |
//! |---|---|---|
//! | `name` | string | the scenario's name, used for the output folder |
//! | `[vehicle]` | [`Params`] | the plant's true parameters (Table I by default) |
//! | `[controller.nominal]`, `[controller.gains]`, `[controller.limits]` | [`ControllerSection`] | the controller's configuration |
//! | `[sim]` | [`SimSection`] | step, duration, integrator, dynamics, seed, initial state |
//! | `[mission]`, `[[mission.items]]` | [`MissionSection`] | home point and the autonomous mission |
//! | `[[modes]]` | [`ModeRequest`] | the switching signal ρ(t) |
//! | `[[pilot]]` | [`StickKeyframe`] | the pilot's stick keyframes |
//! | `[[wind]]` | [`WindComponent`] | the plant's wind components |
//! | `[sensors]` | [`SensorsSection`] | GPS, barometer and IMU models of the estimate (perfect by default) |
//! | `[campaign]` | [`CampaignSection`] | distributions of a Monte-Carlo campaign |
//!
//! Parsing has two stages. serde (with `deny_unknown_fields`) checks names and types; then
//! [`Scenario::validate`] checks values (ranges, ordering, limits). Either way the
//! [`ScenarioError`] names the file, the line and column of the offending key or value, the
//! field path, the value and what was expected.
//!
//! # Limits
//! Explicit, so that no input can make a run hang or exhaust memory:
//! - file size at most [`MAX_FILE_BYTES`] (1 MiB), checked before reading the file whole;
//! - at most [`MAX_STEPS`] plant steps (duration / dt);
//! - at most [`MAX_MISSION_ITEMS`] mission items (the controller's on-board capacity);
//! - at most [`MAX_KEYFRAMES`] `[[modes]]` entries and as many `[[pilot]]` keyframes;
//! - at most [`MAX_WIND_COMPONENTS`] `[[wind]]` components;
//! - dt between [`MIN_DT_S`] (1 µs) and [`MAX_DT_S`] (0.1 s), and a duration of at least one
//!   step;
//! - every mission position within [`MAX_DISTANCE_M`] of home;
//! - integers (seeds) at most 2⁶³ − 1: TOML integers are signed 64-bit, and the scenario as run
//!   must be written back;
//! - every fixed-length array exactly its length, and every section a table (serde alone would
//!   ignore extra elements and read a section from an array of its fields in order).
//!
//! Memory while parsing is bounded by the file size: the worst 1 MiB file found (350 000 empty
//! inline tables) peaks at about 150 MB of heap before a count limit refuses it, and a larger
//! file is refused after reading at most `MAX_FILE_BYTES + 1` bytes (both measured by
//! `tests/scenario_parse_memory_is_bounded.rs`). Nesting deeper than the TOML parser's recursion
//! limit is refused by the parser.

mod commented;
mod shape;
pub mod spans;

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};
use supertwist_control::{
    ControllerConfig, Gains, ItemKind, Limits, MissionItem, NominalParams, Vec3, YawSetting,
    MAX_MISSION_ITEMS,
};
use supertwist_model::{Dynamics, Integrator, Params, Wind, WindComponent};
use toml::de::DeTable;

use crate::campaign::CampaignSection;
use crate::pilot::StickKeyframe;
use crate::schedule::{ModeName, ModeRequest};
use crate::sensors::SensorsSection;

/// The paper's forest-fire mission (Section V), `scenarios/forest_fire.toml`, built in.
pub const FOREST_FIRE_TOML: &str = include_str!("../../../../scenarios/forest_fire.toml");

/// Name under which errors of the built-in scenario are reported.
pub const FOREST_FIRE_ORIGIN: &str = "scenarios/forest_fire.toml (built in)";

/// Largest scenario file accepted, bytes (1 MiB). A scenario is a few kB; a megabyte holds tens
/// of thousands of keyframes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Largest number of plant steps of one run (duration / dt). Ten million steps is 10 000 s at
/// 1 ms, a few seconds of computing, and bounds the run time of any scenario.
pub const MAX_STEPS: u64 = 10_000_000;

/// Largest number of `[[modes]]` entries, and separately of `[[pilot]]` keyframes.
pub const MAX_KEYFRAMES: usize = 100_000;

/// Largest number of `[[wind]]` components.
pub const MAX_WIND_COMPONENTS: usize = 64;

/// Largest plant step, s. Above 0.1 s explicit Euler on the motor dynamics (ω_n = 50 rad/s) is
/// unstable, and the controller's discretisation meaningless.
pub const MAX_DT_S: f64 = 0.1;

/// Smallest plant step, s (1 µs). A documented choice: far below any physical time constant of
/// the plant, and it keeps the time grid, the step count and every per-step interval derived from
/// the duration (such as a log decimation interval) well away from zero and round-off.
pub const MIN_DT_S: f64 = 1e-6;

/// Largest horizontal or vertical distance of a mission position (or the initial position) from
/// home, m. The local ENU plane is a good approximation of WGS84 within this range, and it is
/// well inside the engine's divergence bound.
pub const MAX_DISTANCE_M: f64 = 10_000.0;

// ---------------------------------------------------------------------------------------------
// Sections
// ---------------------------------------------------------------------------------------------

/// A complete scenario. Every field has a default ([`Scenario::default`]): an empty file is a
/// valid scenario (the vehicle sits on the ground in manual mode with centred sticks for 80 s).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Name of the scenario: letters, digits, `_`, `-`, `.`, at most 64 characters, not starting
    /// with `.` (it names the output folder). Default: the file's stem when it is such a name,
    /// otherwise `scenario`.
    #[serde(default)]
    pub name: String,
    /// The plant's true physical parameters. Default: Table I and the model crate's documented
    /// choices.
    pub vehicle: Params,
    /// The controller's nominal parameters, gains and limits.
    pub controller: ControllerSection,
    /// Simulation settings.
    pub sim: SimSection,
    /// Home point and mission.
    pub mission: MissionSection,
    /// The switching signal ρ(t): mode requests over time. Default: none.
    pub modes: Vec<ModeRequest>,
    /// The pilot's stick keyframes, sorted by time. Default: none (centred sticks).
    pub pilot: Vec<StickKeyframe>,
    /// Wind components, summed. Default: none (still air).
    pub wind: Vec<WindComponent>,
    /// Sensor models of the controller's estimate. Default: perfect sensors.
    pub sensors: SensorsSection,
    /// Monte-Carlo campaign distributions (`supertwist campaign`). Default: nothing varies.
    pub campaign: CampaignSection,
}

impl Default for Scenario {
    /// Every section at its default, named `scenario`.
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            vehicle: Params::default(),
            controller: ControllerSection::default(),
            sim: SimSection::default(),
            mission: MissionSection::default(),
            modes: Vec::new(),
            pilot: Vec::new(),
            wind: Vec::new(),
            sensors: SensorsSection::default(),
            campaign: CampaignSection::default(),
        }
    }
}

/// `[controller]`: the controller's configuration, mirroring `supertwist_control`'s types.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSection {
    /// `[controller.nominal]`: what the controller believes of the vehicle.
    pub nominal: NominalSection,
    /// `[controller.gains]`: STA gains, surface slopes, sigmoid steepness, anti-windup.
    pub gains: GainsSection,
    /// `[controller.limits]`: tilt, rates, speeds and other limits of the modes.
    pub limits: LimitsSection,
    /// `attitude_law`: `paper` (default: the paper's explicit STA, eq. 17) or `actuator_aware`
    /// (the STA with the nominal motor model's inversion on the rotor commands, which removes the
    /// limit cycle the paper's law has with the vehicle's second-order motors; see
    /// `supertwist_control::motor_lead`, which also says why it is not the default yet).
    pub attitude_law: AttitudeLawSetting,
}

/// `[controller] attitude_law`: mirrors [`supertwist_control::AttitudeLaw`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeLawSetting {
    /// The paper's explicit STA, eq. (9)–(17).
    #[default]
    Paper,
    /// The same STA with the inversion of the nominal motor model on the rotor commands.
    ActuatorAware,
}

impl From<AttitudeLawSetting> for supertwist_control::AttitudeLaw {
    fn from(s: AttitudeLawSetting) -> Self {
        match s {
            AttitudeLawSetting::Paper => supertwist_control::AttitudeLaw::Paper,
            AttitudeLawSetting::ActuatorAware => supertwist_control::AttitudeLaw::ActuatorAware,
        }
    }
}

/// `[controller.nominal]`: mirrors [`NominalParams`]; defaults are its `Default` (Table I).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct NominalSection {
    /// Mass m, kg. Default 1.26 (Table I).
    pub mass: f64,
    /// Arm length d, m. Default 0.23 (Table I).
    pub arm_length: f64,
    /// Inertia I_x, kg m². Default 5.5e-3 (Table I).
    pub ixx: f64,
    /// Inertia I_y, kg m². Default 5.5e-3 (Table I).
    pub iyy: f64,
    /// Inertia I_z, kg m². Default 11e-3 (Table I).
    pub izz: f64,
    /// Rotor inertia J, kg m². Default 1.46e-3 (Table I).
    pub rotor_inertia: f64,
    /// Thrust factor b, N s²/rad². Default 9.4168e-6 (Table I).
    pub thrust_coeff: f64,
    /// Reaction-torque factor c, N m s²/rad². Default 2.4483e-7 (Table I).
    pub torque_coeff: f64,
    /// Gravity g, m/s². Default 9.81 (Table I).
    pub gravity: f64,
    /// Lowest commanded rotor speed, rad/s. Default 100.
    pub omega_min: f64,
    /// Highest commanded rotor speed, rad/s. Default 880.
    pub omega_max: f64,
    /// Nominal drag feed-forward per axis, 1/m. Default [0, 0, 0].
    pub drag_accel_coeff: [f64; 3],
    /// Nominal motor natural frequency ω_n, rad/s. Default 50 (the plant's default).
    pub motor_natural_freq: f64,
    /// Nominal motor damping ratio ζ. Default 1 (the plant's default).
    pub motor_damping: f64,
}

impl Default for NominalSection {
    fn default() -> Self {
        NominalParams::default().into()
    }
}

impl From<NominalParams> for NominalSection {
    fn from(p: NominalParams) -> Self {
        Self {
            mass: p.mass,
            arm_length: p.arm_length,
            ixx: p.ixx,
            iyy: p.iyy,
            izz: p.izz,
            rotor_inertia: p.rotor_inertia,
            thrust_coeff: p.thrust_coeff,
            torque_coeff: p.torque_coeff,
            gravity: p.gravity,
            omega_min: p.omega_min,
            omega_max: p.omega_max,
            drag_accel_coeff: p.drag_accel_coeff,
            motor_natural_freq: p.motor_natural_freq,
            motor_damping: p.motor_damping,
        }
    }
}

impl From<&NominalSection> for NominalParams {
    fn from(s: &NominalSection) -> Self {
        Self {
            mass: s.mass,
            arm_length: s.arm_length,
            ixx: s.ixx,
            iyy: s.iyy,
            izz: s.izz,
            rotor_inertia: s.rotor_inertia,
            thrust_coeff: s.thrust_coeff,
            torque_coeff: s.torque_coeff,
            gravity: s.gravity,
            omega_min: s.omega_min,
            omega_max: s.omega_max,
            drag_accel_coeff: s.drag_accel_coeff,
            motor_natural_freq: s.motor_natural_freq,
            motor_damping: s.motor_damping,
        }
    }
}

/// `[controller.gains]`: mirrors [`Gains`], channels [x, y, z, φ, θ, ψ]; defaults are its
/// `Default` (λ, α from the paper's Section V; k, ε, integral limits documented there).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct GainsSection {
    /// STA proportional gains λ_i. Default [10, 10, 5, 15, 15, 5] (paper).
    pub lambda: [f64; 6],
    /// STA integral gains α_i. Default [10, 10, 1, 5, 5, 1] (paper).
    pub alpha: [f64; 6],
    /// Sliding-surface slopes k_i, 1/s.
    pub k: [f64; 6],
    /// Sigmoid steepness ε_i of tanh(εσ) (x, y, z; unused for φ, θ, ψ).
    pub epsilon: [f64; 6],
    /// Bound on each STA integral state (anti-windup), channel units.
    pub integral_limit: [f64; 6],
}

impl Default for GainsSection {
    fn default() -> Self {
        Gains::default().into()
    }
}

impl From<Gains> for GainsSection {
    fn from(g: Gains) -> Self {
        Self {
            lambda: g.lambda,
            alpha: g.alpha,
            k: g.k,
            epsilon: g.epsilon,
            integral_limit: g.integral_limit,
        }
    }
}

impl From<&GainsSection> for Gains {
    fn from(s: &GainsSection) -> Self {
        Self {
            lambda: s.lambda,
            alpha: s.alpha,
            k: s.k,
            epsilon: s.epsilon,
            integral_limit: s.integral_limit,
        }
    }
}

/// `[controller.limits]`: mirrors [`Limits`]; defaults are its `Default`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsSection {
    /// Largest tilt reference, rad. Default 35° (PX4 `MPC_MAN_TILT_MAX`).
    pub tilt_max_rad: f64,
    /// Largest yaw rate from the yaw stick, rad/s. Default 150°/s.
    pub yaw_rate_max_rads: f64,
    /// Largest climb rate from the throttle stick, m/s. Default 3.
    pub climb_rate_max_mps: f64,
    /// Largest descent rate from the throttle stick, m/s. Default 1.5.
    pub descent_rate_max_mps: f64,
    /// Throttle deadzone around mid-stick, fraction of full stick. Default 0.1.
    pub throttle_deadzone: f64,
    /// Cruise speed of the autonomous mode, m/s. Default 2.
    pub cruise_speed_mps: f64,
    /// Horizontal acceleration limit of the autonomous trajectory, m/s². Default 1.5.
    pub accel_max_mps2: f64,
    /// Climb speed of take-off items, m/s. Default 1.
    pub takeoff_speed_mps: f64,
    /// Descent speed of land items, m/s. Default 0.7.
    pub land_speed_mps: f64,
    /// Default waypoint acceptance radius, m. Default 0.3.
    pub acceptance_radius_m: f64,
    /// Smallest cos φ cos θ divided by. Default 0.25.
    pub min_tilt_cos: f64,
}

impl Default for LimitsSection {
    fn default() -> Self {
        Limits::default().into()
    }
}

impl From<Limits> for LimitsSection {
    fn from(l: Limits) -> Self {
        Self {
            tilt_max_rad: l.tilt_max_rad,
            yaw_rate_max_rads: l.yaw_rate_max_rads,
            climb_rate_max_mps: l.climb_rate_max_mps,
            descent_rate_max_mps: l.descent_rate_max_mps,
            throttle_deadzone: l.throttle_deadzone,
            cruise_speed_mps: l.cruise_speed_mps,
            accel_max_mps2: l.accel_max_mps2,
            takeoff_speed_mps: l.takeoff_speed_mps,
            land_speed_mps: l.land_speed_mps,
            acceptance_radius_m: l.acceptance_radius_m,
            min_tilt_cos: l.min_tilt_cos,
        }
    }
}

impl From<&LimitsSection> for Limits {
    fn from(s: &LimitsSection) -> Self {
        Self {
            tilt_max_rad: s.tilt_max_rad,
            yaw_rate_max_rads: s.yaw_rate_max_rads,
            climb_rate_max_mps: s.climb_rate_max_mps,
            descent_rate_max_mps: s.descent_rate_max_mps,
            throttle_deadzone: s.throttle_deadzone,
            cruise_speed_mps: s.cruise_speed_mps,
            accel_max_mps2: s.accel_max_mps2,
            takeoff_speed_mps: s.takeoff_speed_mps,
            land_speed_mps: s.land_speed_mps,
            acceptance_radius_m: s.acceptance_radius_m,
            min_tilt_cos: s.min_tilt_cos,
        }
    }
}

/// `[sim]`: how the plant and the controller are coupled and run.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSection {
    /// Plant step dt, s, in (0, 0.1]. Default 0.001 (the paper's fixed step).
    pub dt_s: f64,
    /// Duration of the run, s (> 0, and at most [`MAX_STEPS`] steps). Default 80 (the paper's
    /// figures span 80 s).
    pub duration_s: f64,
    /// Plant integrator: `euler` or `rk4`. Default `euler` (the paper's ode1).
    pub integrator: Integrator,
    /// Plant dynamics: `paper` (eq. 8) or `rigid_body` (eq. 3–6). Default `paper`.
    pub dynamics: Dynamics,
    /// Seed of the run's random sources (sensor models; Dryden components carry their own
    /// seed). Default 0.
    pub seed: u64,
    /// The controller runs every this many plant steps (decimation), with dt · N as its step.
    /// Default 1 (every step, as the paper).
    pub controller_every: u64,
    /// Initial position (x, y, z) of the vehicle, m, ENU about home; z = 0 starts landed,
    /// z > 0 starts hovering at rest. Default [0, 0, 0] (landed at home).
    pub initial_position_m: [f64; 3],
    /// Initial heading ψ, degrees, ENU (0 = east, counter-clockwise positive). Default 0.
    pub initial_yaw_deg: f64,
    /// The controller's mode at t = 0, before any `[[modes]]` request. Default `manual`.
    pub initial_mode: ModeName,
    /// A position error above this in a position mode (GPS fixed, autonomous) ends the run as a
    /// flyaway, m. Default 20 (issue 5).
    pub flyaway_distance_m: f64,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            duration_s: 80.0,
            integrator: Integrator::Euler,
            dynamics: Dynamics::Paper,
            seed: 0,
            controller_every: 1,
            initial_position_m: [0.0; 3],
            initial_yaw_deg: 0.0,
            initial_mode: ModeName::Manual,
            flyaway_distance_m: 20.0,
        }
    }
}

/// `[mission]`: the home point and the items of the autonomous mission.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionSection {
    /// Home latitude, degrees (WGS84), in [−90, 90]. Origin of the local ENU frame. Default 0.
    pub home_lat: f64,
    /// Home longitude, degrees (WGS84), in [−180, 180]. Default 0.
    pub home_lon: f64,
    /// Home altitude, m (height above the WGS84 ellipsoid; geodetic items' `alt` uses the same
    /// datum). Default 0.
    pub home_alt: f64,
    /// A mission file to fly instead of `items`: a QGroundControl `.plan` or a `QGC WPL 110`
    /// file, relative to the scenario file (see [`crate::mission_file`]). Read when the scenario
    /// is parsed: its items replace `items` (in local coordinates) and this field is cleared;
    /// a scenario home left at (0, 0, 0) takes the file's home. Excludes `items`. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The mission items, flown in order. Default: none.
    pub items: Vec<MissionItemSpec>,
}

/// What a mission item does (`kind`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ItemKindName {
    /// `takeoff`: climb vertically to `z` (or `alt`) above the current horizontal position.
    Takeoff,
    /// `waypoint`: fly to (x, y, z) or (lat, lon, alt).
    #[default]
    Waypoint,
    /// `land`: descend to the ground at (x, y) or (lat, lon) (default: the previous item's
    /// horizontal position), then disarm.
    Land,
    /// `rtl`: fly back above home at the current altitude, then land there.
    Rtl,
}

/// Heading behaviour of an item (`yaw`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum YawName {
    /// `hold`: keep the heading the vehicle has when the item starts.
    #[default]
    Hold,
    /// `face_travel`: face the direction of travel.
    FaceTravel,
}

/// One `[[mission.items]]` table. A position is given either locally (`x`, `y`, `z`, m ENU about
/// home) or geodetically (`lat`, `lon` in degrees, `alt` in m on the home datum), never mixed.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionItemSpec {
    /// `takeoff`, `waypoint`, `land` or `rtl`. Default `waypoint`.
    pub kind: ItemKindName,
    /// East position, m. Required for a local waypoint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    /// North position, m. Required for a local waypoint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    /// Height above home, m (≥ 0). Required for a local waypoint and a take-off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// Latitude, degrees (WGS84). Required for a geodetic waypoint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    /// Longitude, degrees (WGS84). Required for a geodetic waypoint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
    /// Altitude, m, on the datum of `mission.home_alt`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alt: Option<f64>,
    /// `hold` or `face_travel`. Default `hold` (unless `yaw_deg` is given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw: Option<YawName>,
    /// Turn to this heading, degrees ENU (0 = east, counter-clockwise). Excludes `yaw`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    /// Acceptance radius, m (> 0). Default: `controller.limits.acceptance_radius_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceptance_radius_m: Option<f64>,
    /// Time to hold at the target once reached, s (≥ 0). Default 0.
    pub hold_s: f64,
    /// Cruise speed of the leg to this item, m/s (> 0). Default:
    /// `controller.limits.cruise_speed_mps`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// A scenario that could not be read, parsed or accepted.
///
/// Displays as ``<file>:<line>:<col>: field `<path>`: <what> (got <value>, expected <..>)``;
/// line and column are 1-based (column in characters). The location is omitted when unknown
/// (line 0), e.g. for a file that cannot be opened.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file (or origin) the text came from.
    pub origin: Box<str>,
    /// 1-based line of the offending key or value; 0 when not known.
    pub line: u32,
    /// 1-based column, in characters; 0 when not known.
    pub column: u32,
    /// Dotted path of the field (`sim.dt_s`, `pilot[3].t_s`); empty for the document as a whole.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// The offending value, as written or as read, if there is one.
    pub got: Option<String>,
    /// What was expected, if it can be said.
    pub expected: Option<String>,
}

impl ScenarioError {
    fn document(origin: &str, message: impl Into<String>) -> Self {
        Self {
            origin: origin.into(),
            line: 0,
            column: 0,
            field: String::new(),
            message: message.into(),
            got: None,
            expected: None,
        }
    }

    /// A semantic error of `field`, located later against the document.
    pub(crate) fn value(
        field: impl Into<String>,
        message: impl Into<String>,
        got: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self {
            origin: "".into(),
            line: 0,
            column: 0,
            field: field.into(),
            message: message.into(),
            got: Some(short_value(&got.to_string())),
            expected: Some(expected.into()),
        }
    }
}

/// `got` as shown in a message: a long number in exponent form (`1e300`, not 301 digits), and
/// anything else cut to 80 characters (a hostile file can make a value arbitrarily long).
fn short_value(got: &str) -> String {
    match got.parse::<f64>() {
        Ok(v) if got.len() > 24 => format!("{v:e}"),
        _ => clip(got, 80),
    }
}

/// Shows a string with its control characters escaped (`\u{1b}`), so that a message quoting a
/// hostile file cannot drive the terminal it is printed on.
struct Printable<'a>(&'a str);

impl fmt::Display for Printable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            if c.is_control() {
                write!(f, "{}", c.escape_default())?;
            } else {
                write!(f, "{c}")?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Printable(&self.origin))?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        write!(f, ": ")?;
        if !self.field.is_empty() {
            write!(f, "field `{}`: ", Printable(&self.field))?;
        }
        write!(f, "{}", Printable(&self.message))?;
        match (&self.got, &self.expected) {
            (Some(g), Some(e)) => write!(f, " (got {}, expected {})", Printable(g), Printable(e)),
            (Some(g), None) => write!(f, " (got {})", Printable(g)),
            (None, Some(e)) => write!(f, " (expected {})", Printable(e)),
            (None, None) => Ok(()),
        }
    }
}

impl std::error::Error for ScenarioError {}

// ---------------------------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------------------------

impl Scenario {
    /// The built-in default: the paper's forest-fire mission ([`FOREST_FIRE_TOML`]).
    pub fn forest_fire() -> Scenario {
        match Self::from_toml_str(FOREST_FIRE_TOML, FOREST_FIRE_ORIGIN) {
            Ok(s) => s,
            // The built-in file is checked by the crate's tests; reaching this is a build defect.
            Err(e) => panic!("the built-in scenario does not parse: {e}"),
        }
    }

    /// Parses and validates a scenario. `origin` names the text in error messages (the file
    /// name).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(too_large(origin, text.len() as u64));
        }
        let mut scenario: Scenario = match toml::from_str(text) {
            Ok(s) => s,
            Err(e) => {
                return Err(shape::section_as_array(text, origin)
                    .unwrap_or_else(|| locate_toml_error(text, origin, &e)))
            }
        };
        if scenario.name.is_empty() {
            scenario.name = default_name(origin);
        }
        crate::mission_file::resolve_scenario_file(&mut scenario, origin)
            .map_err(|e| locate_semantic_error(text, origin, e))?;
        scenario
            .validate()
            .map_err(|e| locate_semantic_error(text, origin, e))?;
        shape::check_parsed(text, origin, &scenario)?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file. The size limit [`MAX_FILE_BYTES`] is checked
    /// before the file is read whole, and the text must be UTF-8.
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        use std::io::Read;
        let origin = path.display().to_string();
        let file = std::fs::File::open(path)
            .map_err(|e| ScenarioError::document(&origin, format!("cannot open: {e}")))?;
        let mut bytes = Vec::new();
        file.take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| ScenarioError::document(&origin, format!("cannot read: {e}")))?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(too_large(&origin, bytes.len() as u64));
        }
        let text = match String::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let at = e.utf8_error().valid_up_to();
                let bytes = e.as_bytes();
                let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
                let (line, column) = spans::line_col(valid, at);
                return Err(ScenarioError {
                    line,
                    column,
                    got: Some(format!("byte 0x{:02x}", bytes[at])),
                    expected: Some("UTF-8 text".into()),
                    ..ScenarioError::document(&origin, "the file is not valid UTF-8")
                });
            }
        };
        Self::from_toml_str(&text, &origin)
    }

    /// The full default scenario as TOML, every field written out with its value and a comment
    /// (for `supertwist scenario --print-default`). It parses back to [`Scenario::forest_fire`].
    pub fn default_commented_toml() -> String {
        commented::write(&Self::forest_fire())
    }

    /// The scenario as TOML (no comments), e.g. to record what was run. Parses back to `self`.
    pub fn to_toml_string(&self) -> String {
        // Every field serialises (plain numbers, strings, arrays, tables).
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// The controller's configuration: `[controller.nominal]`, `.gains` and `.limits`.
    pub fn controller_config(&self) -> ControllerConfig {
        ControllerConfig {
            vehicle: (&self.controller.nominal).into(),
            gains: (&self.controller.gains).into(),
            limits: (&self.controller.limits).into(),
            attitude_law: self.controller.attitude_law.into(),
        }
    }

    /// Duration of the run, s.
    pub fn duration_s(&self) -> f64 {
        self.sim.duration_s
    }

    /// Number of plant steps of the run, ⌈duration / dt⌉ (with a 10⁻⁶ tolerance on rounding).
    pub fn steps(&self) -> u64 {
        (self.sim.duration_s / self.sim.dt_s - 1e-6).ceil().max(0.0) as u64
    }

    /// The mission in the controller's form, local ENU about home (geodetic items converted on
    /// WGS84). Take-off items keep the horizontal position of the previous item (the initial
    /// position for the first), land items without a position land at the previous item's.
    pub fn mission_items(&self) -> Vec<MissionItem> {
        let mut prev = self.sim.initial_position_m;
        let mut out = Vec::with_capacity(self.mission.items.len());
        for item in &self.mission.items {
            let (m, next) = resolve_item(item, &self.mission, prev);
            out.push(m);
            prev = next;
        }
        out
    }

    /// The (start, end) windows of the interval and gust wind components, s, sorted by start.
    pub fn wind_intervals(&self) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self
            .wind
            .iter()
            .filter_map(|w| match w {
                WindComponent::Interval { start_s, end_s, .. } => Some((*start_s, *end_s)),
                WindComponent::Gust {
                    start_s,
                    duration_s,
                    ..
                } => Some((*start_s, start_s + duration_s)),
                _ => None,
            })
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }

    /// Checks every value. Errors carry the field path; [`Scenario::from_toml_str`] adds the
    /// file, line and column.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        validate_name(&self.name)?;
        self.vehicle.validate().map_err(|e| {
            ScenarioError::value(
                format!("vehicle.{}", e.field),
                "invalid vehicle parameter",
                e.value,
                e.expected,
            )
        })?;
        validate_controller(&self.controller)?;
        validate_sim(&self.sim)?;
        validate_mission(&self.mission, &self.sim)?;
        validate_modes(&self.modes)?;
        validate_pilot(&self.pilot)?;
        if self.wind.len() > MAX_WIND_COMPONENTS {
            return Err(ScenarioError::value(
                format!("wind[{MAX_WIND_COMPONENTS}]"),
                "too many wind components",
                self.wind.len(),
                format!("at most {MAX_WIND_COMPONENTS}"),
            ));
        }
        Wind::new(self.wind.clone()).validate().map_err(|e| {
            ScenarioError::value(e.field, "invalid wind component", e.value, e.expected)
        })?;
        self.sensors.validate()?;
        self.campaign.validate()?;
        Ok(())
    }
}

fn too_large(origin: &str, len: u64) -> ScenarioError {
    ScenarioError {
        got: Some(if len > MAX_FILE_BYTES {
            format!("more than {MAX_FILE_BYTES} bytes")
        } else {
            format!("{len} bytes")
        }),
        expected: Some(format!("at most {MAX_FILE_BYTES} bytes (1 MiB)")),
        ..ScenarioError::document(origin, "the scenario file is too large")
    }
}

fn default_name(origin: &str) -> String {
    let stem = Path::new(origin)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("");
    if validate_name(stem).is_ok() && !stem.is_empty() {
        stem.to_string()
    } else {
        "scenario".into()
    }
}

fn validate_name(name: &str) -> Result<(), ScenarioError> {
    let ok = !name.is_empty()
        && name.chars().count() <= 64
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::value(
            "name",
            "not a usable scenario name",
            format!("{name:?}"),
            "1 to 64 of A-Z a-z 0-9 _ - . (not starting with `.`)",
        ))
    }
}

/// Builds the error message for a toml (syntax or serde) error: its span, and the path of the
/// key under that span.
fn locate_toml_error(text: &str, origin: &str, e: &toml::de::Error) -> ScenarioError {
    let (doc, _) = DeTable::parse_recoverable(text);
    let mut message = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return ScenarioError {
            message,
            ..ScenarioError::document(origin, "")
        };
    };
    let mut span = span;
    let mut field = spans::path_at(&doc, span.start);
    // serde reports a bad value of an internally tagged table (`[[wind]]`) at the table: point
    // at the value the message describes.
    if let Some((path, s)) = spans::key_described_by(&doc, &field, &message) {
        span = s;
        field = path;
    }
    let mut start = span.start;
    let snippet = text.get(span.clone()).unwrap_or("").trim();
    // A datetime reaches serde as a one-key map: say what it is.
    if snippet.parse::<toml::value::Datetime>().is_ok() {
        message = message.replacen("invalid type: map", "invalid type: datetime", 1);
    }
    // And a table is what TOML calls a map.
    message = message.replacen("invalid type: map", "invalid type: table", 1);
    // serde reports an unknown field of an internally tagged table (`[[wind]]`) at the table:
    // point at the key itself.
    if let Some(name) = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
    {
        let already = field == name || field.ends_with(&format!(".{name}"));
        if !already && !field.is_empty() {
            let key_path = format!("{field}.{name}");
            if let Some(s) = spans::span_of_path(&doc, &key_path) {
                start = key_span_start(text, s.start);
                field = key_path;
            }
        }
    }
    // A duplicate key is not in the recovered document: name it from its table header.
    if field.is_empty() && message.starts_with("duplicate key") && !snippet.is_empty() {
        let table = enclosing_header(text, start);
        field = if table.is_empty() {
            snippet.to_string()
        } else {
            format!("{table}.{snippet}")
        };
    }
    let bare = snippet.trim_matches('"');
    let got = (!snippet.is_empty()
        && snippet.len() <= 60
        && !snippet.contains('\n')
        && !snippet.starts_with("[[")
        && !message.contains(bare)
        && !field.ends_with(bare))
    .then(|| snippet.to_string());
    // A syntax error names no field: show the line it is on instead.
    let got = got.or_else(|| {
        let before = text.get(..start).unwrap_or("");
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line = text[line_start..].lines().next().unwrap_or("").trim();
        (field.is_empty() && !line.is_empty()).then(|| clip(line, 60))
    });
    let (line, column) = spans::line_col(text, start);
    ScenarioError {
        origin: origin.into(),
        line,
        column,
        field: clip(&field, 120),
        message: clip(&message, 400),
        got,
        expected: None,
    }
}

/// `s` cut to at most `n` characters, with `…` when cut (a hostile file can make the parser's
/// message or the key path arbitrarily long).
fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// Start of the `key = value` line holding byte `value_start` (the key's first character).
fn key_span_start(text: &str, value_start: usize) -> usize {
    let line_start = text[..value_start.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let indent = text[line_start..].len() - text[line_start..].trim_start().len();
    line_start + indent
}

/// The table path of the last `[table]` or `[[table]]` header before byte `offset`.
fn enclosing_header(text: &str, offset: usize) -> String {
    text[..offset.min(text.len())]
        .lines()
        .rev()
        .find_map(|l| {
            let l = l.trim();
            l.strip_prefix("[[")
                .and_then(|r| r.split("]]").next())
                .or_else(|| l.strip_prefix('[').and_then(|r| r.split(']').next()))
        })
        .map(|h| h.trim().to_string())
        .unwrap_or_default()
}

fn locate_semantic_error(text: &str, origin: &str, mut e: ScenarioError) -> ScenarioError {
    e.origin = origin.into();
    let (doc, _) = DeTable::parse_recoverable(text);
    let (line, column) = match spans::span_of_path(&doc, &e.field) {
        Some(span) => spans::line_col(text, span.start),
        // The field and its whole section took their defaults: the error is in the defaults'
        // combination; point at the start of the file.
        None => (1, 1),
    };
    e.line = line;
    e.column = column;
    e
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

fn check(
    ok: bool,
    field: impl FnOnce() -> String,
    got: impl fmt::Display,
    expected: &str,
) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::value(
            field(),
            "value out of range",
            got,
            expected.trim_end(),
        ))
    }
}

fn positive(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v > 0.0,
        || field.into(),
        v,
        &format!("a finite number > 0 {unit}"),
    )
}

fn non_negative(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v >= 0.0,
        || field.into(),
        v,
        &format!("a finite number ≥ 0 {unit}"),
    )
}

fn finite(field: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite(),
        || field.into(),
        v,
        &format!("a finite number {unit}"),
    )
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v >= lo && v <= hi,
        || field.into(),
        v,
        &format!("a number in [{lo}, {hi}] {unit}"),
    )
}

fn validate_controller(c: &ControllerSection) -> Result<(), ScenarioError> {
    let n = &c.nominal;
    let p = "controller.nominal";
    positive(&format!("{p}.mass"), n.mass, "kg")?;
    positive(&format!("{p}.arm_length"), n.arm_length, "m")?;
    positive(&format!("{p}.ixx"), n.ixx, "kg m²")?;
    positive(&format!("{p}.iyy"), n.iyy, "kg m²")?;
    positive(&format!("{p}.izz"), n.izz, "kg m²")?;
    non_negative(&format!("{p}.rotor_inertia"), n.rotor_inertia, "kg m²")?;
    positive(&format!("{p}.thrust_coeff"), n.thrust_coeff, "N s²/rad²")?;
    positive(&format!("{p}.torque_coeff"), n.torque_coeff, "N m s²/rad²")?;
    positive(&format!("{p}.gravity"), n.gravity, "m/s²")?;
    non_negative(&format!("{p}.omega_min"), n.omega_min, "rad/s")?;
    let hover = (n.mass * n.gravity / (4.0 * n.thrust_coeff)).sqrt();
    check(
        n.omega_min.is_finite() && n.omega_min < hover,
        || format!("{p}.omega_min"),
        n.omega_min,
        &format!("below the nominal hover speed {hover:.1} rad/s"),
    )?;
    check(
        n.omega_max.is_finite() && n.omega_max > hover,
        || format!("{p}.omega_max"),
        n.omega_max,
        &format!("a finite number above the nominal hover speed {hover:.1} rad/s"),
    )?;
    for (i, &v) in n.drag_accel_coeff.iter().enumerate() {
        non_negative(&format!("{p}.drag_accel_coeff[{i}]"), v, "1/m")?;
    }
    positive(
        &format!("{p}.motor_natural_freq"),
        n.motor_natural_freq,
        "rad/s",
    )?;
    positive(
        &format!("{p}.motor_damping"),
        n.motor_damping,
        "(dimensionless)",
    )?;

    let g = &c.gains;
    let p = "controller.gains";
    for i in 0..6 {
        positive(&format!("{p}.lambda[{i}]"), g.lambda[i], "")?;
        non_negative(&format!("{p}.alpha[{i}]"), g.alpha[i], "")?;
        non_negative(&format!("{p}.k[{i}]"), g.k[i], "1/s")?;
        positive(
            &format!("{p}.integral_limit[{i}]"),
            g.integral_limit[i],
            "(channel units)",
        )?;
        if i < 3 {
            positive(
                &format!("{p}.epsilon[{i}]"),
                g.epsilon[i],
                "(sigmoid channel)",
            )?;
        } else {
            non_negative(&format!("{p}.epsilon[{i}]"), g.epsilon[i], "")?;
        }
    }

    let l = &c.limits;
    let p = "controller.limits";
    check(
        l.tilt_max_rad.is_finite() && l.tilt_max_rad > 0.0 && l.tilt_max_rad < 1.5,
        || format!("{p}.tilt_max_rad"),
        l.tilt_max_rad,
        "a number in (0, 1.5) rad (below 86°)",
    )?;
    positive(
        &format!("{p}.yaw_rate_max_rads"),
        l.yaw_rate_max_rads,
        "rad/s",
    )?;
    positive(
        &format!("{p}.climb_rate_max_mps"),
        l.climb_rate_max_mps,
        "m/s",
    )?;
    positive(
        &format!("{p}.descent_rate_max_mps"),
        l.descent_rate_max_mps,
        "m/s",
    )?;
    check(
        l.throttle_deadzone.is_finite() && (0.0..0.5).contains(&l.throttle_deadzone),
        || format!("{p}.throttle_deadzone"),
        l.throttle_deadzone,
        "a number in [0, 0.5)",
    )?;
    positive(&format!("{p}.cruise_speed_mps"), l.cruise_speed_mps, "m/s")?;
    positive(&format!("{p}.accel_max_mps2"), l.accel_max_mps2, "m/s²")?;
    positive(
        &format!("{p}.takeoff_speed_mps"),
        l.takeoff_speed_mps,
        "m/s",
    )?;
    positive(&format!("{p}.land_speed_mps"), l.land_speed_mps, "m/s")?;
    positive(
        &format!("{p}.acceptance_radius_m"),
        l.acceptance_radius_m,
        "m",
    )?;
    check(
        l.min_tilt_cos.is_finite() && l.min_tilt_cos > 0.0 && l.min_tilt_cos <= 1.0,
        || format!("{p}.min_tilt_cos"),
        l.min_tilt_cos,
        "a number in (0, 1]",
    )?;
    Ok(())
}

fn validate_sim(s: &SimSection) -> Result<(), ScenarioError> {
    check(
        s.dt_s.is_finite() && s.dt_s >= MIN_DT_S && s.dt_s <= MAX_DT_S,
        || "sim.dt_s".into(),
        s.dt_s,
        &format!("a step in (0, {MAX_DT_S}] s of at least {MIN_DT_S:e} s"),
    )?;
    positive("sim.duration_s", s.duration_s, "s")?;
    check(
        s.duration_s >= s.dt_s,
        || "sim.duration_s".into(),
        s.duration_s,
        &format!("at least one step, dt = {} s", s.dt_s),
    )?;
    let steps = s.duration_s / s.dt_s;
    check(
        steps <= MAX_STEPS as f64,
        || "sim.duration_s".into(),
        s.duration_s,
        &format!(
            "at most {MAX_STEPS} steps of dt = {} s, i.e. ≤ {} s",
            s.dt_s,
            MAX_STEPS as f64 * s.dt_s
        ),
    )?;
    check(
        (1..=10_000).contains(&s.controller_every),
        || "sim.controller_every".into(),
        s.controller_every,
        "an integer in [1, 10000]",
    )?;
    check(
        s.controller_every as f64 * s.dt_s <= MAX_DT_S,
        || "sim.controller_every".into(),
        s.controller_every,
        &format!("a controller step controller_every · dt ≤ {MAX_DT_S} s"),
    )?;
    for (i, &v) in s.initial_position_m.iter().enumerate() {
        in_range(
            &format!("sim.initial_position_m[{i}]"),
            v,
            if i == 2 { 0.0 } else { -MAX_DISTANCE_M },
            MAX_DISTANCE_M,
            "m",
        )?;
    }
    finite("sim.initial_yaw_deg", s.initial_yaw_deg, "°")?;
    positive("sim.flyaway_distance_m", s.flyaway_distance_m, "m")?;
    Ok(())
}

fn validate_mission(m: &MissionSection, sim: &SimSection) -> Result<(), ScenarioError> {
    in_range("mission.home_lat", m.home_lat, -90.0, 90.0, "°")?;
    in_range("mission.home_lon", m.home_lon, -180.0, 180.0, "°")?;
    in_range("mission.home_alt", m.home_alt, -1.0e4, 1.0e5, "m")?;
    if m.items.len() > MAX_MISSION_ITEMS {
        return Err(ScenarioError::value(
            format!("mission.items[{MAX_MISSION_ITEMS}]"),
            "too many mission items",
            m.items.len(),
            format!("at most {MAX_MISSION_ITEMS} (the controller's on-board capacity)"),
        ));
    }
    let mut prev = sim.initial_position_m;
    for (i, it) in m.items.iter().enumerate() {
        let p = format!("mission.items[{i}]");
        validate_item(it, &p)?;
        if let Some(alt) = it.alt {
            // Before the conversion, which an absurd altitude would blame on lat or lon.
            in_range(
                &format!("{p}.alt"),
                alt,
                m.home_alt - MAX_DISTANCE_M,
                m.home_alt + MAX_DISTANCE_M,
                &format!("m, within {MAX_DISTANCE_M} m of mission.home_alt"),
            )?;
        }
        let (resolved, next) = resolve_item(it, m, prev);
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            let v = resolved.target[k];
            let field = if it.lat.is_some() || it.lon.is_some() || it.alt.is_some() {
                // ENU x is east (longitude), y north (latitude).
                format!("{p}.{}", ["lon", "lat", "alt"][k])
            } else {
                format!("{p}.{name}")
            };
            check(
                v.is_finite() && v.abs() <= MAX_DISTANCE_M,
                || field,
                v,
                &format!("a position within {MAX_DISTANCE_M} m of home (ENU {name} in m)"),
            )?;
        }
        if it.kind == ItemKindName::Waypoint || it.kind == ItemKindName::Takeoff {
            let field = if it.alt.is_some() { "alt" } else { "z" };
            check(
                resolved.target.z >= 0.0,
                || format!("{p}.{field}"),
                resolved.target.z,
                "a height ≥ 0 m above home (the ground)",
            )?;
        }
        prev = next;
    }
    Ok(())
}

fn validate_item(it: &MissionItemSpec, p: &str) -> Result<(), ScenarioError> {
    let local = [it.x, it.y, it.z];
    let geo = [it.lat, it.lon, it.alt];
    let has_local = local.iter().any(Option::is_some);
    let has_geo = geo.iter().any(Option::is_some);
    if has_local && has_geo {
        let field = if it.lat.is_some() {
            "lat"
        } else if it.lon.is_some() {
            "lon"
        } else {
            "alt"
        };
        return Err(ScenarioError::value(
            format!("{p}.{field}"),
            "local (x, y, z) and geodetic (lat, lon, alt) coordinates mixed in one item",
            "both",
            "either x, y, z or lat, lon, alt",
        ));
    }
    let (names, vals) = if has_geo {
        (["lat", "lon", "alt"], geo)
    } else {
        (["x", "y", "z"], local)
    };
    // Which coordinates each kind needs (n) and admits (a).
    let (need, admit): ([bool; 3], [bool; 3]) = match it.kind {
        ItemKindName::Waypoint => ([true; 3], [true; 3]),
        ItemKindName::Takeoff => ([false, false, true], [false, false, true]),
        ItemKindName::Land => ([false; 3], [true, true, false]),
        ItemKindName::Rtl => ([false; 3], [false; 3]),
    };
    let kind = match it.kind {
        ItemKindName::Waypoint => "waypoint",
        ItemKindName::Takeoff => "takeoff",
        ItemKindName::Land => "land",
        ItemKindName::Rtl => "rtl",
    };
    for k in 0..3 {
        if need[k] && vals[k].is_none() {
            return Err(ScenarioError::value(
                format!("{p}.{}", names[k]),
                format!("a {kind} item needs `{}`", names[k]),
                "nothing",
                "a number",
            ));
        }
        if !admit[k] && vals[k].is_some() {
            return Err(ScenarioError::value(
                format!("{p}.{}", names[k]),
                format!("a {kind} item takes no `{}`", names[k]),
                vals[k].unwrap_or_default(),
                match it.kind {
                    ItemKindName::Takeoff => "only z (or alt) on a takeoff",
                    ItemKindName::Land => "only x, y (or lat, lon) on a land",
                    _ => "no position on an rtl",
                },
            ));
        }
        if let Some(v) = vals[k] {
            finite(&format!("{p}.{}", names[k]), v, "")?;
        }
    }
    if has_geo {
        if let Some(lat) = it.lat {
            in_range(&format!("{p}.lat"), lat, -90.0, 90.0, "°")?;
        }
        if let Some(lon) = it.lon {
            in_range(&format!("{p}.lon"), lon, -180.0, 180.0, "°")?;
        }
    }
    if it.yaw.is_some() && it.yaw_deg.is_some() {
        return Err(ScenarioError::value(
            format!("{p}.yaw_deg"),
            "`yaw` and `yaw_deg` both given",
            "both",
            "either yaw = \"hold\" | \"face_travel\" or yaw_deg = <heading in degrees>",
        ));
    }
    if let Some(v) = it.yaw_deg {
        finite(&format!("{p}.yaw_deg"), v, "°")?;
    }
    if let Some(v) = it.acceptance_radius_m {
        positive(&format!("{p}.acceptance_radius_m"), v, "m")?;
    }
    non_negative(&format!("{p}.hold_s"), it.hold_s, "s")?;
    if let Some(v) = it.speed_mps {
        positive(&format!("{p}.speed_mps"), v, "m/s")?;
    }
    Ok(())
}

/// Local ENU (m) of a geodetic point about home.
fn geodetic_to_enu(lat: f64, lon: f64, alt: f64, m: &MissionSection) -> [f64; 3] {
    let (e, n, u) = map_3d::geodetic2enu(
        lat.to_radians(),
        lon.to_radians(),
        alt,
        m.home_lat.to_radians(),
        m.home_lon.to_radians(),
        m.home_alt,
        map_3d::Ellipsoid::WGS84,
    );
    [e, n, u]
}

/// The controller's item for `it`, given the previous item's position, and the position this
/// item leaves the vehicle at (for the next take-off or land without position).
fn resolve_item(
    it: &MissionItemSpec,
    m: &MissionSection,
    prev: [f64; 3],
) -> (MissionItem, [f64; 3]) {
    let has_geo = it.lat.is_some() || it.lon.is_some() || it.alt.is_some();
    let target = if has_geo {
        // Missing geodetic coordinates take the previous position's (only where the kind
        // admits their absence).
        let lat_lon_alt = [it.lat, it.lon, it.alt];
        let full = geodetic_to_enu(
            lat_lon_alt[0].unwrap_or(m.home_lat),
            lat_lon_alt[1].unwrap_or(m.home_lon),
            lat_lon_alt[2].unwrap_or(m.home_alt),
            m,
        );
        [
            if it.lat.is_some() || it.lon.is_some() {
                full[0]
            } else {
                prev[0]
            },
            if it.lat.is_some() || it.lon.is_some() {
                full[1]
            } else {
                prev[1]
            },
            if it.alt.is_some() { full[2] } else { prev[2] },
        ]
    } else {
        [
            it.x.unwrap_or(prev[0]),
            it.y.unwrap_or(prev[1]),
            it.z.unwrap_or(prev[2]),
        ]
    };
    let (kind, target, next) = match it.kind {
        ItemKindName::Takeoff => (
            ItemKind::Takeoff,
            [prev[0], prev[1], target[2]],
            [prev[0], prev[1], target[2]],
        ),
        ItemKindName::Waypoint => (ItemKind::Waypoint, target, target),
        ItemKindName::Land => (
            ItemKind::Land,
            [target[0], target[1], 0.0],
            [target[0], target[1], 0.0],
        ),
        ItemKindName::Rtl => (
            ItemKind::ReturnToLaunch,
            [0.0, 0.0, prev[2]],
            [0.0, 0.0, 0.0],
        ),
    };
    let yaw = match (it.yaw, it.yaw_deg) {
        (_, Some(deg)) => YawSetting::Heading(deg.to_radians()),
        (Some(YawName::FaceTravel), None) => YawSetting::FaceTravel,
        _ => YawSetting::Hold,
    };
    (
        MissionItem {
            kind,
            target: Vec3::new(target[0], target[1], target[2]),
            yaw,
            acceptance_radius_m: it.acceptance_radius_m,
            hold_s: it.hold_s,
            speed_mps: it.speed_mps,
        },
        next,
    )
}

fn validate_modes(modes: &[ModeRequest]) -> Result<(), ScenarioError> {
    if modes.len() > MAX_KEYFRAMES {
        return Err(ScenarioError::value(
            format!("modes[{MAX_KEYFRAMES}]"),
            "too many mode requests",
            modes.len(),
            format!("at most {MAX_KEYFRAMES}"),
        ));
    }
    let mut prev = 0.0;
    for (i, m) in modes.iter().enumerate() {
        non_negative(&format!("modes[{i}].t_s"), m.t_s, "s")?;
        check(
            m.t_s >= prev,
            || format!("modes[{i}].t_s"),
            m.t_s,
            &format!("≥ the previous request's time {prev} s (requests sorted by time)"),
        )?;
        prev = m.t_s;
    }
    Ok(())
}

fn validate_pilot(keys: &[StickKeyframe]) -> Result<(), ScenarioError> {
    if keys.len() > MAX_KEYFRAMES {
        return Err(ScenarioError::value(
            format!("pilot[{MAX_KEYFRAMES}]"),
            "too many stick keyframes",
            keys.len(),
            format!("at most {MAX_KEYFRAMES}"),
        ));
    }
    let mut prev = 0.0;
    for (i, k) in keys.iter().enumerate() {
        let p = format!("pilot[{i}]");
        non_negative(&format!("{p}.t_s"), k.t_s, "s")?;
        check(
            k.t_s >= prev,
            || format!("{p}.t_s"),
            k.t_s,
            &format!("≥ the previous keyframe's time {prev} s (keyframes sorted by time)"),
        )?;
        prev = k.t_s;
        in_range(&format!("{p}.roll"), k.roll, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.pitch"), k.pitch, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.yaw"), k.yaw, -1.0, 1.0, "(stick)")?;
        in_range(&format!("{p}.throttle"), k.throttle, 0.0, 1.0, "(stick)")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_text_is_the_default_scenario() {
        let s = Scenario::from_toml_str("", "empty.toml").unwrap();
        assert_eq!(s.name, "empty");
        assert_eq!(
            Scenario {
                name: "empty".into(),
                ..Scenario::default()
            },
            s
        );
    }

    #[test]
    fn defaults_mirror_the_control_crate() {
        let s = Scenario::default();
        assert_eq!(s.controller_config(), ControllerConfig::default());
    }

    #[test]
    fn geodetic_point_north_of_home_is_positive_y() {
        let m = MissionSection {
            home_lat: 20.0,
            home_lon: -103.0,
            home_alt: 1500.0,
            ..MissionSection::default()
        };
        // One arc-second of latitude ≈ 30.7 m at 20° N.
        let p = geodetic_to_enu(20.0 + 1.0 / 3600.0, -103.0, 1510.0, &m);
        assert!(p[0].abs() < 1e-6, "{p:?}");
        assert!((p[1] - 30.71).abs() < 0.05, "{p:?}");
        assert!((p[2] - 10.0).abs() < 1e-3, "{p:?}");
    }

    #[test]
    fn takeoff_and_land_take_the_previous_horizontal_position() {
        let text = "[sim]\ninitial_position_m = [1.0, 2.0, 0.0]\n[[mission.items]]\nkind = \"takeoff\"\nz = 5.0\n[[mission.items]]\nx = 10.0\ny = 0.0\nz = 5.0\n[[mission.items]]\nkind = \"land\"\n";
        let s = Scenario::from_toml_str(text, "t.toml").unwrap();
        let items = s.mission_items();
        assert_eq!(items[0].target, Vec3::new(1.0, 2.0, 5.0));
        assert_eq!(items[2].kind, ItemKind::Land);
        assert_eq!(items[2].target, Vec3::new(10.0, 0.0, 0.0));
    }
}
