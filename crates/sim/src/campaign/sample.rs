//! Seeds and the sampling of one variant.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use supertwist_model::WindComponent;

use super::spec::{CampaignSection, Dist, NORMAL_TRUNCATION_SD};
use crate::scenario::limits::{MAX_KEYFRAMES, MAX_WIND_COMPONENTS};
use crate::scenario::schema::Scenario;
use crate::schedule::{ModeName, ModeRequest};

/// MIL-F-8785C light-turbulence intensities at 10 m, m/s (the model crate's Dryden default):
/// the scale of `campaign.wind.dryden_intensity`.
pub const DRYDEN_LIGHT_SIGMA_MPS: [f64; 3] = [1.46, 1.46, 0.77];

/// Stream numbers of the sampling categories, on the run seed's ChaCha8 generator. Distinct
/// from the sensor suite's streams 1–4 of the same seed.
const STREAM_PLANT: u64 = 101;
const STREAM_WIND: u64 = 102;
const STREAM_SENSORS: u64 = 103;
const STREAM_INITIAL: u64 = 104;
const STREAM_SWITCHING: u64 = 105;

/// The seed of run `index` of the campaign with seed `campaign_seed`: the first 64-bit output of
/// ChaCha8 seeded with `SeedableRng::seed_from_u64(campaign_seed)`, on stream `index`, shifted
/// right by one bit ([`seed63`]).
///
/// It depends on (S, index) only, so results do not depend on the thread count, the order of
/// scheduling or the sharding; rand_chacha's output is specified and portable.
pub fn run_seed(campaign_seed: u64, index: u64) -> u64 {
    let mut r = ChaCha8Rng::seed_from_u64(campaign_seed);
    r.set_stream(index);
    seed63(r.next_u64())
}

/// A drawn seed kept to 63 bits: a variant's `scenario.toml` holds its seeds as TOML integers,
/// which are signed 64-bit, so a seed of 2⁶³ or more would not read back.
fn seed63(x: u64) -> u64 {
    x >> 1
}

fn stream(seed: u64, s: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(s);
    r
}

impl Dist {
    /// One draw.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Dist::Uniform([lo, hi]) => {
                let u: f64 = rng.random();
                lo + (hi - lo) * u
            }
            Dist::Normal([m, sd]) => {
                for _ in 0..64 {
                    let n: f64 = StandardNormal.sample(rng);
                    if n.abs() <= NORMAL_TRUNCATION_SD {
                        return m + sd * n;
                    }
                }
                // P(64 draws all beyond 3σ) ≈ 1e-165: unreachable in practice.
                m
            }
        }
    }
}

/// One variant of a campaign: the perturbed scenario and the sampled values.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Run index (0-based).
    pub index: u64,
    /// The run's seed ([`run_seed`]); also the variant's `sim.seed` (sensor noise).
    pub seed: u64,
    /// The scenario to run: plant, wind, sensors, initial state and modes perturbed.
    pub scenario: Scenario,
    /// The sampled values, in the order of [`sampled_columns`].
    pub sampled: Vec<f64>,
}

/// Names of the sampled values of a campaign (the `campaign.csv` columns after the status), in
/// the order [`variant`] samples them. Named after the scenario field they set (absolute
/// values), or `wind.*`, `switching.*` for what is added.
pub fn sampled_columns(c: &CampaignSection) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    let mut push = |s: &str| v.push(s.to_string());
    let p = &c.plant;
    if p.mass.is_some() {
        push("vehicle.mass");
    }
    if p.inertia.is_some() {
        push("vehicle.ixx");
        push("vehicle.iyy");
        push("vehicle.izz");
    }
    if p.thrust_coeff.is_some() {
        push("vehicle.thrust_coeff");
    }
    if p.torque_coeff.is_some() {
        push("vehicle.torque_coeff");
    }
    if p.drag.is_some() {
        for k in 0..3 {
            push(&format!("vehicle.drag_coeff[{k}]"));
        }
        for k in 0..3 {
            push(&format!("vehicle.rotational_drag_coeff[{k}]"));
        }
    }
    if p.motor_freq.is_some() {
        push("vehicle.motor_natural_freq");
    }
    if p.motor_damping.is_some() {
        push("vehicle.motor_damping");
    }
    let w = &c.wind;
    if w.constant_speed_mps.is_some() {
        push("wind.constant_speed_mps");
        push("wind.constant_toward_deg");
    }
    if w.gust_speed_mps.is_some() {
        for g in 0..w.gusts {
            push(&format!("wind.gust{g}_speed_mps"));
            push(&format!("wind.gust{g}_toward_deg"));
            push(&format!("wind.gust{g}_start_s"));
            push(&format!("wind.gust{g}_duration_s"));
        }
    }
    if w.dryden_intensity.is_some() {
        push("wind.dryden_intensity");
    }
    let s = &c.sensors;
    for (name, d) in [
        ("sensors.gps.rate_hz", &s.gps_rate_hz),
        ("sensors.gps.noise_m", &s.gps_noise_m),
        ("sensors.gps.velocity_noise_mps", &s.gps_velocity_noise_mps),
        ("sensors.gps.latency_s", &s.gps_latency_s),
        ("sensors.gps.dropout_rate_per_s", &s.gps_dropout_rate_per_s),
        ("sensors.baro.noise_m", &s.baro_noise_m),
        ("sensors.baro.bias_m", &s.baro_bias_m),
        (
            "sensors.baro.climb_rate_noise_mps",
            &s.baro_climb_rate_noise_mps,
        ),
        ("sensors.imu.euler_noise_rad", &s.euler_noise_rad),
    ] {
        if d.is_some() {
            push(name);
        }
    }
    if s.euler_bias_rad.is_some() {
        for k in 0..3 {
            push(&format!("sensors.imu.euler_bias_rad[{k}]"));
        }
    }
    if s.rate_noise_rads.is_some() {
        push("sensors.imu.rate_noise_rads");
    }
    let i = &c.initial;
    if i.horizontal_m.is_some() {
        push("sim.initial_position_m[0]");
        push("sim.initial_position_m[1]");
    }
    if i.height_m.is_some() {
        push("sim.initial_position_m[2]");
    }
    if i.yaw_deg.is_some() {
        push("sim.initial_yaw_deg");
    }
    if c.switching.enabled {
        push("switching.requests");
    }
    v
}

/// Variant `index` of the campaign of `base` (its `[campaign]` section) with seed
/// `campaign_seed`. Each category (plant, wind, sensors, initial state, switching) draws from its
/// own ChaCha8 stream of the run seed, in the order of [`sampled_columns`], so adding a
/// distribution to one category does not change the draws of another. The result is not
/// validated here: the engine validates it (an impossible combination ends as `invalid`).
pub fn variant(base: &Scenario, campaign_seed: u64, index: u64) -> Variant {
    let c = &base.campaign;
    let seed = run_seed(campaign_seed, index);
    let mut s = base.clone();
    s.sim.seed = seed;
    let mut sampled = Vec::new();

    // Plant: relative factors on the true parameters.
    let mut r = stream(seed, STREAM_PLANT);
    let v = &mut s.vehicle;
    let p = &c.plant;
    let mut scale =
        |d: &Option<Dist>, x: &mut f64, sampled: &mut Vec<f64>| scaled(d, x, &mut r, sampled);
    scale(&p.mass, &mut v.mass, &mut sampled);
    scale(&p.inertia, &mut v.ixx, &mut sampled);
    scale(&p.inertia, &mut v.iyy, &mut sampled);
    // A rigid body has I_z ≤ I_x + I_y (equality for a flat one, as the default vehicle):
    // clamped there, so that the variant stays a physical body.
    let izz_max = v.ixx + v.iyy;
    scale(&p.inertia, &mut v.izz, &mut sampled);
    if p.inertia.is_some() && v.izz > izz_max {
        v.izz = izz_max;
        if let Some(last) = sampled.last_mut() {
            *last = izz_max;
        }
    }
    scale(&p.thrust_coeff, &mut v.thrust_coeff, &mut sampled);
    scale(&p.torque_coeff, &mut v.torque_coeff, &mut sampled);
    for k in 0..3 {
        scale(&p.drag, &mut v.drag_coeff[k], &mut sampled);
    }
    for k in 0..3 {
        scale(&p.drag, &mut v.rotational_drag_coeff[k], &mut sampled);
    }
    scale(&p.motor_freq, &mut v.motor_natural_freq, &mut sampled);
    scale(&p.motor_damping, &mut v.motor_damping, &mut sampled);

    // Wind: added components.
    let mut r = stream(seed, STREAM_WIND);
    let w = &c.wind;
    let duration = base.sim.duration_s;
    let horizontal = |speed: f64, toward_deg: f64| {
        let a = toward_deg.to_radians();
        [speed * a.cos(), speed * a.sin(), 0.0]
    };
    let mut added = Vec::new();
    if let Some(d) = &w.constant_speed_mps {
        let speed = d.sample(&mut r).max(0.0);
        let toward = 360.0 * r.random::<f64>();
        sampled.extend([speed, toward]);
        added.push(WindComponent::Constant {
            velocity: horizontal(speed, toward),
        });
    }
    if let Some(d) = &w.gust_speed_mps {
        for _ in 0..w.gusts {
            let speed = d.sample(&mut r).max(0.0);
            let toward = 360.0 * r.random::<f64>();
            let length = Dist::Uniform(w.gust_duration_s).sample(&mut r).max(0.01);
            let start = (duration - length).max(0.0) * r.random::<f64>();
            sampled.extend([speed, toward, start, length]);
            added.push(WindComponent::Gust {
                velocity: horizontal(speed, toward),
                start_s: start,
                duration_s: length,
            });
        }
    }
    if let Some(d) = &w.dryden_intensity {
        let k = d.sample(&mut r).max(0.0);
        let dryden_seed = seed63(r.next_u64());
        sampled.push(k);
        added.push(WindComponent::Dryden {
            sigma_mps: DRYDEN_LIGHT_SIGMA_MPS.map(|x| k * x),
            length_m: [67.4, 67.4, 10.0],
            airspeed_mps: 5.0,
            seed: dryden_seed,
        });
    }
    // Beyond the limit the variant would not validate: keep what fits (the columns still hold
    // what was drawn, so a replay is the same).
    let room = MAX_WIND_COMPONENTS.saturating_sub(s.wind.len());
    s.wind.extend(added.into_iter().take(room));

    // Sensors: replaced values.
    let mut r = stream(seed, STREAM_SENSORS);
    let sp = &c.sensors;
    let sn = &mut s.sensors;
    let mut set = |d: &Option<Dist>, x: &mut f64, sampled: &mut Vec<f64>| {
        if let Some(d) = d {
            *x = d.sample(&mut r);
            sampled.push(*x);
        }
    };
    set(&sp.gps_rate_hz, &mut sn.gps.rate_hz, &mut sampled);
    set(&sp.gps_noise_m, &mut sn.gps.noise_m, &mut sampled);
    set(
        &sp.gps_velocity_noise_mps,
        &mut sn.gps.velocity_noise_mps,
        &mut sampled,
    );
    set(&sp.gps_latency_s, &mut sn.gps.latency_s, &mut sampled);
    set(
        &sp.gps_dropout_rate_per_s,
        &mut sn.gps.dropout_rate_per_s,
        &mut sampled,
    );
    set(&sp.baro_noise_m, &mut sn.baro.noise_m, &mut sampled);
    set(&sp.baro_bias_m, &mut sn.baro.bias_m, &mut sampled);
    set(
        &sp.baro_climb_rate_noise_mps,
        &mut sn.baro.climb_rate_noise_mps,
        &mut sampled,
    );
    let mut euler_noise = f64::NAN;
    set(&sp.euler_noise_rad, &mut euler_noise, &mut sampled);
    if sp.euler_noise_rad.is_some() {
        sn.imu.euler_noise_rad = [euler_noise; 3];
    }
    for k in 0..3 {
        set(
            &sp.euler_bias_rad,
            &mut sn.imu.euler_bias_rad[k],
            &mut sampled,
        );
    }
    let mut rate_noise = f64::NAN;
    set(&sp.rate_noise_rads, &mut rate_noise, &mut sampled);
    if sp.rate_noise_rads.is_some() {
        sn.imu.rate_noise_rads = [rate_noise; 3];
    }

    // Initial-condition offsets.
    let mut r = stream(seed, STREAM_INITIAL);
    let i = &c.initial;
    let p0 = &mut s.sim.initial_position_m;
    if let Some(d) = &i.horizontal_m {
        p0[0] += d.sample(&mut r);
        p0[1] += d.sample(&mut r);
        sampled.extend([p0[0], p0[1]]);
    }
    if let Some(d) = &i.height_m {
        p0[2] = (p0[2] + d.sample(&mut r)).max(0.0);
        sampled.push(p0[2]);
    }
    if let Some(d) = &i.yaw_deg {
        s.sim.initial_yaw_deg += d.sample(&mut r);
        sampled.push(s.sim.initial_yaw_deg);
    }

    // Random switching.
    if c.switching.enabled {
        let mut r = stream(seed, STREAM_SWITCHING);
        let sw = &c.switching;
        let end = sw.end_s.unwrap_or(duration).min(duration);
        // The scenario's requests from a given end_s on are kept, after the random ones.
        let kept_after: Vec<ModeRequest> = match sw.end_s {
            Some(e) => s
                .modes
                .iter()
                .filter(|m| m.t_s >= e.max(sw.start_s))
                .cloned()
                .collect(),
            None => Vec::new(),
        };
        s.modes.retain(|m| m.t_s < sw.start_s);
        let [lo, hi] = sw.dwell_s;
        let mut t = sw.start_s;
        let mut last: Option<ModeName> = None;
        let mut n = 0u64;
        while t < end && s.modes.len() < MAX_KEYFRAMES {
            let mode = draw_mode(&sw.modes, last, &mut r);
            s.modes.push(ModeRequest { t_s: t, mode });
            last = Some(mode);
            n += 1;
            t += lo + (hi - lo) * r.random::<f64>();
        }
        let room = MAX_KEYFRAMES.saturating_sub(s.modes.len());
        s.modes.extend(kept_after.into_iter().take(room));
        sampled.push(n as f64);
    }

    Variant {
        index,
        seed,
        scenario: s,
        sampled,
    }
}

/// Scales `x` by 1 + a draw of `d` (if set) and records the result.
fn scaled(d: &Option<Dist>, x: &mut f64, r: &mut ChaCha8Rng, sampled: &mut Vec<f64>) {
    if let Some(d) = d {
        *x *= 1.0 + d.sample(r);
        sampled.push(*x);
    }
}

/// A mode drawn uniformly from `modes`, other than `last` when there is a choice.
fn draw_mode(modes: &[ModeName], last: Option<ModeName>, r: &mut ChaCha8Rng) -> ModeName {
    let others = modes.iter().filter(|m| Some(**m) != last).count();
    if others == 0 {
        return modes[0];
    }
    let k = r.random_range(0..others);
    modes
        .iter()
        .filter(|m| Some(**m) != last)
        .nth(k)
        .copied()
        .unwrap_or(modes[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::spec::SwitchingSpec;

    #[test]
    fn run_seeds_differ_by_index_and_campaign_seed_and_are_stable() {
        assert_eq!(run_seed(1, 2), run_seed(1, 2));
        assert_ne!(run_seed(1, 2), run_seed(1, 3));
        assert_ne!(run_seed(1, 2), run_seed(2, 2));
    }

    /// Every seed a variant holds fits a TOML integer, so that its `scenario.toml` reads back
    /// (a seed of 2⁶³ or more once made the written file unreadable).
    #[test]
    fn a_variant_with_turbulence_reads_back_from_its_toml() {
        let text = r#"
[campaign.wind]
dryden_intensity = { uniform = [0.0, 1.0] }
"#;
        let base = Scenario::from_toml_str(text, "t.toml").unwrap();
        let mut high = 0;
        for i in 0..64 {
            let v = variant(&base, 0, i);
            let toml = v.scenario.to_toml_string();
            let back = Scenario::from_toml_str(&toml, "variant.toml")
                .unwrap_or_else(|e| panic!("variant {i} does not read back: {e}"));
            assert_eq!(back.sim.seed, v.scenario.sim.seed);
            high += usize::from(run_seed(0, i) >= 1 << 62);
        }
        assert!(
            high > 10,
            "the draws cover the high half of the 63-bit range"
        );
    }

    #[test]
    fn uniform_and_truncated_normal_draws_stay_in_their_support() {
        let mut r = stream(3, 0);
        let u = Dist::Uniform([-0.2, 0.2]);
        let n = Dist::Normal([1.0, 0.5]);
        let mut sum = 0.0;
        for _ in 0..10_000 {
            let x = u.sample(&mut r);
            assert!((-0.2..=0.2).contains(&x));
            let y = n.sample(&mut r);
            assert!((-0.5..=2.5).contains(&y));
            sum += y;
        }
        assert!((sum / 10_000.0 - 1.0).abs() < 0.02);
    }

    #[test]
    fn columns_match_the_sampled_values_for_every_category() {
        let text = r#"
[campaign.plant]
mass = { uniform = [-0.2, 0.2] }
inertia = { uniform = [-0.2, 0.2] }
thrust_coeff = { normal = [0.0, 0.05] }
torque_coeff = { uniform = [-0.2, 0.2] }
drag = { uniform = [-0.5, 0.5] }
motor_freq = { uniform = [-0.2, 0.2] }
motor_damping = { uniform = [-0.2, 0.2] }
[campaign.wind]
constant_speed_mps = { uniform = [0.0, 3.0] }
gust_speed_mps = { uniform = [0.0, 3.0] }
gusts = 2
dryden_intensity = { uniform = [0.0, 1.0] }
[campaign.sensors]
gps_rate_hz = { uniform = [5.0, 10.0] }
gps_noise_m = { uniform = [0.0, 0.3] }
gps_velocity_noise_mps = { uniform = [0.0, 0.1] }
gps_latency_s = { uniform = [0.0, 0.2] }
gps_dropout_rate_per_s = { uniform = [0.0, 0.05] }
baro_noise_m = { uniform = [0.0, 0.1] }
baro_bias_m = { uniform = [-0.5, 0.5] }
baro_climb_rate_noise_mps = { uniform = [0.0, 0.1] }
euler_noise_rad = { uniform = [0.0, 0.01] }
euler_bias_rad = { uniform = [-0.01, 0.01] }
rate_noise_rads = { uniform = [0.0, 0.01] }
[campaign.initial]
horizontal_m = { uniform = [-1.0, 1.0] }
height_m = { uniform = [0.0, 1.0] }
yaw_deg = { uniform = [-10.0, 10.0] }
[campaign.switching]
enabled = true
"#;
        let s = Scenario::from_toml_str(text, "all.toml").unwrap();
        let cols = sampled_columns(&s.campaign);
        let v = variant(&s, 9, 4);
        assert_eq!(cols.len(), v.sampled.len(), "{cols:?}");
        // The named fields hold the sampled values.
        let at = |name: &str| v.sampled[cols.iter().position(|c| c == name).unwrap()];
        assert_eq!(at("vehicle.mass"), v.scenario.vehicle.mass);
        assert_eq!(at("vehicle.izz"), v.scenario.vehicle.izz);
        assert_eq!(
            at("sensors.gps.latency_s"),
            v.scenario.sensors.gps.latency_s
        );
        assert_eq!(
            at("sim.initial_position_m[1]"),
            v.scenario.sim.initial_position_m[1]
        );
        assert_eq!(at("switching.requests") as usize, v.scenario.modes.len());
        assert_eq!(v.scenario.wind.len(), 4);
        assert!(v.scenario.validate().is_ok(), "{:?}", v.scenario.validate());
        // The controller keeps its nominal values.
        assert_eq!(v.scenario.controller, s.controller);
        assert_eq!(v.scenario.sim.seed, v.seed);
    }

    #[test]
    fn categories_draw_from_independent_streams() {
        let mut a = Scenario::default();
        a.campaign.plant.mass = Some(Dist::Uniform([-0.2, 0.2]));
        let mut b = a.clone();
        b.campaign.wind.constant_speed_mps = Some(Dist::Uniform([0.0, 2.0]));
        let (va, vb) = (variant(&a, 5, 7), variant(&b, 5, 7));
        assert_eq!(va.scenario.vehicle.mass, vb.scenario.vehicle.mass);
        assert_ne!(va.scenario.wind, vb.scenario.wind);
    }

    #[test]
    fn random_switching_respects_dwell_times_and_never_repeats_a_mode() {
        let mut s = Scenario::default();
        s.sim.duration_s = 60.0;
        s.campaign.switching = SwitchingSpec {
            enabled: true,
            start_s: 2.0,
            ..SwitchingSpec::default()
        };
        for i in 0..20 {
            let v = variant(&s, 1, i);
            let m = &v.scenario.modes;
            assert!(m.len() >= 12 && m.len() <= 291, "{}", m.len());
            assert_eq!(m[0].t_s, 2.0);
            for w in m.windows(2) {
                let dwell = w[1].t_s - w[0].t_s;
                assert!((0.2..=5.0).contains(&dwell), "{dwell}");
                assert_ne!(w[0].mode, w[1].mode);
            }
            assert!(m.last().unwrap().t_s < 60.0);
        }
    }
}
