//! The seed mission on a Cortex-M4F (QEMU `mps2-an386`), through the whole agent (`common/mission.rs`):
//! the log, each adopted plan with its hash, the structure sizes and the stack high-water mark, printed
//! over semihosting. Exits (semihosting) 0 only if both goals were achieved.
#![no_std]
#![no_main]

mod memcpy;
#[path = "../../common/mission.rs"]
mod mission;

use core::fmt::Write;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};

unsafe extern "C" {
    /// End of `.bss`/`.uninit` (cortex-m-rt): the stack grows down towards it.
    static __sheap: u32;
    /// Initial stack pointer, the top of RAM (cortex-m-rt).
    static _stack_start: u32;
}

/// Called at each stage mark (`mission::Mark`); its address is what `ports/insn-count` watches. Never inlined,
/// and the volatile read keeps the call and its argument.
#[unsafe(no_mangle)]
#[inline(never)]
extern "C" fn gotcha_stage(stage: u32) {
    // SAFETY: reading a local through a pointer to it.
    unsafe { core::ptr::read_volatile(&stage) };
}

/// The stack high-water mark so far, in bytes.
fn stack() -> usize {
    let lo = (&raw const __sheap).cast::<u32>();
    let top = (&raw const _stack_start).cast::<u32>();
    // SAFETY: `[__sheap, _stack_start)` is the stack region, readable RAM, painted by `main`.
    unsafe { mission::stack_used(lo, top) }
}

#[entry]
fn main() -> ! {
    let lo = (&raw const __sheap).cast::<u32>().cast_mut();
    let top = (&raw const _stack_start).cast::<u32>();
    let sp = cortex_m::register::msp::read() as usize;
    // SAFETY: `[__sheap, sp - 256)` is stack below this frame (256 bytes left for `paint`'s own frame),
    // which nothing uses yet; both ends are word aligned (cortex-m-rt aligns `__sheap` to 4).
    unsafe { mission::paint(lo, ((sp - 256) & !3) as *mut u32) };
    let Ok(mut out) = hio::hstdout() else { exit(false) };
    if !memcpy::works() {
        let _ = writeln!(out, "memcpy self-check FAILED");
        exit(false);
    }
    let ok = mission::print_sizes(&mut out).is_ok()
        // SAFETY: `run` is called once.
        && unsafe { mission::run::<{ mission::VALIDATE }>(&mut out, |s| gotcha_stage(s), stack) } == Ok(true);
    // SAFETY: `[__sheap, _stack_start)` is the stack region, readable RAM.
    let used = unsafe { mission::stack_used(lo, top) };
    let _ = writeln!(out, "stack {used} of {}", top as usize - lo as usize);
    let _ = writeln!(out, "{}", if ok { "ok" } else { "FAILED" });
    exit(ok)
}

/// Ends the run: semihosting `SYS_EXIT`, which QEMU turns into its own exit status (0 or 1).
fn exit(ok: bool) -> ! {
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    // Only reached without a debugger or emulator attached.
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut out) = hio::hstdout() {
        let _ = writeln!(out, "panic: {info}");
    }
    exit(false)
}
