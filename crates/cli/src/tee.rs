//! A log sink that streams to a CSV sink and keeps a decimated copy in memory for the figures.
//!
//! Every plant step's row goes into a [`TeeSink`] (in `supertwist run`, on the logs thread,
//! which also writes log.ulg). It forwards every `csv_every`-th row
//! (the `--log-every N` option) to the inner sink, and keeps at most `max_rows` rows in a
//! pre-sized `Vec`, one per `duration / max_rows` seconds of simulated time, plus the last row
//! seen (so that the figures of a failed run end where the flight ended). Nothing is allocated
//! per row. [`TeeSink::finish`] forwards the last row if the stride skipped it, so that the CSV,
//! like the engine's own `log_every`, always ends with the run's last instant.

use std::io;
use supertwist_sim::{LogRow, LogSink};

/// Default number of rows kept in memory for the figures: 20 000 (one per 4 ms of the 80 s
/// forest-fire mission), enough for the figures' min/max decimation to keep peaks.
pub const DEFAULT_MEMORY_ROWS: usize = 20_000;

/// The tee (see the module documentation), forwarding to the sink `S`.
pub struct TeeSink<S> {
    inner: S,
    csv_every: usize,
    seen: u64,
    interval_s: f64,
    next_keep_t: f64,
    rows: Vec<LogRow>,
    last: Option<LogRow>,
    last_kept: bool,
    last_forwarded: bool,
    forwarded: u64,
}

impl<S: LogSink> TeeSink<S> {
    /// A tee that forwards one row in `csv_every` (≥ 1; 0 is taken as 1) to `inner`, and keeps
    /// up to `max_rows` (≥ 2) rows spread over `duration_s` seconds of simulated time.
    pub fn new(inner: S, csv_every: usize, duration_s: f64, max_rows: usize) -> Self {
        let max_rows = max_rows.max(2);
        let duration_s = if duration_s.is_finite() && duration_s > 0.0 {
            duration_s
        } else {
            1.0
        };
        Self {
            inner,
            csv_every: csv_every.max(1),
            seen: 0,
            // One row per interval over the duration uses max_rows - 1 slots, the last row one.
            interval_s: duration_s / (max_rows - 2).max(1) as f64,
            next_keep_t: f64::NEG_INFINITY,
            rows: Vec::with_capacity(max_rows),
            last: None,
            last_kept: false,
            last_forwarded: false,
            forwarded: 0,
        }
    }

    /// Number of rows seen (every step).
    pub fn rows_seen(&self) -> u64 {
        self.seen
    }

    /// Number of rows forwarded to the CSV sink.
    pub fn rows_forwarded(&self) -> u64 {
        self.forwarded
    }

    /// Forwards the last row seen if the stride skipped it. Call once, after the run.
    pub fn finish(&mut self) -> io::Result<()> {
        if let (Some(last), false) = (self.last, self.last_forwarded) {
            self.inner.record(&last)?;
            self.forwarded += 1;
            self.last_forwarded = true;
        }
        Ok(())
    }

    /// The rows kept for the figures, in time order, ending with the last row seen.
    pub fn into_rows(self) -> Vec<LogRow> {
        self.into_parts().0
    }

    /// The rows of [`TeeSink::into_rows`] and the inner sink.
    pub fn into_parts(mut self) -> (Vec<LogRow>, S) {
        if let (Some(last), false) = (self.last, self.last_kept) {
            if self.rows.len() < self.rows.capacity() {
                self.rows.push(last);
            } else if let Some(end) = self.rows.last_mut() {
                *end = last;
            }
        }
        (self.rows, self.inner)
    }
}

impl<S: LogSink> TeeSink<S> {
    /// [`LogSink::record`] but for the copy of the last row seen, which the caller makes.
    fn take(&mut self, row: &LogRow) -> io::Result<()> {
        let forward = self.seen.is_multiple_of(self.csv_every as u64);
        self.seen += 1;
        self.last_kept = false;
        // Keep one row per interval; the tolerance absorbs round-off in t = n·dt.
        if row.t + 1e-9 >= self.next_keep_t && self.rows.len() + 1 < self.rows.capacity() {
            self.rows.push(*row);
            self.last_kept = true;
            self.next_keep_t = if self.next_keep_t.is_finite() {
                let mut next = self.next_keep_t + self.interval_s;
                while next <= row.t + 1e-9 {
                    next += self.interval_s;
                }
                next
            } else {
                row.t + self.interval_s
            };
        }
        self.last_forwarded = forward;
        if forward {
            self.inner.record(row)?;
            self.forwarded += 1;
        }
        Ok(())
    }
}

impl<S: LogSink> LogSink for TeeSink<S> {
    fn record(&mut self, row: &LogRow) -> io::Result<()> {
        self.last = Some(*row);
        self.take(row)
    }

    /// As [`LogSink::record`] of each row, with one copy of the last row per batch.
    fn record_all(&mut self, rows: &[LogRow]) -> io::Result<()> {
        let (result, last) = crate::pipeline::take_each(rows, |row| self.take(row));
        if let Some(last) = last {
            self.last = Some(*last);
        }
        result
    }

    /// Every record goes to the inner sink, whatever the row stride.
    fn event(&mut self, t_s: f64, text: &str) -> io::Result<()> {
        self.inner.event(t_s, text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use supertwist_control::FlightMode;
    use supertwist_sim::MemorySink;

    fn row(t: f64) -> LogRow {
        LogRow {
            t,
            mode: FlightMode::Autonomous,
            ..LogRow::ZERO
        }
    }

    #[test]
    fn forwards_every_nth_row_starting_with_the_first() {
        let inner = MemorySink::with_capacity(100);
        let mut tee = TeeSink::new(inner, 3, 1.0, 100);
        for i in 0..10 {
            tee.record(&row(i as f64 * 1e-3)).unwrap();
        }
        assert_eq!(tee.rows_seen(), 10);
        assert_eq!(tee.rows_forwarded(), 4);
        let (_, inner) = tee.into_parts();
        let steps: Vec<i64> = inner
            .rows
            .iter()
            .map(|r| (r.t * 1e3).round() as i64)
            .collect();
        assert_eq!(steps, vec![0, 3, 6, 9]);
    }

    #[test]
    fn keeps_a_bounded_evenly_spread_copy_ending_at_the_last_row() {
        let max = 102;
        let mut tee = TeeSink::new(supertwist_sim::NullSink, 1, 10.0, max);
        let n = 10_001; // 0..=10 s at 1 ms
        for i in 0..n {
            tee.record(&row(i as f64 * 1e-3)).unwrap();
        }
        let rows = tee.into_rows();
        assert!(rows.len() <= max, "{} rows", rows.len());
        assert!(rows.len() >= max - 2, "{} rows", rows.len());
        assert_eq!(rows.first().unwrap().t, 0.0);
        assert_eq!(rows.last().unwrap().t, 10.0);
        // Spacing close to 0.1 s everywhere (except possibly the final row).
        for w in rows[..rows.len() - 1].windows(2) {
            let dt = w[1].t - w[0].t;
            assert!((dt - 0.1).abs() < 2e-3, "spacing {dt}");
        }
    }

    #[test]
    fn a_run_that_stops_early_still_ends_with_its_last_row() {
        let mut tee = TeeSink::new(supertwist_sim::NullSink, 1, 10.0, 12);
        for i in 0..1234 {
            tee.record(&row(i as f64 * 1e-3)).unwrap();
        }
        let rows = tee.into_rows();
        assert!((rows.last().unwrap().t - 1.233).abs() < 1e-12);
    }

    #[test]
    fn rows_recorded_in_batches_keep_and_forward_the_same_rows() {
        let rows: Vec<LogRow> = (0..1234).map(|i| row(i as f64 * 1e-3)).collect();
        let steps = |rows: &[LogRow]| -> Vec<i64> {
            rows.iter().map(|r| (r.t * 1e3).round() as i64).collect()
        };
        let mut one = TeeSink::new(MemorySink::with_capacity(2000), 7, 1.234, 50);
        for r in &rows {
            one.record(r).unwrap();
        }
        let mut batched = TeeSink::new(MemorySink::with_capacity(2000), 7, 1.234, 50);
        for chunk in rows.chunks(128) {
            batched.record_all(chunk).unwrap();
        }
        for tee in [&mut one, &mut batched] {
            tee.finish().unwrap();
        }
        assert_eq!(one.rows_forwarded(), batched.rows_forwarded());
        let ((kept_1, inner_1), (kept_b, inner_b)) = (one.into_parts(), batched.into_parts());
        assert_eq!(steps(&kept_1), steps(&kept_b));
        assert_eq!(steps(&inner_1.rows), steps(&inner_b.rows));
        // The last row (1233, not a multiple of 7) is forwarded by finish and kept last.
        assert_eq!(steps(&inner_b.rows).last(), Some(&1233));
        assert_eq!(steps(&kept_b).last(), Some(&1233));
    }
}
