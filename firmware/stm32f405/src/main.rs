//! # supertwist-fw: the controller on an STM32F405, in lock step with the simulator
//!
//! Runs the [`supertwist_pil_core::Device`] over USART1 (0x4001_1000, the first `-serial` of
//! QEMU's `netduinoplus2` machine), driven by registers; the protocol is
//! `supertwist-pil-proto`'s. No heap; the controller is a `static` built in place.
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
use supertwist_pil_proto::{FrameReader, Pushed, MAX_FRAME};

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
    usart_write(&out[..n]);
    let mut rd = FrameReader::new();
    loop {
        let n = match rd.push(usart_read()) {
            Pushed::More => continue,
            Pushed::Frame(m) => dev.handle(&rd.body()[..m], &mut out),
            Pushed::Bad => dev.handle(&[], &mut out),
        };
        usart_write(&out[..n]);
    }
}
