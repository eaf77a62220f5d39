/* The flight budget of the Cortex-M4 image: 512 KiB of flash, 256 KiB of RAM, of which STACK_RESERVE
   stays free for the stack. An image whose statics leave less fails to link (ASSERT below) instead of
   overrunning at run time. QEMU's mps2-an386 has 4 MiB at each origin, so only the budget limits.
   MEASUREMENT ONLY: the `measure` feature defines `_gotcha_measure` (build.rs), which doubles RAM to
   512 KiB -- NOT the flight budget -- so an image that does not fit still links, runs and is measured. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = DEFINED(_gotcha_measure) ? 512K : 256K
}

/* The seed mission's measured stack high-water mark is 18.5 KiB (ports/run-images checks it stays within). */
STACK_RESERVE = 24K;

/* cortex-m-rt puts the stack at the top of RAM, growing down towards the end of the statics (__sheap). */
ASSERT(ORIGIN(RAM) + LENGTH(RAM) - __sheap >= STACK_RESERVE,
       "gotcha: .data + .bss leave less than STACK_RESERVE of RAM for the stack (flight RAM budget overrun)");
