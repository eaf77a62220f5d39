//! The seed mission on a LEON3 (QEMU `leon3_generic`), through the whole agent (`common/mission.rs`):
//! the log, each adopted plan with its hash, the structure sizes and the stack high-water mark, printed
//! on the APBUART. Ends with `ta 0` with traps disabled (QEMU exits 0) only if both goals were achieved;
//! otherwise
//! another trap with traps disabled puts the CPU in error mode, which QEMU reports by aborting (non-zero).
#![no_std]
#![no_main]
#![feature(asm_experimental_arch)]

#[path = "../../common/mission.rs"]
mod mission;

use core::arch::{asm, global_asm};
use core::fmt::{self, Write};

// The trap table, the reset code and the register-window handlers. SPARC V8 has 8 overlapping register
// windows (QEMU's LEON3: NWINDOWS = 8); `save` into the window marked in %wim traps (overflow: spill the
// oldest window to its stack frame), `restore` into it traps (underflow: fill it back). Every other trap
// is a fault here (no interrupts are enabled): it traps again with traps disabled, i.e. error mode.
global_asm!(
    r#"
    .equ NWINDOWS, 8
    ! PSR: FPU enabled (EF), interrupts masked (PIL 15), supervisor (S, PS), CWP 0; ET (traps) 0x20.
    .equ PSR_INIT, 0x1FC0
    .equ PSR_ET, 0x20

    .macro TRAP handler
    rd %psr, %l0
    sethi %hi(\handler), %l4
    jmp %l4 + %lo(\handler)
    nop
    .endm

    .section .text.traptable, "ax"
    .p2align 12
trap_table:
    TRAP _start              ! 0x00 reset
    .rept 4
    TRAP bad_trap            ! 0x01-0x04 faults
    .endr
    TRAP window_overflow     ! 0x05
    TRAP window_underflow    ! 0x06
    .rept 249
    TRAP bad_trap            ! 0x07-0xff
    .endr

    .section .text.start, "ax"
    .global _start
_start:
    set PSR_INIT, %g1
    wr %g1, %psr
    nop; nop; nop
    ! Window 1 invalid: from CWP 0, `save` goes down through 7 to 2 before the first overflow.
    mov 2, %g1
    wr %g1, %wim
    set trap_table, %g1
    wr %g1, %tbr
    nop; nop; nop
    set _stack_top, %sp
    sub %sp, 96, %sp         ! a minimal frame: register save area for the first window
    mov %g0, %fp
    ! Zero .bss (QEMU loads .data at its run address, so there is nothing to copy).
    set _sbss, %g1
    set _ebss, %g2
1:  cmp %g1, %g2
    bgeu 2f
    nop
    st %g0, [%g1]
    ba 1b
    add %g1, 4, %g1
2:  set PSR_INIT | PSR_ET, %g1
    wr %g1, %psr
    nop; nop; nop
    call gotcha_main
    nop
    ba bad_trap
    nop

    ! Overflow: the trap runs in the invalid window; spill the next one (the oldest in use), make it
    ! the invalid one, and return to re-execute the `save`. %l1/%l2 hold the trapped PC/nPC.
window_overflow:
    mov %wim, %l3
    mov %g1, %l7
    srl %l3, 1, %g1
    sll %l3, NWINDOWS - 1, %l4
    or %l4, %g1, %g1         ! %wim rotated right by one
    save                     ! into the window to spill
    mov %g1, %wim
    nop; nop; nop
    std %l0, [%sp + 0]
    std %l2, [%sp + 8]
    std %l4, [%sp + 16]
    std %l6, [%sp + 24]
    std %i0, [%sp + 32]
    std %i2, [%sp + 40]
    std %i4, [%sp + 48]
    std %i6, [%sp + 56]
    restore
    mov %l7, %g1
    jmp %l1
    rett %l2

    ! Underflow: the window the `restore` returns to is invalid; make the one beyond it invalid and
    ! fill it from its stack frame, then return to re-execute the `restore`.
window_underflow:
    mov %wim, %l3
    sll %l3, 1, %l4
    srl %l3, NWINDOWS - 1, %l5
    or %l5, %l4, %l5         ! %wim rotated left by one
    mov %l5, %wim
    nop; nop; nop
    restore                  ! the trapped function's window
    restore                  ! the window to fill
    ldd [%sp + 0], %l0
    ldd [%sp + 8], %l2
    ldd [%sp + 16], %l4
    ldd [%sp + 24], %l6
    ldd [%sp + 32], %i0
    ldd [%sp + 40], %i2
    ldd [%sp + 48], %i4
    ldd [%sp + 56], %i6
    save
    save
    jmp %l1
    rett %l2

    ! Any other trap: a fault. Print '!' and the trap type on the UART, then trap with traps disabled.
bad_trap:
    set 0x80000100, %l4
    mov 0x21, %l5
    st %l5, [%l4]
    rd %tbr, %l5
    srl %l5, 4, %l5
    and %l5, 0xff, %l5
    st %l5, [%l4]
    ta 1
    "#
);

/// The APBUART's data and status registers (QEMU leon3_generic, as on GR712RC-like boards).
const UART_DATA: *mut u32 = 0x8000_0100 as *mut u32;
const UART_STATUS: *const u32 = 0x8000_0104 as *const u32;
/// Status bit: transmitter FIFO full.
const UART_TF: u32 = 1 << 9;

struct Uart;

impl Write for Uart {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            // SAFETY: the APBUART's registers, memory-mapped at these addresses on this machine.
            unsafe {
                while UART_STATUS.read_volatile() & UART_TF != 0 {}
                UART_DATA.write_volatile(u32::from(b));
            }
        }
        Ok(())
    }
}

unsafe extern "C" {
    /// End of `.bss` and top of RAM (link.ld): the stack grows down from the top towards the end.
    static _stack_bottom: u32;
    static _stack_top: u32;
}

/// Called at each stage mark (`mission::Mark`); its address is what the instruction counter watches.
#[unsafe(no_mangle)]
#[inline(never)]
extern "C" fn gotcha_stage(stage: u32) {
    // SAFETY: reading a local through a pointer to it.
    unsafe { core::ptr::read_volatile(&stage) };
}

/// The stack high-water mark so far, in bytes.
fn stack() -> usize {
    let lo = (&raw const _stack_bottom).cast::<u32>();
    let top = (&raw const _stack_top).cast::<u32>();
    // SAFETY: `[_stack_bottom, _stack_top)` is the stack region, readable RAM, painted by `gotcha_main`.
    unsafe { mission::stack_used(lo, top) }
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_main() -> ! {
    let lo = (&raw const _stack_bottom).cast::<u32>().cast_mut();
    let top = (&raw const _stack_top).cast::<u32>();
    let sp: usize;
    // SAFETY: reads the stack pointer, no side effects.
    unsafe { asm!("mov %sp, {0}", out(reg) sp) };
    // SAFETY: `[_stack_bottom, sp - 256)` is free stack below this frame (256 bytes left for `paint`'s
    // frame and the window spills it may cause); both ends word aligned.
    unsafe { mission::paint(lo, ((sp - 256) & !7) as *mut u32) };
    let mut out = Uart;
    let ok = mission::print_sizes(&mut out).is_ok()
        // SAFETY: `run` is called once.
        && unsafe { mission::run::<{ mission::VALIDATE }>(&mut out, |s| gotcha_stage(s), stack) } == Ok(true);
    // SAFETY: `[_stack_bottom, _stack_top)` is the stack region, readable RAM.
    let used = unsafe { mission::stack_used(lo, top) };
    let _ = writeln!(out, "stack {used} of {}", top as usize - lo as usize);
    let _ = writeln!(out, "{}", if ok { "ok" } else { "FAILED" });
    exit(ok)
}

/// Ends the run: `ta 0` with traps disabled stops QEMU with status 0; any other trap with traps
/// disabled is error mode, which QEMU turns into an abort (non-zero status).
fn exit(ok: bool) -> ! {
    // SAFETY: clears PSR.ET (the three nops cover the write's delay) and traps; never returns.
    unsafe {
        if ok {
            asm!("rd %psr, %g1", "andn %g1, 0x20, %g1", "wr %g1, %psr", "nop", "nop", "nop", "ta 0", options(noreturn));
        } else {
            asm!("rd %psr, %g1", "andn %g1, 0x20, %g1", "wr %g1, %psr", "nop", "nop", "nop", "ta 1", options(noreturn));
        }
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    let _ = writeln!(Uart, "panic: {info}");
    exit(false)
}
