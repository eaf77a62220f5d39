/* LEON3 image layout (QEMU leon3_generic: SDRAM at 0x40000000). The flight budget is that of the
   Cortex-M4 image: 512 KiB for code and constants (ROM, which a boot PROM would copy into SDRAM, here
   loaded there by QEMU), 256 KiB of RAM for .data, .bss and the stack, of which STACK_RESERVE stays
   free; an image that leaves less fails to link.
   MEASUREMENT ONLY: the `measure` feature defines `_gotcha_measure` (build.rs), which doubles RAM to
   512 KiB -- NOT the flight budget -- so an image that does not fit still links, runs and is measured. */
OUTPUT_ARCH(sparc)
ENTRY(_start)

MEMORY
{
  ROM : ORIGIN = 0x40000000, LENGTH = 512K
  RAM : ORIGIN = 0x40080000, LENGTH = DEFINED(_gotcha_measure) ? 512K : 256K
}

/* The seed mission's measured stack high-water mark is 22 KiB, register-window spills included
   (ports/run-images checks it stays within). */
STACK_RESERVE = 24K;

SECTIONS
{
  .text : {
    KEEP(*(.text.traptable))   /* 4 KiB aligned: the trap base register holds its address */
    *(.text.start)
    *(.text .text.*)
  } > ROM
  .rodata : ALIGN(8) { *(.rodata .rodata.*) } > ROM
  .data : ALIGN(8) { _sdata = .; *(.data .data.*) . = ALIGN(8); _edata = .; } > RAM
  .bss (NOLOAD) : ALIGN(8) { _sbss = .; *(.bss .bss.* COMMON) . = ALIGN(8); _ebss = .; } > RAM
  _stack_bottom = _ebss;
  _stack_top = ORIGIN(RAM) + LENGTH(RAM);
  /DISCARD/ : { *(.eh_frame*) *(.comment) }
}

ASSERT(_stack_top - _stack_bottom >= STACK_RESERVE,
       "gotcha: .data + .bss leave less than STACK_RESERVE of RAM for the stack (flight RAM budget overrun)");
