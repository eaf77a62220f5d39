//! `libgotcha.a`: the C ABI of [`gotcha_capi`] as a static library for flight software, with the panic
//! handler. Build it on its own so that the core gets its flight capacity profile:
//!
//! ```sh
//! cargo build --release --manifest-path ports/capi/staticlib/Cargo.toml --target-dir target
//! # target/release/libgotcha.a
//! ```
//!
//! A panic (a controller bug or a broken invariant: the core's typed errors cover every expected
//! failure) calls the integrator's `gotcha_platform_panic` FDIR hook with a short message, then spins
//! if the hook returns.
#![no_std]

pub use gotcha_capi::*;

use core::fmt::Write;
use gotcha_capi::text::CText;

#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    let mut message: CText<128> = CText::EMPTY;
    let _ = match info.location() {
        Some(l) => write!(message, "gotcha panicked at {}:{}", l.file(), l.line()),
        None => write!(message, "gotcha panicked"),
    };
    // SAFETY: a NUL-terminated buffer of this frame, of `len` bytes before the NUL; the hook is the
    // integrator's, declared in gotcha.h.
    unsafe { gotcha_platform_panic(message.as_ptr(), message.as_str().len()) };
    loop {
        core::hint::spin_loop();
    }
}

/// Linking a `no_std` staticlib into a hosted C program (Linux) asks for the unwinder's personality
/// routine even with `panic = "abort"`; nothing calls it. Bare-metal targets need none.
#[cfg(not(target_os = "none"))]
#[unsafe(no_mangle)]
pub extern "C" fn rust_eh_personality() {}
