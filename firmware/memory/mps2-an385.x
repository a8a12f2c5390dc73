/* QEMU's mps2-an385 (Cortex-M3, running the thumbv6m-none-eabi "cortex-m0plus" image): 4 MB of
   code memory at 0, SRAM at 0x2000_0000. The RAM is given as 64 KB (an M0+'s is often 32 KB:
   the firmware's stack and data use far less). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 64K
}
