//! Chattering measure, streamed from the rows the metrics observe (`metrics.chattering` in
//! `summary.json`).
//!
//! # Filter
//! The high-frequency (HF) part of a signal x is its residual from a **centred moving average**
//! of [`MOVING_AVERAGE_S`] (0.25 s): r_k = x_k − mean(x_{k−H} .. x_{k+H}), with
//! H = round(0.125 s / dt) (at least 1), so 2H + 1 samples (251 at dt = 1 ms). Its gain is
//! 1 − sinc(f·0.25 s): it removes the manoeuvres (below ~1 Hz) and passes what is above ~2 Hz
//! (gain 0.78 at 2 Hz, 1 ± 0.22 above 4 Hz; a sine of f·0.25 s = integer passes in full).
//! The moving sum is kept on a ring buffer sized once from dt, and re-summed exactly every
//! 2H + 1 samples so that rounding cannot drift.
//!
//! # Windows
//! One window per **GPS-fixed or autonomous mode segment**: the rows from
//! [`SWITCH_EXCLUSION_S`] (1 s) after the segment's first row to its end, in flight
//! (a row on the ground restarts the filter). Residuals exist for the centres of full averaging
//! windows only, so the measured span is [entry + 1 s + 0.125 s, exit − 0.125 s]: on the
//! forest-fire mission the GPS-fixed hover entered at 32 s gives 33.1–37.9 s.
//! [`Chattering::hover`] is the first GPS-fixed window, [`Chattering::cruise`] the longest
//! autonomous one.
//!
//! # Quantities (per window)
//! - HF RMS of U1 (N), U2..U4 (N m), the actual rotor speeds ω1..ω4 (rad/s) and φ, θ, ψ (rad):
//!   √(mean r²) over the window's residuals.
//! - Dominant oscillation frequency (Hz): zero crossings of the residual of the torque U2 or U3,
//!   whichever has the larger HF RMS, divided by twice the window's duration (exact for a sine;
//!   for a limit cycle with harmonics it is the fundamental as long as the harmonics do not add
//!   crossings).
//! - Total variation per second of U2..U4 (N m/s): Σ|U_k − U_{k−1}| over the window's rows
//!   divided by its duration. Unlike the RMS it counts sample-to-sample chattering of the
//!   discretisation at full weight.

use serde::{Serialize, Serializer};
use supertwist_control::FlightMode;

use crate::log::LogRow;

/// Length of the centred moving average whose residual is the high-frequency part, s.
pub const MOVING_AVERAGE_S: f64 = 0.25;
/// Time after each mode switch excluded from a window, s.
pub const SWITCH_EXCLUSION_S: f64 = 1.0;
/// Largest number of windows kept (later ones are dropped).
pub const MAX_WINDOWS: usize = 256;

/// Signals filtered: U1..U4, ω1..ω4, φ, θ, ψ.
const SIGNALS: usize = 11;
const U2: usize = 1;
const U3: usize = 2;

fn mode_name<S: Serializer>(m: &FlightMode, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(m.name())
}

/// The chattering measure of one window (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindowChattering {
    /// Mode of the segment.
    #[serde(serialize_with = "mode_name")]
    pub mode: FlightMode,
    /// First residual's time, s.
    pub t_start_s: f64,
    /// Last residual's time, s.
    pub t_end_s: f64,
    /// HF RMS of U1 (N) and U2, U3, U4 (N m).
    pub u_hf_rms: [f64; 4],
    /// HF RMS of the actual rotor speeds ω1..ω4, rad/s.
    pub rotor_speed_hf_rms_rads: [f64; 4],
    /// HF RMS of roll, pitch and yaw, rad.
    pub euler_hf_rms_rad: [f64; 3],
    /// Dominant oscillation frequency of U2/U3, Hz (`None` without a crossing).
    pub dominant_frequency_hz: Option<f64>,
    /// Total variation per second of U2, U3, U4, N m/s.
    pub u_total_variation_per_s: [f64; 3],
}

/// The chattering measures of a run (`metrics.chattering`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Chattering {
    /// The first GPS-fixed window (the hover).
    pub hover: Option<WindowChattering>,
    /// The longest autonomous window (the cruise).
    pub cruise: Option<WindowChattering>,
    /// Every window, in order.
    pub windows: Vec<WindowChattering>,
}

/// Streams rows into [`Chattering`]. Allocates only in [`ChatteringAccumulator::new`] (and when a
/// window is recorded at a segment's end, within a capacity reserved up front).
#[derive(Clone, Debug)]
pub struct ChatteringAccumulator {
    dt_s: f64,
    half: usize,
    ring: Vec<[f64; SIGNALS]>,
    head: usize,
    filled: usize,
    since_resum: usize,
    sum: [f64; SIGNALS],
    // The open segment.
    mode: Option<FlightMode>,
    seg_start_s: f64,
    // The open window's statistics.
    n: u64,
    t_first_centre: f64,
    t_last_centre: f64,
    sum_sq: [f64; SIGNALS],
    crossings: [u64; SIGNALS],
    last_sign: [i8; SIGNALS],
    tv: [f64; 3],
    tv_rows: u64,
    tv_t_first: f64,
    tv_t_last: f64,
    prev_u: Option<[f64; 3]>,
    windows: Vec<WindowChattering>,
}

impl ChatteringAccumulator {
    /// An accumulator for rows `dt_s` apart (s). A `dt_s` that is not positive and finite is
    /// taken as 1 ms.
    pub fn new(dt_s: f64) -> Self {
        let dt_s = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            1e-3
        };
        let half = ((0.5 * MOVING_AVERAGE_S / dt_s).round() as usize).clamp(1, 1 << 20);
        Self {
            dt_s,
            half,
            ring: vec![[0.0; SIGNALS]; 2 * half + 1],
            head: 0,
            filled: 0,
            since_resum: 0,
            sum: [0.0; SIGNALS],
            mode: None,
            seg_start_s: 0.0,
            n: 0,
            t_first_centre: 0.0,
            t_last_centre: 0.0,
            sum_sq: [0.0; SIGNALS],
            crossings: [0; SIGNALS],
            last_sign: [0; SIGNALS],
            tv: [0.0; 3],
            tv_rows: 0,
            tv_t_first: 0.0,
            tv_t_last: 0.0,
            prev_u: None,
            windows: Vec::with_capacity(MAX_WINDOWS),
        }
    }

    /// Samples in the moving average (2H + 1).
    pub fn average_len(&self) -> usize {
        self.ring.len()
    }

    fn restart_filter(&mut self) {
        self.filled = 0;
        self.head = 0;
        self.since_resum = 0;
        self.sum = [0.0; SIGNALS];
        self.last_sign = [0; SIGNALS];
        self.prev_u = None;
    }

    fn close_window(&mut self) {
        let measured = matches!(
            self.mode,
            Some(FlightMode::GpsFixed | FlightMode::Autonomous)
        );
        if measured && self.n > 0 && self.windows.len() < MAX_WINDOWS {
            let n = self.n as f64;
            let rms: [f64; SIGNALS] = core::array::from_fn(|i| (self.sum_sq[i] / n).sqrt());
            let duration = n * self.dt_s;
            let ch = if rms[U3] > rms[U2] { U3 } else { U2 };
            let dominant =
                (self.crossings[ch] > 0).then(|| self.crossings[ch] as f64 / (2.0 * duration));
            let tv_duration = (self.tv_t_last - self.tv_t_first).max(self.dt_s);
            self.windows.push(WindowChattering {
                mode: self.mode.unwrap_or(FlightMode::Manual),
                t_start_s: self.t_first_centre,
                t_end_s: self.t_last_centre,
                u_hf_rms: [rms[0], rms[1], rms[2], rms[3]],
                rotor_speed_hf_rms_rads: [rms[4], rms[5], rms[6], rms[7]],
                euler_hf_rms_rad: [rms[8], rms[9], rms[10]],
                dominant_frequency_hz: dominant,
                u_total_variation_per_s: self.tv.map(|v| v / tv_duration),
            });
        }
        self.n = 0;
        self.sum_sq = [0.0; SIGNALS];
        self.crossings = [0; SIGNALS];
        self.tv = [0.0; 3];
        self.tv_rows = 0;
        self.restart_filter();
    }

    /// Takes the row of one plant step.
    pub fn observe(&mut self, row: &LogRow) {
        if self.mode != Some(row.mode) {
            self.close_window();
            self.mode = Some(row.mode);
            self.seg_start_s = row.t;
        }
        if !matches!(row.mode, FlightMode::GpsFixed | FlightMode::Autonomous)
            || row.t < self.seg_start_s + SWITCH_EXCLUSION_S - 1e-9
        {
            return;
        }
        if row.on_ground {
            self.restart_filter();
            return;
        }
        let x: [f64; SIGNALS] = [
            row.u[0],
            row.u[1],
            row.u[2],
            row.u[3],
            row.w[0],
            row.w[1],
            row.w[2],
            row.w[3],
            row.euler[0],
            row.euler[1],
            row.euler[2],
        ];
        if x.iter().any(|v| !v.is_finite()) {
            return;
        }

        // Total variation of U2..U4.
        let u = [row.u[1], row.u[2], row.u[3]];
        if let Some(p) = self.prev_u {
            for j in 0..3 {
                self.tv[j] += (u[j] - p[j]).abs();
            }
            self.tv_t_last = row.t;
        } else if self.tv_rows == 0 {
            self.tv_t_first = row.t;
            self.tv_t_last = row.t;
        }
        self.tv_rows += 1;
        self.prev_u = Some(u);

        // Moving sum on the ring.
        let len = self.ring.len();
        let evicted = self.ring[self.head];
        self.ring[self.head] = x;
        // (No `%`: an integer division in every step.)
        self.head = if self.head + 1 == len {
            0
        } else {
            self.head + 1
        };
        if self.filled < len {
            self.filled += 1;
            for (sum, v) in self.sum.iter_mut().zip(x) {
                *sum += v;
            }
        } else {
            for i in 0..SIGNALS {
                self.sum[i] += x[i] - evicted[i];
            }
        }
        self.since_resum += 1;
        if self.since_resum >= len && self.filled == len {
            self.since_resum = 0;
            self.sum = [0.0; SIGNALS];
            for s in &self.ring {
                for (sum, v) in self.sum.iter_mut().zip(s) {
                    *sum += v;
                }
            }
        }
        if self.filled < len {
            return;
        }

        // Residual of the centre sample (head is now the oldest; the centre is H after it).
        let c = self.head + self.half;
        let centre = &self.ring[if c >= len { c - len } else { c }];
        let t_centre = row.t - self.half as f64 * self.dt_s;
        if self.n == 0 {
            self.t_first_centre = t_centre;
        }
        self.t_last_centre = t_centre;
        self.n += 1;
        for (i, &c) in centre.iter().enumerate() {
            let r = c - self.sum[i] / len as f64;
            self.sum_sq[i] += r * r;
            let s = if r > 0.0 {
                1
            } else if r < 0.0 {
                -1
            } else {
                0
            };
            if s != 0 {
                if self.last_sign[i] != 0 && s != self.last_sign[i] {
                    self.crossings[i] += 1;
                }
                self.last_sign[i] = s;
            }
        }
    }

    /// The windows so far, the open one closed.
    pub fn finish(mut self) -> Chattering {
        self.close_window();
        let hover = self
            .windows
            .iter()
            .find(|w| w.mode == FlightMode::GpsFixed)
            .cloned();
        let cruise = self
            .windows
            .iter()
            .filter(|w| w.mode == FlightMode::Autonomous)
            .max_by(|a, b| {
                (a.t_end_s - a.t_start_s)
                    .partial_cmp(&(b.t_end_s - b.t_start_s))
                    .unwrap_or(core::cmp::Ordering::Equal)
            })
            .cloned();
        Chattering {
            hover,
            cruise,
            windows: self.windows,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    /// Feeds `f(t) -> row` over [0, t_end] at DT.
    fn feed(t_end: f64, f: impl Fn(f64) -> LogRow) -> Chattering {
        let mut acc = ChatteringAccumulator::new(DT);
        let n = (t_end / DT).round() as usize;
        for k in 0..=n {
            acc.observe(&f(k as f64 * DT));
        }
        acc.finish()
    }

    fn hover_row(t: f64) -> LogRow {
        LogRow {
            t,
            mode: FlightMode::GpsFixed,
            u: [12.4, 0.0, 0.0, 0.0],
            w: [570.0; 4],
            ..LogRow::ZERO
        }
    }

    #[test]
    fn a_sine_gives_its_rms_and_frequency() {
        // 4 Hz and 8 Hz: whole periods in the 0.251 s average, which removes (almost) nothing.
        for (f_hz, tol) in [(4.0, 0.01), (8.0, 0.01)] {
            let amp = 0.05;
            let ch = feed(6.0, |t| {
                let s = amp * (2.0 * core::f64::consts::PI * f_hz * t).sin();
                let mut r = hover_row(t);
                r.u[1] = s;
                r.w[0] = 570.0 + 200.0 * s;
                r.euler[0] = 0.1 * s;
                r
            });
            let w = ch.hover.expect("a GPS-fixed window");
            let rms = amp / 2f64.sqrt();
            assert!(
                (w.u_hf_rms[1] / rms - 1.0).abs() < tol,
                "{f_hz} Hz: {}",
                w.u_hf_rms[1]
            );
            assert!((w.rotor_speed_hf_rms_rads[0] / (200.0 * rms) - 1.0).abs() < tol);
            assert!((w.euler_hf_rms_rad[0] / (0.1 * rms) - 1.0).abs() < tol);
            let f = w.dominant_frequency_hz.expect("crossings");
            assert!((f - f_hz).abs() < 0.05 * f_hz, "{f} Hz against {f_hz}");
            // Total variation of A sin(2πft): 4 A f per second.
            let tv = 4.0 * amp * f_hz;
            assert!(
                (w.u_total_variation_per_s[0] / tv - 1.0).abs() < 0.01,
                "{}",
                w.u_total_variation_per_s[0]
            );
            // The constant channels have no HF part.
            assert!(w.u_hf_rms[0] < 1e-9 && w.u_hf_rms[2] < 1e-12);
            assert_eq!(w.u_total_variation_per_s[1], 0.0);
        }
    }

    #[test]
    fn slow_manoeuvres_are_not_chattering() {
        // A 0.2 Hz, 0.3 rad roll: the residual of a 0.25 s average is ~1 % of it.
        let ch = feed(12.0, |t| {
            let mut r = hover_row(t);
            r.euler[0] = 0.3 * (2.0 * core::f64::consts::PI * 0.2 * t).sin();
            r
        });
        let w = ch.hover.unwrap();
        assert!(
            w.euler_hf_rms_rad[0] < 0.01 * 0.3,
            "{}",
            w.euler_hf_rms_rad[0]
        );
    }

    #[test]
    fn windows_skip_a_second_after_each_switch_and_other_modes() {
        let ch = feed(10.0, |t| {
            let mode = if t < 3.0 {
                FlightMode::Altitude
            } else if t < 6.0 {
                FlightMode::GpsFixed
            } else {
                FlightMode::Autonomous
            };
            LogRow {
                mode,
                ..hover_row(t)
            }
        });
        assert_eq!(ch.windows.len(), 2);
        let h = ch.hover.unwrap();
        assert!((h.t_start_s - 4.125).abs() < 1.5e-3, "{}", h.t_start_s);
        assert!((h.t_end_s - (6.0 - 0.125)).abs() < 2.5e-3, "{}", h.t_end_s);
        let c = ch.cruise.unwrap();
        assert_eq!(c.mode, FlightMode::Autonomous);
        assert!((c.t_start_s - 7.125).abs() < 1.5e-3);
        assert_eq!(c.dominant_frequency_hz, None);
    }

    #[test]
    fn a_short_or_grounded_segment_gives_no_window() {
        let ch = feed(3.0, |t| LogRow {
            on_ground: true,
            ..hover_row(t)
        });
        assert!(ch.hover.is_none() && ch.windows.is_empty());
        let ch = feed(1.2, hover_row);
        assert!(ch.hover.is_none());
    }
}
