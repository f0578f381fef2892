//! `supertwist pil`: processor in the loop. The controller runs as firmware on an emulated
//! STM32F405 (QEMU's `netduinoplus2`) and flies the simulated plant in lock step.
//!
//! # What runs where
//! - The **firmware** (`firmware/stm32f405`, the ELF [`DEFAULT_FIRMWARE`]) is the control crate
//!   compiled in f32 for `thumbv7em-none-eabihf`. QEMU runs it with `-icount`, its USART1 on
//!   QEMU's stdio (pipes). After the firmware's `Hello` on the USART, the session moves by
//!   default to two named pipes served by ARM semihosting ([`Transport`]), a frame per trap:
//!   the USART model takes one byte per pass of QEMU's main loop.
//! - The **host twin** (`firmware/host-f32`, [`DEFAULT_HOST_F32`]) is the same device code,
//!   also in f32, compiled for this machine. It gets every frame the firmware gets, so
//!   `max_command_diff_rads` compares the two builds of one controller on identical inputs.
//! - The **simulator** is the sim crate's [`Simulation`], with its own controller (f64), whose
//!   inputs ([`Simulation::controller_inputs`]) are the ones sent. The plant is flown with the
//!   firmware's rotor commands ([`Simulation::set_rotor_speed_cmd`]); the log's U1..U4, σ and
//!   references, and the run's mode switches and events, are the f64 controller's, which is fed
//!   the same inputs. `mode_mismatch_updates` counts the updates where the firmware's mode
//!   differs from it.
//!
//! Nothing is built at run time: build the firmware and the twin first (README, "Embedded").
//!
//! # One lock step
//! At every controller update the estimate, sticks, mode request and dt (converted to f32) go
//! as one `Step` frame to the firmware and the twin; the plant steps only once the firmware's
//! `StepReply` is back. The protocol (COBS frames with CRC-32, mission upload, replies) is
//! `supertwist-pil-proto`'s (`firmware/proto`).
//!
//! # The `pil` object of summary.json
//! - `instructions_per_update` {`median`, `max`, `median_autonomous`}: from the SysTick ticks
//!   of each update (processor clock; QEMU 7.2 has no DWT cycle counter), converted with the
//!   firmware's calibration block (a loop of known instruction count), less the counter-read
//!   overhead. Under `-icount shift=N` virtual time advances 2^N ns per instruction, so this is
//!   an instruction count, exact to about one tick.
//! - `us_per_update_at_168mhz` {`median`, `max`}: instructions / 168, which assumes one cycle
//!   per instruction: no flash wait states (the F405's ART accelerator at 5 wait states hides
//!   them for straight code, not for every branch), and no FPU divide or square-root stalls
//!   (VDIV.F32 and VSQRT.F32 take 14 cycles each on the Cortex-M4F). A real board is slower by
//!   those stalls.
//! - `stack_bytes_used`: the stack high-water mark of the whole session, by stack painting,
//!   measured from the top of the stack; the larger of `stack_bytes_flight` (the lock-step
//!   flight, after construction) and `stack_bytes_construct` (building the controller in its
//!   static: `ptr::write(slot, Controller::new(..))` builds the value on the stack first).
//! - `flash_bytes`, `ram_static_bytes`, `ram_total_bytes`, `stack_size_bytes`,
//!   `controller_bytes`: from the firmware's linker symbols.
//! - `max_command_diff_rads`: largest |ω_fw − ω_twin| over all updates and rotors;
//!   `max_command_diff_vs_f64_rads`: the same against the simulator's f64 controller.
//! - `firmware_saturated_fraction`: the share of updates in which the firmware's mixer
//!   saturated (the log's `saturated` column, like its U and σ, is the f64 controller's).
//! - `step_wall_us` {`median`, `max`}: wall time of one lock-step exchange (frame out, reply
//!   back, both devices): median, mean, 99th percentile, max; `plant_step_wall_us` is the
//!   flight's wall time per plant step, everything included.

use std::io::{BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use supertwist_control::{ControllerConfig, Inputs, ItemKind, MissionItem, YawSetting};
use supertwist_pil_proto::{
    config_index as ci, open_body, AckCode, FrameReader, MissionItemWire, Msg, Pushed, Stats,
    StepIn, StepOut, Writer, CONFIG_FLOATS, MAX_BODY, MAX_FRAME, VERSION,
};
use supertwist_sim::{LogSink, RunOptions, Scenario, Simulation};

use crate::run::{run_flown_by, Flown, LoadedScenario, RunArgs, RunOutcome};

/// The firmware ELF, relative to the repository root: what
/// `cargo build --release -p supertwist-fw --target thumbv7em-none-eabihf` in `firmware/`
/// produces.
pub const DEFAULT_FIRMWARE: &str = "firmware/target/thumbv7em-none-eabihf/release/supertwist-fw";

/// The host twin, relative to the repository root: what
/// `cargo build --release -p supertwist-host-f32` in `firmware/` produces.
pub const DEFAULT_HOST_F32: &str = "firmware/target/release/supertwist-host-f32";

/// QEMU's `-icount shift`: virtual time advances 2^7 = 128 ns per instruction, so the 168 MHz
/// SysTick counts 21.5 ticks per instruction (a fine resolution) and its 24 bits cover 780,000
/// instructions, far more than one update.
pub const ICOUNT_SHIFT: u32 = 7;

/// The processor clock the µs figures assume, Hz (the STM32F405's maximum).
pub const CLOCK_HZ: f64 = 168.0e6;

/// How long a device may take to answer one frame before the run is abandoned, s. Generous:
/// QEMU's start-up is a few tens of ms, and an update a few hundred µs.
pub const REPLY_TIMEOUT_S: f64 = 10.0;

/// Options of `supertwist pil`.
#[derive(Clone, Debug)]
pub struct PilArgs {
    /// The outputs, as for `supertwist run`.
    pub run: RunArgs,
    /// Firmware ELF; `None`: [`DEFAULT_FIRMWARE`] under the repository root.
    pub firmware: Option<PathBuf>,
    /// Host twin; `None`: [`DEFAULT_HOST_F32`] under the repository root.
    pub host_f32: Option<PathBuf>,
    /// The QEMU binary (default `qemu-system-arm` on the PATH).
    pub qemu: PathBuf,
    /// How frames reach the firmware after its Hello.
    pub transport: Transport,
}

/// The link between the simulator and the firmware under QEMU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Transport {
    /// ARM semihosting through two named pipes (`SYS_READ`/`SYS_WRITE`, a frame per call),
    /// after the Hello on USART1. QEMU runs with `-semihosting-config enable=on,target=native`
    /// in a temporary directory that holds the pipes. Linux and other Unix hosts only.
    #[default]
    Semihosting,
    /// USART1 on QEMU's stdio for the whole session, as a board would be wired. QEMU's STM32
    /// USART model takes one byte per pass of its main loop: about 1.3 ms per lock step.
    Usart,
}

impl Transport {
    /// The name in summary.json and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Transport::Semihosting => "semihosting",
            Transport::Usart => "usart",
        }
    }
}

/// The repository root this binary was built from (the firmware's default paths are under it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `path`, or `default` under the repository root; an error naming the path and how to build
/// it if there is no such file.
fn locate(path: Option<&Path>, default: &str, what: &str, build: &str) -> Result<PathBuf> {
    let p = match path {
        Some(p) => p.to_path_buf(),
        None => repo_root().join(default),
    };
    if !p.is_file() {
        bail!(
            "{what} not found at {}: build it first (in firmware/: {build}), or give its path",
            p.display()
        );
    }
    // Shown in summary.json: without the `crates/cli/../..` of the default.
    Ok(p.canonicalize().unwrap_or(p))
}

/// The firmware ELF `pil` would use.
pub fn firmware_path(path: Option<&Path>) -> Result<PathBuf> {
    locate(
        path,
        DEFAULT_FIRMWARE,
        "the firmware ELF",
        "cargo build --release -p supertwist-fw --target thumbv7em-none-eabihf",
    )
}

/// The host twin `pil` would use.
pub fn host_f32_path(path: Option<&Path>) -> Result<PathBuf> {
    locate(
        path,
        DEFAULT_HOST_F32,
        "the host f32 twin",
        "cargo build --release -p supertwist-host-f32",
    )
}

/// Frames to a device.
type FrameOut = Box<dyn Write + Send>;
/// Frames from a device.
type FrameIn = BufReader<Box<dyn Read + Send>>;

/// One device on the other end of a pipe: the firmware under QEMU, or the host twin.
struct Device {
    name: &'static str,
    child: Arc<Mutex<Child>>,
    /// Frames to the device: its stdin, or the semihosting pipe.
    stdin: FrameOut,
    /// Frames from the device: its stdout, or the semihosting pipe.
    stdout: FrameIn,
    /// The stdio pipes, kept open once the session moved to semihosting.
    _serial: Option<(FrameOut, FrameIn)>,
    reader: FrameReader,
    body: [u8; MAX_BODY],
    frame: [u8; MAX_FRAME],
    /// Set by the watchdog when it killed the device for not answering.
    timed_out: Arc<AtomicBool>,
    /// Kept alive while the device runs: the watchdog stops when it drops.
    busy_since: Arc<Mutex<Option<Instant>>>,
    done: Arc<AtomicBool>,
}

impl Device {
    fn spawn(name: &'static str, mut cmd: Command) -> Result<Device> {
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start {name} ({:?})", cmd.get_program()))?;
        let stdin: Box<dyn Write + Send> = Box::new(child.stdin.take().context("no stdin pipe")?);
        let stdout: Box<dyn Read + Send> = Box::new(child.stdout.take().context("no stdout")?);
        let stdout = BufReader::with_capacity(4096, stdout);
        let child = Arc::new(Mutex::new(child));
        let timed_out = Arc::new(AtomicBool::new(false));
        let busy_since = Arc::new(Mutex::new(None::<Instant>));
        let done = Arc::new(AtomicBool::new(false));
        {
            // The watchdog: kills the device if one exchange takes longer than the timeout, so
            // that a hung firmware ends the run with an error instead of a hang.
            let (child, timed_out, busy_since, done) = (
                child.clone(),
                timed_out.clone(),
                busy_since.clone(),
                done.clone(),
            );
            thread::spawn(move || {
                while !done.load(Ordering::Relaxed) {
                    thread::sleep(Duration::from_millis(100));
                    let since = *busy_since.lock().unwrap_or_else(|e| e.into_inner());
                    if since.is_some_and(|t| t.elapsed().as_secs_f64() > REPLY_TIMEOUT_S) {
                        timed_out.store(true, Ordering::Relaxed);
                        let _ = child.lock().unwrap_or_else(|e| e.into_inner()).kill();
                        return;
                    }
                }
            });
        }
        let mut d = Device {
            name,
            child,
            stdin,
            stdout,
            _serial: None,
            reader: FrameReader::new(),
            body: [0; MAX_BODY],
            frame: [0; MAX_FRAME],
            timed_out,
            busy_since,
            done,
        };
        let (msg, payload) = d.receive()?;
        if msg != Msg::Hello || payload.first() != Some(&VERSION) {
            bail!(
                "{name}: expected Hello with protocol version {VERSION}, got {msg:?} {payload:?}"
            );
        }
        Ok(d)
    }

    /// Sends the body built by `fill` as one frame.
    fn send(&mut self, msg: Msg, fill: impl FnOnce(&mut Writer)) -> Result<()> {
        let mut w = Writer::new(&mut self.body, msg);
        fill(&mut w);
        let n = w
            .finish(&mut self.frame)
            .context("frame too long for the protocol")?;
        *self.busy_since.lock().unwrap_or_else(|e| e.into_inner()) = Some(Instant::now());
        self.stdin
            .write_all(&self.frame[..n])
            .and_then(|()| self.stdin.flush())
            .with_context(|| format!("{}: cannot send {msg:?} (did it exit?)", self.name))
    }

    /// Reads the next valid frame: its type and payload.
    fn receive(&mut self) -> Result<(Msg, &[u8])> {
        *self.busy_since.lock().unwrap_or_else(|e| e.into_inner()) = Some(Instant::now());
        let mut byte = [0u8; 1];
        let m = loop {
            let n = self.stdout.read(&mut byte).unwrap_or(0);
            if n == 0 {
                let why = if self.timed_out.load(Ordering::Relaxed) {
                    format!("no answer within {REPLY_TIMEOUT_S} s; it was stopped")
                } else {
                    "its output ended".to_string()
                };
                let tail = self.stderr_tail();
                bail!("{}: {why}{tail}", self.name);
            }
            if let Pushed::Frame(m) = self.reader.push(byte[0]) {
                if open_body(&self.reader.body()[..m]).is_some() {
                    break m;
                }
                // Noise on the line (e.g. an emulator message): wait for the next frame.
            }
        };
        *self.busy_since.lock().unwrap_or_else(|e| e.into_inner()) = None;
        open_body(&self.reader.body()[..m]).context("a checked frame failed its check")
    }

    /// Moves the session to the semihosting pipes in `dir` (see
    /// [`supertwist_pil_proto::transport::SEMIHOSTING`]): asks the firmware over the serial
    /// link, opens the pipes in the firmware's order, and expects its `Ack` on them.
    #[cfg(unix)]
    fn move_to_semihosting(&mut self, dir: &Path) -> Result<()> {
        use std::fs::{File, OpenOptions};
        use supertwist_pil_proto::transport;
        self.send(Msg::Transport, |w| w.u8(transport::SEMIHOSTING))?;
        let to_dev = dir.join(transport::SEMIHOSTING_TO_DEVICE);
        let to_host = dir.join(transport::SEMIHOSTING_TO_HOST);
        let (tx, rx) = std::sync::mpsc::channel();
        let (a, b) = (to_dev.clone(), to_host.clone());
        // Opening one end of a named pipe blocks until the other end is opened: in a thread,
        // so that a firmware that never opens them ends in an error, not a hang.
        thread::spawn(move || {
            let pipes = OpenOptions::new()
                .write(true)
                .open(&a)
                .and_then(|w| File::open(&b).map(|r| (w, r)));
            let _ = tx.send(pipes);
        });
        let (w, r) = match rx.recv_timeout(Duration::from_secs_f64(REPLY_TIMEOUT_S)) {
            Ok(p) => p.with_context(|| format!("{}: cannot open {}", self.name, dir.display()))?,
            Err(_) => {
                // Unblock the opener: a read-write open of a pipe never waits (Linux), and
                // stands for the missing end until the opener is done.
                let rw = |p: &Path| OpenOptions::new().read(true).write(true).open(p);
                let _held = (rw(&to_dev), rw(&to_host));
                let _ = rx.recv();
                let tail = self.stderr_tail();
                bail!(
                    "{}: it did not open the semihosting pipes in {} within {REPLY_TIMEOUT_S} s \
                     (QEMU needs -semihosting-config enable=on,target=native; a firmware \
                     without semihosting answers on its serial link){tail}",
                    self.name,
                    dir.display()
                );
            }
        };
        let reader: Box<dyn Read + Send> = Box::new(r);
        let old_in = std::mem::replace(&mut self.stdin, Box::new(w));
        let old_out = std::mem::replace(&mut self.stdout, BufReader::with_capacity(4096, reader));
        self._serial = Some((old_in, old_out));
        self.reader = FrameReader::new();
        self.expect_ack("the semihosting transport")
    }

    /// Expects an `Ack` with code Ok.
    fn expect_ack(&mut self, what: &str) -> Result<()> {
        let name = self.name;
        let (msg, p) = self.receive()?;
        let code = (msg == Msg::Ack)
            .then(|| p.first().copied().and_then(AckCode::from_u8))
            .flatten();
        let detail = p.get(1..3).map(|d| u16::from_le_bytes([d[0], d[1]]));
        match code {
            Some(AckCode::Ok) => Ok(()),
            Some(c) => bail!(
                "{name} refused {what}: {} (detail {})",
                c.text(),
                detail.unwrap_or(0)
            ),
            None => bail!("{name}: expected an Ack to {what}, got {msg:?}"),
        }
    }

    fn stderr_tail(&mut self) -> String {
        let mut child = self.child.lock().unwrap_or_else(|e| e.into_inner());
        let _ = child.kill();
        let mut s = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = e.read_to_string(&mut s);
        }
        let s = s.trim();
        if s.is_empty() {
            String::new()
        } else {
            format!(" (its stderr: {s})")
        }
    }

    /// Uploads configuration and mission, and starts the flight.
    fn upload(
        &mut self,
        config: &[f32; CONFIG_FLOATS],
        mode: u8,
        mission: &[MissionItemWire],
    ) -> Result<()> {
        self.send(Msg::Config, |w| {
            w.f32s(config);
            w.u8(mode);
        })?;
        self.expect_ack("the configuration")?;
        for item in mission {
            self.send(Msg::MissionItem, |w| item.write(w))?;
            self.expect_ack(&format!("mission item {}", item.index))?;
        }
        self.send(Msg::Start, |_| {})?;
        self.expect_ack("the start")
    }

    fn step_reply(&mut self) -> Result<StepOut> {
        let name = self.name;
        let (msg, p) = self.receive()?;
        match msg {
            Msg::StepReply => StepOut::read(p).with_context(|| format!("{name}: short StepReply")),
            Msg::Ack => bail!(
                "{name} refused a step: {}",
                p.first()
                    .copied()
                    .and_then(AckCode::from_u8)
                    .map_or("unknown code", AckCode::text)
            ),
            other => bail!("{name}: expected StepReply, got {other:?}"),
        }
    }

    fn stats(&mut self) -> Result<Stats> {
        self.send(Msg::StatsRequest, |_| {})?;
        let name = self.name;
        let (msg, p) = self.receive()?;
        if msg != Msg::Stats {
            bail!("{name}: expected Stats, got {msg:?}");
        }
        Stats::read(p).with_context(|| format!("{name}: short Stats"))
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        let mut child = self.child.lock().unwrap_or_else(|e| e.into_inner());
        let _ = child.kill();
        let _ = child.wait();
    }
}

/// The `Config` payload's values (layout: `supertwist_pil_proto::config_index`).
pub fn config_floats(cfg: &ControllerConfig) -> [f32; CONFIG_FLOATS] {
    let mut v = [0.0f32; CONFIG_FLOATS];
    let n = &cfg.vehicle;
    let vehicle = [
        n.mass,
        n.arm_length,
        n.ixx,
        n.iyy,
        n.izz,
        n.rotor_inertia,
        n.thrust_coeff,
        n.torque_coeff,
        n.gravity,
        n.omega_min,
        n.omega_max,
        n.drag_accel_coeff[0],
        n.drag_accel_coeff[1],
        n.drag_accel_coeff[2],
    ];
    let g = &cfg.gains;
    let l = &cfg.limits;
    let limits = [
        l.tilt_max_rad,
        l.yaw_rate_max_rads,
        l.climb_rate_max_mps,
        l.descent_rate_max_mps,
        l.throttle_deadzone,
        l.cruise_speed_mps,
        l.accel_max_mps2,
        l.takeoff_speed_mps,
        l.land_speed_mps,
        l.acceptance_radius_m,
        l.min_tilt_cos,
    ];
    let parts: [(usize, &[f64]); 7] = [
        (ci::VEHICLE, &vehicle),
        (ci::LAMBDA, &g.lambda),
        (ci::ALPHA, &g.alpha),
        (ci::K, &g.k),
        (ci::EPSILON, &g.epsilon),
        (ci::INTEGRAL_LIMIT, &g.integral_limit),
        (ci::LIMITS, &limits),
    ];
    for (at, values) in parts {
        for (i, x) in values.iter().enumerate() {
            v[at + i] = *x as f32;
        }
    }
    v[ci::RTL_RETURN_ALT] = l.rtl_return_alt_m as f32;
    v[ci::LAND_TILT] = l.land_tilt_max_rad as f32;
    v[ci::ATTITUDE_LAW] = match cfg.attitude_law {
        supertwist_control::AttitudeLaw::Paper => 0.0,
        supertwist_control::AttitudeLaw::ActuatorAware => 1.0,
        supertwist_control::AttitudeLaw::Predictive => 2.0,
    };
    v[ci::MOTOR] = n.motor_natural_freq as f32;
    v[ci::MOTOR + 1] = n.motor_damping as f32;
    v
}

/// The mission as uploaded.
pub fn mission_wire(items: &[MissionItem]) -> Result<Vec<MissionItemWire>> {
    let count = u16::try_from(items.len()).context("mission too long for the protocol")?;
    Ok(items
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let (yaw_kind, yaw_rad) = match m.yaw {
                YawSetting::Hold => (0, 0.0),
                YawSetting::FaceTravel => (1, 0.0),
                YawSetting::Heading(h) => (2, h as f32),
            };
            MissionItemWire {
                index: i as u16,
                count,
                kind: match m.kind {
                    ItemKind::Takeoff => 0,
                    ItemKind::Waypoint => 1,
                    ItemKind::Land => 2,
                    ItemKind::ReturnToLaunch => 3,
                },
                yaw_kind,
                target: [m.target.x as f32, m.target.y as f32, m.target.z as f32],
                yaw_rad,
                acceptance_radius_m: m.acceptance_radius_m.map(|r| r as f32),
                hold_s: m.hold_s as f32,
                speed_mps: m.speed_mps.map(|s| s as f32),
            }
        })
        .collect())
}

/// A `Step` payload from the simulator's controller inputs.
pub fn step_in(i: &Inputs) -> StepIn {
    let f3 = |v: &supertwist_control::Vec3| [v.x as f32, v.y as f32, v.z as f32];
    let e = &i.estimate;
    let s = &i.sticks;
    StepIn {
        position: f3(&e.position),
        velocity: f3(&e.velocity),
        euler: f3(&e.euler),
        euler_rate: f3(&e.euler_rate),
        sticks: [
            s.roll as f32,
            s.pitch as f32,
            s.yaw as f32,
            s.throttle as f32,
        ],
        dt: i.dt as f32,
        position_valid: e.position_valid,
        altitude_valid: e.altitude_valid,
        sticks_valid: s.valid,
        mode_request: i.mode_request.map(|m| m.number()),
    }
}

/// Median and maximum of `v` (sorted in place); (0, 0) when empty.
fn median_max<T: Copy + PartialOrd + Default>(v: &mut [T]) -> (T, T) {
    if v.is_empty() {
        return (T::default(), T::default());
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    (v[v.len() / 2], v[v.len() - 1])
}

/// What the lock-step loop measured.
struct Measured {
    ticks: Vec<u32>,
    ticks_autonomous: Vec<u32>,
    exchange_us: Vec<f64>,
    max_diff_twin: f64,
    max_diff_f64: f64,
    mode_mismatch: u64,
    saturated: u64,
}

impl Measured {
    fn new(updates: usize) -> Self {
        Measured {
            ticks: Vec::with_capacity(updates),
            ticks_autonomous: Vec::with_capacity(updates),
            exchange_us: Vec::with_capacity(updates),
            max_diff_twin: 0.0,
            max_diff_f64: 0.0,
            mode_mismatch: 0,
            saturated: 0,
        }
    }
}

/// One lock-step exchange for the update the simulation just made: the inputs to both devices,
/// the firmware's rotor commands into the plant.
fn exchange(
    sim: &mut Simulation,
    fw: &mut Device,
    twin: &mut Device,
    m: &mut Measured,
) -> Result<()> {
    let Some(inputs) = sim.controller_inputs() else {
        return Ok(());
    };
    let step = step_in(inputs);
    let t0 = Instant::now();
    fw.send(Msg::Step, |w| step.write(w))?;
    twin.send(Msg::Step, |w| step.write(w))?;
    let a = fw.step_reply()?;
    let b = twin.step_reply()?;
    m.exchange_us.push(t0.elapsed().as_secs_f64() * 1e6);
    let host = sim.last_command().rotor_speed_cmd;
    let host_mode = sim.telemetry().mode;
    for (r, host_r) in host.iter().enumerate() {
        let d = (a.rotor_speed_cmd[r] as f64 - b.rotor_speed_cmd[r] as f64).abs();
        m.max_diff_twin = m.max_diff_twin.max(d);
        let d = (a.rotor_speed_cmd[r] as f64 - host_r).abs();
        m.max_diff_f64 = m.max_diff_f64.max(d);
    }
    if a.mode != host_mode.number() {
        m.mode_mismatch += 1;
    }
    if a.flags & supertwist_pil_proto::step_flags::SATURATED != 0 {
        m.saturated += 1;
    }
    m.ticks.push(a.ticks);
    if a.mode == supertwist_control::FlightMode::Autonomous.number() {
        m.ticks_autonomous.push(a.ticks);
    }
    sim.set_rotor_speed_cmd(a.rotor_speed_cmd.map(f64::from));
    Ok(())
}

/// The lock-step flight: the engine's loop ([`supertwist_sim::engine::drive`]), with an
/// exchange after each controller update.
fn fly(
    scenario: &Scenario,
    sink: &mut dyn LogSink,
    options: RunOptions,
    fw: &mut Device,
    twin: &mut Device,
    elf: &Path,
    transport: Transport,
) -> Result<Flown> {
    let mut sensors = supertwist_sim::SensorSuite::for_scenario(scenario);
    let mut sim = match Simulation::with_sensors(scenario, &mut sensors) {
        Ok(s) => s,
        Err(status) => bail!("the scenario cannot be flown: {status}"),
    };
    let every = scenario.sim.controller_every.max(1);
    let mut m = Measured::new((sim.steps() / every + 1) as usize);
    let config = config_floats(&scenario.controller_config());
    let mission = mission_wire(&scenario.mission_items())?;
    let mode = scenario.sim.initial_mode.flight_mode().number();
    fw.upload(&config, mode, &mission)?;
    twin.upload(&config, mode, &mission)?;
    let start = Instant::now();
    supertwist_sim::engine::drive(&mut sim, sink, options, |sim| {
        exchange(sim, fw, twin, &mut m)
    })?;
    let flight_wall_s = start.elapsed().as_secs_f64();
    let stats = fw.stats()?;
    let result = sim.finish();
    let pil = pil_json(&stats, &mut m, flight_wall_s, result.steps, elf, transport);
    Ok((result, vec![("pil".to_string(), pil)]))
}

/// The `pil` object of summary.json (see the module documentation).
fn pil_json(
    s: &Stats,
    m: &mut Measured,
    flight_wall_s: f64,
    steps: u64,
    elf: &Path,
    transport: Transport,
) -> Value {
    let cal_ticks = s.calibration_ticks.saturating_sub(s.overhead_ticks).max(1) as f64;
    let per_tick = s.calibration_instructions as f64 / cal_ticks;
    let insn = |t: u32| (t.saturating_sub(s.overhead_ticks) as f64 * per_tick).round();
    let (med, max) = median_max(&mut m.ticks);
    let (med_auto, _) = median_max(&mut m.ticks_autonomous);
    let wall_mean = m.exchange_us.iter().sum::<f64>() / m.exchange_us.len().max(1) as f64;
    let (wall_med, wall_max) = median_max(&mut m.exchange_us);
    let wall_p99 = m
        .exchange_us
        .get(m.exchange_us.len() * 99 / 100)
        .copied()
        .unwrap_or(0.0);
    let (med, max, med_auto) = (insn(med), insn(max), insn(med_auto));
    let us = |i: f64| i / (CLOCK_HZ / 1e6);
    json!({
        "firmware": elf.display().to_string(),
        "machine": "qemu-system-arm -M netduinoplus2 (STM32F405, Cortex-M4F)",
        "icount_shift": ICOUNT_SHIFT,
        "transport": transport.name(),
        "updates": s.updates,
        "instructions_per_update": {
            "median": med,
            "max": max,
            "median_autonomous": med_auto,
        },
        "us_per_update_at_168mhz": {
            "median": us(med),
            "max": us(max),
            "assumes": "one cycle per instruction: no flash wait states, no FPU divide/sqrt stalls",
        },
        "ticks_per_instruction": 1.0 / per_tick,
        "stack_bytes_used": s.stack_used_bytes.max(s.construct_stack_bytes),
        "stack_bytes_flight": s.stack_used_bytes,
        "stack_bytes_construct": s.construct_stack_bytes,
        "stack_size_bytes": s.stack_size_bytes,
        "flash_bytes": s.flash_bytes,
        "ram_static_bytes": s.ram_static_bytes,
        "ram_total_bytes": 128 * 1024,
        "controller_bytes": s.controller_bytes,
        "max_command_diff_rads": m.max_diff_twin,
        "max_command_diff_vs_f64_rads": m.max_diff_f64,
        "mode_mismatch_updates": m.mode_mismatch,
        "firmware_saturated_fraction": m.saturated as f64 / m.ticks.len().max(1) as f64,
        "step_wall_us": { "median": wall_med, "mean": wall_mean, "p99": wall_p99, "max": wall_max },
        "plant_step_wall_us": if steps > 0 { flight_wall_s * 1e6 / steps as f64 } else { 0.0 },
    })
}

/// `supertwist pil`: starts QEMU with the firmware and the host twin, flies the scenario in
/// lock step, and writes the outputs of `supertwist run` plus `pil` in summary.json.
pub fn pil(loaded: &LoadedScenario, args: &PilArgs) -> Result<RunOutcome> {
    // The Config frame carries the STA's configuration only (`config_index`): a PID scenario
    // would silently fly the STA on the firmware.
    let law = loaded.scenario.controller.law;
    if law != supertwist_control::ControlLaw::Sta {
        bail!(
            "{}: field `controller.law` = \"{}\": supertwist pil flies the paper's laws only \
             (law = \"sta\"); the PIL protocol does not carry the PID's gains",
            loaded.origin,
            law.name()
        );
    }
    let elf = firmware_path(args.firmware.as_deref())?;
    // QEMU may run in the pipes' directory: absolute paths only.
    let elf = std::fs::canonicalize(&elf).unwrap_or(elf);
    let twin_path = host_f32_path(args.host_f32.as_deref())?;
    let mut qemu = Command::new(&args.qemu);
    qemu.args(["-M", "netduinoplus2", "-nographic", "-monitor", "none"])
        .args(["-serial", "stdio"])
        .arg("-icount")
        .arg(format!("shift={ICOUNT_SHIFT},align=off"))
        .arg("-kernel")
        .arg(&elf);
    let pipes = match args.transport {
        Transport::Semihosting => {
            let dir = PipeDir::new()?;
            qemu.args(["-semihosting-config", "enable=on,target=native"])
                .current_dir(&dir.0);
            Some(dir)
        }
        Transport::Usart => None,
    };
    let mut fw = Device::spawn("the firmware (QEMU)", qemu)?;
    if let Some(dir) = &pipes {
        semihosting(&mut fw, &dir.0)?;
    }
    let mut twin = Device::spawn("the host f32 twin", Command::new(&twin_path))?;
    let transport = args.transport;
    run_flown_by(loaded, &args.run, |scenario, sink, options| {
        fly(scenario, sink, options, &mut fw, &mut twin, &elf, transport)
    })
}

#[cfg(unix)]
fn semihosting(fw: &mut Device, dir: &Path) -> Result<()> {
    fw.move_to_semihosting(dir)
}

#[cfg(not(unix))]
fn semihosting(_: &mut Device, _: &Path) -> Result<()> {
    bail!("the semihosting transport needs named pipes (a Unix host): use --transport usart")
}

/// A fresh temporary directory with the two semihosting pipes, removed on drop.
struct PipeDir(PathBuf);

impl PipeDir {
    fn new() -> Result<PipeDir> {
        static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("supertwist-pil-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create the directory {}", dir.display()))?;
        let d = PipeDir(dir);
        for name in [
            supertwist_pil_proto::transport::SEMIHOSTING_TO_DEVICE,
            supertwist_pil_proto::transport::SEMIHOSTING_TO_HOST,
        ] {
            mkfifo(&d.0.join(name))?;
        }
        Ok(d)
    }
}

impl Drop for PipeDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[cfg(unix)]
fn mkfifo(path: &Path) -> Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes())
        .with_context(|| format!("a NUL byte in the path {}", path.display()))?;
    // SAFETY: a valid NUL-terminated path; mkfifo only reads it.
    if unsafe { libc::mkfifo(c.as_ptr(), 0o600) } != 0 {
        let e = std::io::Error::last_os_error();
        bail!("cannot make the named pipe {}: {e}", path.display());
    }
    Ok(())
}

#[cfg(not(unix))]
fn mkfifo(path: &Path) -> Result<()> {
    bail!(
        "cannot make the named pipe {}: not a Unix host",
        path.display()
    )
}
