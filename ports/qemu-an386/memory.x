/* mps2-an386 (QEMU): 4 MiB ZBT SSRAM1 at 0 holds the image (the FPGA board loads it there like
   flash), 4 MiB SSRAM2/3 at 0x2000_0000 is the RAM. The station's goals are 64 KiB of flash and
   16 KiB of RAM: docs/porting.md has the measured figures. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
