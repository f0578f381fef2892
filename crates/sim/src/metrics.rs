//! Run metrics, computed on the fly from the row stream (no row is stored).
//!
//! The engine feeds [`MetricsAccumulator::observe`] the row of **every plant step** (whatever the
//! log decimation), so the metrics do not depend on `--log-every`. Each row counts for one plant
//! step dt. Definitions (these are the acceptance definitions of issue 4):
//!
//! - **Position error** e(t) = |p(t) − p_ref(t)|, the Euclidean distance (3-D) between the true
//!   position and the controller's reference. In attitude-only modes the horizontal reference is
//!   the current position, so e is then the altitude error (altitude) or 0 (manual).
//! - **Mode segment**: a maximal run of rows in one mode. Its RMSE is √(mean e²) over its rows.
//! - **Autonomous tracking RMSE**: √(mean e²) over the rows in autonomous mode, excluding the
//!   first [`ENTRY_EXCLUSION_S`] (2 s) after each entry into autonomous and every wind interval
//!   [start, end + [`WIND_EXCLUSION_AFTER_S`]] (3 s).
//! - **Switch**: a change of the active mode between two consecutive rows; its instant is the
//!   first row in the new mode. *Altitude deviation* = max |z(t) − z(t_switch)| over
//!   t ∈ [t_switch, t_switch + [`SWITCH_WINDOW_S`]] (3 s). *U jump*, per channel: the largest
//!   change of the commanded U_i from one row to the next over the rows in
//!   [t_switch, t_switch + [`U_JUMP_WINDOW_S`]] (the first of them compared with the last row
//!   before the switch). A short window rather than the single row of the switch, because a
//!   controller may hold its output on the switching update and step on the next one; a
//!   bumpless switch shows a jump no larger than the ordinary step-to-step variation.
//! - **Switch records**: the switches as the controller reported them, with its reason
//!   ([`MetricsAccumulator::controller_switch`]). The accumulator keeps them and gives each the
//!   U jump of the row switch at the same instant into the same mode, as it measures it.
//! - **GPS hold**: for each GPS-fixed segment, the held point is the position reference at the
//!   first row at least [`HOLD_SETTLE_S`] (1.5 s) after entry; the deviation is the largest
//!   |p(t) − held point| from then to the end of the segment. (A controller that captures the
//!   point at entry and one that brakes first are measured alike; a reference that wanders
//!   after 1.5 s counts as deviation.)
//! - **Rotor forces**: the peak of the actual rotor forces F_i against the limit b ω_max².
//!   A row is **saturated** when the mixer reports saturation or some actual F_i is within
//!   10⁻⁶ (relative) of the limit; the saturated fraction is saturated rows / all rows.
//! - **Wind**: for each interval/gust window [start, end], the largest e(t) inside it, and the
//!   *recovery time*: the earliest t_r ≥ end from which e stays below [`RECOVERY_THRESHOLD_M`]
//!   (0.1 m) for [`RECOVERY_HOLD_S`] (1 s), minus end. If the run ends before the 1 s is over,
//!   the pending t_r is taken. `None` means e never came back under 0.1 m.

use serde::{Serialize, Serializer};
use supertwist_control::FlightMode;

use crate::chattering::{Chattering, ChatteringAccumulator};
use crate::log::LogRow;

/// Time after each entry into autonomous excluded from the tracking RMSE, s.
pub const ENTRY_EXCLUSION_S: f64 = 2.0;
/// Time after each wind interval excluded from the tracking RMSE, s.
pub const WIND_EXCLUSION_AFTER_S: f64 = 3.0;
/// Window after a switch over which the altitude deviation is measured, s.
pub const SWITCH_WINDOW_S: f64 = 3.0;
/// Window after a switch over which the U1..U4 jump is measured, s (50 updates at 1 kHz).
pub const U_JUMP_WINDOW_S: f64 = 0.05;
/// Time after entry into GPS fixed before the hold is measured, s.
pub const HOLD_SETTLE_S: f64 = 1.5;
/// Position error under which the vehicle counts as recovered from the wind, m.
pub const RECOVERY_THRESHOLD_M: f64 = 0.1;
/// How long the error must stay under the threshold to count as recovered, s.
pub const RECOVERY_HOLD_S: f64 = 1.0;
/// Largest number of segments, switches and holds recorded (later ones are counted, not kept).
pub const MAX_RECORDS: usize = 10_000;

fn mode_name<S: Serializer>(m: &FlightMode, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(m.name())
}

/// A change of the active mode, as the controller reported it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwitchRecord {
    /// Time of the controller update that switched, s.
    pub t_s: f64,
    /// Mode before.
    #[serde(serialize_with = "mode_name")]
    pub from: FlightMode,
    /// Mode after.
    #[serde(serialize_with = "mode_name")]
    pub to: FlightMode,
    /// Why (the controller's `ModeReason` text: "requested", "requires a position fix", ...).
    pub reason: String,
    /// Largest step-to-step |ΔU1| (N), |ΔU2|, |ΔU3|, |ΔU4| (N m) of the commanded U1..U4 in the
    /// 50 ms from the switch: the same number as the switch's entry in [`Metrics::switches`].
    /// Final once the 50 ms are over (it grows while they last).
    pub u_jump: [f64; 4],
}

/// One maximal stretch of rows in one mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SegmentMetrics {
    /// The mode.
    #[serde(serialize_with = "mode_name")]
    pub mode: FlightMode,
    /// Time of the first row, s.
    pub t_start_s: f64,
    /// Time of the first row after the segment (or of the last row of the run), s.
    pub t_end_s: f64,
    /// RMS position error over the segment, m.
    pub rmse_m: f64,
    /// Largest position error over the segment, m.
    pub max_error_m: f64,
}

/// What a switch did to the altitude and to U1..U4.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwitchMetrics {
    /// Instant of the switch (first row in the new mode), s.
    pub t_s: f64,
    /// Mode before.
    #[serde(serialize_with = "mode_name")]
    pub from: FlightMode,
    /// Mode after.
    #[serde(serialize_with = "mode_name")]
    pub to: FlightMode,
    /// Altitude at the switch, m.
    pub z_at_switch_m: f64,
    /// Largest |z − z_at_switch| over the following 3 s (or to the end of the run), m.
    pub altitude_deviation_m: f64,
    /// Largest row-to-row |ΔU1| (N), |ΔU2|, |ΔU3|, |ΔU4| (N m) in the 50 ms from the switch.
    pub u_jump: [f64; 4],
}

/// One GPS-fixed hold.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoldMetrics {
    /// Entry into GPS fixed, s.
    pub t_entry_s: f64,
    /// End of the segment, s.
    pub t_exit_s: f64,
    /// The held point (position reference 1.5 s after entry), m; `None` if the segment was
    /// shorter than 1.5 s.
    pub held_point_m: Option<[f64; 3]>,
    /// Largest |p − held point| from 1.5 s after entry to the exit, m; `None` as above.
    pub max_deviation_m: Option<f64>,
}

/// The response to one wind window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindMetrics {
    /// Start of the window, s.
    pub start_s: f64,
    /// End of the window, s.
    pub end_s: f64,
    /// Largest position error inside the window, m (0 if the run did not reach it).
    pub max_deviation_m: f64,
    /// Time from the end of the window until the error is back under 0.1 m (and stays there
    /// 1 s), s. `None`: never recovered within the run.
    pub recovery_time_s: Option<f64>,
}

/// RMS position error per mode over all its segments, m (`None`: the mode was never active).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ModeRmse {
    /// Manual mode.
    pub manual: Option<f64>,
    /// Altitude mode.
    pub altitude: Option<f64>,
    /// GPS-fixed mode.
    pub gps_fixed: Option<f64>,
    /// Autonomous mode (all its rows; see `autonomous_tracking_rmse_m` for the acceptance one).
    pub autonomous: Option<f64>,
}

/// All metrics of a run (`summary.json`). See the module documentation for the definitions.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Rows observed (plant steps + the final row).
    pub samples: u64,
    /// Every mode segment, in order.
    pub segments: Vec<SegmentMetrics>,
    /// RMS position error per mode, m.
    pub rmse_by_mode: ModeRmse,
    /// Autonomous RMS position error with the acceptance exclusions, m (`None`: no row left).
    pub autonomous_tracking_rmse_m: Option<f64>,
    /// Largest position error of the rows counted in `autonomous_tracking_rmse_m`, m.
    pub autonomous_tracking_max_error_m: Option<f64>,
    /// Every switch, in order.
    pub switches: Vec<SwitchMetrics>,
    /// Largest altitude deviation in the 3 s after a switch into GPS fixed or altitude, m.
    pub max_altitude_deviation_after_switch_m: Option<f64>,
    /// Largest |ΔU1| (N), |ΔU2|, |ΔU3|, |ΔU4| (N m) over all switches.
    pub max_u_jump: [f64; 4],
    /// Every GPS-fixed hold, in order.
    pub gps_holds: Vec<HoldMetrics>,
    /// Largest hold deviation over all holds, m.
    pub gps_hold_max_deviation_m: Option<f64>,
    /// Largest actual rotor force, N.
    pub rotor_force_peak_n: f64,
    /// Rotor force limit b ω_max² of the plant, N.
    pub motor_force_limit_n: f64,
    /// Fraction of the rows that were saturated (0..1).
    pub saturated_fraction: f64,
    /// Time spent saturated, s.
    pub saturated_time_s: f64,
    /// Response to each wind window.
    pub wind: Vec<WindMetrics>,
    /// Largest position error inside any wind window, m.
    pub wind_max_deviation_m: Option<f64>,
    /// Longest recovery time over the wind windows, s (`None` if there is no window or one
    /// never recovered).
    pub wind_recovery_time_s: Option<f64>,
    /// Plant steps per wall-clock second (set by the engine).
    pub steps_per_s: f64,
    /// Records not kept because of [`MAX_RECORDS`].
    pub records_dropped: u64,
    /// Chattering per hover and cruise window (see [`crate::chattering`]).
    pub chattering: Chattering,
}

#[derive(Clone, Copy, Debug, Default)]
struct SumSq {
    sum: f64,
    n: u64,
    max: f64,
}

impl SumSq {
    fn add(&mut self, e: f64) {
        self.sum += e * e;
        self.n += 1;
        if e > self.max || e.is_nan() {
            self.max = e;
        }
    }
    fn rms(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sum / self.n as f64).sqrt())
    }
}

#[derive(Clone, Debug)]
struct WindState {
    m: WindMetrics,
    /// Candidate recovery instant (error under threshold since then), s.
    candidate: Option<f64>,
    /// Recovery confirmed.
    done: bool,
}

/// The previous row's time (s), mode and U1..U4 (N, N m): what [`MetricsAccumulator::observe`]
/// compares the next row with.
#[derive(Clone, Copy, Debug)]
struct PrevRow {
    t: f64,
    mode: FlightMode,
    u: [f64; 4],
}

/// Streams rows into [`Metrics`].
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    dt_s: f64,
    recovery_threshold_m: f64,
    limit_n: f64,
    metrics: Metrics,
    /// What the metrics keep of the previous row (not the whole row: it is copied every step).
    prev: Option<PrevRow>,
    /// The open segment: mode, start, error sums.
    seg_mode: FlightMode,
    seg_start: f64,
    seg: SumSq,
    by_mode: [SumSq; 4],
    tracking: SumSq,
    last_autonomous_entry: f64,
    /// Index of the first switch whose 3 s window may still be open.
    first_open_switch: usize,
    /// The open GPS-fixed hold, if in GPS fixed.
    hold_open: bool,
    hold_entry: f64,
    hold_point: Option<[f64; 3]>,
    hold_max: f64,
    wind: Vec<WindState>,
    saturated_rows: u64,
    /// `None` after [`MetricsAccumulator::drop_chattering`].
    chattering: Option<ChatteringAccumulator>,
    /// The controller's switch records, in order.
    records: Vec<SwitchRecord>,
    /// For each entry of `metrics.switches`, the index of its record in `records`, if any.
    record_of_switch: Vec<Option<usize>>,
    /// Switch records not kept because of [`MAX_RECORDS`].
    records_dropped: u64,
}

impl MetricsAccumulator {
    /// An accumulator for a run of plant step `dt_s`, rotor force limit `motor_force_limit_n`
    /// (N) and the scenario's wind windows `(start, end)` in s.
    pub fn new(dt_s: f64, motor_force_limit_n: f64, wind_intervals: &[(f64, f64)]) -> Self {
        let switches = Vec::with_capacity(64);
        Self {
            dt_s,
            recovery_threshold_m: RECOVERY_THRESHOLD_M,
            limit_n: motor_force_limit_n,
            metrics: Metrics {
                motor_force_limit_n,
                switches,
                segments: Vec::with_capacity(64),
                gps_holds: Vec::with_capacity(16),
                ..Metrics::default()
            },
            prev: None,
            seg_mode: FlightMode::Manual,
            seg_start: 0.0,
            seg: SumSq::default(),
            by_mode: [SumSq::default(); 4],
            tracking: SumSq::default(),
            last_autonomous_entry: f64::NEG_INFINITY,
            first_open_switch: 0,
            hold_open: false,
            hold_entry: 0.0,
            hold_point: None,
            hold_max: 0.0,
            wind: wind_intervals
                .iter()
                .map(|&(start_s, end_s)| WindState {
                    m: WindMetrics {
                        start_s,
                        end_s,
                        max_deviation_m: 0.0,
                        recovery_time_s: None,
                    },
                    candidate: None,
                    done: false,
                })
                .collect(),
            saturated_rows: 0,
            chattering: Some(ChatteringAccumulator::new(dt_s)),
            records: Vec::with_capacity(64),
            record_of_switch: Vec::with_capacity(64),
            records_dropped: 0,
        }
    }

    /// Stops measuring chattering: `Metrics::chattering` stays empty (no windows), and each row
    /// costs about 400 instructions less (the 251-sample moving average of 11 signals). For
    /// callers that do not read it: a campaign's runs.
    pub fn drop_chattering(&mut self) {
        self.chattering = None;
    }

    /// The same accumulator with room for `n` switches reserved up front, so that recording
    /// them allocates nothing during a run (the engine reserves for its mode schedule).
    pub fn with_switch_capacity(mut self, n: usize) -> Self {
        self.records.reserve(n);
        self.record_of_switch.reserve(n);
        self.metrics.switches.reserve(n);
        self
    }

    /// Records a switch the controller reported at its update at `t_s` (s), before the row of
    /// that instant is observed. At most [`MAX_RECORDS`] are kept; later ones are counted.
    pub fn controller_switch(&mut self, t_s: f64, from: FlightMode, to: FlightMode, reason: &str) {
        let record = SwitchRecord {
            t_s,
            from,
            to,
            reason: reason.to_string(),
            u_jump: [0.0; 4],
        };
        Self::push_limited(&mut self.records, record, &mut self.records_dropped);
    }

    /// The controller's switch records so far (see [`SwitchRecord::u_jump`] for when their U
    /// jump is final).
    pub fn switch_records(&self) -> &[SwitchRecord] {
        &self.records
    }

    /// The same accumulator with another wind-recovery threshold (m) than the acceptance one,
    /// [`RECOVERY_THRESHOLD_M`]: e.g. twice it for the rigid-body check.
    pub fn with_recovery_threshold_m(mut self, threshold_m: f64) -> Self {
        self.recovery_threshold_m = threshold_m;
        self
    }

    fn push_limited<T>(v: &mut Vec<T>, item: T, dropped: &mut u64) {
        if v.len() < MAX_RECORDS {
            v.push(item);
        } else {
            *dropped += 1;
        }
    }

    fn close_segment(&mut self, t_end: f64) {
        let seg = SegmentMetrics {
            mode: self.seg_mode,
            t_start_s: self.seg_start,
            t_end_s: t_end,
            rmse_m: self.seg.rms().unwrap_or(0.0),
            max_error_m: self.seg.max,
        };
        Self::push_limited(
            &mut self.metrics.segments,
            seg,
            &mut self.metrics.records_dropped,
        );
        if self.hold_open {
            let hold = HoldMetrics {
                t_entry_s: self.hold_entry,
                t_exit_s: t_end,
                held_point_m: self.hold_point,
                max_deviation_m: self.hold_point.map(|_| self.hold_max),
            };
            Self::push_limited(
                &mut self.metrics.gps_holds,
                hold,
                &mut self.metrics.records_dropped,
            );
            self.hold_open = false;
        }
    }

    fn open_segment(&mut self, row: &LogRow) {
        self.seg_mode = row.mode;
        self.seg_start = row.t;
        self.seg = SumSq::default();
        if row.mode == FlightMode::Autonomous {
            self.last_autonomous_entry = row.t;
        }
        if row.mode == FlightMode::GpsFixed {
            self.hold_open = true;
            self.hold_entry = row.t;
            self.hold_point = None;
            self.hold_max = 0.0;
        }
    }

    /// Takes the row of one plant step.
    pub fn observe(&mut self, row: &LogRow) {
        let e = row.position_error();
        self.metrics.samples += 1;
        match self.prev {
            None => self.open_segment(row),
            Some(prev) if prev.mode != row.mode => {
                self.close_segment(row.t);
                let sw = SwitchMetrics {
                    t_s: row.t,
                    from: prev.mode,
                    to: row.mode,
                    z_at_switch_m: row.pos[2],
                    altitude_deviation_m: 0.0,
                    u_jump: [0.0; 4],
                };
                if self.metrics.switches.len() < MAX_RECORDS {
                    // The controller's record of this switch: same instant, same new mode.
                    let n = self.records.len();
                    let record = self
                        .records
                        .last()
                        .filter(|r| (r.t_s - row.t).abs() < 0.5 * self.dt_s && r.to == row.mode)
                        .map(|_| n - 1);
                    self.record_of_switch.push(record);
                }
                Self::push_limited(
                    &mut self.metrics.switches,
                    sw,
                    &mut self.metrics.records_dropped,
                );
                self.open_segment(row);
            }
            Some(_) => {}
        }

        // Segment and per-mode error, in flight only (see the tracking exclusions below).
        if !row.on_ground {
            self.seg.add(e);
            self.by_mode[row.mode.number() as usize].add(e);
        }

        // Autonomous tracking with the acceptance exclusions. A vehicle resting on the ground
        // (before take-off, after touchdown) is not tracking anything: the land reference keeps
        // sinking below ground until the landing is detected, as PX4's does.
        if row.mode == FlightMode::Autonomous
            && !row.on_ground
            && row.t >= self.last_autonomous_entry + ENTRY_EXCLUSION_S
            && !self
                .wind
                .iter()
                .any(|w| row.t >= w.m.start_s && row.t <= w.m.end_s + WIND_EXCLUSION_AFTER_S)
        {
            self.tracking.add(e);
        }

        // Altitude after switches.
        let switches = &mut self.metrics.switches;
        while self.first_open_switch < switches.len()
            && row.t > switches[self.first_open_switch].t_s + SWITCH_WINDOW_S
        {
            self.first_open_switch += 1;
        }
        let open = self.first_open_switch;
        for (sw, record) in switches[open..]
            .iter_mut()
            .zip(&self.record_of_switch[open..])
        {
            if row.t <= sw.t_s + SWITCH_WINDOW_S {
                let d = (row.pos[2] - sw.z_at_switch_m).abs();
                if d > sw.altitude_deviation_m || d.is_nan() {
                    sw.altitude_deviation_m = d;
                }
            }
            if row.t <= sw.t_s + U_JUMP_WINDOW_S + 1e-9 {
                if let Some(prev) = &self.prev {
                    for j in 0..4 {
                        let d = (row.u[j] - prev.u[j]).abs();
                        if d > sw.u_jump[j] || d.is_nan() {
                            sw.u_jump[j] = d;
                        }
                    }
                    if let Some(r) = *record {
                        self.records[r].u_jump = sw.u_jump;
                    }
                }
            }
        }

        // GPS hold.
        if self.hold_open && row.t >= self.hold_entry + HOLD_SETTLE_S - 1e-9 {
            let p = *self.hold_point.get_or_insert(row.pos_ref);
            let d = ((row.pos[0] - p[0]).powi(2)
                + (row.pos[1] - p[1]).powi(2)
                + (row.pos[2] - p[2]).powi(2))
            .sqrt();
            if d > self.hold_max || d.is_nan() {
                self.hold_max = d;
            }
        }

        // Rotor forces and saturation.
        let mut at_limit = false;
        for &f in &row.f {
            if f > self.metrics.rotor_force_peak_n || f.is_nan() {
                self.metrics.rotor_force_peak_n = f;
            }
            at_limit |= f >= self.limit_n * (1.0 - 1e-6);
        }
        if row.saturated || at_limit {
            self.saturated_rows += 1;
        }

        // Wind.
        for w in &mut self.wind {
            if row.t >= w.m.start_s && row.t <= w.m.end_s && (e > w.m.max_deviation_m || e.is_nan())
            {
                w.m.max_deviation_m = e;
            }
            if row.t >= w.m.end_s && !w.done {
                if e < self.recovery_threshold_m {
                    let c = *w.candidate.get_or_insert(row.t);
                    if row.t - c >= RECOVERY_HOLD_S - 1e-9 {
                        w.done = true;
                        w.m.recovery_time_s = Some(c - w.m.end_s);
                    }
                } else {
                    w.candidate = None;
                }
            }
        }

        if let Some(c) = self.chattering.as_mut() {
            c.observe(row);
        }
        self.prev = Some(PrevRow {
            t: row.t,
            mode: row.mode,
            u: row.u,
        });
    }

    /// The metrics so far, with `steps_per_s` set.
    pub fn finish(self, steps_per_s: f64) -> Metrics {
        self.finish_with_switches(steps_per_s).0
    }

    /// The metrics so far, with `steps_per_s` set; the controller's switch records with their
    /// U jumps; and how many switch records were not kept.
    pub fn finish_with_switches(mut self, steps_per_s: f64) -> (Metrics, Vec<SwitchRecord>, u64) {
        let t_end = self.prev.map_or(0.0, |r| r.t);
        if self.prev.is_some() {
            self.close_segment(t_end);
        }
        let m = &mut self.metrics;
        m.steps_per_s = steps_per_s;
        m.rmse_by_mode = ModeRmse {
            manual: self.by_mode[0].rms(),
            altitude: self.by_mode[1].rms(),
            gps_fixed: self.by_mode[2].rms(),
            autonomous: self.by_mode[3].rms(),
        };
        m.autonomous_tracking_rmse_m = self.tracking.rms();
        m.autonomous_tracking_max_error_m = (self.tracking.n > 0).then_some(self.tracking.max);
        m.max_altitude_deviation_after_switch_m = m
            .switches
            .iter()
            .filter(|s| matches!(s.to, FlightMode::GpsFixed | FlightMode::Altitude))
            .map(|s| s.altitude_deviation_m)
            .reduce(f64::max);
        for s in &m.switches {
            for j in 0..4 {
                m.max_u_jump[j] = m.max_u_jump[j].max(s.u_jump[j]);
            }
        }
        m.gps_hold_max_deviation_m = m
            .gps_holds
            .iter()
            .filter_map(|h| h.max_deviation_m)
            .reduce(f64::max);
        if m.samples > 0 {
            m.saturated_fraction = self.saturated_rows as f64 / m.samples as f64;
        }
        m.saturated_time_s = self.saturated_rows as f64 * self.dt_s;
        for w in &mut self.wind {
            if !w.done {
                // The run ended during the 1 s confirmation: take the pending instant.
                w.m.recovery_time_s = w.candidate.map(|c| c - w.m.end_s);
            }
        }
        m.wind = self.wind.iter().map(|w| w.m.clone()).collect();
        let reached: Vec<&WindMetrics> = m.wind.iter().filter(|w| w.start_s <= t_end).collect();
        m.wind_max_deviation_m = reached.iter().map(|w| w.max_deviation_m).reduce(f64::max);
        m.wind_recovery_time_s = if reached.iter().all(|w| w.recovery_time_s.is_some()) {
            reached
                .iter()
                .filter_map(|w| w.recovery_time_s)
                .reduce(f64::max)
        } else {
            None
        };
        m.chattering = self
            .chattering
            .map(ChatteringAccumulator::finish)
            .unwrap_or_default();
        (self.metrics, self.records, self.records_dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.01;

    fn row(t: f64, mode: FlightMode, pos: [f64; 3], pos_ref: [f64; 3]) -> LogRow {
        LogRow {
            t,
            mode,
            pos,
            pos_ref,
            ..LogRow::ZERO
        }
    }

    /// Runs `f(t) -> row` over [0, t_end] at DT.
    fn run(t_end: f64, winds: &[(f64, f64)], f: impl Fn(f64) -> LogRow) -> Metrics {
        let mut acc = MetricsAccumulator::new(DT, 7.3, winds);
        let n = (t_end / DT).round() as usize;
        for k in 0..=n {
            acc.observe(&f(k as f64 * DT));
        }
        acc.finish(1.0)
    }

    #[test]
    fn constant_error_gives_that_rmse_and_one_segment() {
        let m = run(5.0, &[], |t| {
            row(t, FlightMode::GpsFixed, [0.3, 0.4, 1.0], [0.0, 0.0, 1.0])
        });
        assert_eq!(m.segments.len(), 1);
        assert!((m.segments[0].rmse_m - 0.5).abs() < 1e-12);
        assert!((m.rmse_by_mode.gps_fixed.unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(m.rmse_by_mode.manual, None);
        assert!(m.switches.is_empty());
    }

    #[test]
    fn tracking_rmse_excludes_entry_and_wind_windows() {
        // Error 1 m in the first 2 s of autonomous and within [4, 5 + 3]; 0.1 m elsewhere.
        let m = run(12.0, &[(4.0, 5.0)], |t| {
            let e = if t < 2.0 || (4.0..=8.0).contains(&t) {
                1.0
            } else {
                0.1
            };
            row(t, FlightMode::Autonomous, [e, 0.0, 2.0], [0.0, 0.0, 2.0])
        });
        assert!((m.autonomous_tracking_rmse_m.unwrap() - 0.1).abs() < 1e-9);
        assert!(m.rmse_by_mode.autonomous.unwrap() > 0.5);
        assert!((m.wind_max_deviation_m.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn switch_records_altitude_deviation_within_three_seconds_and_u_jump() {
        // Switch to altitude at t = 1; z drifts 0.05 m/s for 2 s, then jumps by 1 m at t = 4.5
        // (outside the 3 s window).
        let m = run(6.0, &[], |t| {
            let mode = if t < 1.0 - 1e-9 {
                FlightMode::Autonomous
            } else {
                FlightMode::Altitude
            };
            let z =
                5.0 + if t > 1.0 {
                    0.05 * (t - 1.0).min(2.0)
                } else {
                    0.0
                } + if t > 4.5 { 1.0 } else { 0.0 };
            let mut r = row(t, mode, [0.0, 0.0, z], [0.0, 0.0, z]);
            r.u = if mode == FlightMode::Altitude {
                [12.5, 0.01, 0.0, 0.0]
            } else {
                [12.4, 0.0, 0.0, 0.0]
            };
            r
        });
        assert_eq!(m.switches.len(), 1);
        let s = &m.switches[0];
        assert_eq!(
            (s.from, s.to),
            (FlightMode::Autonomous, FlightMode::Altitude)
        );
        assert!((s.t_s - 1.0).abs() < 1e-9);
        assert!(
            (s.altitude_deviation_m - 0.1).abs() < 1e-9,
            "{}",
            s.altitude_deviation_m
        );
        assert!((s.u_jump[0] - 0.1).abs() < 1e-9);
        assert!((s.u_jump[1] - 0.01).abs() < 1e-12);
        assert_eq!(
            m.max_altitude_deviation_after_switch_m,
            Some(s.altitude_deviation_m)
        );
        assert_eq!(m.segments.len(), 2);
    }

    #[test]
    fn a_controller_switch_record_takes_the_u_jump_of_the_row_switch_at_its_instant() {
        let mut acc = MetricsAccumulator::new(DT, 7.3, &[]);
        for k in 0..=100 {
            let t = k as f64 * DT;
            let mode = if k < 50 {
                FlightMode::Autonomous
            } else {
                FlightMode::GpsFixed
            };
            if k == 50 {
                acc.controller_switch(t, FlightMode::Autonomous, mode, "requested");
            }
            let mut r = row(t, mode, [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]);
            // U1 steps by 0.2 N at the switch and by 0.05 N one row later.
            r.u[0] = 12.0 + if k >= 50 { 0.2 } else { 0.0 } + if k >= 51 { 0.05 } else { 0.0 };
            acc.observe(&r);
        }
        // A record at an instant with no row switch keeps a zero jump.
        acc.controller_switch(1.0, FlightMode::GpsFixed, FlightMode::Altitude, "requested");
        let (m, records, dropped) = acc.finish_with_switches(1.0);
        assert_eq!((records.len(), m.switches.len(), dropped), (2, 1, 0));
        assert_eq!(records[0].u_jump, m.switches[0].u_jump);
        assert!((records[0].u_jump[0] - 0.2).abs() < 1e-9, "{records:?}");
        assert_eq!(records[0].reason, "requested");
        assert_eq!(records[1].u_jump, [0.0; 4]);
    }

    #[test]
    fn gps_hold_measures_from_the_reference_after_one_and_a_half_seconds() {
        // Enters GPS fixed at 2 s moving; 0.5 m overshoot until 3.4 s, then 0.05 m off.
        let m = run(8.0, &[], |t| {
            if t < 2.0 - 1e-9 {
                return row(t, FlightMode::Autonomous, [t, 0.0, 3.0], [t, 0.0, 3.0]);
            }
            let x = if t < 3.4 { 2.5 } else { 2.05 };
            row(t, FlightMode::GpsFixed, [x, 0.0, 3.0], [2.0, 0.0, 3.0])
        });
        assert_eq!(m.gps_holds.len(), 1);
        let h = &m.gps_holds[0];
        assert_eq!(h.held_point_m, Some([2.0, 0.0, 3.0]));
        // Rows from t = 3.5 on: 0.05 m.
        assert!((h.max_deviation_m.unwrap() - 0.05).abs() < 1e-9);
    }

    #[test]
    fn saturation_counts_mixer_flag_and_forces_at_the_limit() {
        let m = run(9.99, &[], |t| {
            let mut r = row(t, FlightMode::Manual, [0.0; 3], [0.0; 3]);
            r.f = [3.0; 4];
            if t < 0.5 {
                r.saturated = true;
            } else if t < 1.0 {
                r.f[2] = 7.3;
            }
            r
        });
        assert!(
            (m.saturated_fraction - 0.1).abs() < 1e-9,
            "{}",
            m.saturated_fraction
        );
        assert!((m.saturated_time_s - 1.0).abs() < 1e-9);
        assert_eq!(m.rotor_force_peak_n, 7.3);
    }

    #[test]
    fn wind_recovery_is_the_start_of_a_one_second_stay_under_ten_centimetres() {
        // Wind [1, 2]; error 0.3 m until 2.5, a blip to 0.2 at 3.0, then 0.05.
        let m = run(6.0, &[(1.0, 2.0)], |t| {
            let e = if t < 2.5 || (t - 3.0).abs() < 1e-9 {
                0.3
            } else {
                0.05
            };
            row(t, FlightMode::Autonomous, [e, 0.0, 1.0], [0.0, 0.0, 1.0])
        });
        let r = m.wind_recovery_time_s.unwrap();
        assert!((r - 1.01).abs() < 1e-9, "{r}");
    }

    #[test]
    fn wind_never_recovered_is_none() {
        let m = run(4.0, &[(1.0, 2.0)], |t| {
            row(t, FlightMode::Autonomous, [0.5, 0.0, 1.0], [0.0, 0.0, 1.0])
        });
        assert_eq!(m.wind_recovery_time_s, None);
        assert_eq!(m.wind[0].recovery_time_s, None);
    }
}
