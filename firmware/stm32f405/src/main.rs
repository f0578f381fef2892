//! # supertwist-fw: the controller on an STM32F405, in lock step with the simulator
//!
//! Runs the [`supertwist_pil_core::Device`] over USART1 (0x4001_1000, the first `-serial` of
//! QEMU's `netduinoplus2` machine), driven by registers; the protocol is
//! `supertwist-pil-proto`'s. No heap; the controller is a `static` built in place.
//!
//! On the host's [`Msg::Transport`] request the session moves to ARM semihosting: two named
//! pipes opened with `SYS_OPEN` and read and written with `SYS_READ`/`SYS_WRITE`, a whole frame
//! per call. QEMU's STM32 USART takes one byte per pass of its main loop, which made a lock-step
//! exchange of ~110 bytes cost about 1.3 ms of wall time; semihosting calls trap straight into
//! the emulator. Only `supertwist pil` asks for it (QEMU started with
//! `-semihosting-config enable=on,target=native`): on a board without a debugger a `BKPT`
//! would fault, so the USART stays the default.
//!
//! Measurements:
//! - **ticks per update**: SysTick on the processor clock (CLKSOURCE = 1), 24 bits, read before
//!   and after the `update` call. Under `qemu-system-arm -icount shift=N` the processor clock
//!   runs on virtual time, which advances 2^N ns per instruction, so ticks convert to
//!   instructions exactly; the device also times a calibration block of known length
//!   ([`CALIBRATION_LOOPS`] × 2 instructions) so that the host need not assume the clock rate.
//!   (QEMU 7.2 does not implement the DWT cycle counter: CYCCNT reads 0.)
//! - **stack**: painted with [`PAINT`] from the bottom of the stack (`_stack_end`) to just below
//!   the stack pointer; the high-water mark is the lowest word no longer holding the paint.
//! - **flash and RAM**: from the linker's symbols (`__sidata`, `__sdata`, `__edata`,
//!   `_stack_end`).
#![no_std]
#![no_main]

use core::arch::asm;
use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::entry;
use panic_halt as _;
use supertwist_pil_core::{Device, Platform, Storage};
use supertwist_pil_proto::{
    open_body, transport, AckCode, FrameReader, Msg, Pushed, Writer, MAX_BODY, MAX_FRAME,
};

/// USART1 register block base (STM32F405 reference manual RM0090, memory map).
const USART1: usize = 0x4001_1000;
const USART_SR: usize = USART1;
const USART_DR: usize = USART1 + 0x04;
const USART_BRR: usize = USART1 + 0x08;
const USART_CR1: usize = USART1 + 0x0C;
/// SR: read data register not empty.
const SR_RXNE: u32 = 1 << 5;
/// SR: transmit data register empty.
const SR_TXE: u32 = 1 << 7;
/// CR1: USART enable, transmitter enable, receiver enable, RXNE interrupt enable.
const CR1_UE_TE_RE_RXNEIE: u32 = (1 << 13) | (1 << 3) | (1 << 2) | (1 << 5);
/// NVIC interrupt set-enable and clear-pending registers for IRQs 32..63; USART1 is IRQ 37.
const NVIC_ISER1: usize = 0xE000_E104;
const NVIC_ICPR1: usize = 0xE000_E284;
const USART1_IRQ_BIT: u32 = 1 << (37 - 32);
/// RCC APB2 peripheral clock enable register; bit 4 enables USART1.
const RCC_APB2ENR: usize = 0x4002_3844;

/// The paint word of the stack.
const PAINT: u32 = 0x5AA5_C33C;
/// Iterations of the two-instruction calibration loop.
const CALIBRATION_LOOPS: u32 = 5000;

static mut STORAGE: Storage = Storage::new();

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
    static __sidata: u32;
    static __sdata: u32;
    static __edata: u32;
}

fn usart_init() {
    // SAFETY: fixed MMIO addresses of the STM32F405; single-threaded, no interrupts.
    unsafe {
        let en = read_volatile(RCC_APB2ENR as *const u32);
        write_volatile(RCC_APB2ENR as *mut u32, en | (1 << 4));
        // 115200 baud from an 84 MHz APB2 clock (a real board needs it; QEMU ignores it).
        write_volatile(USART_BRR as *mut u32, 0x2D9);
        write_volatile(USART_CR1 as *mut u32, CR1_UE_TE_RE_RXNEIE);
        // The interrupt only wakes `wfi` (PRIMASK stays set: no handler runs), so that the
        // core sleeps between bytes instead of spinning on the status register, which under
        // QEMU competes with the delivery of the next byte.
        cortex_m::interrupt::disable();
        write_volatile(NVIC_ISER1 as *mut u32, USART1_IRQ_BIT);
    }
}

fn usart_write(bytes: &[u8]) {
    for &b in bytes {
        // SAFETY: as in `usart_init`.
        unsafe {
            while read_volatile(USART_SR as *const u32) & SR_TXE == 0 {}
            write_volatile(USART_DR as *mut u32, b as u32);
        }
    }
}

fn usart_read() -> u8 {
    // SAFETY: as in `usart_init`.
    unsafe {
        while read_volatile(USART_SR as *const u32) & SR_RXNE == 0 {
            // A pending USART1 interrupt (a byte arrived) ends the wait, also if it came
            // between the test above and here.
            cortex_m::asm::wfi();
        }
        let b = read_volatile(USART_DR as *const u32) as u8;
        write_volatile(NVIC_ICPR1 as *mut u32, USART1_IRQ_BIT);
        b
    }
}

fn stack_top() -> usize {
    // A linker symbol: only its address is taken.
    addr_of!(_stack_start) as usize
}

fn stack_bottom() -> usize {
    addr_of!(_stack_end) as usize
}

struct Stm32 {
    /// Owned so that nothing else reconfigures the counter.
    _syst: SYST,
}

impl Platform for Stm32 {
    const TICK_MASK: u32 = 0x00FF_FFFF;

    fn ticks(&mut self) -> u32 {
        // SysTick counts down from its reload value: turn it into an up-counter.
        0x00FF_FFFF - SYST::get_current()
    }

    fn paint_stack(&mut self) {
        let sp = cortex_m::register::msp::read() as usize;
        // Leave 64 bytes below the stack pointer for this function's own frame.
        let end = (sp - 64) & !3;
        let mut p = stack_bottom();
        while p < end {
            // SAFETY: [_stack_end, sp - 64) is stack that no live frame uses.
            unsafe { write_volatile(p as *mut u32, PAINT) };
            p += 4;
        }
    }

    fn stack_high_water(&mut self) -> u32 {
        let mut p = stack_bottom();
        let top = stack_top();
        // SAFETY: reads of words inside the stack region.
        while p < top && unsafe { read_volatile(p as *const u32) } == PAINT {
            p += 4;
        }
        (top - p) as u32
    }

    fn sizes(&self) -> (u32, u32, u32) {
        // Linker symbols: only their addresses are taken.
        let (sidata, sdata, edata) = (
            addr_of!(__sidata) as usize,
            addr_of!(__sdata) as usize,
            addr_of!(__edata) as usize,
        );
        let flash = sidata + (edata - sdata) - 0x0800_0000;
        let ram = stack_bottom() - 0x2000_0000;
        (
            (stack_top() - stack_bottom()) as u32,
            flash as u32,
            ram as u32,
        )
    }

    fn calibrate(&mut self) -> (u32, u32) {
        let t0 = self.ticks();
        // SAFETY: a register-only countdown loop: `subs` and `bne`, CALIBRATION_LOOPS times.
        unsafe {
            asm!(
                "2:",
                "subs {n}, {n}, #1",
                "bne 2b",
                n = inout(reg) CALIBRATION_LOOPS => _,
                options(nomem, nostack),
            );
        }
        let t1 = self.ticks();
        (t1.wrapping_sub(t0) & Self::TICK_MASK, 2 * CALIBRATION_LOOPS)
    }
}

/// ARM semihosting operation numbers (ARM "Semihosting for AArch32 and AArch64", 2.0).
const SYS_OPEN: u32 = 0x01;
const SYS_WRITE: u32 = 0x05;
const SYS_READ: u32 = 0x06;
/// `SYS_OPEN` modes: "rb" and "wb".
const MODE_READ_BINARY: u32 = 1;
const MODE_WRITE_BINARY: u32 = 5;

/// One semihosting call: operation `op`, parameter block `args`; returns r0.
///
/// # Safety
/// Needs a debugger or emulator that serves semihosting (else `BKPT` faults); `args` must point
/// to the parameter block `op` expects, and any buffers it names must be valid for the call.
unsafe fn semihost(op: u32, args: *const u32) -> i32 {
    let r: u32;
    // SAFETY: as the function's contract says; the host reads `args` and may write the buffers
    // it names, so memory is not declared untouched.
    unsafe {
        asm!("bkpt #0xab", inout("r0") op => r, in("r1") args, options(nostack));
    }
    r as i32
}

/// Opens a host file by name with a `SYS_OPEN` mode; the handle, or `None`.
fn semihost_open(name: &str, mode: u32) -> Option<u32> {
    let mut path = [0u8; 32];
    if name.len() >= path.len() {
        return None;
    }
    path[..name.len()].copy_from_slice(name.as_bytes());
    let args = [path.as_ptr() as u32, mode, name.len() as u32];
    // SAFETY: a NUL-terminated name and its length; only sent once the host asked for it.
    let h = unsafe { semihost(SYS_OPEN, args.as_ptr()) };
    (h >= 0).then_some(h as u32)
}

/// A byte link the protocol runs over.
trait Link {
    /// Blocks until at least one byte came; returns how many were put in `buf`.
    fn read(&mut self, buf: &mut [u8]) -> usize;
    fn write(&mut self, bytes: &[u8]);
}

/// USART1, one byte per call.
struct Usart;

impl Link for Usart {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        buf[0] = usart_read();
        1
    }
    fn write(&mut self, bytes: &[u8]) {
        usart_write(bytes)
    }
}

/// Two semihosting file handles (see the module documentation).
struct Semihosting {
    rx: u32,
    tx: u32,
}

impl Link for Semihosting {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        loop {
            let args = [self.rx, buf.as_mut_ptr() as u32, buf.len() as u32];
            // SAFETY: `buf` is valid for `buf.len()` bytes of writing during the call.
            let not_read = unsafe { semihost(SYS_READ, args.as_ptr()) };
            // SYS_READ returns the number of bytes *not* read; all of them means end of file
            // (the host closed its end) or an error: then wait for the watchdog's reset.
            let n = buf.len().saturating_sub(not_read.max(0) as usize);
            if n > 0 {
                return n;
            }
        }
    }
    fn write(&mut self, mut bytes: &[u8]) {
        while !bytes.is_empty() {
            let args = [self.tx, bytes.as_ptr() as u32, bytes.len() as u32];
            // SAFETY: `bytes` is valid for reading during the call.
            let not_written = unsafe { semihost(SYS_WRITE, args.as_ptr()) };
            let done = bytes.len().saturating_sub(not_written.max(0) as usize);
            if done == 0 {
                return;
            }
            bytes = &bytes[done..];
        }
    }
}

/// Answers a `Transport` frame: the semihosting link if asked for and opened, else `None`
/// (after a refusal sent over `usart`).
fn switch_transport(
    payload: &[u8],
    usart: &mut Usart,
    out: &mut [u8; MAX_FRAME],
) -> Option<Semihosting> {
    let mut body = [0u8; MAX_BODY];
    let link = if payload == [transport::SEMIHOSTING] {
        semihost_open(transport::SEMIHOSTING_TO_DEVICE, MODE_READ_BINARY).and_then(|rx| {
            semihost_open(transport::SEMIHOSTING_TO_HOST, MODE_WRITE_BINARY)
                .map(|tx| Semihosting { rx, tx })
        })
    } else {
        None
    };
    let code = if link.is_some() {
        AckCode::Ok
    } else {
        AckCode::BadValue
    };
    let mut w = Writer::new(&mut body, Msg::Ack);
    w.u8(code as u8);
    w.u16(0);
    let n = w.finish(out).unwrap_or(0);
    match link {
        Some(mut l) => {
            l.write(&out[..n]);
            Some(l)
        }
        None => {
            usart.write(&out[..n]);
            None
        }
    }
}

/// Runs the protocol over `link` until `stop` says a received frame body belongs elsewhere;
/// returns that frame's length in the reader.
fn serve<L: Link, P: Platform>(
    link: &mut L,
    dev: &mut Device<P>,
    rd: &mut FrameReader,
    out: &mut [u8; MAX_FRAME],
    mut stop: impl FnMut(&[u8]) -> bool,
) -> usize {
    let mut buf = [0u8; MAX_FRAME];
    loop {
        let got = link.read(&mut buf);
        for &b in &buf[..got] {
            let n = match rd.push(b) {
                Pushed::More => continue,
                Pushed::Frame(m) => {
                    if stop(&rd.body()[..m]) {
                        return m;
                    }
                    dev.handle(&rd.body()[..m], out)
                }
                Pushed::Bad => dev.handle(&[], out),
            };
            link.write(&out[..n]);
        }
    }
}

#[entry]
fn main() -> ! {
    // `take` succeeds: this is the only call, before anything else.
    let Some(cp) = cortex_m::Peripherals::take() else {
        #[allow(clippy::empty_loop)]
        loop {}
    };
    let mut syst = cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    usart_init();

    // SAFETY: the only reference to STORAGE ever made.
    let storage = unsafe { &mut *addr_of_mut!(STORAGE) };
    let mut dev = Device::new(Stm32 { _syst: syst }, storage);
    let mut out = [0u8; MAX_FRAME];
    let n = dev.hello(&mut out);
    let mut usart = Usart;
    usart.write(&out[..n]);
    let mut rd = FrameReader::new();
    let is_transport = |body: &[u8]| matches!(open_body(body), Some((Msg::Transport, _)));
    loop {
        let m = serve(&mut usart, &mut dev, &mut rd, &mut out, is_transport);
        let payload = open_body(&rd.body()[..m]).map_or(&[][..], |(_, p)| p);
        let mut copy = [0u8; 8];
        let len = payload.len().min(copy.len());
        copy[..len].copy_from_slice(&payload[..len]);
        if let Some(mut semi) = switch_transport(&copy[..len], &mut usart, &mut out) {
            // No way back: the semihosting session lasts until reset.
            serve(&mut semi, &mut dev, &mut rd, &mut out, |_| false);
        }
    }
}
