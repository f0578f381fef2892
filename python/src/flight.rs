//! `supertwist.run`: one scenario flown end to end, with its summary (the CLI's
//! `summary.json`), its log as columns, and optionally the CLI's `log.csv`, `summary.json` and
//! `scenario.toml` in a directory.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde_json::Value;
use supertwist_sim::{CsvLayout, CsvSink, LogRow, LogSink, RunOptions, RunResult, SensorSuite};

use crate::convert::{load, Loaded};

/// The log kept in memory, one column per column of its [`CsvLayout`] (the CLI's `log.csv`:
/// `LogRow::CSV_HEADER`, then the estimate and sensor groups where the scenario has them),
/// pre-sized.
pub struct ColumnLog {
    layout: CsvLayout,
    columns: Vec<Vec<f64>>,
}

impl ColumnLog {
    /// A log of `layout`'s columns with room for `rows` rows.
    pub fn with_capacity(rows: usize, layout: CsvLayout) -> Self {
        Self {
            layout,
            columns: (0..layout.columns())
                .map(|_| Vec::with_capacity(rows))
                .collect(),
        }
    }

    /// The column names, in order.
    pub fn names(&self) -> Vec<String> {
        self.layout.header().split(',').map(str::to_owned).collect()
    }

    /// Appends a row (no allocation below the capacity).
    pub fn push(&mut self, row: &LogRow) {
        let mut j = 0;
        let columns = &mut self.columns;
        row.for_each_value_in(self.layout, |v| {
            if let Some(c) = columns.get_mut(j) {
                c.push(v);
            }
            j += 1;
        });
    }

    /// Rows kept.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The columns one after the other as native-endian f64 bytes (for `numpy.frombuffer`,
    /// reshaped to (columns, rows)).
    pub fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let n = self.rows();
        PyBytes::new_with(py, self.columns.len() * n * 8, |buf| {
            for (c, col) in self.columns.iter().enumerate() {
                let out = &mut buf[c * n * 8..(c + 1) * n * 8];
                for (o, v) in out.chunks_exact_mut(8).zip(col) {
                    o.copy_from_slice(&v.to_ne_bytes());
                }
            }
            Ok(())
        })
    }
}

/// Rows a run of `steps` plant steps logs at every `log_every`-th step (and the last).
pub fn rows_of(steps: u64, log_every: usize) -> usize {
    (steps / log_every.max(1) as u64 + 2).min(1 << 26) as usize
}

/// Streams rows into a [`ColumnLog`] and an optional `log.csv`: every `log_every`-th row seen,
/// starting with the first, and the last one at [`Sinks::finish`] (as the CLI's
/// `--log-every`).
struct Sinks<'a> {
    log: &'a mut ColumnLog,
    csv: Option<&'a mut CsvSink<std::io::BufWriter<File>>>,
    log_every: u64,
    seen: u64,
    last: Option<LogRow>,
    last_forwarded: bool,
}

impl Sinks<'_> {
    fn forward(&mut self, row: &LogRow) -> std::io::Result<()> {
        self.log.push(row);
        match self.csv.as_mut() {
            Some(c) => c.record(row),
            None => Ok(()),
        }
    }

    /// Forwards the last row if it was not.
    fn finish(&mut self) -> std::io::Result<()> {
        if let (Some(last), false) = (self.last, self.last_forwarded) {
            self.last_forwarded = true;
            self.forward(&last)?;
        }
        Ok(())
    }
}

impl LogSink for Sinks<'_> {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        let forward = self.seen.is_multiple_of(self.log_every);
        self.seen += 1;
        self.last = Some(*row);
        self.last_forwarded = forward;
        if forward {
            self.forward(row)?;
        }
        Ok(())
    }

    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        match self.csv.as_mut() {
            Some(c) => c.event(t_s, text),
            None => Ok(()),
        }
    }
}

/// `summary.json` of the CLI for a run ([`supertwist_sim::summary::run_summary`]; the CLI adds
/// `plant_vs_nominal` and `total_wall_s`).
pub fn summary(result: &RunResult, loaded: &Loaded, log_every: usize, log_rows: u64) -> Value {
    supertwist_sim::summary::run_summary(
        result,
        &loaded.scenario,
        &loaded.origin,
        log_every,
        log_rows,
    )
    .unwrap_or(Value::Null)
}

/// Writes `bytes` to `dir/name` through a temporary file renamed into place.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = dir.join(format!(".{name}.tmp"));
    let mut f = File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    std::fs::rename(&tmp, dir.join(name))
}

fn io_error(path: &Path, e: std::io::Error) -> PyErr {
    PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
}

/// `_core.run(scenario, out=None, log_every=1)`: flies the scenario with its sensors (as
/// `supertwist run`), the GIL released. Returns (summary JSON text, log bytes, rows, column names).
#[pyfunction]
#[pyo3(signature = (scenario=None, *, out=None, log_every=1))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    log_every: i64,
) -> PyResult<(String, Bound<'py, PyBytes>, usize, Vec<String>)> {
    if log_every < 1 {
        return Err(PyValueError::new_err(format!(
            "log_every must be at least 1 (every plant step), got {log_every}"
        )));
    }
    let log_every = log_every as usize;
    let loaded = load(py, scenario)?;
    let s = &loaded.scenario;
    let layout = s.csv_layout();
    let mut log = ColumnLog::with_capacity(rows_of(s.steps(), log_every), layout);
    let mut csv = match &out {
        None => None,
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
            let tmp = dir.join(".log.csv.tmp");
            let f = File::create(&tmp).map_err(|e| io_error(&tmp, e))?;
            let sink = CsvSink::with_layout(std::io::BufWriter::with_capacity(1 << 16, f), layout)
                .map_err(|e| io_error(&tmp, e))?;
            Some(sink)
        }
    };
    let (result, finished) = py.detach(|| {
        let mut sinks = Sinks {
            log: &mut log,
            csv: csv.as_mut(),
            log_every: log_every as u64,
            seen: 0,
            last: None,
            last_forwarded: false,
        };
        // The scenario's [sensors] (perfect by default), seeded from [sim] seed, as the CLI.
        let result = supertwist_sim::run_with_sensors(
            s,
            &mut SensorSuite::for_scenario(s),
            &mut sinks,
            RunOptions {
                log_every: 1,
                ..RunOptions::default()
            },
        );
        let finished = sinks.finish();
        (result, finished)
    });
    if let (Some(dir), Err(e)) = (&out, finished) {
        return Err(io_error(&dir.join("log.csv"), e));
    }
    let rows = log.rows();
    let summary = summary(&result, &loaded, log_every, rows as u64);
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default();
    if let (Some(dir), Some(csv)) = (&out, csv) {
        let tmp = dir.join(".log.csv.tmp");
        let w = csv.finish().map_err(|e| io_error(&tmp, e))?;
        let f = w.into_inner().map_err(|e| io_error(&tmp, e.into_error()))?;
        f.sync_all().map_err(|e| io_error(&tmp, e))?;
        std::fs::rename(&tmp, dir.join("log.csv")).map_err(|e| io_error(&tmp, e))?;
        write_atomic(dir, "scenario.toml", s.to_toml_string().as_bytes())
            .map_err(|e| io_error(&dir.join("scenario.toml"), e))?;
        write_atomic(dir, "summary.json", text.as_bytes())
            .map_err(|e| io_error(&dir.join("summary.json"), e))?;
    }
    Ok((text, log.to_bytes(py)?, rows, log.names()))
}
