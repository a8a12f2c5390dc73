/* QEMU's mps2-an385: Cortex-M3 running Cortex-M0+ code (thumbv6m-none-eabi). Code memory (SSRAM1) at 0, SRAM
 * (SSRAM2/3) at 0x2000_0000, 4 MB each on the board; the firmware claims what a small part has
 * (256 KB of flash, 64 KB of RAM), so that an image that would not fit one is refused here. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 64K
}

/* The stack, painted at reset (its high-water mark is the BYE frame's stack bytes). */
STACK_SIZE = 16K;

ENTRY(Reset_Handler)

SECTIONS
{
  .vectors ORIGIN(FLASH) : { KEEP(*(.vectors)) } > FLASH
  .text : { *(.text .text.*) } > FLASH
  .rodata : { *(.rodata .rodata.*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH
  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);
  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  .stack (NOLOAD) : ALIGN(8)
  {
    _sstack = .;
    . += STACK_SIZE;
    _estack = .;
  } > RAM
}
