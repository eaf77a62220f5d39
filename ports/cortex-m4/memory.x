/* The flight budget of the Cortex-M4 image: 512 KiB of flash, 256 KiB of RAM, of which STACK_RESERVE
   stays free for the stack. An image whose statics leave less fails to link (ASSERT below) instead of
   overrunning at run time. QEMU's mps2-an386 has 4 MiB at each origin, so only the budget limits. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 256K
  /* The checkpoint's non-volatile memory (two 8 KiB slots), a device of its own as a rover's MRAM:
     outside the RAM budget, in QEMU's SRAM beyond it. */
  NVM   : ORIGIN = 0x20040000, LENGTH = 18K
}

SECTIONS
{
  .nvm (NOLOAD) : ALIGN(4) { KEEP(*(.nvm .nvm.*)) } > NVM
}
INSERT AFTER .bss;

/* The measured stack high-water mark is 20.1 KiB by the end of the twelve-goal mission (the Planning
   Reactor grounding, planning and validating); ports/run-images checks it stays within the reserve.
   26 KiB (27 until the keyring kept its keys' HMAC pads) leaves 5.9 KiB of margin. */
STACK_RESERVE = 26K;

/* cortex-m-rt puts the stack at the top of RAM, growing down towards the end of the statics (__sheap). */
ASSERT(ORIGIN(RAM) + LENGTH(RAM) - __sheap >= STACK_RESERVE,
       "gotcha: .data + .bss leave less than STACK_RESERVE of RAM for the stack (flight RAM budget overrun)");
