//! The per-step log record and the sink it streams into.
//!
//! The engine fills one [`LogRow`] per logged step (on the stack, no allocation) and hands it to a
//! [`LogSink`]. The CSV columns are [`LogRow::CSV_HEADER`], in SI units, angles in rad.
//!
//! # Columns of `log.csv`
//!
//! | column | unit | meaning |
//! |---|---|---|
//! | `t` | s | simulation time of the row |
//! | `mode` | — | active flight mode: `manual`, `altitude`, `gps_fixed`, `autonomous` |
//! | `x, y, z` | m | true position, world ENU, about home |
//! | `vx, vy, vz` | m/s | true velocity, world ENU |
//! | `roll, pitch, yaw` | rad | true Euler angles φ, θ, ψ (Z-Y-X, eq. 1) |
//! | `roll_rate, pitch_rate, yaw_rate` | rad/s | true Euler-angle rates φ̇, θ̇, ψ̇ |
//! | `x_ref, y_ref, z_ref` | m | the controller's position reference (the current position in attitude-only modes) |
//! | `roll_ref, pitch_ref, yaw_ref` | rad | attitude references fed to the attitude STA |
//! | `u1` | N | commanded total thrust U1, before mixing (Figure 6) |
//! | `u2, u3, u4` | N m | commanded roll, pitch, yaw moments U2..U4, before mixing |
//! | `f1..f4` | N | actual rotor forces b ω_i², after the motor dynamics (Figure 7) |
//! | `w1..w4` | rad/s | actual rotor speeds ω_i |
//! | `wind_x, wind_y, wind_z` | m/s | wind velocity at the vehicle, world ENU, over the step that ended at `t` |
//! | `sigma_x .. sigma_yaw` | channel units | sliding variables σ of x, y, z (m/s), φ, θ, ψ (rad/s) |
//! | `saturated` | 0/1 | the mixer saturated a rotor command at this controller update |
//! | `armed` | 0/1 | the motors are armed (the controller disarms after a detected landing) |
//! | `on_ground` | 0/1 | the plant is in ground contact (landed) after this step |
//!
//! Row `t` pairs the true state at `t` with the controller output computed at the latest
//! controller update at or before `t` (at `t` itself when the controller runs every step).

use std::io::{self, Write};

use supertwist_control::FlightMode;

/// One logged instant. Arrays are (x, y, z) world ENU, (φ, θ, ψ) or rotor 1..4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRow {
    /// Simulation time, s.
    pub t: f64,
    /// Active flight mode.
    pub mode: FlightMode,
    /// True position, m (`x, y, z`).
    pub pos: [f64; 3],
    /// True velocity, m/s (`vx, vy, vz`).
    pub vel: [f64; 3],
    /// True Euler angles, rad (`roll, pitch, yaw`).
    pub euler: [f64; 3],
    /// True Euler-angle rates, rad/s (`roll_rate, pitch_rate, yaw_rate`).
    pub euler_rate: [f64; 3],
    /// Position reference, m (`x_ref, y_ref, z_ref`).
    pub pos_ref: [f64; 3],
    /// Attitude reference fed to the attitude STA, rad (`roll_ref, pitch_ref, yaw_ref`).
    pub euler_ref: [f64; 3],
    /// Commanded U1 (N), U2, U3, U4 (N m) before mixing (`u1..u4`, the paper's Figure 6).
    pub u: [f64; 4],
    /// Actual rotor forces after motor dynamics, N (`f1..f4`, Figure 7).
    pub f: [f64; 4],
    /// Actual rotor speeds, rad/s (`w1..w4`).
    pub w: [f64; 4],
    /// Wind velocity at the vehicle, m/s ENU (`wind_x, wind_y, wind_z`).
    pub wind: [f64; 3],
    /// Sliding variables σ of [x, y, z, φ, θ, ψ] (`sigma_x .. sigma_yaw`).
    pub sigma: [f64; 6],
    /// The mixer saturated this step (`saturated`, 0 or 1).
    pub saturated: bool,
    /// The motors are armed (`armed`, 0 or 1).
    pub armed: bool,
    /// The plant is in ground contact after this step (`on_ground`, 0 or 1).
    pub on_ground: bool,
}

impl LogRow {
    /// CSV header, in the column order of [`LogRow::write_csv`].
    pub const CSV_HEADER: &'static str = "t,mode,x,y,z,vx,vy,vz,roll,pitch,yaw,roll_rate,pitch_rate,yaw_rate,x_ref,y_ref,z_ref,roll_ref,pitch_ref,yaw_ref,u1,u2,u3,u4,f1,f2,f3,f4,w1,w2,w3,w4,wind_x,wind_y,wind_z,sigma_x,sigma_y,sigma_z,sigma_roll,sigma_pitch,sigma_yaw,saturated,armed,on_ground";
}

/// Where the engine streams log rows. Implementations must not allocate per row.
pub trait LogSink {
    /// Receives one row. An error stops the run (status `io_error`), keeping what was written.
    fn record(&mut self, row: &LogRow) -> std::io::Result<()>;

    /// Receives one of the run's records as it happens, before the row of its time: a mode
    /// switch (`mode <from> -> <to> (<reason>)`) or an event (the text of an
    /// [`EventRecord`](crate::EventRecord): a refused request, a reached item, ...). Every
    /// record kept by the run is passed, whatever the row decimation. An error stops the run
    /// as for [`LogSink::record`]. The default ignores it.
    fn event(&mut self, t_s: f64, text: &str) -> std::io::Result<()> {
        let _ = (t_s, text);
        Ok(())
    }
}

/// A sink that drops every row (benchmarks, campaigns).
pub struct NullSink;

impl LogSink for NullSink {
    fn record(&mut self, _row: &LogRow) -> std::io::Result<()> {
        Ok(())
    }
}

/// A sink that keeps every row in memory, pre-sized by the caller (figures, tests).
pub struct MemorySink {
    /// The rows recorded so far.
    pub rows: Vec<LogRow>,
}

impl MemorySink {
    /// A sink with room for `capacity` rows (no reallocation below it).
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            rows: Vec::with_capacity(capacity),
        }
    }
}

impl LogSink for MemorySink {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// Number of columns of [`LogRow::CSV_HEADER`].
pub const CSV_COLUMNS: usize = 44;

impl LogRow {
    /// A row of zeros at t = 0 in manual mode (the engine's scratch row before the first fill).
    pub const ZERO: LogRow = LogRow {
        t: 0.0,
        mode: FlightMode::Manual,
        pos: [0.0; 3],
        vel: [0.0; 3],
        euler: [0.0; 3],
        euler_rate: [0.0; 3],
        pos_ref: [0.0; 3],
        euler_ref: [0.0; 3],
        u: [0.0; 4],
        f: [0.0; 4],
        w: [0.0; 4],
        wind: [0.0; 3],
        sigma: [0.0; 6],
        saturated: false,
        armed: false,
        on_ground: false,
    };

    /// Euclidean distance between the true position and its reference, m.
    pub fn position_error(&self) -> f64 {
        let d = [
            self.pos[0] - self.pos_ref[0],
            self.pos[1] - self.pos_ref[1],
            self.pos[2] - self.pos_ref[2],
        ];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// Writes the row as one CSV line (with its newline), in the order of [`Self::CSV_HEADER`].
    ///
    /// Numbers are written as Rust's `Display` writes them (shortest round-trip digits, no
    /// exponent; see [`format_f64`]), so [`Self::parse_csv_line`] gives back the identical row.
    /// Nothing is allocated.
    pub fn write_csv<W: Write>(&self, w: &mut W) -> io::Result<()> {
        let mut buf = [0u8; F64_MAX_LEN];
        self.for_each_csv_field(|field| match field {
            Field::Num(v) => w.write_all(format_f64(v, &mut buf)),
            Field::Text(t) => w.write_all(t),
        })
    }

    /// Appends the row as one CSV line (with its newline) to `out`: the same bytes as
    /// [`Self::write_csv`]. Allocates only if `out` lacks room for the line (at most
    /// [`CSV_LINE_MAX_LEN`] bytes).
    pub fn append_csv(&self, out: &mut Vec<u8>) {
        let mut buf = [0u8; F64_MAX_LEN];
        let mut digits = zmij::Buffer::new();
        let _ = self.for_each_csv_field(|field| -> io::Result<()> {
            match field {
                Field::Num(v) => match plain_decimal(v, &mut digits) {
                    Some(text) => out.extend_from_slice(text),
                    None => out.extend_from_slice(format_f64(v, &mut buf)),
                },
                Field::Text(t) => out.extend_from_slice(t),
            }
            Ok(())
        });
    }

    /// The pieces of the CSV line in order: numbers, and the text between them (the mode name,
    /// commas, flags, the newline).
    fn for_each_csv_field<E>(
        &self,
        mut put: impl FnMut(Field<'_>) -> Result<(), E>,
    ) -> Result<(), E> {
        put(Field::Num(self.t))?;
        put(Field::Text(b","))?;
        put(Field::Text(self.mode.name().as_bytes()))?;
        for &v in self
            .pos
            .iter()
            .chain(&self.vel)
            .chain(&self.euler)
            .chain(&self.euler_rate)
            .chain(&self.pos_ref)
            .chain(&self.euler_ref)
            .chain(&self.u)
            .chain(&self.f)
            .chain(&self.w)
            .chain(&self.wind)
            .chain(&self.sigma)
        {
            put(Field::Text(b","))?;
            put(Field::Num(v))?;
        }
        let flag = |b: bool| if b { b",1" } else { b",0" };
        put(Field::Text(flag(self.saturated)))?;
        put(Field::Text(flag(self.armed)))?;
        put(Field::Text(flag(self.on_ground)))?;
        put(Field::Text(b"\n"))
    }

    /// Parses one data line of `log.csv` (as written by [`Self::write_csv`], without or with its
    /// line ending). The error names the column and the text that did not parse.
    pub fn parse_csv_line(line: &str) -> Result<LogRow, String> {
        let line = line.trim_end_matches(['\n', '\r']);
        let names: Vec<&str> = Self::CSV_HEADER.split(',').collect();
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != CSV_COLUMNS {
            return Err(format!(
                "expected {CSV_COLUMNS} comma-separated columns, found {}",
                fields.len()
            ));
        }
        let num = |i: usize| -> Result<f64, String> {
            fields[i]
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("column `{}`: `{}` is not a number", names[i], fields[i]))
        };
        let mode = FlightMode::from_name(fields[1].trim()).ok_or_else(|| {
            format!(
                "column `mode`: `{}` is not one of manual, altitude, gps_fixed, autonomous",
                fields[1]
            )
        })?;
        let mut row = LogRow {
            t: num(0)?,
            mode,
            ..LogRow::ZERO
        };
        let mut i = 2;
        for arr in [
            &mut row.pos,
            &mut row.vel,
            &mut row.euler,
            &mut row.euler_rate,
            &mut row.pos_ref,
            &mut row.euler_ref,
        ] {
            for v in arr.iter_mut() {
                *v = num(i)?;
                i += 1;
            }
        }
        for arr in [&mut row.u, &mut row.f, &mut row.w] {
            for v in arr.iter_mut() {
                *v = num(i)?;
                i += 1;
            }
        }
        for v in row.wind.iter_mut() {
            *v = num(i)?;
            i += 1;
        }
        for v in row.sigma.iter_mut() {
            *v = num(i)?;
            i += 1;
        }
        let flag = |i: usize| -> Result<bool, String> {
            match fields[i].trim() {
                "0" => Ok(false),
                "1" => Ok(true),
                other => Err(format!("column `{}`: `{other}` is not 0 or 1", names[i])),
            }
        };
        row.saturated = flag(i)?;
        row.armed = flag(i + 1)?;
        row.on_ground = flag(i + 2)?;
        Ok(row)
    }
}

/// A piece of a CSV line.
enum Field<'a> {
    Num(f64),
    Text(&'a [u8]),
}

/// Longest text of an f64 written by [`format_f64`]: the smallest subnormal, `-0.` then 323
/// zeros and a digit, is 327 bytes.
pub const F64_MAX_LEN: usize = 340;

/// Longest CSV line of a [`LogRow`]: every number at its longest, plus the mode and flags.
pub const CSV_LINE_MAX_LEN: usize = CSV_COLUMNS * (F64_MAX_LEN + 1) + 16;

/// The text of `v` as [`format_f64`] writes it, when `zmij` already writes it in plain decimal
/// notation (the common case: 1e-5 ≤ |v| < 1e16), straight from `digits`; `None` otherwise.
fn plain_decimal(v: f64, digits: &mut zmij::Buffer) -> Option<&[u8]> {
    if !v.is_finite() || v == 0.0 {
        return None;
    }
    let text = digits.format_finite(v).as_bytes();
    // An exponent (`e-7`, `e300`) is within the last six bytes.
    if text.iter().rev().take(6).any(|&c| c == b'e') {
        return None;
    }
    // As Display, but for the `.0` of a whole number.
    Some(text.strip_suffix(b".0").unwrap_or(text))
}

/// Writes `v` into `buf` as `format!("{v}")` does (Rust's `Display`: the shortest digits that
/// parse back to `v`, in plain decimal notation, `NaN`, `inf`, `-inf`, `-0`) and returns the
/// text. The digits come from `zmij` (shortest round-trip, like `ryu`), several times faster
/// than the generic formatting path; only their placement is done here. The text always parses
/// back to exactly `v`. It is byte-identical to `Display` except when two shortest candidates
/// are equally near `v` (a tie): `zmij` then takes the even last digit, `Display` the upper one.
pub fn format_f64(v: f64, buf: &mut [u8; F64_MAX_LEN]) -> &[u8] {
    if !v.is_finite() || v == 0.0 {
        let text: &[u8] = if v.is_nan() {
            b"NaN"
        } else if v == f64::INFINITY {
            b"inf"
        } else if v == f64::NEG_INFINITY {
            b"-inf"
        } else if v.is_sign_negative() {
            b"-0"
        } else {
            b"0"
        };
        buf[..text.len()].copy_from_slice(text);
        return &buf[..text.len()];
    }
    let mut digits_buf = zmij::Buffer::new();
    if let Some(text) = plain_decimal(v, &mut digits_buf) {
        buf[..text.len()].copy_from_slice(text);
        return &buf[..text.len()];
    }
    let text = digits_buf.format_finite(v).as_bytes();
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    // `d.ddde±x`: collect the digits and where the decimal point falls among them.
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(i) => {
            let e = std::str::from_utf8(&text[i + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0);
            (&text[..i], e)
        }
        None => (text, 0),
    };
    let mut digits = [0u8; 40];
    let mut n = 0;
    let mut point = None;
    for &c in mantissa {
        if c == b'.' {
            point = Some(n);
        } else if n < digits.len() {
            digits[n] = c;
            n += 1;
        }
    }
    let mut point = point.unwrap_or(n) as i32 + exponent;
    let mut start = 0;
    while start + 1 < n && digits[start] == b'0' {
        start += 1;
        point -= 1;
    }
    let mut end = n;
    while end > start + 1 && digits[end - 1] == b'0' {
        end -= 1;
    }
    let digits = &digits[start..end];
    let mut len = 0;
    let mut put = |bytes: &[u8]| {
        buf[len..len + bytes.len()].copy_from_slice(bytes);
        len += bytes.len();
    };
    if negative {
        put(b"-");
    }
    if point <= 0 {
        put(b"0.");
        for _ in 0..-point {
            put(b"0");
        }
        put(digits);
    } else if point as usize >= digits.len() {
        put(digits);
        for _ in 0..point as usize - digits.len() {
            put(b"0");
        }
    } else {
        let (int, frac) = digits.split_at(point as usize);
        put(int);
        put(b".");
        put(frac);
    }
    &buf[..len]
}

/// A sink that writes `log.csv`: [`LogRow::CSV_HEADER`], then one line per row.
///
/// Rows are formatted ([`LogRow::append_csv`]) into one large buffer, pre-sized, that goes to
/// the writer whenever it is nearly full; nothing is allocated per row.
pub struct CsvSink<W: Write> {
    out: W,
    buf: Vec<u8>,
}

impl<W: Write> CsvSink<W> {
    /// Size of the buffer, bytes: 1 MiB, so that a large log is written in few system calls.
    pub const BUFFER_BYTES: usize = 1 << 20;

    /// Wraps `w` and writes the header line.
    pub fn new(w: W) -> io::Result<Self> {
        let mut buf = Vec::with_capacity(Self::BUFFER_BYTES);
        buf.extend_from_slice(LogRow::CSV_HEADER.as_bytes());
        buf.push(b'\n');
        Ok(Self { out: w, buf })
    }

    /// Writes what is buffered, flushes, and gives back the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: Write> LogSink for CsvSink<W> {
    fn record(&mut self, row: &LogRow) -> io::Result<()> {
        if self.buf.len() + CSV_LINE_MAX_LEN > self.buf.capacity() {
            self.out.write_all(&self.buf)?;
            self.buf.clear();
        }
        row.append_csv(&mut self.buf);
        Ok(())
    }
}

/// The log's columns as numbers, for columnar copies (the Python package's `Flight.log`).
impl LogRow {
    /// Calls `put` once per column of [`Self::CSV_HEADER`], in its order, with the column's
    /// value as a number: the mode as its [`FlightMode`] number (0 manual .. 3 autonomous), a
    /// flag as 0 or 1, NaN for a text it does not know. It walks the same fields as
    /// [`Self::write_csv`], so it follows the columns whatever they are. Nothing is allocated.
    pub fn for_each_value(&self, mut put: impl FnMut(f64)) {
        let _ = self.for_each_csv_field(|field| -> Result<(), ()> {
            match field {
                Field::Num(v) => put(v),
                Field::Text(t) => {
                    // Separators and the newline, possibly with a flag after the comma.
                    let rest = t.strip_prefix(b",").unwrap_or(t);
                    match rest {
                        b"" | b"\n" => {}
                        b"0" => put(0.0),
                        b"1" => put(1.0),
                        name => put(std::str::from_utf8(name)
                            .ok()
                            .and_then(FlightMode::from_name)
                            .map_or(f64::NAN, |m| f64::from(m as u8))),
                    }
                }
            }
            Ok(())
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Text as `Display` writes it.
    fn display(v: f64) -> String {
        format!("{v}")
    }

    fn fast(v: f64) -> String {
        let mut buf = [0u8; F64_MAX_LEN];
        String::from_utf8(format_f64(v, &mut buf).to_vec()).unwrap()
    }

    #[test]
    fn fast_float_text_parses_back_exactly_and_is_display_but_for_ties() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            1e-7,
            123456.789,
            1e15,
            1e16,
            1e21,
            1e22,
            1e23,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.001,
            0.000123,
            12.5,
            9.81,
            574.0,
        ];
        for v in special {
            assert_eq!(fast(v), display(v), "{v:e}");
        }
        // Random bit patterns (every exponent) and values of the sizes a log holds: the text
        // parses back to the same bits, and differs from `Display` at most in the last digit of
        // a tie.
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        let mut ties = 0;
        for i in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = if i % 2 == 0 {
                f64::from_bits(x)
            } else {
                (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
            };
            let (f, d) = (fast(v), display(v));
            if v.is_nan() {
                assert_eq!(f, "NaN");
                continue;
            }
            assert_eq!(f.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{f}");
            if f != d {
                ties += 1;
                assert_eq!(f.len(), d.len(), "{f} vs {d}");
                assert_eq!(f[..f.len() - 1], d[..d.len() - 1], "{f} vs {d}");
            }
        }
        assert!(ties < 2_000, "{ties} ties in 200,000");
    }

    #[test]
    fn the_csv_sink_writes_the_same_bytes_as_write_csv() {
        let mut rows = Vec::new();
        let mut expected = format!("{}\n", LogRow::CSV_HEADER).into_bytes();
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            let mut r = LogRow::ZERO;
            r.t = t;
            r.pos = [t.sin(), -t.cos() * 1e-9, 1e20 * t];
            r.f = [f64::NAN, f64::INFINITY, -0.0, 3.1 + t];
            r.sigma[5] = 5e-324;
            r.armed = k % 3 == 0;
            r.write_csv(&mut expected).unwrap();
            rows.push(r);
        }
        let mut sink = CsvSink::new(Vec::new()).unwrap();
        for r in &rows {
            sink.record(r).unwrap();
        }
        assert_eq!(sink.finish().unwrap(), expected);
        // And each line parses back to its row (NaN aside, compared by bits).
        let text = String::from_utf8(expected).unwrap();
        for (line, r) in text.lines().skip(1).zip(&rows) {
            let back = LogRow::parse_csv_line(line).unwrap();
            assert_eq!(back.t.to_bits(), r.t.to_bits());
            assert_eq!(back.pos.map(f64::to_bits), r.pos.map(f64::to_bits));
            assert_eq!(back.f[1..], r.f[1..]);
            assert!(back.f[0].is_nan());
            assert_eq!(back.sigma[5], 5e-324);
        }
    }

    #[test]
    fn every_column_has_one_value_and_the_mode_its_number() {
        let row = LogRow {
            t: 2.5,
            mode: FlightMode::GpsFixed,
            armed: true,
            ..LogRow::ZERO
        };
        let mut values = Vec::new();
        row.for_each_value(|v| values.push(v));
        assert_eq!(values.len(), CSV_COLUMNS);
        let names: Vec<&str> = LogRow::CSV_HEADER.split(',').collect();
        let at = |n: &str| values[names.iter().position(|c| *c == n).unwrap()];
        assert_eq!(at("t"), 2.5);
        assert_eq!(at("mode"), 2.0);
        assert_eq!(at("armed"), 1.0);
        assert_eq!(at("on_ground"), 0.0);
    }

    #[test]
    fn header_has_one_name_per_column() {
        assert_eq!(LogRow::CSV_HEADER.split(',').count(), CSV_COLUMNS);
    }

    #[test]
    fn a_line_with_a_bad_number_names_its_column() {
        let mut buf = Vec::new();
        LogRow::ZERO.write_csv(&mut buf).unwrap();
        let line = String::from_utf8(buf).unwrap().replacen(",0,", ",zz,", 1);
        let err = LogRow::parse_csv_line(&line).unwrap_err();
        assert!(err.contains("column `x`") && err.contains("zz"), "{err}");
    }
}
