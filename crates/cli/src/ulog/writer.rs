//! The ULog file layer: header, definitions (flag bits, info, formats, parameters), subscriptions,
//! then data messages, logged strings and in-flight parameter changes, in one pass.
//!
//! Every format, subscription and payload size is fixed when [`UlogWriter::with_info`] returns;
//! a data message is assembled in one reused buffer ([`UlogWriter::data`] … [`Data::end`]), so
//! nothing is allocated per sample.

use std::io::{self, Write};

use super::format::Format;
use super::topics::{payload_sizes, TopicId, NESTED, TOPICS};
use super::{micros, LogLevel, UlogInfo, MAGIC, MAX_LOG_STRING, SYNC_MAGIC, VERSION};

/// A parameter of the definitions section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    /// ULog `int32_t` (PX4's INT32 parameters, e.g. `MAV_TYPE`).
    Int(i32),
    /// ULog `float`.
    Float(f32),
}

/// Streams a ULog file (format version 1) of the topics of [`TOPICS`].
pub struct UlogWriter<W: Write> {
    w: W,
    buf: Vec<u8>,
    sizes: [usize; TOPICS.len()],
    bytes: u64,
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Checks a parameter or info name: non-empty printable ASCII without spaces, ':' or ';', at
/// most 64 bytes.
fn check_name(name: &str) -> io::Result<()> {
    if name.is_empty()
        || name.len() > 64
        || !name
            .bytes()
            .all(|b| b.is_ascii_graphic() && b != b';' && b != b':')
    {
        return Err(invalid(format!(
            "ULog name `{name}`: expected 1..64 printable ASCII characters without spaces, ':' or ';'"
        )));
    }
    Ok(())
}

/// One data message being assembled (see [`UlogWriter::data`]).
pub struct Data<'a, W: Write> {
    writer: &'a mut UlogWriter<W>,
    topic: TopicId,
}

impl<W: Write> Data<'_, W> {
    /// Appends an `f32` (f64 values are narrowed, as PX4's `float` fields are).
    pub fn f32(self, v: f64) -> Self {
        self.writer.buf.extend_from_slice(&(v as f32).to_le_bytes());
        self
    }
    /// Appends several `f32`s.
    pub fn f32s(self, vs: &[f64]) -> Self {
        for v in vs {
            self.writer
                .buf
                .extend_from_slice(&(*v as f32).to_le_bytes());
        }
        self
    }
    /// Appends an `f64`.
    pub fn f64(self, v: f64) -> Self {
        self.writer.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends a `u64`.
    pub fn u64(self, v: u64) -> Self {
        self.writer.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends a `u32`.
    pub fn u32(self, v: u32) -> Self {
        self.writer.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends an `i32`.
    pub fn i32(self, v: i32) -> Self {
        self.writer.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends a `u16`.
    pub fn u16(self, v: u16) -> Self {
        self.writer.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends bytes (`uint8_t`, `bool` as 0/1).
    pub fn bytes(self, v: &[u8]) -> Self {
        self.writer.buf.extend_from_slice(v);
        self
    }
    /// Writes the message. The payload must have the topic's size (checked in debug builds).
    pub fn end(self) -> io::Result<()> {
        debug_assert_eq!(
            self.writer.buf.len() - 5,
            self.writer.sizes[self.topic as usize],
            "payload size of {}",
            TOPICS[self.topic as usize].format.name
        );
        self.writer.end()
    }
}

impl<W: Write> UlogWriter<W> {
    /// Starts a log: header (timestamp 0, the start of simulated time), flag bits, the info
    /// messages of `info`, the formats of every topic, the parameters `params`, then one
    /// subscription per topic (msg_id = [`TopicId`], multi_id 0).
    pub fn with_info(w: W, params: &[(&str, ParamValue)], info: &UlogInfo) -> io::Result<Self> {
        Self::with_subscriptions(w, params, info, &[true; TOPICS.len()])
    }

    /// As [`Self::with_info`], subscribing only to the topics `subscribed[id]` marks (a topic
    /// the run has no data for gets its format but no subscription, so readers do not list it).
    pub fn with_subscriptions(
        w: W,
        params: &[(&str, ParamValue)],
        info: &UlogInfo,
        subscribed: &[bool; TOPICS.len()],
    ) -> io::Result<Self> {
        let mut s = Self {
            w,
            buf: Vec::with_capacity(2 * MAX_LOG_STRING + 64),
            sizes: payload_sizes(),
            bytes: 0,
        };
        let mut header = [0u8; 16];
        header[..7].copy_from_slice(&MAGIC);
        header[7] = VERSION;
        s.w.write_all(&header)?;
        s.bytes += 16;
        // Flag bits: no compat/incompat flag set, no appended data.
        s.begin(b'B');
        s.buf.extend_from_slice(&[0u8; 40]);
        s.end()?;
        for (key, value) in [
            ("sys_name", info.sys_name),
            ("ver_hw", info.ver_hw),
            ("ver_sw", info.ver_sw),
        ] {
            s.write_info(key, value)?;
        }
        // PX4 v1.14's data format version: integer GPS coordinates (`lat`, `lon` in 1e-7 deg).
        s.begin(b'I');
        let key = b"uint32_t ver_data_format";
        s.buf.push(key.len() as u8);
        s.buf.extend_from_slice(key);
        s.buf.extend_from_slice(&1u32.to_le_bytes());
        s.end()?;
        for f in NESTED.iter().chain(TOPICS.iter().map(|t| &t.format)) {
            s.write_format(f)?;
        }
        for (name, value) in params {
            s.write_param_msg(name, *value)?;
        }
        for (id, t) in TOPICS.iter().enumerate() {
            if !subscribed[id] {
                continue;
            }
            s.begin(b'A');
            s.buf.push(0);
            s.buf.extend_from_slice(&(id as u16).to_le_bytes());
            s.buf.extend_from_slice(t.format.name.as_bytes());
            s.end()?;
        }
        Ok(s)
    }

    fn write_format(&mut self, f: &Format) -> io::Result<()> {
        let spec = f.spec();
        self.begin(b'F');
        self.buf.extend_from_slice(spec.as_bytes());
        self.end()
    }

    fn write_info(&mut self, key: &str, value: &str) -> io::Result<()> {
        check_name(key)?;
        let k = format!("char[{}] {key}", value.len());
        if k.len() > 255 || value.len() > u16::MAX as usize - 300 {
            return Err(invalid(format!("ULog info `{key}` is too long")));
        }
        self.begin(b'I');
        self.buf.push(k.len() as u8);
        self.buf.extend_from_slice(k.as_bytes());
        self.buf.extend_from_slice(value.as_bytes());
        self.end()
    }

    fn write_param_msg(&mut self, name: &str, value: ParamValue) -> io::Result<()> {
        check_name(name)?;
        let (ty, bytes) = match value {
            ParamValue::Int(v) => ("int32_t", v.to_le_bytes()),
            ParamValue::Float(v) => ("float", v.to_le_bytes()),
        };
        self.begin(b'P');
        let key_len = ty.len() + 1 + name.len();
        self.buf.push(key_len as u8);
        self.buf.extend_from_slice(ty.as_bytes());
        self.buf.push(b' ');
        self.buf.extend_from_slice(name.as_bytes());
        self.buf.extend_from_slice(&bytes);
        self.end()
    }

    fn begin(&mut self, ty: u8) {
        self.buf.clear();
        self.buf.extend_from_slice(&[0, 0, ty]);
    }

    fn end(&mut self) -> io::Result<()> {
        let size = (self.buf.len() - 3) as u16;
        self.buf[..2].copy_from_slice(&size.to_le_bytes());
        self.w.write_all(&self.buf)?;
        self.bytes += self.buf.len() as u64;
        Ok(())
    }

    /// Starts the data message of `topic` at `t_s` (s, written as its µs `timestamp`, the first
    /// field of every topic). Append the other fields in format order, then [`Data::end`].
    pub fn data(&mut self, topic: TopicId, t_s: f64) -> Data<'_, W> {
        self.begin(b'D');
        self.buf.extend_from_slice(&topic.to_le_bytes());
        self.buf.extend_from_slice(&micros(t_s).to_le_bytes());
        Data {
            writer: self,
            topic,
        }
    }

    /// Bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// A logged string ('L'): mode changes, refusals, failsafes. Cut to [`MAX_LOG_STRING`]
    /// bytes at a character boundary.
    pub fn write_log(&mut self, t_s: f64, level: LogLevel, text: &str) -> io::Result<()> {
        let mut end = text.len().min(MAX_LOG_STRING);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        self.begin(b'L');
        self.buf.push(b'0' + level as u8);
        self.buf.extend_from_slice(&micros(t_s).to_le_bytes());
        self.buf.extend_from_slice(&text.as_bytes()[..end]);
        self.end()
    }

    /// A parameter change in flight ('P' in the data section; readers date it by the last data
    /// message before it).
    pub fn write_param_change(&mut self, name: &str, value: f32) -> io::Result<()> {
        self.write_param_msg(name, ParamValue::Float(value))
    }

    /// A sync message ('S'), which lets readers resynchronise after corruption.
    pub fn write_sync(&mut self) -> io::Result<()> {
        self.begin(b'S');
        self.buf.extend_from_slice(&SYNC_MAGIC);
        self.end()
    }

    /// Flushes the underlying writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.w.flush()
    }

    /// Flushes and returns the underlying writer.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.w.flush()?;
        Ok(self.w)
    }

    /// Capacity of the message buffer (tests: it does not grow per sample).
    #[cfg(test)]
    pub(super) fn buf_capacity(&self) -> usize {
        self.buf.capacity()
    }
}
