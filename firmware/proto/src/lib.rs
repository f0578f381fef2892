//! # supertwist-pil-proto: the lock-step processor-in-the-loop protocol
//!
//! The simulator (`supertwist pil`, the host) and the firmware (the device: an STM32F405 under
//! QEMU, or its host twin `supertwist-host-f32`) exchange frames over one serial link. Every
//! exchange is a request from the host and one reply from the device: the device never speaks
//! first, except for one [`Msg::Hello`] after reset. No allocation; `no_std`.
//!
//! # Framing
//! A frame on the wire is `COBS(body) 0x00`: the body is byte-stuffed with Consistent Overhead
//! Byte Stuffing so that it holds no zero byte, and a single zero ends it. The body is
//!
//! | bytes | content |
//! |---|---|
//! | 1 | message type ([`Msg`]) |
//! | n | payload, fixed layout per type (below), little-endian, `f32` as IEEE 754 binary32 |
//! | 4 | CRC-32 (IEEE 802.3, reflected, init and xor-out 0xFFFF_FFFF) of type and payload, little-endian |
//!
//! A body is at most [`MAX_BODY`] bytes. A frame whose CRC, length or type is wrong is answered
//! by [`Msg::Ack`] with [`AckCode::BadFrame`] and otherwise ignored.
//!
//! # Session
//! 1. The device, after reset, sends [`Msg::Hello`] (protocol [`VERSION`]).
//! 2. The host sends [`Msg::Config`] (the controller configuration and initial mode), then one
//!    [`Msg::MissionItem`] per mission item, then [`Msg::Start`]; each is answered by
//!    [`Msg::Ack`]. At `Start` the device builds the controller, loads the mission and arms.
//! 3. Lock step: per controller update the host sends [`Msg::Step`] (estimate, sticks, mode
//!    request, dt) and waits for [`Msg::StepReply`] (rotor commands, mode, flags, the update's
//!    SysTick ticks) before it steps the plant.
//! 4. At the end the host sends [`Msg::StatsRequest`] and gets [`Msg::Stats`] (stack high-water,
//!    flash and RAM sizes, the tick calibration).
//!
//! Optionally, between 1 and 2, the host sends [`Msg::Transport`] to move the rest of the
//! session off the serial link, whose emulated receive register takes one byte per pass of
//! QEMU's main loop. The device answers with `Ack` Ok on the new transport,
//! or with `Ack` [`AckCode::BadValue`] on the serial link if it does not offer the one asked.
//!
//! # Payloads
//! - `Hello` (0x80): `version: u8`.
//! - `Config` (0x01): [`CONFIG_FLOATS`] × `f32` in the order of [`config_index`], then
//!   `initial_mode: u8` (0 manual, 1 altitude, 2 GPS fixed, 3 autonomous).
//! - `MissionItem` (0x02): [`MissionItemWire`].
//! - `Start` (0x03): empty.
//! - `Step` (0x04): [`StepIn`].
//! - `StatsRequest` (0x05): empty.
//! - `Transport` (0x06): `kind: u8`, one of [`transport`].
//! - `Ack` (0x81): `code: u8` ([`AckCode`]), `detail: u16` (e.g. the offending item's index).
//! - `StepReply` (0x82): [`StepOut`].
//! - `Stats` (0x83): [`Stats`].
#![no_std]
#![warn(missing_docs)]

/// Protocol version carried by [`Msg::Hello`]; bumped on any layout change.
pub const VERSION: u8 = 2;

/// Largest frame body (type, payload, CRC), bytes.
pub const MAX_BODY: usize = 256;

/// Largest encoded frame: COBS adds one byte per 254 and one at the start, plus the 0x00.
pub const MAX_FRAME: usize = MAX_BODY + MAX_BODY / 254 + 2;

/// The transports a [`Msg::Transport`] may ask for.
pub mod transport {
    /// ARM semihosting (`BKPT 0xAB`, QEMU's `-semihosting-config enable=on,target=native`):
    /// the device opens [`SEMIHOSTING_TO_DEVICE`] for reading (`SYS_OPEN` mode "rb"), then
    /// [`SEMIHOSTING_TO_HOST`] for writing (mode "wb"), both relative to the emulator's working
    /// directory, where the host has made them as named pipes; frames then move with `SYS_READ`
    /// and `SYS_WRITE`, many bytes per call. The host opens the two pipes in the same order.
    pub const SEMIHOSTING: u8 = 1;
    /// The pipe the host writes and the device reads.
    pub const SEMIHOSTING_TO_DEVICE: &str = "pil_to_device";
    /// The pipe the device writes and the host reads.
    pub const SEMIHOSTING_TO_HOST: &str = "pil_to_host";
}

/// Message types (the first body byte).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Msg {
    /// Host → device: controller configuration and initial mode.
    Config = 0x01,
    /// Host → device: one mission item.
    MissionItem = 0x02,
    /// Host → device: build the controller, load the mission, arm.
    Start = 0x03,
    /// Host → device: one controller update.
    Step = 0x04,
    /// Host → device: ask for [`Msg::Stats`].
    StatsRequest = 0x05,
    /// Host → device, before `Config`: move the session to another transport (see
    /// [`transport`]). Answered by `Ack` on the new transport, or on the old one if refused.
    Transport = 0x06,
    /// Device → host, once after reset.
    Hello = 0x80,
    /// Device → host: the answer to `Config`, `MissionItem`, `Start` and to bad frames.
    Ack = 0x81,
    /// Device → host: the answer to `Step`.
    StepReply = 0x82,
    /// Device → host: the answer to `StatsRequest`.
    Stats = 0x83,
}

impl Msg {
    /// The type for a body's first byte.
    pub fn from_u8(b: u8) -> Option<Msg> {
        Some(match b {
            0x01 => Msg::Config,
            0x02 => Msg::MissionItem,
            0x03 => Msg::Start,
            0x04 => Msg::Step,
            0x05 => Msg::StatsRequest,
            0x06 => Msg::Transport,
            0x80 => Msg::Hello,
            0x81 => Msg::Ack,
            0x82 => Msg::StepReply,
            0x83 => Msg::Stats,
            _ => return None,
        })
    }
}

/// The code of an [`Msg::Ack`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum AckCode {
    /// Accepted.
    Ok = 0,
    /// CRC, length or type wrong; the frame was ignored.
    BadFrame = 1,
    /// A message out of order (e.g. `Step` before `Start`).
    OutOfOrder = 2,
    /// The mission was rejected (too many items, or a non-finite or negative field); `detail` is
    /// the item index.
    BadMission = 3,
    /// A field out of its range (mode number, item kind); `detail` says which item, if any.
    BadValue = 4,
}

impl AckCode {
    /// The code for a byte.
    pub fn from_u8(b: u8) -> Option<AckCode> {
        Some(match b {
            0 => AckCode::Ok,
            1 => AckCode::BadFrame,
            2 => AckCode::OutOfOrder,
            3 => AckCode::BadMission,
            4 => AckCode::BadValue,
            _ => return None,
        })
    }

    /// A short description for error messages.
    pub fn text(self) -> &'static str {
        match self {
            AckCode::Ok => "ok",
            AckCode::BadFrame => "bad frame (CRC, length or type)",
            AckCode::OutOfOrder => "message out of order",
            AckCode::BadMission => "mission rejected by the controller",
            AckCode::BadValue => "field out of range",
        }
    }
}

/// Number of `f32` in a `Config` payload.
pub const CONFIG_FLOATS: usize = 60;

/// Where each configuration value sits in the `Config` payload (index into the `f32` list).
/// Field names are the control crate's `ControllerConfig` (`vehicle`, `gains`, `limits`).
pub mod config_index {
    /// `vehicle`: mass, arm_length, ixx, iyy, izz, rotor_inertia, thrust_coeff, torque_coeff,
    /// gravity, omega_min, omega_max, drag_accel_coeff[0..3] (14 values, from 0).
    pub const VEHICLE: usize = 0;
    /// `gains.lambda[0..6]`.
    pub const LAMBDA: usize = 14;
    /// `gains.alpha[0..6]`.
    pub const ALPHA: usize = 20;
    /// `gains.k[0..6]`.
    pub const K: usize = 26;
    /// `gains.epsilon[0..6]`.
    pub const EPSILON: usize = 32;
    /// `gains.integral_limit[0..6]`.
    pub const INTEGRAL_LIMIT: usize = 38;
    /// `limits`: tilt_max_rad, yaw_rate_max_rads, climb_rate_max_mps, descent_rate_max_mps,
    /// throttle_deadzone, cruise_speed_mps, accel_max_mps2, takeoff_speed_mps, land_speed_mps,
    /// acceptance_radius_m, min_tilt_cos (11 values).
    pub const LIMITS: usize = 44;
    /// `limits.rtl_return_alt_m`.
    pub const RTL_RETURN_ALT: usize = 55;
    /// `attitude_law`: 0 paper, 1 actuator aware, 2 predictive (the default; any other value
    /// reads as it).
    pub const ATTITUDE_LAW: usize = 56;
    /// `vehicle.motor_natural_freq`, `vehicle.motor_damping` (the nominal motor model of the
    /// predictive and actuator-aware laws; 2 values).
    pub const MOTOR: usize = 57;
    /// `limits.land_tilt_max_rad`.
    pub const LAND_TILT: usize = 59;
}

/// A mission item on the wire (payload of [`Msg::MissionItem`], 35 bytes):
/// `index u16, count u16, kind u8, yaw_kind u8, flags u8, target 3×f32, yaw f32, radius f32,
/// hold f32, speed f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionItemWire {
    /// Index of this item, from 0.
    pub index: u16,
    /// Number of items in the mission.
    pub count: u16,
    /// 0 take-off, 1 waypoint, 2 land, 3 return to launch.
    pub kind: u8,
    /// 0 hold, 1 face travel, 2 heading (`yaw_rad`).
    pub yaw_kind: u8,
    /// Target, m, local ENU about home.
    pub target: [f32; 3],
    /// Heading for `yaw_kind` 2, rad.
    pub yaw_rad: f32,
    /// Acceptance radius, m (`None`: the configured default; flag bit 0).
    pub acceptance_radius_m: Option<f32>,
    /// Hold time at the target, s.
    pub hold_s: f32,
    /// Cruise speed of the leg, m/s (`None`: the configured default; flag bit 1).
    pub speed_mps: Option<f32>,
}

/// The inputs of one controller update (payload of [`Msg::Step`], 70 bytes):
/// `position 3×f32, velocity 3×f32, euler 3×f32, euler_rate 3×f32, sticks (roll, pitch, yaw,
/// throttle) 4×f32, dt f32, flags u8, mode_request u8`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepIn {
    /// Position, m, ENU about home.
    pub position: [f32; 3],
    /// Velocity, m/s, ENU.
    pub velocity: [f32; 3],
    /// Euler angles φ, θ, ψ, rad.
    pub euler: [f32; 3],
    /// Euler-angle rates, rad/s.
    pub euler_rate: [f32; 3],
    /// Sticks roll, pitch, yaw (−1..1) and throttle (0..1).
    pub sticks: [f32; 4],
    /// Time since the previous update, s.
    pub dt: f32,
    /// A position fix is available (flag bit 0).
    pub position_valid: bool,
    /// An altitude estimate is available (flag bit 1).
    pub altitude_valid: bool,
    /// The RC link is alive (flag bit 2).
    pub sticks_valid: bool,
    /// Mode requested at this update: 0..3, or `None` (0xFF on the wire).
    pub mode_request: Option<u8>,
}

/// Flag bits of [`StepOut::flags`].
pub mod step_flags {
    /// Motors armed.
    pub const ARMED: u8 = 1 << 0;
    /// The mixer saturated a rotor.
    pub const SATURATED: u8 = 1 << 1;
    /// The mission has been completed.
    pub const MISSION_COMPLETE: u8 = 1 << 2;
    /// Event: the active mode changed at this update.
    pub const MODE_CHANGED: u8 = 1 << 3;
    /// Event: a mode request was refused at this update.
    pub const REFUSED: u8 = 1 << 4;
    /// Event: a mission item was reached at this update.
    pub const WAYPOINT_REACHED: u8 = 1 << 5;
    /// Event: landed and disarmed at this update.
    pub const DISARMED: u8 = 1 << 6;
}

/// The outputs of one controller update (payload of [`Msg::StepReply`], 24 bytes):
/// `rotor 4×f32, mode u8, flags u8, mission_index u16, ticks u32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOut {
    /// Rotor-speed commands ω_1..ω_4, rad/s.
    pub rotor_speed_cmd: [f32; 4],
    /// Active mode, 0..3.
    pub mode: u8,
    /// [`step_flags`].
    pub flags: u8,
    /// Index of the active mission item.
    pub mission_index: u16,
    /// SysTick ticks (processor clock) the controller update took, call and return included.
    pub ticks: u32,
}

/// What the device reports of itself at the end (payload of [`Msg::Stats`], 40 bytes, ten
/// `u32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Stats {
    /// Stack high-water mark over the lock-step flight (after construction), bytes, by painting.
    pub stack_used_bytes: u32,
    /// Stack high-water mark of building the controller in place, bytes, by painting.
    pub construct_stack_bytes: u32,
    /// Size of the stack region, bytes.
    pub stack_size_bytes: u32,
    /// Flash used: `.vector_table`, `.text`, `.rodata` and the `.data` image, bytes.
    pub flash_bytes: u32,
    /// RAM used by statics: `.data`, `.bss`, `.uninit`, bytes (the stack is the rest).
    pub ram_static_bytes: u32,
    /// Size of the controller value, bytes.
    pub controller_bytes: u32,
    /// SysTick ticks of the calibration block of [`Stats::calibration_instructions`]
    /// instructions.
    pub calibration_ticks: u32,
    /// Instructions in the calibration block.
    pub calibration_instructions: u32,
    /// SysTick ticks of an empty measurement (the two reads of the counter), subtracted from
    /// nothing: reported so that the host can subtract it.
    pub overhead_ticks: u32,
    /// Controller updates done.
    pub updates: u32,
}

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and xor-out 0xFFFF_FFFF), the
/// checksum of zlib and Ethernet.
pub fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c = CRC_TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// COBS-encodes `src` into `dst` and appends the 0x00 delimiter. Returns the length written, or
/// `None` if `dst` is too small.
pub fn cobs_encode(src: &[u8], dst: &mut [u8]) -> Option<usize> {
    let mut code_at = 0;
    let mut out = 1;
    let mut code = 1u8;
    for &b in src {
        if b == 0 {
            *dst.get_mut(code_at)? = code;
            code_at = out;
            out += 1;
            code = 1;
        } else {
            *dst.get_mut(out)? = b;
            out += 1;
            code += 1;
            if code == 0xFF {
                *dst.get_mut(code_at)? = code;
                code_at = out;
                out += 1;
                code = 1;
            }
        }
    }
    *dst.get_mut(code_at)? = code;
    *dst.get_mut(out)? = 0;
    Some(out + 1)
}

/// COBS-decodes `buf` (without the delimiter) in place. Returns the decoded length, or `None`
/// for a malformed encoding.
pub fn cobs_decode_in_place(buf: &mut [u8]) -> Option<usize> {
    let mut read = 0;
    let mut write = 0;
    while read < buf.len() {
        let code = buf[read];
        if code == 0 {
            return None;
        }
        read += 1;
        for _ in 1..code {
            let b = *buf.get(read)?;
            if b == 0 {
                return None;
            }
            buf[write] = b;
            write += 1;
            read += 1;
        }
        if code != 0xFF && read < buf.len() {
            buf[write] = 0;
            write += 1;
        }
    }
    Some(write)
}

/// A little-endian writer over a fixed buffer (a frame body under construction).
pub struct Writer<'a> {
    buf: &'a mut [u8],
    len: usize,
    overflow: bool,
}

impl<'a> Writer<'a> {
    /// A body of type `msg` in `buf` (at least [`MAX_BODY`] bytes).
    pub fn new(buf: &'a mut [u8], msg: Msg) -> Self {
        let mut w = Writer {
            buf,
            len: 0,
            overflow: false,
        };
        w.u8(msg as u8);
        w
    }
    /// Appends a byte.
    pub fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    /// Appends a `u16`.
    pub fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    /// Appends a `u32`.
    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    /// Appends an `f32`.
    pub fn f32(&mut self, v: f32) {
        self.bytes(&v.to_le_bytes());
    }
    /// Appends `f32`s.
    pub fn f32s(&mut self, v: &[f32]) {
        for &x in v {
            self.f32(x);
        }
    }
    fn bytes(&mut self, b: &[u8]) {
        match self.buf.get_mut(self.len..self.len + b.len()) {
            Some(d) => {
                d.copy_from_slice(b);
                self.len += b.len();
            }
            None => self.overflow = true,
        }
    }
    /// Appends the CRC and encodes the frame into `out`; returns the frame length, or `None`
    /// if a buffer was too small.
    pub fn finish(mut self, out: &mut [u8]) -> Option<usize> {
        let crc = crc32(&self.buf[..self.len]);
        self.u32(crc);
        if self.overflow {
            return None;
        }
        cobs_encode(&self.buf[..self.len], out)
    }
}

/// A little-endian reader over a decoded payload. Reads past the end give zeros and set
/// [`Reader::short`].
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    /// A read went past the end of the payload.
    pub short: bool,
}

impl<'a> Reader<'a> {
    /// A reader over `payload`.
    pub fn new(payload: &'a [u8]) -> Self {
        Reader {
            buf: payload,
            pos: 0,
            short: false,
        }
    }
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        match self.buf.get(self.pos..self.pos + N) {
            Some(s) => a.copy_from_slice(s),
            None => self.short = true,
        }
        self.pos += N;
        a
    }
    /// Reads a byte.
    pub fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    /// Reads a `u16`.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    /// Reads a `u32`.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    /// Reads an `f32`.
    pub fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    /// Reads `N` `f32`s.
    pub fn f32s<const N: usize>(&mut self) -> [f32; N] {
        let mut a = [0.0; N];
        for x in &mut a {
            *x = self.f32();
        }
        a
    }
    /// True if the whole payload was read exactly.
    pub fn exact(&self) -> bool {
        !self.short && self.pos == self.buf.len()
    }
}

/// Checks a decoded body's CRC and splits it into type and payload.
pub fn open_body(body: &[u8]) -> Option<(Msg, &[u8])> {
    if body.len() < 5 {
        return None;
    }
    let (data, crc) = body.split_at(body.len() - 4);
    let crc = u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]);
    if crc32(data) != crc {
        return None;
    }
    Some((Msg::from_u8(data[0])?, &data[1..]))
}

/// Accumulates received bytes into frames: push bytes with [`FrameReader::push`]; at each 0x00
/// it yields the decoded body (CRC not yet checked: see [`open_body`]).
pub struct FrameReader {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
}

impl Default for FrameReader {
    fn default() -> Self {
        Self::new()
    }
}

/// What [`FrameReader::push`] made of a byte.
#[derive(Debug, PartialEq, Eq)]
pub enum Pushed {
    /// The frame goes on.
    More,
    /// A frame ended; its decoded body is `body()[..n]`.
    Frame(usize),
    /// A frame ended but was too long or malformed.
    Bad,
}

impl FrameReader {
    /// An empty reader.
    pub const fn new() -> Self {
        FrameReader {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
        }
    }
    /// Takes one received byte.
    pub fn push(&mut self, b: u8) -> Pushed {
        if b != 0 {
            if self.len < self.buf.len() {
                self.buf[self.len] = b;
                self.len += 1;
            } else {
                self.overflow = true;
            }
            return Pushed::More;
        }
        let n = self.len;
        let overflow = self.overflow;
        self.len = 0;
        self.overflow = false;
        if overflow || n == 0 {
            return Pushed::Bad;
        }
        match cobs_decode_in_place(&mut self.buf[..n]) {
            Some(m) if m <= MAX_BODY => Pushed::Frame(m),
            _ => Pushed::Bad,
        }
    }
    /// The buffer holding the last decoded body.
    pub fn body(&self) -> &[u8] {
        &self.buf
    }
}

impl MissionItemWire {
    /// Appends the payload.
    pub fn write(&self, w: &mut Writer) {
        w.u16(self.index);
        w.u16(self.count);
        w.u8(self.kind);
        w.u8(self.yaw_kind);
        let flags =
            self.acceptance_radius_m.is_some() as u8 | (self.speed_mps.is_some() as u8) << 1;
        w.u8(flags);
        w.f32s(&self.target);
        w.f32(self.yaw_rad);
        w.f32(self.acceptance_radius_m.unwrap_or(0.0));
        w.f32(self.hold_s);
        w.f32(self.speed_mps.unwrap_or(0.0));
    }
    /// Reads the payload; `None` if its length is wrong.
    pub fn read(p: &[u8]) -> Option<Self> {
        let mut r = Reader::new(p);
        let index = r.u16();
        let count = r.u16();
        let kind = r.u8();
        let yaw_kind = r.u8();
        let flags = r.u8();
        let target = r.f32s::<3>();
        let yaw_rad = r.f32();
        let radius = r.f32();
        let hold_s = r.f32();
        let speed = r.f32();
        r.exact().then_some(MissionItemWire {
            index,
            count,
            kind,
            yaw_kind,
            target,
            yaw_rad,
            acceptance_radius_m: (flags & 1 != 0).then_some(radius),
            hold_s,
            speed_mps: (flags & 2 != 0).then_some(speed),
        })
    }
}

impl StepIn {
    /// Appends the payload.
    pub fn write(&self, w: &mut Writer) {
        w.f32s(&self.position);
        w.f32s(&self.velocity);
        w.f32s(&self.euler);
        w.f32s(&self.euler_rate);
        w.f32s(&self.sticks);
        w.f32(self.dt);
        w.u8(self.position_valid as u8
            | (self.altitude_valid as u8) << 1
            | (self.sticks_valid as u8) << 2);
        w.u8(self.mode_request.unwrap_or(0xFF));
    }
    /// Reads the payload; `None` if its length is wrong.
    pub fn read(p: &[u8]) -> Option<Self> {
        let mut r = Reader::new(p);
        let s = StepIn {
            position: r.f32s(),
            velocity: r.f32s(),
            euler: r.f32s(),
            euler_rate: r.f32s(),
            sticks: r.f32s(),
            dt: r.f32(),
            position_valid: false,
            altitude_valid: false,
            sticks_valid: false,
            mode_request: None,
        };
        let flags = r.u8();
        let mode = r.u8();
        r.exact().then_some(StepIn {
            position_valid: flags & 1 != 0,
            altitude_valid: flags & 2 != 0,
            sticks_valid: flags & 4 != 0,
            mode_request: (mode != 0xFF).then_some(mode),
            ..s
        })
    }
}

impl StepOut {
    /// Appends the payload.
    pub fn write(&self, w: &mut Writer) {
        w.f32s(&self.rotor_speed_cmd);
        w.u8(self.mode);
        w.u8(self.flags);
        w.u16(self.mission_index);
        w.u32(self.ticks);
    }
    /// Reads the payload; `None` if its length is wrong.
    pub fn read(p: &[u8]) -> Option<Self> {
        let mut r = Reader::new(p);
        let s = StepOut {
            rotor_speed_cmd: r.f32s(),
            mode: r.u8(),
            flags: r.u8(),
            mission_index: r.u16(),
            ticks: r.u32(),
        };
        r.exact().then_some(s)
    }
}

impl Stats {
    /// Appends the payload.
    pub fn write(&self, w: &mut Writer) {
        for v in [
            self.stack_used_bytes,
            self.construct_stack_bytes,
            self.stack_size_bytes,
            self.flash_bytes,
            self.ram_static_bytes,
            self.controller_bytes,
            self.calibration_ticks,
            self.calibration_instructions,
            self.overhead_ticks,
            self.updates,
        ] {
            w.u32(v);
        }
    }
    /// Reads the payload; `None` if its length is wrong.
    pub fn read(p: &[u8]) -> Option<Self> {
        let mut r = Reader::new(p);
        let s = Stats {
            stack_used_bytes: r.u32(),
            construct_stack_bytes: r.u32(),
            stack_size_bytes: r.u32(),
            flash_bytes: r.u32(),
            ram_static_bytes: r.u32(),
            controller_bytes: r.u32(),
            calibration_ticks: r.u32(),
            calibration_instructions: r.u32(),
            overhead_ticks: r.u32(),
            updates: r.u32(),
        };
        r.exact().then_some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_check_value() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn cobs_roundtrips_zeros_and_long_runs() {
        let mut src = [0u8; 600];
        for (i, b) in src.iter_mut().enumerate() {
            *b = if i % 7 == 0 { 0 } else { (i % 251) as u8 };
        }
        for len in [0, 1, 253, 254, 255, 300, 600] {
            let mut enc = [0u8; 700];
            let n = cobs_encode(&src[..len], &mut enc).unwrap();
            assert_eq!(enc[n - 1], 0);
            assert!(enc[..n - 1].iter().all(|&b| b != 0));
            let m = cobs_decode_in_place(&mut enc[..n - 1]).unwrap();
            assert_eq!(&enc[..m], &src[..len]);
        }
    }

    #[test]
    fn a_step_frame_roundtrips_and_a_flipped_bit_is_caught() {
        let s = StepIn {
            position: [1.0, -2.0, 0.0],
            velocity: [0.5, 0.0, -0.25],
            euler: [0.01, -0.02, 3.0],
            euler_rate: [0.0; 3],
            sticks: [0.0, 0.0, 0.0, 0.5],
            dt: 0.001,
            position_valid: true,
            altitude_valid: false,
            sticks_valid: true,
            mode_request: Some(3),
        };
        let mut body = [0u8; MAX_BODY];
        let mut frame = [0u8; MAX_FRAME];
        let mut w = Writer::new(&mut body, Msg::Step);
        s.write(&mut w);
        let n = w.finish(&mut frame).unwrap();
        let mut rd = FrameReader::new();
        let mut got = None;
        for &b in &frame[..n] {
            if let Pushed::Frame(m) = rd.push(b) {
                got = Some(m);
            }
        }
        let m = got.unwrap();
        let (msg, p) = open_body(&rd.body()[..m]).unwrap();
        assert_eq!(msg, Msg::Step);
        assert_eq!(StepIn::read(p), Some(s));

        frame[5] ^= 0x10;
        let mut rd = FrameReader::new();
        let mut ok = 0;
        for &b in &frame[..n] {
            if let Pushed::Frame(m) = rd.push(b) {
                ok += open_body(&rd.body()[..m]).is_some() as u32;
            }
        }
        assert_eq!(ok, 0);
    }
}
