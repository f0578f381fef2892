//! # supertwist-host-f32: the PIL device code, controller in f32, on the host
//!
//! The same [`supertwist_pil_core::Device`] as the STM32F405 firmware, compiled for the host
//! with the control crate's `f32` feature, speaking the same protocol on stdin (requests) and
//! stdout (replies). `supertwist pil` feeds it every frame it sends the firmware and compares
//! the rotor commands (`max_command_diff_rads`). It has no tick counter and no stack
//! measurement: those fields are 0.
use std::io::{Read, Write};

use supertwist_pil_core::{Device, Platform, Storage};
use supertwist_pil_proto::{FrameReader, Pushed, MAX_FRAME};

struct Host;

impl Platform for Host {
    const TICK_MASK: u32 = u32::MAX;
    fn ticks(&mut self) -> u32 {
        0
    }
    fn paint_stack(&mut self) {}
    fn stack_high_water(&mut self) -> u32 {
        0
    }
    fn sizes(&self) -> (u32, u32, u32) {
        (0, 0, 0)
    }
    fn calibrate(&mut self) -> (u32, u32) {
        (0, 0)
    }
}

fn main() -> std::io::Result<()> {
    let storage: &'static mut Storage = Box::leak(Box::new(Storage::new()));
    let mut dev = Device::new(Host, storage);
    let stdin = std::io::stdin();
    let mut input = std::io::BufReader::new(stdin.lock());
    let stdout = std::io::stdout();
    let mut output = stdout.lock();
    let mut out = [0u8; MAX_FRAME];
    let n = dev.hello(&mut out);
    output.write_all(&out[..n])?;
    output.flush()?;
    let mut rd = FrameReader::new();
    let mut byte = [0u8; 1];
    loop {
        if input.read(&mut byte)? == 0 {
            return Ok(());
        }
        let n = match rd.push(byte[0]) {
            Pushed::More => continue,
            Pushed::Frame(m) => dev.handle(&rd.body()[..m], &mut out),
            Pushed::Bad => dev.handle(&[], &mut out),
        };
        output.write_all(&out[..n])?;
        output.flush()?;
    }
}
