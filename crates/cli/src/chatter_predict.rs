//! `supertwist chatter-predict`: the attitude limit cycle that the STA forms with the motors'
//! lag, predicted by harmonic balance and, on request, measured in simulation.
//!
//! # The loop
//! One attitude channel (roll shown; pitch and yaw alike) linearised about hover. With z the
//! angle error, σ = ż + k z, the law commands V = f̂ + u, where f̂ ⊃ k ż is the controller's
//! feed-forward and u = λ|σ|^½ sign σ + α∫sign σ the STA (eq. 17). The motors realise the
//! commanded V through the second-order response of their speed,
//! G_a(s) = ω_n² / (s² + 2ζω_n s + ω_n²) (the model crate's motor; a small swing of the rotor
//! speeds about hover maps linearly onto the torque), and a pure delay e^{−sτ} ([`loop_delay`]:
//! half a controller step for the hold, plus the lag of the explicit Euler plant). Then σ̇ = k ż − G_a (k ż + u) and ż = s/(s + k) σ give the linear part seen by
//! the STA:
//!
//! ```text
//! σ = −W(s) u,    W(s) = G_a(s) (s + k) / (s (s + k G_a(s)))
//! ```
//!
//! (with G_a = 1, W = 1/s: the ideal σ̇ = −u.)
//!
//! # Harmonic balance
//! For σ = A sin ωt the describing function of the STA (Boiko & Fridman, IEEE TAC 50(9), 2005)
//! is N(A, ω) = c λ / √A − j 4α / (π A ω), with c = (4/π)∫₀^{π/2} sin^{3/2}θ dθ
//! = 2Γ(5/4)/(√π Γ(7/4)) ≈ 1.1128 for the |σ|^½ sign σ term and 4/(πA) for sign σ, integrated.
//! The limit cycle is the solution of 1 + N(A, ω) W(jω) = 0: for each ω the magnitude condition
//! |N| = 1/|W| gives A(ω) (|N| falls monotonically with A), and the phase condition
//! arg N W = −π then fixes ω, found by a scan and bisection.
//!
//! # What is predicted
//! From σ's amplitude A: the angle's, A/|jω + k|; the commanded torque's,
//! I·A·|N + k jω/(jω + k)|; the rotor speeds' swing, from the realised torque |G_a| times that,
//! over the mixer's slope at hover. The `_hf_rms` values are what the run's chattering measure
//! (`metrics.chattering`, a residual from a centred 0.25 s moving average) reports for a sine of
//! that amplitude: amplitude · |1 − sinc(f · 0.25 s)| / √2.
//!
//! The describing function keeps the first harmonic only and ignores the rotor limits, so it is
//! an estimate: on the forest-fire hover it is within 15 % of the simulation for ω_n ≥ 35 rad/s
//! (`tests/chatter_prediction_matches_simulation.rs`); at ω_n = 25 rad/s, where the cycle is
//! degrees wide, it overstates the period by a third.

use std::f64::consts::PI;

use supertwist_control::{AttitudeLaw, FlightMode};
use supertwist_sim::chattering::MOVING_AVERAGE_S;
use supertwist_sim::{run, NullSink, RunOptions, Scenario};

/// Gains of one attitude channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelGains {
    /// λ of the STA (rad/s² per (rad/s)^½).
    pub lambda: f64,
    /// α of the STA (rad/s³).
    pub alpha: f64,
    /// Surface slope k of σ = ż + k z, 1/s.
    pub k: f64,
}

/// The actuator between the law and the angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Natural frequency ω_n of the motor response, rad/s.
    pub natural_freq: f64,
    /// Damping ratio ζ.
    pub damping: f64,
    /// Pure delay, s: half the controller step (the hold).
    pub delay_s: f64,
}

/// A predicted limit cycle of the σ loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitCycle {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Amplitude of σ, rad/s.
    pub sigma_amplitude: f64,
    /// Amplitude of the angle error, rad.
    pub angle_amplitude: f64,
    /// Amplitude of the commanded V (rad/s²).
    pub v_amplitude: f64,
    /// |G_a(jω)|: the share of the commanded swing that the motors realise.
    pub actuator_gain: f64,
}

impl LimitCycle {
    /// Frequency, Hz.
    pub fn frequency_hz(&self) -> f64 {
        self.omega / (2.0 * PI)
    }
}

/// A small complex number (the crate needs a handful of operations only).
#[derive(Clone, Copy, Debug, PartialEq)]
struct C(f64, f64);

impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// c of the describing function of λ|σ|^½ sign σ: 2Γ(5/4)/(√π Γ(7/4)).
pub const SQRT_TERM_DF: f64 = 1.112_835_5;

/// G_a(jω) e^{−jωT/2}.
fn actuator(w: f64, a: &Actuator) -> C {
    let wn = a.natural_freq;
    let g = C(wn * wn, 0.0).div(C(wn * wn - w * w, 2.0 * a.damping * wn * w));
    let phase = -w * a.delay_s;
    g.mul(C(phase.cos(), phase.sin()))
}

/// W(jω) of the module documentation.
fn linear_part(w: f64, k: f64, a: &Actuator) -> C {
    let s = C(0.0, w);
    let g = actuator(w, a);
    g.mul(s.add(C(k, 0.0))).div(s.mul(s.add(C(k, 0.0).mul(g))))
}

/// N(A, ω) of the STA.
fn describing_function(amp: f64, w: f64, g: &ChannelGains) -> C {
    C(
        SQRT_TERM_DF * g.lambda / amp.sqrt(),
        -4.0 * g.alpha / (PI * amp * w),
    )
}

/// A(ω): the amplitude meeting |N(A, ω)| |W(jω)| = 1 (bisection in log A).
fn amplitude_at(w: f64, g: &ChannelGains, a: &Actuator) -> f64 {
    let target = 1.0 / linear_part(w, g.k, a).abs();
    let (mut lo, mut hi) = (1e-14_f64.ln(), 1e6_f64.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if describing_function(mid.exp(), w, g).abs() > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// N W at A(ω): −1 at the limit cycle.
fn loop_gain(w: f64, g: &ChannelGains, a: &Actuator) -> C {
    let amp = amplitude_at(w, g, a);
    describing_function(amp, w, g).mul(linear_part(w, g.k, a))
}

/// The limit cycle of one channel, or `None` if the harmonic balance has no solution below
/// `omega_max` (rad/s; use the controller's Nyquist frequency).
pub fn predict(g: &ChannelGains, a: &Actuator, omega_max: f64) -> Option<LimitCycle> {
    if !(g.lambda > 0.0 && g.alpha >= 0.0 && g.k >= 0.0 && a.natural_freq > 0.0) {
        return None;
    }
    const N: usize = 3000;
    let (w0, w1) = (0.1_f64.ln(), omega_max.max(1.0).ln());
    let at = |i: usize| (w0 + (w1 - w0) * i as f64 / (N - 1) as f64).exp();
    let mut prev = loop_gain(at(0), g, a);
    for i in 1..N {
        let cur = loop_gain(at(i), g, a);
        // arg N W crosses ±π: the imaginary part changes sign on the negative real axis.
        if cur.0 < 0.0 && prev.0 < 0.0 && (cur.1 >= 0.0) != (prev.1 >= 0.0) {
            let (mut lo, mut hi) = (at(i - 1), at(i));
            let lo_sign = prev.1 >= 0.0;
            for _ in 0..100 {
                let mid = (lo * hi).sqrt();
                if (loop_gain(mid, g, a).1 >= 0.0) == lo_sign {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let w = (lo * hi).sqrt();
            let amp = amplitude_at(w, g, a);
            let s = C(0.0, w);
            let kk = C(g.k, 0.0);
            // V = (N + k s/(s + k)) σ.
            let v = describing_function(amp, w, g).add(kk.mul(s).div(s.add(kk)));
            return Some(LimitCycle {
                omega: w,
                sigma_amplitude: amp,
                angle_amplitude: amp / C(g.k, w).abs(),
                v_amplitude: amp * v.abs(),
                actuator_gain: actuator(w, a).abs(),
            });
        }
        prev = cur;
    }
    None
}

/// The gain of the run's chattering measure (residual from a centred moving average of
/// `MOVING_AVERAGE_S`) on a sine of `f` Hz: |1 − sinc(f τ)|.
pub fn measure_gain(f: f64) -> f64 {
    let x = PI * f * MOVING_AVERAGE_S;
    let sinc = if x.abs() < 1e-12 { 1.0 } else { x.sin() / x };
    (1.0 - sinc).abs()
}

/// Prediction and measurement for the three attitude channels at one ω_n.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Motor natural frequency of the plant, rad/s.
    pub natural_freq: f64,
    /// Per channel (roll, pitch, yaw): the predicted cycle.
    pub predicted: [Option<LimitCycle>; 3],
    /// Predicted HF RMS as the run measures it: angle (rad) per channel.
    pub angle_hf_rms: [Option<f64>; 3],
    /// Predicted HF RMS of U2, U3, U4 (N m).
    pub torque_hf_rms: [Option<f64>; 3],
    /// Predicted HF RMS of the rotor speeds, the largest over the channels (rad/s).
    pub rotor_hf_rms: Option<f64>,
    /// The simulated hover, if flown.
    pub measured: Option<Measured>,
}

/// What the simulation measured over the first GPS-fixed hover.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// Dominant frequency, Hz.
    pub frequency_hz: Option<f64>,
    /// HF RMS of φ, θ, ψ, rad.
    pub angle_hf_rms: [f64; 3],
    /// HF RMS of U2, U3, U4, N m.
    pub torque_hf_rms: [f64; 3],
    /// Largest HF RMS of the rotor speeds, rad/s.
    pub rotor_hf_rms: f64,
}

/// The scenario flown at ω_n = `natural_freq` with the paper's attitude law (the law the
/// prediction is for).
pub fn scenario_at(base: &Scenario, natural_freq: f64) -> Scenario {
    let mut s = base.clone();
    s.vehicle.motor_natural_freq = natural_freq;
    s.controller.attitude_law = AttitudeLaw::Paper;
    s
}

/// The loop's pure delay, s: half a controller step for the hold, and, with the explicit Euler
/// plant (the default, the paper's ode1), half a plant step for each of the two second-order
/// chains it integrates (motor speed, body angle), which Euler lags by h/2 against the exact
/// discretisation (h²/(z − 1)² against h²(z + 1)/(2(z − 1)²)).
pub fn loop_delay(scenario: &Scenario) -> f64 {
    let h = scenario.sim.dt_s;
    let t = h * scenario.sim.controller_every.max(1) as f64;
    match scenario.sim.integrator {
        supertwist_model::Integrator::Euler => 0.5 * t + h,
        supertwist_model::Integrator::Rk4 => 0.5 * t,
    }
}

/// Predicts the three attitude channels of `scenario` (its gains, its plant's motor and
/// rotors) with the plant's ω_n replaced by `natural_freq`.
pub fn predict_row(scenario: &Scenario, natural_freq: f64) -> Row {
    let c = scenario.controller_config();
    let (gains, nominal) = (c.gains, c.vehicle);
    let plant = &scenario.vehicle;
    let dt = scenario.sim.dt_s * scenario.sim.controller_every.max(1) as f64;
    let act = Actuator {
        natural_freq,
        damping: plant.motor_damping,
        delay_s: loop_delay(scenario),
    };
    let inertia = [nominal.ixx, nominal.iyy, nominal.izz];
    // Rotor-speed swing per N m of torque at hover: roll and pitch move two rotors by ±Δω with
    // U = d·2bω_h·2Δω; yaw moves all four with U = κ·4·2bω_h·Δω.
    let hover = plant.hover_rotor_speed();
    let slope = [
        4.0 * plant.arm_length * plant.thrust_coeff * hover,
        4.0 * plant.arm_length * plant.thrust_coeff * hover,
        8.0 * plant.torque_coeff * hover,
    ];
    let mut row = Row {
        natural_freq,
        predicted: [None; 3],
        angle_hf_rms: [None; 3],
        torque_hf_rms: [None; 3],
        rotor_hf_rms: None,
        measured: None,
    };
    for ch in 0..3 {
        let g = ChannelGains {
            lambda: gains.lambda[3 + ch],
            alpha: gains.alpha[3 + ch],
            k: gains.k[3 + ch],
        };
        let Some(cycle) = predict(&g, &act, PI / dt) else {
            continue;
        };
        let m = measure_gain(cycle.frequency_hz()) / 2f64.sqrt();
        let torque = inertia[ch] * cycle.v_amplitude;
        row.predicted[ch] = Some(cycle);
        row.angle_hf_rms[ch] = Some(cycle.angle_amplitude * m);
        row.torque_hf_rms[ch] = Some(torque * m);
        let rotor = torque * cycle.actuator_gain / slope[ch] * m;
        row.rotor_hf_rms = Some(row.rotor_hf_rms.map_or(rotor, |r: f64| r.max(rotor)));
    }
    row
}

/// Flies [`scenario_at`] and reads its hover chattering; `None` without a GPS-fixed hover.
pub fn simulate(scenario: &Scenario, natural_freq: f64) -> Option<Measured> {
    let s = scenario_at(scenario, natural_freq);
    let result = run(&s, &mut NullSink, RunOptions::default());
    let hover = result.metrics.chattering.hover?;
    debug_assert_eq!(hover.mode, FlightMode::GpsFixed);
    Some(Measured {
        frequency_hz: hover.dominant_frequency_hz,
        angle_hf_rms: hover.euler_hf_rms_rad,
        torque_hf_rms: [hover.u_hf_rms[1], hover.u_hf_rms[2], hover.u_hf_rms[3]],
        rotor_hf_rms: hover
            .rotor_speed_hf_rms_rads
            .iter()
            .copied()
            .fold(0.0, f64::max),
    })
}

fn opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map(|x| format!("{:.digits$}", x * scale))
        .unwrap_or_else(|| "-".into())
}

/// The printed table.
pub fn render(scenario: &Scenario, rows: &[Row]) -> String {
    use std::fmt::Write;
    let g = scenario.controller_config().gains;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Attitude limit cycle of the paper's STA against the motors' lag (harmonic balance; \
         roll gains λ = {}, α = {}, k = {}; motor damping ζ = {}). Predicted (pred) against the \
         simulated GPS-fixed hover (sim), as the run's chattering measure reports them \
         (HF RMS: the residual from a centred {} s moving average).",
        g.lambda[3], g.alpha[3], g.k[3], scenario.vehicle.motor_damping, MOVING_AVERAGE_S
    );
    let _ = writeln!(
        o,
        "{:>8} | {:>9} {:>9} | {:>10} {:>10} | {:>10} {:>10} | {:>10} {:>10}",
        "ω_n",
        "f pred",
        "f sim",
        "roll pred",
        "roll sim",
        "U2 pred",
        "U2 sim",
        "ω_i pred",
        "ω_i sim"
    );
    let _ = writeln!(
        o,
        "{:>8} | {:>9} {:>9} | {:>10} {:>10} | {:>10} {:>10} | {:>10} {:>10}",
        "rad/s", "Hz", "Hz", "deg", "deg", "N m", "N m", "rad/s", "rad/s"
    );
    for r in rows {
        let m = r.measured;
        let _ = writeln!(
            o,
            "{:>8.1} | {:>9} {:>9} | {:>10} {:>10} | {:>10} {:>10} | {:>10} {:>10}",
            r.natural_freq,
            opt(r.predicted[0].map(|c| c.frequency_hz()), 1.0, 2),
            opt(m.and_then(|m| m.frequency_hz), 1.0, 2),
            opt(r.angle_hf_rms[0], 180.0 / PI, 4),
            opt(m.map(|m| m.angle_hf_rms[0]), 180.0 / PI, 4),
            opt(r.torque_hf_rms[0], 1.0, 5),
            opt(m.map(|m| m.torque_hf_rms[0]), 1.0, 5),
            opt(r.rotor_hf_rms, 1.0, 2),
            opt(m.map(|m| m.rotor_hf_rms), 1.0, 2),
        );
    }
    o
}

/// `chatter_prediction.csv`: one row per ω_n, predicted and simulated.
pub fn csv(rows: &[Row]) -> String {
    use std::fmt::Write;
    let mut o = String::from(
        "motor_natural_freq_rad_s,pred_frequency_hz,sim_frequency_hz,pred_roll_hf_rms_rad,\
         sim_roll_hf_rms_rad,pred_pitch_hf_rms_rad,sim_pitch_hf_rms_rad,pred_yaw_hf_rms_rad,\
         sim_yaw_hf_rms_rad,pred_u2_hf_rms_nm,sim_u2_hf_rms_nm,pred_rotor_hf_rms_rad_s,\
         sim_rotor_hf_rms_rad_s\n",
    );
    let f = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    for r in rows {
        let m = r.measured;
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.natural_freq,
            f(r.predicted[0].map(|c| c.frequency_hz())),
            f(m.and_then(|m| m.frequency_hz)),
            f(r.angle_hf_rms[0]),
            f(m.map(|m| m.angle_hf_rms[0])),
            f(r.angle_hf_rms[1]),
            f(m.map(|m| m.angle_hf_rms[1])),
            f(r.angle_hf_rms[2]),
            f(m.map(|m| m.angle_hf_rms[2])),
            f(r.torque_hf_rms[0]),
            f(m.map(|m| m.torque_hf_rms[0])),
            f(r.rotor_hf_rms),
            f(m.map(|m| m.rotor_hf_rms)),
        );
    }
    o
}

/// A tick label of a log10 axis: the value 10^v.
fn log_label(v: &f64) -> String {
    let x = 10f64.powf(*v);
    if x >= 10.0 {
        format!("{x:.0}")
    } else if x >= 0.1 {
        format!("{x:.2}")
    } else {
        format!("{x:.1e}")
    }
}

/// `chatter_prediction.svg/png`: frequency and roll HF RMS against ω_n, the prediction as a
/// curve over a dense ω_n grid and the simulated hovers as points (log–log axes).
pub struct PredictionFigure<'a> {
    /// Scenario name (title).
    pub scenario: &'a str,
    /// Dense prediction curve.
    pub curve: &'a [Row],
    /// The rows flown (points).
    pub rows: &'a [Row],
}

impl crate::chart::Figure for PredictionFigure<'_> {
    fn stem(&self) -> &'static str {
        "chatter_prediction"
    }

    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> crate::chart::DrawResult
    where
        DB::ErrorType: 'static,
    {
        use plotters::prelude::*;
        let title = format!(
            "Attitude limit cycle against motor bandwidth: harmonic balance and simulation — {}",
            self.scenario
        );
        let area = crate::chart::titled(root, &title)?;
        let (plot, legend) = area.split_horizontally(area.dim_in_pixel().0 - 230);
        let panels = plot.split_evenly((2, 1));
        type Pick = fn(&Row) -> Option<f64>;
        let sets: [(&str, Pick, Pick); 2] = [
            (
                "frequency [Hz]",
                |r| r.predicted[0].map(|c| c.frequency_hz()),
                |r| r.measured.and_then(|m| m.frequency_hz),
            ),
            (
                "roll HF RMS [deg]",
                |r| r.angle_hf_rms[0].map(f64::to_degrees),
                |r| r.measured.map(|m| m.angle_hf_rms[0].to_degrees()),
            ),
        ];
        let lg = |v: f64| v.max(1e-12).log10();
        for (k, (panel, (desc, pred, sim))) in panels.iter().zip(sets).enumerate() {
            let pts_pred: Vec<(f64, f64)> = self
                .curve
                .iter()
                .filter_map(|r| pred(r).map(|v| (lg(r.natural_freq), lg(v))))
                .collect();
            let pts_sim: Vec<(f64, f64)> = self
                .rows
                .iter()
                .filter_map(|r| sim(r).map(|v| (lg(r.natural_freq), lg(v))))
                .collect();
            let (x0, x1) =
                crate::chart::padded_range(pts_pred.iter().chain(&pts_sim).map(|p| p.0), 0.04);
            let (y0, y1) =
                crate::chart::padded_range(pts_pred.iter().chain(&pts_sim).map(|p| p.1), 0.08);
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let axes = crate::chart::Axes {
                x_desc: (k == 1).then_some("motor natural frequency ω_n [rad/s] (log)"),
                y_desc: desc,
                label_px: 14,
                desc_px: 16,
            };
            crate::chart::draw_mesh(&mut chart, axes, |m| {
                m.x_label_formatter(&log_label)
                    .y_label_formatter(&log_label);
            })?;
            chart.draw_series(LineSeries::new(pts_pred, BLUE.stroke_width(2)))?;
            chart.draw_series(pts_sim.into_iter().map(|p| Circle::new(p, 6, RED.filled())))?;
        }
        let font = ("sans-serif", 14).into_font();
        legend.draw(&PathElement::new([(6, 18), (34, 18)], BLUE.stroke_width(2)))?;
        legend.draw(&Text::new("harmonic balance", (42, 10), font.clone()))?;
        legend.draw(&Circle::new((20, 40), 6, RED.filled()))?;
        legend.draw(&Text::new("simulated hover", (42, 32), font.clone()))?;
        legend.draw(&Text::new("(paper's attitude law)", (42, 54), font))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROLL: ChannelGains = ChannelGains {
        lambda: 15.0,
        alpha: 5.0,
        k: 15.0,
    };

    fn motor(wn: f64) -> Actuator {
        Actuator {
            natural_freq: wn,
            damping: 1.0,
            delay_s: 0.0005,
        }
    }

    #[test]
    fn the_constant_of_the_square_root_term_is_its_first_harmonic() {
        // b1 = (1/π)∫ |sin θ|^½ sign(sin θ) sin θ dθ over a period, for A = 1, λ = 1.
        let n = 200_000;
        let h = 2.0 * PI / n as f64;
        let b1: f64 = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                let s = t.sin();
                s.abs().sqrt() * s.signum() * s * h
            })
            .sum::<f64>()
            / PI;
        assert!((b1 - SQRT_TERM_DF).abs() < 1e-6, "{b1}");
    }

    #[test]
    fn the_solution_satisfies_the_harmonic_balance() {
        let a = motor(50.0);
        let c = predict(&ROLL, &a, PI / 1e-3).expect("a limit cycle");
        let ng = describing_function(c.sigma_amplitude, c.omega, &ROLL)
            .mul(linear_part(c.omega, ROLL.k, &a));
        assert!((ng.0 + 1.0).abs() < 1e-6 && ng.1.abs() < 1e-6, "{ng:?}");
    }

    #[test]
    fn a_faster_motor_gives_a_faster_smaller_cycle() {
        let mut prev: Option<LimitCycle> = None;
        for wn in [25.0, 35.0, 50.0, 100.0, 200.0, 1000.0] {
            let c = predict(&ROLL, &motor(wn), PI / 1e-3).expect("a limit cycle");
            if let Some(p) = prev {
                assert!(c.omega > p.omega && c.angle_amplitude < p.angle_amplitude);
            }
            prev = Some(c);
        }
    }

    #[test]
    fn without_actuator_lag_or_delay_there_is_no_cycle() {
        // W = 1/s: the phase never reaches −π; the ideal STA converges (Theorem 1).
        let a = Actuator {
            natural_freq: 1e9,
            damping: 1.0,
            delay_s: 0.0,
        };
        assert_eq!(predict(&ROLL, &a, 1e3), None);
    }

    #[test]
    fn the_measure_passes_fast_sines_and_stops_slow_ones() {
        assert!(measure_gain(0.05) < 0.01);
        assert!((measure_gain(4.0) - 1.0).abs() < 1e-9);
        assert!((measure_gain(5.5) - 1.2).abs() < 0.02);
    }
}
