//! The image's `memcpy`: four words per load/store-multiple pair when source and destination are both
//! word-aligned (values, log entries and the planner's journal entries are), after bytes up to the next
//! word boundary when both are equally misaligned; else a word per load and store, the source unaligned.
//! compiler_builtins' portable copy moves a word per three instructions and a misaligned one by shifts;
//! this moves sixteen bytes per four.
//!
//! Written in assembly so that no compiler turns its loops back into a call to itself.

core::arch::global_asm!(
    ".section .text.memcpy,\"ax\",%progbits",
    ".global memcpy",
    ".global __aeabi_memcpy",
    ".global __aeabi_memcpy4",
    ".global __aeabi_memcpy8",
    ".type memcpy,%function",
    ".type __aeabi_memcpy,%function",
    ".type __aeabi_memcpy4,%function",
    ".type __aeabi_memcpy8,%function",
    ".thumb_func",
    "memcpy:",
    ".thumb_func",
    "__aeabi_memcpy:",
    // r0 destination (returned), r1 source, r2 bytes.
    "    push   {{r0, r4, r5, r6}}",
    "    eor    r3, r0, r1",
    "    tst    r3, #3",
    "    bne    10f", // never both aligned
    // Bytes up to the word boundary both share.
    "1:  tst    r0, #3",
    "    beq    2f",
    "    cbz    r2, 7f",
    "    ldrb   r3, [r1], #1",
    "    strb   r3, [r0], #1",
    "    subs   r2, #1",
    "    b      1b",
    ".thumb_func",
    "__aeabi_memcpy4:",
    ".thumb_func",
    "__aeabi_memcpy8:",
    "    push   {{r0, r4, r5, r6}}",
    // Both aligned: sixteen bytes at a time, then words.
    "2:  subs   r2, #16",
    "    blo    4f",
    "3:  ldmia  r1!, {{r3, r4, r5, r6}}",
    "    stmia  r0!, {{r3, r4, r5, r6}}",
    "    subs   r2, #16",
    "    bhs    3b",
    "4:  adds   r2, #12", // bytes left minus 4
    "    blo    6f",
    "8:  ldr    r3, [r1], #4",
    "    str    r3, [r0], #4",
    "    subs   r2, #4",
    "    bhs    8b",
    "6:  adds   r2, #4", // 0 to 3 bytes left
    // The bytes left.
    "5:  cbz    r2, 7f",
    "9:  ldrb   r3, [r1], #1",
    "    strb   r3, [r0], #1",
    "    subs   r2, #1",
    "    bne    9b",
    "7:  pop    {{r0, r4, r5, r6}}",
    "    bx     lr",
    // Ends never both aligned: bytes up to the destination's word boundary, then words loaded unaligned
    // (ARMv7-M's default, CCR.UNALIGN_TRP clear, which the compiler relies on too: it loads a byte
    // array's words with LDR), then the bytes left.
    "10: tst    r0, #3",
    "    beq    11f",
    "    cmp    r2, #0",
    "    beq    7b",
    "    ldrb   r3, [r1], #1",
    "    strb   r3, [r0], #1",
    "    subs   r2, #1",
    "    b      10b",
    "11: subs   r2, #4",
    "    blo    13f",
    "12: ldr    r3, [r1], #4",
    "    str    r3, [r0], #4",
    "    subs   r2, #4",
    "    bhs    12b",
    "13: adds   r2, #4",
    "    b      5b",
);

unsafe extern "C" {
    fn memcpy(dest: *mut u8, src: *const u8, n: usize) -> *mut u8;
    fn __aeabi_memcpy4(dest: *mut u8, src: *const u8, n: usize);
}

/// Whether the copy is right for every length up to 40 bytes at every source and destination offset
/// within a word (and, through `__aeabi_memcpy4`, from and to word-aligned buffers): the bytes asked for
/// copied, none other written, the destination returned. Checked at boot, before the mission.
pub fn works() -> bool {
    #[repr(align(4))]
    struct Buffer([u8; 48]);
    let mut src = Buffer([0; 48]);
    for (i, b) in src.0.iter_mut().enumerate() {
        *b = (i as u8) ^ 0x5a;
    }
    let mut ok = true;
    for len in 0..40 {
        for from in 0..4 {
            for to in 0..4 {
                let mut dst = Buffer([0; 48]);
                // SAFETY: both ranges lie inside their 48-byte buffers (offset < 4, len < 40).
                let returned = unsafe { memcpy(dst.0.as_mut_ptr().add(to), src.0.as_ptr().add(from), len) };
                ok &= returned == dst.0.as_mut_ptr().wrapping_add(to);
                if from == 0 && to == 0 {
                    let mut again = Buffer([0; 48]);
                    // SAFETY: as above, both buffers word-aligned.
                    unsafe { __aeabi_memcpy4(again.0.as_mut_ptr(), src.0.as_ptr(), len) };
                    ok &= again.0 == dst.0;
                }
                for (i, &b) in dst.0.iter().enumerate() {
                    let want = if i >= to && i < to + len { src.0[i - to + from] } else { 0 };
                    ok &= b == want;
                }
            }
        }
    }
    ok
}
