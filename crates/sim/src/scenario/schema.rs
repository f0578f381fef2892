//! The sections of a scenario and their defaults.

use serde::{Deserialize, Serialize};
use supertwist_control::ControllerConfig;
use supertwist_model::{Dynamics, Integrator, Params, WindComponent};

use super::battery::BatterySection;
use super::sensors::{EstimatorSection, SensorsSection};
use crate::campaign::spec::CampaignSection;
use crate::pilot::StickKeyframe;
use crate::schedule::{ModeName, ModeRequest};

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
    /// `[controller.nominal]`, `[controller.gains]`, `[controller.limits]`: the controller's
    /// nominal parameters, gains and limits, the control crate's own type. Default: its
    /// `Default` (Table I, the paper's gains, documented limits).
    pub controller: ControllerConfig,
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
    /// `[estimator]`: the sensors' outputs as they are, or the navigation filter. Default
    /// `truth`.
    pub estimator: EstimatorSection,
    /// Monte-Carlo campaign distributions (`supertwist campaign`). Default: nothing varies.
    pub campaign: CampaignSection,
    /// `[battery]`: the battery pack and the low-battery failsafe. Default: a full 4S 5000 mAh
    /// pack, simulated and reported, not acting on the flight.
    pub battery: BatterySection,
    /// `[log]`: how the run's logs are written. Default: PX4's logger rates for `log.ulg`.
    pub log: LogSection,
}

/// `[log]`: how the run's logs are written (`log.csv`'s rate is the command line's
/// `--log-every`/`--log-full`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct LogSection {
    /// `"px4_default"` (default): each `log.ulg` topic at the interval of PX4's default logger
    /// profile with its rate-controller bit (250 Hz body rates, 100 Hz attitude, 50 Hz
    /// position, 10 Hz status, ...); `"full"`: every topic at every plant step (about ten times
    /// larger).
    pub ulog_rates: UlogRates,
}

/// `[log] ulog_rates`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UlogRates {
    /// PX4's default logger profile.
    #[default]
    Px4Default,
    /// Every topic at every plant step.
    Full,
}

impl Default for Scenario {
    /// Every section at its default, named `scenario`.
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            vehicle: Params::default(),
            controller: ControllerConfig::default(),
            sim: SimSection::default(),
            mission: MissionSection::default(),
            modes: Vec::new(),
            pilot: Vec::new(),
            wind: Vec::new(),
            sensors: SensorsSection::default(),
            estimator: EstimatorSection::default(),
            log: LogSection::default(),
            campaign: CampaignSection::default(),
            battery: BatterySection::default(),
        }
    }
}

/// `[sim]`: how the plant and the controller are coupled and run.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSection {
    /// Plant step dt, s, in (0, 0.1]. Default 0.001 (the paper's fixed step).
    pub dt_s: f64,
    /// Duration of the run, s (> 0, and at most [`MAX_STEPS`](super::MAX_STEPS) steps). Default 80 (the paper's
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

impl Scenario {
    /// The controller's configuration: `[controller.nominal]`, `.gains` and `.limits`.
    pub fn controller_config(&self) -> ControllerConfig {
        self.controller
    }

    /// Duration of the run, s.
    pub fn duration_s(&self) -> f64 {
        self.sim.duration_s
    }

    /// Whether the controller's estimate can differ from the truth: the navigation filter runs
    /// (`[estimator] kind = "ekf"`), or a sensor model is on.
    pub fn estimate_differs(&self) -> bool {
        self.estimator.kind == crate::scenario::sensors::EstimatorKind::Ekf
            || !self.sensors.is_perfect()
    }

    /// The columns of `log.csv` for this scenario: the estimate and sensor groups only where
    /// the estimate can differ from the truth ([`Self::estimate_differs`]).
    pub fn csv_layout(&self) -> crate::log::CsvLayout {
        let differs = self.estimate_differs();
        crate::log::CsvLayout {
            estimate: differs,
            sensors: differs,
        }
    }

    /// Number of plant steps of the run, ⌈duration / dt⌉ (with a 10⁻⁶ tolerance on rounding).
    pub fn steps(&self) -> u64 {
        (self.sim.duration_s / self.sim.dt_s - 1e-6).ceil().max(0.0) as u64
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
}
