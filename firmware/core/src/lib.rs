//! # supertwist-pil-core: the device side of the PIL protocol
//!
//! [`Device`] answers the frames of [`supertwist_pil_proto`] (see its documentation for the
//! session and the layouts): it takes the configuration and the mission, builds the controller
//! in place in a [`Storage`], and runs one controller update per `Step`. It is `no_std`, does
//! not allocate and knows nothing of the hardware: a [`Platform`] gives it the tick counter and
//! the stack measurements. The STM32F405 firmware (`supertwist-fw`) and its host twin
//! (`supertwist-host-f32`) both drive this same code, so that the host twin computes exactly
//! what the firmware computes, compiled for another processor.
//!
//! Every use of the controller (construction, configuration, mission, update) is in [`ctrl`],
//! so that a change of the controller's API touches one small module.
#![no_std]
#![warn(missing_docs)]

pub mod ctrl;

use core::mem::MaybeUninit;
use supertwist_control::{MissionItem, MAX_MISSION_ITEMS};
use supertwist_pil_proto::{
    open_body, AckCode, MissionItemWire, Msg, Stats, StepIn, Writer, CONFIG_FLOATS, MAX_BODY,
    MAX_FRAME, VERSION,
};

/// What the device needs from the machine it runs on.
pub trait Platform {
    /// A free-running tick counter (processor clock), counting up; only differences modulo
    /// [`Platform::TICK_MASK`] + 1 are used.
    fn ticks(&mut self) -> u32;
    /// The counter's width: differences are taken `& TICK_MASK`.
    const TICK_MASK: u32;
    /// Fills the unused stack below the current stack pointer with the paint pattern.
    fn paint_stack(&mut self);
    /// Bytes of stack used since the last [`Platform::paint_stack`] (highest extent, measured
    /// from the top of the stack).
    fn stack_high_water(&mut self) -> u32;
    /// The static facts: stack size, flash and RAM use (bytes), filled into [`Stats`].
    fn sizes(&self) -> (u32, u32, u32);
    /// Runs a block of a known number of instructions and returns (ticks, instructions): the
    /// calibration of ticks to instructions.
    fn calibrate(&mut self) -> (u32, u32);
}

/// The controller and the mission buffer, as one static. The controller (13 KB in f32) is built
/// at compile time by the control crate's `const fn Controller::new` and re-initialised in place
/// at `Start` (`Controller::init`), so it never goes through the stack.
pub struct Storage {
    controller: ctrl::Ctrl,
    mission: [MaybeUninit<MissionItem>; MAX_MISSION_ITEMS],
}

impl Storage {
    /// Empty storage, for a `static`.
    pub const fn new() -> Self {
        Storage {
            controller: ctrl::UNBUILT,
            mission: [const { MaybeUninit::uninit() }; MAX_MISSION_ITEMS],
        }
    }
}

impl Default for Storage {
    fn default() -> Self {
        Self::new()
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Waiting for `Config`.
    Config,
    /// Config received; mission items and `Start` may come.
    Mission,
    /// Flying: `Step` frames.
    Flying,
}

/// The protocol state machine.
pub struct Device<P: Platform> {
    platform: P,
    storage: &'static mut Storage,
    phase: Phase,
    config: [f32; CONFIG_FLOATS],
    initial_mode: u8,
    mission_count: u16,
    mission_len: u16,
    stats: Stats,
    body: [u8; MAX_BODY],
}

impl<P: Platform> Device<P> {
    /// A device on `platform` using `storage` for the controller.
    pub fn new(platform: P, storage: &'static mut Storage) -> Self {
        Device {
            platform,
            storage,
            phase: Phase::Config,
            config: [0.0; CONFIG_FLOATS],
            initial_mode: 0,
            mission_count: 0,
            mission_len: 0,
            stats: Stats::default(),
            body: [0; MAX_BODY],
        }
    }

    /// The platform.
    pub fn platform(&mut self) -> &mut P {
        &mut self.platform
    }

    /// The `Hello` frame, into `out`; returns its length.
    pub fn hello(&mut self, out: &mut [u8; MAX_FRAME]) -> usize {
        let mut w = Writer::new(&mut self.body, Msg::Hello);
        w.u8(VERSION);
        w.finish(out).unwrap_or(0)
    }

    fn ack(&mut self, code: AckCode, detail: u16, out: &mut [u8; MAX_FRAME]) -> usize {
        let mut w = Writer::new(&mut self.body, Msg::Ack);
        w.u8(code as u8);
        w.u16(detail);
        w.finish(out).unwrap_or(0)
    }

    /// Handles one decoded frame body and writes the reply frame into `out`; returns the reply's
    /// length.
    pub fn handle(&mut self, body: &[u8], out: &mut [u8; MAX_FRAME]) -> usize {
        let Some((msg, payload)) = open_body(body) else {
            return self.ack(AckCode::BadFrame, 0, out);
        };
        match (msg, self.phase) {
            (Msg::Config, Phase::Config | Phase::Mission) => {
                if payload.len() != CONFIG_FLOATS * 4 + 1 {
                    return self.ack(AckCode::BadFrame, 0, out);
                }
                for (i, c) in payload[..CONFIG_FLOATS * 4].chunks_exact(4).enumerate() {
                    self.config[i] = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                }
                self.initial_mode = payload[CONFIG_FLOATS * 4];
                if self.initial_mode > 3 {
                    return self.ack(AckCode::BadValue, 0, out);
                }
                self.mission_len = 0;
                self.mission_count = 0;
                self.phase = Phase::Mission;
                self.ack(AckCode::Ok, 0, out)
            }
            (Msg::MissionItem, Phase::Mission) => {
                let Some(item) = MissionItemWire::read(payload) else {
                    return self.ack(AckCode::BadFrame, 0, out);
                };
                if item.index != self.mission_len
                    || item.count as usize > MAX_MISSION_ITEMS
                    || (self.mission_len > 0 && item.count != self.mission_count)
                {
                    return self.ack(AckCode::BadMission, item.index, out);
                }
                let Some(m) = ctrl::mission_item(&item) else {
                    return self.ack(AckCode::BadValue, item.index, out);
                };
                self.storage.mission[item.index as usize] = MaybeUninit::new(m);
                self.mission_count = item.count;
                self.mission_len += 1;
                self.ack(AckCode::Ok, item.index, out)
            }
            (Msg::Start, Phase::Mission) => {
                if self.mission_len != self.mission_count {
                    return self.ack(AckCode::BadMission, self.mission_len, out);
                }
                // Stack of building the controller in place, measured alone.
                self.platform.paint_stack();
                let built = ctrl::build(
                    &mut self.storage.controller,
                    &self.config,
                    self.initial_mode,
                );
                self.stats.construct_stack_bytes = self.platform.stack_high_water();
                // SAFETY: the first `mission_len` entries were written, in order, above.
                let items = unsafe {
                    &*(&self.storage.mission[..self.mission_len as usize]
                        as *const [MaybeUninit<MissionItem>]
                        as *const [MissionItem])
                };
                if let Err(index) = ctrl::load_mission_and_arm(built, items) {
                    return self.ack(AckCode::BadMission, index, out);
                }
                self.phase = Phase::Flying;
                // From here on the high-water mark covers the lock-step flight.
                self.platform.paint_stack();
                self.ack(AckCode::Ok, 0, out)
            }
            (Msg::Step, Phase::Flying) => {
                let Some(step) = StepIn::read(payload) else {
                    return self.ack(AckCode::BadFrame, 0, out);
                };
                // Configured at `Start`, which is the only way into `Flying`.
                let c = &mut self.storage.controller;
                let mut reply = ctrl::update(c, &step, &mut self.platform);
                reply.ticks &= P::TICK_MASK;
                self.stats.updates = self.stats.updates.wrapping_add(1);
                let mut w = Writer::new(&mut self.body, Msg::StepReply);
                reply.write(&mut w);
                w.finish(out).unwrap_or(0)
            }
            (Msg::StatsRequest, _) => {
                let (stack, flash, ram) = self.platform.sizes();
                let (ct, ci) = self.platform.calibrate();
                let t0 = self.platform.ticks();
                let t1 = self.platform.ticks();
                let mut s = self.stats;
                s.stack_used_bytes = self.platform.stack_high_water();
                s.stack_size_bytes = stack;
                s.flash_bytes = flash;
                s.ram_static_bytes = ram;
                s.controller_bytes = core::mem::size_of::<ctrl::Ctrl>() as u32;
                s.calibration_ticks = ct;
                s.calibration_instructions = ci;
                s.overhead_ticks = t1.wrapping_sub(t0) & P::TICK_MASK;
                let mut w = Writer::new(&mut self.body, Msg::Stats);
                s.write(&mut w);
                w.finish(out).unwrap_or(0)
            }
            (Msg::Hello | Msg::Ack | Msg::StepReply | Msg::Stats, _) => {
                self.ack(AckCode::BadFrame, 0, out)
            }
            _ => self.ack(AckCode::OutOfOrder, 0, out),
        }
    }
}
