//! A log sink whose writing runs on its own thread: [`ThreadedSink`] gathers rows into chunks
//! and hands each full chunk to a writer thread that feeds the real sink (the CSV or ULog
//! writer), so that formatting and writing a large log run beside the simulation instead of
//! inside its steps.
//!
//! Chunks are allocated once, when the sink is made, and go back and forth between the two
//! threads: nothing is allocated per row. Events go through the same channel, after the rows
//! recorded before them, so the writer sees rows and events in the engine's order. The channel
//! is bounded, so a slow writer holds the simulation back rather than letting memory grow.
//!
//! If the writer fails, its thread stops; the next [`LogSink::record`] or [`LogSink::event`]
//! then fails (the engine stops the run with `io_error`), and the writer's own error comes out
//! of [`Writer::join`].

use std::io;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::{Scope, ScopedJoinHandle};

use anyhow::{anyhow, Result};
use supertwist_sim::{LogRow, LogSink};

/// Rows per chunk handed to the writer thread: 128 (144 KB of 1,152-byte rows). Every chunk's
/// pages are first touched by the simulation's thread, so the pool is kept small: at 1,024 rows
/// the pool's 8 MB cost the simulation 2,000 page faults per log.
pub const CHUNK_ROWS: usize = 128;

/// Full chunks that may wait for the writer before the simulation waits.
pub const QUEUED_CHUNKS: usize = 4;

/// What goes to the writer thread.
enum Message {
    /// Rows in order (the chunk goes back to the pool once written).
    Rows(Vec<LogRow>),
    /// An event (time s, text), after every row sent before it.
    Event(f64, String),
}

/// The simulation's side: a [`LogSink`] that sends rows to a writer thread.
pub struct ThreadedSink {
    chunk: Vec<LogRow>,
    to_writer: SyncSender<Message>,
    pool: Receiver<Vec<LogRow>>,
}

/// The writer thread, to [`Writer::join`] once its [`ThreadedSink`] is finished; `T` is what
/// its finish step returns.
pub struct Writer<'scope, T = ()> {
    handle: ScopedJoinHandle<'scope, Result<T>>,
}

/// Starts a writer thread named `name` in `scope` that records into `sink`, then, once the
/// [`ThreadedSink`] returned with it is finished, calls `finish(sink)` there (to flush and
/// commit the file), whose value [`Writer::join`] returns. Errors if the system cannot start a
/// thread.
pub fn spawn<'scope, 'env, S, T>(
    scope: &'scope Scope<'scope, 'env>,
    name: &str,
    mut sink: S,
    finish: impl FnOnce(S) -> Result<T> + Send + 'scope,
) -> Result<(ThreadedSink, Writer<'scope, T>)>
where
    S: LogSink + Send + 'scope,
    T: Send + 'scope,
{
    // Every chunk in use: one filling, QUEUED_CHUNKS queued, one being written, one spare.
    let chunks = QUEUED_CHUNKS + 3;
    let (to_writer, from_sim) = sync_channel::<Message>(QUEUED_CHUNKS);
    let (to_pool, pool) = sync_channel::<Vec<LogRow>>(chunks);
    for _ in 1..chunks {
        // The pool holds every chunk; try_send cannot fail on a channel of that capacity.
        let _ = to_pool.try_send(Vec::with_capacity(CHUNK_ROWS));
    }
    let work = move || -> Result<T> {
        for message in from_sim {
            match message {
                Message::Rows(mut rows) => {
                    sink.record_all(&rows)?;
                    rows.clear();
                    // The pool has room for every chunk; if the simulation is gone, drop it.
                    let _ = to_pool.try_send(rows);
                }
                Message::Event(t_s, text) => sink.event(t_s, &text)?,
            }
        }
        finish(sink)
    };
    let handle = std::thread::Builder::new()
        .name(name.to_string())
        .spawn_scoped(scope, work)
        .map_err(|e| anyhow!("cannot start the {name} writer thread: {e}"))?;
    let sink = ThreadedSink {
        chunk: Vec::with_capacity(CHUNK_ROWS),
        to_writer,
        pool,
    };
    Ok((sink, Writer { handle }))
}

/// Runs `take` on `rows` in order, up to its first error: that error (or `Ok`), and the last
/// row taken (the failing one on an error). For a sink's [`LogSink::record_all`] that keeps a
/// copy of the latest row: it copies that one row per batch instead of every row.
pub fn take_each(
    rows: &[LogRow],
    mut take: impl FnMut(&LogRow) -> io::Result<()>,
) -> (io::Result<()>, Option<&LogRow>) {
    for row in rows {
        if let Err(e) = take(row) {
            return (Err(e), Some(row));
        }
    }
    (Ok(()), rows.last())
}

fn writer_stopped() -> io::Error {
    io::Error::other("the log writer stopped (its error is reported when the run ends)")
}

impl ThreadedSink {
    /// Sends the rows gathered so far, if any, and takes an empty chunk from the pool.
    fn send_chunk(&mut self) -> io::Result<()> {
        if self.chunk.is_empty() {
            return Ok(());
        }
        let next = self.pool.recv().map_err(|_| writer_stopped())?;
        let full = std::mem::replace(&mut self.chunk, next);
        self.to_writer
            .send(Message::Rows(full))
            .map_err(|_| writer_stopped())
    }

    /// Sends what is left and closes the channel: the writer thread writes it, then finishes.
    pub fn finish(mut self) -> io::Result<()> {
        self.send_chunk()
    }
}

impl LogSink for ThreadedSink {
    fn record(&mut self, row: &LogRow) -> io::Result<()> {
        self.chunk.push(*row);
        if self.chunk.len() >= CHUNK_ROWS {
            self.send_chunk()?;
        }
        Ok(())
    }

    fn event(&mut self, t_s: f64, text: &str) -> io::Result<()> {
        self.send_chunk()?;
        self.to_writer
            .send(Message::Event(t_s, text.to_string()))
            .map_err(|_| writer_stopped())
    }
}

impl<T> Writer<'_, T> {
    /// Waits for the writer thread: the value of its finish step, or its error, if writing or
    /// finishing failed.
    pub fn join(self) -> Result<T> {
        self.handle
            .join()
            .map_err(|_| anyhow!("the log writer thread panicked"))?
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use supertwist_sim::MemorySink;

    /// Records rows and events in the order it sees them.
    struct Seen(Vec<String>);

    impl LogSink for Seen {
        fn record(&mut self, row: &LogRow) -> io::Result<()> {
            self.0.push(format!("row {}", row.t));
            Ok(())
        }
        fn event(&mut self, t_s: f64, text: &str) -> io::Result<()> {
            self.0.push(format!("event {t_s} {text}"));
            Ok(())
        }
    }

    fn row(t: f64) -> LogRow {
        LogRow { t, ..LogRow::ZERO }
    }

    #[test]
    fn rows_and_events_reach_the_writer_in_order() {
        let n = 3 * CHUNK_ROWS + 17;
        let mut got = Vec::new();
        std::thread::scope(|s| {
            let (mut sink, writer) = spawn(s, "test", Seen(Vec::new()), |seen| {
                got = seen.0;
                Ok(())
            })
            .unwrap();
            for i in 0..n {
                sink.record(&row(i as f64)).unwrap();
                if i == 5 || i == 2000 {
                    sink.event(i as f64, "switch").unwrap();
                }
            }
            sink.finish().unwrap();
            writer.join().unwrap();
        });
        let mut expected = Vec::new();
        for i in 0..n {
            expected.push(format!("row {i}"));
            if i == 5 || i == 2000 {
                expected.push(format!("event {i} switch"));
            }
        }
        assert_eq!(got, expected);
    }

    #[test]
    fn the_finish_step_gets_every_row() {
        let mut count = 0;
        std::thread::scope(|s| {
            let inner = MemorySink::with_capacity(10);
            let (mut sink, writer) = spawn(s, "test", inner, |m| {
                count = m.rows.len();
                Ok(())
            })
            .unwrap();
            for i in 0..5000 {
                sink.record(&row(i as f64)).unwrap();
            }
            sink.finish().unwrap();
            writer.join().unwrap();
        });
        assert_eq!(count, 5000);
    }

    /// Fails on the 100th row.
    struct Failing(usize);

    impl LogSink for Failing {
        fn record(&mut self, _row: &LogRow) -> io::Result<()> {
            self.0 += 1;
            if self.0 == 100 {
                return Err(io::Error::other("disk full"));
            }
            Ok(())
        }
    }

    #[test]
    fn a_failing_writer_stops_the_sender_and_reports_its_error() {
        std::thread::scope(|s| {
            let (mut sink, writer) = spawn(s, "test", Failing(0), |_| Ok(())).unwrap();
            let mut failed = false;
            for i in 0..100 * CHUNK_ROWS {
                if sink.record(&row(i as f64)).is_err() {
                    failed = true;
                    break;
                }
            }
            assert!(failed, "recording fails once the writer has stopped");
            drop(sink);
            let err = writer.join().unwrap_err();
            assert!(err.to_string().contains("disk full"), "{err}");
        });
    }
}
