/* QEMU's mps2-an386 (Cortex-M4F): 4 MB of code memory at 0, SRAM at 0x2000_0000. The RAM is
   given as 64 KB, a typical M4F's, so that the image's RAM and stack figures are honest. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 64K
}
