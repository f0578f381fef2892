//! The bound δ_i of Assumption 1 (eq. 31), |f̄_i| ≤ δ_i |σ_i|^½, estimated from a logged flight.
//!
//! # The perturbation
//! For each channel i of [x, y, z, φ, θ, ψ] the sliding dynamics are σ̇_i = f̄_i − V_i
//! (eq. 10, 12, 14, 20, 24, 26), so the paper's perturbation is reconstructed as
//! **f̄_i = σ̇_i + V_i**, with
//! - σ̇_i by a forward difference of the logged σ_i, (σ[k+1] − σ[k]) / (t[k+1] − t[k]): with the
//!   controller held over the plant step (the engine's zero-order hold), this pairs each σ̇ with
//!   the V that produced it (with `--log-every N > 1` it spans N steps and is an approximation);
//! - V_i from the logged commanded U1..U4 and the logged true state, with the scenario's
//!   *nominal* parameters (those the controller believes):
//!   - φ, θ, ψ: V = U2/I_x, U3/I_y, U4/I_z (eq. 16);
//!   - z: V = cos φ cos θ · U1/m (eq. 20);
//!   - x: V = (U1/m)·U_x, U_x = sin φ sin ψ + cos φ sin θ cos ψ (eq. 23);
//!   - y: V = (U1/m)·U_y, U_y = −sin φ cos ψ + cos φ sin θ sin ψ (eq. 25).
//!
//!   (The paper prints V_1 = −(U1/m)U_x with σ̇_1 = z̈_1 − f̄_1 − V_1; differentiating
//!   σ_1 = ż_1 + k_1 z_1 with z̈_1 of eq. (23) gives σ̇_1 = f̄_1 − (U1/m)U_x, hence the sign here.)
//!
//! # What the STA sees: the residual (the default)
//! The paper's f̄_i contains terms the controller knows and feeds forward (crate
//! `supertwist-control`, `laws`): V_i = STA_i(σ_i) + f̂_i, so the STA's own loop is
//! σ̇_i = (f̄_i − f̂_i) − STA_i(σ_i), and Theorems 1–2 are about the bound on **f̄_i − f̂_i**. The
//! paper's f̄_5 = z̈_r + g + A_6 + k_5 ż_5, for one, contains g, which no gain is meant to reject.
//! [`Perturbation::Residual`] subtracts f̂_i as the laws compute it, rebuilt from the log:
//! - k_i ż_i with ż_i = σ_i − k_i z_i and z_i = ref − state (exact, no differentiation);
//! - x, y, z: the reference acceleration by a central second difference of the logged reference
//!   (smooth trajectories; 0 when holding), g for z, and the nominal drag feed-forward
//!   `drag_accel_coeff · v|v|`;
//! - φ, θ: the Coriolis and gyroscopic terms of the attitude law, with ω_r = ω1 − ω2 + ω3 − ω4
//!   from the logged (actual) rotor speeds, where the controller uses its previous commands; the
//!   laws feed no φ̈_r, θ̈_r;
//! - ψ: the Coriolis term and ψ̈_r by a central second difference of the logged yaw reference.
//!
//! [`Perturbation::Paper`] keeps f̄_i = σ̇_i + V_i, as the paper defines it.
//!
//! # The estimate
//! δ_i = max |f̄_i| / |σ_i|^½ over the samples that count:
//! - the channel is active in the sample's mode (x, y in GPS fixed and autonomous; z in
//!   altitude, GPS fixed and autonomous; φ, θ, ψ always);
//! - the mode is the same at the sample and at its neighbours used for the differences (a switch
//!   moves the reference and makes σ jump, which is not a perturbation of the flight);
//! - the motors are running (U1 > 0);
//! - |σ_i| is at least `sigma_floor`: the ratio grows without bound as σ → 0, where the
//!   difference noise dominates, so such samples are skipped and counted;
//! - the vehicle is clear of the ground: no sample within [`GROUND_MARGIN_S`] of a logged ground
//!   contact (`on_ground`), so the contact forces of touchdown and take-off, which no flight law
//!   is meant to reject and which the paper's model (eq. 1–8) does not contain, are left out.
//!
//! The ratio's 50th and 99th percentiles are given beside its maximum, with the time of the
//! maximum: the maximum is set by a single sample. [`Percentile`] says which one the verdict uses.

use supertwist_control::{
    math::{wrap_pi, Trig},
    FlightMode, Gains, NominalParams, Vec3,
};
use supertwist_sim::LogRow;

/// Channel names, in the controller's order.
pub const CHANNELS: [&str; 6] = ["x", "y", "z", "roll φ", "pitch θ", "yaw ψ"];

/// Default floor on |σ_i| below which samples are skipped (units of σ_i: m/s for x, y, z; rad/s
/// for φ, θ, ψ). A documented choice: 1e-3, about the σ produced by a 1 mm or 1 mrad error with
/// the default k_i.
pub const DEFAULT_SIGMA_FLOOR: f64 = 1e-3;

/// Samples within this time of a logged ground contact are excluded, s: the 0.5 s around
/// touchdown and take-off (a documented choice: the touchdown transient of the default mission
/// lasts about 0.3 s).
pub const GROUND_MARGIN_S: f64 = 0.5;

/// Which statistic of |f̄_i| / |σ_i|^½ over a flight is taken as δ_i for the verdict.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Percentile {
    /// The median.
    P50,
    /// The 99th percentile (the default): robust to the few samples of a transient.
    #[default]
    P99,
    /// The maximum, the strict reading of Assumption 1.
    Max,
}

impl Percentile {
    /// The statistic of `e`.
    pub fn of(self, e: &ChannelEstimate) -> Option<f64> {
        match self {
            Percentile::P50 => e.delta_p50,
            Percentile::P99 => e.delta_p99,
            Percentile::Max => e.delta,
        }
    }

    /// Its name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Percentile::P50 => "p50",
            Percentile::P99 => "p99",
            Percentile::Max => "max",
        }
    }
}

/// Which perturbation is bounded (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Perturbation {
    /// f̄_i − f̂_i: what the STA must reject once the controller's feed-forward is applied.
    #[default]
    Residual,
    /// The paper's f̄_i = σ̇_i + V_i.
    Paper,
}

/// The estimate for one channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChannelEstimate {
    /// Estimated δ_i = max |f̄_i| / |σ_i|^½ (units of f̄_i / √σ_i), or `None` if no sample
    /// counted.
    pub delta: Option<f64>,
    /// 50th percentile (median) of |f̄_i| / |σ_i|^½ over the counted samples.
    pub delta_p50: Option<f64>,
    /// 99th percentile of |f̄_i| / |σ_i|^½ over the counted samples.
    pub delta_p99: Option<f64>,
    /// Time of the sample that gave the maximum, s.
    pub t_at_max_s: Option<f64>,
    /// Largest |f̄_i| among the counted samples (m/s² for x, y, z; rad/s² for φ, θ, ψ).
    pub max_abs_fbar: f64,
    /// Samples that counted.
    pub samples_used: usize,
    /// Samples skipped because |σ_i| < floor.
    pub samples_below_floor: usize,
    /// Samples skipped because the channel was inactive, the mode changed around the sample,
    /// the motors were off, a value was not finite, or the sample was the last one.
    pub samples_excluded: usize,
    /// Samples skipped because they lie within [`GROUND_MARGIN_S`] of a ground contact.
    pub samples_near_ground: usize,
}

/// For each row, whether it lies within `margin` seconds of a row logged `on_ground`.
pub fn near_ground(rows: &[LogRow], margin: f64) -> Vec<bool> {
    let mut near = vec![false; rows.len()];
    let mut last = f64::NEG_INFINITY;
    for (k, r) in rows.iter().enumerate() {
        if r.on_ground {
            last = r.t;
        }
        near[k] = r.t - last <= margin;
    }
    let mut next = f64::INFINITY;
    for (k, r) in rows.iter().enumerate().rev() {
        if r.on_ground {
            next = r.t;
        }
        near[k] |= next - r.t <= margin;
    }
    near
}

/// Whether channel `i` (0..6) is driven by an STA in `mode`.
pub fn channel_active(i: usize, mode: FlightMode) -> bool {
    match i {
        0 | 1 => matches!(mode, FlightMode::GpsFixed | FlightMode::Autonomous),
        2 => !matches!(mode, FlightMode::Manual),
        _ => true,
    }
}

/// V_i (see the module documentation) of all six channels at `row`.
pub fn control_v(row: &LogRow, p: &NominalParams) -> [f64; 6] {
    // R(Θ) e3: (U_x, U_y) of eq. (28) and cos φ cos θ, from the controller's one definition.
    let axis = Trig::of(&Vec3::from(row.euler)).thrust_axis();
    let u1m = row.u[0] / p.mass;
    [
        u1m * axis.x,
        u1m * axis.y,
        axis.z * u1m,
        row.u[1] / p.ixx,
        row.u[2] / p.iyy,
        row.u[3] / p.izz,
    ]
}

/// The controller's feed-forward f̂_i (module documentation) at row `k` of `rows`, with the
/// reference accelerations by central second differences (`k` must have both neighbours).
pub fn feed_forward(rows: &[LogRow], k: usize, p: &NominalParams, gains: &Gains) -> [f64; 6] {
    let (a, r, b) = (&rows[k - 1], &rows[k], &rows[k + 1]);
    let (h1, h2) = (r.t - a.t, b.t - r.t);
    // Second derivative on a possibly uneven grid.
    let second =
        |fa: f64, f: f64, fb: f64| 2.0 * (h1 * (fb - f) - h2 * (f - fa)) / (h1 * h2 * (h1 + h2));
    let errors = [
        r.pos_ref[0] - r.pos[0],
        r.pos_ref[1] - r.pos[1],
        r.pos_ref[2] - r.pos[2],
        r.euler_ref[0] - r.euler[0],
        r.euler_ref[1] - r.euler[1],
        wrap_pi(r.euler_ref[2] - r.euler[2]),
    ];
    let k_zdot: [f64; 6] =
        core::array::from_fn(|i| gains.k[i] * (r.sigma[i] - gains.k[i] * errors[i]));
    let acc: [f64; 3] = core::array::from_fn(|i| second(a.pos_ref[i], r.pos_ref[i], b.pos_ref[i]));
    let yaw_acc = second(
        r.euler_ref[2] + wrap_pi(a.euler_ref[2] - r.euler_ref[2]),
        r.euler_ref[2],
        r.euler_ref[2] + wrap_pi(b.euler_ref[2] - r.euler_ref[2]),
    );
    let drag: [f64; 3] =
        core::array::from_fn(|i| p.drag_accel_coeff[i] * r.vel[i] * r.vel[i].abs());
    let (phi_dot, theta_dot, psi_dot) = (r.euler_rate[0], r.euler_rate[1], r.euler_rate[2]);
    let omega_r = r.w[0] - r.w[1] + r.w[2] - r.w[3];
    let j = p.rotor_inertia;
    [
        acc[0] + k_zdot[0] + drag[0],
        acc[1] + k_zdot[1] + drag[1],
        acc[2] + p.gravity + k_zdot[2] + drag[2],
        k_zdot[3] - ((p.iyy - p.izz) * theta_dot * psi_dot - j * theta_dot * omega_r) / p.ixx,
        k_zdot[4] - ((p.izz - p.ixx) * phi_dot * psi_dot + j * phi_dot * omega_r) / p.iyy,
        yaw_acc + k_zdot[5] - (p.ixx - p.iyy) * phi_dot * theta_dot / p.izz,
    ]
}

/// Estimates δ_i for the six channels from `rows` (time order, as logged).
pub fn estimate_delta(
    rows: &[LogRow],
    params: &NominalParams,
    gains: &Gains,
    kind: Perturbation,
    sigma_floor: f64,
) -> [ChannelEstimate; 6] {
    let mut est = [ChannelEstimate::default(); 6];
    let mut ratios: [Vec<f64>; 6] = Default::default();
    let n = rows.len();
    let ground = near_ground(rows, GROUND_MARGIN_S);
    for k in 0..n {
        // The residual needs both neighbours (second differences of the references), the
        // paper's perturbation the next row (forward difference of σ).
        let usable = k + 1 < n && (kind == Perturbation::Paper || k > 0);
        if !usable {
            for e in &mut est {
                e.samples_excluded += 1;
            }
            continue;
        }
        if ground[k] || ground[k + 1] || (k > 0 && ground[k - 1]) {
            for e in &mut est {
                e.samples_near_ground += 1;
            }
            continue;
        }
        let (r, rb) = (&rows[k], &rows[k + 1]);
        let ra = if k > 0 { &rows[k - 1] } else { r };
        let dt = rb.t - r.t;
        let same_mode = ra.mode == r.mode && rb.mode == r.mode;
        let running = r.u[0] > 0.0;
        let v = control_v(r, params);
        let ff = match kind {
            Perturbation::Residual => feed_forward(rows, k, params, gains),
            Perturbation::Paper => [0.0; 6],
        };
        for i in 0..6 {
            let e = &mut est[i];
            if !(same_mode && running && dt > 0.0 && channel_active(i, r.mode)) {
                e.samples_excluded += 1;
                continue;
            }
            let s = r.sigma[i];
            let sdot = (rb.sigma[i] - s) / dt;
            let fbar = sdot + v[i] - ff[i];
            if !(s.is_finite() && fbar.is_finite()) {
                e.samples_excluded += 1;
                continue;
            }
            if s.abs() < sigma_floor {
                e.samples_below_floor += 1;
                continue;
            }
            e.samples_used += 1;
            let ratio = fbar.abs() / s.abs().sqrt();
            ratios[i].push(ratio);
            e.max_abs_fbar = e.max_abs_fbar.max(fbar.abs());
            if e.delta.is_none_or(|d| ratio > d) {
                e.delta = Some(ratio);
                e.t_at_max_s = Some(r.t);
            }
        }
    }
    for (e, r) in est.iter_mut().zip(ratios.iter_mut()) {
        if !r.is_empty() {
            let mut nth = |q: f64| {
                let idx = ((r.len() - 1) as f64 * q).round() as usize;
                *r.select_nth_unstable_by(idx, f64::total_cmp).1
            };
            e.delta_p99 = Some(nth(0.99));
            e.delta_p50 = Some(nth(0.5));
        }
    }
    est
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hover_row(t: f64, mode: FlightMode, p: &NominalParams) -> LogRow {
        let mut r = LogRow::ZERO;
        r.t = t;
        r.mode = mode;
        r.pos = [0.0, 0.0, 5.0];
        r.pos_ref = [0.0, 0.0, 5.0];
        r.u = [p.mass * p.gravity, 0.0, 0.0, 0.0];
        r.f = [p.mass * p.gravity / 4.0; 4];
        r
    }

    fn rows_with(n: usize, f: impl Fn(f64, &mut LogRow)) -> Vec<LogRow> {
        let p = NominalParams::default();
        (0..n)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let mut r = hover_row(t, FlightMode::Autonomous, &p);
                f(t, &mut r);
                r
            })
            .collect()
    }

    #[test]
    fn at_hover_v_is_the_weight_on_z_and_zero_elsewhere() {
        let p = NominalParams::default();
        let v = control_v(&hover_row(0.0, FlightMode::GpsFixed, &p), &p);
        assert!((v[2] - p.gravity).abs() < 1e-12);
        for i in [0, 1, 3, 4, 5] {
            assert!(v[i].abs() < 1e-12, "channel {i}: {}", v[i]);
        }
    }

    #[test]
    fn at_hover_the_residual_is_zero_and_the_paper_perturbation_is_g() {
        // GIVEN a hover (V_z = g) with σ_z held at 0.01 m/s (so that the samples count) and
        // k = 0 (no k ż feed-forward), THEN the residual σ̇ + V − f̂ = 0 + g − g vanishes and
        // the paper's f̄_z = σ̇ + V is g.
        let p = NominalParams::default();
        let gains = Gains {
            k: [0.0; 6],
            ..Gains::default()
        };
        let rows = rows_with(100, |_, r| r.sigma[2] = 0.01);
        let res = estimate_delta(&rows, &p, &gains, Perturbation::Residual, 1e-3);
        assert!(res[2].delta.unwrap() < 1e-9, "{:?}", res[2]);
        let paper = estimate_delta(&rows, &p, &gains, Perturbation::Paper, 1e-3);
        let expected = p.gravity / 0.01f64.sqrt();
        assert!((paper[2].delta.unwrap() - expected).abs() < 1e-9 * expected);
    }

    #[test]
    fn a_known_perturbation_is_recovered() {
        // GIVEN σ_φ(t) = 0.04 + 0.01 sin t and U2 = I_x · 0.3 (V_φ = 0.3 rad/s²), k = 0,
        // THEN f̄_φ = σ̇ + V = 0.01 cos t + 0.3 and δ = max f̄/√σ ≈ 0.31/√0.04 near t = 0.
        let p = NominalParams::default();
        let gains = Gains {
            k: [0.0; 6],
            ..Gains::default()
        };
        let rows = rows_with(2001, |t, r| {
            r.sigma[3] = 0.04 + 0.01 * t.sin();
            r.u[1] = p.ixx * 0.3;
        });
        for kind in [Perturbation::Residual, Perturbation::Paper] {
            let est = estimate_delta(&rows, &p, &gains, kind, DEFAULT_SIGMA_FLOOR);
            let d = est[3].delta.unwrap();
            let expected = 0.31 / 0.04f64.sqrt();
            assert!(
                (d - expected).abs() < 1e-3 * expected,
                "{kind:?}: {d} vs {expected}"
            );
            assert!(est[3].t_at_max_s.unwrap() < 0.01);
            assert!(est[3].delta_p99.unwrap() <= d);
            // σ_x is 0, below the floor: skipped and counted, no estimate.
            assert_eq!(est[0].delta, None);
            assert!(est[0].samples_below_floor >= rows.len() - 2);
        }
    }

    #[test]
    fn the_residual_removes_the_surface_slope_and_reference_acceleration() {
        // GIVEN a z reference accelerating at 0.5 m/s², tracked exactly (z = z_ref), with a
        // constant σ_z = 0.02 and a thrust that gives exactly the feed-forward
        // V_z = z̈_r + g + k σ (ż = σ here), THEN the residual is 0 and the paper's f̄ is V.
        let p = NominalParams::default();
        let gains = Gains::default();
        let kz = gains.k[2];
        let rows = rows_with(500, |t, r| {
            r.pos_ref[2] = 5.0 + 0.25 * t * t;
            r.pos[2] = r.pos_ref[2];
            r.sigma[2] = 0.02;
            r.u[0] = p.mass * (0.5 + p.gravity + kz * 0.02);
        });
        let res = estimate_delta(&rows, &p, &gains, Perturbation::Residual, 1e-3);
        assert!(res[2].delta.unwrap() < 1e-6, "{:?}", res[2]);
        let paper = estimate_delta(&rows, &p, &gains, Perturbation::Paper, 1e-3);
        let expected = (0.5 + p.gravity + kz * 0.02) / 0.02f64.sqrt();
        assert!((paper[2].delta.unwrap() - expected).abs() < 1e-6 * expected);
    }

    #[test]
    fn x_and_y_perturbations_follow_the_block_control_pseudo_controls() {
        // A pitch θ = 0.1 at ψ = 0: U_x = sin θ, so V_x = (U1/m) sin θ.
        let p = NominalParams::default();
        let mut r = hover_row(0.0, FlightMode::GpsFixed, &p);
        r.euler[1] = 0.1;
        let v = control_v(&r, &p);
        assert!((v[0] - p.gravity * 0.1f64.sin()).abs() < 1e-12);
        assert!(v[1].abs() < 1e-12);
        // Positive roll at ψ = 0 accelerates toward −y (conventions): U_y = −sin φ.
        let mut r = hover_row(0.0, FlightMode::GpsFixed, &p);
        r.euler[0] = 0.1;
        let v = control_v(&r, &p);
        assert!((v[1] + p.gravity * 0.1f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn samples_at_switches_in_inactive_channels_and_at_the_ends_are_excluded() {
        let p = NominalParams::default();
        let gains = Gains::default();
        let rows: Vec<LogRow> = (0..10)
            .map(|k| {
                let mode = if k < 5 {
                    FlightMode::Altitude
                } else {
                    FlightMode::GpsFixed
                };
                let mut r = hover_row(k as f64 * 0.01, mode, &p);
                r.sigma = [0.1; 6];
                r
            })
            .collect();
        let est = estimate_delta(&rows, &p, &gains, Perturbation::Paper, DEFAULT_SIGMA_FLOOR);
        // Paper: the last row has no successor. x: inactive in altitude (k = 0..4), switch at
        // k = 5 (its predecessor is in altitude), last k = 9; used k = 6, 7, 8.
        assert_eq!(est[0].samples_used, 3);
        assert_eq!(est[0].samples_excluded, 7);
        // z: active in both; excluded around the switch (k = 4, 5) and at the end (k = 9).
        assert_eq!(est[2].samples_used, 7);
        assert_eq!(est[2].samples_excluded, 3);
        // The residual also needs the first row's predecessor: k = 0 excluded too.
        let est = estimate_delta(
            &rows,
            &p,
            &gains,
            Perturbation::Residual,
            DEFAULT_SIGMA_FLOOR,
        );
        assert_eq!(est[2].samples_used, 6);
        assert_eq!(est[2].samples_excluded, 4);
    }

    #[test]
    fn samples_near_a_ground_contact_are_excluded_and_counted() {
        // GIVEN 2 s at 1 kHz with ground contact over [0, 0.2] s and at t = 1.8 s (a bounce),
        // with a huge contact perturbation on σ̇_z there, THEN no sample within 0.5 s of a
        // contact is used and the estimate does not see the contact.
        let p = NominalParams::default();
        let gains = Gains::default();
        let rows = rows_with(2001, |t, r| {
            r.on_ground = t <= 0.2 || (t - 1.8).abs() < 1e-9;
            r.sigma[2] = if r.on_ground { 50.0 } else { 0.05 };
        });
        let est = estimate_delta(&rows, &p, &gains, Perturbation::Paper, DEFAULT_SIGMA_FLOOR);
        let z = &est[2];
        // Used: (0.7, 1.3) s, open at both ends by the neighbours of the differences.
        assert!(z.samples_near_ground > 1000, "{z:?}");
        assert!(z.samples_used > 500 && z.samples_used < 610, "{z:?}");
        let t = z.t_at_max_s.unwrap();
        assert!(t > 0.7 && t < 1.3, "max at {t}");
        // What is left is the hover: V_z = g on a constant σ, so δ = g/√0.05 everywhere.
        let expected = p.gravity / 0.05f64.sqrt();
        for d in [z.delta, z.delta_p50, z.delta_p99] {
            assert!((d.unwrap() - expected).abs() < 1e-6 * expected, "{z:?}");
        }
        let near = near_ground(&rows, GROUND_MARGIN_S);
        assert!(near[700] && !near[701] && !near[1299] && near[1300]);
    }

    #[test]
    fn percentiles_are_ordered_and_the_judged_one_is_picked() {
        let p = NominalParams::default();
        let gains = Gains {
            k: [0.0; 6],
            ..Gains::default()
        };
        // A perturbation that grows along the flight: the median is below the p99, below the max.
        let rows = rows_with(1001, |t, r| {
            r.sigma[3] = 0.04;
            r.u[1] = p.ixx * t;
        });
        let e = estimate_delta(&rows, &p, &gains, Perturbation::Paper, DEFAULT_SIGMA_FLOOR)[3];
        let (p50, p99, max) = (e.delta_p50.unwrap(), e.delta_p99.unwrap(), e.delta.unwrap());
        assert!(p50 < p99 && p99 < max, "{p50} {p99} {max}");
        assert!((p50 - 0.5 / 0.2).abs() < 0.01, "{p50}");
        assert_eq!(Percentile::P50.of(&e), Some(p50));
        assert_eq!(Percentile::P99.of(&e), Some(p99));
        assert_eq!(Percentile::Max.of(&e), Some(max));
    }
}
