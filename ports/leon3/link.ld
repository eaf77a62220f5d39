/* LEON3 image layout (QEMU leon3_generic: SDRAM at 0x40000000). The flight budget is that of the
   Cortex-M4 image: 512 KiB for code and constants (ROM, which a boot PROM would copy into SDRAM, here
   loaded there by QEMU), 256 KiB of RAM for .data, .bss and the stack, of which STACK_RESERVE stays
   free; an image that leaves less fails to link. */
OUTPUT_ARCH(sparc)
ENTRY(_start)

MEMORY
{
  ROM : ORIGIN = 0x40000000, LENGTH = 512K
  RAM : ORIGIN = 0x40080000, LENGTH = 256K
  /* The checkpoint's non-volatile memory (two 8 KiB slots), a device of its own as a rover's MRAM:
     outside the RAM budget. */
  NVM : ORIGIN = 0x400C0000, LENGTH = 18K
}

/* The measured stack high-water mark is 20.7 KiB by the end of the twelve-goal mission, register-window
   spills included (the Planning Reactor grounding, planning and validating); ports/run-images checks it
   stays within. 26 KiB (27 until the keyring kept its keys' HMAC pads) leaves 5.3 KiB of margin. */
STACK_RESERVE = 26K;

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
  .nvm (NOLOAD) : ALIGN(8) { KEEP(*(.nvm .nvm.*)) } > NVM
  _stack_bottom = _ebss;
  _stack_top = ORIGIN(RAM) + LENGTH(RAM);
  /DISCARD/ : { *(.eh_frame*) *(.comment) }
}

ASSERT(_stack_top - _stack_bottom >= STACK_RESERVE,
       "gotcha: .data + .bss leave less than STACK_RESERVE of RAM for the stack (flight RAM budget overrun)");
